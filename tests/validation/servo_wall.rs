//! Claim: a servo lid holds the normal load it is set to. Frictionless spheres in a
//! frictionless box under a lid that presses with L*: at rest the lid carries L* and the
//! floor L* + N m g (nothing else can hold a vertical force without friction). The same
//! holds for a lid made of a triangle mesh.

use glam::DVec3;
use unjam::world::{ContactParams, Servo, Wall};

use super::common::*;

#[test]
fn a_servo_lid_holds_its_load_and_the_floor_carries_it_with_the_weight() {
    lid_holds_its_load(|at| Wall::plane(at, -DVec3::Z, 0));
}

#[test]
fn a_servo_mesh_lid_holds_its_load_as_a_plane_does() {
    // The lid as a 4 × 4 grid of squares (32 triangles) over [−w/2, 3w/2]², facing down: the
    // servo drives it along its axis, −z, from the load of all its triangles' contacts.
    lid_holds_its_load(|at| {
        let w = 5.0 * 2.0 * RADIUS;
        let p = |i: usize, j: usize| {
            at + DVec3::new(
                -0.5 * w + 0.5 * w * i as f64,
                -0.5 * w + 0.5 * w * j as f64,
                0.0,
            )
        };
        let mut soup = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                soup.push([p(i, j), p(i + 1, j + 1), p(i + 1, j)]);
                soup.push([p(i, j), p(i, j + 1), p(i + 1, j + 1)]);
            }
        }
        let mesh = unjam::world::TriMesh::new("lid", &soup).unwrap().0;
        Wall::of_mesh(mesh, at, -DVec3::Z, 0)
    });
}

/// The set-up and the claim, with the lid built by `lid` at its starting point.
fn lid_holds_its_load(lid: impl Fn(DVec3) -> Wall) {
    let g = 9.81;
    let paper = ContactParams::default();
    let frictionless = ContactParams::linear(paper.normal_stiffness, paper.normal_damping);
    let mut s = sim(frictionless, 1e-5, DVec3::new(0.0, 0.0, -g), 2);
    let w = 5.0 * 2.0 * RADIUS;
    for wall in Wall::open_box(w, w, 0) {
        s.add_wall(wall).unwrap();
    }
    let n = 60;
    let x = unjam::protocol::fill::random_positions(
        DVec3::ZERO,
        DVec3::new(w, w, 2.0 * w),
        n,
        RADIUS,
        7,
    )
    .unwrap();
    for c in x {
        s.add_sphere(0, c, RADIUS, DENSITY, DVec3::ZERO).unwrap();
    }
    let weight = n as f64 * mass() * g;
    let target = 10.0 * weight;
    // The lid starts above the spheres and comes down at up to 0.02 m/s. Stability needs
    // v_max k_eff Δt / L* < 2; with ≈ 10 spheres under the lid k_eff ≈ 2e4 N/m, so this
    // v_max is 20 times inside the limit.
    let lid = Wall {
        servo: Some(Servo {
            load: target,
            max_speed: 0.02,
        }),
        ..lid(DVec3::new(0.0, 0.0, 2.0 * w + 0.5e-3))
    };
    s.add_wall(lid).unwrap();
    // 0.6 s: the lid comes down ≈ 8 mm in 0.4 s, then settles (L*/(v_max k_eff) ≈ 0.02 s)
    // with the packing; then the average over 0.1 s.
    s.run(60_000).unwrap();
    let (mut lid_load, mut floor_load) = (0.0, 0.0);
    let m = 10_000;
    for _ in 0..m {
        s.step().unwrap();
        let loads = s.wall_loads();
        lid_load += loads[5].force.z / m as f64;
        floor_load += -loads[0].force.z / m as f64;
    }
    // 0.5 %: the average over 0.1 s of a packing that vibrates at its contact frequency
    // (a few 0.1 % per step, wall_loads.rs), and the lid's proportional error L* − L, which
    // is the lid's remaining speed over its gain (zero at rest).
    assert!(
        (lid_load - target).abs() < 5e-3 * target,
        "lid {lid_load:e} N, set {target:e} N"
    );
    let want = target + weight;
    assert!(
        (floor_load - want).abs() < 5e-3 * want,
        "floor {floor_load:e} N, want {want:e} N"
    );
}
