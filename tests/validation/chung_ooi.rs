//! Claim: the Hertz–Mindlin law passes the code-verification tests of Chung & Ooi,
//! *Granular Matter* 13, 643 (2011), against the analytic results they compare with:
//!
//! 1. elastic normal impact of two identical spheres (glass, limestone): largest force,
//!    largest overlap and contact time of Hertz's theory;
//! 2. elastic normal impact of a sphere on a rigid plane (aluminium and magnesium alloys),
//!    the plane a material 1000 times stiffer, as the benchmark has it: the same three;
//! 3. normal impacts on the plane at restitutions 0.2 … 1.0 (alumina, cast iron): the e
//!    measured is the e asked, and (beyond the benchmark) it stays so over three decades of
//!    impact speed;
//! 4. oblique impacts at 3.9 m/s over incident angles 5–85° (alumina, μ_p = 0.092, e = 0.98):
//!    in the gross-sliding regime (tan θ > 7/2 μ (1 + e)) the tangential restitution and the
//!    rebound spin are Maw, Barber & Fawcett's (1976) rigid-body limit,
//!    e_t = 1 − μ (1 + e)/tan θ and ω R = −5/2 μ (1 + e) v_n; below it the contact point
//!    sticks and the spin approaches rolling, ω R → −v_t' (the other end of their theory);
//! 5. oblique impacts at a constant normal speed of 5 m/s, tangential speeds 0.1–70 m/s
//!    (steel, polyethylene, μ_p = 0.3, e = 1): in the gross-sliding regime the normalised
//!    recoil angle and spin are the rigid-body limit's, ψ₂ = ψ₁ − 7 and R ω/(μ v_n) = −5;
//! 6. a sphere spinning so that its contact point slips at V_st hits the plane head-on at
//!    0.2 m/s (aluminium alloy, nylon; μ_p = 0.4, e = 0.5), 5–85°: β = −V_st'/V_st never
//!    exceeds the Coulomb bound χ − 1 and equals it in gross sliding, with the recoil angle;
//! 7. two identical spheres (aluminium alloy, copper) meet head-on spinning at equal and
//!    opposite angular velocities: no slip, so their spins are kept and no tangential
//!    velocity appears, to 1e-12;
//! 8. test 6 with a resting sphere of 3 R in place of the plane: the same bound and sliding
//!    limit for the relative contact-point velocity, and each sphere's impulse.
//!
//! Each prints its numbers beside the benchmark's. The step is 1/1000 of the contact time
//! (Chung & Ooi's codes used 1/100 to 1/1000), so the velocity-Verlet errors are ~1e-6 of
//! the contact's scales; the tolerances below allow for the interpolation of the contact's
//! start and end between steps and for the arm R − δ/2 (δ/R ≤ 3 %) where it enters.

use glam::DVec3;
use unjam::physics::contact::hertz::elastic_impact;
use unjam::world::{ContactParams, Force, Materials, Wall};
use unjam::{Simulation, SimulationConfig};

/// E (Pa), ν, ρ (kg/m³) of the benchmark's materials.
const GLASS: (f64, f64, f64) = (4.8e10, 0.20, 2800.0);
const LIMESTONE: (f64, f64, f64) = (2.0e10, 0.25, 2500.0);
const AL_ALLOY: (f64, f64, f64) = (7.0e10, 0.30, 2699.0);
const MG_ALLOY: (f64, f64, f64) = (4.0e10, 0.35, 1800.0);
const ALUMINA: (f64, f64, f64) = (3.8e11, 0.23, 4000.0);
const CAST_IRON: (f64, f64, f64) = (1.0e11, 0.25, 7000.0);
const STEEL: (f64, f64, f64) = (2.08e11, 0.30, 7850.0);
const POLYETHYLENE: (f64, f64, f64) = (1.0e9, 0.40, 1400.0);

fn sphere_mass(r: f64, rho: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho
}

/// A simulation of one sphere material (and, with `wall`, a plane at z = 0 of a material
/// 1000 times stiffer, the benchmark's "rigid" plane), restitution `e`, friction `mu`.
fn setup(m: (f64, f64, f64), e: f64, mu: f64, r: f64, dt: f64, wall: bool) -> Simulation {
    let (young, nu, _) = m;
    let own = ContactParams::hertz_mindlin((young, nu), None, e, mu).unwrap();
    let mut materials = Materials::uniform("spheres", own);
    if wall {
        let plane = ContactParams::hertz_mindlin((1e3 * young, nu), None, e, mu).unwrap();
        let k = materials.add("plane", plane);
        materials
            .set_pair(0, k, ContactParams::mix(&own, &plane).unwrap())
            .unwrap();
    }
    let mut s = Simulation::new(SimulationConfig {
        dt,
        gravity: DVec3::ZERO,
        skin: 0.05 * r,
        threads: 1,
        materials,
        ..Default::default()
    })
    .unwrap();
    if wall {
        s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 1)).unwrap();
    }
    s
}

/// What one collision gave: the largest force and overlap, the contact time (start and end
/// interpolated between steps), the state after it, and Σ |F·a| Δt over the steps of sphere
/// 0's force along the axis `a` of `collide` (the normal): with velocity Verlet each step's
/// force acts for one Δt in all, so this is ∫|f_n| dt, the impulse the Coulomb cap allows
/// over μ_p.
struct Outcome {
    abs_normal_impulse: f64,
    force: f64,
    overlap: f64,
    time: f64,
    velocity: DVec3,
    spin: DVec3,
}

