//! The driver: executes one [`RunSpec`] — builds the system, writes the run folder
//! (manifest, time series, extraction log, snapshots, checkpoints), steps the stages,
//! calls the script's criteria on their triggers, and resumes a killed run from its last
//! checkpoint bit-identically.
//!
//! Order within one step: the schedule runs (extraction in `Protocol`, the sample recorder in
//! `Observe`); then the driver writes the rows, checks the stage (criterion, end), starts the
//! next stage, writes snapshots, and last writes a checkpoint. A resumed run restarts right
//! after that point.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::prelude::With;
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::atomic::write_atomic;
use crate::io::series::CsvLog;
use crate::io::vtk::{Array, write_lines_vtp, write_points_vtu, write_pvd};
use crate::observe::sample::{Sample, SampleBuffer, record_samples, sample_world};
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::protocol::extract::{Extraction, FollowTop, extract_particles};
use crate::protocol::fill::random_positions;
use crate::scenario::manifest::{
    Collision, Derived, Manifest, StageReport, Status, code_version, now,
};
use crate::scenario::spec::{Below, OnTimeout, RunSpec, StageSpec};
use crate::schedule::StepSystems;
use crate::simulation::{ParticleState, Simulation, SimulationConfig, SimulationState};
use crate::units::ReducedUnits;
use crate::world::{
    AngularVelocity, Force, Guards, Materials, Particle, ParticleId, Position, Radius, Velocity,
    Wall,
};

/// Version of the checkpoint layout.
pub const CHECKPOINT_VERSION: u32 = 2;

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
}

/// A script criterion: called with the index of the closure and the observables map (with
/// `previous`, the map at the previous check, or `()` at the first); returns whether the
/// stage is done.
pub type Criterion<'a> = dyn FnMut(usize, rhai::Map) -> std::result::Result<bool, String> + 'a;

/// The driver's own state, saved in checkpoints.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct DriverState {
    stage: usize,
    stage_started: bool,
    stage_start_step: u64,
    stage_start_time: f64,
    previous: Option<Sample>,
    h0: Option<(f64, f64)>,
    extraction: Extraction,
    buffer: SampleBuffer,
    series_len: u64,
    removals_len: u64,
    distributions_len: u64,
    snapshots: Vec<(f64, String)>,
    contact_snapshots: Vec<(f64, String)>,
    snap_count: u64,
    last_snapshot_step: Option<u64>,
    reports: Vec<StageReport>,
    wall_time: f64,
    resumed: u32,
    started: String,
    start_step: u64,
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    version: u32,
    spec: String,
    sim: SimulationState,
    driver: DriverState,
}

/// Column names of `series.csv`: SI, then the paper's reduced units (SPEC §3).
pub const SERIES_COLUMNS: [&str; 35] = [
    "time_s",
    "time_star",
    "step",
    "stage",
    "particles",
    "removed",
    "kinetic_energy_J",
    "kinetic_energy_per_particle_mgd",
    "n_k",
    "n_k_peak",
    "z_cm_m",
    "z_cm_d",
    "top_m",
    "top_d",
    "coordination",
    "coordination_walls",
    "contacts",
    "mean_normal_force_N",
    "mean_normal_force_star",
    "phi_centres",
    "phi_volume",
    "coordination_no_rattlers",
    "rattlers",
    "zeta_mean",
    "zeta_gini",
    "zeta_violations",
    "chains",
    "chain_mean_length",
    "chain_mean_intensity_N",
    "chain_mean_intensity_star",
    "chain_gini",
    "max_speed_m_s",
    "max_speed_star",
    "mean_normal_force_mg",
    "zeta_mean_strong",
];

/// Columns of `removals.csv`: one line per extraction event.
pub const REMOVAL_COLUMNS: [&str; 6] = [
    "time_s",
    "time_star",
    "event",
    "candidates",
    "removed",
    "ids",
];

/// Columns of `distributions.csv`: one line per detail row and kind (`normal_force`: f_n / f̄_n
/// with `mean` = f̄_n in N; `zeta`: ζ with `mean` = ⟨ζ⟩; `chain_length`: particles per chain);
/// `counts` holds the bins k = 0, 1, … (each [k w, (k + 1) w), w = `bin_width`), separated by
/// spaces; `overflow` the values above the last bin.
pub const DISTRIBUTION_COLUMNS: [&str; 8] = [
    "time_s",
    "time_star",
    "kind",
    "n",
    "mean",
    "bin_width",
    "overflow",
    "counts",
];

/// The scales of the reduced units and N_K of a run.
#[derive(Debug, Clone, Copy)]
struct Scales {
    units: ReducedUnits,
    mass: f64,
}

impl Scales {
    fn of(spec: &RunSpec, mass: f64) -> Self {
        let g = spec.gravity.length();
        Self {
            units: ReducedUnits {
                diameter: spec.first_diameter().unwrap_or(1e-3),
                density: spec.material.map_or(2500.0, |m| m.density),
                gravity: if g > 0.0 { g } else { crate::units::G },
            },
            mass,
        }
    }

    fn mgd(&self) -> f64 {
        self.mass * self.units.gravity * self.units.diameter
    }

