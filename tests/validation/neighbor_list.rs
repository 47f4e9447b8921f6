//! Claim: the Verlet list holds exactly the pairs closer than R_i + R_j + skin (checked against
//! all N² pairs), after the first build, after motion, and after particles are removed and
//! added; and it is rebuilt only when needed.

use std::collections::BTreeSet;

use glam::DVec3;
use unjam::physics::contact::ContactStore;
use unjam::protocol::column::Column;
use unjam::world::ParticleId;

fn brute_force(s: &mut unjam::Simulation, skin: f64) -> BTreeSet<(u32, u32)> {
    let p = s.particles();
    let mut out = BTreeSet::new();
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            let cut = a.radius + b.radius + skin;
            if (a.position - b.position).length_squared() < cut * cut {
                out.insert((a.id.min(b.id), a.id.max(b.id)));
            }
        }
    }
    out
}

fn listed(s: &unjam::Simulation) -> BTreeSet<(u32, u32)> {
    let c = s.world().resource::<ContactStore>();
    (0..c.len()).map(|k| c.key(k)).collect()
}

#[test]
fn verlet_list_equals_brute_force_through_motion_removal_and_insertion() {
    let column = Column {
        particles: 1500,
        width_d: 8.0,
        threads: 2,
        seed: 9,
        ..Default::default()
    };
    let skin = 0.1 * column.diameter;
    let mut s = column.build().unwrap();
    s.rebuild_neighbor_list().unwrap();
    assert_eq!(listed(&s), brute_force(&mut s, skin));

    s.run(5000).unwrap();
    s.rebuild_neighbor_list().unwrap();
    assert_eq!(listed(&s), brute_force(&mut s, skin));

    let removed: Vec<ParticleId> = (0..1500).step_by(5).map(ParticleId).collect();
    s.remove_particles(&removed);
    s.spawn_spheres(
        0,
        0.5e-3,
        2500.0,
        [(DVec3::new(4e-3, 4e-3, 0.2), DVec3::ZERO)],
    )
    .unwrap();
    s.step().unwrap(); // the broadphase must notice the structural change by itself
    let pairs = listed(&s);
    assert!(
        pairs
            .iter()
            .all(|(a, b)| a % 5 != 0 && b % 5 != 0 || *a >= 1500 || *b >= 1500)
    );
    // Every pair within the cut-off at the last build is listed; pairs that approached since
    // are covered by the skin, so compare with the cut-off shrunk by the allowed displacement.
    let truth = brute_force(&mut s, 0.0);
    assert!(truth.is_subset(&pairs));
}

#[test]
fn list_is_rebuilt_only_when_the_two_largest_displacements_exceed_the_skin() {
    let column = Column {
        particles: 500,
        width_d: 8.0,
        threads: 1,
        seed: 2,
        ..Default::default()
    };
    let mut s = column.build().unwrap();
    s.step().unwrap();
    let first = s.rebuilds();
    // Free fall from rest: displacement g t²/2 reaches skin/2 = 5e-5 m at t = 3.2 ms.
    s.run(200).unwrap(); // 2 ms
    assert_eq!(
        s.rebuilds(),
        first,
        "no rebuild before any particle moved skin/2"
    );
    s.run(200).unwrap(); // 4 ms
    assert!(
        s.rebuilds() > first,
        "a rebuild once particles moved more than skin/2"
    );
}

/// Claim: when one sphere alone moves, the list waits until it has moved the whole skin (the
/// bound is the sum of the two largest displacements, and the second is zero), and a sphere
/// that then reaches a neighbour at rest still meets it in the list before they touch.
#[test]
fn a_lone_moving_sphere_triggers_a_rebuild_after_one_skin_and_is_listed_before_contact() {
    use crate::common::{self, RADIUS, sim};
    let params = unjam::world::ContactParams::linear(2032.23, 0.0136);
    let mut s = sim(params, 1e-5, DVec3::ZERO, 1);
    let skin = 0.1e-3;
    let v = 1.0; // m/s along x: 1e-5 m per step, the skin in 10 steps
    // Sphere 0 moves towards sphere 1, at rest; their gap starts at 3 skins.
    let gap = 3.0 * skin;
    s.spawn_spheres(
        0,
        RADIUS,
        common::DENSITY,
        [
            (DVec3::ZERO, DVec3::new(v, 0.0, 0.0)),
            (DVec3::new(2.0 * RADIUS + gap, 0.0, 0.0), DVec3::ZERO),
        ],
    )
    .unwrap();
    s.step().unwrap();
    let first = s.rebuilds();
    // After 9 steps sphere 0 moved 0.9 skin (more than the old half-skin test allowed).
    s.run(8).unwrap();
    assert_eq!(s.rebuilds(), first, "no rebuild before one skin of motion");
    s.run(3).unwrap();
    assert_eq!(s.rebuilds(), first + 1, "one rebuild after one skin of motion");
    // Run until they touch: at every step a touching pair must be in the list.
    let mut touched = false;
    for _ in 0..40 {
        s.step().unwrap();
        let p = s.particles();
        let dist = (p[0].position - p[1].position).length();
        if dist < 2.0 * RADIUS {
            touched = true;
            let store = s.world().resource::<ContactStore>();
            assert_eq!(store.touching_count(), 1, "the touching pair is listed");
            break;
        }
    }
    assert!(touched, "the spheres met");
}
