//! The functions a scenario script calls (documented with examples in
//! `scenarios/README.md`). Each builder call checks its options at once, so a bad value is
//! reported at its own line; `run.execute()` hands the plan to the [run layer](crate::run).

use std::sync::{Arc, Mutex};

use glam::DVec3;
use rhai::{Dynamic, Engine, FnPtr, Map, NativeCallContext};

use crate::observe::region::Cuboid;
use crate::observe::sample::ChainCriterion;
use crate::protocol::fill::fill_height;
use crate::protocol::place::Placed;
use crate::run::plan::{
    Below, ContactChange, FillSpec, OnTimeout, RunSpec, SampleSpec, SnapshotSpec, SphereSpec,
    StageSpec,
};
use crate::scenario::checks::{inside_box, material_pair, species_of};
use crate::scenario::options::{Opts, Required, ScriptResult, fail};
use crate::scenario::{Session, results};
use crate::simulation::ParticleState;
use crate::units::{fmt_number, fmt_vec};
use crate::world::Wall;

/// What a script holds as `let run = new_run("name")`.
#[derive(Clone)]
pub struct RunHandle(Arc<Mutex<RunBuilder>>);

/// The plan being built, and what execution left behind.
pub struct RunBuilder {
    pub(crate) spec: RunSpec,
    pub(crate) criteria: Vec<FnPtr>,
    pub(crate) executed: bool,
    /// What the session checks when the script ends (shared with it): whether the plan has
    /// stages ([`PLANNED`]) and whether it was executed or its initial state hashed
    /// ([`USED`]). A run planned and never used is an error at its `new_run`.
    pub(crate) usage: Arc<std::sync::atomic::AtomicU8>,
    /// The final particles, or why there are none.
    pub(crate) particles: Result<Vec<ParticleState>, crate::run::NoParticles>,
    /// The walls and spheres declared so far, so that each placement is checked at its line.
    pub(crate) placed: Placed,
}

/// [`RunBuilder::usage`]: the plan has a stage.
pub(crate) const PLANNED: u8 = 1;
/// [`RunBuilder::usage`]: the plan was executed, or its initial state hashed.
pub(crate) const USED: u8 = 2;

impl RunBuilder {
    /// Whether `execute` has run this plan.
    pub(crate) fn is_executed(&self) -> bool {
        self.executed
    }

    /// Notes `flag` ([`PLANNED`], [`USED`]) in the usage the session reads.
    pub(crate) fn note(&self, flag: u8) {
        self.usage
            .fetch_or(flag, std::sync::atomic::Ordering::Relaxed);
    }
}

impl RunHandle {
    pub(crate) fn with<T>(
        &self,
        f: impl FnOnce(&mut RunBuilder) -> ScriptResult<T>,
    ) -> ScriptResult<T> {
        let mut b = self
            .0
            .lock()
            .map_err(|_| "run handle poisoned".to_string())?;
        f(&mut b)
    }

    pub(crate) fn building<T>(
        &self,
        function: &str,
        f: impl FnOnce(&mut RunBuilder) -> ScriptResult<T>,
    ) -> ScriptResult<T> {
        self.with(|b| {
            if b.is_executed() {
                return fail(
                    function,
                    format!("run `{}` was executed already; make a new_run", b.spec.name),
                );
            }
            let out = f(b)?;
            if !b.spec.stages.is_empty() {
                b.note(PLANNED);
            }
            Ok(out)
        })
    }
}

pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name != "."
        && name != ".."
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
}

