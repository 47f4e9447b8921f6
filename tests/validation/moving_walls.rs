//! Claim: a moving wall drives the spheres on it through its surface velocity. A floor that
//! rises at v lifts a resting sphere at v with the static overlap m g / k; a floor that slides
//! under a sphere at rest (a belt) drags it to 2/7 of the belt's speed, rolling without slip
//! (friction acts at the contact point, so the angular momentum about it, m v R + I ω, stays
//! zero: v = v_w / (1 + m R²/I) = 2/7 v_w for I = 2/5 m R²); and a floor spinning about its
//! normal is such a belt at the local surface speed ω ρ, and so is a spinning drum for a
//! sphere at its bottom.

use glam::DVec3;
use unjam::Simulation;
use unjam::world::{ContactParams, Wall};

use super::common::*;

/// A sphere at rest on the floor z = 0 (settled for 0.05 s, 250 damping times) with friction
/// 0.5 and no rolling resistance, the floor's motion then set by `motion`.
fn resting(at: DVec3, motion: impl FnOnce(&Wall) -> Wall) -> Simulation {
    let params = ContactParams::default().with_mercury_ratios(0.5, 0.0);
    let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -9.81), 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    s.add_sphere(
        0,
        at + DVec3::new(0.0, 0.0, RADIUS),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s.run(5_000).unwrap();
    s.update_wall(0, motion).unwrap();
    s
}

#[test]
fn a_rising_floor_lifts_a_resting_sphere_at_its_speed() {
    let v = 0.01;
    let mut s = resting(DVec3::ZERO, |w| Wall {
        velocity: DVec3::new(0.0, 0.0, v),
        ..*w
    });
    // 0.05 s more: 250 damping times after the start of the motion.
    s.run(5_000).unwrap();
    let p = s.particles()[0];
    let floor = s.walls()[0].point.z;
    // The floor moved v t (5e-4 m in 0.05 s): its point drifts by v Δt per step (1e-15 m:
    // the round-off of 5000 additions).
    assert!((floor - v * 0.05).abs() < 1e-15, "floor at {floor}");
    let overlap = RADIUS - (p.position.z - floor);
    let want = mass() * 9.81 / ContactParams::default().normal_stiffness;
    // At steady lift the dashpot carries nothing: δ = m g / k (1e-5: the residual of the
    // damped transient after 250 damping times, and round-off on the moving coordinates).
    assert!(
        (overlap - want).abs() < 1e-5 * want,
        "δ = {overlap:e}, m g/k = {want:e}"
    );
    assert!((p.velocity.z - v).abs() < 1e-6 * v, "v = {:?}", p.velocity);
}

#[test]
fn a_belt_drags_a_sphere_to_two_sevenths_of_its_speed() {
    let v = 0.01;
    let mut s = resting(DVec3::ZERO, |w| Wall {
        velocity: DVec3::new(v, 0.0, 0.0),
        ..*w
    });
    // The slip phase lasts (2/7 v)/(μ g) = 0.6 ms; 0.05 s leaves the tangential spring's
    // oscillation 75 damping times to die out.
    s.run(5_000).unwrap();
    let p = s.particles()[0];
    // 1e-4: the lever of the contact is R − δ, not R (δ/R = 1e-5), and the transient.
    let want = 2.0 / 7.0 * v;
    assert!(
        (p.velocity.x - want).abs() < 1e-4 * want,
        "v = {:?}",
        p.velocity
    );
    // Rolling without slip on the belt: the contact point, R below the centre, moves with it:
    // v + ω × (−R ẑ) = v − ω_y R along x equals v_w.
    let slip = p.velocity.x - p.angular_velocity.y * RADIUS - v;
    assert!(
        slip.abs() < 1e-4 * v,
        "slip {slip:e} m/s, ω = {:?}",
        p.angular_velocity
    );
}

#[test]
fn a_spinning_floor_is_a_belt_at_the_local_surface_speed() {
    // A sphere 5 mm off the axis of a floor spinning at 2 rad/s about z: the floor under it
    // moves at ω ρ = 0.01 m/s along +y.
    let (rho, w) = (5e-3, 2.0);
    let mut s = resting(DVec3::new(rho, 0.0, 0.0), |f| Wall {
        angular_velocity: DVec3::new(0.0, 0.0, w),
        ..*f
    });
    // 5 ms: 7 tangential damping times after the slip phase, while the sphere moves only
    // 15 µm (0.3 % of ρ, so the surface speed under it changes by as little).
    s.run(500).unwrap();
    let p = s.particles()[0];
    let want = 2.0 / 7.0 * w * rho;
    // 1 %: the transient left after 7 damping times (e^-7) and the 0.3 % drift in ρ.
    assert!(
        (p.velocity.y - want).abs() < 1e-2 * want,
        "v = {:?}",
        p.velocity
    );
    assert!(p.velocity.x.abs() < 1e-2 * want, "v = {:?}", p.velocity);
}

#[test]
fn a_spinning_drum_sets_a_sphere_rolling_without_slip_on_its_wall() {
    // A drum of radius 10 mm about y, spinning at 5 rad/s: the wall under a sphere resting at
    // its bottom moves at ω R_d = 0.05 m/s along −x. As on a belt, the sphere is dragged to
    // 2/7 of that speed and then rolls without slip: its contact point, R below its centre,
    // moves with the drum's surface there.
    let (rd, w) = (10e-3, 5.0);
    let params = ContactParams::default().with_mercury_ratios(0.5, 0.0);
    let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -9.81), 1);
    s.add_wall(Wall::cylinder(DVec3::ZERO, DVec3::Y, rd, true, 0))
        .unwrap();
    let bottom = -(rd - RADIUS);
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, bottom),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s.run(5_000).unwrap();
    s.update_wall(0, |d| Wall {
        angular_velocity: DVec3::new(0.0, w, 0.0),
        ..*d
    })
    .unwrap();
    // 5 ms: the slip phase ((2/7) 0.05 / (μ g) = 3 ms) and a few tangential damping times.
    s.run(500).unwrap();
    let p = s.particles()[0];
    let surface = -w * rd;
    // The contact point: v + ω × (−R ẑ) = v − ω_y R along x, against the drum's −ω R_d.
    // 1 % of the surface speed: the sphere has climbed 0.1 mm up the drum (gravity slows it by
    // g θ ≈ 0.1 m/s²), and the transient.
    let slip = p.velocity.x - p.angular_velocity.y * RADIUS - surface;
    assert!(
        slip.abs() < 1e-2 * surface.abs(),
        "slip {slip:e} m/s, {p:?}"
    );
    // 3 %: gravity's pull back along the wall over the 5 ms (≈ 1.3 % of the speed).
    let want = 2.0 / 7.0 * surface;
    assert!(
        (p.velocity.x - want).abs() < 3e-2 * want.abs(),
        "v = {:?}",
        p.velocity
    );
}
