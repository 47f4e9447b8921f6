//! Claim: in a shearing box the Verlet list holds exactly the pairs closer than
//! R_i + R_j + skin at their nearest image through the sliding rows (checked against all N²
//! pairs, with the offset δ at every fraction of a cell), and between builds it still holds
//! every touching pair, for the three orientations of flow and gradient that the cell order
//! treats differently (flow along x, the contiguous axis; gradient along x; neither), in a
//! box whose cells run x fastest and in one whose cells run z fastest (the grid stores the
//! axis with the fewest cells fastest).

use glam::DVec3;
use unjam::world::PeriodicBox;

use crate::common::{Lcg, gas, listed, pairs_within as truth, random_spheres};

/// 150 spheres of 0.5–1.5 mm moving at random in a box of `hi` (6 × 7 × 8 mm or 8 × 7 × 6
/// mm), shearing along `flow` up `gradient` at 60 /s (the rows slide by 0.4–0.5 mm a
/// millisecond, several cells over the run).
fn sheared_gas(flow: usize, gradient: usize, hi: DVec3) -> (unjam::Simulation, f64) {
    let periodic = PeriodicBox::new(DVec3::ZERO, hi, [true; 3])
        .unwrap()
        .sheared(flow, gradient, 60.0)
        .unwrap();
    let mut s = gas(periodic, 5e-6, 2);
    let mut rng = Lcg(23);
    for (x, r) in random_spheres(&periodic, hi, 150, &mut rng, |u| (0.5 + u) * 0.5e-3, 0.98) {
        let v = (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 0.4;
        s.add_sphere(0, x, r, 2500.0, v).unwrap();
    }
    (s, 0.1e-3)
}

fn check(flow: usize, gradient: usize) {
    check_in(flow, gradient, DVec3::new(6e-3, 7e-3, 8e-3));
    check_in(flow, gradient, DVec3::new(8e-3, 7e-3, 6e-3));
}

fn check_in(flow: usize, gradient: usize, hi: DVec3) {
    let (mut s, skin) = sheared_gas(flow, gradient, hi);
    let mut across = 0;
    let mut offsets = Vec::new();
    for _ in 0..6 {
        s.rebuild_neighbor_list().unwrap();
        let want = truth(&mut s, skin);
        assert_eq!(
            listed(&s),
            want,
            "flow {flow}, gradient {gradient}, box {hi}"
        );
        let p = *s.world().resource::<PeriodicBox>();
        offsets.push(p.shear.unwrap().offset);
        let at: std::collections::BTreeMap<u32, DVec3> =
            s.particles().iter().map(|q| (q.id, q.position)).collect();
        // Pairs that see each other through the gradient's wrap.
        across += want
            .iter()
            .filter(|(a, b)| {
                let d = at[b] - at[a];
                (d[gradient] - p.minimum_image(d)[gradient]).abs() > 1e-9
            })
            .count();
        // Between builds the list keeps every touching pair, step by step.
        for _ in 0..40 {
            s.run(10).unwrap();
            let touching = truth(&mut s, 0.0);
            assert!(
                touching.is_subset(&listed(&s)),
                "flow {flow}, gradient {gradient}, box {hi}: a touching pair is not listed"
            );
        }
    }
    assert!(
        across > 10,
        "only {across} listed pairs across the gradient's wrap"
    );
    // The offset went through fractions of a cell (cells ≥ 2.1 mm here), not whole cells.
    let spread = offsets.iter().fold(0.0f64, |m, o| m.max(*o))
        - offsets.iter().fold(1.0f64, |m, o| m.min(*o));
    assert!(spread > 1e-3, "the offset moved by only {spread} m");
}

#[test]
fn flow_along_x_gradient_along_z() {
    check(0, 2);
}

#[test]
fn flow_along_y_gradient_along_x() {
    check(1, 0);
}

#[test]
fn flow_along_z_gradient_along_y() {
    check(2, 1);
}