    fn row(&self, s: &Sample, stage: usize, removed: u64) -> Vec<f64> {
        let u = &self.units;
        let n = s.particles.max(1) as f64;
        vec![
            s.time,
            u.time(s.time),
            s.step as f64,
            stage as f64,
            s.particles as f64,
            removed as f64,
            s.kinetic_energy,
            s.kinetic_energy / n / self.mgd(),
            s.n_k as f64,
            s.n_k_peak as f64,
            s.z_cm,
            u.length(s.z_cm),
            s.top,
            u.length(s.top),
            s.coordination,
            s.coordination_walls,
            s.contacts as f64,
            s.mean_normal_force,
            u.force(s.mean_normal_force),
            s.phi_centres,
            s.phi_volume,
            s.coordination_no_rattlers,
            // Counts of the costly observables: NaN on rows that did not measure them.
            if s.detail {
                s.rattlers as f64
            } else {
                f64::NAN
            },
            s.zeta_mean,
            s.zeta_gini,
            s.zeta_violations as f64,
            if s.detail { s.chains as f64 } else { f64::NAN },
            s.chain_mean_length,
            s.chain_mean_intensity,
            u.force(s.chain_mean_intensity),
            s.chain_gini,
            s.max_speed,
            s.max_speed / (u.gravity * u.diameter).sqrt(),
            s.mean_normal_force / (self.mass * u.gravity),
            s.zeta_mean_strong,
        ]
    }
}

/// What a criterion sees: the sample as a script map.
pub fn sample_map(s: &Sample, scales_mgd: f64) -> rhai::Map {
    let mut m = rhai::Map::new();
    let mut put = |k: &str, v: rhai::Dynamic| {
        m.insert(k.into(), v);
    };
    put("time", s.time.into());
    put("step", (s.step as i64).into());
    put("particles", (s.particles as i64).into());
    put("kinetic_energy", s.kinetic_energy.into());
    put(
        "kinetic_energy_per_particle",
        (s.kinetic_energy / s.particles.max(1) as f64).into(),
    );
    put("mgd", scales_mgd.into());
    put("n_k", (s.n_k as i64).into());
    put("n_k_peak", (s.n_k_peak as i64).into());
    put("z_cm", s.z_cm.into());
    put("top", s.top.into());
    put("coordination", s.coordination.into());
    put("coordination_walls", s.coordination_walls.into());
    put("contacts", (s.contacts as i64).into());
    put("mean_normal_force", s.mean_normal_force.into());
    put("phi_centres", s.phi_centres.into());
    put("phi_volume", s.phi_volume.into());
    put(
        "coordination_no_rattlers",
        s.coordination_no_rattlers.into(),
    );
    put("rattlers", (s.rattlers as i64).into());
    put("zeta_mean", s.zeta_mean.into());
    put("zeta_mean_strong", s.zeta_mean_strong.into());
    put("zeta_gini", s.zeta_gini.into());
    put("zeta_violations", (s.zeta_violations as i64).into());
    put("chains", (s.chains as i64).into());
    put("chain_mean_intensity", s.chain_mean_intensity.into());
    put("chain_gini", s.chain_gini.into());
    put("max_speed", s.max_speed.into());
    m
}

fn io(path: &Path, e: impl std::fmt::Display) -> UnjamError {
    UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display()))
}

/// Builds the simulation of `spec` (walls, fills, spheres) on `threads` threads, with the
/// protocol and observer systems installed.
fn build(
    spec: &RunSpec,
    threads: usize,
    with_particles: bool,
) -> Result<(Simulation, Derived, f64)> {
    let (material, contact, mass) = spec.contact()?;
    let dmin = spec.min_diameter().unwrap_or(1e-3);
    // Walls of their own friction are a second material; otherwise they are the spheres'.
    let mut materials = Materials::uniform("spheres", contact);
    let wall_material = match material.wall_contact(mass)? {
        Some(w) => materials.add("walls", w),
        None => 0,
    };
    let config = SimulationConfig {
        dt: spec.dt,
        gravity: spec.gravity,
        skin: spec.skin.unwrap_or(0.1 * dmin),
        threads,
        materials,
        guards: Guards {
            max_overlap_fraction: spec.max_overlap_fraction,
        },
    };
    let mut sim = Simulation::new(config)?;
    for w in &spec.walls {
        sim.add_wall(Wall {
            material: wall_material,
            ..*w
        })?;
    }
    let density = spec.material.map_or(0.0, |m| m.density);
    if with_particles {
        for f in &spec.fills {
            let r = 0.5 * f.diameter;
            let x = random_positions(f.lo, f.hi, f.count, r, f.seed)?;
            sim.spawn_spheres(0, r, density, x.into_iter().map(|x| (x, DVec3::ZERO)))?;
        }
        let mut spins = Vec::new();
        for s in &spec.spheres {
            let id = sim.add_sphere(0, s.position, 0.5 * s.diameter, density, s.velocity)?;
            spins.push((id, s.angular_velocity));
        }
        let w = sim.world_mut();
        let mut q = w.query::<(&ParticleId, &mut AngularVelocity)>();
        for (id, mut ang) in q.iter_mut(w) {
            if let Some((_, s)) = spins.iter().find(|(i, _)| i == id) {
                ang.0 = *s;
            }
        }
    } else {
        // One sphere of each size, far apart: enough for the stability check.
        let mut sizes: Vec<f64> = spec.fills.iter().map(|f| f.diameter).collect();
        sizes.extend(spec.spheres.iter().map(|s| s.diameter));
        for (k, d) in sizes.into_iter().enumerate() {
            let x = DVec3::new(1e3 + k as f64, 1e3, 1e3);
            sim.add_sphere(0, x, 0.5 * d, density, DVec3::ZERO)?;
        }
    }
    let stability = sim.stability();
    let collision = |m_eff: f64| {
        contact.collision(m_eff).map(|c| Collision {
            effective_mass: c.effective_mass,
            collision_time: c.collision_time,
            restitution: c.restitution,
        })
    };
    let derived = Derived {
        contact,
        particle_mass: mass,
        pair: collision(0.5 * mass),
        wall: collision(mass),
        stability_limit: stability.limit,
        stiffest: stability.stiffest,
    };
    if spec.dt >= derived.stability_limit {
        return Err(UnjamError::new(
            ErrorKind::TimeStepTooLarge,
            format!(
                "time step dt = {:e} s is above the stability limit {:.4e} s of the stiffest \
                 contact ({}); use dt < {:.4e} s",
                spec.dt, derived.stability_limit, derived.stiffest, derived.stability_limit
            ),
        ));
    }
    install(&mut sim)?;
    Ok((sim, derived, mass))
}

