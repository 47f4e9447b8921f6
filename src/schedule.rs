//! The one place that orders a step. Reads and writes nothing itself: it wires the systems of
//! [`physics`](crate::physics) into [`StepSchedule`] in the order of [`StepSystems`].
//!
//! ```text
//! Protocol → KickDrift → Broadphase → Contacts → BodyForces → Kick → Check → Observe
//! ```
//!
//! `Protocol` and `Observe` are the slots where actions (extraction) and observables (the
//! time-series recorder) plug in; the core stages cannot be reordered or removed. Writers are
//! not systems: the run layer writes files between steps (`run::outputs`), since writing can
//! fail and its position belongs in the checkpoint.
//! Ambiguity detection is an error on this schedule: two systems in one slot that touch the
//! same data must be ordered explicitly.

use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{
    LogLevel, MultiThreadedExecutor, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor,
};

use crate::physics::broadphase::update_neighbor_list;
use crate::physics::forces::{accumulate_contact_forces, apply_gravity};
use crate::physics::integrate::{
    advance_clock, check_finite_state, kick, kick_and_drift, move_walls, steer_servo_walls,
};
use crate::physics::lees_edwards::{measure_shear_stress, slide_images};

/// The fixed-Δt step, run by [`Simulation::step`](crate::Simulation::step) in a loop (not
/// bevy's frame-time `Update`).
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepSchedule;

/// Computes forces once before the first half-kick (velocity Verlet needs F(x₀)); history
/// springs are not advanced by it.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct PrimeSchedule;

/// The stages of one step, in order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StepSystems {
    /// Slot: actions that change the state on a trigger (insert, extract, stop checks).
    Protocol,
    /// v += F/m Δt/2, ω += T/I Δt/2, x += v Δt; moving walls drift; a shearing box's
    /// images slide.
    KickDrift,
    /// Neighbour search: Verlet-list check and cell-list rebuild with history transfer.
    Broadphase,
    /// Contact detection and contact forces (particle–particle and particle–wall); also
    /// clears the previous step's forces.
    Contacts,
    /// Body forces: gravity.
    BodyForces,
    /// v += F/m Δt/2, ω += T/I Δt/2; servo walls steer, a shearing box measures its stress;
    /// then the clock advances.
    Kick,
    /// Finite-state and overlap guards.
    Check,
    /// Slot: observables (read-only).
    Observe,
}

impl StepSystems {
    /// Every stage, in step order.
    pub const ALL: [StepSystems; 8] = [
        StepSystems::Protocol,
        StepSystems::KickDrift,
        StepSystems::Broadphase,
        StepSystems::Contacts,
        StepSystems::BodyForces,
        StepSystems::Kick,
        StepSystems::Check,
        StepSystems::Observe,
    ];

    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            StepSystems::Protocol => "protocol",
            StepSystems::KickDrift => "kick+drift",
            StepSystems::Broadphase => "neighbour search",
            StepSystems::Contacts => "contact forces",
            StepSystems::BodyForces => "gravity",
            StepSystems::Kick => "kick",
            StepSystems::Check => "finite-state check",
            StepSystems::Observe => "observables",
        }
    }
}

/// Marks the start of a step (`StageStamp(None)`) or the end of a stage: a one-line system that
/// reads the clock into [`StageTimes`]. Stamps touch nothing else, so every step carries its
/// own per-stage profile at ~25 ns per stamp.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StageStamp(pub Option<StepSystems>);

/// Wall time spent in each stage, summed over steps.
#[derive(Resource, Debug, Clone, Default)]
pub struct StageTimes {
    last: Option<Instant>,
    /// Per stage, in [`StepSystems::ALL`] order.
    pub totals: [Duration; 8],
    /// Steps measured.
    pub steps: u64,
}

impl StageTimes {
    /// Total over all stages.
    pub fn total(&self) -> Duration {
        self.totals.iter().sum()
    }
}

fn stamp_step_start(mut times: ResMut<StageTimes>) {
    times.last = Some(Instant::now());
    times.steps += 1;
}

fn stamp_stage_end(index: usize) -> impl FnMut(ResMut<StageTimes>) {
    move |mut times: ResMut<StageTimes>| {
        let now = Instant::now();
        if let Some(last) = times.last {
            times.totals[index] += now - last;
        }
        times.last = Some(now);
    }
}

/// Which bevy executor runs the step schedule. The stages are chained, so neither runs two
/// core systems at once; the hot systems parallelise inside themselves on the rayon pool.
/// The single-threaded executor is the default (≈ 0.2 µs per step against 10–15 µs for the
/// multi-threaded one, measured on this project's VM); `unjam bench --variants single,multi`
/// measures the difference on a real step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Executor {
    /// bevy's `SingleThreadedExecutor`.
    #[default]
    SingleThreaded,
    /// bevy's `MultiThreadedExecutor` (systems run on bevy's task pool).
    MultiThreaded,
}

/// Sets `executor` on `schedule`.
pub fn set_executor(schedule: &mut Schedule, executor: Executor) {
    match executor {
        Executor::SingleThreaded => schedule.set_executor(SingleThreadedExecutor::new()),
        Executor::MultiThreaded => schedule.set_executor(MultiThreadedExecutor::new()),
    };
}

fn strict(schedule: &mut Schedule) {
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
}

/// Builds the step schedule with every core system in place and empty slots.
pub fn build_step_schedule() -> Schedule {
    use StepSystems::*;
    let mut schedule = Schedule::new(StepSchedule);
    strict(&mut schedule);
    schedule.configure_sets(
        (
            Protocol, KickDrift, Broadphase, Contacts, BodyForces, Kick, Check, Observe,
        )
            .chain(),
    );
    // Stamps between the stages: start → Protocol → end(Protocol) → KickDrift → …
    schedule.configure_sets(StageStamp(None).before(Protocol));
    schedule.add_systems(stamp_step_start.in_set(StageStamp(None)));
    for (index, stage) in StepSystems::ALL.into_iter().enumerate() {
        let end = StageStamp(Some(stage));
        schedule.configure_sets(end.after(stage));
        if let Some(next) = StepSystems::ALL.get(index + 1) {
            schedule.configure_sets(end.before(*next));
        }
        schedule.add_systems(stamp_stage_end(index).in_set(end));
    }
    schedule.add_systems((
        (kick_and_drift, move_walls, slide_images)
            .chain()
            .in_set(KickDrift),
        update_neighbor_list.in_set(Broadphase),
        accumulate_contact_forces.in_set(Contacts),
        apply_gravity.in_set(BodyForces),
        (kick, steer_servo_walls, measure_shear_stress, advance_clock)
            .chain()
            .in_set(Kick),
        check_finite_state.in_set(Check),
    ));
    schedule
}

/// Builds the force-only schedule used once before the first step.
pub fn build_prime_schedule() -> Schedule {
    use StepSystems::*;
    let mut schedule = Schedule::new(PrimeSchedule);
    strict(&mut schedule);
    schedule.configure_sets((Broadphase, Contacts, BodyForces, Check).chain());
    schedule.add_systems((
        update_neighbor_list.in_set(Broadphase),
        accumulate_contact_forces.in_set(Contacts),
        apply_gravity.in_set(BodyForces),
        check_finite_state.in_set(Check),
    ));
    schedule
}
