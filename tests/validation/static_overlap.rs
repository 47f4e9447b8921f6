//! Claim: a sphere resting on the floor settles to the static overlap δ = m g / k.

use glam::DVec3;
use unjam::world::{ContactParams, Wall};

use super::common::*;

#[test]
fn resting_sphere_overlaps_floor_by_weight_over_stiffness() {
    let params = ContactParams::default();
    let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -9.81), 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS + 2e-5),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    // Wall-contact damping time 2m/γ = 0.19 ms: 0.1 s is 500 damping times.
    s.run(10_000).unwrap();
    let p = s.particles()[0];
    let overlap = RADIUS - p.position.z;
    let expected = mass() * 9.81 / params.normal_stiffness;
    // At rest the residual velocity is at round-off; 1e-6 relative covers f64 arithmetic on
    // a 6e-9 m overlap stored in a 5e-4 m coordinate (ulp 1e-19 m).
    assert!(
        (overlap - expected).abs() < 1e-6 * expected,
        "δ = {overlap:e}, m g/k = {expected:e}"
    );
    assert!(p.velocity.length() < 1e-9);
}
