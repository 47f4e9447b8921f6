//! The stage state machine: which stage of the plan is in force, when it ends (a step count,
//! a criterion on its trigger, or at once) and what starting and ending it does (switch
//! friction, arm and disarm the extraction). Reads the plan and the world's observables;
//! writes the materials and the extraction resources, and the stage reports.
//!
//! *Adding a stage or action:* one [`StageSpec`] variant in `run/plan.rs`, its `start` and
//! `ended` arms here, and its script verb in `scenario/api.rs`.

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::observe::columns::{FlowCounts, Observables, Scales};
use crate::observe::sample::{Sample, sample_world_with_species};
use crate::observe::species::SpeciesSample;
use crate::physics::contact::WallLoad;
use crate::protocol::extract::{Extraction, FollowTop};
use crate::protocol::flow::event_seed;
use crate::run::manifest::StageReport;
use crate::run::plan::{Below, FillSpec, OnTimeout, RunSpec, ServoChange, StageSpec};
use crate::simulation::Simulation;
use crate::simulation::insert::insert_batch;
use crate::trigger::Periodic;
use crate::world::Materials;

/// The script's stopping criteria, as the run layer calls them: criterion `index` of the
/// plan, with the observables now and at the previous check of the same stage (none at the
/// first). The scenario layer implements it with the script's closures.
pub trait Criteria {
    /// Whether the stage is done; an error stops the run.
    fn check(
        &mut self,
        index: usize,
        now: &Observables,
        previous: Option<&Observables>,
    ) -> std::result::Result<bool, String>;

    /// The value of the script's vector function `index` at time `t` (s): a wall velocity
    /// given as a function of time. An error stops the run.
    fn vector(&mut self, index: usize, t: f64) -> std::result::Result<glam::DVec3, String> {
        let _ = t;
        Err(format!(
            "function {index}: this run was given no script functions"
        ))
    }

    /// The value of the script's number function `index` at time `t` (s): a wall's angular
    /// velocity given as a function of time. An error stops the run.
    fn number(&mut self, index: usize, t: f64) -> std::result::Result<f64, String> {
        let _ = t;
        Err(format!(
            "function {index}: this run was given no script functions"
        ))
    }
}

/// No criteria: a plan without `run_until` stages (tests, Rust users).
impl Criteria for () {
    fn check(
        &mut self,
        index: usize,
        _: &Observables,
        _: Option<&Observables>,
    ) -> std::result::Result<bool, String> {
        Err(format!("criterion {index}: this run was given no criteria"))
    }
}

/// Where the stages stand (saved in checkpoints).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Stages {
    /// Index of the stage in force (= the number of stages when all are done).
    pub index: usize,
    /// Whether the stage in force has been started.
    started: bool,
    /// Its first step.
    start_step: u64,
    /// Its start time, s.
    start_time: f64,
    /// The sample, removal count and wall loads at the previous criterion check of this
    /// stage.
    previous: Option<Now>,
    /// H0 and the candidate height of the extraction stage in force, m.
    h0: Option<(f64, f64)>,
    /// Reports of the finished stages.
    pub reports: Vec<StageReport>,
}

/// Something the console and the outputs react to.
#[derive(Debug, Clone)]
pub enum StageEvent {
    /// Extraction started at time `time` (s) on a column of height `top` (m), with
    /// candidates below `below` (m).
    ExtractionStarted {
        /// Time, s.
        time: f64,
        /// H0, m.
        top: f64,
        /// Candidate height, m.
        below: f64,
    },
    /// A stage ended.
    Ended {
        /// Its report.
        report: Box<StageReport>,
        /// The state at its end.
        now: Box<Sample>,
        /// The steps it could have run at most.
        max_steps: u64,
    },
}

/// A sample of the state now (outside the schedule), with the peak set to N_K now.
pub fn sample_now(sim: &mut Simulation, plan: &RunSpec) -> Sample {
    sample_now_with_species(sim, plan).0
}

/// [`sample_now`] and the observables of the plan's species measured on their own.
pub fn sample_now_with_species(
    sim: &mut Simulation,
    plan: &RunSpec,
) -> (Sample, Vec<SpeciesSample>) {
    sim.share_contacts();
    let g = sim.gravity().length();
    let cuboid = plan.sample.and_then(|s| s.cuboid);
    let kinds = plan.measured_species();
    let (mut s, species) = sample_world_with_species(sim.world_mut(), g, cuboid.as_ref(), &kinds);
    s.n_k_peak = s.n_k;
    s.n_k_rotation_peak = s.n_k_rotation;
    (s, species)
}

