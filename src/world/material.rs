//! Contact parameters: one [`ContactParams`] per material pair (walls have a
//! material too), the MercuryDPM rule that derives k and γ from (t_col, e), and the explicit
//! stability limit of every contact mode.
//!
//! Data only; read by the contact systems in [`physics`](crate::physics).

use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::world::contact_model::{
    ContactModel, NormalLaw, RollingLaw, TangentialLaw, TwistingLaw, hertz_damping_for,
};
use crate::world::contact_part::{MAX_PARAMETERS, PartValues};

/// Which lever arm turns the rolling-resistance "force" into a torque.
///
/// With arm a, the relative rolling velocity is v_r = a (ω_i − ω_j) × n, the spring and the cap
/// act on a force F_r (|F_r| ≤ μ_r |f_n|), and the torque on i is a n × F_r, so the largest
/// rolling torque is μ_r a |f_n|. The same arm in the velocity and in the torque keeps the
/// spring conservative (power = F_r · v_r).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RollingArm {
    /// a = 2 R_eff (MercuryDPM's `FrictionInteraction`, the paper's code): torque limit
    /// μ_r · 2R_eff · |f_n| = μ_r R |f_n| for two equal spheres, 2 μ_r R |f_n| against a wall.
    #[default]
    MercuryDpm,
    /// a = R_eff (LAMMPS `rolling sds`): half as strong.
    Lammps,
}

impl RollingArm {
    /// The arm a for an effective radius `r_eff`, m.
    #[inline]
    pub fn arm(self, r_eff: f64) -> f64 {
        match self {
            RollingArm::MercuryDpm => 2.0 * r_eff,
            RollingArm::Lammps => r_eff,
        }
    }
}

