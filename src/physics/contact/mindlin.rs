//! Tangential contact law `mindlin`: Mindlin's no-slip stiffness on the history spring of
//! [`tangential_spring`](super::tangential_spring). Reads the overlap, the pair's effective
//! radius and mass; returns the spring's constants at this overlap, which
//! [`tangential_force`](super::tangential_spring::tangential_force) then applies.

use super::tangential_spring::TangentialParams;
use crate::world::ContactParams;

/// The constants of this law, from the sliding part of a [`ContactParams`]: G*, the damping
/// coefficient c (shared with the Hertz normal part) and μ_p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MindlinParams {
    /// G*, Pa.
    pub shear_modulus: f64,
    /// c (dimensionless).
    pub damping: f64,
    /// μ_p.
    pub friction: f64,
}

impl MindlinParams {
    /// The sliding part of `p`.
    pub fn of(p: &ContactParams) -> Self {
        Self {
            shear_modulus: p.contact_shear_modulus,
            damping: p.hertz_damping,
            friction: p.sliding_friction,
        }
    }
}

/// Mindlin's no-slip tangential stiffness (Mindlin, *J. Appl. Mech.* 16, 259 (1949); the
/// "no-slip" model of Di Renzo & Di Maio, *Chem. Eng. Sci.* 59, 525 (2004); LAMMPS
/// `pair granular … tangential mindlin`, LIGGGHTS `tangential history` with `model hertz`):
///
/// k_t = 8 G* √(R* δ),  γ_t = c √(m* k_t),
///
/// - δ (`overlap`, m), R* (`r_eff`, m), m* (`m_eff`, kg);
/// - G* (`p.shear_modulus`, Pa), c (`p.damping`, –, the Hertz normal part's coefficient).
///
/// The spring keeps the accumulated tangential displacement ξ (m) and the force is
/// F_t = −k_t(δ) ξ − γ_t v_t with the stiffness of the current overlap (LAMMPS's `mindlin`,
/// not `mindlin_rescale`): when δ shrinks the force shrinks with it, without rescaling ξ.
/// The Coulomb cap |F_t| ≤ μ_p |f_n| resets ξ to −(F_t + γ_t v_t)/k_t, as for the linear
/// spring, but never to a spring that pushes along the slip: where the dashpot alone exceeds
/// the cap, ξ ← 0 ([`SlipReset::NeverAlongTheSlip`](super::tangential_spring::SlipReset)).
/// With k_t growing as √δ such a spring would be scaled up by k_t(δ')/k_t(δ) at the next
/// step and turn the force along the slip: in Chung & Ooi's test 6 at e = 0.5 (aluminium
/// alloy) that cost 16 % of the sliding impulse μ_p ∫|f_n| dt at 70° and 9 % at 85°. Returns the spring's constants at this overlap.
#[inline(always)]
pub fn spring_at(p: &MindlinParams, overlap: f64, r_eff: f64, m_eff: f64) -> TangentialParams {
    spring_of_radius(p, (r_eff * overlap).sqrt(), m_eff)
}

/// The same spring for a contact of radius `a` (m): k_t = 8 G* a (a = √(R* δ) for Hertz,
/// the JKR contact radius for [`cohesion_jkr`](super::cohesion_jkr)).
#[inline(always)]
pub fn spring_of_radius(p: &MindlinParams, a: f64, m_eff: f64) -> TangentialParams {
    let stiffness = 8.0 * p.shear_modulus * a;
    let damping = if p.damping == 0.0 {
        0.0
    } else {
        p.damping * (m_eff * stiffness).sqrt()
    };
    TangentialParams {
        stiffness,
        damping,
        friction: p.friction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_grows_with_the_contact_radius() {
        let p = MindlinParams {
            shear_modulus: 1e9,
            damping: 0.0,
            friction: 0.3,
        };
        let a = spring_at(&p, 1e-6, 1e-3, 1e-3);
        let b = spring_at(&p, 4e-6, 1e-3, 1e-3);
        assert!((a.stiffness - 8.0 * 1e9 * (1e-9f64).sqrt()).abs() < 1e-6);
        assert!((b.stiffness / a.stiffness - 2.0).abs() < 1e-12);
        assert_eq!((a.damping, a.friction), (0.0, 0.3));
    }

    #[test]
    fn the_ratio_to_the_normal_tangent_stiffness_is_mindlins() {
        // k_t/k_n = 8 G*/(2 E*) = 2(1 − ν)/(2 − ν) for two equal spheres of one material.
        let nu: f64 = 0.3;
        let e = 7e10;
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let g_star = e / (4.0 * (2.0 - nu) * (1.0 + nu));
        let p = MindlinParams {
            shear_modulus: g_star,
            damping: 0.0,
            friction: 0.1,
        };
        let k_n = 2.0 * e_star * (1e-3f64 * 1e-6).sqrt();
        let ratio = spring_at(&p, 1e-6, 1e-3, 1.0).stiffness / k_n;
        assert!(
            (ratio - 2.0 * (1.0 - nu) / (2.0 - nu)).abs() < 1e-12,
            "{ratio}"
        );
    }
}
