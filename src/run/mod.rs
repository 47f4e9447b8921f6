//! The run layer: executes one [`RunSpec`] into a run folder. No Rhai here: a scenario
//! script builds the plan and passes its criteria in through [`Criteria`]; Rust users call
//! [`execute`] directly.
//!
//! - [`plan`] — the plan of a run as plain data (system, set-up, outputs, stages);
//! - [`build`] — the simulation of a plan, its derived constants and time-step check;
//! - [`stages`] — the stage state machine and the criteria;
//! - [`outputs`] — the writers of `series.csv`, `distributions.csv`, `removals.csv` and the
//!   snapshots;
//! - [`checkpoint`] — the one home of save and restore;
//! - [`manifest`] — `manifest.ron`, what a run is and where it stands;
//! - [`console`] — the progress bar and the messages;
//! - [`lock`] — one process per run folder.
//!
//! One step of a run, in order: the schedule runs ([`Simulation::step`]: extraction in
//! `Protocol`, the recorder in `Observe`); the writers write the step's rows; the stages
//! end and start; a periodic snapshot; and last a checkpoint, so a resumed run restarts right
//! after it.

pub mod build;
pub mod checkpoint;
pub mod console;
pub mod extension;
pub mod lock;
pub mod manifest;
pub mod material_spec;
pub mod materials;
pub mod outputs;
pub mod plan;
pub mod stages;
pub mod writers;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::observe::columns::Scales;
use crate::observe::sample::SampleBuffer;
use crate::protocol::extract::Extraction;
use crate::run::checkpoint::{CHECKPOINT_FILE, CHECKPOINT_VERSION, Checkpoint, RunClock};
use crate::run::console::{Console, print_header, print_summary};
use crate::run::manifest::{Derived, Manifest, RankReport, Status, code_version, now};
use crate::run::outputs::Outputs;
use crate::run::plan::RunSpec;
use crate::run::stages::Stages;
use crate::schedule::StepSystems;
use crate::simulation::{ParticleState, Simulation};
use crate::trigger::Periodic;
use crate::units::ReducedUnits;

pub use crate::run::stages::Criteria;

/// Where and how runs execute (from the command line).
#[derive(Debug, Clone)]
pub struct RunEnv {
    /// Folder that holds one sub-folder per run.
    pub out_root: PathBuf,
    /// Worker threads.
    pub threads: usize,
    /// No progress bar, no summaries.
    pub quiet: bool,
    /// Print the per-stage profile at the end of each run.
    pub profile: bool,
    /// Continue runs found in `out_root` (skip finished ones, resume the others).
    pub resume: bool,
    /// Testing hook: stop (as if killed) after this step, leaving the run folder as a kill
    /// would.
    pub abort_at_step: Option<u64>,
    /// The script path as given.
    pub script: String,
    /// The `--set` overrides as given.
    pub overrides: Vec<String>,
    /// Systems and series columns supplied from Rust (none from the command line).
    pub extensions: extension::Extensions,
}

impl RunEnv {
    /// Runs of script `script` (its path as given, for the manifest) into `out_root`, as a
    /// program that runs scripts through the library usually wants them: one thread, quiet,
    /// no profile, fresh (not resumed), no overrides and no extensions. Change a field with
    /// `RunEnv { threads: 2, ..RunEnv::new(out, "s.rhai") }`.
    pub fn new(out_root: impl Into<PathBuf>, script: impl Into<String>) -> Self {
        Self {
            out_root: out_root.into(),
            threads: 1,
            quiet: true,
            profile: false,
            resume: false,
            abort_at_step: None,
            script: script.into(),
            overrides: Vec::new(),
            extensions: Default::default(),
        }
    }
}

/// The scales of `plan`'s reduced units: the number-mean diameter of its spheres, their
/// density, |g|.
pub fn scales(plan: &RunSpec, mass: f64) -> Scales {
    let g = plan.gravity.length();
    Scales {
        units: ReducedUnits {
            diameter: plan.mean_diameter().unwrap_or(1e-3),
            density: plan.material.map_or(2500.0, |m| m.density),
            gravity: if g > 0.0 { g } else { crate::units::G },
        },
        mass,
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> UnjamError {
    UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display()))
}

/// A run being executed.
struct Run<'a> {
    plan: &'a RunSpec,
    env: &'a RunEnv,
    dir: PathBuf,
    sim: Simulation,
    scales: Scales,
    stages: Stages,
    outputs: Outputs,
    manifest: Manifest,
    clock: RunClock,
    checkpoints_at: Periodic,
    console: Console,
}

/// What is in a run folder already.
enum Found {
    Nothing,
    Finished(Box<Manifest>),
    Checkpoint(Box<Checkpoint>),
}