/// What a criterion check sees: the sample, removals, wall loads, flow counts and species.
type Now = (Sample, u64, Vec<WallLoad>, FlowCounts, Vec<SpeciesSample>);

fn flow(sim: &Simulation) -> FlowCounts {
    sim.world()
        .get_resource::<crate::protocol::flow::Flow>()
        .map(|f| f.counts)
        .unwrap_or_default()
}

fn removed(sim: &Simulation) -> u64 {
    sim.world()
        .get_resource::<Extraction>()
        .map_or(0, |e| e.removed)
}

/// Sets wall `wall`'s velocity to its function `p` of the time now (of stage `name`).
fn drive(
    sim: &mut Simulation,
    criteria: &mut dyn Criteria,
    wall: usize,
    name: &str,
    p: &crate::run::plan::WallProgram,
) -> Result<()> {
    if p.angular {
        let w = criteria.number(p.function, sim.time()).map_err(|e| {
            UnjamError::invalid(format!(
                "angular velocity function of stage `{name}` (given at {}): {e}",
                p.at
            ))
        })?;
        return sim.set_wall_angular_velocity(wall, w);
    }
    let v = criteria.vector(p.function, sim.time()).map_err(|e| {
        UnjamError::invalid(format!(
            "velocity function of stage `{name}` (given at {}): {e}",
            p.at
        ))
    })?;
    sim.set_wall_velocity(wall, v)
}

impl Stages {
    /// Whether every stage is done.
    pub fn done(&self, plan: &RunSpec) -> bool {
        self.index >= plan.stages.len()
    }