/// The contact constants of one material pair (protocol §1), all SI and absolute (not per mass).
///
/// | field | symbol | unit |
/// |---|---|---|
/// | `normal_stiffness` | k | N/m |
/// | `normal_damping` | γ_n | N s/m |
/// | `tangential_stiffness` | k_t | N/m |
/// | `tangential_damping` | γ_t | N s/m |
/// | `sliding_friction` | μ_p | – |
/// | `rolling_stiffness` | k_r | N/m |
/// | `rolling_damping` | γ_r | N s/m |
/// | `rolling_friction` | μ_r | – |
/// | `contact_modulus` | E* (Hertz) | Pa |
/// | `contact_shear_modulus` | G* (Mindlin) | Pa |
/// | `restitution` | e (Hertz damping) | – |
/// | `hertz_damping` | c, γ = c √(m* k_tan) | – |
/// | `cohesion_energy_density` | k_c (sjkr) | J/m³ |
/// | `rolling_stiffness_ratio` | κ_r, k_r = κ_r k_n(δ) (rolling spring with Hertz) | – |
/// | `rolling_damping_ratio` | κ_γr, γ_r = κ_γr γ_n(δ) (rolling spring with Hertz) | – |
/// | `surface_energy` | w, work of adhesion (jkr) | J/m² |
/// | `adhesion_force` | f_a (linear_adhesive) | N |
/// | `adhesion_stiffness` | k_a (linear_adhesive) | N/m |
/// | `twisting_stiffness_ratio` | κ_k, k_o = κ_k k_n(δ) (sds) | – |
/// | `twisting_damping_ratio` | κ_γ, γ_o = κ_γ γ_n(δ) (sds) | – |
/// | `twisting_friction` | μ_o (sds) | – |
///
/// Which law each part uses is [`model`](Self::model); a law reads only its own fields (the
/// linear normal law k and γ_n, Hertz E*, e and c, Mindlin G*).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// k, N/m.
    pub normal_stiffness: f64,
    /// γ_n, N s/m.
    pub normal_damping: f64,
    /// k_t, N/m.
    pub tangential_stiffness: f64,
    /// γ_t, N s/m.
    pub tangential_damping: f64,
    /// μ_p (Coulomb sliding friction).
    pub sliding_friction: f64,
    /// k_r, N/m (acts on the rolling displacement, see [`RollingArm`]).
    pub rolling_stiffness: f64,
    /// γ_r, N s/m.
    pub rolling_damping: f64,
    /// μ_r (rolling friction).
    pub rolling_friction: f64,
    /// Lever arm convention of the rolling resistance.
    pub rolling_arm: RollingArm,
    /// Clip the normal force at zero (no attraction at the end of a damped contact). Off by
    /// default, as in MercuryDPM's `LinearViscoelasticNormalSpecies`.
    pub clip_normal_force: bool,
    /// The law of each part. (The fields from here on default when a manifest written
    /// before them is read: the paper's law, whose constants are the ones above.)
    #[serde(default)]
    pub model: ContactModel,
    /// E* of the pair, Pa: 1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j (Hertz; 0 otherwise).
    #[serde(default)]
    pub contact_modulus: f64,
    /// G* of the pair, Pa: 1/G* = 2(2 − ν_i)(1 + ν_i)/E_i + 2(2 − ν_j)(1 + ν_j)/E_j
    /// (Mindlin; 0 otherwise).
    #[serde(default)]
    pub contact_shear_modulus: f64,
    /// The normal restitution e the Hertz damping is calibrated to (1 for the linear law,
    /// whose e follows from k and γ_n).
    #[serde(default = "elastic")]
    pub restitution: f64,
    /// The Hertz damping coefficient c (dimensionless): γ_n = c √(m* k_n(δ)) and
    /// γ_t = c √(m* k_t(δ)), from [`restitution`](Self::restitution) by
    /// [`hertz_damping_for`].
    #[serde(default)]
    pub hertz_damping: f64,
    /// The cohesion energy density k_c of `sjkr` cohesion, J/m³ (0 without cohesion).
    #[serde(default)]
    pub cohesion_energy_density: f64,
    /// κ_k of `twisting: "sds"`: the twist spring is k_o = κ_k k_n(δ), the normal law's
    /// tangent stiffness (0 without twisting).
    #[serde(default)]
    pub twisting_stiffness_ratio: f64,
    /// κ_γ of `twisting: "sds"`: the twist dashpot is γ_o = κ_γ γ_n(δ).
    #[serde(default)]
    pub twisting_damping_ratio: f64,
    /// μ_o of `twisting: "sds"`: the twisting torque is at most μ_o R* |f_n|.
    #[serde(default)]
    pub twisting_friction: f64,
    /// κ_r of the rolling spring under the Hertz law: k_r = κ_r k_n(δ), the tangent normal
    /// stiffness (the linear law's k_r is the constant `rolling_stiffness`).
    #[serde(default)]
    pub rolling_stiffness_ratio: f64,
    /// κ_γr of the rolling spring under the Hertz law: γ_r = κ_γr γ_n(δ).
    #[serde(default)]
    pub rolling_damping_ratio: f64,
    /// The work of adhesion w of `cohesion: "jkr"`, J/m² (pull-off 3/2 π w R*).
    #[serde(default)]
    pub surface_energy: f64,
    /// The largest pull f_a of `cohesion: "linear_adhesive"`, N.
    #[serde(default)]
    pub adhesion_force: f64,
    /// The adhesive stiffness k_a of `cohesion: "linear_adhesive"`, N/m (range f_a/k_a).
    #[serde(default)]
    pub adhesion_stiffness: f64,
    /// The parameters of the pair's part of one's own (`model.own`), in its order; 0
    /// without one.
    #[serde(default)]
    pub own_values: PartValues,
}

/// The restitution of a manifest written before the Hertz law (serde's default).
fn elastic() -> f64 {
    1.0
}

/// The paper's contact constants (protocol §1) with μ_p = 0.5: k = 2032.23 N/m,
/// γ_n = 0.0136 N s/m, k_t = 2/7 k, γ_t = 2/7 γ_n, k_r = 2/5 k, γ_r = 2/5 γ_n, μ_r = 0.05,
/// MercuryDPM rolling arm.
impl Default for ContactParams {
    fn default() -> Self {
        Self::linear(2032.23, 0.0136).with_mercury_ratios(0.5, 0.05)
    }
}

/// Period and restitution of a linear spring–dashpot collision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CollisionReport {
    /// Effective mass used, kg.
    pub effective_mass: f64,
    /// Contact duration t_col = π / √(k/m_eff − (γ/2m_eff)²), s.
    pub collision_time: f64,
    /// Normal restitution e = exp(−γ t_col / 2 m_eff).
    pub restitution: f64,
}