fn look(dir: &Path, plan_text: &str, env: &RunEnv) -> Result<Found> {
    if !dir.join("manifest.ron").exists() {
        return Ok(Found::Nothing);
    }
    if !env.resume {
        return Err(io(
            dir,
            format!(
                "a run folder of this name exists already; use --resume {} to continue it, or \
                 another --out",
                env.out_root.display()
            ),
        ));
    }
    let m = Manifest::load(dir)?;
    if m.status == Status::Finished {
        return Ok(Found::Finished(Box::new(m)));
    }
    if dir.join(CHECKPOINT_FILE).exists() {
        return Ok(Found::Checkpoint(Box::new(Checkpoint::load(
            dir, plan_text,
        )?)));
    }
    if m.steps > 0 {
        // The manifest was last written at a checkpoint: that checkpoint is gone.
        return Err(io(
            dir,
            format!(
                "{CHECKPOINT_FILE} is missing, but manifest.ron says the run had reached step \
                 {} (t = {}); it cannot continue from there. Delete the run folder to start it \
                 again from t = 0",
                m.steps,
                crate::units::seconds(m.time)
            ),
        ));
    }
    // Killed before its first checkpoint: nothing to continue from, start it again.
    if !env.quiet {
        eprintln!(
            "[{}] killed before its first checkpoint: starting it again from t = 0",
            m.name
        );
    }
    std::fs::remove_dir_all(dir).map_err(|e| io(dir, e))?;
    Ok(Found::Nothing)
}

impl<'a> Run<'a> {
    /// A new run: builds the system and creates the folder and its files.
    fn start(plan: &'a RunSpec, env: &'a RunEnv, dir: PathBuf) -> Result<(Self, Derived)> {
        let (sim, derived, mass) = build::build(plan, env.threads, true)?;
        let scales = scales(plan, mass);
        std::fs::create_dir_all(&dir)
            .map_err(|e| io(&dir, format!("cannot create the run folder: {e}")))?;
        let outputs = Outputs::create(&dir, plan, scales, &env.extensions)?;
        let mut sim = sim;
        env.extensions.install(&mut sim)?;
        if let Some(s) = &plan.sample {
            sim.world_mut().insert_resource(SampleBuffer {
                rows_at: Periodic::every(s.every_steps),
                peaks_at: Periodic::every(s.peak_every_steps),
                // 0: every row measures the costlier observables.
                details_at: Periodic::every(s.detail_every_steps.max(1)),
                cuboid: s.cuboid,
                chains: s.chains,
                species_kinds: plan.measured_species(),
                ..Default::default()
            });
        }
        let clock = RunClock {
            wall_time: 0.0,
            resumed: 0,
            started: now(),
        };
        Ok((
            Self::assemble(
                plan,
                env,
                dir,
                sim,
                scales,
                (Stages::default(), outputs, clock),
                &derived,
            ),
            derived,
        ))
    }

    /// A killed run: restores the checkpoint and reopens the files where it left them.
    fn resume(plan: &'a RunSpec, env: &'a RunEnv, dir: PathBuf, c: Checkpoint) -> Result<Self> {
        // The plan's constants and stability check, on a system of one sphere per size.
        let (_, derived, mass) = build::build(plan, env.threads, false)?;
        let scales = scales(plan, mass);
        let mut sim = c.sim.restore(env.threads)?;
        drop(c.sim);
        crate::io::memory::return_freed_memory();
        build::install(&mut sim)?;
        build::record_forces(plan, &mut sim);
        sim.world_mut().insert_resource(c.extraction);
        sim.world_mut().insert_resource(c.flow);
        sim.world_mut().insert_resource(c.buffer);
        c.stages.reinstall(plan, &mut sim);
        env.extensions.install(&mut sim)?;
        let at = (&c.outputs, sim.steps(), sim.time());
        let outputs = Outputs::resume(&dir, plan, scales, at, &env.extensions)?;
        let mut clock = c.clock;
        clock.resumed += 1;
        Ok(Self::assemble(
            plan,
            env,
            dir,
            sim,
            scales,
            (c.stages, outputs, clock),
            &derived,
        ))
    }

