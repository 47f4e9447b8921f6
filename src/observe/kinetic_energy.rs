//! Kinetic energy and N_K (protocol §4): reads velocities, angular velocities, masses, inertias.

use glam::DVec3;

/// Total kinetic energy Σ ½ m v² + ½ I ω², J, over (v, ω, m, I) tuples, summed in the
/// order given (deterministic).
pub fn kinetic_energy(particles: impl Iterator<Item = (DVec3, DVec3, f64, f64)>) -> f64 {
    particles
        .map(|(v, w, m, i)| 0.5 * m * v.length_squared() + 0.5 * i * w.length_squared())
        .sum()
}

/// N_K: the number of particles whose translational kinetic energy ½ m v² exceeds
/// `threshold` (J). The paper uses K_c = m g d / 5, the energy of a fall by d/5.
pub fn count_above(v: &[DVec3], m: &[f64], threshold: f64) -> usize {
    v.iter()
        .zip(m)
        .filter(|(v, m)| 0.5 * **m * v.length_squared() > threshold)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_translation_and_rotation() {
        let e = kinetic_energy([(DVec3::X * 2.0, DVec3::Z * 3.0, 1.0, 0.5)].into_iter());
        assert_eq!(e, 0.5 * 4.0 + 0.5 * 0.5 * 9.0);
    }

    #[test]
    fn counts_only_fast_particles() {
        assert_eq!(
            count_above(&[DVec3::X, DVec3::X * 0.1], &[1.0, 1.0], 0.1),
            1
        );
    }
}
