//! Kinetic energy and N_K (protocol §4): reads velocities, angular velocities, masses, inertias
//! and radii.

use glam::DVec3;

use crate::world::{AngularVelocity, Inertia, Mass, Radius, Velocity};

/// Total kinetic energy Σ ½ m v² + ½ I ω², J, over (v, ω, m, I) tuples, summed in the
/// order given (deterministic).
pub fn kinetic_energy(particles: impl Iterator<Item = (DVec3, DVec3, f64, f64)>) -> f64 {
    particles
        .map(|(v, w, m, i)| 0.5 * m * v.length_squared() + 0.5 * i * w.length_squared())
        .sum()
}

/// K_c = m g d / 5 with d = 2R (J): the energy of a fall by d/5, N_K's threshold.
#[inline]
fn fall_energy(m: f64, r: f64, g: f64) -> f64 {
    m * g * 2.0 * r / 5.0
}

/// N_K (protocol §4; Salinas et al.): the particles whose translational K = ½ m v² exceeds
/// K_c = m g d / 5 (J, the energy of a fall by d/5), each with its own m and d = 2R; g in m/s².
pub fn count_fast(v: &[Velocity], m: &[Mass], r: &[Radius], g: f64) -> usize {
    v.iter()
        .zip(m)
        .zip(r)
        .filter(|((v, m), r)| 0.5 * m.0 * v.0.length_squared() > fall_energy(m.0, r.0, g))
        .count()
}

/// N_K with rotation: the particles whose whole K = ½ m v² + ½ I ω² (J) exceeds the same
/// K_c = m g d / 5. The paper writes only "kinetic energy"; this is the other reading.
pub fn count_fast_rotating(
    v: &[Velocity],
    w: &[AngularVelocity],
    m: &[Mass],
    i: &[Inertia],
    r: &[Radius],
    g: f64,
) -> usize {
    (0..v.len())
        .filter(|&k| {
            0.5 * m[k].0 * v[k].0.length_squared() + 0.5 * i[k].0 * w[k].0.length_squared()
                > fall_energy(m[k].0, r[k].0, g)
        })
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
        // K_c = m g d / 5 = 1 · 1 · 0.5 / 5 = 0.1 J (R = 0.25, g = 1): ½ v² = 0.5 and 0.005.
        let v = [Velocity(DVec3::X), Velocity(DVec3::X * 0.1)];
        assert_eq!(count_fast(&v, &[Mass(1.0); 2], &[Radius(0.25); 2], 1.0), 1);
    }

    #[test]
    fn n_k_with_rotation_counts_a_sphere_that_only_spins() {
        // 1 mm glass: m = 1.309e-6 kg, I = 2/5 m R², K_c = m g d / 5 = 2.57e-9 J. A sphere at
        // rest spinning at ω with ½ I ω² = 2 K_c, another moving at v with ½ m v² = 2 K_c, a
        // third with K_c/4 in each.
        let (m, r, g): (f64, f64, f64) = (1.309e-6, 5e-4, 9.81);
        let inertia = 0.4 * m * r * r;
        let k_c = m * g * 2.0 * r / 5.0;
        let spin = (4.0 * k_c / inertia).sqrt();
        let speed = (4.0 * k_c / m).sqrt();
        let v = [
            DVec3::ZERO,
            DVec3::X * speed,
            DVec3::X * speed / 8f64.sqrt(),
        ]
        .map(Velocity);
        let w = [DVec3::Z * spin, DVec3::ZERO, DVec3::Z * spin / 8f64.sqrt()].map(AngularVelocity);
        let (mm, ii, rr) = ([Mass(m); 3], [Inertia(inertia); 3], [Radius(r); 3]);
        assert_eq!(count_fast(&v, &mm, &rr, g), 1);
        // The third has K_c/4 + K_c/4: below K_c with rotation too.
        assert_eq!(count_fast_rotating(&v, &w, &mm, &ii, &rr, g), 2);
    }
}