    /// The name of the stage in force ("done" after the last).
    pub fn name<'a>(&self, plan: &'a RunSpec) -> &'a str {
        plan.stages.get(self.index).map_or("done", |s| s.name())
    }

    /// Ends the stage(s) that are over at the state now and starts the next; returns what
    /// happened, in order.
    pub fn advance(
        &mut self,
        plan: &RunSpec,
        sim: &mut Simulation,
        scales: &Scales,
        criteria: &mut dyn Criteria,
    ) -> Result<Vec<StageEvent>> {
        let mut events = Vec::new();
        while let Some(stage) = plan.stages.get(self.index) {
            if !self.started {
                self.started = true;
                self.start_step = sim.steps();
                self.start_time = sim.time();
                self.previous = None;
                self.start(plan, sim, stage, &mut events, criteria)?;
            }
            let Some(converged) = self.ended(plan, sim, scales, stage, criteria)? else {
                break;
            };
            let event = self.end(plan, sim, stage, converged);
            if matches!(stage, StageSpec::Until { .. })
                && let StageEvent::Ended { report, .. } = &event
                && let Some(check) = &report.stability
            {
                refuse_unstable_bulk(&report.name, check)?;
            }
            events.push(event);
        }
        Ok(events)
    }

    /// `None` while the stage goes on; `Some(converged)` when it is over (`converged` is
    /// whether a criterion was met, `None` for stages without one).
    fn ended(
        &mut self,
        plan: &RunSpec,
        sim: &mut Simulation,
        scales: &Scales,
        stage: &StageSpec,
        criteria: &mut dyn Criteria,
    ) -> Result<Option<Option<bool>>> {
        let elapsed = sim.steps() - self.start_step;
        Ok(match stage {
            StageSpec::Run { steps, .. } | StageSpec::Extract { steps, .. } => {
                (elapsed >= *steps).then_some(None)
            }
            StageSpec::SetContact { .. }
            | StageSpec::SetWall { .. }
            | StageSpec::SetShear { .. } => Some(None),
            StageSpec::Insert {
                every_steps,
                steps,
                batch,
                velocity,
                ..
            } => {
                if elapsed >= *steps {
                    return Ok(Some(None));
                }
                if elapsed.is_multiple_of(*every_steps) {
                    let event = elapsed / every_steps;
                    let b = FillSpec {
                        seed: event_seed(batch.seed, self.index, event),
                        ..batch.clone()
                    };
                    let radii: Vec<f64> = b.diameters()?.into_iter().map(|d| 0.5 * d).collect();
                    let kind = (b.species, plan.density_of(b.species));
                    insert_batch(sim, (b.lo, b.hi), &radii, b.seed, *velocity, kind)?;
                }
                None
            }
            StageSpec::Until {
                every_steps,
                max_steps,
                criterion,
                on_timeout,
                name,
                criterion_at,
            } => {
                let checks = Periodic::from_step(*every_steps, self.start_step);
                if checks.fires_after_phase(sim.steps()) {
                    let (sample, species) = sample_now_with_species(sim, plan);
                    let now = (sample, removed(sim), sim.wall_loads(), flow(sim), species);
                    let names = plan.measured_species_names();
                    let stage = self.index;
                    fn view<'s>(
                        (sample, removed, walls, flow, species): &'s Now,
                        stage: usize,
                        scales: &'s Scales,
                        species_names: &'s [String],
                    ) -> Observables<'s> {
                        Observables {
                            sample,
                            stage,
                            removed: *removed,
                            scales,
                            walls,
                            flow: *flow,
                            species,
                            species_names,
                        }
                    }
                    let previous = self
                        .previous
                        .as_ref()
                        .map(|p| view(p, stage, scales, &names));
                    let ok = criteria
                        .check(
                            *criterion,
                            &view(&now, stage, scales, &names),
                            previous.as_ref(),
                        )
                        .map_err(|e| {
                            UnjamError::invalid(format!(
                                "criterion of stage `{name}` (given at {criterion_at}): {e}"
                            ))
                        })?;
                    self.previous = Some(now);
                    if ok {
                        return Ok(Some(Some(true)));
                    }
                }
                if elapsed >= *max_steps {
                    if *on_timeout == OnTimeout::Fail {
                        return Err(UnjamError::invalid(format!(
                            "stage `{name}`: criterion (given at {criterion_at}) not met within \
                             max_time = {}",
                            crate::units::seconds(*max_steps as f64 * plan.dt)
                        )));
                    }
                    Some(Some(false))
                } else {
                    None
                }
            }
        })
    }

    fn start(
        &mut self,
        plan: &RunSpec,
        sim: &mut Simulation,
        stage: &StageSpec,
        events: &mut Vec<StageEvent>,
        criteria: &mut dyn Criteria,
    ) -> Result<()> {
        match stage {
            StageSpec::Extract {
                every_steps,
                count,
                below,
                take_all_when_short,
                ..
            } => {
                let top = sample_now(sim, plan).top;
                let z = match below {
                    Below::FractionOfHeight(f) | Below::FractionOfCurrentHeight(f) => f * top,
                    Below::Height(h) => *h,
                };
                if let Below::FractionOfCurrentHeight(f) = below {
                    sim.world_mut().insert_resource(FollowTop(*f));
                }
                self.h0 = Some((top, z));
                sim.world_mut().insert_resource(Extraction {
                    active: true,
                    events_at: Periodic::from_step(*every_steps, self.start_step),
                    count: *count,
                    take_all_when_short: *take_all_when_short,
                    below: z,
                    seed: plan.seed,
                    ..Default::default()
                });
                events.push(StageEvent::ExtractionStarted {
                    time: sim.time(),
                    top,
                    below: z,
                });
            }
            StageSpec::SetContact { change, .. } => {
                // One pair (by default the first material with itself, which is also the
                // walls' when they name no material); other pairs keep theirs.
                let (a, b) = change
                    .pair
                    .unwrap_or((Materials::SPHERES, Materials::SPHERES));
                let mut m = sim.materials().clone();
                let mut p = *m.pair(a, b);
                if let Some(f) = change.friction {
                    p.sliding_friction = f;
                }
                if let Some(f) = change.rolling_friction {
                    p.rolling_friction = f;
                }
                m.set_pair(a, b, p)?;
                sim.set_materials(m)?;
            }
            StageSpec::SetWall { name, wall, change } => {
                sim.update_wall(*wall, |w| change.apply(w))?;
                // A velocity function takes effect now, then on its trigger.
                for p in change.velocity_fn.iter().chain(&change.angular_velocity_fn) {
                    drive(sim, criteria, *wall, name, p)?;
                }
            }
            StageSpec::SetShear { rate, servo, .. } => {
                let now = sim.shear().ok_or_else(|| {
                    UnjamError::invalid("set_shear: the run's box does not shear")
                })?;
                let servo = match servo {
                    ServoChange::Keep => now.servo.map(|s| (s.pressure, s.max_speed)),
                    ServoChange::Hold {
                        pressure,
                        max_speed,
                    } => Some((*pressure, *max_speed)),
                    ServoChange::Off => None,
                };
                sim.set_shear(rate.unwrap_or(now.rate), servo)?;
            }
            StageSpec::Run { .. } | StageSpec::Until { .. } | StageSpec::Insert { .. } => {}
        }
        Ok(())
    }

    fn end(
        &mut self,
        plan: &RunSpec,
        sim: &mut Simulation,
        stage: &StageSpec,
        converged: Option<bool>,
    ) -> StageEvent {
        let now = sample_now(sim, plan);
        let mut extraction = None;
        if matches!(stage, StageSpec::Extract { .. }) {
            let (h0, z) = self.h0.unwrap_or((f64::NAN, f64::NAN));
            if let Some(mut ex) = sim.resource_mut::<Extraction>() {
                extraction = Some((h0, z, ex.removed));
                ex.active = false;
            }
            sim.world_mut().remove_resource::<FollowTop>();
        }
        let report = StageReport {
            name: stage.name().to_string(),
            start_time: self.start_time,
            duration: sim.time() - self.start_time,
            steps: sim.steps() - self.start_step,
            converged,
            particles: now.particles,
            top: now.top,
            extraction,
            stability: (now.particles > 0).then(|| sim.whole_sphere_stability()),
            phi_centres: Some(now.phi_centres),
            coordination: Some(now.coordination),
        };
        self.reports.push(report.clone());
        self.index += 1;
        self.started = false;
        StageEvent::Ended {
            report: Box::new(report),
            now: Box::new(now),
            max_steps: stage.max_steps(),
        }
    }

    /// Sets the velocity (or the angular velocity) of every wall whose velocity is a function
    /// of time, where its trigger fires at the step now: the latest `set_wall` stage started so
    /// far that gave the wall a `velocity` (or `angular_velocity`) function, unless a later one changed the wall otherwise. Derived from
    /// the plan and the stage index alone, so a resumed run drives the same walls.
    pub fn drive_walls(
        &self,
        plan: &RunSpec,
        sim: &mut Simulation,
        criteria: &mut dyn Criteria,
    ) -> Result<()> {
        let started = (self.index + usize::from(self.started)).min(plan.stages.len());
        let mut programs: Vec<(usize, &str, &crate::run::plan::WallProgram)> = Vec::new();
        for stage in &plan.stages[..started] {
            if let StageSpec::SetWall { name, wall, change } = stage {
                programs.retain(|p| p.0 != *wall);
                for p in change.velocity_fn.iter().chain(&change.angular_velocity_fn) {
                    programs.push((*wall, name, p));
                }
            }
        }
        for (wall, name, p) in programs {
            if Periodic::every(p.every_steps).fires(sim.steps()) {
                drive(sim, criteria, wall, name, p)?;
            }
        }
        Ok(())
    }

    /// After a restore: re-inserts what the plan's stage in force keeps outside the
    /// checkpoint (the candidate height that follows the column).
    pub fn reinstall(&self, plan: &RunSpec, sim: &mut Simulation) {
        if let Some(StageSpec::Extract {
            below: Below::FractionOfCurrentHeight(f),
            ..
        }) = plan.stages.get(self.index)
            && self.started
        {
            sim.world_mut().insert_resource(FollowTop(*f));
        }
    }
}