impl ContactParams {
    /// Normal spring–dashpot only (no friction, no rolling resistance).
    pub fn linear(normal_stiffness: f64, normal_damping: f64) -> Self {
        Self {
            normal_stiffness,
            normal_damping,
            tangential_stiffness: 0.0,
            tangential_damping: 0.0,
            sliding_friction: 0.0,
            rolling_stiffness: 0.0,
            rolling_damping: 0.0,
            rolling_friction: 0.0,
            rolling_arm: RollingArm::MercuryDpm,
            clip_normal_force: false,
            model: ContactModel::LINEAR,
            contact_modulus: 0.0,
            contact_shear_modulus: 0.0,
            restitution: 1.0,
            hertz_damping: 0.0,
            cohesion_energy_density: 0.0,
            twisting_stiffness_ratio: 0.0,
            twisting_damping_ratio: 0.0,
            twisting_friction: 0.0,
            rolling_stiffness_ratio: 0.0,
            rolling_damping_ratio: 0.0,
            surface_energy: 0.0,
            adhesion_force: 0.0,
            adhesion_stiffness: 0.0,
            own_values: [0.0; MAX_PARAMETERS],
        }
    }

    /// Hertz–Mindlin for two materials of Young's moduli E (Pa) and Poisson ratios ν each,
    /// with restitution e and sliding friction μ_p (no rolling resistance): E* and G* of the
    /// pair as in the fields' table, the damping coefficient from e
    /// ([`hertz_damping_for`]). `b = None` is a pair of equal materials.
    pub fn hertz_mindlin(
        a: (f64, f64),
        b: Option<(f64, f64)>,
        restitution: f64,
        sliding_friction: f64,
    ) -> Result<Self> {
        let (e_a, nu_a) = a;
        let (e_b, nu_b) = b.unwrap_or(a);
        for (e, nu) in [(e_a, nu_a), (e_b, nu_b)] {
            check_elastic(e, nu)?;
        }
        let mut p = Self::linear(0.0, 0.0);
        p.model = ContactModel::HERTZ_MINDLIN;
        p.contact_modulus = 1.0 / ((1.0 - nu_a * nu_a) / e_a + (1.0 - nu_b * nu_b) / e_b);
        p.contact_shear_modulus = 1.0
            / (2.0 * (2.0 - nu_a) * (1.0 + nu_a) / e_a + 2.0 * (2.0 - nu_b) * (1.0 + nu_b) / e_b);
        p.sliding_friction = sliding_friction;
        p.set_restitution(restitution)?;
        Ok(p)
    }

    /// Makes the normal and tangential parts the linear law with k (N/m), γ_n (N s/m) and the
    /// ratios [k_t/k, γ_t/γ_n, k_r/k, γ_r/γ_n]; the friction and the rolling, twisting and
    /// cohesion parts stay (a pair's own law, `PairSpec`).
    pub fn set_linear(&mut self, k: f64, g: f64, [kt, gt, kr, gr]: [f64; 4]) {
        self.model.normal = NormalLaw::Linear;
        self.model.tangential = TangentialLaw::Linear;
        self.normal_stiffness = k;
        self.normal_damping = g;
        self.tangential_stiffness = kt * k;
        self.tangential_damping = gt * g;
        self.rolling_stiffness = kr * k;
        self.rolling_damping = gr * g;
        self.contact_modulus = 0.0;
        self.contact_shear_modulus = 0.0;
        self.restitution = 1.0;
        self.hertz_damping = 0.0;
        self.rolling_stiffness_ratio = 0.0;
        self.rolling_damping_ratio = 0.0;
    }

    /// Makes the normal and tangential parts Hertz–Mindlin with the elastic constants and
    /// damping of `h` (from [`hertz_mindlin`](Self::hertz_mindlin)) and, for a rolling
    /// spring, the ratios κ_r = k_r/k_n(δ) and κ_γr; the friction and the rolling, twisting
    /// and cohesion parts stay (a pair's own law, `PairSpec`).
    pub fn set_hertz(&mut self, h: &Self, kr: f64, gr: f64) {
        self.model.normal = NormalLaw::Hertz;
        self.model.tangential = TangentialLaw::Mindlin;
        self.contact_modulus = h.contact_modulus;
        self.contact_shear_modulus = h.contact_shear_modulus;
        self.restitution = h.restitution;
        self.hertz_damping = h.hertz_damping;
        for x in [
            &mut self.normal_stiffness,
            &mut self.normal_damping,
            &mut self.tangential_stiffness,
            &mut self.tangential_damping,
            &mut self.rolling_stiffness,
            &mut self.rolling_damping,
        ] {
            *x = 0.0;
        }
        let spring = self.model.rolling == RollingLaw::Spring;
        self.rolling_stiffness_ratio = if spring { kr } else { 0.0 };
        self.rolling_damping_ratio = if spring { gr } else { 0.0 };
    }