    /// The run from its parts; `(stages, outputs, clock)` is where it stands.
    fn assemble(
        plan: &'a RunSpec,
        env: &'a RunEnv,
        dir: PathBuf,
        mut sim: Simulation,
        scales: Scales,
        (stages, outputs, clock): (Stages, Outputs, RunClock),
        derived: &Derived,
    ) -> Self {
        let manifest = Manifest {
            name: plan.name.clone(),
            status: Status::Running,
            script: env.script.clone(),
            parameters: BTreeMap::new(),
            overrides: env.overrides.clone(),
            spec: plan.clone(),
            derived: derived.clone(),
            contact_now: *sim.materials().spheres(),
            materials_now: (sim.materials().len() > 1).then(|| sim.materials().clone()),
            threads: env.threads,
            code_version: code_version(),
            started: clock.started.clone(),
            updated: now(),
            steps: sim.steps(),
            time: sim.time(),
            wall_time_s: clock.wall_time,
            resumed: clock.resumed,
            particles: sim.particle_count(),
            rebuilds: sim.rebuilds(),
            stages: stages.reports.clone(),
            state_hash: None,
            profile: Vec::new(),
            files: Vec::new(),
            ranks: None,
        };
        let console = Console::new(plan, env.quiet, sim.steps());
        Self {
            plan,
            env,
            dir,
            sim,
            scales,
            stages,
            outputs,
            manifest,
            clock,
            checkpoints_at: Periodic::every(plan.checkpoint_every_steps),
            console,
        }
    }

    /// Steps until every stage is done.
    fn advance(&mut self, criteria: &mut dyn Criteria, resumed: bool) -> Result<()> {
        let wall_before = self.clock.wall_time;
        if !resumed {
            self.after_step(criteria, false)?;
        }
        while !self.stages.done(self.plan) {
            self.sim.step()?;
            if let Some(a) = self.env.abort_at_step
                && self.sim.steps() >= a
            {
                return Err(UnjamError::new(
                    ErrorKind::Io,
                    format!("aborted at step {a} (testing hook UNJAM_ABORT_AT_STEP)"),
                ));
            }
            self.clock.wall_time = wall_before + self.console.elapsed();
            self.after_step(criteria, true)?;
            let name = self.stages.name(self.plan);
            let n = self.manifest.particles;
            self.console
                .progress(self.sim.steps(), self.sim.time(), name, n);
        }
        Ok(())
    }

    /// Everything after a step (or, with `stepped` false, before the first): the rows, the
    /// stages, a periodic snapshot, a checkpoint.
    fn after_step(&mut self, criteria: &mut dyn Criteria, stepped: bool) -> Result<()> {
        let (plan, sim) = (self.plan, &mut self.sim);
        self.outputs
            .write_rows(sim, plan, self.stages.index, !stepped)?;
        for event in self.stages.advance(plan, sim, &self.scales, criteria)? {
            self.console.stage_event(&event, &self.scales);
            if matches!(event, stages::StageEvent::Ended { .. }) {
                self.outputs.stage_ended(sim)?;
            }
        }
        self.stages.drive_walls(plan, sim, criteria)?;
        self.outputs.write_state(sim, plan, self.stages.index)?;
        if stepped && !self.stages.done(plan) && self.checkpoints_at.fires(sim.steps()) {
            self.checkpoint()?;
        }
        Ok(())
    }

    /// Makes the outputs durable, writes the checkpoint, then the manifest.
    fn checkpoint(&mut self) -> Result<()> {
        let outputs = self.outputs.sync()?;
        let world = self.sim.world();
        let c = Checkpoint {
            version: CHECKPOINT_VERSION,
            plan: plan_text(self.plan)?,
            extraction: world.resource::<Extraction>().clone(),
            flow: world.resource::<crate::protocol::flow::Flow>().clone(),
            buffer: world.resource::<SampleBuffer>().clone(),
            sim: checkpoint::SimulationState::capture(&mut self.sim)?,
            stages: self.stages.clone(),
            outputs,
            clock: self.clock.clone(),
        };
        c.save(&self.dir)?;
        self.update_manifest();
        self.manifest.save(&self.dir)
    }

    fn update_manifest(&mut self) {
        let m = &mut self.manifest;
        m.steps = self.sim.steps();
        m.time = self.sim.time();
        m.wall_time_s = self.clock.wall_time;
        m.particles = self.sim.particle_count();
        m.rebuilds = self.sim.rebuilds();
        m.stages = self.stages.reports.clone();
        m.contact_now = *self.sim.materials().spheres();
        m.materials_now = (self.sim.materials().len() > 1).then(|| self.sim.materials().clone());
        m.updated = now();
        m.ranks = self
            .sim
            .world()
            .get_resource::<crate::ranks::Ranks>()
            .map(|r| RankReport {
                ranks: r.size(),
                imbalance_mean: r.balance.mean(),
                imbalance_worst: r.balance.worst,
            });
    }

