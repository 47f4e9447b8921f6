//! Claim: LIGGGHTS's `epsd2` rolling resistance holds a sphere at rest on an incline below
//! its rolling angle tan θ = μ_r and lets it roll above, where it accelerates at
//! a = 5/7 g (sin θ − μ_r cos θ) (the torque at its cap μ_r R |f_n| opposing the rolling);
//! with the linear normal law and with Hertz alike (Ai, Chen, Rotter & Ooi, *Powder
//! Technol.* 206, 269 (2011), §3: the static rolling angle of model C). The rolling spring
//! under Hertz (k_r = κ_r k_n(δ)), with MercuryDPM's arm 2R* = 2R against a wall, does the
//! same at tan θ = 2 μ_r.

use glam::DVec3;
use unjam::Simulation;
use unjam::world::{ContactParams, RollingArm, RollingLaw};

use super::common::*;

const G: f64 = 9.81;

fn epsd2(hertz: bool, mu_r: f64) -> ContactParams {
    let mut p = if hertz {
        // Glass at E = 10 MPa (a soft DEM glass: δ/R ≈ 1e-4 at rest), e = 0.5.
        ContactParams::hertz_mindlin((1e7, 0.25), None, 0.5, 0.5).unwrap()
    } else {
        ContactParams::default().with_mercury_ratios(0.5, 0.0)
    };
    p.model.rolling = RollingLaw::Epsd2;
    p.rolling_friction = mu_r;
    p
}

/// The sphere's velocity along the slope after 0.1 s on an incline of `theta`, released at
/// rest on the floor (the contact settles within a few ms).
fn after(params: ContactParams, theta: f64) -> (f64, f64) {
    let g = DVec3::new(G * theta.sin(), 0.0, -G * theta.cos());
    let mut s: Simulation = sphere_on_floor(params, 2e-6, g, 0.0);
    s.run(10_000).unwrap();
    let a = s.particles()[0];
    s.run(40_000).unwrap();
    let b = s.particles()[0];
    (b.velocity.x, (b.velocity.x - a.velocity.x) / 0.08)
}

#[test]
fn an_epsd2_sphere_is_held_below_its_rolling_angle_and_rolls_above_it() {
    let mu_r: f64 = 0.1; // rolling angle atan 0.1 = 5.71°
    for hertz in [false, true] {
        // Held at 5° (tan θ = 0.087): the torque balance needs 87 % of the cap; the sphere
        // creeps only while its springs load, ~1e-4 m/s at most.
        let (v, _) = after(epsd2(hertz, mu_r), 5f64.to_radians());
        assert!(v.abs() < 1e-3, "hertz {hertz}: held at 5°, yet v = {v} m/s");
        // Rolls at 8° (tan θ = 0.141) with the cap opposing: a = 5/7 g (sin θ − μ_r cos θ).
        let theta = 8f64.to_radians();
        let (v, a) = after(epsd2(hertz, mu_r), theta);
        let want = 5.0 / 7.0 * G * (theta.sin() - mu_r * theta.cos());
        println!("hertz {hertz}: at 8°, v = {v} m/s, a = {a} m/s² (theory {want})");
        // The cap μ_r R* |f_n| uses R* = R against the floor, the torque balance the arm
        // R − δ/2 (δ/R < 1e-3): 1 % is well above both and far below the 2.4× gap to the
        // free rolling 5/7 g sin θ.
        assert!(
            (a / want - 1.0).abs() < 0.01,
            "hertz {hertz}: a = {a}, theory {want}"
        );
    }
}

#[test]
fn the_rolling_spring_under_hertz_holds_a_sphere_below_its_rolling_angle_and_rolls_above() {
    // μ_r = 0.05 with the arm 2R: the largest torque is 2 μ_r R |f_n|, the rolling angle
    // atan 0.1 = 5.71°, as epsd2's at μ_r = 0.1 above.
    let mu_r: f64 = 0.05;
    let mut p = ContactParams::hertz_mindlin((1e7, 0.25), None, 0.5, 0.5).unwrap();
    p.model.rolling = RollingLaw::Spring;
    p.rolling_arm = RollingArm::MercuryDpm;
    p.rolling_friction = mu_r;
    p.rolling_stiffness_ratio = 0.4;
    p.rolling_damping_ratio = 0.4;
    p.validate().unwrap();
    let (v, _) = after(p, 5f64.to_radians());
    assert!(v.abs() < 1e-3, "held at 5°, yet v = {v} m/s");
    let theta = 8f64.to_radians();
    let (v, a) = after(p, theta);
    let want = 5.0 / 7.0 * G * (theta.sin() - 2.0 * mu_r * theta.cos());
    println!("Hertz rolling spring at 8°: v = {v} m/s, a = {a} m/s² (theory {want})");
    // As for epsd2 above: 1 % against the 2.4× gap to free rolling.
    assert!((a / want - 1.0).abs() < 0.01, "a = {a}, theory {want}");
}