    /// Sets the restitution e of the Hertz damping and its coefficient c.
    pub fn set_restitution(&mut self, restitution: f64) -> Result<()> {
        self.hertz_damping =
            hertz_damping_for(restitution, self.clip_normal_force).map_err(UnjamError::invalid)?;
        self.restitution = restitution;
        Ok(())
    }

    /// Whether the batched kernel has lanes for this pair's laws (else the scalar kernel
    /// evaluates it).
    #[inline]
    pub fn has_lanes(&self) -> bool {
        self.model.has_lanes()
    }

    /// The tangent stiffnesses of the normal, tangential, rolling and twisting modes at overlap
    /// `overlap` (m) of a contact of effective radius `r_eff` (m), N/m: k, k_t, k_r for the
    /// linear laws; dF/dδ = 2 E* √(R* δ) and 8 G* √(R* δ) for Hertz and Mindlin; the twist
    /// spring κ_k times the normal one.
    pub fn stiffness_at(&self, overlap: f64, r_eff: f64) -> [f64; 4] {
        self.stiffness_of_radius((r_eff * overlap.max(0.0)).sqrt(), r_eff)
    }

    /// [`stiffness_at`](Self::stiffness_at) for a contact of radius `a` (m) rather than an
    /// overlap: Hertz's a = √(R* δ), or a JKR contact's own radius, which stays finite in the
    /// neck (δ < 0), where k_n = 2 E* a and k_t = 8 G* a (Johnson, *Contact Mechanics*,
    /// 1985, §5.5 and §7.2), and the rolling and twisting springs follow k_n.
    pub fn stiffness_of_radius(&self, a: f64, r_eff: f64) -> [f64; 4] {
        let root = a;
        let normal = match self.model.normal {
            NormalLaw::Linear => self.normal_stiffness,
            NormalLaw::Hertz => 2.0 * self.contact_modulus * root,
        };
        let tangential = match self.model.tangential {
            TangentialLaw::Linear => self.tangential_stiffness,
            TangentialLaw::Mindlin => 8.0 * self.contact_shear_modulus * root,
        };
        let rolling = match self.model.rolling {
            RollingLaw::Spring => match self.model.normal {
                NormalLaw::Linear => self.rolling_stiffness,
                NormalLaw::Hertz => self.rolling_stiffness_ratio * normal,
            },
            RollingLaw::None => 0.0,
            // The spring 2.25 μ_r² k_n acts on the arm R*; the stability check applies the
            // run's rolling arm, so it is rescaled to that arm.
            RollingLaw::Epsd2 => {
                let arm = self.rolling_arm.arm(r_eff);
                let k = 2.25 * self.rolling_friction.powi(2) * self.secant_of_radius(root);
                if arm > 0.0 {
                    k * (r_eff / arm).powi(2)
                } else {
                    k
                }
            }
        };
        let twisting = match self.model.twisting {
            TwistingLaw::None => 0.0,
            TwistingLaw::Sds => self.twisting_stiffness_ratio * normal,
        };
        let [own_rolling, own_twisting] =
            self.own_angular(r_eff, |part, values| part.stiffness(values, normal, r_eff));
        [
            normal,
            tangential,
            rolling + own_rolling,
            twisting + own_twisting,
        ]
    }

    /// The normal law's secant stiffness f_el/δ at overlap `overlap` (m) of a contact of
    /// effective radius `r_eff` (m), N/m: k for the linear law, 4/3 E* √(R* δ) for Hertz (the
    /// k_n of LIGGGHTS's `epsd2`).
    #[inline]
    pub fn secant_stiffness(&self, overlap: f64, r_eff: f64) -> f64 {
        self.secant_of_radius((r_eff * overlap.max(0.0)).sqrt())
    }

