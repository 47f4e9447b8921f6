//! Claims on a tilted floor (gravity tilted by θ), a single sphere of the paper's size:
//! - without rolling resistance the sphere rolls without slipping at a = 5/7 g sin θ while
//!   tan θ < 7/2 μ_p, and slides at a = g (sin θ − μ_p cos θ) with ω̇ = 5 μ_p g cos θ / 2R above;
//! - rolling resistance (MercuryDPM arm 2R_eff = 2R against a wall) holds it at rest while
//!   tan θ < 2 μ_r, and with LAMMPS's arm R_eff while tan θ < μ_r; above, a = 5/7 g (sin θ −
//!   (arm/R) μ_r cos θ);
//! - a sphere rolling on a level floor decelerates at 10/7 μ_r g (MercuryDPM arm).

use glam::DVec3;
use unjam::Simulation;
use unjam::world::{ContactParams, RollingArm, Wall};

use super::common::*;

const G: f64 = 9.81;

/// A sphere resting on a floor z = 0 with gravity tilted by `theta` towards +x. Returns the
/// simulation after `settle` steps with the sphere placed at its static overlap.
fn on_incline(params: ContactParams, theta: f64) -> Simulation {
    let g = DVec3::new(G * theta.sin(), 0.0, -G * theta.cos());
    let mut s = sim(params, 1e-5, g, 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    let delta = mass() * G * theta.cos() / params.normal_stiffness;
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS - delta),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s
}

/// Mean acceleration along x between t = 0.01 s and 0.05 s (after the contact springs load).
fn acceleration(s: &mut Simulation) -> (f64, f64, f64) {
    s.run(1000).unwrap();
    let a = s.particles()[0];
    s.run(4000).unwrap();
    let b = s.particles()[0];
    let dt = 0.04;
    let acc = (b.velocity.x - a.velocity.x) / dt;
    let spin = (b.angular_velocity.y - a.angular_velocity.y) / dt;
    let slip = b.velocity.x - RADIUS * b.angular_velocity.y;
    (acc, spin, slip)
}

fn frictional(mu: f64, mu_r: f64) -> ContactParams {
    ContactParams::default().with_mercury_ratios(mu, mu_r)
}

#[test]
fn below_the_slip_angle_a_sphere_rolls_without_slipping_at_five_sevenths_g_sin_theta() {
    let theta: f64 = 20f64.to_radians(); // tan θ = 0.36 < 7/2 · 0.5
    let mut s = on_incline(frictional(0.5, 0.0), theta);
    let (a, _, slip) = acceleration(&mut s);
    let expected = 5.0 / 7.0 * G * theta.sin();
    // The arm is R − δ with δ/R ~ 1e-5 and the sticking spring stretches by |F_t|/k_t ~ 1e-9 m:
    // 1e-3 relative is well above both and far below the 40 % gap to free sliding.
    assert!(
        (a - expected).abs() < 1e-3 * expected,
        "a = {a}, 5/7 g sin θ = {expected}"
    );
    assert!(
        slip.abs() < 1e-4 * a * 0.05,
        "contact point slips at {slip} m/s"
    );
}

#[test]
fn above_the_slip_angle_a_sphere_slides_with_coulomb_friction() {
    let theta: f64 = 30f64.to_radians(); // tan θ = 0.58 > 7/2 · 0.1
    let mu = 0.1;
    let mut s = on_incline(frictional(mu, 0.0), theta);
    let (a, spin, slip) = acceleration(&mut s);
    let expected = G * (theta.sin() - mu * theta.cos());
    let spin_expected = 5.0 * mu * G * theta.cos() / (2.0 * RADIUS);
    // Kinetic friction is exactly μ|f_n| once sliding; the damped normal force settles within
    // 1 ms, so 1e-3 relative holds over the 40 ms window.
    assert!(
        (a - expected).abs() < 1e-3 * expected,
        "a = {a}, g(sin θ − μ cos θ) = {expected}"
    );
    assert!(
        (spin - spin_expected).abs() < 2e-3 * spin_expected,
        "ω̇ = {spin}, expected {spin_expected}"
    );
    assert!(slip > 0.01, "the contact point must slip");
}

#[test]
fn rolling_resistance_holds_a_sphere_below_its_threshold_angle() {
    // MercuryDPM arm: threshold tan θ = 2 μ_r = 0.1 (5.7°).
    let mut s = on_incline(frictional(0.9, 0.05), 4f64.to_radians());
    s.run(5000).unwrap();
    let v = s.particles()[0].velocity.length();
    assert!(v < 1e-6, "held sphere moves at {v} m/s");

    // LAMMPS arm: threshold tan θ = μ_r = 0.05 (2.9°): at 4° it rolls.
    let mut p = frictional(0.9, 0.05);
    p.rolling_arm = RollingArm::Lammps;
    let theta: f64 = 4f64.to_radians();
    let mut s = on_incline(p, theta);
    let (a, _, _) = acceleration(&mut s);
    let expected = 5.0 / 7.0 * G * (theta.sin() - 0.05 * theta.cos());
    assert!(
        (a - expected).abs() < 2e-3 * expected,
        "LAMMPS arm: a = {a}, expected {expected}"
    );
}

#[test]
fn above_its_threshold_rolling_resistance_slows_the_roll_by_its_cap() {
    let theta: f64 = 10f64.to_radians(); // tan θ = 0.18 > 2 μ_r
    let mut s = on_incline(frictional(0.9, 0.05), theta);
    let (a, _, _) = acceleration(&mut s);
    let expected = 5.0 / 7.0 * G * (theta.sin() - 2.0 * 0.05 * theta.cos());
    assert!(
        (a - expected).abs() < 2e-3 * expected,
        "a = {a}, expected {expected}"
    );
}

#[test]
fn rolling_resistance_decelerates_a_rolling_sphere_at_ten_sevenths_mu_r_g() {
    let params = frictional(0.9, 0.05);
    let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -G), 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    let v0 = 0.2;
    let delta = mass() * G / params.normal_stiffness;
    let id = s
        .add_sphere(
            0,
            DVec3::new(0.0, 0.0, RADIUS - delta),
            RADIUS,
            DENSITY,
            DVec3::X * v0,
        )
        .unwrap();
    {
        use unjam::world::{AngularVelocity, ParticleId};
        let w = s.world_mut();
        let mut q = w.query::<(&ParticleId, &mut AngularVelocity)>();
        for (pid, mut ang) in q.iter_mut(w) {
            if *pid == id {
                ang.0 = DVec3::Y * (v0 / RADIUS);
            }
        }
    }
    let (a, _, _) = acceleration(&mut s);
    let expected = -10.0 / 7.0 * 0.05 * G;
    assert!(
        (a - expected).abs() < 2e-3 * expected.abs(),
        "a = {a}, −10/7 μ_r g = {expected}"
    );
}