/// Steps `s` until the contact `gap` (m; < 0 in contact) has opened again; `axis` is the
/// contact's normal (see `Outcome`).
fn collide(s: &mut Simulation, axis: DVec3, gap: impl Fn(&mut Simulation) -> f64) -> Outcome {
    let (mut prev_gap, mut prev_t) = (gap(s), s.time());
    let (mut start, mut force, mut overlap) = (None, 0.0f64, 0.0f64);
    let (dt, mut abs_normal_impulse) = (s.dt(), 0.0);
    loop {
        s.step().unwrap();
        let g = gap(s);
        let t = s.time();
        let w = s.world_mut();
        let f = w
            .query::<&Force>()
            .iter(w)
            .map(|f| f.0.length())
            .fold(0.0, f64::max);
        let on_first = w
            .query::<(&unjam::world::ParticleId, &Force)>()
            .iter(w)
            .find(|(id, _)| id.0 == 0)
            .map_or(0.0, |(_, f)| f.0.dot(axis).abs());
        abs_normal_impulse += on_first * dt;
        force = force.max(f);
        overlap = overlap.max(-g);
        let crossing = prev_t + (t - prev_t) * prev_gap / (prev_gap - g);
        if g < 0.0 && prev_gap >= 0.0 {
            start = Some(crossing);
        } else if g >= 0.0 && prev_gap < 0.0 {
            let p = s.particles()[0];
            return Outcome {
                abs_normal_impulse,
                force,
                overlap,
                time: crossing - start.expect("the contact started"),
                velocity: p.velocity,
                spin: p.angular_velocity,
            };
        }
        (prev_gap, prev_t) = (g, t);
        assert!(s.steps() < 100_000, "no rebound");
    }
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    println!(
        "  {what}: {got:.6e} (theory {want:.6e}, {:+.3} %)",
        100.0 * (got / want - 1.0)
    );
    assert!(
        (got / want - 1.0).abs() < tol,
        "{what}: {got} against {want} (tolerance {tol})"
    );
}

/// Test 1: two spheres of R = 10 mm meet head-on at 10 m/s each.
#[test]
fn test_1_elastic_normal_impact_of_two_identical_spheres() {
    let r = 0.01;
    for (name, m) in [("glass", GLASS), ("limestone", LIMESTONE)] {
        let (young, nu, rho) = m;
        let e_star = young / (2.0 * (1.0 - nu * nu));
        let mass = sphere_mass(r, rho);
        let (d_max, f_max, t_c) = elastic_impact(e_star, 0.5 * r, 0.5 * mass, 20.0);
        let mut s = setup(m, 1.0, 0.35, r, t_c / 1000.0, false);
        s.add_sphere(0, DVec3::new(-r - 1e-5, 0.0, 0.0), r, rho, DVec3::X * 10.0)
            .unwrap();
        s.add_sphere(0, DVec3::new(r + 1e-5, 0.0, 0.0), r, rho, -DVec3::X * 10.0)
            .unwrap();
        let out = collide(&mut s, DVec3::X, |s| {
            let p = s.particles();
            p[1].position.x - p[0].position.x - 2.0 * r
        });
        println!("Chung & Ooi test 1, {name}:");
        // Peak values are sampled at steps: a step of t_c/1000 misses the peak by at most
        // (π/1000)²/8 ≈ 1e-6 of it; the contact time is interpolated at both ends.
        close("F_max (N)", out.force, f_max, 1e-4);
        close("δ_max (m)", out.overlap, d_max, 1e-4);
        close("t_c (s)", out.time, t_c, 1e-3);
        close("rebound speed (m/s)", -out.velocity.x, 10.0, 1e-5);
    }
}

/// Test 2: a sphere of R = 0.1 m hits the plane at 0.2 m/s.
#[test]
fn test_2_elastic_normal_impact_of_a_sphere_on_a_rigid_plane() {
    let r = 0.1;
    for (name, m) in [("aluminium alloy", AL_ALLOY), ("magnesium alloy", MG_ALLOY)] {
        let (young, nu, rho) = m;
        // 1/E* = (1 − ν²)/E + (1 − ν²)/(1000 E).
        let e_star = 1.0 / ((1.0 - nu * nu) / young * (1.0 + 1e-3));
        let mass = sphere_mass(r, rho);
        let (d_max, f_max, t_c) = elastic_impact(e_star, r, mass, 0.2);
        let mut s = setup(m, 1.0, 0.0, r, t_c / 1000.0, true);
        s.add_sphere(0, DVec3::new(0.0, 0.0, r + 1e-6), r, rho, -DVec3::Z * 0.2)
            .unwrap();
        let out = collide(&mut s, DVec3::Z, |s| s.particles()[0].position.z - r);
        println!("Chung & Ooi test 2, {name}:");
        close("F_max (N)", out.force, f_max, 1e-4);
        close("δ_max (m)", out.overlap, d_max, 1e-4);
        close("t_c (s)", out.time, t_c, 1e-3);
        close("rebound speed (m/s)", out.velocity.z, 0.2, 1e-5);
    }
}

