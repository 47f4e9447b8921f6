//! Cohesion law `jkr`: reads the overlap (negative while a neck holds the spheres together),
//! the pair's E* and R* and the work of adhesion w; returns the contact radius and the JKR
//! normal force that replaces Hertz's elastic force.
//!
//! Johnson, Kendall & Roberts, *Proc. R. Soc. A* 324, 301 (1971); in DEM form as LAMMPS's
//! `pair granular … normal jkr` (Marshall, *J. Comput. Phys.* 228, 1541 (2009)). With E* and R*
//! of the pair (Pa, m) and w the work of adhesion (J/m²; twice the surface energy γ of two
//! like surfaces, so LAMMPS's γ is w/2):
//!
//! δ(a) = a²/R* − √(2π w a / E*),  F(a) = 4 E* a³/(3 R*) − √(8π w E* a³)  (> 0 repulsive).
//!
//! A contact forms when the spheres touch (δ = 0, where a = a₀ = (2π w R*²/E*)^{1/3} and the
//! force jumps to −4/3 π w R*), holds as they part through the neck (δ < 0), pulls at most
//! F_c = 3/2 π w R* (at a_f = (9π w R*²/(8 E*))^{1/3}), and breaks at the least overlap of the
//! stable branch, δ_c = −3/4 (π² w² R*/E*²)^{1/3}, where a_c = (π w R*²/(8 E*))^{1/3} and
//! F = −5/6 π w R*. So the contact is hysteretic: at a negative overlap above δ_c it pulls
//! while parting, and exerts nothing while approaching.

/// The contact radius a (m) of the stable JKR branch at overlap `overlap` (m), for a pair of
/// effective radius `r` (m), contact modulus `e_star` (Pa) and work of adhesion `w` (J/m²),
/// or `None` below the break-off overlap [`break_overlap`] (no stable contact there).
///
/// Solves δ(a) = δ by Newton's method from a₁ = √(R* max(δ, 0)) + 2 a₀, which lies right of
/// the root: δ(a) is convex, so the iterates decrease monotonically onto the stable (larger)
/// root; 60 iterations bound the loop, and it stops when a step changes a by less than
/// 1e-15 a (quadratic convergence reaches that in 5–8 from a₁).
#[inline]
pub fn contact_radius(overlap: f64, r: f64, e_star: f64, w: f64) -> Option<f64> {
    if overlap < break_overlap(r, e_star, w) {
        return None;
    }
    let s = 2.0 * std::f64::consts::PI * w / e_star; // 2π w / E*, m
    let a0 = (s * r * r).cbrt();
    let mut a = (r * overlap.max(0.0)).sqrt() + 2.0 * a0;
    for _ in 0..60 {
        let root = (s * a).sqrt();
        let f = a * a / r - root - overlap;
        let df = 2.0 * a / r - 0.5 * root / a;
        let step = f / df;
        // Just above δ_c the slope vanishes at the root: never step left of a_c.
        let next = (a - step).max(0.5 * a);
        if (a - next).abs() <= 1e-15 * a {
            a = next;
            break;
        }
        a = next;
    }
    Some(a)
}

/// The JKR normal force F(a) = 4 E* a³/(3 R*) − √(8π w E* a³) at contact radius `a` (m), N
/// (> 0 repulsive).
#[inline]
pub fn normal_force(a: f64, r: f64, e_star: f64, w: f64) -> f64 {
    let a3 = a * a * a;
    4.0 * e_star * a3 / (3.0 * r) - (8.0 * std::f64::consts::PI * w * e_star * a3).sqrt()
}

/// The overlap at which a JKR contact breaks, δ_c = −3/4 (π² w² R*/E*²)^{1/3}, m (≤ 0).
#[inline]
pub fn break_overlap(r: f64, e_star: f64, w: f64) -> f64 {
    let u = std::f64::consts::PI * w / e_star;
    -0.75 * (u * u * r).cbrt()
}

/// The pull-off force F_c = 3/2 π w R*, N: the largest pull of the contact.
#[inline]
pub fn pull_off_force(r: f64, w: f64) -> f64 {
    1.5 * std::f64::consts::PI * w * r
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    // Glass-like, soft DEM values: R* = 0.25 mm, E* = 10 MPa, w = 0.05 J/m².
    const R: f64 = 2.5e-4;
    const E: f64 = 1e7;
    const W: f64 = 0.05;

    fn overlap_of(a: f64) -> f64 {
        a * a / R - (2.0 * PI * W * a / E).sqrt()
    }

    #[test]
    fn the_contact_radius_inverts_the_overlap_on_the_stable_branch() {
        let a_c = (PI * W * R * R / (8.0 * E)).cbrt();
        for factor in [1.0001, 1.01, 1.3, 2.0, 5.0, 30.0] {
            let a = factor * a_c;
            let got = contact_radius(overlap_of(a), R, E, W).unwrap();
            assert!((got / a - 1.0).abs() < 1e-9, "a = {a}, got {got}");
        }
        // Below δ_c there is no contact.
        let dc = break_overlap(R, E, W);
        assert!((overlap_of(a_c) / dc - 1.0).abs() < 1e-12, "δ(a_c) = δ_c");
        assert!(contact_radius(dc * 1.001, R, E, W).is_none());
    }

    #[test]
    fn the_force_pulls_at_most_three_halves_pi_w_r_and_breaks_at_five_sixths() {
        // Sweep the stable branch from a_c outwards: the least force is −3/2 π w R* (at
        // a_f), the force at a_c is −5/6 π w R*, at δ = 0 it is −4/3 π w R*; and without
        // adhesion the law is Hertz's.
        let a_c = (PI * W * R * R / (8.0 * E)).cbrt();
        let least = (0..200_000)
            .map(|k| normal_force(a_c * (1.0 + k as f64 * 1e-5), R, E, W))
            .fold(f64::INFINITY, f64::min);
        let fc = pull_off_force(R, W);
        assert!((least / -fc - 1.0).abs() < 1e-6, "{least} against {}", -fc);
        let at_break = normal_force(a_c, R, E, W);
        assert!((at_break / (-5.0 / 6.0 * PI * W * R) - 1.0).abs() < 1e-12);
        let a0 = contact_radius(0.0, R, E, W).unwrap();
        let snap = normal_force(a0, R, E, W);
        assert!(
            (snap / (-4.0 / 3.0 * PI * W * R) - 1.0).abs() < 1e-9,
            "{snap}"
        );
        let d: f64 = 1e-6;
        let a = contact_radius(d, R, E, 0.0).unwrap();
        let hertz = 4.0 / 3.0 * E * R.sqrt() * d.powf(1.5);
        assert!((normal_force(a, R, E, 0.0) / hertz - 1.0).abs() < 1e-12);
    }
}
