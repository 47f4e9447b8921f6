//! Claim: with `cohesion: "jkr"` a sphere stuck to a wall comes off when the pull on it
//! reaches the JKR pull-off force F_c = 3/2 π w R* (Johnson, Kendall & Roberts 1971; R* = R
//! against a wall), and not before: the pull is ramped up slowly (force control), so the
//! sphere parts where the quasi-static theory says. It rests where the JKR force balances
//! its weight; and a sphere within the neck's range of a wall that it never touched feels
//! nothing (the loading and unloading hysteresis; the branch itself is checked step by
//! step in the kernel's tests). With the linear reversible adhesive (MercuryDPM's), a sphere
//! hangs under a ceiling at k δ = f_a − m g, and a sphere within the adhesive's range is
//! pulled in at (f_a − k_a s)/m, before any contact.

use glam::DVec3;
use unjam::Simulation;
use unjam::physics::contact::WallContactStore;
use unjam::physics::contact::cohesion_jkr::{
    break_overlap, contact_radius, normal_force, pull_off_force,
};
use unjam::world::{CohesionLaw, ContactParams, Gravity, Wall};

use super::common::*;

const G: f64 = 9.81;
const YOUNG: f64 = 1e7;
const NU: f64 = 0.25;
const DT: f64 = 2e-6;

/// Hertz–Mindlin at E = 10 MPa, ν = 0.25, e = 0.3, with JKR of work of adhesion `w`.
fn jkr(w: f64) -> ContactParams {
    let mut p = ContactParams::hertz_mindlin((YOUNG, NU), None, 0.3, 0.5).unwrap();
    p.model.cohesion = CohesionLaw::Jkr;
    p.surface_energy = w;
    p.validate().unwrap();
    p
}

/// A sphere settled on a floor for 30 ms under gravity −z.
fn on_the_floor(p: ContactParams) -> Simulation {
    let mut s = sphere_on_floor(p, DT, DVec3::new(0.0, 0.0, -G), -1e-7);
    s.run(15_000).unwrap();
    s
}

fn set_gravity(s: &mut Simulation, gz: f64) {
    s.world_mut().resource_mut::<Gravity>().0 = DVec3::new(0.0, 0.0, gz);
}

#[test]
fn a_jkr_sphere_rests_where_its_force_balances_its_weight_and_parts_at_the_pull_off_force() {
    // w such that F_c = 5 m g: the sphere is pulled off by an upward "gravity" of 5 g.
    let fc_over_w = pull_off_force(RADIUS, 1.0);
    let w = 5.0 * mass() * G / fc_over_w;
    let p = jkr(w);
    let mut s = on_the_floor(p);
    // At rest: F_JKR(a(δ)) = m g on the stable branch.
    let delta = RADIUS - s.particles()[0].position.z;
    let (e_star, r) = (p.contact_modulus, RADIUS);
    let f = normal_force(contact_radius(delta, r, e_star, w).unwrap(), r, e_star, w);
    println!(
        "jkr at rest: δ = {delta:.4e} m, F_JKR = {f:.5e} N, m g = {:.5e} N",
        mass() * G
    );
    // The settled bounce is gone after 30 ms (e = 0.3): 1e-4 of m g.
    assert!((f / (mass() * G) - 1.0).abs() < 1e-4, "{f}");
    // Then undamped (e = 1), so that the contact force is JKR's alone and no dashpot adds to
    // the pull as the sphere leaves. Ramp the pull from −g to +6 g over 0.1 s, 10 steps at a time (the pull moves by 0.03 %
    // of F_c between changes), until the sphere has left the neck's range; note the largest
    // pull the contact exerted on the way (its normal force, sampled at every change).
    let mut elastic = p;
    elastic.set_restitution(1.0).unwrap();
    s.set_materials(unjam::world::Materials::uniform("glass", elastic))
        .unwrap();
    let (changes, steps) = (5000, 10);
    let (mut parted, mut pull) = (false, 0.0f64);
    for k in 0..changes {
        let gz = -G + 7.0 * G * k as f64 / changes as f64;
        set_gravity(&mut s, gz);
        s.run(steps).unwrap();
        let walls = s.world().resource::<WallContactStore>();
        for (_, st) in walls.touching_states() {
            pull = pull.max(-st.normal_force);
        }
        if s.particles()[0].position.z - RADIUS > -break_overlap(r, e_star, w) {
            parted = true;
            break;
        }
    }
    assert!(parted, "the sphere comes off below 6 g");
    let fc = pull_off_force(r, w);
    println!("jkr pull-off: the largest pull {pull:.6e} N, F_c = 3/2 π w R = {fc:.6e} N");
    // The JKR force never pulls harder than F_c (at a_f), and a quasi-static ramp reaches it:
    // the pull moves by 0.03 % of F_c between changes and the contact's own time (~20 µs) is
    // 2e-4 of the ramp. 1 % holds the pull-off to JKR's, far below the 11 % between F_c and
    // the pull at first touch (4/3 π w R) or the 44 % to that at break-off (5/6 π w R).
    assert!(pull <= fc * (1.0 + 1e-9), "pull {pull} above F_c = {fc}");
    assert!(
        (pull / fc - 1.0).abs() < 0.01,
        "the largest pull {pull}, F_c = {fc}"
    );
}

