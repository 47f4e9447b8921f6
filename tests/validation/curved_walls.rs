//! Claim: a cylinder (inside or outside) and the rim of a hole in a sheet push a sphere along
//! the line from their nearest point to its centre, with the same contact law as a plane: a
//! sphere pressed against each by gravity along that line comes to rest at the static
//! overlap δ = m g / k, at the place geometry gives; and a sphere rolling onto a hole keeps
//! its height until its centre passes the rim.

use glam::DVec3;
use unjam::world::{ContactParams, Wall, WallShape};

use super::common::*;

/// Rests a sphere starting at `start` against `wall` under gravity `g` for 0.1 s and returns
/// its centre.
fn rest(wall: Wall, start: DVec3, g: DVec3) -> DVec3 {
    let mut s = sim(ContactParams::default(), 1e-5, g, 1);
    s.add_wall(wall).unwrap();
    s.add_sphere(0, start, RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    // 0.1 s is 500 wall-contact damping times 2m/γ (static_overlap.rs): at rest.
    s.run(10_000).unwrap();
    let p = s.particles()[0];
    assert!(p.velocity.length() < 1e-9, "still moving: {:?}", p.velocity);
    p.position
}

fn delta() -> f64 {
    mass() * 9.81 / ContactParams::default().normal_stiffness
}

/// 1e-6 of the overlap, as in static_overlap.rs (f64 round-off on a 6e-9 m overlap in a
/// millimetre coordinate), plus 1e-15 m for the coordinates of a few millimetres.
fn close(got: DVec3, want: DVec3) {
    let tol = 1e-6 * delta() + 1e-15;
    assert!(
        (got - want).length() < tol,
        "centre {got:?}, expected {want:?}"
    );
}

#[test]
fn inside_a_cylinder_a_sphere_pressed_outwards_rests_at_the_static_overlap() {
    // Axis z through the origin, radius 5 mm; gravity along −x presses the sphere against
    // the wall at x = −5 mm: its centre settles at ρ = R_c − R + δ.
    let rc = 5e-3;
    let wall = Wall::cylinder(DVec3::ZERO, DVec3::Z, rc, true, 0);
    let got = rest(
        wall,
        DVec3::new(-(rc - RADIUS - 1e-5), 0.0, 0.0),
        -9.81 * DVec3::X,
    );
    close(got, DVec3::new(-(rc - RADIUS + delta()), 0.0, 0.0));
}

#[test]
fn on_a_post_a_sphere_pressed_inwards_rests_at_the_static_overlap() {
    // Outside a post of radius 2 mm along y; gravity along −z: on top, at ρ = R_c + R − δ.
    let rc = 2e-3;
    let wall = Wall::cylinder(DVec3::ZERO, DVec3::Y, rc, false, 0);
    let got = rest(
        wall,
        DVec3::new(0.0, 0.0, rc + RADIUS + 1e-5),
        -9.81 * DVec3::Z,
    );
    close(got, DVec3::new(0.0, 0.0, rc + RADIUS - delta()));
}

#[test]
fn on_the_rim_of_an_orifice_a_sphere_rests_along_the_line_from_the_rim() {
    // A sheet at z = 0 with a hole of radius 2 mm. The sphere sits over the hole, 30° from
    // the vertical seen from the rim point (2 mm, 0, 0), with gravity along that line: the
    // rim pushes it straight back, and it rests R − δ from the rim point.
    let a = 2e-3;
    let wall = Wall::plane(DVec3::ZERO, DVec3::Z, 0).with_shape(WallShape::Orifice { radius: a });
    let rim = DVec3::new(a, 0.0, 0.0);
    let u = DVec3::new(-(30f64.to_radians().sin()), 0.0, 30f64.to_radians().cos());
    let got = rest(wall, rim + (RADIUS + 1e-5) * u, -9.81 * u);
    close(got, rim + (RADIUS - delta()) * u);
}

#[test]
fn on_the_edge_of_a_slot_a_sphere_rests_along_the_line_from_the_edge() {
    // A 4 mm × 6 mm slot in the sheet z = 0, long side along y: over the hole near the edge
    // x = 2 mm, the nearest solid point is on that edge, at the centre's y.
    let wall = Wall::plane(DVec3::ZERO, DVec3::Z, 0).with_shape(WallShape::Slot {
        half_u: 2e-3,
        half_v: 3e-3,
        u: DVec3::X,
    });
    let edge = DVec3::new(2e-3, 0.5e-3, 0.0);
    let u = DVec3::new(-(45f64.to_radians().sin()), 0.0, 45f64.to_radians().cos());
    let got = rest(wall, edge + (RADIUS + 1e-5) * u, -9.81 * u);
    close(got, edge + (RADIUS - delta()) * u);
}

#[test]
fn the_sheet_around_a_hole_holds_a_sphere_as_a_plane_does_from_either_side() {
    // Away from the hole the sheet is a plane; from below it pushes down.
    let wall =
        Wall::plane(DVec3::ZERO, DVec3::Z, 0).with_shape(WallShape::Orifice { radius: 1e-3 });
    let above = rest(wall, DVec3::new(3e-3, 0.0, RADIUS + 1e-5), -9.81 * DVec3::Z);
    close(above, DVec3::new(3e-3, 0.0, RADIUS - delta()));
    let below = rest(wall, DVec3::new(3e-3, 0.0, -RADIUS - 1e-5), 9.81 * DVec3::Z);
    close(below, DVec3::new(3e-3, 0.0, -RADIUS + delta()));
}

#[test]
fn a_sphere_rolling_onto_an_orifice_keeps_its_height_until_its_centre_passes_the_rim() {
    // A sphere rolls without slip at 1 cm/s towards a hole of radius 3 mm, starting 0.5 mm
    // from its rim at the static overlap. Over the sheet it rolls at constant height
    // R − δ; its support goes once its centre has passed the rim (the rim's distance
    // √(ε² + (R − δ)²) exceeds R − δ at once, and R at ε = √(2 R δ) = 2.5 µm), so it starts
    // to drop within a few µm past the rim, and then falls through.
    let a = 3e-3;
    let params = ContactParams::default().with_mercury_ratios(0.5, 0.0);
    let mut s = sim(params, 1e-5, -9.81 * DVec3::Z, 1);
    let wall = Wall::plane(DVec3::ZERO, DVec3::Z, 0).with_shape(WallShape::Orifice { radius: a });
    s.add_wall(wall).unwrap();
    let v = 0.01;
    let start = DVec3::new(a + 0.5e-3, 0.0, RADIUS - delta());
    s.add_sphere(0, start, RADIUS, DENSITY, DVec3::new(-v, 0.0, 0.0))
        .unwrap();
    // Rolling along −x without slip: v + ω × (−R ẑ) = 0, so ω_y = −v / R.
    {
        use unjam::world::AngularVelocity;
        let w = s.world_mut();
        for mut ang in w.query::<&mut AngularVelocity>().iter_mut(w) {
            ang.0 = DVec3::new(0.0, -v / RADIUS, 0.0);
        }
    }
    let level = RADIUS - delta();
    let mut dropped_at = None;
    for _ in 0..20_000 {
        s.step().unwrap();
        let p = s.particles()[0];
        let rho = p.position.truncate().length();
        // 5 % of δ (3e-10 m): far above the round-off of a rolling sphere's height, far below
        // any real drop.
        if p.position.z < level - 0.05 * delta() {
            dropped_at = Some(rho);
            break;
        }
        assert!(rho > a - 1e-9 || p.position.z >= level - 0.05 * delta());
    }
    let rho = dropped_at.expect("the sphere drops at the hole");
    assert!(
        rho <= a && rho > a - 0.02 * RADIUS,
        "dropped with its centre at ρ = {rho:e} m, rim at {a:e} m"
    );
    s.run(10_000).unwrap();
    assert!(s.particles()[0].position.z < -RADIUS, "it falls through");
}