    /// The secant stiffness for a contact of radius `a` (m): 4/3 E* a for Hertz (and JKR).
    #[inline]
    pub fn secant_of_radius(&self, a: f64) -> f64 {
        match self.model.normal {
            NormalLaw::Linear => self.normal_stiffness,
            NormalLaw::Hertz => 4.0 / 3.0 * self.contact_modulus * a,
        }
    }

    /// The dashpots of the four modes at that overlap for effective mass `m_eff` (kg),
    /// N s/m: γ_n, γ_t, γ_r for the linear laws; c √(m* k) for Hertz and Mindlin; the twist
    /// dashpot κ_γ times the normal one.
    pub fn damping_at(&self, overlap: f64, r_eff: f64, m_eff: f64) -> [f64; 4] {
        self.damping_of_radius((r_eff * overlap.max(0.0)).sqrt(), r_eff, m_eff)
    }

    /// [`damping_at`](Self::damping_at) for a contact of radius `a` (m) (see
    /// [`stiffness_of_radius`](Self::stiffness_of_radius)).
    pub fn damping_of_radius(&self, a: f64, r_eff: f64, m_eff: f64) -> [f64; 4] {
        let [kn, kt, _, _] = self.stiffness_of_radius(a, r_eff);
        let normal = match self.model.normal {
            NormalLaw::Linear => self.normal_damping,
            NormalLaw::Hertz => self.hertz_damping * (m_eff * kn).sqrt(),
        };
        let tangential = match self.model.tangential {
            TangentialLaw::Linear => self.tangential_damping,
            TangentialLaw::Mindlin => self.hertz_damping * (m_eff * kt).sqrt(),
        };
        let rolling = match self.model.rolling {
            RollingLaw::Spring => match self.model.normal {
                NormalLaw::Linear => self.rolling_damping,
                NormalLaw::Hertz => self.rolling_damping_ratio * normal,
            },
            RollingLaw::None | RollingLaw::Epsd2 => 0.0,
        };
        let twisting = match self.model.twisting {
            TwistingLaw::None => 0.0,
            TwistingLaw::Sds => self.twisting_damping_ratio * normal,
        };
        let [own_rolling, own_twisting] = self.own_angular(r_eff, |part, values| {
            part.damping(values, kn, normal, r_eff)
        });
        [
            normal,
            tangential,
            rolling + own_rolling,
            twisting + own_twisting,
        ]
    }

    /// MercuryDPM's rule for a collision of duration `collision_time` (s) and restitution
    /// `restitution` between two particles of mass `mass` (kg), m_eff = m/2:
    /// k = m_eff (π² + ln² e) / t_c², γ_n = −2 m_eff ln e / t_c (protocol §1:
    /// k = ½ m (π² + ln² e)/t_c², γ = −m ln e / t_c).
    pub fn from_collision_time(collision_time: f64, restitution: f64, mass: f64) -> Result<Self> {
        if !(collision_time.is_finite() && collision_time > 0.0) {
            return Err(UnjamError::invalid(format!(
                "collision time t_col = {collision_time} s must be positive"
            )));
        }
        if !(restitution > 0.0 && restitution <= 1.0) {
            return Err(UnjamError::invalid(format!(
                "restitution e = {restitution} must lie in (0, 1]"
            )));
        }
        if !(mass.is_finite() && mass > 0.0) {
            return Err(UnjamError::invalid(format!(
                "mass m = {mass} kg must be positive"
            )));
        }
        let m_eff = 0.5 * mass;
        let ln_e = restitution.ln();
        let k = m_eff * (std::f64::consts::PI.powi(2) + ln_e * ln_e) / collision_time.powi(2);
        let gamma = -2.0 * m_eff * ln_e / collision_time;
        Ok(Self::linear(k, gamma))
    }

    /// The constants of a collision of duration `collision_time` (s) and restitution
    /// `restitution` with effective (reduced) mass `effective_mass` (kg):
    /// k = m_eff (π² + ln² e) / t_c², γ_n = −2 m_eff ln e / t_c. For two species of masses
    /// m_a and m_b, m_eff = m_a m_b / (m_a + m_b) (MercuryDPM's
    /// `setCollisionTimeAndRestitutionCoefficient(tc, e, m_a, m_b)`); against a wall m_eff = m.
    pub fn from_collision(
        collision_time: f64,
        restitution: f64,
        effective_mass: f64,
    ) -> Result<Self> {
        Self::from_collision_time(collision_time, restitution, 2.0 * effective_mass)
    }