/// Most of the bulk spheres (those without a wall contact) that may fail the whole-sphere
/// check at the end of a settling stage. With the paper's constants 0.07 % of them fail in the
/// settled 30 000-sphere packing and 1–4 % in the 2 000-sphere quick column (spheres with many
/// sticking contacts, whose spin the rolling friction caps); with γ_t = γ_r = γ_n 69 % fail
/// in the same 30 000-sphere packing. 10 % lies well between.
pub const BULK_FAILING_LIMIT: f64 = 0.1;

/// Refuses a run whose settled bulk fails the whole-sphere stability check (a time step too
/// long for the packing's contact network, not only for its edge spheres).
fn refuse_unstable_bulk(
    stage: &str,
    check: &crate::observe::stability::StabilityCheck,
) -> Result<()> {
    let fraction = check.failing_bulk_fraction();
    if fraction <= BULK_FAILING_LIMIT {
        return Ok(());
    }
    Err(UnjamError::new(
        ErrorKind::TimeStepTooLarge,
        format!(
            "after stage `{stage}`, {} of the {} bulk spheres ({:.1} %, more than {:.0} %) \
             fail the whole-sphere stability check: reduce Δt or the dampings ({})",
            check.failing_bulk,
            check.bulk,
            100.0 * fraction,
            100.0 * BULK_FAILING_LIMIT,
            check.describe()
        ),
    ))
}
