//! Claim: a wall made of triangles acts as the smooth surface it describes. A sphere resting
//! on a meshed plane sits at δ = m g / k whether it rests on a face, on an edge or on a
//! vertex (one contact, not one per triangle); a sphere rolling across the edges of a flat
//! mesh moves exactly as on a plane, with its normal force continuous; a column settled in a
//! meshed box matches one settled in plane walls; a mesh that rises lifts a sphere, and one
//! that spins drags it, as a moving plane does.

use glam::DVec3;
use unjam::simulation::column::Column;
use unjam::simulation::settle::{SettleCriterion, settle};
use unjam::world::mesh::TriMesh;
use unjam::world::{ContactParams, Wall};

use super::common::*;

/// The square [−h, h]² in the plane z = 0 as n × n cells, each cut into two triangles
/// along alternating diagonals, so that vertices are shared by 4 and 8 triangles.
fn meshed_floor(h: f64, n: usize) -> TriMesh {
    let step = 2.0 * h / n as f64;
    let p = |i: usize, j: usize| DVec3::new(-h + i as f64 * step, -h + j as f64 * step, 0.0);
    let mut soup = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if (i + j) % 2 == 0 {
                soup.push([a, b, c]);
                soup.push([a, c, d]);
            } else {
                soup.push([a, b, d]);
                soup.push([b, c, d]);
            }
        }
    }
    TriMesh::new("floor", &soup).unwrap().0
}

fn floor_wall(n: usize) -> Wall {
    Wall::of_mesh(meshed_floor(4e-3, n), DVec3::ZERO, DVec3::Z, 0)
}

#[test]
fn a_sphere_rests_at_mg_over_k_on_a_face_an_edge_and_a_vertex() {
    let params = ContactParams::default();
    let step = 8e-3 / 4.0; // cells of 2 mm: 4 × 4
    // Over a face's inside, over a cell's side (an edge of two triangles), over a diagonal,
    // and over a vertex shared by 8 triangles (the centre) and by 4 (a cell corner off it).
    for (what, x, y) in [
        ("face", 0.3 * step, 0.6 * step),
        ("side", 0.0, 0.37 * step),
        ("diagonal", 0.5 * step, 0.5 * step),
        ("8-triangle vertex", 0.0, 0.0),
        ("4-triangle vertex", step, 0.0),
    ] {
        let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -9.81), 1);
        s.add_wall(floor_wall(4)).unwrap();
        s.add_sphere(
            0,
            DVec3::new(x, y, RADIUS + 2e-5),
            RADIUS,
            DENSITY,
            DVec3::ZERO,
        )
        .unwrap();
        // As static_overlap.rs: 0.1 s is 500 wall-contact damping times.
        s.run(10_000).unwrap();
        let p = s.particles()[0];
        let overlap = RADIUS - p.position.z;
        let expected = mass() * 9.81 / params.normal_stiffness;
        // The tolerance of static_overlap.rs (round-off on a 6e-9 m overlap). Two contacts
        // would halve the overlap; one lost would let the sphere fall through.
        assert!(
            (overlap - expected).abs() < 1e-6 * expected,
            "on a {what}: δ = {overlap:e}, m g/k = {expected:e}"
        );
        // Straight down: no sideways push from a neighbour's edge.
        assert!(
            (p.position.x - x).abs() < 1e-12 && (p.position.y - y).abs() < 1e-12,
            "on a {what}: moved to {}",
            p.position
        );
        let load = s.wall_loads()[0].force;
        assert!(
            (load.z + mass() * 9.81).abs() < 1e-9 * mass() * 9.81,
            "on a {what}: the floor carries {load}"
        );
    }
}

