//! Claim: with e = 1 (no damping) and no friction, a dense gas of spheres bouncing in the box
//! under gravity conserves total energy (kinetic + potential + elastic), to a bound that
//! shrinks with Δt (velocity Verlet is second order).

use glam::DVec3;
use unjam::protocol::fill::random_positions;
use unjam::world::{ContactParams, Wall};

use super::common::*;

/// Largest relative energy drift over 0.05 s at time step `dt`.
fn drift(dt: f64) -> f64 {
    let params = ContactParams::linear(2032.23, 0.0);
    let g = 9.81;
    let mut s = sim(params, dt, DVec3::new(0.0, 0.0, -g), 2);
    let l = 6e-3;
    for w in Wall::open_box(l, l, 0) {
        s.add_wall(w).unwrap();
    }
    let x = random_positions(DVec3::ZERO, DVec3::new(l, l, 12e-3), 200, RADIUS, 3).unwrap();
    // Deterministic pseudo-random velocities of ~0.3 m/s.
    let states = x.into_iter().enumerate().map(|(i, x)| {
        let a = (i as f64 * 1.618).fract() - 0.5;
        let b = (i as f64 * 2.4142).fract() - 0.5;
        let c = (i as f64 * 3.3333).fract() - 0.5;
        (x, DVec3::new(a, b, c) * 0.6)
    });
    s.spawn_spheres(0, RADIUS, DENSITY, states).unwrap();
    let k = params.normal_stiffness;
    let energy = |s: &mut unjam::Simulation| {
        let p = s.particles();
        let mut e = 0.0;
        for (i, a) in p.iter().enumerate() {
            e += 0.5 * a.mass * a.velocity.length_squared() + a.mass * g * a.position.z;
            e += 0.2 * a.mass * a.radius * a.radius * a.angular_velocity.length_squared();
            // Walls: floor z = 0, sides at 0 and l.
            for d in [
                a.position.z,
                a.position.x,
                l - a.position.x,
                a.position.y,
                l - a.position.y,
            ] {
                let delta = a.radius - d;
                if delta > 0.0 {
                    e += 0.5 * k * delta * delta;
                }
            }
            for b in &p[i + 1..] {
                let delta = a.radius + b.radius - (a.position - b.position).length();
                if delta > 0.0 {
                    e += 0.5 * k * delta * delta;
                }
            }
        }
        e
    };
    let steps = (0.05 / dt).round() as u64;
    s.step().unwrap();
    let e0 = energy(&mut s);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        s.run(steps / 20).unwrap();
        worst = worst.max((energy(&mut s) - e0).abs() / e0);
    }
    worst
}

#[test]
fn elastic_frictionless_gas_conserves_energy_better_at_smaller_steps() {
    let coarse = drift(1e-5);
    let fine = drift(2.5e-6);
    eprintln!("energy drift: Δt = 1e-5 s → {coarse:.2e}, Δt = 2.5e-6 s → {fine:.2e}");
    // Measured with this code: 6.9e-3 at Δt = 1e-5 s, 2.1e-4 at 2.5e-6 s (33× smaller for a
    // 4× smaller step). Contact onsets (a kink in the force) can make the error first order
    // per collision, so require only 3×, and a bound at the paper's step that an energy leak
    // (a wrong sign, a missing half-kick, a force applied twice) would break.
    assert!(coarse < 2e-2, "drift at Δt = 1e-5 s: {coarse}");
    assert!(
        fine < coarse / 3.0,
        "drift must shrink with Δt: {coarse} → {fine}"
    );
}
