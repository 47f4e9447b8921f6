//! Claim: a contact part of one's own, one type in this one file and registered with one
//! line (`contact_part::register(&GLUE)`), runs as the built-in parts do: named in a
//! script, checked at its line, evaluated by the contact law (in the scalar kernel, which
//! the manifest names), its history kept per contact and through a checkpoint, and its
//! spring seen by the stability limit. And it obeys its own law, against analytic results:
//!
//! - `glue`, a cohesion: a constant pull f_a while the spheres touch. On a floor, the linear
//!   spring balances weight and pull at δ = (m g + f_a)/k; under a ceiling, with f_a > m g,
//!   it hangs at δ = (f_a − m g)/k.
//! - `torsion`, a twisting resistance: an undamped torsion spring M = −κ θ n on the relative
//!   twist θ = ∫ (ω_i − ω_j)·n dt, kept as the contact's one number of history. A sphere
//!   resting on a floor and spinning about its normal at ω₀ is then a torsional oscillator,
//!   I θ̈ = −κ θ: its spin is ω₀ cos(Ω t) with Ω = √(κ/I).

use glam::DVec3;
use unjam::scenario::{RunEnv, Session, run_script};
use unjam::world::contact_part::{self, ContactPart, Parameter, PartContext, PartKind, PartOutput};

use super::common::*;

/// `glue`: a constant pull f_a (N) while touching.
struct Glue;

impl ContactPart for Glue {
    fn name(&self) -> &'static str {
        "glue"
    }
    fn kind(&self) -> PartKind {
        PartKind::Cohesion
    }
    fn description(&self) -> &'static str {
        "a constant pull f_a while touching (a test's toy)"
    }
    fn parameters(&self) -> &'static [Parameter] {
        &[Parameter {
            name: "glue_force",
            unit: "N",
            default: None,
            min: 0.0,
            max: 1.0,
        }]
    }
    fn evaluate(&self, values: &[f64], _c: &PartContext, _history: &mut [f64]) -> PartOutput {
        PartOutput {
            pull: values[0],
            torque: DVec3::ZERO,
        }
    }
}

/// `torsion`: M = −κ θ n on i, θ the relative twist (rad), κ in N m/rad.
struct Torsion;

impl ContactPart for Torsion {
    fn name(&self) -> &'static str {
        "torsion"
    }
    fn kind(&self) -> PartKind {
        PartKind::Twisting
    }
    fn description(&self) -> &'static str {
        "an undamped torsion spring −κ θ on the relative twist (a test's toy)"
    }
    fn parameters(&self) -> &'static [Parameter] {
        &[Parameter {
            name: "torsion_stiffness",
            unit: "N m/rad",
            default: Some(1e-8),
            min: 0.0,
            max: 1.0,
        }]
    }
    fn history_len(&self) -> usize {
        1
    }
    fn stiffness(&self, values: &[f64], _k_n: f64, _r_eff: f64) -> f64 {
        values[0]
    }
    fn evaluate(&self, values: &[f64], c: &PartContext, history: &mut [f64]) -> PartOutput {
        history[0] += (c.angular_i - c.angular_j).dot(c.normal) * c.dt;
        PartOutput {
            pull: 0.0,
            torque: -values[0] * history[0] * c.normal,
        }
    }
}

static GLUE: Glue = Glue;
static TORSION: Torsion = Torsion;

/// The one line each part adds (idempotent: every test calls it).
fn register() {
    contact_part::register(&GLUE).unwrap();
    contact_part::register(&TORSION).unwrap();
}

/// Runs script `text` in a fresh folder `name`: the script's value, or its error's text.
fn run(name: &str, text: &str, abort_at_step: Option<u64>, resume: bool) -> Result<String, String> {
    register();
    let out = std::env::temp_dir().join(format!("unjam-own-part-{name}-{}", std::process::id()));
    if !resume {
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
    }
    let path = out.join("script.rhai");
    std::fs::write(&path, text).unwrap();
    let env = RunEnv {
        resume,
        abort_at_step,
        ..RunEnv::new(&out, name)
    };
    run_script(&path, text, Session::new(env).unwrap())
        .map(|v| v.to_string())
        .map_err(|e| e.to_string())
}