fn install(sim: &mut Simulation) -> Result<()> {
    sim.world_mut().insert_resource(Extraction::default());
    sim.world_mut().insert_resource(SampleBuffer::default());
    sim.add_systems(StepSystems::Protocol, extract_particles)?;
    sim.add_systems(StepSystems::Observe, record_samples)
}

/// A sample of the state now (outside the schedule).
fn sample_now(sim: &mut Simulation, cuboid: Option<&crate::observe::sample::Cuboid>) -> Sample {
    let g = sim.gravity().length();
    let mut s = sample_world(sim.world_mut(), g, cuboid);
    s.n_k_peak = s.n_k;
    s
}

/// Writes the particles (and contacts) of `sim` as snapshot number `k`.
fn write_snapshot(
    sim: &mut Simulation,
    dir: &Path,
    k: u64,
    contacts: bool,
    force_unit: f64,
) -> Result<(String, Option<String>)> {
    let w = sim.world_mut();
    let mut q = w.query_filtered::<(
        &ParticleId,
        &Position,
        &Velocity,
        &AngularVelocity,
        &Force,
        &Radius,
    ), With<Particle>>();
    let rows: Vec<_> = q
        .iter(w)
        .map(|(id, x, v, a, f, r)| (id.0, x.0, v.0, a.0, f.0, r.0))
        .collect();
    let pairs = w.resource::<ContactStore>();
    let walls = w.resource::<WallContactStore>();
    // Coordination per row: touching particle pairs (the broadphase's row order is the
    // table's order while ids match).
    let mut z = vec![0i32; rows.len()];
    let mut zw = vec![0i32; rows.len()];
    let valid =
        pairs.ids.len() == rows.len() && pairs.ids.iter().zip(&rows).all(|(a, b)| *a == b.0);
    if valid {
        for (k, _) in pairs.touching_states() {
            z[pairs.i[k] as usize] += 1;
            z[pairs.j[k] as usize] += 1;
        }
        for (k, _) in walls.touching_states() {
            zw[walls.row[k] as usize] += 1;
        }
    }
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by_key(|&r| rows[r].0);
    let flat = |f: &dyn Fn(usize) -> DVec3| -> Vec<f64> {
        order.iter().flat_map(|&r| f(r).to_array()).collect()
    };
    let points = flat(&|r| rows[r].1);
    let name = format!("snapshots/particles_{k:06}.vtu");
    write_points_vtu(
        &dir.join(&name),
        &points,
        &[
            Array::I32("id", 1, order.iter().map(|&r| rows[r].0 as i32).collect()),
            Array::F64("radius", 1, order.iter().map(|&r| rows[r].5).collect()),
            Array::F64(
                "diameter",
                1,
                order.iter().map(|&r| 2.0 * rows[r].5).collect(),
            ),
            Array::F64("velocity", 3, flat(&|r| rows[r].2)),
            Array::F64("angular_velocity", 3, flat(&|r| rows[r].3)),
            Array::F64("force", 3, flat(&|r| rows[r].4)),
            Array::I32("coordination", 1, order.iter().map(|&r| z[r]).collect()),
            Array::I32("wall_contacts", 1, order.iter().map(|&r| zw[r]).collect()),
        ],
    )?;
    let mut contact_name = None;
    if contacts && valid {
        // Lines between touching pairs; point indices are positions in id order.
        let mut place = vec![0u32; rows.len()];
        for (p, &r) in order.iter().enumerate() {
            place[r] = p as u32;
        }
        let mut lines = Vec::new();
        let (mut fnorm, mut ftan, mut fstar) = (Vec::new(), Vec::new(), Vec::new());
        for (k, s) in pairs.touching_states() {
            lines.push([place[pairs.i[k] as usize], place[pairs.j[k] as usize]]);
            fnorm.push(s.normal_force);
            ftan.push(s.tangential_force_sq.sqrt());
            fstar.push(s.normal_force / force_unit);
        }
        let cname = format!("snapshots/contacts_{k:06}.vtp");
        write_lines_vtp(
            &dir.join(&cname),
            &points,
            &lines,
            &[
                Array::F64("normal_force", 1, fnorm),
                Array::F64("tangential_force", 1, ftan),
                Array::F64("normal_force_star", 1, fstar),
            ],
        )?;
        contact_name = Some(cname);
    }
    Ok((name, contact_name))
}

