//! The script verbs of materials: `material` (the run's first material, then further
//! species of spheres or materials of walls, each with a `name`), `pair` (the constants of one
//! pair of materials where the mixing rule is not wanted), and the `species` / `material`
//! options that the placing verbs and `set_contact` read. Each checks its options at its line
//! and adds to the plan being built.

use rhai::{Engine, Map};

use crate::run::material_spec::CohesionSpec;
use crate::run::plan::{MaterialSpec, NormalSpec, PairSpec, SpeciesSpec};
use crate::scenario::api::RunHandle;
use crate::scenario::checks::material_pair;
use crate::scenario::options::{Opts, Required, ScriptResult, fail};
use crate::scenario::own_parts;
use crate::world::contact_model::parse_part;
use crate::world::contact_part::{MAX_PARAMETERS, PartKind};
use crate::world::{CohesionLaw, NormalLaw, RollingArm, RollingLaw, TangentialLaw, TwistingLaw};

/// The cohesion laws' options, each with its law and unit (`material` and `pair`).
const COHESION: [(&str, CohesionLaw, &str); 4] = [
    ("cohesion_energy_density", CohesionLaw::Sjkr, "J/m³"),
    ("surface_energy", CohesionLaw::Jkr, "J/m²"),
    ("adhesion_force", CohesionLaw::LinearAdhesive, "N"),
    ("adhesion_stiffness", CohesionLaw::LinearAdhesive, "N/m"),
];

/// The options of the Hertz normal law and of the choice of laws (`material` only).
const PARTS: [&str; 14] = [
    "normal",
    "tangential",
    "rolling",
    "cohesion",
    "twisting",
    "young_modulus",
    "poisson_ratio",
    "cohesion_energy_density",
    "surface_energy",
    "adhesion_force",
    "adhesion_stiffness",
    "twisting_friction",
    "twisting_stiffness_ratio",
    "twisting_damping_ratio",
];

/// The options of the contact law, which `material` and `pair` both take.
const LAW: [&str; 10] = [
    "stiffness",
    "damping",
    "collision_time",
    "restitution",
    "tangential_stiffness_ratio",
    "tangential_damping_ratio",
    "rolling_stiffness_ratio",
    "rolling_damping_ratio",
    "friction",
    "rolling_friction",
];

