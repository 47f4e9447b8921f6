//! Tests of the whole-sphere block, its eigenvalue and limit, and the check.

use glam::DVec3;

use super::*;
use crate::world::ContactParams;

const RADIUS: f64 = 5e-4;
// The paper's glass sphere: ρ = 2500 kg/m³, d = 1 mm.
const MASS: f64 = 2500.0 * std::f64::consts::PI * 1e-9 / 6.0;
const INERTIA: f64 = 0.4 * MASS * RADIUS * RADIUS;
const DT: f64 = 1e-5;

fn paper() -> ContactParams {
    ContactParams::default()
}

fn wall_arm() -> f64 {
    paper().rolling_arm.arm(RADIUS)
}

fn sphere_arm() -> f64 {
    paper().rolling_arm.arm(0.5 * RADIUS)
}

fn lambda(b: &SphereBlock, dt: f64) -> f64 {
    b.lambda(MASS, INERTIA, dt)
}

#[test]
fn jacobi_finds_the_largest_eigenvalue_of_a_rotated_diagonal() {
    let d = [3.0, -1.0, 7.5, 0.25, 7.0, 2.0];
    let mut a = [[0.0; 6]; 6];
    for i in 0..6 {
        a[i][i] = d[i];
    }
    // Three Givens rotations QᵀAQ mix every pair of the top eigenvalues.
    for (p, q, t) in [(2, 4, 0.7), (0, 2, -1.1), (4, 5, 0.3)] {
        let (c, s) = (f64::cos(t), f64::sin(t));
        for k in 0..6 {
            let (x, y) = (a[k][p], a[k][q]);
            a[k][p] = c * x - s * y;
            a[k][q] = s * x + c * y;
        }
        for k in 0..6 {
            let (x, y) = (a[p][k], a[q][k]);
            a[p][k] = c * x - s * y;
            a[q][k] = s * x + c * y;
        }
    }
    assert!(a[2][4].abs() > 0.1, "the rotations mixed the matrix");
    // Round-off of a few rotations: a few ulps of the largest entry.
    assert!((largest_eigenvalue(a) - 7.5).abs() < 1e-12);
}

#[test]
fn the_closed_form_blocks_equal_the_jacobian_products() {
    // K = Σ k JᵀJ with the displacement rows written out (module docs).
    let n = DVec3::new(0.3, -0.5, 0.8).normalize();
    let (arm, ra) = (4.9e-4, 2.5e-4);
    let p = paper();
    let mut b = SphereBlock::default();
    b.add(n, arm, ra, &p, At::LINEAR);
    let v = n.to_array();
    let skew = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let mut rows: Vec<([f64; 6], f64)> = vec![([v[0], v[1], v[2], 0.0, 0.0, 0.0], 0.0)];
    rows[0].1 = p.normal_stiffness;
    for r in 0..3 {
        let mut t = [0.0; 6];
        let mut q = [0.0; 6];
        for c in 0..3 {
            t[c] = if r == c { 1.0 } else { 0.0 } - v[r] * v[c];
            t[c + 3] = -arm * skew[r][c];
            q[c + 3] = -ra * skew[r][c];
        }
        rows.push((t, p.tangential_stiffness));
        rows.push((q, p.rolling_stiffness));
    }
    for a in 0..6 {
        for c in 0..6 {
            let want: f64 = rows.iter().map(|(j, k)| k * j[a] * j[c]).sum();
            // Sums of a few products of order k: 1e-12 relative.
            assert!(
                (b.k[a][c] - want).abs() <= 1e-12 * p.normal_stiffness,
                "K[{a}][{c}]"
            );
        }
    }
}

#[test]
fn a_single_wall_contact_passes_and_matches_its_two_mode_analysis() {
    let p = paper();
    let mut b = SphereBlock::default();
    b.add(DVec3::NEG_Z, RADIUS, wall_arm(), &p, At::LINEAR);
    // With C = βK, A = (Δt² + 2βΔt) M^-1/2 K M^-1/2. One contact splits into the normal
    // mode and, per tangent direction, the sliding translation u coupled to the rotation θ
    // about the other tangent: K̃ = [[k_t/m, −k_t a/√(mI)], [−k_t a/√(mI), (k_t a² +
    // k_r a_r²)/I]], whose largest eigenvalue is closed-form.
    let beta = p.normal_damping / p.normal_stiffness;
    let (a, ar) = (RADIUS, wall_arm());
    let x = p.tangential_stiffness / MASS;
    let y = (p.tangential_stiffness * a * a + p.rolling_stiffness * ar * ar) / INERTIA;
    let z = p.tangential_stiffness * a / (MASS * INERTIA).sqrt();
    let coupled = 0.5 * (x + y) + (0.25 * (x - y).powi(2) + z * z).sqrt();
    let normal = p.normal_stiffness / MASS;
    let want = (DT * DT + 2.0 * beta * DT) * coupled.max(normal);
    let got = lambda(&b, DT);
    assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
    assert!(
        got < LIMIT,
        "one wall contact passes at the paper's Δt: λ = {got}"
    );
}

