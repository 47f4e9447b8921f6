//! `unjam bench`: times S steps on a settled packing of N spheres with the paper's parameters
//! (protocol §1; built once by filling the 24 d × 24 d box, or a wider one, and settling it to
//! KE < 1e-5 N m g d, then cached), for one or several schedule variants side by side, and reports
//! particle-steps/s, ns per particle-step, rebuilds and the wall time per schedule stage.
//! Reads the cache folder; writes the packing there when it is missing.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::error::{Result, UnjamError};
use crate::schedule::StepSystems;
use crate::simulation::column::Column;
use crate::simulation::settle::SettleCriterion;
use crate::world::ContactParams;

mod report;
mod variant;
pub use report::{MemoryBudget, format_results, peak_rss, reset_peak, resident};
pub use variant::Variant;

/// Replaces the open box's five planes (the floor, then x = 0, x = l, y = 0, y = l, as
/// [`Wall::open_box`](crate::world::Wall::open_box) lays them) by one mesh of the same box,
/// 10 triangles reaching twice the packing's top; the wall contacts start again from no
/// history (the warm-up lets them load).
fn mesh_box(sim: &mut crate::simulation::Simulation) -> Result<()> {
    let walls = sim.walls();
    let (lx, ly) = (walls[2].point.x, walls[4].point.y);
    let top = sim
        .particles()
        .iter()
        .map(|p| p.position.z + p.radius)
        .fold(0.0, f64::max);
    let mesh = crate::world::TriMesh::open_box(lx, ly, 2.0 * top);
    sim.update_wall(0, |w| {
        crate::world::Wall::of_mesh(mesh, glam::DVec3::ZERO, glam::DVec3::Z, w.material)
    })?;
    for k in 1..5 {
        sim.update_wall(k, |w| crate::world::Wall {
            active: false,
            ..*w
        })?;
    }
    Ok(())
}

/// The step of the Hertz–Mindlin packing, s: the Hertz check takes the tangent stiffness at
/// the guard's deepest overlap (25 % of R), which the paper's 1e-5 s does not pass with the
/// matched constants (their limit is 2.8e-6 s, set by the tangential mode).
pub const HERTZ_DT: f64 = 2.5e-6;

/// Hertz–Mindlin constants (ν = 0.25, rolling none) matched to the settled linear packing
/// `sim`: the tangent stiffness 2 E* √(R* δ̄) at the mean overlap δ̄ of its touching pairs
/// (from their normal forces, δ̄ = f̄_n/k) equals the linear k, with the linear law's pair
/// restitution and friction. `radius` is the spheres' radius, `mass` their mass (m).
pub fn hertz_matched(
    sim: &crate::simulation::Simulation,
    radius: f64,
    mass: f64,
) -> Result<ContactParams> {
    let linear = *sim.materials().spheres();
    let store = sim
        .world()
        .resource::<crate::physics::contact::ContactStore>();
    let (sum, count) = store
        .touching_states()
        .fold((0.0, 0usize), |(s, c), (_, st)| {
            (s + st.normal_force.max(0.0), c + 1)
        });
    if count == 0 {
        return Err(UnjamError::invalid(
            "law=hertz: the packing has no contacts",
        ));
    }
    let mean_overlap = sum / count as f64 / linear.normal_stiffness;
    let r_eff = 0.5 * radius;
    let e_star = linear.normal_stiffness / (2.0 * (r_eff * mean_overlap).sqrt());
    // E* = E/(2(1 − ν²)) for two spheres of one material.
    let nu = 0.25;
    let young = 2.0 * (1.0 - nu * nu) * e_star;
    let restitution = linear.collision(0.5 * mass).map_or(0.5, |c| c.restitution);
    ContactParams::hertz_mindlin((young, nu), None, restitution, linear.sliding_friction)
}

