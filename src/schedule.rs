//! The one place that orders a step. Reads and writes nothing itself: it wires the systems of
//! [`physics`](crate::physics) into [`StepSchedule`] in the order of [`StepSystems`].
//!
//! ```text
//! Protocol → KickDrift → Broadphase → Contacts → BodyForces → Kick → Check → Observe → Write
//! ```
//!
//! `Protocol`, `Observe` and `Write` are the slots where scenario actions (fill, extract,
//! stop), observables and writers plug in; the core stages cannot be reordered or removed.
//! Ambiguity detection is an error on this schedule: two systems in one slot that touch the
//! same data must be ordered explicitly.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor};

use crate::physics::broadphase::update_neighbor_list;
use crate::physics::forces::{accumulate_contact_forces, apply_gravity};
use crate::physics::integrate::{advance_clock, check_finite_state, kick, kick_and_drift};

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
    /// v += F/m Δt/2, ω += T/I Δt/2, x += v Δt.
    KickDrift,
    /// Neighbour search: Verlet-list check and cell-list rebuild with history transfer.
    Broadphase,
    /// Contact detection and contact forces (particle–particle and particle–wall); also
    /// clears the previous step's forces.
    Contacts,
    /// Body forces: gravity.
    BodyForces,
    /// v += F/m Δt/2, ω += T/I Δt/2, then the clock advances.
    Kick,
    /// Finite-state and overlap guards.
    Check,
    /// Slot: observables (read-only).
    Observe,
    /// Slot: writers (read-only, write files).
    Write,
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
        (Protocol, KickDrift, Broadphase, Contacts, BodyForces, Kick, Check, Observe, Write).chain(),
    );
    schedule.add_systems((
        kick_and_drift.in_set(KickDrift),
        update_neighbor_list.in_set(Broadphase),
        accumulate_contact_forces.in_set(Contacts),
        apply_gravity.in_set(BodyForces),
        (kick, advance_clock).chain().in_set(Kick),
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