/// Registers the scenario API on `engine`.
pub fn register(engine: &mut Engine, session: Arc<Session>) {
    engine.register_type_with_name::<RunHandle>("Run");

    let s = session.clone();
    engine.register_fn(
        "param",
        move |name: &str, default: Dynamic| -> ScriptResult<Dynamic> { s.param(name, default) },
    );

    let new_run = {
        let s = session.clone();
        move |ctx: NativeCallContext, name: &str, options: Map| -> ScriptResult<RunHandle> {
            if !valid_name(name) {
                return fail(
                    "new_run",
                    format!(
                        "run name `{name}` must be 1–100 letters, digits, `.`, `_` or `-` (it names a folder)"
                    ),
                );
            }
            s.claim_name(name)?;
            let o = Opts::new(
                "new_run",
                options,
                &["dt", "gravity", "skin", "seed", "max_overlap_fraction"],
            )?;
            let mut spec = RunSpec::new(name);
            if let Some(dt) = o.positive("dt", "s")? {
                spec.dt = dt;
            }
            if o.is_array("gravity") {
                // A vector, m/s²: a wrong one is named as a vector, not as a number.
                spec.gravity = o.vec3("gravity")?.unwrap_or(spec.gravity);
            } else if o.has("gravity") {
                spec.gravity =
                    DVec3::new(0.0, 0.0, -o.non_negative("gravity", "m/s²")?.unwrap_or(0.0));
            }
            spec.skin = o.positive("skin", "m")?;
            if let Some(seed) = o.count("seed")? {
                spec.seed = seed;
            }
            if let Some(f) = o.positive("max_overlap_fraction", "")? {
                if f > 1.0 {
                    return fail(
                        "new_run",
                        format!(
                            "`max_overlap_fraction` = {f} must be at most 1: the guard stops a \
                             run whose overlap reaches this fraction of a radius, and an overlap \
                             of a whole radius is a blow-up already (beyond 2 the guard could \
                             never act)"
                        ),
                    );
                }
                spec.max_overlap_fraction = f;
            }
            let run = Arc::new(Mutex::new(RunBuilder {
                spec,
                criteria: Vec::new(),
                executed: false,
                usage: Default::default(),
                particles: Ok(Vec::new()),
                placed: Placed::new(),
            }));
            let usage = run.lock().map(|b| b.usage.clone()).ok();
            if let Some(usage) = usage {
                s.note_built(
                    name,
                    usage,
                    ctx.call_source().map(str::to_string),
                    ctx.call_position(),
                );
            }
            Ok(RunHandle(run))
        }
    };
    let nr = new_run.clone();
    engine.register_fn("new_run", move |ctx: NativeCallContext, name: &str| {
        nr(ctx, name, Map::new())
    });
    engine.register_fn("new_run", new_run);

    engine.register_get("name", |r: &mut RunHandle| -> ScriptResult<String> {
        r.with(|b| Ok(b.spec.name.clone()))
    });
    engine.register_get("dt", |r: &mut RunHandle| -> ScriptResult<f64> {
        r.with(|b| Ok(b.spec.dt))
    });

    engine.register_fn(
        "open_box",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new("open_box", options, &["width", "depth", "material"])?;
            let w = o
                .positive("width", "m")?
                .or_missing("open_box", "missing `width` (m)")?;
            let d = o.positive("depth", "m")?.unwrap_or(w);
            r.building("open_box", |b| {
                let material = species_of(&o, &b.spec, "material")?;
                for wall in Wall::open_box(w, d, material) {
                    b.placed
                        .add_wall(wall)
                        .map_err(|e| format!("open_box: {}", e.message))?;
                    b.spec.walls.push(wall);
                }
                Ok(())
            })
        },
    );

    engine.register_fn("fill", |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
        let o = Opts::new("fill", options, &["count", "diameter", "lo", "hi", "seed", "fill_fraction", "species"])?;
        let count = o.count("count")?.or_missing("fill", "missing `count`")? as usize;
        if count == 0 {
            return fail("fill", "`count` = 0 places no sphere: give at least 1");
        }
        crate::run::build::check_memory(count).map_err(|e| format!("fill: {}", e.message))?;
        let dist = crate::scenario::sizes::diameter(&o)?;
        let seed_given = o.count("seed")?;
        r.building("fill", |b| {
            let species = species_of(&o, &b.spec, "species")?;
            let seed = seed_given.unwrap_or(b.spec.seed);
            let diameters = dist.draw(count, seed).map_err(|e| format!("fill: {}", e.message))?;
            // The number mean (the run's d when several sizes) and the diameter of the mean
            // volume (for the region's packing fraction).
            let d_mean = if count == 0 { dist.max() } else { crate::protocol::sizes::mean(&diameters) };
            // (One size: exactly that diameter, not the cube root of its cube, so that a
            // one-size fill's region, and the paper's, keep their bits.)
            let d = if count == 0 || dist.min() == dist.max() {
                dist.max()
            } else {
                (diameters.iter().map(|d| d.powi(3)).sum::<f64>() / count as f64).cbrt()
            };
            // Default region: the box footprint (from its walls), height from fill_fraction.
            let lo = o.vec3("lo")?.unwrap_or(DVec3::ZERO);
            let hi = match o.vec3("hi")? {
                Some(h) => h,
                None => {
                    let (mut lx, mut ly) = (f64::NAN, f64::NAN);
                    for w in &b.spec.walls {
                        if w.normal.x < -0.5 { lx = w.point.x; }
                        if w.normal.y < -0.5 { ly = w.point.y; }
                    }
                    if !(lx.is_finite() && ly.is_finite()) {
                        return fail("fill", "give `lo` and `hi` (m), or call open_box first");
                    }
                    let phi = o.positive("fill_fraction", "")?.unwrap_or(0.25);
                    if phi >= 0.38 {
                        return fail("fill", format!("`fill_fraction` = {phi}: random addition jams near 0.38"));
                    }
                    DVec3::new(lx, ly, fill_height(count, d, lx, ly, phi).max(2.0 * dist.max()))
                }
            };
            let region = format!("{}–{} m", fmt_vec(lo), fmt_vec(hi));
            if (hi - lo).cmple(DVec3::splat(dist.max())).any() {
                return fail("fill", format!("region {region} is smaller than one sphere of diameter {} m", fmt_number(dist.max())));
            }
            let phi = count as f64 * std::f64::consts::PI * d.powi(3) / 6.0 / (hi - lo).element_product();
            if phi > 0.38 {
                return fail("fill", format!("{count} spheres of diameter {} m fill {phi:.3} of the region {region}; random addition jams near 0.38: enlarge the region", fmt_number(d)));
            }
            if let Some(p) = &b.spec.periodic {
                inside_box(p, lo, hi).map_err(|e| format!("fill: {e}"))?;
            }
            // Placed now (and again, identically, when the run is built), so that a fill
            // with no room left among the walls and spheres already there fails here.
            let radii: Vec<f64> = diameters.iter().map(|d| 0.5 * d).collect();
            // The shared rule of a placing region first, which names the wall in the way.
            b.placed
                .check_room("fill: the region", lo, hi, 0.5 * dist.min())
                .map_err(|e| e.message)?;
            let centres = b.placed.add_fill(lo, hi, &radii, seed).map_err(|e| e.message)?;
            if let Some(k) = b
                .spec
                .outflows
                .iter()
                .position(|f| centres.iter().all(|x| f.region.has_left(*x)))
            {
                return fail(
                    "fill",
                    format!(
                        "every sphere of this fill lies where outflow #{} deletes them: they \
                         would leave at its first check",
                        k + 1
                    ),
                );
            }
            let (diameter, sizes) = match &dist {
                crate::protocol::sizes::SizeDistribution::Mono(d) => (*d, None),
                other => (d_mean, Some(other.clone())),
            };
            b.spec.fills.push(FillSpec { count, diameter, lo, hi, seed, sizes, species });
            b.spec.check_periodic_cells().map_err(|e| format!("fill: {}", e.message))?;
            Ok(())
        })
    });

    engine.register_fn(
        "sphere",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "sphere",
                options,
                &[
                    "position",
                    "velocity",
                    "angular_velocity",
                    "diameter",
                    "species",
                ],
            )?;
            let mut s = SphereSpec {
                position: o
                    .vec3("position")?
                    .or_missing("sphere", "missing `position` [x, y, z] (m)")?,
                velocity: o.vec3("velocity")?.unwrap_or(DVec3::ZERO),
                angular_velocity: o.vec3("angular_velocity")?.unwrap_or(DVec3::ZERO),
                diameter: o
                    .positive("diameter", "m")?
                    .or_missing("sphere", "missing `diameter` (m)")?,
                species: 0,
            };
            r.building("sphere", |b| {
                s.species = species_of(&o, &b.spec, "species")?;
                if let Some(p) = &b.spec.periodic {
                    let r = DVec3::splat(0.5 * s.diameter);
                    inside_box(p, s.position - r, s.position + r)
                        .map_err(|e| format!("sphere: {e}"))?;
                }
                b.placed
                    .add_sphere(s.position, 0.5 * s.diameter)
                    .map_err(|e| format!("sphere: {}", e.message))?;
                b.spec.spheres.push(s);
                b.spec
                    .check_periodic_cells()
                    .map_err(|e| format!("sphere: {}", e.message))?;
                Ok(())
            })
        },
    );

    engine.register_fn(
        "sample",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "sample",
                options,
                &[
                    "every",
                    "every_steps",
                    "peak_every",
                    "peak_every_steps",
                    "detail_every",
                    "detail_every_steps",
                    "phi_region",
                    "chains",
                ],
            )?;
            r.building("sample", |b| {
                if b.spec.sample.is_some() {
                    return fail(
                        "sample",
                        "this run samples already: call `sample` once, with every option",
                    );
                }
                let chains = match o.string("chains")?.as_deref() {
                    None | Some("paper") => ChainCriterion::Paper,
                    Some("paper_particle_mean") => ChainCriterion::PaperParticleMean,
                    Some("peters") => ChainCriterion::Peters,
                    Some(other) => {
                        return fail(
                            "sample",
                            format!("`chains` = \"{other}\": use \"paper\" (protocol §4), \"paper_particle_mean\" (its threshold as the mean over particles) or \"peters\" (Peters et al. 2005)"),
                        );
                    }
                };
                let dt = b.spec.dt;
                let every = o
                    .steps("every", "every_steps", dt)?
                    .or_missing("sample", "give `every` (s) or `every_steps`")?;
                let peak = o.steps("peak_every", "peak_every_steps", dt)?.unwrap_or(0);
                let detail = o
                    .steps("detail_every", "detail_every_steps", dt)?
                    .unwrap_or(0);
                let cuboid = match o.map("phi_region")? {
                    None => None,
                    Some(m) => {
                        let c = Opts::new("sample.phi_region", m, &["lo", "hi"])?;
                        let lo = c
                            .vec3("lo")?
                            .or_missing("sample", "phi_region needs `lo` [x, y, z] (m)")?;
                        let hi = c
                            .vec3("hi")?
                            .or_missing("sample", "phi_region needs `hi` [x, y, z] (m)")?;
                        if hi.cmple(lo).any() {
                            return fail(
                                "sample",
                                format!("phi_region: hi {} must exceed lo {}", fmt_vec(hi), fmt_vec(lo)),
                            );
                        }
                        Some(Cuboid { lo, hi })
                    }
                };
                b.spec.sample = Some(SampleSpec {
                    every_steps: every,
                    peak_every_steps: peak,
                    detail_every_steps: detail,
                    cuboid,
                    chains,
                });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "snapshots",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "snapshots",
                options,
                &["every", "every_steps", "at_stage_end", "contacts"],
            )?;
            r.building("snapshots", |b| {
                let every = o.steps("every", "every_steps", b.spec.dt)?;
                b.spec.snapshots = Some(SnapshotSpec {
                    every_steps: every,
                    at_stage_end: o.bool("at_stage_end")?.unwrap_or(true),
                    contacts: o.bool("contacts")?.unwrap_or(true),
                });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "checkpoints",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new("checkpoints", options, &["every", "every_steps"])?;
            r.building("checkpoints", |b| {
                b.spec.checkpoint_every_steps = o
                    .steps("every", "every_steps", b.spec.dt)?
                    .or_missing("checkpoints", "give `every` (s) or `every_steps`")?;
                Ok(())
            })
        },
    );

    engine.register_fn(
        "run_for",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new("run_for", options, &["name", "time", "steps"])?;
            r.building("run_for", |b| {
                let steps = o
                    .steps("time", "steps", b.spec.dt)?
                    .or_missing("run_for", "give `time` (s) or `steps`")?;
                let name = o
                    .string("name")?
                    .unwrap_or_else(|| format!("run{}", b.spec.stages.len()));
                b.spec.stages.push(StageSpec::Run { name, steps });
                Ok(())
            })
        },
    );

    engine.register_fn("run_until", |ctx: NativeCallContext, r: &mut RunHandle, options: Map| -> ScriptResult<()> {
        let o = Opts::new("run_until", options, &["name", "criterion", "check_every", "check_every_steps", "max_time", "on_timeout"])?;
        let f = o.fn_ptr("criterion")?.or_missing("run_until", "missing `criterion`: a function of the observables, e.g. |o| o.kinetic_energy < 1e-9")?;
        let at = format!("{}", ctx.call_position());
        r.building("run_until", |b| {
            let dt = b.spec.dt;
            let every = o.steps("check_every", "check_every_steps", dt)?.or_missing("run_until", "give `check_every` (s) or `check_every_steps`")?;
            let max = o.positive("max_time", "s")?.or_missing("run_until", "missing `max_time` (s): the longest the stage may run")?;
            if every as f64 * dt > max * (1.0 + 1e-12) {
                return fail("run_until", format!("`check_every` = {} s is longer than `max_time` = {} s: the criterion would never be checked", fmt_number(every as f64 * dt), fmt_number(max)));
            }
            let on_timeout = match o.string("on_timeout")?.as_deref() {
                None | Some("continue") => OnTimeout::Continue,
                Some("fail") => OnTimeout::Fail,
                Some(x) => return fail("run_until", format!("`on_timeout` = \"{x}\": expected \"continue\" or \"fail\"")),
            };
            let name = o.string("name")?.unwrap_or_else(|| format!("until{}", b.spec.stages.len()));
            b.criteria.push(f);
            b.spec.stages.push(StageSpec::Until {
                name,
                every_steps: every,
                max_steps: (max / dt).round().max(1.0) as u64,
                criterion: b.criteria.len() - 1,
                criterion_at: at,
                on_timeout,
            });
            Ok(())
        })
    });

    engine.register_fn(
        "extract",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "extract",
                options,
                &[
                    "name",
                    "every",
                    "every_steps",
                    "count",
                    "below_fraction",
                    "of_height",
                    "below",
                    "duration",
                    "when_short",
                ],
            )?;
            r.building("extract", |b| {
                let dt = b.spec.dt;
                let every = o
                    .steps("every", "every_steps", dt)?
                    .or_missing("extract", "give `every` (s) or `every_steps`")?;
                let count = o
                    .count("count")?
                    .or_missing("extract", "missing `count` (particles per event)")?
                    as usize;
                if count == 0 {
                    return fail("extract", "`count` = 0 removes nothing: give at least 1");
                }
                // `of_height` is checked whether or not `below_fraction` is given (the
                // default fraction is 1/2), and refused beside a height in metres.
                let current = match o.string("of_height")?.as_deref() {
                    None => None,
                    Some("initial") => Some(false),
                    Some("current") => Some(true),
                    Some(other) => {
                        return fail(
                            "extract",
                            format!(
                                "`of_height` = \"{other}\": expected \"initial\" (H0, \
                                 measured when extraction starts) or \"current\" \
                                 (re-measured at every event)"
                            ),
                        );
                    }
                };
                let below = match (o.f64("below_fraction")?, o.positive("below", "m")?) {
                    (Some(_), Some(_)) => {
                        return fail(
                            "extract",
                            "give `below_fraction` (of H0) or `below` (m), not both",
                        );
                    }
                    (None, Some(_)) if current.is_some() => {
                        return fail(
                            "extract",
                            "`of_height` applies to `below_fraction`, not to `below` (m)",
                        );
                    }
                    (Some(f), None) if !(f > 0.0 && f <= 1.0) => {
                        return fail(
                            "extract",
                            format!("`below_fraction` = {f} must lie in (0, 1]"),
                        );
                    }
                    (None, Some(h)) => Below::Height(h),
                    (f, None) => {
                        let f = f.unwrap_or(0.5);
                        if current == Some(true) {
                            Below::FractionOfCurrentHeight(f)
                        } else {
                            Below::FractionOfHeight(f)
                        }
                    }
                };
                let duration = o
                    .positive("duration", "s")?
                    .or_missing("extract", "missing `duration` (s)")?;
                let name = o.string("name")?.unwrap_or_else(|| "extract".to_string());
                let take_all_when_short = match o.string("when_short")?.as_deref() {
                    None | Some("fail") => false,
                    Some("take_all") => true,
                    Some(other) => {
                        return fail(
                            "extract",
                            format!(
                                "`when_short` = \"{other}\": expected \"fail\" (stop the run when an \
                                 event finds fewer candidates than `count`, the default) or \
                                 \"take_all\" (remove them all, recorded in removals.csv)"
                            ),
                        );
                    }
                };
                b.spec.stages.push(StageSpec::Extract {
                    name,
                    every_steps: every,
                    count,
                    below,
                    steps: (duration / dt).round() as u64,
                    take_all_when_short,
                });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "set_contact",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "set_contact",
                options,
                &["name", "friction", "rolling_friction", "materials"],
            )?;
            let mut change = ContactChange {
                friction: o.non_negative("friction", "")?,
                rolling_friction: o.non_negative("rolling_friction", "")?,
                pair: None,
            };
            r.building("set_contact", |b| {
                if b.spec.material.is_none() {
                    return fail("set_contact", "call material first");
                }
                change.pair = material_pair(&o, &b.spec)?;
                if change.pair.is_none() && !b.spec.species.is_empty() {
                    return fail(
                        "set_contact",
                        format!(
                            "this run has {} materials: name the pair with `materials: [\"a\", \"b\"]`",
                            b.spec.species.len() + 1
                        ),
                    );
                }
                let name = o
                    .string("name")?
                    .unwrap_or_else(|| format!("set_contact{}", b.spec.stages.len()));
                b.spec.stages.push(StageSpec::SetContact { name, change });
                Ok(())
            })
        },
    );

    results::register(engine, session);
}