/// What to time.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Spheres N.
    pub particles: usize,
    /// Timed steps S.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// μ_p of the packing and the timed steps.
    pub mu: f64,
    /// The variants, timed one after the other from the same packing.
    pub variants: Vec<Variant>,
    /// Where settled packings are cached.
    pub cache: PathBuf,
    /// Timed repetitions per variant (the report gives the fastest and the median).
    pub repeat: usize,
    /// Size spread s of the packing: diameters uniform in [(1 − s) d, (1 + s) d] (0: the
    /// paper's one size).
    pub size_spread: f64,
    /// Lateral box size in diameters (the paper: 24). A wider box holds a larger N in a
    /// column as tall as the paper's: 24 √(N / 30 000) d keeps its height.
    pub width_d: f64,
    /// Blocks per side of a tiled packing (see [`crate::simulation::tile`]); 1 settles the
    /// whole box from its fill. Default [`tiles_for`](crate::simulation::tile::tiles_for) the
    /// width: 1 below 48 d.
    pub tiles: usize,
    /// The ranks this process is one of, when the bench runs over several (`mpirun -np N
    /// unjam bench …`): each timed system is split over them as a scenario's is. The packings
    /// must be cached already (built by one process), so that no rank waits on another's
    /// settle.
    pub ranks: Option<crate::ranks::Ranks>,
}

/// The timing of one variant.
#[derive(Debug, Clone)]
pub struct BenchResult {
    /// The variant.
    pub variant: Variant,
    /// Spheres.
    pub particles: usize,
    /// Wall time per step of each repetition, s (sorted, fastest first).
    pub step_times: Vec<f64>,
    /// Neighbour-list rebuilds in the fastest repetition.
    pub rebuilds: u64,
    /// (stage, ms per step) of the fastest repetition, in step order.
    pub stages: Vec<(&'static str, f64)>,
    /// Candidate pairs and touching pairs at the end.
    pub pairs: (usize, usize),
    /// Where the memory was at the end of the fastest repetition.
    pub memory: MemoryBudget,
    /// Over ranks: the contact stage's work of the busiest rank over the mean, averaged over
    /// the warm-up and timed steps of the fastest repetition (see [`crate::ranks::Balance`]),
    /// and the bytes rank 0 received from the others per timed step.
    pub ranks: Option<(f64, f64)>,
}

impl BenchResult {
    /// The fastest time per step, s.
    pub fn best(&self) -> f64 {
        self.step_times[0]
    }

    /// The median time per step, s.
    pub fn median(&self) -> f64 {
        self.step_times[self.step_times.len() / 2]
    }

