//! Normal contact law `hertz`: reads the overlap, the normal approach speed, the pair's
//! effective radius and mass, returns the normal force magnitude.

use crate::world::ContactParams;

/// The constants of this law, from the normal part of a [`ContactParams`]: E*, the damping
/// coefficient c and whether f_n is clipped at zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzParams {
    /// E*, Pa.
    pub modulus: f64,
    /// c (dimensionless), from the restitution by
    /// [`hertz_damping_for`](crate::world::contact_model::hertz_damping_for).
    pub damping: f64,
    /// Clip f_n at zero.
    pub clip: bool,
}

impl HertzParams {
    /// The normal part of `p`.
    pub fn of(p: &ContactParams) -> Self {
        Self {
            modulus: p.contact_modulus,
            damping: p.hertz_damping,
            clip: p.clip_normal_force,
        }
    }
}

/// Hertz's normal force with a viscous damping of Tsuji's form (Hertz 1882; Johnson,
/// *Contact Mechanics* (1985) §4.2; damping after Tsuji, Tanaka & Ishida, *Powder Technol.* 71,
/// 239 (1992), as LIGGGHTS `model hertz` writes it):
///
/// f_n = 4/3 E* √R* δ^{3/2} + c √(m* k_n) v_n,  k_n = ∂f/∂δ = 2 E* √(R* δ)
///
/// - δ (`overlap`, m) > 0 in contact; v_n (`normal_speed`, m/s) > 0 approaching;
/// - R* (`r_eff`, m) and m* (`m_eff`, kg) of the pair (R and m against a wall);
/// - E* (`p.modulus`, Pa), c (`p.damping`, –).
///
/// The damping grows as δ^{1/4}, which makes the restitution independent of the impact
/// speed; c is solved from the e asked (see
/// [`hertz_collision`](crate::world::contact_model::hertz_collision)), so that the measured
/// e is e itself rather than the approximation of Tsuji's β formula. Not clipped unless
/// `p.clip` (the calibration follows the same choice).
#[inline(always)]
pub fn normal_force(
    p: &HertzParams,
    overlap: f64,
    r_eff: f64,
    m_eff: f64,
    normal_speed: f64,
) -> f64 {
    let root = (r_eff * overlap).sqrt();
    let elastic = 4.0 / 3.0 * p.modulus * root * overlap;
    let f = if p.damping == 0.0 {
        elastic
    } else {
        let k_n = 2.0 * p.modulus * root;
        elastic + p.damping * (m_eff * k_n).sqrt() * normal_speed
    };
    if p.clip { f.max(0.0) } else { f }
}

/// The elastic Hertz collision of two bodies of effective mass `m_eff` (kg) and radius
/// `r_eff` (m) with contact modulus `modulus` (Pa) at relative speed `speed` (m/s): the
/// largest overlap δ_max = (15 m* v²/(16 E* √R*))^{2/5} (m), the largest force
/// 4/3 E* √R* δ_max^{3/2} (N) and the contact time 2.9432 δ_max / v (s) (Johnson, *Contact
/// Mechanics*, §11.1).
pub fn elastic_impact(modulus: f64, r_eff: f64, m_eff: f64, speed: f64) -> (f64, f64, f64) {
    let delta = (15.0 * m_eff * speed * speed / (16.0 * modulus * r_eff.sqrt())).powf(0.4);
    let force = 4.0 / 3.0 * modulus * r_eff.sqrt() * delta.powf(1.5);
    (delta, force, 2.9432 * delta / speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(modulus: f64, damping: f64, clip: bool) -> HertzParams {
        HertzParams {
            modulus,
            damping,
            clip,
        }
    }

    #[test]
    fn elastic_force_grows_as_the_three_halves_power() {
        let p = law(1e9, 0.0, false);
        let f1 = normal_force(&p, 1e-6, 1e-3, 1e-3, 0.0);
        let f2 = normal_force(&p, 4e-6, 1e-3, 1e-3, 0.0);
        assert!((f2 / f1 - 8.0).abs() < 1e-12);
        assert!((f1 - 4.0 / 3.0 * 1e9 * (1e-3f64 * 1e-6).sqrt() * 1e-6).abs() < 1e-12 * f1);
    }

    #[test]
    fn damping_resists_the_approach_and_separation_attracts_unless_clipped() {
        let p = law(1e9, 0.5, false);
        let still = normal_force(&p, 1e-6, 1e-3, 1e-3, 0.0);
        assert!(normal_force(&p, 1e-6, 1e-3, 1e-3, 1.0) > still);
        assert!(normal_force(&p, 1e-9, 1e-3, 1e-3, -10.0) < 0.0);
        assert_eq!(
            normal_force(&law(1e9, 0.5, true), 1e-9, 1e-3, 1e-3, -10.0),
            0.0
        );
    }

    #[test]
    fn the_impact_formulas_agree_with_energy_conservation() {
        // ½ m* v² = ∫ f dδ = 8/15 E* √R* δ_max^{5/2}.
        let (e, r, m, v) = (2.5e10, 5e-3, 5.86e-3, 20.0);
        let (d, f, _) = elastic_impact(e, r, m, v);
        let work = 8.0 / 15.0 * e * r.sqrt() * d.powf(2.5);
        assert!((work / (0.5 * m * v * v) - 1.0).abs() < 1e-12);
        assert!((f - 4.0 / 3.0 * e * r.sqrt() * d.powf(1.5)).abs() < 1e-9 * f);
    }
}
