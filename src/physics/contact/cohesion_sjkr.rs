//! Cohesion law `sjkr`: reads the overlap and the two radii, returns the cohesive pull.

/// The contact area A = π a² of two spheres of radii `ri` and `rj` (m) at overlap `overlap`
/// (m; `rj` infinite for a wall): the circle where the two surfaces intersect, of radius
/// a² = R_i² − x² with x = (d² + R_i² − R_j²)/(2d) the distance from i's centre to its plane
/// and d = R_i + R_j − δ; against a plane, a² = R_i² − (R_i − δ)² = 2 R_i δ − δ². m².
#[inline(always)]
pub fn contact_area(ri: f64, rj: f64, overlap: f64) -> f64 {
    let a_sq = if rj.is_infinite() {
        overlap * (2.0 * ri - overlap)
    } else {
        let d = ri + rj - overlap;
        let x = (d * d + ri * ri - rj * rj) / (2.0 * d);
        ri * ri - x * x
    };
    std::f64::consts::PI * a_sq.max(0.0)
}

/// LIGGGHTS's simplified JKR cohesion (`cohesion sjkr`; after Johnson, Kendall & Roberts,
/// *Proc. R. Soc. A* 324, 301 (1971), the adhesive work over the contact area):
///
/// F_coh = k_c A,  A = π a² ([`contact_area`]),
///
/// an attraction along the normal while the spheres overlap (none once they part, so the
/// neighbour search needs no reach beyond contact).
///
/// - k_c (`energy_density`, J/m³ = N/m²): the cohesion energy density;
/// - A (`area`, m²).
///
/// Returns F_coh ≥ 0, N, which [`evaluate`](super::evaluate) subtracts from the normal force.
/// The Coulomb caps keep using the normal law's |f_n|, as LIGGGHTS does.
#[inline(always)]
pub fn cohesive_force(energy_density: f64, area: f64) -> f64 {
    energy_density * area
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contact_area_is_the_intersection_circle() {
        // Two equal spheres: a² = R² − ((2R − δ)/2)² = R δ − δ²/4.
        let (r, d) = (1e-3, 1e-5);
        let a = contact_area(r, r, d);
        let want = std::f64::consts::PI * (r * d - d * d / 4.0);
        assert!((a / want - 1.0).abs() < 1e-9, "{a} {want}");
        // A plane: a² = 2 R δ − δ²; a very large sphere tends to it.
        let plane = contact_area(r, f64::INFINITY, d);
        assert!((plane / (std::f64::consts::PI * (2.0 * r * d - d * d)) - 1.0).abs() < 1e-12);
        assert!((contact_area(r, 1e3, d) / plane - 1.0).abs() < 1e-5);
        assert_eq!(cohesive_force(1e5, 2e-8), 1e5 * 2e-8);
    }
}