    /// Particle-steps per second of the fastest repetition.
    pub fn particle_steps_per_s(&self) -> f64 {
        self.particles as f64 / self.best()
    }
}

/// The paper's column of `particles` spheres with μ_p = `mu` (protocol §1).
pub fn column(particles: usize, mu: f64, threads: usize) -> Column {
    Column {
        particles,
        threads,
        contact: ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(mu, 0.05),
        ..Default::default()
    }
}

/// Where settled packings are cached unless told otherwise: `$UNJAM_CACHE`, else
/// `$XDG_CACHE_HOME/unjam`, else `~/.cache/unjam` — the same folder from any working
/// directory, shared by `unjam bench`, the criterion benches and the examples.
pub fn default_cache() -> PathBuf {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("UNJAM_CACHE")
        .or_else(|| var("XDG_CACHE_HOME").map(|p| p.join("unjam")))
        .or_else(|| var("HOME").map(|p| p.join(".cache/unjam")))
        .unwrap_or_else(|| std::env::temp_dir().join("unjam-cache"))
}

/// The cache file of the settled packing in the paper's box, one size.
pub fn packing_path(cache: &Path, particles: usize, mu: f64) -> PathBuf {
    packing_file(cache, particles, mu, 0.0, Column::default().width_d)
}

/// The cache file of the settled packing with size spread `size_spread` in a box `width_d`
/// diameters wide; each departure from the paper's box and size adds to the name.
pub fn packing_file(
    cache: &Path,
    particles: usize,
    mu: f64,
    size_spread: f64,
    width_d: f64,
) -> PathBuf {
    let mut name = format!("packing-{particles}-mu{mu}");
    if size_spread != 0.0 {
        name += &format!("-spread{size_spread}");
    }
    if width_d != Column::default().width_d {
        name += &format!("-width{width_d}");
    }
    cache.join(name + ".bin")
}

/// The fastest repetition: (s per step, rebuilds, stage times, (pairs, touching), memory).
type Fastest = (
    f64,
    u64,
    Vec<(&'static str, f64)>,
    (usize, usize),
    MemoryBudget,
    Option<(f64, f64)>,
);

/// The width of the column at the paper's height for `particles` spheres, in diameters:
/// 24 √(N / 30 000), to two decimals (the widths the cached packings are named by: 75.89 for
/// 300 000, 138.56 for 1 000 000).
pub fn column_width(particles: usize) -> f64 {
    (24.0 * (particles as f64 / 30_000.0).sqrt() * 100.0).round() / 100.0
}

/// The settled column of `particles` spheres at the paper's height ([`column_width`]),
/// μ_p = 0.5, on `threads` threads: the packing `unjam bench --particles N --width W` times,
/// tiled as it tiles it, from the [`default_cache`] (built there first if missing).
pub fn settled_column(particles: usize, threads: usize) -> Result<crate::Simulation> {
    let width_d = column_width(particles);
    let tiles = crate::simulation::tile::tiles_for(width_d);
    let col = Column {
        width_d,
        ..column(particles, 0.5, threads)
    };
    let cache = default_cache();
    std::fs::create_dir_all(&cache)
        .map_err(|e| UnjamError::invalid(format!("{}: {e}", cache.display())))?;
    let path = bench_packing(&cache, &col, 0.5, tiles);
    let criterion = SettleCriterion {
        max_time: 1.0,
        ..Default::default()
    };
    load_or_build(&col, &path, &criterion, tiles, &mut |_| {})
}

/// The cache file of the packing `unjam bench` times for `col` at μ_p = `mu`: [`packing_file`], named
/// `….tiledK.bin` where it is tiled K × K.
fn bench_packing(cache: &Path, col: &Column, mu: f64, tiles: usize) -> PathBuf {
    let path = packing_file(cache, col.particles, mu, col.size_spread, col.width_d);
    if tiles > 1 {
        path.with_extension(format!("tiled{tiles}.bin"))
    } else {
        path
    }
}

/// The packing of `col` cached at `path`, built there first if missing: tiled `tiles` ×
/// `tiles` where `tiles` > 1, else filled and settled whole (`progress` gets a line every
/// 0.05 s of settling, or per phase of the tiling).
fn load_or_build(
    col: &Column,
    path: &Path,
    criterion: &SettleCriterion,
    tiles: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<crate::Simulation> {
    if tiles > 1 {
        return col.tiled_cached(path, criterion, tiles, progress);
    }
    let t = Instant::now();
    let mut next = 0.05;
    col.settled_cached_reporting(path, criterion, &mut |time, ratio| {
        if time >= next - 1e-9 {
            progress(&format!(
                "  settling: t = {time:.2} s, kinetic energy {ratio:.3e} × the threshold \
                 ({:.0} s so far)",
                t.elapsed().as_secs_f64()
            ));
            next += 0.05;
        }
    })
}

/// Times every variant of `opts`; `progress` gets one line per phase.
pub fn bench(opts: &BenchOptions, progress: &mut dyn FnMut(&str)) -> Result<Vec<BenchResult>> {
    if opts.particles == 0 || opts.steps == 0 || opts.repeat == 0 {
        return Err(UnjamError::invalid(
            "--particles, --steps and --repeat must be at least 1",
        ));
    }
    if !(0.0..=10.0).contains(&opts.mu) {
        return Err(UnjamError::invalid(format!(
            "--mu {}: μ_p must lie in [0, 10]",
            opts.mu
        )));
    }
    if !(0.0..0.6).contains(&opts.size_spread) {
        return Err(UnjamError::invalid(format!(
            "--size-spread {}: must lie in [0, 0.6) (0.5 is a size ratio of 3)",
            opts.size_spread
        )));
    }
    if !(opts.width_d >= 4.0 && opts.width_d <= 1000.0) {
        return Err(UnjamError::invalid(format!(
            "--width {}: the box side must lie in [4, 1000] diameters",
            opts.width_d
        )));
    }
    let col = Column {
        size_spread: opts.size_spread,
        width_d: opts.width_d,
        ..column(opts.particles, opts.mu, opts.threads)
    };
    if opts.tiles == 0 || opts.tiles > 64 {
        return Err(UnjamError::invalid(format!(
            "--tiles {}: use 1 (settle the whole box) to 64 blocks per side",
            opts.tiles
        )));
    }
    let tiles = opts.tiles;
    let path = bench_packing(&opts.cache, &col, opts.mu, tiles);
    std::fs::create_dir_all(&opts.cache)
        .map_err(|e| UnjamError::invalid(format!("{}: {e}", opts.cache.display())))?;
    let criterion = SettleCriterion {
        max_time: 1.0,
        ..Default::default()
    };
    // Under ranks, every rank loads the cached packings; none builds one.
    let need_cached = |p: &Path| match &opts.ranks {
        Some(r) if !p.exists() => Err(UnjamError::invalid(format!(
            "{}: not cached; over {} ranks the bench only loads packings: build it first with \
             one process (the same `unjam bench` command without mpirun)",
            p.display(),
            r.size()
        ))),
        _ => Ok(()),
    };
    need_cached(&path)?;
    if !path.exists() {
        progress(&format!(
            "building the settled packing of {} spheres (once; cached in {})",
            opts.particles,
            path.display()
        ));
    }
    let t = Instant::now();
    let mut ready = load_or_build(&col, &path, &criterion, tiles, progress)?;
    let s = crate::simulation::tile::summary(&mut ready, col.diameter, col.width_d);
    drop(ready);
    progress(&format!(
        "packing ready in {:.1} s: {} spheres, φ = {:.4} inside x, y ∈ [2 d, W − 2 d], z ∈ \
         [2 d, 25 d], Z = {:.3}",
        t.elapsed().as_secs_f64(),
        s.particles,
        s.phi,
        s.z
    ));
    let load_main = || load_or_build(&col, &path, &criterion, tiles, &mut |_| {});
    // `law=hertz` and `rolling=none` time packings settled with their own laws (cached
    // beside the linear one): the linear packing is not at rest under another law.
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let settle_own = |contact: ContactParams,
                      dt: f64,
                      name: &str,
                      suffix: &str,
                      progress: &mut dyn FnMut(&str)| {
        let own = Column {
            contact,
            dt,
            ..col.clone()
        };
        let own_path = path.with_file_name(format!("{stem}-{suffix}.bin"));
        need_cached(&own_path)?;
        if !own_path.exists() {
            progress(&format!(
                "building the {name} packing (Δt = {dt:e} s; once, cached in {})",
                own_path.display()
            ));
        }
        let t = Instant::now();
        drop(own.settled_cached(&own_path, &criterion)?);
        progress(&format!(
            "{name} packing ready in {:.1} s",
            t.elapsed().as_secs_f64()
        ));
        Ok::<_, UnjamError>((own, own_path))
    };
    let hertz = match opts.variants.iter().any(|v| v.hertz) {
        false => None,
        true => {
            let linear = load_main()?;
            let m = col.density * std::f64::consts::PI * col.diameter.powi(3) / 6.0;
            let contact = hertz_matched(&linear, 0.5 * col.diameter, m)?;
            // E = 2 (1 − ν²) E* for the one material (ν = 0.25): what another code is given.
            progress(&format!(
                "Hertz–Mindlin constants: E* = {:.6e} Pa (E = {:.6e} Pa, ν = 0.25), G* = {:.6e} \
                 Pa, e = {:.4}, μ_p = {}, Δt = {HERTZ_DT:e} s (E* matched to k at the mean \
                 overlap)",
                contact.contact_modulus,
                2.0 * (1.0 - 0.0625) * contact.contact_modulus,
                contact.contact_shear_modulus,
                contact.restitution,
                contact.sliding_friction
            ));
            Some(settle_own(
                contact,
                HERTZ_DT,
                "Hertz–Mindlin",
                "hertz",
                progress,
            )?)
        }
    };
    let sliding = match opts.variants.iter().any(|v| v.no_rolling && !v.hertz) {
        false => None,
        true => {
            let mut contact = col.contact;
            contact.model.rolling = crate::world::RollingLaw::None;
            Some(settle_own(
                contact,
                col.dt,
                "linear law without rolling resistance",
                "sliding",
                progress,
            )?)
        }
    };
    // Rounds of every variant once, so that the machine's drift falls on all alike.
    let nv = opts.variants.len();
    let mut all_times: Vec<Vec<f64>> = vec![Vec::new(); nv];
    let mut all_best: Vec<Option<Fastest>> = (0..nv).map(|_| None).collect();
    for _ in 0..opts.repeat {
        for (vi, v) in opts.variants.iter().enumerate() {
            let (times, best) = (&mut all_times[vi], &mut all_best[vi]);
            let own = match (v.hertz, v.no_rolling) {
                (true, _) => hertz.as_ref(),
                (false, true) => sliding.as_ref(),
                (false, false) => None,
            };
            let mut sim = match own {
                Some((own, own_path)) => own.settled_cached(own_path, &criterion)?,
                None => load_main()?,
            };
            if let Some(dt) = v.dt {
                let mut clock = sim.world_mut().resource_mut::<crate::world::SimClock>();
                (clock.dt, clock.history_dt) = (dt, dt);
            }
            // Over ranks, through a transport that counts the bytes this rank receives.
            let counted = opts.ranks.as_ref().map(|r| {
                let c = Arc::new(crate::ranks::Counted::new(r.transport.clone()));
                sim.world_mut()
                    .insert_resource(crate::ranks::Ranks::new(c.clone()));
                c
            });
            // The peak from here on is the run's, not the packing's load.
            reset_peak();
            sim.set_executor(v.executor)?;
            sim.set_skin(v.skin_d * col.diameter)?;
            sim.set_contact_kernel(v.kernel);
            if v.mesh_walls {
                mesh_box(&mut sim)?;
            }
            {
                let mut list = sim
                    .world_mut()
                    .resource_mut::<crate::physics::broadphase::NeighborList>();
                list.rebuild_every_step = v.rebuild_every_step;
                // (`set_skin` above has already asked for the rebuild that applies it.)
                list.cell_order = v.cell_order;
            }
            // Warm-up: the list is rebuilt with this skin (the springs come loaded from the
            // cache, as the settle left them).
            sim.run(200)?;
            sim.reset_profile();
            let r0 = sim.rebuilds();
            if let Some(c) = &counted {
                // Every rank starts the clock together.
                crate::ranks::Transport::barrier(c.as_ref());
            }
            let bytes0 = counted.as_ref().map_or(0, |c| c.received());
            let t = Instant::now();
            sim.run(opts.steps)?;
            let per_step = t.elapsed().as_secs_f64() / opts.steps as f64;
            let received = counted
                .as_ref()
                .map(|c| (c.received() - bytes0) as f64 / opts.steps as f64);
            // The pair history other ranks hold, for the pair counts below.
            sim.share_contacts();
            times.push(per_step);
            if best.as_ref().is_none_or(|b| per_step < b.0) {
                let p = sim.profile();
                let stages = StepSystems::ALL
                    .iter()
                    .enumerate()
                    .map(|(i, s)| {
                        (
                            s.name(),
                            p.totals[i].as_secs_f64() / opts.steps as f64 * 1e3,
                        )
                    })
                    .collect();
                let store = sim
                    .world()
                    .resource::<crate::physics::contact::ContactStore>();
                let pairs = (store.len(), store.touching_count());
                *best = Some((
                    per_step,
                    sim.rebuilds() - r0,
                    stages,
                    pairs,
                    MemoryBudget::of(&mut sim),
                    sim.world()
                        .get_resource::<crate::ranks::Ranks>()
                        .map(|r| r.balance.mean())
                        .zip(received),
                ));
            }
        }
    }
    let mut out = Vec::new();
    for ((v, mut times), best) in opts.variants.iter().zip(all_times).zip(all_best) {
        times.sort_by(f64::total_cmp);
        let (_, rebuilds, stages, pairs, memory, ranks) = best.expect("repeat ≥ 1");
        let r = BenchResult {
            variant: *v,
            particles: opts.particles,
            step_times: times,
            rebuilds,
            stages,
            pairs,
            memory,
            ranks,
        };
        progress(&format!(
            "{}: {:.3} ms/step, {:.2} M particle-steps/s",
            v.label(),
            r.best() * 1e3,
            r.particle_steps_per_s() / 1e6
        ));
        out.push(r);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_names_keep_the_caches_already_built() {
        let c = Path::new("/c");
        let name = |p: PathBuf| p.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(
            name(packing_path(c, 30_000, 0.5)),
            "packing-30000-mu0.5.bin"
        );
        let spread = packing_file(c, 30_000, 0.5, 0.2, 24.0);
        assert_eq!(name(spread), "packing-30000-mu0.5-spread0.2.bin");
        let wide = packing_file(c, 300_000, 0.5, 0.0, 76.0);
        assert_eq!(name(wide), "packing-300000-mu0.5-width76.bin");
    }
}