/// The open output files of a run.
struct Outputs {
    dir: PathBuf,
    series: Option<CsvLog>,
    removals: Option<CsvLog>,
    distributions: Option<CsvLog>,
}

/// Executes `spec` in `env`; returns the final manifest and, for small systems (≤ 10 000
/// particles), the final particle states in id order.
pub fn execute(
    spec: &RunSpec,
    env: &RunEnv,
    parameters: &BTreeMap<String, String>,
    criteria: &mut Criterion,
) -> Result<(Manifest, Vec<ParticleState>)> {
    let dir = env.out_root.join(&spec.name);
    let spec_text = ron::ser::to_string(spec).map_err(|e| UnjamError::invalid(e.to_string()))?;
    let mut checkpoint: Option<Checkpoint> = None;
    if dir.join("manifest.ron").exists() {
        if !env.resume {
            return Err(UnjamError::new(
                ErrorKind::Io,
                format!(
                    "{}: a run folder of this name exists already; use --resume {} to continue \
                     it, or another --out",
                    dir.display(),
                    env.out_root.display()
                ),
            ));
        }
        let m = Manifest::load(&dir)?;
        if m.status == Status::Finished {
            if !env.quiet {
                eprintln!("[{}] finished earlier: skipped", spec.name);
            }
            return Ok((m, Vec::new()));
        }
        let cp = dir.join("checkpoint.bin");
        if cp.exists() {
            let bytes = std::fs::read(&cp).map_err(|e| io(&cp, e))?;
            let c: Checkpoint = postcard::from_bytes(&bytes)
                .map_err(|e| io(&cp, format!("not a checkpoint: {e}")))?;
            if c.version != CHECKPOINT_VERSION {
                return Err(io(
                    &cp,
                    format!(
                        "checkpoint version {} (expected {CHECKPOINT_VERSION})",
                        c.version
                    ),
                ));
            }
            if c.spec != spec_text {
                return Err(io(
                    &cp,
                    "the script now builds a different run than the one checkpointed (parameters \
                     or script changed); resume with the script and --set values the run was \
                     started with (both are in manifest.ron)",
                ));
            }
            checkpoint = Some(c);
        } else {
            // Killed before its first checkpoint: start it again from scratch.
            std::fs::remove_dir_all(&dir).map_err(|e| io(&dir, e))?;
        }
    }

    let resuming = checkpoint.is_some();
    let (mut sim, derived, mass) = build(spec, env.threads, !resuming)?;
    let scales = Scales::of(spec, mass);
    let mut st;
    let mut out = Outputs {
        dir: dir.clone(),
        series: None,
        removals: None,
        distributions: None,
    };
    let has_extraction = spec
        .stages
        .iter()
        .any(|s| matches!(s, StageSpec::Extract { .. }));
    if let Some(c) = checkpoint {
        sim = Simulation::restore(&c.sim, env.threads)?;
        install(&mut sim)?;
        st = c.driver;
        st.resumed += 1;
        sim.world_mut().insert_resource(st.extraction.clone());
        sim.world_mut().insert_resource(st.buffer.clone());
        for stage in &spec.stages {
            if let StageSpec::Extract {
                below: Below::FractionOfCurrentHeight(f),
                ..
            } = stage
            {
                sim.world_mut().insert_resource(FollowTop(*f));
            }
        }
        if spec.sample.is_some() {
            out.series = Some(CsvLog::resume(
                &dir.join("series.csv"),
                st.series_len,
                &SERIES_COLUMNS,
            )?);
            out.distributions = Some(CsvLog::resume(
                &dir.join("distributions.csv"),
                st.distributions_len,
                &DISTRIBUTION_COLUMNS,
            )?);
        }
        if has_extraction {
            out.removals = Some(CsvLog::resume(
                &dir.join("removals.csv"),
                st.removals_len,
                &REMOVAL_COLUMNS,
            )?);
        }
        if !env.quiet {
            eprintln!(
                "[{}] resuming from the checkpoint at t = {:.4} s (step {})",
                spec.name,
                sim.time(),
                sim.steps()
            );
        }
    } else {
        std::fs::create_dir_all(dir.join("snapshots"))
            .map_err(|e| io(&dir, format!("cannot create the run folder: {e}")))?;
        if let Some(s) = &spec.sample {
            out.series = Some(CsvLog::create(&dir.join("series.csv"), &SERIES_COLUMNS)?);
            out.distributions = Some(CsvLog::create(
                &dir.join("distributions.csv"),
                &DISTRIBUTION_COLUMNS,
            )?);
            sim.world_mut().insert_resource(SampleBuffer {
                every_steps: s.every_steps,
                peak_every_steps: s.peak_every_steps,
                detail_every_steps: s.detail_every_steps,
                cuboid: s.cuboid,
                chains: s.chains,
                ..Default::default()
            });
        }
        if has_extraction {
            out.removals = Some(CsvLog::create(&dir.join("removals.csv"), &REMOVAL_COLUMNS)?);
        }
        st = DriverState {
            stage: 0,
            stage_started: false,
            stage_start_step: 0,
            stage_start_time: 0.0,
            previous: None,
            h0: None,
            extraction: Extraction::default(),
            buffer: SampleBuffer::default(),
            series_len: 0,
            removals_len: 0,
            distributions_len: 0,
            snapshots: Vec::new(),
            contact_snapshots: Vec::new(),
            snap_count: 0,
            last_snapshot_step: None,
            reports: Vec::new(),
            wall_time: 0.0,
            resumed: 0,
            started: now(),
            start_step: 0,
        };
    }
    let mut manifest = Manifest {
        name: spec.name.clone(),
        status: Status::Running,
        script: env.script.clone(),
        parameters: parameters.clone(),
        overrides: env.overrides.clone(),
        spec: spec.clone(),
        derived: derived.clone(),
        contact_now: *sim.materials().pair(0, 0),
        threads: env.threads,
        code_version: code_version(),
        started: st.started.clone(),
        updated: now(),
        steps: sim.steps(),
        time: sim.time(),
        wall_time_s: st.wall_time,
        resumed: st.resumed,
        particles: sim.particle_count(),
        rebuilds: sim.rebuilds(),
        stages: st.reports.clone(),
        state_hash: None,
        profile: Vec::new(),
        files: Vec::new(),
    };
    manifest.save(&dir)?;
    if !env.quiet && !resuming {
        print_header(spec, &derived, sim.particle_count());
    }

    let wall0 = Instant::now();
    let wall_before = st.wall_time;
    let steps0 = sim.steps();
    let planned: u64 = spec.stages.iter().map(|s| s.max_steps()).sum();
    let bar = progress_bar(env, &spec.name, planned);
    bar.set_position(sim.steps().saturating_sub(st.start_step));
    let mut ctx = Ctx {
        spec,
        env,
        scales,
        bar: &bar,
    };
    let result = (|| -> Result<()> {
        if !resuming {
            ctx.after_step(&mut sim, &mut st, &mut out, criteria, &mut manifest, false)?;
        }
        while st.stage < spec.stages.len() {
            sim.step()?;
            if let Some(a) = env.abort_at_step
                && sim.steps() >= a
            {
                return Err(UnjamError::new(
                    ErrorKind::Io,
                    format!("aborted at step {a} (testing hook UNJAM_ABORT_AT_STEP)"),
                ));
            }
            st.wall_time = wall_before + wall0.elapsed().as_secs_f64();
            ctx.after_step(&mut sim, &mut st, &mut out, criteria, &mut manifest, true)?;
            let done = sim.steps() - st.start_step;
            if done.is_multiple_of(64) {
                bar.set_position(done.min(bar.length().unwrap_or(done)));
                let rate = (sim.steps() - steps0) as f64 / wall0.elapsed().as_secs_f64().max(1e-9);
                bar.set_message(format!(
                    "t = {:.4} s | {} | N = {} | {:.0} steps/s",
                    sim.time(),
                    spec.stages.get(st.stage).map_or("done", |s| s.name()),
                    manifest.particles,
                    rate
                ));
            }
        }
        Ok(())
    })();
    bar.finish_and_clear();
    let wall = wall0.elapsed().as_secs_f64();
    manifest.wall_time_s = wall_before + wall;
    manifest.steps = sim.steps();
    manifest.time = sim.time();
    manifest.particles = sim.particle_count();
    manifest.rebuilds = sim.rebuilds();
    manifest.updated = now();
    manifest.stages = st.reports.clone();
    manifest.contact_now = *sim.materials().pair(0, 0);
    manifest.profile = sim
        .profile()
        .totals
        .iter()
        .zip(StepSystems::ALL)
        .map(|(d, s)| (s.name().to_string(), d.as_secs_f64()))
        .collect();
    manifest.files = list_files(&dir);
    match result {
        Err(e) if env.abort_at_step.is_some() && e.message.contains("UNJAM_ABORT_AT_STEP") => {
            return Err(e);
        }
        Err(e) => {
            manifest.status = Status::Failed(e.message.clone());
            if spec.snapshots.is_some() {
                // The state it failed in, for a look in ParaView (best effort).
                let _ = snapshot(&mut sim, &mut st, &out, spec, &scales);
            }
            manifest.save(&dir)?;
            return Err(UnjamError::new(
                e.kind,
                format!(
                    "run `{}` failed at t = {:.6} s (step {}): {}",
                    spec.name,
                    sim.time(),
                    sim.steps(),
                    e.message
                ),
            ));
        }
        Ok(()) => {}
    }
    manifest.status = Status::Finished;
    manifest.state_hash = Some(format!("{:016x}", sim.state_hash()));
    manifest.save(&dir)?;
    let _ = std::fs::remove_file(dir.join("checkpoint.bin"));
    manifest.files = list_files(&dir);
    manifest.save(&dir)?;
    if !env.quiet {
        print_summary(&manifest, &dir, sim.steps() - steps0, wall, env.profile);
    }
    let particles = if manifest.particles <= 10_000 {
        sim.particles()
    } else {
        Vec::new()
    };
    Ok((manifest, particles))
}

