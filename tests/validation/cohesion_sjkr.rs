//! Claim: LIGGGHTS's simplified JKR cohesion (`cohesion: "sjkr"`, F = k_c A with A the area
//! of the intersection circle) holds a sphere at the static overlap where the forces balance:
//! resting on a floor, 4/3 E* √R δ^{3/2} = m g + π k_c (2Rδ − δ²); hanging under a ceiling,
//! 4/3 E* √R δ^{3/2} + m g = π k_c (2Rδ − δ²), on the stable (larger) root; and a sphere whose
//! cohesion cannot carry its weight, max over δ of the pull less the spring below m g, falls
//! off the ceiling. With the Hertz normal law, whose repulsion outgrows the cohesion's
//! ∝ δ pull, so that both equilibria exist and are stable.

use glam::DVec3;
use unjam::Simulation;
use unjam::world::{CohesionLaw, ContactParams, Wall};

use super::common::*;

const G: f64 = 9.81;
/// E = 10 MPa, ν = 0.25: E* = E/(2(1 − ν²)) of the one material (wall included).
const YOUNG: f64 = 1e7;
const NU: f64 = 0.25;

fn sjkr(k_c: f64) -> ContactParams {
    let mut p = ContactParams::hertz_mindlin((YOUNG, NU), None, 0.3, 0.5).unwrap();
    p.model.cohesion = CohesionLaw::Sjkr;
    p.cohesion_energy_density = k_c;
    p.validate().unwrap();
    p
}

/// The sphere against a wall at z = 0 with normal `up` (floor: +z; ceiling: −z), gravity
/// −z, after 0.03 s: its overlap with the wall, m.
fn overlap_after(k_c: f64, ceiling: bool) -> f64 {
    let mut s: Simulation = sim(sjkr(k_c), 2e-6, DVec3::new(0.0, 0.0, -G), 1);
    let normal = if ceiling { -DVec3::Z } else { DVec3::Z };
    s.add_wall(Wall::plane(DVec3::ZERO, normal, 0)).unwrap();
    // Touching, with 1e-7 m of overlap.
    let z = if ceiling {
        -(RADIUS - 1e-7)
    } else {
        RADIUS - 1e-7
    };
    s.add_sphere(0, DVec3::new(0.0, 0.0, z), RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    s.run(15_000).unwrap();
    RADIUS - s.particles()[0].position.z.abs()
}

/// The root in (lo, hi) of f, by bisection (f changes sign there).
fn root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f(lo) > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn sjkr_cohesion_holds_a_sphere_where_the_forces_balance() {
    let e_star = YOUNG / (2.0 * (1.0 - NU * NU));
    let spring = |d: f64| 4.0 / 3.0 * e_star * RADIUS.sqrt() * d.powf(1.5);
    let mg = mass() * G;
    let k_c = 1e5;
    let pull = |d: f64| std::f64::consts::PI * k_c * (2.0 * RADIUS * d - d * d);
    // On the floor: spring = weight + pull, one root.
    let want = root(|d| spring(d) - mg - pull(d), 1e-12, 0.1 * RADIUS);
    let got = overlap_after(k_c, false);
    println!("floor: δ = {got:.6e} m (balance {want:.6e})");
    // The damped oscillation (e = 0.3, ~100 periods in 0.03 s) has decayed far below 1e-4 of
    // δ; 1e-4 allows for what is left of it.
    assert!(
        (got / want - 1.0).abs() < 1e-4,
        "floor: δ {got}, balance {want}"
    );
    // Under the ceiling: spring + weight = pull, the stable root above the pull's peak
    // excess (d/dδ (pull − spring) = 0 at δ*).
    let excess = |d: f64| pull(d) - spring(d) - mg;
    let peak = root(
        |d| std::f64::consts::PI * k_c * (2.0 * RADIUS - 2.0 * d) - 1.5 * spring(d) / d,
        1e-12,
        0.1 * RADIUS,
    );
    assert!(excess(peak) > 0.0, "the cohesion carries the weight");
    let want = root(excess, peak, 0.1 * RADIUS);
    let got = overlap_after(k_c, true);
    println!("ceiling: δ = {got:.6e} m (balance {want:.6e})");
    assert!(
        (got / want - 1.0).abs() < 1e-4,
        "ceiling: δ {got}, balance {want}"
    );
    // A hundred times weaker cohesion cannot carry the weight: the sphere falls off.
    let k_weak = 1e3;
    let weak = |d: f64| std::f64::consts::PI * k_weak * (2.0 * RADIUS * d - d * d) - spring(d);
    let most = (1..2000)
        .map(|k| weak(k as f64 * 1e-12))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        most < mg,
        "the weak cohesion's most {most} N is below m g {mg} N"
    );
    let got = overlap_after(k_weak, true);
    assert!(got < -RADIUS, "the sphere fell: overlap {got}");
}
