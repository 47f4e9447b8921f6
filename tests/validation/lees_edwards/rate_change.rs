//! Claim: a new shear rate (a `set_shear` stage) moves nothing in the box: every sphere's
//! image in the box keeps its position and velocity, while the spheres unwrapped into the
//! rows above and below take the new rows' speed, n U' instead of n U.

use glam::DVec3;
use unjam::world::PeriodicBox;

#[test]
fn a_new_rate_changes_no_velocity_in_the_box() {
    let l = 5e-3;
    let periodic = PeriodicBox::new(DVec3::ZERO, DVec3::splat(l), [true; 3])
        .unwrap()
        .sheared(1, 2, 200.0)
        .unwrap();
    let mut s = crate::common::gas(periodic, 5e-6, 1);
    // Ten spheres on a slanted line, fast along z, so that some cross the gradient's faces.
    for k in 0..10 {
        let x = DVec3::new(0.45e-3 * k as f64, 2.5e-3, (k as f64 + 0.5) * 0.5e-3);
        let v = DVec3::new(0.0, 0.0, if k % 2 == 0 { 1.0 } else { -1.0 });
        s.add_sphere(0, x, 0.3e-3, 2500.0, v).unwrap();
    }
    s.run(2000).unwrap();
    let in_box = |s: &mut unjam::Simulation| -> Vec<(DVec3, DVec3, f64)> {
        let p = *s.world().resource::<PeriodicBox>();
        s.particles()
            .iter()
            .map(|q| {
                (
                    p.wrap(q.position),
                    p.wrap_velocity(q.position, q.velocity),
                    p.shear_row(q.position),
                )
            })
            .collect()
    };
    let before = in_box(&mut s);
    assert!(
        before.iter().any(|b| b.2 != 0.0),
        "no sphere left the box's row"
    );
    let stored: Vec<DVec3> = s.particles().iter().map(|q| q.velocity).collect();
    s.set_shear(-50.0, None).unwrap();
    let after = in_box(&mut s);
    let now: Vec<DVec3> = s.particles().iter().map(|q| q.velocity).collect();
    for (k, (b, a)) in before.iter().zip(&after).enumerate() {
        assert_eq!(b.0, a.0, "sphere {k}'s image moved");
        // v − n U before = v' − n U' after, to round-off.
        assert!(
            (b.1 - a.1).length() < 1e-12,
            "sphere {k}: {} → {}",
            b.1,
            a.1
        );
        // A sphere n rows up changed by n (U' − U) along y; one in the box did not.
        let du = b.2 * (-50.0 - 200.0) * l;
        assert!((now[k] - stored[k] - DVec3::new(0.0, du, 0.0)).length() < 1e-12);
    }
}