fn snapshot(
    sim: &mut Simulation,
    st: &mut DriverState,
    out: &Outputs,
    spec: &RunSpec,
    scales: &Scales,
) -> Result<()> {
    if st.last_snapshot_step == Some(sim.steps()) {
        return Ok(());
    }
    let contacts = spec.snapshots.is_some_and(|s| s.contacts);
    let (p, c) = write_snapshot(
        sim,
        &out.dir,
        st.snap_count,
        contacts,
        scales.units.force_unit(),
    )?;
    st.snap_count += 1;
    st.last_snapshot_step = Some(sim.steps());
    st.snapshots.push((sim.time(), p));
    write_pvd(&out.dir.join("particles.pvd"), &st.snapshots)?;
    if let Some(c) = c {
        st.contact_snapshots.push((sim.time(), c));
        write_pvd(&out.dir.join("contacts.pvd"), &st.contact_snapshots)?;
    }
    Ok(())
}

struct Ctx<'a> {
    spec: &'a RunSpec,
    env: &'a RunEnv,
    scales: Scales,
    bar: &'a ProgressBar,
}

impl Ctx<'_> {
    /// Everything after a step (or at the start): rows, stage logic, snapshots, checkpoint.
    fn after_step(
        &mut self,
        sim: &mut Simulation,
        st: &mut DriverState,
        out: &mut Outputs,
        criteria: &mut Criterion,
        manifest: &mut Manifest,
        stepped: bool,
    ) -> Result<()> {
        let spec = self.spec;
        // Rows of this step.
        let removed = sim.world().resource::<Extraction>().removed;
        let rows = sim
            .resource_mut::<SampleBuffer>()
            .map(|mut b| std::mem::take(&mut b.rows))
            .unwrap_or_default();
        if let Some(series) = out.series.as_mut() {
            if !stepped && let Some(s) = &spec.sample {
                // The state before the first step.
                let first = sample_now(sim, s.cuboid.as_ref());
                series.write_row(&self.scales.row(&first, st.stage, removed))?;
            }
            for r in &rows {
                series.write_row(&self.scales.row(r, st.stage, removed))?;
            }
        }
        let dists = sim
            .resource_mut::<SampleBuffer>()
            .map(|mut b| std::mem::take(&mut b.distributions))
            .unwrap_or_default();
        if let Some(log) = out.distributions.as_mut() {
            for d in &dists {
                let t = self.scales.units.time(d.time);
                for (kind, h) in [
                    ("normal_force", &d.normal_force),
                    ("zeta", &d.zeta),
                    ("chain_length", &d.chain_length),
                ] {
                    let counts: Vec<String> = h.counts.iter().map(|c| c.to_string()).collect();
                    log.write_line(&format!(
                        "{:?},{:?},{kind},{},{:?},{:?},{},{}",
                        d.time,
                        t,
                        h.n,
                        h.mean,
                        h.width,
                        h.overflow,
                        counts.join(" ")
                    ))?;
                }
            }
        }
        let log = sim
            .resource_mut::<Extraction>()
            .map(|mut e| std::mem::take(&mut e.log))
            .unwrap_or_default();
        if let Some(removals) = out.removals.as_mut() {
            for e in &log {
                let ids: Vec<String> = e.ids.iter().map(|i| i.to_string()).collect();
                removals.write_line(&format!(
                    "{},{},{},{},{},{}",
                    e.time,
                    self.scales.units.time(e.time),
                    e.event,
                    e.candidates,
                    e.ids.len(),
                    ids.join(" ")
                ))?;
            }
        }
        // Stage logic: end the current stage(s), start the next.
        while st.stage < spec.stages.len() {
            let stage = &spec.stages[st.stage];
            if !st.stage_started {
                st.stage_started = true;
                st.stage_start_step = sim.steps();
                st.stage_start_time = sim.time();
                st.previous = None;
                self.start_stage(sim, st, stage)?;
            }
            let elapsed = sim.steps() - st.stage_start_step;
            let mut converged = None;
            let ended = match stage {
                StageSpec::Run { steps, .. } | StageSpec::Extract { steps, .. } => {
                    elapsed >= *steps
                }
                StageSpec::SetContact { .. } => true,
                StageSpec::Until {
                    every_steps,
                    max_steps,
                    criterion,
                    on_timeout,
                    name,
                    ..
                } => {
                    let mut end = false;
                    if elapsed > 0 && elapsed.is_multiple_of(*every_steps) {
                        let cuboid = spec.sample.and_then(|s| s.cuboid);
                        let now = sample_now(sim, cuboid.as_ref());
                        let mgd = self.scales.mgd();
                        let mut map = sample_map(&now, mgd);
                        map.insert(
                            "previous".into(),
                            st.previous.as_ref().map_or(rhai::Dynamic::UNIT, |p| {
                                rhai::Dynamic::from_map(sample_map(p, mgd))
                            }),
                        );
                        let ok = criteria(*criterion, map).map_err(|e| {
                            UnjamError::invalid(format!("criterion of stage `{name}`: {e}"))
                        })?;
                        st.previous = Some(now);
                        if ok {
                            converged = Some(true);
                            end = true;
                        }
                    }
                    if !end && elapsed >= *max_steps {
                        if *on_timeout == OnTimeout::Fail {
                            return Err(UnjamError::invalid(format!(
                                "stage `{name}`: criterion not met within max_time = {} s",
                                *max_steps as f64 * spec.dt
                            )));
                        }
                        converged = Some(false);
                        end = true;
                    }
                    end
                }
            };
            if !ended {
                break;
            }
            self.end_stage(sim, st, out, stage, converged)?;
        }
        // Periodic snapshot, then the checkpoint (last: a resume starts right after it).
        if let Some(s) = &spec.snapshots
            && let Some(every) = s.every_steps
            && sim.steps().is_multiple_of(every)
        {
            snapshot(sim, st, out, spec, &self.scales)?;
        }
        if stepped
            && st.stage < spec.stages.len()
            && sim.steps().is_multiple_of(spec.checkpoint_every_steps)
        {
            self.checkpoint(sim, st, out, manifest)?;
        }
        Ok(())
    }

    fn start_stage(
        &mut self,
        sim: &mut Simulation,
        st: &mut DriverState,
        stage: &StageSpec,
    ) -> Result<()> {
        match stage {
            StageSpec::Extract {
                every_steps,
                count,
                below,
                ..
            } => {
                let cuboid = self.spec.sample.and_then(|s| s.cuboid);
                let top = sample_now(sim, cuboid.as_ref()).top;
                let z = match below {
                    Below::FractionOfHeight(f) | Below::FractionOfCurrentHeight(f) => f * top,
                    Below::Height(h) => *h,
                };
                if let Below::FractionOfCurrentHeight(f) = below {
                    sim.world_mut().insert_resource(FollowTop(*f));
                }
                st.h0 = Some((top, z));
                let seed = self.spec.seed;
                sim.world_mut().insert_resource(Extraction {
                    active: true,
                    next_step: st.stage_start_step,
                    every_steps: *every_steps,
                    count: *count,
                    below: z,
                    seed,
                    ..Default::default()
                });
                if !self.env.quiet {
                    self.bar.suspend(|| eprintln!(
                        "[{}] extraction starts at t = {:.4} s: H0 = {:.2} d, candidates below z = {:.2} d",
                        self.spec.name,
                        sim.time(),
                        self.scales.units.length(top),
                        self.scales.units.length(z)
                    ));
                }
            }
            StageSpec::SetContact { change, .. } => {
                // The spheres' self-contact (and the walls', when they are the spheres'
                // material); walls of their own friction keep it.
                let mut m = sim.materials().clone();
                let mut p = *m.pair(0, 0);
                if let Some(f) = change.friction {
                    p.sliding_friction = f;
                }
                if let Some(f) = change.rolling_friction {
                    p.rolling_friction = f;
                }
                m.set_pair(0, 0, p)?;
                sim.set_materials(m)?;
            }
            _ => {}
        }
        Ok(())
    }

    fn end_stage(
        &mut self,
        sim: &mut Simulation,
        st: &mut DriverState,
        out: &mut Outputs,
        stage: &StageSpec,
        converged: Option<bool>,
    ) -> Result<()> {
        let cuboid = self.spec.sample.and_then(|s| s.cuboid);
        let now = sample_now(sim, cuboid.as_ref());
        let mut extraction = None;
        if matches!(stage, StageSpec::Extract { .. }) {
            let ex = sim.world().resource::<Extraction>().clone();
            let (h0, z) = st.h0.unwrap_or((f64::NAN, f64::NAN));
            extraction = Some((h0, z, ex.removed));
            if let Some(mut ex) = sim.resource_mut::<Extraction>() {
                ex.active = false;
            }
            sim.world_mut().remove_resource::<FollowTop>();
        }
        let report = StageReport {
            name: stage.name().to_string(),
            start_time: st.stage_start_time,
            duration: sim.time() - st.stage_start_time,
            steps: sim.steps() - st.stage_start_step,
            converged,
            particles: now.particles,
            top: now.top,
            extraction,
        };
        if converged.is_some() || stage.max_steps() > 0 {
            // Steps the progress bar planned but will not run.
            let unused = stage.max_steps().saturating_sub(report.steps);
            if let Some(len) = self.bar.length() {
                self.bar.set_length(len.saturating_sub(unused));
            }
        }
        if !self.env.quiet {
            let u = &self.scales.units;
            let how = match converged {
                Some(true) => "criterion met",
                Some(false) => "max_time reached, criterion NOT met",
                None => "done",
            };
            self.bar.suspend(|| eprintln!(
                "[{}] {}: {how} after {:.4} s ({} steps); N = {}, top = {:.2} d, Z = {:.2}, KE/N = {:.2e} m g d",
                self.spec.name,
                report.name,
                report.duration,
                report.steps,
                now.particles,
                u.length(now.top),
                now.coordination,
                now.kinetic_energy / now.particles.max(1) as f64 / self.scales.mgd()
            ));
        }
        st.reports.push(report);
        st.stage += 1;
        st.stage_started = false;
        if self.spec.snapshots.is_some_and(|s| s.at_stage_end) {
            snapshot(sim, st, out, self.spec, &self.scales)?;
        }
        Ok(())
    }

    fn checkpoint(
        &mut self,
        sim: &mut Simulation,
        st: &mut DriverState,
        out: &mut Outputs,
        manifest: &mut Manifest,
    ) -> Result<()> {
        if let Some(s) = out.series.as_mut() {
            s.sync()?;
            st.series_len = s.len();
        }
        if let Some(r) = out.removals.as_mut() {
            r.sync()?;
            st.removals_len = r.len();
        }
        if let Some(d) = out.distributions.as_mut() {
            d.sync()?;
            st.distributions_len = d.len();
        }
        st.extraction = sim.world().resource::<Extraction>().clone();
        st.buffer = sim.world().resource::<SampleBuffer>().clone();
        let state = sim.save_state()?;
        let c = Checkpoint {
            version: CHECKPOINT_VERSION,
            spec: ron::ser::to_string(self.spec).map_err(|e| UnjamError::invalid(e.to_string()))?,
            sim: state,
            driver: st.clone(),
        };
        let bytes = postcard::to_stdvec(&c)
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("checkpoint: {e}")))?;
        write_atomic(&out.dir.join("checkpoint.bin"), &bytes)?;
        manifest.steps = sim.steps();
        manifest.time = sim.time();
        manifest.wall_time_s = st.wall_time;
        manifest.particles = sim.particle_count();
        manifest.rebuilds = sim.rebuilds();
        manifest.stages = st.reports.clone();
        manifest.contact_now = *sim.materials().pair(0, 0);
        manifest.updated = now();
        manifest.save(&out.dir)
    }
}