/// Registers `material` and `pair`.
pub fn register(engine: &mut Engine) {
    engine.register_fn(
        "material",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let own = [
                "name",
                "density",
                "rolling_arm",
                "clip_normal_force",
                "wall_friction",
                "wall_rolling_friction",
            ];
            let mine = own_parts::named_in(&options, "material")?;
            let mine_keys = own_parts::options_of(mine);
            let o = Opts::new(
                "material",
                options,
                &[&own[..], &LAW[..], &PARTS[..], &mine_keys[..]].concat(),
            )?;
            let mine_kind = mine.and_then(|id| id.kind());
            let density = o
                .positive("density", "kg/m³")?
                .or_missing("material", "missing `density` (kg/m³)")?;
            let law = chosen_part(&o, "normal", NormalLaw::REGISTRY, NormalLaw::Linear)?;
            let normal = match law {
                NormalLaw::Linear => {
                    for key in ["young_modulus", "poisson_ratio"] {
                        if o.has(key) {
                            return fail(
                                "material",
                                format!("`{key}` belongs to `normal: \"hertz\"`; the linear law takes `stiffness` and `damping`, or `collision_time` and `restitution`"),
                            );
                        }
                    }
                    normal_law(&o, "material")?
                        .or_missing("material", "give `stiffness` (N/m) and `damping` (N s/m), or `collision_time` (s) and `restitution`")?
                }
                NormalLaw::Hertz => hertz_law(&o, "material")?,
            };
            let ratio = |k: &str, d: f64| -> ScriptResult<f64> {
                Ok(o.non_negative(k, "")?.unwrap_or(d))
            };
            let friction = o
                .non_negative("friction", "")?
                .or_missing("material", "missing `friction` (μ_p, ≥ 0)")?;
            let arm = match o.string("rolling_arm")?.as_deref() {
                None | Some("mercury") => RollingArm::MercuryDpm,
                Some("lammps") => RollingArm::Lammps,
                Some(other) => {
                    return fail(
                        "material",
                        format!(
                            "`rolling_arm` = \"{other}\": expected \"mercury\" (2 R_eff) or \
                             \"lammps\" (R_eff)"
                        ),
                    );
                }
            };
            let rolling_friction = o.non_negative("rolling_friction", "")?.unwrap_or(0.0);
            // The defaults are `MaterialSpec::new`'s.
            let base = MaterialSpec::new(density, normal, friction, rolling_friction);
            let tangential =
                chosen_part(&o, "tangential", TangentialLaw::REGISTRY, base.tangential)?;
            // A part of one's own stands in for the built-in law of its kind.
            let rolling = match mine_kind {
                Some(PartKind::Rolling) => RollingLaw::None,
                _ => chosen_part(&o, "rolling", RollingLaw::REGISTRY, base.rolling)?,
            };
            let cohesion = cohesion_of(&o, "material", mine_kind)?.unwrap_or_default();
            let twisting = match mine_kind {
                Some(PartKind::Twisting) => TwistingLaw::None,
                _ => chosen_part(&o, "twisting", TwistingLaw::REGISTRY, TwistingLaw::None)?,
            };
            let own_values = match mine {
                Some(id) => own_parts::values_of(&o, id)?,
                None => [0.0; MAX_PARAMETERS],
            };
            let twisting_keys = ["twisting_friction", "twisting_stiffness_ratio", "twisting_damping_ratio"];
            match twisting {
                TwistingLaw::None => {
                    if let Some(key) = twisting_keys.iter().find(|k| o.has(k)) {
                        return fail("material", format!("`{key}` belongs to `twisting: \"sds\"`, and this material has no twisting law"));
                    }
                }
                TwistingLaw::Sds => {
                    if !o.has("twisting_friction") {
                        return fail("material", "`twisting: \"sds\"` needs `twisting_friction` (μ_o > 0: the torque is at most μ_o R* |f_n|)");
                    }
                }
            }
            let twisting_friction = o.non_negative("twisting_friction", "")?.unwrap_or(0.0);
            if twisting == TwistingLaw::Sds && twisting_friction == 0.0 {
                return fail("material", "`twisting_friction` = 0 exerts no twisting torque: give μ_o > 0, or leave out `twisting`");
            }
            if rolling == RollingLaw::Epsd2 {
                if !o.has("rolling_friction") {
                    return fail("material", "`rolling: \"epsd2\"` needs `rolling_friction` (μ_r > 0)");
                }
                for key in ["rolling_stiffness_ratio", "rolling_damping_ratio", "rolling_arm"] {
                    if o.has(key) {
                        return fail("material", format!("`{key}` belongs to the rolling spring; `rolling: \"epsd2\"` takes only `rolling_friction` (its stiffness is 2.25 μ_r² R*² k_n, its arm R*)"));
                    }
                }
            }
            if rolling == RollingLaw::None {
                for key in ["rolling_friction", "rolling_stiffness_ratio", "rolling_damping_ratio", "rolling_arm", "wall_rolling_friction"] {
                    if o.has(key) {
                        return fail("material", format!("`{key}` belongs to the rolling spring, and this material has `rolling: \"none\"`"));
                    }
                }
            }
            let m = MaterialSpec {
                tangential_stiffness_ratio: ratio(
                    "tangential_stiffness_ratio",
                    base.tangential_stiffness_ratio,
                )?,
                tangential_damping_ratio: ratio(
                    "tangential_damping_ratio",
                    base.tangential_damping_ratio,
                )?,
                rolling_stiffness_ratio: ratio("rolling_stiffness_ratio", base.rolling_stiffness_ratio)?,
                rolling_damping_ratio: ratio("rolling_damping_ratio", base.rolling_damping_ratio)?,
                rolling_arm: arm,
                clip_normal_force: o.bool("clip_normal_force")?.unwrap_or(false),
                wall_friction: o.non_negative("wall_friction", "")?,
                wall_rolling_friction: o.non_negative("wall_rolling_friction", "")?,
                tangential,
                rolling,
                cohesion: cohesion.law,
                cohesion_energy_density: cohesion.energy_density,
                surface_energy: cohesion.surface_energy,
                adhesion_force: cohesion.adhesion_force,
                adhesion_stiffness: cohesion.adhesion_stiffness,
                twisting,
                twisting_friction,
                twisting_stiffness_ratio: ratio("twisting_stiffness_ratio", base.twisting_stiffness_ratio)?,
                twisting_damping_ratio: ratio("twisting_damping_ratio", base.twisting_damping_ratio)?,
                own: mine,
                own_values,
                ..base
            };
            m.check_model().map_err(|e| format!("material: {e}"))?;
            // The collision form needs a mass (known at the build); the others are checked now.
            if !matches!(m.normal, NormalSpec::Collision { .. }) {
                m.contact(1.0).map_err(|e| format!("material: {e}"))?;
            }
            let name = o.string("name")?;
            if let Some(n) = &name
                && (n.is_empty() || n.len() > 40 || !n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
            {
                return fail(
                    "material",
                    format!(
                        "`name` = \"{n}\": use 1 to 40 letters, digits or '_' (it names \
                         series.csv columns)"
                    ),
                );
            }
            r.building("material", |b| {
                let Some(first) = b.spec.material else {
                    b.spec.material = Some(m);
                    b.spec.material_name = name;
                    return Ok(());
                };
                let Some(name) = name else {
                    return fail(
                        "material",
                        "this run has a material already: a further material (a species, or a \
                         wall's material) needs a `name`",
                    );
                };
                if b.spec.material_index(&name).is_some() {
                    return fail("material", format!("a material \"{name}\" exists already"));
                }
                if name == "walls"
                    && (first.wall_friction.is_some() || first.wall_rolling_friction.is_some())
                {
                    return fail(
                        "material",
                        "the name \"walls\" is taken: `wall_friction` on the first material \
                         makes the walls a material \"walls\" of their own; name this one \
                         otherwise",
                    );
                }
                if m.wall_friction.is_some() || m.wall_rolling_friction.is_some() {
                    return fail(
                        "material",
                        "`wall_friction` belongs to the first material; give walls a material \
                         of their own with `material: \"name\"` on the wall",
                    );
                }
                if m.rolling_arm != first.rolling_arm
                    || m.clip_normal_force != first.clip_normal_force
                {
                    return fail(
                        "material",
                        "`rolling_arm` and `clip_normal_force` must be the same for every \
                         material of a run",
                    );
                }
                if b.spec.species.len() >= 62 {
                    return fail("material", "a run holds at most 63 materials");
                }
                b.spec.species.push(SpeciesSpec { name, material: m });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "pair",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            const PAIR_PARTS: [&str; 11] = [
                "normal",
                "young_modulus",
                "poisson_ratio",
                "rolling",
                "cohesion",
                "cohesion_energy_density",
                "surface_energy",
                "adhesion_force",
                "adhesion_stiffness",
                "twisting",
                "twisting_friction",
            ];
            let mine = own_parts::named_in(&options, "pair")?;
            let mine_keys = own_parts::options_of(mine);
            let mine_kind = mine.and_then(|id| id.kind());
            let o = Opts::new(
                "pair",
                options,
                &[&["materials"][..], &LAW[..], &PAIR_PARTS[..], &mine_keys[..]].concat(),
            )?;
            // A part of one's own replaces the built-in law of its kind, whose options it
            // would leave unused.
            let replaced: &[&str] = match mine_kind {
                Some(PartKind::Rolling) => {
                    &["rolling_friction", "rolling_stiffness_ratio", "rolling_damping_ratio"]
                }
                Some(PartKind::Twisting) => &["twisting_friction"],
                _ => &[],
            };
            if let (Some(id), Some(key)) = (mine, replaced.iter().find(|k| o.has(k))) {
                return fail(
                    "pair",
                    format!(
                        "`{key}` belongs to the built-in {} law, which the part \"{}\" replaces",
                        mine_kind.map_or("?", PartKind::option),
                        id.name()
                    ),
                );
            }
            let own = match mine {
                Some(id) => Some((id, own_parts::values_of(&o, id)?)),
                None => None,
            };
            let normal = match o.string("normal")? {
                None => {
                    for key in ["young_modulus", "poisson_ratio"] {
                        if o.has(key) {
                            return fail("pair", format!("`{key}` belongs to `normal: \"hertz\"`: give the pair's law with it"));
                        }
                    }
                    normal_law(&o, "pair")?
                }
                Some(name) => match parse_part(NormalLaw::REGISTRY, "normal", &name)
                    .map_err(|e| format!("pair: {e}"))?
                {
                    NormalLaw::Hertz => Some(hertz_law(&o, "pair")?),
                    NormalLaw::Linear => Some(normal_law(&o, "pair")?.or_missing(
                        "pair",
                        "`normal: \"linear\"` needs `stiffness` (N/m) and `damping` (N s/m), or `collision_time` (s) and `restitution`",
                    )?),
                },
            };
            let cohesion = cohesion_of(&o, "pair", mine_kind)?;
            let twisting = match mine_kind {
                Some(PartKind::Twisting) => None,
                _ => pair_twisting(&o)?,
            };
            let rolling = match (o.string("rolling")?, mine_kind) {
                (None, _) | (_, Some(PartKind::Rolling)) => None,
                (Some(name), _) => Some(
                    parse_part(RollingLaw::REGISTRY, "rolling", &name).map_err(|e| {
                        format!("pair: {e}{}", own_parts::also_known(PartKind::Rolling))
                    })?,
                ),
            };
            let spec = |a: u16, b: u16| -> ScriptResult<PairSpec> {
                Ok(PairSpec {
                    a,
                    b,
                    normal,
                    tangential_stiffness_ratio: o.non_negative("tangential_stiffness_ratio", "")?,
                    tangential_damping_ratio: o.non_negative("tangential_damping_ratio", "")?,
                    rolling_stiffness_ratio: o.non_negative("rolling_stiffness_ratio", "")?,
                    rolling_damping_ratio: o.non_negative("rolling_damping_ratio", "")?,
                    friction: o.non_negative("friction", "")?,
                    rolling_friction: o.non_negative("rolling_friction", "")?,
                    rolling,
                    cohesion,
                    twisting,
                    own,
                })
            };
            r.building("pair", |b| {
                let (a, bb) = material_pair(&o, &b.spec)?.or_missing(
                    "pair",
                    "missing `materials` [\"a\", \"b\"]: the two materials' names",
                )?;
                let p = spec(a, bb)?;
                if b.spec.pairs.iter().any(|q| (q.a, q.b) == (a, bb)) {
                    return fail("pair", "this pair's constants were given already");
                }
                b.spec.pairs.push(p);
                // Checked now, so that a bad pair fails at its line (with no spheres yet the
                // collision form has no mass: checked again at the build).
                if b.spec.mean_diameter().is_some() {
                    b.spec
                        .materials()
                        .map_err(|e| format!("pair: {}", e.message))?;
                }
                Ok(())
            })
        },
    );
}

/// The cohesion law `o` names (`verb`'s options) and its constants: each constant refused
/// where the law does not take it and required (> 0) where it does. `None` when `o` names no
/// law and gives no constant.
fn cohesion_of(o: &Opts, verb: &str, mine: Option<PartKind>) -> ScriptResult<Option<CohesionSpec>> {
    let law = match o.string("cohesion")? {
        // A cohesion of one's own: no built-in law, and none of its constants.
        Some(_) if mine == Some(PartKind::Cohesion) => None,
        None => None,
        Some(name) => Some(
            parse_part(CohesionLaw::REGISTRY, "cohesion", &name)
                .map_err(|e| format!("{verb}: {e}{}", own_parts::also_known(PartKind::Cohesion)))?,
        ),
    };
    let Some(law) = law else {
        if let Some((key, owner, _)) = COHESION.iter().find(|k| o.has(k.0)) {
            return fail(
                verb,
                format!("`{key}` belongs to `cohesion: \"{}\"`", owner.name()),
            );
        }
        return Ok(None);
    };
    let mut c = CohesionSpec {
        law,
        ..Default::default()
    };
    for (key, owner, unit) in COHESION {
        if owner != law {
            if o.has(key) {
                return fail(
                    verb,
                    format!(
                        "`{key}` belongs to `cohesion: \"{}\"`, and this {verb} has \
                         `cohesion: \"{}\"`",
                        owner.name(),
                        law.name()
                    ),
                );
            }
            continue;
        }
        let value = o.positive(key, unit)?.or_missing(
            verb,
            &format!("`cohesion: \"{}\"` needs `{key}` ({unit}, > 0)", law.name()),
        )?;
        match key {
            "cohesion_energy_density" => c.energy_density = value,
            "surface_energy" => c.surface_energy = value,
            "adhesion_force" => c.adhesion_force = value,
            _ => c.adhesion_stiffness = value,
        }
    }
    Ok(Some(c))
}

/// The twisting law a `pair` gives in place of its materials', with its μ_o (`sds`);
/// `None` where the pair keeps its materials'.
fn pair_twisting(o: &Opts) -> ScriptResult<Option<(TwistingLaw, f64)>> {
    let mu_o = o.non_negative("twisting_friction", "")?;
    let Some(name) = o.string("twisting")? else {
        if mu_o.is_some() {
            return fail(
                "pair",
                "`twisting_friction` needs the pair's `twisting` law: give `twisting` too",
            );
        }
        return Ok(None);
    };
    match (
        parse_part(TwistingLaw::REGISTRY, "twisting", &name)
            .map_err(|e| format!("pair: {e}{}", own_parts::also_known(PartKind::Twisting)))?,
        mu_o,
    ) {
        (TwistingLaw::None, Some(_)) => {
            fail("pair", "`twisting_friction` belongs to `twisting: \"sds\"`")
        }
        (TwistingLaw::None, None) => Ok(Some((TwistingLaw::None, 0.0))),
        (TwistingLaw::Sds, Some(mu)) if mu > 0.0 => Ok(Some((TwistingLaw::Sds, mu))),
        (TwistingLaw::Sds, _) => fail(
            "pair",
            "`twisting: \"sds\"` needs `twisting_friction` (μ_o > 0: the torque is at most μ_o \
             R* |f_n|)",
        ),
    }
}

/// The built-in law `o` names for the part `key` (looked up in its `registry`), or
/// `default`; an unknown name's error lists the parts of one's own of that kind too.
fn chosen_part<T: Copy>(
    o: &Opts,
    key: &str,
    registry: crate::world::contact_model::Registry<T>,
    default: T,
) -> ScriptResult<T> {
    match o.string(key)? {
        None => Ok(default),
        Some(name) => parse_part(registry, key, &name).map_err(|e| {
            let own = PartKind::ALL
                .into_iter()
                .find(|k| k.option() == key)
                .map_or(String::new(), own_parts::also_known);
            format!("{}: {e}{own}", o.function()).into()
        }),
    }
}

/// The Hertz law of `o`: E, ν and e, each required; the linear law's constants refused.
fn hertz_law(o: &Opts, verb: &str) -> ScriptResult<NormalSpec> {
    // (The rolling spring's ratios stay: under Hertz they scale k_n(δ) and γ_n(δ).)
    const LINEAR_ONLY: [&str; 5] = [
        "stiffness",
        "damping",
        "collision_time",
        "tangential_stiffness_ratio",
        "tangential_damping_ratio",
    ];
    for key in LINEAR_ONLY {
        if o.has(key) {
            return fail(
                verb,
                format!(
                    "`{key}` belongs to the linear law; `normal: \"hertz\"` takes \
                     `young_modulus` (Pa), `poisson_ratio` and `restitution`"
                ),
            );
        }
    }
    let young_modulus = o
        .positive("young_modulus", "Pa")?
        .or_missing(verb, "`normal: \"hertz\"` needs `young_modulus` (Pa)")?;
    let poisson_ratio = o.f64("poisson_ratio")?.or_missing(
        verb,
        "`normal: \"hertz\"` needs `poisson_ratio` (ν, in (−1, 0.5))",
    )?;
    let restitution = o.f64("restitution")?.or_missing(
        verb,
        "`normal: \"hertz\"` needs `restitution` (e, in (0, 1])",
    )?;
    crate::world::material::check_elastic(young_modulus, poisson_ratio)
        .map_err(|e| format!("{verb}: {}", e.message))?;
    if !(restitution > 0.0 && restitution <= 1.0) {
        return fail(
            verb,
            format!("`restitution` = {restitution} must lie in (0, 1]"),
        );
    }
    Ok(NormalSpec::Hertz {
        young_modulus,
        poisson_ratio,
        restitution,
    })
}

/// The normal law of `o`: k and γ_n, or t_col and e; None when neither is given.
fn normal_law(o: &Opts, verb: &str) -> ScriptResult<Option<NormalSpec>> {
    let constants = o.has("stiffness") || o.has("damping");
    let collision = o.has("collision_time") || o.has("restitution");
    Ok(match (constants, collision) {
        (true, true) => {
            return fail(
                verb,
                "give `stiffness` and `damping`, or `collision_time` and `restitution`, not both",
            );
        }
        (true, false) => Some(NormalSpec::Constants {
            stiffness: o
                .positive("stiffness", "N/m")?
                .or_missing(verb, "missing `stiffness` (N/m)")?,
            damping: o
                .non_negative("damping", "N s/m")?
                .or_missing(verb, "missing `damping` (N s/m)")?,
        }),
        (false, true) => {
            let e = o
                .f64("restitution")?
                .or_missing(verb, "missing `restitution`")?;
            if !(e > 0.0 && e <= 1.0) {
                return fail(verb, format!("`restitution` = {e} must lie in (0, 1]"));
            }
            Some(NormalSpec::Collision {
                collision_time: o
                    .positive("collision_time", "s")?
                    .or_missing(verb, "missing `collision_time` (s)")?,
                restitution: e,
            })
        }
        (false, false) => None,
    })
}