#[test]
fn a_sphere_rolling_across_edges_moves_as_on_a_plane() {
    // The sphere rolls along a line that crosses cell sides, diagonals and a vertex of an
    // 8 × 8 mesh (1 mm cells): 0.1 m/s for 40 ms is 4 mm, about 9 triangles. The same run on
    // the plane z = 0 is the reference.
    let params = ContactParams::default();
    let dt = 1e-5;
    let start = |s: &mut unjam::Simulation| {
        let z = RADIUS - mass() * 9.81 / params.normal_stiffness;
        s.add_sphere(
            0,
            DVec3::new(-2.1e-3, -1.3e-3, z),
            RADIUS,
            DENSITY,
            DVec3::new(0.1, 0.06, 0.0),
        )
        .unwrap();
        // Rolling without slip: the contact point −R ẑ moves at v + ω × (−R ẑ) = 0 for
        // ω = ẑ × v / R.
        let w = s.world_mut();
        for mut ang in w.query::<&mut unjam::world::AngularVelocity>().iter_mut(w) {
            ang.0 = DVec3::Z.cross(DVec3::new(0.1, 0.06, 0.0)) / RADIUS;
        }
    };
    let g = DVec3::new(0.0, 0.0, -9.81);
    let mut mesh = sim(params, dt, g, 1);
    mesh.add_wall(floor_wall(8)).unwrap();
    start(&mut mesh);
    let mut plane = sim(params, dt, g, 1);
    plane
        .add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0))
        .unwrap();
    start(&mut plane);
    let mut last_fn = None;
    let mut worst_jump: f64 = 0.0;
    for _ in 0..4000 {
        mesh.step().unwrap();
        plane.step().unwrap();
        let (a, b) = (mesh.particles()[0], plane.particles()[0]);
        // The mesh's nearest point comes from barycentric arithmetic, the plane's from a dot
        // product: they differ by round-off (1e-16 of a 1e-3 m coordinate), which stays
        // within 1e-9 of the speed over 4000 steps of a stable rolling motion.
        assert!(
            (a.velocity - b.velocity).length() < 1e-9 * b.velocity.length(),
            "{} against {}",
            a.velocity,
            b.velocity
        );
        let f = mesh.wall_loads()[0].force.z;
        if let Some(l) = last_fn {
            worst_jump = worst_jump.max((f - l) / l);
        }
        last_fn = Some(f);
    }
    let end = mesh.particles()[0].position;
    // From x = −2.1 mm past x = 1 mm: across the cell sides at −2, −1, 0 and 1 mm and the
    // diagonals between them (rolling resistance slows it to about 0.09 m/s).
    assert!(end.x > 1.0e-3, "the sphere only reached {end}");
    // The normal force of a sphere rolling on a plane is constant: a double contact at an
    // edge would double it for a step, a lost one drop it to 0.
    assert!(
        worst_jump.abs() < 1e-9,
        "the normal force jumped by {worst_jump:e} (relative)"
    );
}

/// The floor [0, l]² (2 triangles) and the four sides of height h (8 triangles, one welded
/// mesh whose vertical edges are concave corners) of an open box.
fn meshed_open_box(l: f64, h: f64) -> (TriMesh, TriMesh) {
    let [floor, sides @ ..] = unjam::world::mesh::open_box_faces(l, l, h);
    let sides: Vec<[DVec3; 3]> = sides.into_iter().flatten().collect();
    (
        TriMesh::new("floor", &floor).unwrap().0,
        TriMesh::new("sides", &sides).unwrap().0,
    )
}

/// (mean centre height / d, floor load / weight) of a 600-sphere column settled in plane
/// walls, or in the same box as two meshes.
fn settled_column(seed: u64, meshed: bool) -> (f64, f64) {
    let column = Column {
        particles: 600,
        width_d: 8.0,
        // One thread: the suite runs its tests side by side on the 2 cores.
        threads: 1,
        seed,
        ..Default::default()
    };
    let mut s = column.build().unwrap();
    let d = 2.0 * RADIUS;
    let l = column.width_d * d;
    if meshed {
        // The five planes of Column::build (floor, then x = 0, x = l, y = 0, y = l): the floor
        // becomes the floor mesh, the first side the four sides' mesh, the other three go.
        let (floor, sides) = meshed_open_box(l, 2.0 * column.fill_height());
        s.update_wall(0, |w| {
            Wall::of_mesh(floor, DVec3::ZERO, DVec3::Z, w.material)
        })
        .unwrap();
        s.update_wall(1, |w| {
            Wall::of_mesh(sides, DVec3::ZERO, DVec3::Z, w.material)
        })
        .unwrap();
        for k in 2..5 {
            s.update_wall(k, |w| Wall {
                active: false,
                ..*w
            })
            .unwrap();
        }
    }
    settle(&mut s, &SettleCriterion::default(), mass() * 9.81 * d).unwrap();
    s.run(200).unwrap();
    let p = s.particles();
    let z = p.iter().map(|p| p.position.z).sum::<f64>() / p.len() as f64 / d;
    let floor = -s.wall_loads()[0].force.z / (600.0 * mass() * 9.81);
    (z, floor)
}

