//! z_cm (SPEC §4): reads positions and masses.

use glam::DVec3;

/// Mass-weighted mean of the centres, m; zero for an empty set.
pub fn center_of_mass(x: &[DVec3], m: &[f64]) -> DVec3 {
    let total: f64 = m.iter().sum();
    if total == 0.0 {
        return DVec3::ZERO;
    }
    x.iter().zip(m).map(|(x, m)| *x * *m).sum::<DVec3>() / total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_mean() {
        let c = center_of_mass(&[DVec3::ZERO, DVec3::Z], &[1.0, 3.0]);
        assert_eq!(c, DVec3::Z * 0.75);
    }
}