/// A script: one sphere of the common size just touching a floor (or moving at 0.1 mm/s
/// towards a ceiling it just touches), with the linear law and `extra` options on its
/// material, left for 30 ms; it returns the sphere's final overlap with the wall, m.
fn glue_script(extra: &str, ceiling: bool) -> String {
    let (z, normal, v) = if ceiling {
        ("-0.0005", "-1.0", "1e-4")
    } else {
        ("0.0005", "1.0", "0.0")
    };
    format!(
        r#"
let r = new_run("glue", #{{ dt: 1e-6, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.02, friction: 0.5{extra} }});
r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, {normal}] }});
r.sphere(#{{ position: [0.0, 0.0, {z}], velocity: [0.0, 0.0, {v}], diameter: 0.001 }});
r.run_for(#{{ name: "rest", time: 0.03 }});
r.execute();
0.0005 - r.particles()[0].position[2].abs()
"#
    )
}

#[test]
fn a_glue_of_ones_own_holds_a_sphere_where_the_forces_balance() {
    let (k, f_a, mg) = (2032.23, 5e-5, mass() * 9.81);
    for (ceiling, want) in [(false, (mg + f_a) / k), (true, (f_a - mg) / k)] {
        let text = glue_script(", cohesion: \"glue\", glue_force: 5e-5", ceiling);
        let got: f64 = run(&format!("glue-{ceiling}"), &text, None, false)
            .unwrap()
            .parse()
            .unwrap();
        println!("glue, ceiling {ceiling}: δ = {got:.6e} m (balance {want:.6e})");
        // The dashpot (e ≈ 0.3, ~10 periods a millisecond) has damped the start's
        // oscillation to far below 1e-6 of δ in 30 ms; what remains is round-off.
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "ceiling {ceiling}: δ {got}, balance {want}"
        );
    }
    // Without the pull a ceiling does not hold the sphere: it falls away (negative overlap).
    let fell: f64 = run("glue-none", &glue_script("", true), None, false)
        .unwrap()
        .parse()
        .unwrap();
    assert!(fell < -1e-4, "{fell}");
}

#[test]
fn a_part_of_ones_own_is_checked_at_its_line_and_named_in_the_manifest() {
    let cases = [
        ("", "`cohesion: \"glue\"` needs `glue_force` (in [0, 1] N)"),
        (
            ", glue_force: -1.0",
            "`glue_force` = -1 N must be finite and lie in [0, 1]",
        ),
        (
            ", glue_force: 1e-5, glue_forse: 1.0",
            "unknown option `glue_forse`",
        ),
        (
            ", glue_force: 1e-5, cohesion_energy_density: 1.0",
            "`cohesion_energy_density` belongs to `cohesion: \"sjkr\"`",
        ),
    ];
    for (extra, want) in cases {
        let text = glue_script(&format!(", cohesion: \"glue\"{extra}"), false);
        let e = run("glue-bad", &text, None, false).unwrap_err();
        assert!(e.contains(want), "{extra}: {e}");
        assert!(e.contains("script.rhai:3:"), "the material's line: {e}");
    }
    // An unknown name lists the built-in laws and the program's own parts of the kind.
    let e = run(
        "glue-unknown",
        &glue_script(", cohesion: \"glu\"", false),
        None,
        false,
    )
    .unwrap_err();
    assert!(
        e.contains("\"sjkr\"") && e.contains("parts of this program's own: \"glue\""),
        "{e}"
    );
    // A part of another kind is not taken for this one.
    let e = run(
        "glue-kind",
        &glue_script(", rolling: \"glue\"", false),
        None,
        false,
    )
    .unwrap_err();
    assert!(e.contains("not a known rolling law"), "{e}");
    // The manifest names the part and the kernel that ran it.
    run(
        "glue-manifest",
        &glue_script(", cohesion: \"glue\", glue_force: 1e-5", false),
        None,
        false,
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!(
        "unjam-own-part-glue-manifest-{}",
        std::process::id()
    ));
    let manifest = std::fs::read_to_string(dir.join("glue/manifest.ron")).unwrap();
    assert!(manifest.contains("+own-glue"), "{manifest}");
    assert!(manifest.contains("own: Some(\"glue\")"), "{manifest}");
}