/// The rebound of a sphere of R = 2.5 mm hitting the plane at `speed` with restitution `e`.
fn restitution(m: (f64, f64, f64), e: f64, speed: f64, clip: bool) -> f64 {
    let r = 0.0025;
    let (young, nu, rho) = m;
    let e_star = 1.0 / ((1.0 - nu * nu) / young * (1.0 + 1e-3));
    let (_, _, t_c) = elastic_impact(e_star, r, sphere_mass(r, rho), speed);
    let mut s = setup(m, 1.0, 0.0, r, t_c / 1000.0, true);
    let mut table = s.materials().clone();
    for (a, b) in [(0, 0), (0, 1)] {
        let mut p = *table.pair(a, b);
        p.clip_normal_force = clip;
        p.set_restitution(e).unwrap();
        table.set_pair(a, b, p).unwrap();
    }
    s.set_materials(table).unwrap();
    s.add_sphere(0, DVec3::new(0.0, 0.0, r + 1e-6), r, rho, -DVec3::Z * speed)
        .unwrap();
    let out = collide(&mut s, DVec3::Z, |s| s.particles()[0].position.z - r);
    out.velocity.z / speed
}

/// Test 3: the e measured against the e asked, 0.2 … 1.0, at 3.9 m/s.
#[test]
fn test_3_normal_impacts_at_several_restitutions() {
    for (name, m) in [("alumina", ALUMINA), ("cast iron", CAST_IRON)] {
        println!("Chung & Ooi test 3, {name}:");
        for e in [0.2, 0.4, 0.6, 0.8, 1.0] {
            // The damping is solved for e from the dimensionless collision (1e-9); what is
            // left is the step's: the dashpot sees the velocity of the half kick, an error of
            // order (damping) × Δt/t_c, measured 1.1e-3 at e = 0.2 and 2.5e-4 at e = 0.5.
            close(
                &format!("e (asked {e})"),
                restitution(m, e, 3.9, false),
                e,
                2e-3,
            );
        }
    }
}

/// Beyond the benchmark: the restitution does not depend on the impact speed, over three
/// decades, with and without the attractive end of contact.
#[test]
fn hertz_restitution_is_the_one_asked_over_three_decades_of_impact_speed() {
    for clip in [false, true] {
        for speed in [0.0039, 0.039, 0.39, 3.9] {
            let got = restitution(ALUMINA, 0.5, speed, clip);
            close(&format!("e at {speed} m/s (clip {clip})"), got, 0.5, 1e-3);
        }
    }
}

/// One oblique impact of test 4 at `angle` (degrees), step t_c/`per`: (e_t, ω, rebound angle
/// of the contact point in degrees, e_n).
fn oblique(angle: f64, per: f64) -> (f64, f64, f64, f64) {
    let (r, mu, e, speed): (f64, f64, f64, f64) = (0.0025, 0.092, 0.98, 3.9);
    let (young, nu, rho) = ALUMINA;
    let e_star = 1.0 / ((1.0 - nu * nu) / young * (1.0 + 1e-3));
    let (_, _, t_c) = elastic_impact(e_star, r, sphere_mass(r, rho), speed);
    let th = angle.to_radians();
    let (vt, vn) = (speed * th.sin(), speed * th.cos());
    let mut s = setup(ALUMINA, e, mu, r, t_c / per, true);
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, r + 1e-6),
        r,
        rho,
        DVec3::new(vt, 0.0, -vn),
    )
    .unwrap();
    let out = collide(&mut s, DVec3::Z, |s| s.particles()[0].position.z - r);
    let omega = out.spin.y;
    // The contact point's tangential velocity v_t' − ω R against v_n'.
    let rebound = ((out.velocity.x - omega * r) / out.velocity.z)
        .atan()
        .to_degrees();
    (out.velocity.x / vt, omega, rebound, out.velocity.z / vn)
}

