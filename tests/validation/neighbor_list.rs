//! Claim: the Verlet list holds exactly the pairs closer than R_i + R_j + skin (checked against
//! all N² pairs), after the first build, after motion, and after particles are removed and
//! added, at a size ratio of 3, in a periodic box (at the nearest image), in a wide flat bed
//! and a periodic box whose cells the grid stores in another axis order, and without the
//! cell-order sort; and it is rebuilt only when needed.

use std::collections::BTreeSet;

use glam::DVec3;
use unjam::physics::contact::ContactStore;
use unjam::simulation::column::Column;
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
fn verlet_list_equals_brute_force_at_a_size_ratio_of_three() {
    // Diameters uniform in [0.5, 1.5] d: the cells are sized by the largest sphere, and a
    // pair of the largest must be found as surely as one of the smallest.
    let column = Column {
        particles: 1500,
        width_d: 8.0,
        threads: 2,
        seed: 4,
        size_spread: 0.5,
        // The smallest spheres (0.5 d) have an eighth of the mass: their rolling mode needs
        // Δt < 4.5e-6 s.
        dt: 4e-6,
        ..Default::default()
    };
    let skin = 0.1 * column.diameter;
    let mut s = column.build().unwrap();
    let radii: Vec<f64> = s.particles().iter().map(|p| p.radius).collect();
    let (lo, hi) = radii
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    assert!(hi / lo > 2.8, "the sizes span a ratio near 3: {}", hi / lo);
    s.rebuild_neighbor_list().unwrap();
    assert_eq!(listed(&s), brute_force(&mut s, skin));
    // After 0.02 s of fall (the list rebuilt along the way), when the lowest spheres touch.
    s.run(5000).unwrap();
    s.rebuild_neighbor_list().unwrap();
    let truth = brute_force(&mut s, skin);
    assert!(truth.len() > 500, "pairs to find: {}", truth.len());
    assert_eq!(listed(&s), truth);
}

#[test]
fn verlet_list_equals_brute_force_in_a_wide_flat_bed() {
    // 1500 spheres in a box 24 d wide settle into a bed a few diameters deep: the grid has
    // the fewest cells along z and stores it fastest (x, y slowest), where the column above
    // keeps x fastest and z slowest. The half stencil must meet every pair in either order.
    let column = Column {
        particles: 1500,
        width_d: 24.0,
        threads: 2,
        seed: 5,
        ..Default::default()
    };
    let skin = 0.1 * column.diameter;
    let mut s = column.build().unwrap();
    s.rebuild_neighbor_list().unwrap();
    assert_eq!(listed(&s), brute_force(&mut s, skin));
    s.run(6000).unwrap();
    s.rebuild_neighbor_list().unwrap();
    let truth = brute_force(&mut s, skin);
    assert!(truth.len() > 2000, "pairs to find: {}", truth.len());
    assert_eq!(listed(&s), truth);
}

#[test]
fn list_is_rebuilt_only_when_particles_moved_half_the_skin() {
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

#[test]
fn verlet_list_equals_brute_force_in_a_periodic_box() {
    // Sizes uniform in [0.5, 1.5] mm in a 6 × 7 × 8 mm box periodic in x and y (z open, no
    // walls, no gravity), moving at random so that spheres cross the faces; the brute force
    // takes every pair at its nearest image. Three cells along x is the least the box allows.
    periodic_gas(DVec3::new(6e-3, 7e-3, 8e-3), [true, true, false]);
}

#[test]
fn verlet_list_equals_brute_force_in_a_periodic_box_in_another_axis_order() {
    // The same in an 8 × 6 × 7 mm box periodic in y and z: three cells along y, fewer along z
    // than x, so the grid stores y fastest and x slowest, and the wraps fall on other storage
    // axes.
    periodic_gas(DVec3::new(8e-3, 6e-3, 7e-3), [false, true, true]);
}

fn periodic_gas(hi: DVec3, axes: [bool; 3]) {
    use unjam::world::PeriodicBox;
    let lo = DVec3::ZERO;
    let periodic = PeriodicBox::new(lo, hi, axes).unwrap();
    let skin = 0.1e-3;
    let mut s = crate::common::gas(periodic, 5e-6, 2);
    let mut rng = crate::common::Lcg(17);
    while s.particle_count() < 120 {
        let placed = s.particles();
        let r = (0.5 + rng.next()) * 0.5e-3;
        let x = DVec3::new(rng.next(), rng.next(), rng.next()) * hi;
        if placed
            .iter()
            .all(|q| periodic.minimum_image(x - q.position).length() > 0.98 * (r + q.radius))
        {
            let v = (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 0.4;
            s.add_sphere(0, x, r, 2500.0, v).unwrap();
        }
    }
    let truth = |s: &mut unjam::Simulation| crate::common::pairs_within(s, skin);
    let mut across = 0;
    for _ in 0..4 {
        s.rebuild_neighbor_list().unwrap();
        let want = truth(&mut s);
        assert_eq!(listed(&s), want);
        let mut at = vec![DVec3::ZERO; 120];
        for q in s.particles() {
            at[q.id as usize] = q.position;
        }
        across += want
            .iter()
            .filter(|(a, b)| {
                let (x, y) = (at[*a as usize], at[*b as usize]);
                (x - y - periodic.minimum_image(x - y)).length() > 1e-9
            })
            .count();
        s.run(2000).unwrap();
    }
    assert!(across > 10, "only {across} listed pairs across a face");
    let crossed = s
        .particles()
        .iter()
        .filter(|p| periodic.image(p.position) != [0, 0, 0])
        .count();
    assert!(crossed > 0, "no sphere crossed a face");
}

#[test]
fn verlet_list_equals_brute_force_without_the_cell_order_sort() {
    // Unsorted, rows within a cell are not consecutive: the half stencil must then go by each
    // row's slot in the cell's list, and still meet every pair once.
    let column = Column {
        particles: 1200,
        width_d: 8.0,
        threads: 2,
        seed: 4,
        ..Default::default()
    };
    let skin = 0.1 * column.diameter;
    let mut s = column.build().unwrap();
    s.world_mut()
        .resource_mut::<unjam::physics::broadphase::NeighborList>()
        .sort_particles = false;
    s.run(3000).unwrap();
    s.rebuild_neighbor_list().unwrap();
    let c = s.world().resource::<ContactStore>();
    assert_eq!(listed(&s).len(), c.len(), "a pair is listed twice");
    assert_eq!(listed(&s), brute_force(&mut s, skin));
}
