//! Cohesion law `linear_adhesive`: reads the overlap (negative within the adhesive range
//! beyond contact), returns the adhesive pull.

/// MercuryDPM's linear reversible adhesive (`LinearReversibleAdhesiveInteraction`):
///
/// F_a = f_a           while the spheres overlap (δ ≥ 0),
/// F_a = f_a + k_a δ   in the range −f_a/k_a < δ < 0 beyond contact,
/// F_a = 0             farther apart,
///
/// a pull along the normal (returned ≥ 0; [`evaluate`](super::evaluate) subtracts it from the
/// normal force). It is reversible: the same on approach and on parting, so it needs no
/// history, and a pair within the range attracts before it touches. While δ < 0 only this pull
/// acts (no spring, dashpot or friction: the surfaces do not touch).
///
/// - f_a (`force`, N): the largest pull, the pull-off force;
/// - k_a (`stiffness`, N/m): the adhesive stiffness; the range is f_a/k_a.
#[inline(always)]
pub fn adhesive_force(overlap: f64, force: f64, stiffness: f64) -> f64 {
    if overlap >= 0.0 {
        force
    } else {
        (force + stiffness * overlap).max(0.0)
    }
}

/// The range of the adhesive beyond contact, f_a/k_a, m.
#[inline]
pub fn range(force: f64, stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        force / stiffness
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pull_is_constant_in_contact_and_falls_linearly_to_zero_at_its_range() {
        let (f, k) = (1e-4, 10.0); // range 10 µm
        assert_eq!(adhesive_force(1e-6, f, k), f);
        assert_eq!(adhesive_force(0.0, f, k), f);
        assert!((adhesive_force(-5e-6, f, k) - 0.5 * f).abs() < 1e-18);
        assert_eq!(adhesive_force(-1e-5, f, k), 0.0);
        assert_eq!(adhesive_force(-2e-5, f, k), 0.0);
        assert!((range(f, k) - 1e-5).abs() < 1e-20);
    }
}