/// Test 4: oblique impacts at |v| = 3.9 m/s, 5–85°, on the plane, μ_p = 0.092, e = 0.98.
#[test]
fn test_4_oblique_impacts_at_constant_speed() {
    let (r, mu, e, speed): (f64, f64, f64, f64) = (0.0025, 0.092, 0.98, 3.9);
    println!(
        "Chung & Ooi test 4, alumina: angle, e_t, ω (rad/s), rebound angle of the contact point (°)"
    );
    // Gross sliding from tan θ > 7/2 μ (1 + e): 32.6°.
    let limit = (3.5 * mu * (1.0 + e)).atan().to_degrees();
    let mut sticking = Vec::new();
    for angle in [
        5.0f64, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0,
    ] {
        let (e_t, omega, rebound, e_n) = oblique(angle, 1000.0);
        let th = angle.to_radians();
        let vn = speed * th.cos();
        println!(
            "  {angle:>4.0}°  e_t = {e_t:.4}  ω = {omega:9.3}  rebound {rebound:7.3}°  e_n = {e_n:.5}"
        );
        // The normal part does not feel the tangential one.
        assert!((e_n - e).abs() < 1e-3, "normal restitution {e_n}");
        if angle > limit + 5.0 {
            // Gross sliding: the impulse is μ_p times the normal one, J_n = m (1 + e_n) v_n.
            let want_et = 1.0 - mu * (1.0 + e_n) / th.tan();
            let want_w = 2.5 * mu * (1.0 + e_n) * vn / r;
            close(&format!("e_t at {angle}°"), e_t, want_et, 1e-3);
            // The torque's arm is R − δ/2 (δ/R < 0.4 %), the rigid-body spin's R.
            close(&format!("ω at {angle}°"), omega, want_w, 5e-3);
        } else if angle < limit {
            sticking.push((angle, e_t, omega, rebound));
        }
    }
    // Below gross sliding, Maw, Barber & Fawcett's elastic theory departs from the rigid-body
    // one in three ways that Chung & Ooi's Figs. 11–13 show for every code with a tangential
    // spring: at the smallest angle the contact point's tangential velocity reverses (the
    // stored tangential strain is given back: rebound angle > 0, where rigid bodies give
    // rolling, 0); at intermediate angles the spin overshoots rolling, ω R > 5/7 v_t; and e_t
    // falls below the rigid-body rolling value 5/7 there.
    let (_, _, _, first) = sticking[0];
    assert!(
        first > 0.0,
        "the contact point reverses at 5°: rebound {first}°"
    );
    assert!(
        sticking
            .iter()
            .any(|&(a, _, w, _)| { w * r > 5.0 / 7.0 * speed * a.to_radians().sin() * 1.1 }),
        "the spin overshoots rolling somewhere below {limit}°"
    );
    let e_t_min = sticking.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    assert!(
        e_t_min < 5.0 / 7.0 && e_t_min > 0.5,
        "e_t minimum {e_t_min}"
    );
    // The page's figures (docs/contact-models.md), when asked for:
    // UNJAM_FIGURES=docs/figures/chung-ooi cargo test --release --test validation test_4
    if let Some(dir) = std::env::var_os("UNJAM_FIGURES") {
        test_4_figures(std::path::Path::new(&dir), mu, e, speed, r, limit);
    }
    // And these values are the model's, not the step's: four times finer changes them by
    // less than 1e-3.
    for &(angle, e_t, omega, _) in &sticking[..2] {
        let (e_t4, omega4, _, _) = oblique(angle, 4000.0);
        assert!(
            (e_t4 - e_t).abs() < 1e-3,
            "e_t at {angle}°: {e_t} against {e_t4}"
        );
        assert!(
            (omega4 / omega - 1.0).abs() < 1e-3,
            "ω at {angle}°: {omega} against {omega4}"
        );
    }
}

/// Test 4's curves every 2.5° from 2.5° to 87.5°, beside the rigid-body theory (gross sliding
/// above the limit angle, rolling below it), as `test4.csv` and three figures in `dir`: the
/// tangential restitution e_t = v_t'/v_t, the rebound spin ω R / |v| and the rebound angle of
/// the contact point, tan⁻¹((v_t' − ω R)/v_n'), against the incident angle.
fn test_4_figures(dir: &std::path::Path, mu: f64, e: f64, speed: f64, r: f64, limit: f64) {
    // (incident angle °, e_t, ω R/|v|, rebound angle °).
    type Row = (f64, f64, f64, f64);
    use unjam::report::plot::{BLACK_RGB, Curve, Figure, Mark, save};
    std::fs::create_dir_all(dir).unwrap();
    let angles: Vec<f64> = (1..36).map(|k| 2.5 * k as f64).collect();
    let rows: Vec<Row> = angles
        .iter()
        .map(|&a| {
            let (e_t, omega, rebound, _) = oblique(a, 1000.0);
            (a, e_t, omega * r / speed, rebound)
        })
        .collect();
    let mut csv = String::from("angle_deg,e_t,spin_r_over_v,rebound_deg\n");
    for (a, et, w, rb) in &rows {
        csv.push_str(&format!("{a},{et},{w},{rb}\n"));
    }
    std::fs::write(dir.join("test4.csv"), csv).unwrap();
    // Rigid bodies: rolling (e_t = 5/7, ω R = 5/7 v_t, rebound 0) up to the limit angle,
    // gross sliding beyond (e_t = 1 − μ (1 + e)/tan θ, ω R = 5/2 μ (1 + e) v_n).
    let fine: Vec<f64> = (1..=176).map(|k| 0.5 * k as f64).collect();
    let rigid = |a: f64| -> (f64, f64, f64) {
        let th = a.to_radians();
        let (vt, vn) = (th.sin(), th.cos());
        if a < limit {
            (5.0 / 7.0, 5.0 / 7.0 * vt, 0.0)
        } else {
            let et = 1.0 - mu * (1.0 + e) / th.tan();
            let w = 2.5 * mu * (1.0 + e) * vn;
            (et, w, ((et * vt - w) / (e * vn)).atan().to_degrees())
        }
    };
    let blue = (31, 119, 180);
    let panel =
        |title: &str, y: &str, pick: &dyn Fn(&Row) -> f64, theory: &dyn Fn(f64) -> f64| Figure {
            title: title.into(),
            x_label: "incident angle (°)".into(),
            y_label: y.into(),
            curves: vec![
                Curve {
                    label: Some("rigid body: rolling, then gross sliding".into()),
                    colour: BLACK_RGB,
                    points: fine.iter().map(|&a| (a, theory(a))).collect(),
                    mark: Mark::Dashed,
                },
                Curve {
                    label: Some("unjam, Hertz–Mindlin".into()),
                    colour: blue,
                    points: rows.iter().map(|q| (q.0, pick(q))).collect(),
                    mark: Mark::Points,
                },
            ],
            x_range: Some((0.0, 90.0)),
            ..Default::default()
        };
    let figures = [
        (
            "test4_tangential_restitution",
            panel(
                "Chung & Ooi test 4: tangential restitution",
                "e_t = v_t'/v_t",
                &|q| q.1,
                &|a| rigid(a).0,
            ),
        ),
        (
            "test4_spin",
            panel(
                "Chung & Ooi test 4: rebound spin",
                "ω R / |v|",
                &|q| q.2,
                &|a| rigid(a).1,
            ),
        ),
        (
            "test4_rebound_angle",
            panel(
                "Chung & Ooi test 4: rebound angle of the contact point",
                "tan⁻¹((v_t' − ω R)/v_n') (°)",
                &|q| q.3,
                &|a| rigid(a).2,
            ),
        ),
    ];
    for (stem, fig) in figures {
        save(&fig, &dir.join(stem)).unwrap();
    }
}