    /// Takes `other`'s normal and tangential laws with their constants (and the rolling
    /// spring's constants, which follow the normal law), keeping this one's rolling,
    /// twisting and cohesion parts. For mixing two materials of unlike normal laws: one side
    /// takes the other's, so that [`mix`](Self::mix) can combine the remaining parts, and the
    /// pair's own normal law then replaces what was taken.
    pub fn take_normal_and_tangential_of(&mut self, other: &Self) {
        self.model.normal = other.model.normal;
        self.model.tangential = other.model.tangential;
        self.normal_stiffness = other.normal_stiffness;
        self.normal_damping = other.normal_damping;
        self.tangential_stiffness = other.tangential_stiffness;
        self.tangential_damping = other.tangential_damping;
        self.rolling_stiffness = other.rolling_stiffness;
        self.rolling_damping = other.rolling_damping;
        self.rolling_stiffness_ratio = other.rolling_stiffness_ratio;
        self.rolling_damping_ratio = other.rolling_damping_ratio;
        self.contact_modulus = other.contact_modulus;
        self.contact_shear_modulus = other.contact_shear_modulus;
        self.restitution = other.restitution;
        self.hertz_damping = other.hertz_damping;
    }

    /// The default constants of a contact between two materials: the harmonic mean
    /// 2 a b / (a + b) of each constant (0 where either is 0), MercuryDPM's rule for a mixed
    /// species (`BaseSpecies::average`). For Hertz and Mindlin the same mean of the two
    /// materials' self-contact E* and G* is exact: 1/E*_ab = (1 − ν_a²)/E_a + (1 − ν_b²)/E_b
    /// = 1/(2 E*_aa) + 1/(2 E*_bb), and likewise for G*. The restitution of the Hertz damping
    /// is the harmonic mean of the two, and its coefficient is found again for it. Both must
    /// use the same laws ([`ContactModel`]), the same rolling arm and the same normal-force
    /// clip; otherwise the pair has no mixed model and the parts that differ must be given
    /// (`PairSpec`).
    pub fn mix(a: &Self, b: &Self) -> Result<Self> {
        if a.model != b.model {
            return Err(UnjamError::invalid(format!(
                "their laws ({} and {}) differ, and unlike laws have no mixed model: give the \
                 pair the parts that differ with r.pair (`normal`, `rolling`, `twisting`, \
                 `cohesion`), or the two materials the same laws",
                a.model.describe(),
                b.model.describe()
            )));
        }
        let h = |x: f64, y: f64| {
            if x == 0.0 || y == 0.0 {
                0.0
            } else if x == y {
                x
            } else {
                2.0 / (1.0 / x + 1.0 / y)
            }
        };
        let mut p = Self {
            normal_stiffness: h(a.normal_stiffness, b.normal_stiffness),
            normal_damping: h(a.normal_damping, b.normal_damping),
            tangential_stiffness: h(a.tangential_stiffness, b.tangential_stiffness),
            tangential_damping: h(a.tangential_damping, b.tangential_damping),
            sliding_friction: h(a.sliding_friction, b.sliding_friction),
            rolling_stiffness: h(a.rolling_stiffness, b.rolling_stiffness),
            rolling_damping: h(a.rolling_damping, b.rolling_damping),
            rolling_friction: h(a.rolling_friction, b.rolling_friction),
            rolling_arm: a.rolling_arm,
            clip_normal_force: a.clip_normal_force,
            model: a.model,
            contact_modulus: h(a.contact_modulus, b.contact_modulus),
            contact_shear_modulus: h(a.contact_shear_modulus, b.contact_shear_modulus),
            restitution: h(a.restitution, b.restitution),
            hertz_damping: a.hertz_damping,
            cohesion_energy_density: h(a.cohesion_energy_density, b.cohesion_energy_density),
            twisting_stiffness_ratio: h(a.twisting_stiffness_ratio, b.twisting_stiffness_ratio),
            twisting_damping_ratio: h(a.twisting_damping_ratio, b.twisting_damping_ratio),
            twisting_friction: h(a.twisting_friction, b.twisting_friction),
            rolling_stiffness_ratio: h(a.rolling_stiffness_ratio, b.rolling_stiffness_ratio),
            rolling_damping_ratio: h(a.rolling_damping_ratio, b.rolling_damping_ratio),
            surface_energy: h(a.surface_energy, b.surface_energy),
            adhesion_force: h(a.adhesion_force, b.adhesion_force),
            adhesion_stiffness: h(a.adhesion_stiffness, b.adhesion_stiffness),
            own_values: match a.model.own.map(|id| id.law()) {
                None => [0.0; MAX_PARAMETERS],
                Some(Ok(part)) => part.mix(&a.own_values, &b.own_values),
                Some(Err(e)) => return Err(UnjamError::invalid(e)),
            },
        };
        if a.model.normal == NormalLaw::Hertz && a.restitution != b.restitution {
            p.set_restitution(p.restitution)?;
        }
        Ok(p)
    }