#[test]
fn an_edge_sphere_with_one_neighbour_fails_at_the_paper_step_and_passes_at_half() {
    let p = paper();
    let mut b = SphereBlock::default();
    b.add(DVec3::NEG_Z, RADIUS, wall_arm(), &p, At::LINEAR);
    b.add(DVec3::NEG_X, RADIUS, wall_arm(), &p, At::LINEAR);
    b.add(DVec3::X, RADIUS, sphere_arm(), &p, At::LINEAR);
    assert!(lambda(&b, DT) >= LIMIT, "λ = {}", lambda(&b, DT));
    assert!(!b.passes(MASS, INERTIA, DT));
    assert!(lambda(&b, 0.5 * DT) < LIMIT, "λ = {}", lambda(&b, 0.5 * DT));
    assert!(b.passes(MASS, INERTIA, 0.5 * DT));
    let limit = b.limit(MASS, INERTIA);
    assert!(limit > 0.5 * DT && limit < DT, "limit {limit}");
}

#[test]
fn the_bulk_passes_with_mercury_ratios_and_fails_with_equal_dampings() {
    // Six neighbours, about a settled frictional packing's Z.
    let dirs = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ];
    let p = paper();
    let mut equal = p;
    equal.tangential_damping = p.normal_damping;
    equal.rolling_damping = p.normal_damping;
    let (mut b, mut e) = (SphereBlock::default(), SphereBlock::default());
    for n in dirs {
        b.add(n, RADIUS, sphere_arm(), &p, At::LINEAR);
        e.add(n, RADIUS, sphere_arm(), &equal, At::LINEAR);
    }
    assert!(b.passes(MASS, INERTIA, DT), "λ = {}", lambda(&b, DT));
    assert!(!e.passes(MASS, INERTIA, DT), "λ = {}", lambda(&e, DT));
}

#[test]
fn the_bisected_limit_is_the_closed_form_with_mercury_ratios() {
    let p = paper();
    let mut undamped = p;
    undamped.normal_damping = 0.0;
    undamped.tangential_damping = 0.0;
    undamped.rolling_damping = 0.0;
    let (mut b, mut k) = (SphereBlock::default(), SphereBlock::default());
    for n in [DVec3::NEG_Z, DVec3::X, DVec3::new(0.0, 0.6, 0.8)] {
        b.add(n, RADIUS, sphere_arm(), &p, At::LINEAR);
        k.add(n, RADIUS, sphere_arm(), &undamped, At::LINEAR);
    }
    // λ_K: with no damping and Δt = 1 s, A is M^-1/2 K M^-1/2 itself.
    let lambda_k = lambda(&k, 1.0);
    let want = closed_form_limit(p.normal_damping / p.normal_stiffness, lambda_k);
    let got = b.limit(MASS, INERTIA);
    // 60 bisections resolve far below this; the ratios 2/7 and 2/5 round at 1e-16.
    assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
}

#[test]
fn the_check_counts_failing_spheres_by_site_and_names_the_worst() {
    let p = paper();
    let sphere = |block: SphereBlock, walls: usize, id: u32| SphereInput {
        block,
        mass: MASS,
        inertia: INERTIA,
        id,
        position: DVec3::splat(id as f64),
        wall_contacts: walls,
    };
    let mut edge = SphereBlock::default();
    edge.add(DVec3::NEG_Z, RADIUS, wall_arm(), &p, At::LINEAR);
    edge.add(DVec3::NEG_X, RADIUS, wall_arm(), &p, At::LINEAR);
    edge.add(DVec3::X, RADIUS, sphere_arm(), &p, At::LINEAR);
    let mut single = SphereBlock::default();
    single.add(DVec3::NEG_Z, RADIUS, wall_arm(), &p, At::LINEAR);
    let [(_, corner), (_, bulk)] = worst_cases(&p, &p, RADIUS, 1.0, 0.25);
    let inputs = [
        sphere(single, 1, 0),
        sphere(edge.clone(), 2, 1),
        sphere(bulk, 0, 2),
        sphere(corner.clone(), 3, 3),
        sphere(SphereBlock::default(), 0, 4),
    ];
    let c = check(&inputs, DT);
    assert_eq!((c.spheres, c.bulk), (5, 2));
    assert_eq!((c.failing_bulk, c.failing_wall, c.failing_edge), (1, 0, 2));
    let worst = c.worst.unwrap();
    // Twelve neighbours stiffen the rotations more than the corner's three walls
    // (λ ≈ 4.98 against 4.67).
    assert_eq!((worst.id, worst.site), (2, Site::Bulk));
    assert!(lambda(&corner, DT) < worst.lambda);
    assert!(c.describe().contains("sphere 2"));
}