/// Test 5: oblique impacts on the plane at a constant normal speed of 5 m/s and tangential
/// speeds of 0.1–70 m/s, steel and polyethylene, μ_p = 0.3, elastic (e = 1). In Maw, Barber &
/// Fawcett's normalised variables (Chung & Ooi's Figs. 14–15): the incident angle
/// ψ₁ = v_t/(μ v_n), the recoil angle of the contact point ψ₂ = (v_t' − ω R)/(μ v_n') and the
/// spin R ω/(μ v_n). Hertz's theory is scale-free, so R (here 10 mm) does not enter them.
#[test]
fn test_5_oblique_impacts_at_constant_normal_speed() {
    let (r, mu, e, vn): (f64, f64, f64, f64) = (0.01, 0.3, 1.0, 5.0);
    // Gross sliding from ψ₁ > 7/2 (1 + e) = 7.
    let sliding = 3.5 * (1.0 + e);
    for (name, m) in [("steel", STEEL), ("polyethylene", POLYETHYLENE)] {
        let (young, nu, rho) = m;
        let e_star = 1.0 / ((1.0 - nu * nu) / young * (1.0 + 1e-3));
        let (delta, _, t_c) = elastic_impact(e_star, r, sphere_mass(r, rho), vn);
        // The torque's arm is R − δ/2, at most δ_max/(2R) short of the rigid-body R (0.4 %
        // for steel, 1.3 % for polyethylene): the spin is held to that, and ψ₂, which holds
        // R ω, to 5/2 (1 + e) times it.
        let arm = 0.5 * delta / r;
        println!("Chung & Ooi test 5, {name}: ψ₁, ψ₂, R ω/(μ v_n), e_n");
        let mut curve = Vec::new();
        for vt in [
            0.1, 0.3, 0.5, 1.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 70.0,
        ] {
            let mut s = setup(m, e, mu, r, t_c / 1000.0, true);
            s.add_sphere(
                0,
                DVec3::new(0.0, 0.0, r + 1e-6),
                r,
                rho,
                DVec3::new(vt, 0.0, -vn),
            )
            .unwrap();
            let out = collide(&mut s, DVec3::Z, |s| s.particles()[0].position.z - r);
            let (psi1, e_n) = (vt / (mu * vn), out.velocity.z / vn);
            let psi2 = (out.velocity.x - out.spin.y * r) / (mu * out.velocity.z);
            // (A sphere moving +x spins +y as it rolls; Chung & Ooi plot the spin negative.)
            let spin = -out.spin.y * r / (mu * vn);
            println!("  {psi1:7.3}  {psi2:8.4}  {spin:8.4}  {e_n:.5}");
            assert!((e_n - 1.0).abs() < 1e-3, "elastic: e_n = {e_n}");
            // The tangential impulse is at most μ_p J_n: the spin never passes the sliding
            // value −5/2 (1 + e).
            assert!(
                spin >= -2.5 * (1.0 + e_n) * (1.0 + 1e-3) && spin < 0.0,
                "spin {spin}"
            );
            if psi1 > 1.3 * sliding {
                // Gross sliding: ψ₂ = ψ₁ − 7/2 (1 + e_n)/e_n, spin −5/2 (1 + e_n).
                let want = psi1 - 3.5 * (1.0 + e_n) / e_n;
                println!("    ψ₂ theory {want:.4}");
                let tol = 2.5 * (1.0 + e_n) * arm + 1e-3;
                assert!(
                    (psi2 - want).abs() < tol,
                    "ψ₂ at ψ₁ = {psi1}: {psi2} against {want}"
                );
                close(
                    &format!("spin at ψ₁ = {psi1:.2}"),
                    spin,
                    -2.5 * (1.0 + e_n),
                    arm,
                );
            }
            curve.push((psi1, psi2, spin));
        }
        // Friction always turns the contact point's velocity back: ψ₂ < ψ₁ (a frictionless
        // bounce keeps ψ₂ = ψ₁) at every angle, and below gross sliding ψ₂ passes through a
        // negative minimum, as in Chung & Ooi's Fig. 14, where the elastic theory of the
        // stick–slip regime gives way to rolling and sliding.
        assert!(curve.iter().all(|c| c.1 < c.0), "{name}: ψ₂ ≥ ψ₁ somewhere");
        let min = curve.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        assert!(min < -0.5, "{name}: ψ₂ never below −0.5 ({min})");
    }
}

/// Tests 6–8 share the benchmark's setting: spheres of R = 0.1 m meeting at a normal speed of
/// 0.2 m/s, μ_p = 0.4, e = 0.5, with the contact point slipping at V_st through spin alone,
/// over incident angles tan θ = V_st/V_cn of 5–85° in steps of 5°. Their materials:
/// aluminium alloy (E = 70 GPa, ν = 0.33, ρ = 2700 kg/m³), nylon (2.5 GPa, 0.4, 1000) and
/// copper (120 GPa, 0.35, 8900).
const AL_ALLOY_6: (f64, f64, f64) = (7.0e10, 0.33, 2700.0);
const NYLON: (f64, f64, f64) = (2.5e9, 0.40, 1000.0);
const COPPER: (f64, f64, f64) = (1.2e11, 0.35, 8900.0);
const SPIN_CASE: (f64, f64, f64, f64) = (0.1, 0.4, 0.5, 0.2);