/// A sphere set down on a floor (just touching it), spinning about the floor's normal at
/// ω₀ = 10 rad/s, with `torsion` of stiffness `kappa`; the script returns its spin about z
/// after `time`.
fn torsion_script(kappa: f64, time: f64, checkpoint: bool) -> String {
    let checkpoints = if checkpoint {
        "r.checkpoints(#{ every_steps: 1000 });"
    } else {
        ""
    };
    format!(
        r#"
let r = new_run("torsion", #{{ dt: 1e-6, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.02, friction: 0.5,
              twisting: "torsion", torsion_stiffness: {kappa:e} }});
r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] }});
r.sphere(#{{ position: [0.0, 0.0, 0.0005], diameter: 0.001, angular_velocity: [0.0, 0.0, 10.0] }});
{checkpoints}
r.run_for(#{{ name: "twist", time: {time:e} }});
r.execute();
r.particles()[0].angular_velocity[2]
"#
    )
}

#[test]
fn a_twist_spring_of_ones_own_keeps_its_history_and_oscillates_at_its_frequency() {
    let kappa = 1e-9;
    let omega = (kappa / inertia()).sqrt();
    // A quarter, a half and a whole period: ω₀ cos(Ω t) passes 0, −ω₀ and ω₀ (Ω = 87 rad/s).
    // The sphere starts just touching, so the contact, and the twist, begins within the first
    // two steps: a phase lag of at most 2 Ω Δt, which moves ω by at most 2 ω₀ Ω Δt =
    // 1.7e-3 rad/s. The leapfrog's own phase error after a period, about (Ω Δt)² Ω t/24, is
    // 1e-9 rad. 3e-3 rad/s allows for both.
    for turn in [0.25, 0.5, 1.0] {
        let t = turn * std::f64::consts::TAU / omega;
        let steps = (t / 1e-6).round();
        let want = 10.0 * (omega * steps * 1e-6).cos();
        let got: f64 = run(
            &format!("torsion-{turn}"),
            &torsion_script(kappa, t, false),
            None,
            false,
        )
        .unwrap()
        .parse()
        .unwrap();
        println!("torsion, {turn} period: ω_z = {got:.6} rad/s (theory {want:.6})");
        assert!(
            (got - want).abs() < 3e-3,
            "{turn} period: {got} against {want}"
        );
    }
    // The history survives a checkpoint: a run stopped after step 5 500 and resumed from its
    // last checkpoint (step 5 000) ends in the same state as one run straight through.
    let t = 0.5 * std::f64::consts::TAU / omega;
    let text = torsion_script(kappa, t, true);
    let straight = run("torsion-straight", &text, None, false).unwrap();
    assert!(run("torsion-killed", &text, Some(5_500), false).is_err());
    let resumed = run("torsion-killed", &text, None, true).unwrap();
    assert_eq!(straight, resumed);
    let hash = |name: &str| {
        let dir =
            std::env::temp_dir().join(format!("unjam-own-part-{name}-{}", std::process::id()));
        unjam::run::manifest::Manifest::load(&dir.join("torsion"))
            .unwrap()
            .state_hash
    };
    assert_eq!(hash("torsion-straight"), hash("torsion-killed"));
}