#[test]
fn a_sphere_that_never_touched_feels_no_jkr_neck() {
    // Released at rest at a gap of half the neck's range, without gravity: it stays (JKR
    // forms a contact only on touching), where a formed neck would pull it in.
    let w = 0.05;
    let p = jkr(w);
    let dc = break_overlap(RADIUS, p.contact_modulus, w);
    let mut s = sim(p, DT, DVec3::ZERO, 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    let z = RADIUS - 0.5 * dc;
    s.add_sphere(0, DVec3::new(0.0, 0.0, z), RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    s.run(1000).unwrap();
    assert_eq!(s.particles()[0].position.z, z, "untouched");
    assert_eq!(s.particles()[0].velocity, DVec3::ZERO);
}

/// The paper's linear law with the linear reversible adhesive f_a, k_a.
fn adhesive(f_a: f64, k_a: f64) -> ContactParams {
    let mut p = ContactParams::default();
    p.model.cohesion = CohesionLaw::LinearAdhesive;
    p.adhesion_force = f_a;
    p.adhesion_stiffness = k_a;
    p.validate().unwrap();
    p
}

#[test]
fn a_linear_adhesive_holds_a_sphere_under_a_ceiling_and_pulls_one_in_from_its_range() {
    let (f_a, k_a) = (3.0 * mass() * G, 2.0); // range f_a/k_a = 19 µm
    let p = adhesive(f_a, k_a);
    // Hanging under a ceiling at z = 0: k δ = f_a − m g (the spring pushes down).
    let mut s = sim(p, DT, DVec3::new(0.0, 0.0, -G), 1);
    s.add_wall(Wall::plane(DVec3::ZERO, -DVec3::Z, 0)).unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, -(RADIUS - 1e-7)),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s.run(15_000).unwrap();
    let delta = RADIUS + s.particles()[0].position.z;
    let want = (f_a - mass() * G) / p.normal_stiffness;
    println!("linear adhesive: hanging at δ = {delta:.5e} m (theory {want:.5e})");
    // Settled for 30 ms (e ≈ 0.88 at the paper's constants: ~100 periods): 1e-4.
    assert!(
        (delta / want - 1.0).abs() < 1e-4,
        "δ = {delta}, theory {want}"
    );
    // Without gravity, at a gap s of a third of the range: pulled in at (f_a − k_a s)/m,
    // before it touches.
    let gap = f_a / k_a / 3.0;
    let mut s = sim(p, DT, DVec3::ZERO, 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS + gap),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s.run(1).unwrap();
    let a = s.particles()[0].velocity.z / DT;
    let want = -(f_a - k_a * gap) / mass();
    // One step of velocity Verlet from rest averages the force at the start and at the
    // position ½ a Δt² (4e-11 m) closer, which k_a moves by 3e-6 of the whole: 1e-5.
    assert!((a / want - 1.0).abs() < 1e-5, "a = {a}, theory {want}");
    s.run(20_000).unwrap();
    assert!(s.particles()[0].position.z < RADIUS, "it reaches the floor");
}
