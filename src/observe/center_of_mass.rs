//! z_cm (protocol §4): reads positions and masses.

use glam::DVec3;

/// Centre of mass Σ m_i x_i / Σ m_i, m, over (x, m) pairs summed in the order given
/// (deterministic); None for an empty or massless set.
pub fn center_of_mass(particles: impl Iterator<Item = (DVec3, f64)>) -> Option<DVec3> {
    let (mut sum, mut total) = (DVec3::ZERO, 0.0);
    for (x, m) in particles {
        sum += x * m;
        total += m;
    }
    (total > 0.0).then(|| sum / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_mean() {
        let c = center_of_mass([(DVec3::ZERO, 1.0), (DVec3::Z, 3.0)].into_iter());
        assert_eq!(c, Some(DVec3::Z * 0.75));
        assert_eq!(center_of_mass(std::iter::empty()), None);
    }
}
