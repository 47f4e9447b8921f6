//! Packing fraction φ in a control cuboid (protocol §4; the paper's is x, y ∈ [2d, 22d],
//! z ∈ [2d, 25d]), two ways: the paper's centre count, and the exact volume of the spheres
//! inside the cuboid. Reads centres and radii.

use glam::DVec3;

use crate::observe::region::Cuboid;

/// φ by centre count: Σ (4/3 π R_i³) over spheres whose centres lie in the cuboid, / V.
/// The paper's definition; it jumps by a whole sphere as a centre crosses a face.
pub fn phi_centres(centres: impl Iterator<Item = (DVec3, f64)>, c: &Cuboid) -> f64 {
    let v: f64 = centres
        .filter(|(x, _)| c.contains(*x))
        .map(|(_, r)| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    v / c.volume()
}

/// φ by volume: Σ |sphere_i ∩ cuboid| / V, each intersection computed by
/// [`sphere_box_volume`].
pub fn phi_volume(centres: impl Iterator<Item = (DVec3, f64)>, c: &Cuboid) -> f64 {
    let v: f64 = centres.map(|(x, r)| sphere_box_volume(x, r, c)).sum();
    v / c.volume()
}

/// ∫₀^x √(ρ² − u²) du for 0 ≤ x ≤ ρ: ½ (x √(ρ² − x²) + ρ² asin(x/ρ)).
fn segment(x: f64, rho: f64) -> f64 {
    let x = x.clamp(0.0, rho);
    0.5 * (x * (rho * rho - x * x).max(0.0).sqrt() + rho * rho * (x / rho).clamp(-1.0, 1.0).asin())
}

/// Area of {0 ≤ u ≤ x, 0 ≤ v ≤ y, u² + v² ≤ ρ²} for a disk of radius ρ about the origin,
/// extended as an odd function in x and in y (so that inclusion–exclusion over a rectangle's
/// corners gives its intersection with the disk).
fn quadrant_area(x: f64, y: f64, rho: f64) -> f64 {
    let s = x.signum() * y.signum();
    let (x, y) = (x.abs().min(rho), y.abs().min(rho));
    if s == 0.0 || rho <= 0.0 {
        return 0.0;
    }
    if x * x + y * y <= rho * rho {
        return s * x * y;
    }
    // Columns u < x* are cut by v = y, the rest by the circle.
    let xs = (rho * rho - y * y).max(0.0).sqrt();
    s * (y * xs + segment(x, rho) - segment(xs, rho))
}

/// Area of the disk of radius ρ centred at the origin inside [y0, y1] × [z0, z1].
fn disk_rect_area(rho: f64, y0: f64, y1: f64, z0: f64, z1: f64) -> f64 {
    quadrant_area(y1, z1, rho) - quadrant_area(y0, z1, rho) - quadrant_area(y1, z0, rho)
        + quadrant_area(y0, z0, rho)
}

/// Volume of the sphere (centre `x`, radius `r`) inside the cuboid, m³: exact when the sphere
/// is wholly inside or outside or cut by one face (sphere minus cap); otherwise ∫ A(s) ds over
/// the slices s along x, where A is the exact area of the slice disk inside the cuboid's
/// cross-section, integrated piecewise between its kinks by adaptive Simpson quadrature to a
/// relative error below 1e-9 of the sphere's volume.
pub fn sphere_box_volume(x: DVec3, r: f64, c: &Cuboid) -> f64 {
    let full = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let (lo, hi) = (c.lo - x, c.hi - x);
    if lo.cmpge(DVec3::splat(r)).any() || hi.cmple(DVec3::splat(-r)).any() {
        return 0.0;
    }
    if lo.cmple(DVec3::splat(-r)).all() && hi.cmpge(DVec3::splat(r)).all() {
        return full;
    }
    // Faces that cut the sphere, as signed distances from the centre (positive: the centre
    // is inside that face).
    let cuts: Vec<f64> = [-lo.x, -lo.y, -lo.z, hi.x, hi.y, hi.z]
        .into_iter()
        .filter(|h| h.abs() < r)
        .collect();
    if let [h] = cuts[..] {
        // One face (most boundary spheres): the sphere minus the cap beyond the face,
        // cap(t) = π t² (3R − t)/3 with t = R − h.
        let t = r - h;
        return full - std::f64::consts::PI * t * t * (3.0 * r - t) / 3.0;
    }
    let area = |s: f64| disk_rect_area((r * r - s * s).max(0.0).sqrt(), lo.y, hi.y, lo.z, hi.z);
    let (a, b) = (lo.x.max(-r), hi.x.min(r));
    if a >= b {
        return 0.0;
    }
    // Several faces (near the cuboid's edges and corners): A(s) has kinks where the slice
    // disk reaches a face or an edge of the cross-section; split there, then adapt.
    let mut knots = vec![a, b];
    for h in [lo.y, hi.y, lo.z, hi.z] {
        knots.push((r * r - h * h).max(0.0).sqrt());
        knots.push(-(r * r - h * h).max(0.0).sqrt());
    }
    for (y, z) in [(lo.y, lo.z), (lo.y, hi.z), (hi.y, lo.z), (hi.y, hi.z)] {
        let q = r * r - y * y - z * z;
        if q > 0.0 {
            knots.push(q.sqrt());
            knots.push(-q.sqrt());
        }
    }
    knots.retain(|k| *k >= a && *k <= b);
    knots.sort_by(f64::total_cmp);
    knots
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| adaptive_simpson(&area, w[0], w[1], 1e-9 * full, 20))
        .sum()
}

fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let (fa, fm, fb) = (f(a), f(m), f(b));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    simpson_step(f, a, b, fa, fm, fb, whole, tol, depth)
}

#[allow(clippy::too_many_arguments)]
fn simpson_step(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fm: f64,
    fb: f64,
    whole: f64,
    tol: f64,
    depth: u32,
) -> f64 {
    let m = 0.5 * (a + b);
    let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
    let (flm, frm) = (f(lm), f(rm));
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let delta = left + right - whole;
    if depth == 0 || delta.abs() <= 15.0 * tol {
        return left + right + delta / 15.0;
    }
    simpson_step(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1)
        + simpson_step(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn unit() -> Cuboid {
        Cuboid {
            lo: DVec3::ZERO,
            hi: DVec3::ONE,
        }
    }

    #[test]
    fn a_sphere_cut_by_faces_edges_and_corners() {
        let r = 0.2;
        let full = 4.0 / 3.0 * PI * r * r * r;
        let v = |x: DVec3| sphere_box_volume(x, r, &unit()) / full;
        // Exact fractions by symmetry: inside 1, on a face ½, on an edge ¼, on a corner ⅛.
        for (x, want) in [
            (DVec3::splat(0.5), 1.0),
            (DVec3::new(0.0, 0.5, 0.5), 0.5),
            (DVec3::new(0.0, 0.0, 0.5), 0.25),
            (DVec3::new(1.0, 0.0, 1.0), 0.125),
            (DVec3::new(-0.3, 0.5, 0.5), 0.0),
        ] {
            assert!((v(x) - want).abs() < 1e-9, "{x:?}: {} vs {want}", v(x));
        }
        // A cap of height h = R/2 through one face: π h² (3R − h)/3.
        let h = 0.1;
        let cap = PI * h * h * (3.0 * r - h) / 3.0;
        let got = sphere_box_volume(DVec3::new(0.5, 0.5, 1.0 + r - h), r, &unit());
        assert!((got - cap).abs() < 1e-10 * full, "{got} vs {cap}");
    }

    #[test]
    fn simple_cubic_lattice_has_phi_pi_over_six() {
        // Touching spheres of diameter a on a cubic lattice: one sphere per cell of a³, so
        // φ = π/6 in any box whose faces lie on lattice planes — midway between centres (both
        // definitions agree) or through centres (only the volume is exact; the closed-box
        // centre count then includes the spheres on the faces).
        let a = 0.1;
        let centres: Vec<(DVec3, f64)> = (0..12)
            .flat_map(|i| (0..12).flat_map(move |j| (0..12).map(move |k| (i, j, k))))
            .map(|(i, j, k)| (DVec3::new(i as f64, j as f64, k as f64) * a, 0.5 * a))
            .collect();
        let mid = Cuboid {
            lo: DVec3::splat(1.5 * a),
            hi: DVec3::splat(9.5 * a),
        };
        let through = Cuboid {
            lo: DVec3::splat(2.0 * a),
            hi: DVec3::new(9.0, 8.0, 10.0) * a,
        };
        let six = PI / 6.0;
        assert!((phi_centres(centres.iter().copied(), &mid) - six).abs() < 1e-12);
        assert!((phi_volume(centres.iter().copied(), &mid) - six).abs() < 1e-9);
        assert!((phi_volume(centres.iter().copied(), &through) - six).abs() < 1e-9);
        // The box is 7 × 6 × 8 cells; the closed box holds 8 × 7 × 9 centres.
        let counted = phi_centres(centres.iter().copied(), &through);
        assert!(
            (counted - six * (8.0 * 7.0 * 9.0) / (7.0 * 6.0 * 8.0)).abs() < 1e-12,
            "{counted}"
        );
    }
}