/// Sets the angular velocity of the sphere with id `id`.
fn set_spin(s: &mut Simulation, id: u32, w: DVec3) {
    let world = s.world_mut();
    for (pid, mut a) in world
        .query::<(
            &unjam::world::ParticleId,
            &mut unjam::world::AngularVelocity,
        )>()
        .iter_mut(world)
    {
        if pid.0 == id {
            a.0 = w;
        }
    }
}

/// What the theory of a sliding impact gives, and what bounds every impact, in Chung & Ooi's
/// normalised variables for tests 6 and 8. A tangential impulse J_t changes the relative
/// velocity of the contact points by J_t (1/m₁ + 1/m₂ + R₁²/I₁ + R₂²/I₂) = 7/2 J_t/m*. The
/// Coulomb cap holds |F_t| ≤ μ_p |f_n| at every step, so |J_t| ≤ μ_p ∫|f_n| dt, which is
/// J_n = m* (1 + e_n) V_cn where f_n never pulls, and more where the dashpot pulls at the end
/// of contact (the Hertz law unclipped: 6.7 % more at e = 0.5). With
/// χ = 7/2 μ_p ∫|f_n| dt/(m* V_st), the tangential restitution of the contact point
/// β = −V_st'/V_st is χ − 1 in gross sliding and never above it; the impulse opposes the
/// slip, so β ≥ −1; and the tangent of the recoil angle V_st'/V_cn' is
/// (1 − χ) V_st/(e_n V_cn) in gross sliding.
struct Spun {
    chi: f64,
    beta: f64,
    recoil: f64,
}

fn check_spun(name: &str, tan_in: f64, got: &Spun, e_n: f64, vn: f64, vst: f64, slack: f64) {
    // The contact slides throughout from χ < 1 on only in the rigid-body limit; the
    // tangential spring's compliance keeps it stuck a little longer at its start, so (as for
    // test 5) the sliding values are held from 1.3 times that angle on: χ ≤ 1/1.3.
    let sliding = got.chi <= 1.0 / 1.3;
    println!(
        "  {name}: tan θ {tan_in:6.3}  χ {:6.3}  β {:+.5}  tan recoil {:+.5}{}",
        got.chi,
        got.beta,
        got.recoil,
        if sliding { "  (sliding)" } else { "" }
    );
    assert!(
        got.beta >= -1.0 - 1e-9 && got.beta <= got.chi - 1.0 + slack,
        "{name} at tan θ = {tan_in}: β = {} outside [−1, χ − 1 = {}]",
        got.beta,
        got.chi - 1.0
    );
    if sliding {
        let want = got.chi - 1.0;
        assert!(
            (got.beta - want).abs() < slack,
            "{name} at tan θ = {tan_in}: β = {} against {want}",
            got.beta
        );
        let want = (1.0 - got.chi) * vst / (e_n * vn);
        assert!(
            (got.recoil - want).abs() < slack * vst / (e_n * vn),
            "{name} at tan θ = {tan_in}: tan recoil = {} against {want}",
            got.recoil
        );
    }
}

/// Test 6: a sphere spinning so that its contact point slips at V_st hits the plane (1000
/// times stiffer) head-on at V_cn. Its torque's arm is R − δ/2, so the spin part (5/7) of
/// the change of V_st is short by up to δ_max/(2R) (2.5e-4 for the aluminium alloy, 6e-4 for
/// nylon): β is held to χ δ_max/R, plus 1e-4 for the ends of contact between steps.
#[test]
fn test_6_impacts_of_a_spinning_sphere_on_the_plane() {
    let (r, mu, e, vn) = SPIN_CASE;
    for (name, m) in [("aluminium alloy", AL_ALLOY_6), ("nylon", NYLON)] {
        let (young, nu, rho) = m;
        let mass = sphere_mass(r, rho);
        let e_star = 1.0 / ((1.0 - nu * nu) / young * (1.0 + 1e-3));
        let (delta, _, t_c) = elastic_impact(e_star, r, mass, vn);
        println!("Chung & Ooi test 6, {name} (δ_max/R = {:.2e}):", delta / r);
        let mut positive_beta = false;
        for deg in (1..=17).map(|i| 5.0 * i as f64) {
            let tan_in = f64::tan(deg * std::f64::consts::PI / 180.0);
            let vst = vn * tan_in;
            let mut s = setup(m, e, mu, r, t_c / 1000.0, true);
            s.add_sphere(0, DVec3::new(0.0, 0.0, r + 1e-6), r, rho, -DVec3::Z * vn)
                .unwrap();
            // ω about −y moves the contact point (at −R z) along +x: V_st = v_x − ω_y R.
            set_spin(&mut s, 0, -DVec3::Y * vst / r);
            let out = collide(&mut s, DVec3::Z, |s| s.particles()[0].position.z - r);
            let e_n = out.velocity.z / vn;
            let vst_after = out.velocity.x - out.spin.y * r;
            let got = Spun {
                chi: 3.5 * mu * out.abs_normal_impulse / (mass * vst),
                beta: -vst_after / vst,
                recoil: vst_after / out.velocity.z,
            };
            assert!((e_n - e).abs() < 2e-3, "{name}: e_n = {e_n}");
            check_spun(name, tan_in, &got, e_n, vn, vst, got.chi * delta / r + 1e-4);
            positive_beta |= got.beta > 0.0;
        }
        // Below gross sliding the tangential compliance turns the contact point's slip back
        // (β > 0), as in Maw, Barber & Fawcett's theory and Chung & Ooi's figure for this
        // test; a contact that only stuck would leave β = 0.
        assert!(positive_beta, "{name}: the slip never reversed");
    }
}

