//! Claim: with `twisting: "sds"`, a sphere spinning about its contact normal on a floor
//! slows at the constant rate of its capped torque, α = μ_o R |f_n| / I = 5 μ_o g / (2 R)
//! (the torque at its Coulomb limit μ_o R* |f_n|, R* = R against a wall, f_n = m g), and
//! comes to rest at t = ω₀/α; without a twisting law it spins for ever, since neither the
//! sliding nor the rolling spring sees a spin about the normal (the motivation of LAMMPS's
//! `twisting` models; Luding, *Granular Matter* 10, 235 (2008), §2.4). Between two
//! materials the pair twists with the harmonic mean of their μ_o, or with the pair's own.

use glam::DVec3;
use unjam::Simulation;
use unjam::world::{AngularVelocity, ContactParams, TwistingLaw};

use super::common::*;

const G: f64 = 9.81;
const DT: f64 = 2e-6;

/// The paper's law (μ_p = 0.5, μ_r = 0.05), with the twist spring of `mu_o` if it is > 0.
fn law(mu_o: f64) -> ContactParams {
    let mut p = ContactParams::default();
    if mu_o > 0.0 {
        p.model.twisting = TwistingLaw::Sds;
        p.twisting_stiffness_ratio = 0.4;
        p.twisting_damping_ratio = 0.4;
        p.twisting_friction = mu_o;
    }
    p
}

/// A sphere settled on the floor for 20 ms, then set spinning at `w0` about the normal: the
/// simulation, ready to run.
fn spinning(p: ContactParams, w0: f64) -> Simulation {
    let mut s = sphere_on_floor(p, DT, DVec3::new(0.0, 0.0, -G), 0.0);
    s.run(10_000).unwrap();
    let w = s.world_mut();
    for mut a in w.query::<&mut AngularVelocity>().iter_mut(w) {
        a.0 = DVec3::Z * w0;
    }
    s
}

fn spin(s: &mut Simulation) -> f64 {
    s.particles()[0].angular_velocity.z
}

#[test]
fn a_spin_about_the_normal_decays_at_the_capped_torque_and_stops() {
    let (w0, mu_o) = (20.0, 0.1);
    let alpha = 2.5 * mu_o * G / RADIUS;
    let stop = w0 / alpha; // 4.08 ms
    let mut s = spinning(law(mu_o), w0);
    s.run(500).unwrap(); // 1 ms
    let w1 = spin(&mut s);
    s.run(1000).unwrap(); // 3 ms
    let w3 = spin(&mut s);
    let measured = (w1 - w3) / 2e-3;
    println!(
        "twisting sds: ω(1 ms) = {w1:.4}, ω(3 ms) = {w3:.4} rad/s; α = {measured:.1} rad/s² \
         (theory {alpha:.1}); stops at {:.3} ms",
        stop * 1e3
    );
    // The cap uses R* = R, the torque's arm is exact (R* n), and the settled |f_n| is m g to
    // well within 1e-3 (the normal oscillation has decayed for 20 ms, ~250 periods): 0.5 %
    // holds the slope to its theory with room for the residual bounce.
    assert!(
        (measured / alpha - 1.0).abs() < 5e-3,
        "α = {measured}, theory {alpha}"
    );
    assert!(
        (w1 - (w0 - alpha * 1e-3)).abs() < 5e-3 * w0,
        "ω(1 ms) = {w1}, theory {}",
        w0 - alpha * 1e-3
    );
    // Well past the stop (3 × 4.08 ms), only the twist spring's damped ringing is left: the
    // spin is below 0.1 % of ω₀ (it does not reverse into a steady counter-spin).
    s.run(4600).unwrap();
    let late = spin(&mut s);
    assert!(late.abs() < 1e-3 * w0, "ω(12.2 ms) = {late}");
}

#[test]
fn without_a_twisting_law_a_sphere_spins_on_a_floor_for_ever() {
    let w0 = 20.0;
    let mut s = spinning(law(0.0), w0);
    s.run(5000).unwrap(); // 10 ms, 2.5 stops of the twisting sphere
    let w = spin(&mut s);
    // Nothing acts on a spin about the normal: the contact point does not slide and the
    // rolling spring sees only (ω_i − ω_j) × n = 0. Only rounding changes it.
    assert!((w - w0).abs() < 1e-9 * w0, "ω = {w}");
}

/// A sphere of one material spinning on a floor of another: the pair's twisting law is the
/// two materials' mixed one (μ_o the harmonic mean, MercuryDPM's rule) or, where the pair
/// gives its own (`r.pair`, `Materials::set_pair`), that one; measured as in the test above.
fn decay_between(sphere_mu_o: f64, floor_mu_o: f64, pair_mu_o: Option<f64>) -> f64 {
    let (a, b) = (law(sphere_mu_o), law(floor_mu_o));
    let mut materials = unjam::world::Materials::uniform("glass", a);
    let k = materials.add("floor", b);
    let mut pair = ContactParams::mix(&a, &b).unwrap();
    if let Some(mu_o) = pair_mu_o {
        pair.twisting_friction = mu_o;
    }
    materials.set_pair(0, k, pair).unwrap();
    let mut s = Simulation::new(unjam::SimulationConfig {
        dt: DT,
        gravity: DVec3::new(0.0, 0.0, -G),
        skin: 0.1e-3,
        threads: 1,
        materials,
        ..Default::default()
    })
    .unwrap();
    s.add_wall(unjam::world::Wall::plane(DVec3::ZERO, DVec3::Z, k))
        .unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s.run(10_000).unwrap();
    let w = s.world_mut();
    for mut a in w.query::<&mut AngularVelocity>().iter_mut(w) {
        a.0 = DVec3::Z * 20.0;
    }
    s.run(500).unwrap();
    let w1 = spin(&mut s);
    s.run(500).unwrap();
    (w1 - spin(&mut s)) / 1e-3
}

#[test]
fn an_unlike_pair_twists_with_its_mixed_or_its_own_friction() {
    // μ_o = 0.1 on the sphere and 0.3 on the floor mix to 2/(1/0.1 + 1/0.3) = 0.15: the
    // spin slows at 5/2 × 0.15 g/R, 1.5 times the rate at 0.1 (tolerance as above, 0.5 %;
    // the run stops before the spin does: 20 rad/s lasts 2.7 ms at this rate). A pair that
    // gives μ_o = 0.2 slows at 5/2 × 0.2 g/R whatever its materials say.
    for (sphere, floor, pair, mu_o) in [(0.1, 0.3, None, 0.15), (0.1, 0.3, Some(0.2), 0.2)] {
        let alpha = 2.5 * mu_o * G / RADIUS;
        let measured = decay_between(sphere, floor, pair);
        println!("μ_o {sphere} on {floor} (pair {pair:?}): α = {measured:.1}, theory {alpha:.1}");
        assert!(
            (measured / alpha - 1.0).abs() < 5e-3,
            "α = {measured}, theory {alpha}"
        );
    }
}