    /// Records how the run ended; returns its error, if it failed.
    fn finish(&mut self, result: Result<()>) -> Result<()> {
        self.console.finish();
        self.update_manifest();
        self.manifest.profile = self
            .sim
            .profile()
            .totals
            .iter()
            .zip(StepSystems::ALL)
            .map(|(d, s)| (s.name().to_string(), d.as_secs_f64()))
            .collect();
        self.manifest.files = list_files(&self.dir);
        match result {
            Err(e) if self.env.abort_at_step.is_some() && e.message.contains("UNJAM_ABORT") => {
                Err(e)
            }
            Err(e) => {
                self.manifest.status = Status::Failed(e.message.clone());
                // The state it failed in, for a look in ParaView (best effort).
                let _ = self.outputs.write_now(&mut self.sim);
                self.manifest.save(&self.dir)?;
                Err(UnjamError::new(
                    e.kind,
                    format!(
                        "run `{}` failed at t = {} (step {}): {}",
                        self.plan.name,
                        crate::units::seconds(self.sim.time()),
                        self.sim.steps(),
                        e.message
                    ),
                ))
            }
            Ok(()) => {
                self.manifest.status = Status::Finished;
                self.manifest.state_hash = Some(format!("{:016x}", self.sim.state_hash()));
                self.manifest.save(&self.dir)?;
                let _ = std::fs::remove_file(self.dir.join(CHECKPOINT_FILE));
                self.manifest.files = list_files(&self.dir);
                self.manifest.save(&self.dir)
            }
        }
    }
}

fn plan_text(plan: &RunSpec) -> Result<String> {
    ron::ser::to_string(plan).map_err(|e| UnjamError::invalid(e.to_string()))
}

/// Why [`execute`] returns no final particle states.
#[derive(Debug, Clone)]
pub struct NoParticles {
    /// The run had finished in an earlier session: it was skipped, and its final state is
    /// not kept.
    pub skipped: bool,
    /// The sentence to show a user.
    pub why: String,
}

/// Executes `plan` in `env`, calling `criteria` for its `run_until` stages; `parameters` are
/// the script's declared parameters, for the manifest. Returns the final manifest and the
/// final particle states in id order, or why there are none: a run that had finished in an
/// earlier session (it is skipped, and its final state is not kept) or one of more than
/// 10 000 particles (read its last snapshot instead).
pub fn execute(
    plan: &RunSpec,
    env: &RunEnv,
    parameters: &BTreeMap<String, String>,
    criteria: &mut dyn Criteria,
) -> Result<(
    Manifest,
    std::result::Result<Vec<ParticleState>, NoParticles>,
)> {
    let dir = env.out_root.join(&plan.name);
    std::fs::create_dir_all(&env.out_root).map_err(|e| io(&env.out_root, e))?;
    let _lock = lock::RunLock::take(&env.out_root, &plan.name)?;
    let (mut run, resumed) = match look(&dir, &plan_text(plan)?, env)? {
        Found::Finished(m) => {
            if !env.quiet {
                eprintln!("[{}] finished earlier: skipped", plan.name);
            }
            let why = format!(
                "run `{}` finished in an earlier session and was skipped; its final particles \
                 are in its last snapshot ({}/particles.pvd)",
                plan.name,
                dir.display()
            );
            return Ok((*m, Err(NoParticles { skipped: true, why })));
        }
        Found::Checkpoint(c) => {
            let run = Run::resume(plan, env, dir, *c)?;
            run.console.say(&format!(
                "resuming from the checkpoint at t = {:.4} s (step {})",
                run.sim.time(),
                run.sim.steps()
            ));
            (run, true)
        }
        Found::Nothing => {
            let (mut run, derived) = Run::start(plan, env, dir)?;
            if !env.quiet {
                print_header(plan, &derived, run.sim.particle_count());
            }
            (run, false)
        }
    };
    run.manifest.parameters = parameters.clone();
    run.manifest.save(&run.dir)?;
    let steps0 = run.sim.steps();
    let result = run.advance(criteria, resumed);
    run.finish(result)?;
    if !env.quiet {
        let wall = run.console.elapsed();
        print_summary(
            &run.manifest,
            &run.dir,
            run.sim.steps() - steps0,
            wall,
            env.profile,
        );
    }
    let particles = if run.manifest.particles <= 10_000 {
        Ok(run.sim.particles())
    } else {
        Err(NoParticles {
            skipped: false,
            why: format!(
                "run `{}` has {} particles; particles() returns at most 10 000 (read the last \
                 snapshot instead)",
                plan.name, run.manifest.particles
            ),
        })
    };
    Ok((run.manifest, particles))
}

fn list_files(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    for sub in ["", "snapshots"] {
        if let Ok(rd) = std::fs::read_dir(dir.join(sub)) {
            let mut names: Vec<String> = rd
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_file())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| !n.starts_with('.'))
                .collect();
            names.sort();
            if sub.is_empty() {
                files.extend(names);
            } else if !names.is_empty() {
                files.push(format!("snapshots/ ({} files)", names.len()));
            }
        }
    }
    files
}