fn progress_bar(env: &RunEnv, name: &str, planned: u64) -> ProgressBar {
    if env.quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(planned), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:28}] {percent:>3}% {msg} | ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("[{name}]"));
    bar
}

fn print_header(spec: &RunSpec, d: &Derived, n: usize) {
    let c = &d.contact;
    eprintln!(
        "[{}] {n} particles, {} walls, dt = {:e} s; contact: k = {} N/m, γ_n = {} N s/m, k_t = {:.6} N/m, \
         γ_t = {:.6e} N s/m, μ_p = {}, k_r = {:.6} N/m, γ_r = {:.6e} N s/m, μ_r = {} (arm {:?})",
        spec.name,
        spec.walls.len(),
        spec.dt,
        c.normal_stiffness,
        c.normal_damping,
        c.tangential_stiffness,
        c.tangential_damping,
        c.sliding_friction,
        c.rolling_stiffness,
        c.rolling_damping,
        c.rolling_friction,
        c.rolling_arm
    );
    for (what, col) in [("particle–particle", d.pair), ("particle–wall", d.wall)] {
        match col {
            Some(c) => eprintln!(
                "[{}]   {what}: t_col = {:.4e} s ({:.1} steps), e = {:.3}",
                spec.name,
                c.collision_time,
                c.collision_time / spec.dt,
                c.restitution
            ),
            None => eprintln!("[{}]   {what}: overdamped (no rebound)", spec.name),
        }
    }
    eprintln!(
        "[{}]   stability limit {:.4e} s ({}); dt is {:.2} of it",
        spec.name,
        d.stability_limit,
        d.stiffest,
        spec.dt / d.stability_limit
    );
}

