//! Claim: a sphere hitting a wall obliquely and sliding throughout the contact leaves with
//! Δv_t = −μ_p J/m and ω = a μ_p J / I, where J = ∫|f_n| dt over the linear spring–dashpot
//! collision (the analytic solution δ(t) = v₀/ω e^{−ηt} sin ωt), and with normal restitution e.

use glam::DVec3;
use unjam::world::{ContactParams, Wall};

use super::common::*;

#[test]
fn sliding_oblique_impact_matches_the_linear_model() {
    let mu = 0.1;
    let params = ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(mu, 0.0);
    let m = mass();
    let c = params.collision(m).unwrap();
    let dt = c.collision_time / 4000.0;
    let (vn, vt) = (0.1, 0.5);
    let mut s = sim(params, dt, DVec3::ZERO, 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS + 1e-7),
        RADIUS,
        DENSITY,
        DVec3::new(vt, 0.0, -vn),
    )
    .unwrap();
    while s.time() < 3.0 * c.collision_time {
        s.step().unwrap();
    }
    let p = s.particles()[0];

    // J = ∫ |k δ + γ δ'| dt, by Simpson's rule on 20 000 intervals of the analytic solution.
    let (k, g) = (params.normal_stiffness, params.normal_damping);
    let eta = g / (2.0 * m);
    let w = (k / m - eta * eta).sqrt();
    let t_c = std::f64::consts::PI / w;
    let f = |t: f64| {
        let d = vn / w * (-eta * t).exp() * (w * t).sin();
        let dd = vn * (-eta * t).exp() * ((w * t).cos() - eta / w * (w * t).sin());
        (k * d + g * dd).abs()
    };
    let n = 20_000;
    let h = t_c / n as f64;
    let mut j = f(0.0) + f(t_c);
    for i in 1..n {
        j += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    j *= h / 3.0;

    let dvt_expected = -mu * j / m;
    let spin_expected = RADIUS * mu * j / inertia();
    let dvt = p.velocity.x - vt;
    // Δt = t_col/4000 makes the integration error ~1e-6; the lever arm is R − δ with
    // δ_max/R = 5e-3, which lowers the spin by up to that fraction (torque uses the true arm).
    assert!(
        (dvt - dvt_expected).abs() < 1e-3 * dvt_expected.abs(),
        "Δv_t {dvt} vs {dvt_expected}"
    );
    let spin = p.angular_velocity.y;
    assert!(
        spin < spin_expected && spin > (1.0 - 5e-3) * spin_expected,
        "ω {spin} vs {spin_expected}"
    );
    let e = p.velocity.z / vn;
    assert!(
        (e - c.restitution).abs() < 1e-3 * c.restitution,
        "e {e} vs {}",
        c.restitution
    );
    // Sliding throughout: the contact point still moves forward.
    assert!(p.velocity.x - RADIUS * spin > 0.0);
}