#[test]
fn a_column_settled_in_a_meshed_box_matches_one_in_plane_walls() {
    // The same fills in both boxes; the wall distances differ by round-off, which the fall
    // amplifies, so each pair of packings differs as two seeds do: compared over three
    // seeds. Measured over seeds 3–7 of the plane box, the mean centre height has a standard
    // deviation of 0.04 d (0.8 %) and the floor's share of the weight one of 0.025 (the
    // side walls carry the rest by friction, or push down). With three seeds a side the
    // difference of the means has a deviation of about 0.033 d and 0.02: the bounds, 0.1 d
    // and 0.06, are three of them. A double contact on the sides' mesh, or a lost one in
    // its concave corners, would push the spheres off the walls or let them in.
    let mean = |meshed: bool| {
        let r: Vec<(f64, f64)> = (3..6).map(|seed| settled_column(seed, meshed)).collect();
        (
            r.iter().map(|x| x.0).sum::<f64>() / 3.0,
            r.iter().map(|x| x.1).sum::<f64>() / 3.0,
        )
    };
    let (zp, fp) = mean(false);
    let (zm, fm) = mean(true);
    assert!(
        (zm - zp).abs() < 0.1,
        "mean height {zm} d (mesh) against {zp} d (planes)"
    );
    assert!(
        (fm - fp).abs() < 0.06,
        "floor share {fm} (mesh) against {fp} (planes)"
    );
}

/// A sphere settled at `at` on a meshed floor (the 4 × 4 mesh of [−8, 8] mm², 250 damping
/// times), friction 0.5 and no rolling resistance, then the floor's motion set by `motion`:
/// the set-up of moving_walls.rs with a mesh for the plane.
fn resting_on_mesh(at: DVec3, motion: impl FnOnce(&Wall) -> Wall) -> unjam::Simulation {
    let params = ContactParams::default().with_mercury_ratios(0.5, 0.0);
    let mut s = sim(params, 1e-5, DVec3::new(0.0, 0.0, -9.81), 1);
    s.add_wall(Wall::of_mesh(
        meshed_floor(8e-3, 4),
        DVec3::ZERO,
        DVec3::Z,
        0,
    ))
    .unwrap();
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
fn a_rising_mesh_lifts_a_resting_sphere_at_its_speed() {
    let v = 0.01;
    let mut s = resting_on_mesh(DVec3::new(0.3e-3, 1.1e-3, 0.0), |w| Wall {
        velocity: DVec3::new(0.0, 0.0, v),
        ..*w
    });
    // 0.05 s: the mesh rises 0.5 mm, five times the skin, so the lists are rebuilt as it
    // travels; the bounds of moving_walls.rs (the same transient, the same round-off).
    s.run(5_000).unwrap();
    let p = s.particles()[0];
    let floor = s.walls()[0].point.z;
    assert!((floor - v * 0.05).abs() < 1e-15, "floor at {floor}");
    let overlap = RADIUS - (p.position.z - floor);
    let want = mass() * 9.81 / ContactParams::default().normal_stiffness;
    assert!(
        (overlap - want).abs() < 1e-5 * want,
        "δ = {overlap:e}, m g/k = {want:e}"
    );
    assert!((p.velocity.z - v).abs() < 1e-6 * v, "v = {:?}", p.velocity);
}

#[test]
fn a_spinning_mesh_is_a_belt_at_the_local_surface_speed() {
    // As moving_walls.rs: 5 mm off the axis, 2 rad/s about z, the surface under the sphere
    // moves at ω ρ = 0.01 m/s along +y while the mesh's triangles turn beneath it.
    let (rho, w) = (5e-3, 2.0);
    let mut s = resting_on_mesh(DVec3::new(rho, 0.0, 0.0), |f| Wall {
        angular_velocity: DVec3::new(0.0, 0.0, w),
        ..*f
    });
    s.run(500).unwrap();
    let p = s.particles()[0];
    let want = 2.0 / 7.0 * w * rho;
    // The bound of moving_walls.rs: the transient after 7 damping times and the drift in ρ.
    assert!(
        (p.velocity.y - want).abs() < 1e-2 * want,
        "v = {:?}",
        p.velocity
    );
    assert!(p.velocity.x.abs() < 1e-2 * want, "v = {:?}", p.velocity);
    // The mesh turned by ω t = 0.01 rad, and the sphere still sits at m g / k on it.
    let overlap = RADIUS - p.position.z;
    let want = mass() * 9.81 / ContactParams::default().normal_stiffness;
    assert!((overlap - want).abs() < 1e-3 * want, "δ = {overlap:e}");
}