/// Test 7: two identical spheres meet head-on at ±V_cn, spinning at equal and opposite
/// angular velocities ω₁ = −ω₂ = ω about the same axis (ω = V_cn/R tan θ, θ = 5–85°:
/// 0.17–23 rad/s). Their contact points then move together: there is no slip, so the
/// theory is that nothing tangential happens: each sphere leaves with its spin and with no
/// tangential velocity, whatever ω. The relative velocity ω₁ × a n − ω₂ × (−a n) is zero
/// in floating point too, so both are held to 1e-12; a sign slip in the relative velocity
/// or the torque would turn spin into sliding here. The normal rebound is e's (2e-3).
#[test]
fn test_7_two_identical_spheres_with_opposite_spins() {
    let (r, mu, e, vn) = SPIN_CASE;
    for (name, m) in [("aluminium alloy", AL_ALLOY_6), ("copper", COPPER)] {
        let (young, nu, rho) = m;
        let mass = sphere_mass(r, rho);
        let e_star = young / (2.0 * (1.0 - nu * nu));
        let (_, _, t_c) = elastic_impact(e_star, 0.5 * r, 0.5 * mass, 2.0 * vn);
        println!("Chung & Ooi test 7, {name}: ω, ω₁', v_t1', e_n");
        for deg in (1..=17).map(|i| 5.0 * i as f64) {
            let w = vn / r * f64::tan(deg * std::f64::consts::PI / 180.0);
            let mut s = setup(m, e, mu, r, t_c / 1000.0, false);
            s.add_sphere(0, DVec3::new(-r - 1e-6, 0.0, 0.0), r, rho, DVec3::X * vn)
                .unwrap();
            s.add_sphere(0, DVec3::new(r + 1e-6, 0.0, 0.0), r, rho, -DVec3::X * vn)
                .unwrap();
            set_spin(&mut s, 0, DVec3::Y * w);
            set_spin(&mut s, 1, -DVec3::Y * w);
            collide(&mut s, DVec3::X, |s| {
                let p = s.particles();
                p[1].position.x - p[0].position.x - 2.0 * r
            });
            let p = s.particles();
            let e_n = (p[1].velocity.x - p[0].velocity.x) / (2.0 * vn);
            println!(
                "  {w:7.3}  {:7.3}  {:+.2e}  {e_n:.5}",
                p[0].angular_velocity.y, p[0].velocity.z
            );
            assert!((e_n - e).abs() < 2e-3, "{name}: e_n = {e_n}");
            for (q, want) in [(&p[0], w), (&p[1], -w)] {
                assert!(
                    (q.angular_velocity - DVec3::Y * want).length() <= 1e-12 * w,
                    "{name} at ω = {w}: spin {} (want {want} about y)",
                    q.angular_velocity
                );
                assert!(
                    q.velocity.y.hypot(q.velocity.z) <= 1e-12 * vn,
                    "{name} at ω = {w}: tangential velocity {}",
                    q.velocity
                );
            }
        }
    }
}

/// Beyond test 7: the same impact with both spheres spinning the same way, so that their
/// contact points slip at 2 ω R. By symmetry the spheres leave with equal and opposite
/// tangential velocities and equal spins; well above tan θ = 7/2 μ (1 + e) (64.5°) they
/// slide throughout, and each takes the impulse J_t = μ_p ∫|f_n| dt: v_t' = J_t/m and
/// ω' = ω − R J_t/I (its arm R − δ/2: 3e-4 here).
#[test]
fn two_identical_spheres_spinning_the_same_way_slide_with_the_coulomb_impulse() {
    let (r, mu, e, vn) = SPIN_CASE;
    let (young, nu, rho) = AL_ALLOY_6;
    let mass = sphere_mass(r, rho);
    let e_star = young / (2.0 * (1.0 - nu * nu));
    let (delta, _, t_c) = elastic_impact(e_star, 0.5 * r, 0.5 * mass, 2.0 * vn);
    for deg in [75.0, 80.0, 85.0] {
        let w = vn / r * f64::tan(deg * std::f64::consts::PI / 180.0);
        let mut s = setup(AL_ALLOY_6, e, mu, r, t_c / 1000.0, false);
        s.add_sphere(0, DVec3::new(-r - 1e-6, 0.0, 0.0), r, rho, DVec3::X * vn)
            .unwrap();
        s.add_sphere(0, DVec3::new(r + 1e-6, 0.0, 0.0), r, rho, -DVec3::X * vn)
            .unwrap();
        set_spin(&mut s, 0, DVec3::Y * w);
        set_spin(&mut s, 1, DVec3::Y * w);
        let out = collide(&mut s, DVec3::X, |s| {
            let p = s.particles();
            p[1].position.x - p[0].position.x - 2.0 * r
        });
        let p = s.particles();
        let e_n = (p[1].velocity.x - p[0].velocity.x) / (2.0 * vn);
        assert!((e_n - e).abs() < 2e-3, "e_n = {e_n}");
        let j_t = mu * out.abs_normal_impulse;
        println!("same-way spins at {deg}°: e_n = {e_n:.5}");
        // Sphere 0's contact point (at +R x) moves −z at ω R: friction pushes it +z.
        close("v_t1' (m/s)", p[0].velocity.z, j_t / mass, 1e-3);
        close("v_t2' (m/s)", p[1].velocity.z, -j_t / mass, 1e-3);
        let dw = r * j_t / (0.4 * mass * r * r);
        close("ω₁' (rad/s)", p[0].angular_velocity.y, w - dw, delta / r);
        close("ω₂' (rad/s)", p[1].angular_velocity.y, w - dw, delta / r);
    }
}