    /// The MercuryDPM driver convention for equal normal and tangential restitution
    /// (protocol §1): k_t = 2/7 k, γ_t = 2/7 γ_n, k_r = 2/5 k, γ_r = 2/5 γ_n, with friction
    /// coefficients μ_p and μ_r.
    pub fn with_mercury_ratios(mut self, sliding_friction: f64, rolling_friction: f64) -> Self {
        self.tangential_stiffness = 2.0 / 7.0 * self.normal_stiffness;
        self.tangential_damping = 2.0 / 7.0 * self.normal_damping;
        self.rolling_stiffness = 0.4 * self.normal_stiffness;
        self.rolling_damping = 0.4 * self.normal_damping;
        self.sliding_friction = sliding_friction;
        self.rolling_friction = rolling_friction;
        self
    }

    /// Duration and restitution of a head-on collision of effective mass `effective_mass`
    /// (kg) and effective radius `effective_radius` (m) at impact speed `speed` (m/s). The
    /// linear law's do not depend on the radius and the speed ([`collision`](Self::collision));
    /// Hertz's e does not either, its t_col = T(c) δ₀/v with δ₀ = (m* v²/K)^{2/5},
    /// K = 4/3 E* √R* ([`hertz_collision`](crate::world::contact_model::hertz_collision)).
    pub fn collision_at(
        &self,
        effective_mass: f64,
        effective_radius: f64,
        speed: f64,
    ) -> Option<CollisionReport> {
        match self.model.normal {
            NormalLaw::Linear => self.collision(effective_mass),
            NormalLaw::Hertz => {
                let (e, t) = crate::world::contact_model::hertz_collision(
                    self.hertz_damping,
                    self.clip_normal_force,
                )?;
                let k = 4.0 / 3.0 * self.contact_modulus * effective_radius.sqrt();
                let d0 = (effective_mass * speed * speed / k).powf(0.4);
                Some(CollisionReport {
                    effective_mass,
                    collision_time: t * d0 / speed,
                    restitution: e,
                })
            }
        }
    }

    /// Duration and restitution of a head-on collision with effective mass `effective_mass`
    /// (m/2 for two equal particles, m against a wall) under the linear law; `None` if
    /// overdamped.
    pub fn collision(&self, effective_mass: f64) -> Option<CollisionReport> {
        let w0_sq = self.normal_stiffness / effective_mass;
        let eta = self.normal_damping / (2.0 * effective_mass);
        let w_sq = w0_sq - eta * eta;
        if w_sq <= 0.0 {
            return None;
        }
        let t = std::f64::consts::PI / w_sq.sqrt();
        Some(CollisionReport {
            effective_mass,
            collision_time: t,
            restitution: (-eta * t).exp(),
        })
    }
}

/// Refuses a Young's modulus E (Pa) or a Poisson ratio ν out of range: E finite and > 0,
/// −1 < ν < 0.5 (the range of an isotropic elastic solid).
pub fn check_elastic(young_modulus: f64, poisson_ratio: f64) -> Result<()> {
    if !(young_modulus.is_finite() && young_modulus > 0.0) {
        return Err(UnjamError::invalid(format!(
            "young_modulus E = {young_modulus} Pa must be finite and > 0"
        )));
    }
    if !(poisson_ratio > -1.0 && poisson_ratio < 0.5) {
        return Err(UnjamError::invalid(format!(
            "poisson_ratio ν = {poisson_ratio} must lie in (−1, 0.5)"
        )));
    }
    Ok(())
}

mod own;
mod stability;
mod validate;

#[cfg(test)]
mod tests;