fn print_summary(m: &Manifest, dir: &Path, steps: u64, wall: f64, profile: bool) {
    let rate = steps as f64 * m.particles.max(1) as f64 / wall.max(1e-9);
    println!("── run {} finished ──", m.name);
    println!(
        "  {} steps to t = {:.4} s in {:.1} s wall ({:.2} M particle-steps/s at the final N = {}), {} neighbour rebuilds",
        steps,
        m.time,
        wall,
        rate / 1e6,
        m.particles,
        m.rebuilds
    );
    for s in &m.stages {
        let extra = match (s.converged, s.extraction) {
            (Some(false), _) => " (criterion not met)".to_string(),
            (_, Some((h0, z, n))) => {
                format!(" (H0 = {h0:.4e} m, candidates z < {z:.4e} m, {n} removed)")
            }
            _ => String::new(),
        };
        println!(
            "  stage {:<14} {:>9.4} s {:>8} steps, N = {}{extra}",
            s.name, s.duration, s.steps, s.particles
        );
    }
    println!("  wrote {}: {}", dir.display(), m.files.join(", "));
    if profile {
        let total: f64 = m.profile.iter().map(|p| p.1).sum();
        println!("  profile (wall time per schedule stage):");
        for (name, t) in &m.profile {
            println!(
                "    {name:<20} {:>9.3} s {:>6.1} %",
                t,
                100.0 * t / total.max(1e-12)
            );
        }
    }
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