/// Test 8: a sphere of R₁ = 0.1 m spinning so that its contact point slips at V_st meets a
/// resting sphere of R₂ = 3 R₁ (the widest size ratio a run takes) of the same material head-on at V_cn. The theory of test 6
/// holds for any two spheres with the relative velocity of the contact points and the pair's
/// m* (see `Spun`); each sphere also takes the impulse: Δv₁ = −(J_n, J_t)/m₁,
/// v₂ = (J_n, J_t)/m₂, Δω_i = R_i J_t/I_i, in gross sliding J_t = μ_p ∫|f_n| dt. Tolerance as
/// in test 6 (the arms R_i − δ/2); the line of centres turns by less than 1e-4 rad while they
/// touch.
#[test]
fn test_8_a_spinning_sphere_meets_a_larger_resting_sphere() {
    let (r1, mu, e, vn) = SPIN_CASE;
    let r2 = 3.0 * r1;
    for (name, m) in [("aluminium alloy", AL_ALLOY_6), ("nylon", NYLON)] {
        let (young, nu, rho) = m;
        let (m1, m2) = (sphere_mass(r1, rho), sphere_mass(r2, rho));
        let m_eff = m1 * m2 / (m1 + m2);
        let e_star = young / (2.0 * (1.0 - nu * nu));
        let (delta, _, t_c) = elastic_impact(e_star, r1 * r2 / (r1 + r2), m_eff, vn);
        println!(
            "Chung & Ooi test 8, {name} (δ_max/R₁ = {:.2e}):",
            delta / r1
        );
        let mut positive_beta = false;
        for deg in (1..=17).map(|i| 5.0 * i as f64) {
            let tan_in = f64::tan(deg * std::f64::consts::PI / 180.0);
            let vst = vn * tan_in;
            let mut s = setup(m, e, mu, r1, t_c / 1000.0, false);
            s.add_sphere(0, DVec3::new(-r1 - 1e-6, 0.0, 0.0), r1, rho, DVec3::X * vn)
                .unwrap();
            s.add_sphere(0, DVec3::new(r2 + 1e-6, 0.0, 0.0), r2, rho, DVec3::ZERO)
                .unwrap();
            // ω₁ about −y moves sphere 1's contact point (at +R₁ x) along +z at ω R₁.
            set_spin(&mut s, 0, -DVec3::Y * vst / r1);
            let out = collide(&mut s, DVec3::X, |s| {
                let p = s.particles();
                p[1].position.x - p[0].position.x - r1 - r2
            });
            let p = s.particles();
            let vcn_after = p[1].velocity.x - p[0].velocity.x;
            let e_n = vcn_after / vn;
            // Contact points: sphere 1's at +R₁ x, sphere 2's at −R₂ x; ω × (±R x) along z
            // is ∓ω_y R.
            let c1 = p[0].velocity.z - p[0].angular_velocity.y * r1;
            let c2 = p[1].velocity.z + p[1].angular_velocity.y * r2;
            let vst_after = c1 - c2;
            let got = Spun {
                chi: 3.5 * mu * out.abs_normal_impulse / (m_eff * vst),
                beta: -vst_after / vst,
                recoil: vst_after / vcn_after,
            };
            assert!((e_n - e).abs() < 2e-3, "{name}: e_n = {e_n}");
            let slack = got.chi * delta / r1 + 1e-4;
            check_spun(name, tan_in, &got, e_n, vn, vst, slack);
            positive_beta |= got.beta > 0.0;
            if got.chi <= 1.0 / 1.3 {
                let j_n = m_eff * (1.0 + e_n) * vn;
                let j_t = mu * out.abs_normal_impulse;
                close("  v₁ normal", p[0].velocity.x, vn - j_n / m1, 1e-3);
                close("  v₂ normal", p[1].velocity.x, j_n / m2, 1e-3);
                // Friction on sphere 1 opposes its slip (+z): −z; on sphere 2, +z.
                close("  v₁ tangential", p[0].velocity.z, -j_t / m1, 1e-3);
                close("  v₂ tangential", p[1].velocity.z, j_t / m2, 1e-3);
                let w1 = -vst / r1 + r1 * j_t / (0.4 * m1 * r1 * r1);
                close("  ω₁", p[0].angular_velocity.y, w1, delta / r1);
                let w2 = r2 * j_t / (0.4 * m2 * r2 * r2);
                close("  ω₂", p[1].angular_velocity.y, w2, delta / r1);
            }
        }
        assert!(positive_beta, "{name}: the slip never reversed");
    }
}