#[test]
fn the_stability_limit_sees_a_part_of_ones_own() {
    // The twisting mode of a sphere on a floor: Δt < 2/Ω with Ω = √(κ/I) (R* = R against
    // a wall, so κ/R² on the arm R is the same mode). With a κ this stiff the twisting mode
    // sets the limit, and the pre-run check and the whole-sphere check read the same spring.
    let kappa = 1.0;
    let limit = 2.0 / (kappa / inertia()).sqrt();
    assert!(limit < 1e-6, "{limit}");
    let p = {
        register();
        let mut p =
            unjam::world::ContactParams::linear(2032.23, 0.02).with_mercury_ratios(0.5, 0.0);
        p.model.rolling = unjam::world::RollingLaw::None;
        p.model.own = contact_part::find_of_kind(PartKind::Twisting, "torsion");
        p.own_values[0] = kappa;
        p.validate().unwrap();
        p
    };
    let (got, mode) = p.stability_limit(mass(), RADIUS, inertia(), None, 0.0);
    assert_eq!(mode, "twisting");
    // The mode is undamped: the limit is 2/Ω itself, to round-off.
    assert!((got / limit - 1.0).abs() < 1e-12, "{got} against {limit}");
}

/// Spheres without glue hanging under a ceiling of the material "sticky", which has it;
/// `pair` is the line that settles their pair (or none). Returns the sphere's final overlap
/// with the ceiling, m (negative once it has fallen away).
fn sticky_ceiling(pair: &str) -> Result<f64, String> {
    let text = format!(
        r#"
let r = new_run("sticky", #{{ dt: 1e-6, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.02, friction: 0.5 }});
r.material(#{{ name: "sticky", density: 2500.0, stiffness: 2032.23, damping: 0.02, friction: 0.5,
              cohesion: "glue", glue_force: 1e-4 }});
{pair}
r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, -1.0], material: "sticky" }});
r.sphere(#{{ position: [0.0, 0.0, -0.0005], velocity: [0.0, 0.0, 1e-4], diameter: 0.001 }});
r.run_for(#{{ name: "rest", time: 0.03 }});
r.execute();
0.0005 - r.particles()[0].position[2].abs()
"#
    );
    run("sticky", &text, None, false).map(|v| v.parse().unwrap())
}

#[test]
fn a_pair_gives_or_drops_a_part_of_ones_own_that_its_materials_do_not_share() {
    // The materials' cohesions differ and unlike parts have no mixed model.
    let e = sticky_ceiling("").unwrap_err();
    assert!(
        e.contains("cohesion laws differ") && e.contains("r.pair"),
        "{e}"
    );
    // The pair's own glue holds the sphere at δ = (f_a − m g)/k, with the pair's f_a (the
    // damped start has decayed to round-off in 30 ms, as above).
    let (k, f_a, mg) = (2032.23, 5e-5, mass() * 9.81);
    let got = sticky_ceiling(
        r#"r.pair(#{ materials: ["spheres", "sticky"], cohesion: "glue", glue_force: 5e-5 });"#,
    )
    .unwrap();
    let want = (f_a - mg) / k;
    assert!((got / want - 1.0).abs() < 1e-6, "δ {got}, balance {want}");
    // An option of the built-in law the pair's part replaces is refused at the pair's line.
    let e = sticky_ceiling(
        r#"r.pair(#{ materials: ["spheres", "sticky"], twisting: "torsion", twisting_friction: 0.1 });"#,
    )
    .unwrap_err();
    assert!(
        e.contains("script.rhai:6:")
            && e.contains("`twisting_friction` belongs to the built-in twisting law"),
        "{e}"
    );
    // A built-in law of the kind drops the part: nothing holds the sphere.
    let fell =
        sticky_ceiling(r#"r.pair(#{ materials: ["spheres", "sticky"], cohesion: "none" });"#)
            .unwrap();
    assert!(fell < -1e-4, "{fell}");
}
