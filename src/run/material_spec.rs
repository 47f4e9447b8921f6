//! How a material and a pair of materials are given in a plan: plain data (in the plan and
//! the manifest), and the constants each stands for. The run's material table is built from
//! them by [`RunSpec::materials`](crate::run::plan::RunSpec::materials)
//! (`run/materials.rs`).

use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::world::contact_part::{MAX_PARAMETERS, PartId, PartKind, PartValues};
use crate::world::{
    CohesionLaw, ContactModel, ContactParams, NormalLaw, RollingArm, RollingLaw, TangentialLaw,
    TwistingLaw,
};

/// How the normal spring–dashpot is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum NormalSpec {
    /// k (N/m) and γ_n (N s/m) directly.
    Constants {
        /// k, N/m.
        stiffness: f64,
        /// γ_n, N s/m.
        damping: f64,
    },
    /// Collision time t_col (s) and restitution e of two particles of the run (MercuryDPM's
    /// rule, m_eff = m/2, with m the mass of the run's first spheres).
    Collision {
        /// t_col, s.
        collision_time: f64,
        /// e.
        restitution: f64,
    },
    /// Hertz's law from the material's elastic constants, with the damping that gives the
    /// restitution e at every impact speed ([`hertz`](crate::physics::contact::hertz)).
    Hertz {
        /// E, Pa.
        young_modulus: f64,
        /// ν.
        poisson_ratio: f64,
        /// e.
        restitution: f64,
    },
}

impl NormalSpec {
    /// The law this spec gives.
    pub fn law(&self) -> NormalLaw {
        match self {
            NormalSpec::Hertz { .. } => NormalLaw::Hertz,
            _ => NormalLaw::Linear,
        }
    }
}

/// A cohesion law with its constants (each 0 where the law does not take it).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CohesionSpec {
    /// The law.
    pub law: CohesionLaw,
    /// k_c of `sjkr`, J/m³.
    pub energy_density: f64,
    /// w of `jkr`, J/m².
    pub surface_energy: f64,
    /// f_a of `linear_adhesive`, N.
    pub adhesion_force: f64,
    /// k_a of `linear_adhesive`, N/m.
    pub adhesion_stiffness: f64,
}

impl CohesionSpec {
    /// Sets the law and its constants in `p`.
    pub fn apply(&self, p: &mut ContactParams) {
        p.model.cohesion = self.law;
        p.cohesion_energy_density = self.energy_density;
        p.surface_energy = self.surface_energy;
        p.adhesion_force = self.adhesion_force;
        p.adhesion_stiffness = self.adhesion_stiffness;
    }
}

/// The particle (and wall) material of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaterialSpec {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// The normal law.
    pub normal: NormalSpec,
    /// k_t / k (MercuryDPM driver convention: 2/7).
    pub tangential_stiffness_ratio: f64,
    /// γ_t / γ_n (2/7).
    pub tangential_damping_ratio: f64,
    /// k_r / k (2/5).
    pub rolling_stiffness_ratio: f64,
    /// γ_r / γ_n (2/5).
    pub rolling_damping_ratio: f64,
    /// Sliding friction μ_p.
    pub friction: f64,
    /// Rolling friction μ_r.
    pub rolling_friction: f64,
    /// Lever arm of the rolling spring.
    pub rolling_arm: RollingArm,
    /// Clip attractive normal forces to zero.
    pub clip_normal_force: bool,
    /// Sliding friction of the walls, if they differ from the spheres (then the walls are a
    /// material of their own, and `set_contact` leaves it alone); `None`: the spheres' μ_p.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_friction: Option<f64>,
    /// Rolling friction of the walls, likewise; `None`: the spheres' μ_r.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_rolling_friction: Option<f64>,
    /// The tangential law (`linear` with the linear normal law, `mindlin` with Hertz).
    #[serde(default)]
    pub tangential: TangentialLaw,
    /// The rolling law.
    #[serde(default)]
    pub rolling: RollingLaw,
    /// The cohesion law.
    #[serde(default)]
    pub cohesion: CohesionLaw,
    /// k_c of `sjkr` cohesion, J/m³.
    #[serde(default)]
    pub cohesion_energy_density: f64,
    /// w of `jkr` cohesion, J/m².
    #[serde(default)]
    pub surface_energy: f64,
    /// f_a of `linear_adhesive` cohesion, N.
    #[serde(default)]
    pub adhesion_force: f64,
    /// k_a of `linear_adhesive` cohesion, N/m.
    #[serde(default)]
    pub adhesion_stiffness: f64,
    /// The twisting law.
    #[serde(default)]
    pub twisting: TwistingLaw,
    /// κ_k = k_o / k_n(δ) of the twist spring (2/5).
    #[serde(default)]
    pub twisting_stiffness_ratio: f64,
    /// κ_γ = γ_o / γ_n(δ) of the twist dashpot (2/5).
    #[serde(default)]
    pub twisting_damping_ratio: f64,
    /// Twisting friction μ_o: the twisting torque is at most μ_o R* |f_n|.
    #[serde(default)]
    pub twisting_friction: f64,
    /// A part of one's own, in place of the built-in law of its kind (then `None`), with its
    /// parameters ([`contact_part`](crate::world::contact_part)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own: Option<PartId>,
    /// The parameters of `own`, in its order.
    #[serde(default)]
    pub own_values: PartValues,
}

impl MaterialSpec {
    /// A material of density `density` (kg/m³) with the normal law `normal`, sliding and
    /// rolling friction μ_p and μ_r, and the defaults of the script's `material`: MercuryDPM's
    /// ratios k_t/k = γ_t/γ_n = 2/7 and k_r/k = γ_r/γ_n = 2/5, its rolling arm, no clipping,
    /// the walls of the same friction.
    pub fn new(density: f64, normal: NormalSpec, friction: f64, rolling_friction: f64) -> Self {
        Self {
            density,
            normal,
            tangential_stiffness_ratio: 2.0 / 7.0,
            tangential_damping_ratio: 2.0 / 7.0,
            rolling_stiffness_ratio: 0.4,
            rolling_damping_ratio: 0.4,
            friction,
            rolling_friction,
            rolling_arm: RollingArm::MercuryDpm,
            clip_normal_force: false,
            wall_friction: None,
            wall_rolling_friction: None,
            tangential: match normal.law() {
                NormalLaw::Linear => TangentialLaw::Linear,
                NormalLaw::Hertz => TangentialLaw::Mindlin,
            },
            rolling: match normal.law() {
                NormalLaw::Linear => RollingLaw::Spring,
                NormalLaw::Hertz => RollingLaw::None,
            },
            cohesion: CohesionLaw::None,
            cohesion_energy_density: 0.0,
            surface_energy: 0.0,
            adhesion_force: 0.0,
            adhesion_stiffness: 0.0,
            twisting: TwistingLaw::None,
            twisting_stiffness_ratio: 0.4,
            twisting_damping_ratio: 0.4,
            twisting_friction: 0.0,
            own: None,
            own_values: [0.0; MAX_PARAMETERS],
        }
    }

    /// The laws of this material's contacts.
    pub fn model(&self) -> ContactModel {
        ContactModel {
            normal: self.normal.law(),
            tangential: self.tangential,
            rolling: self.rolling,
            cohesion: self.cohesion,
            twisting: self.twisting,
            own: self.own,
        }
    }

    /// Refuses a combination of laws whose constants this material cannot give: the linear
    /// tangential spring and the rolling spring take their stiffness from k, which Hertz's
    /// law does not have, and Mindlin's takes G* from E and ν, which the linear law does not.
    pub fn check_model(&self) -> Result<()> {
        let model = self.model();
        let refuse = |what: &str| {
            Err(UnjamError::invalid(format!(
                "the laws {}: {what}",
                model.describe()
            )))
        };
        match (model.normal, model.tangential) {
            (NormalLaw::Hertz, TangentialLaw::Linear) => {
                return refuse(
                    "`tangential: \"linear\"` takes k_t as a ratio of a constant k, which the \
                     Hertz normal law does not have: use `tangential: \"mindlin\"`",
                );
            }
            (NormalLaw::Linear, TangentialLaw::Mindlin) => {
                return refuse(
                    "`tangential: \"mindlin\"` takes G* from `young_modulus` and \
                     `poisson_ratio`: use it with `normal: \"hertz\"`",
                );
            }
            _ => {}
        }
        if let Some(id) = model.own {
            let part = id.law().map_err(UnjamError::invalid)?;
            let built_in = match part.kind() {
                PartKind::Rolling => model.rolling != RollingLaw::None,
                PartKind::Twisting => model.twisting != TwistingLaw::None,
                PartKind::Cohesion => model.cohesion != CohesionLaw::None,
            };
            if built_in {
                return refuse(&format!(
                    "the part \"{name}\" is a {kind} law, and the built-in {kind} law is not \
                     \"none\"",
                    name = id.name(),
                    kind = part.kind().option()
                ));
            }
            // (Its values are checked with the other constants, by `ContactParams::validate`.)
        }
        if model.cohesion == CohesionLaw::Jkr && model.normal != NormalLaw::Hertz {
            return refuse(
                "`cohesion: \"jkr\"` replaces Hertz's elastic force and takes its E*: use it \
                 with `normal: \"hertz\"`",
            );
        }
        Ok(())
    }

    /// The contact constants for spheres of mass `mass` (kg; used by the collision form).
    pub fn contact(&self, mass: f64) -> Result<ContactParams> {
        self.check_model()?;
        let (k, g) = match self.normal {
            NormalSpec::Constants { stiffness, damping } => (stiffness, damping),
            NormalSpec::Collision {
                collision_time,
                restitution,
            } => {
                let p = ContactParams::from_collision_time(collision_time, restitution, mass)?;
                (p.normal_stiffness, p.normal_damping)
            }
            NormalSpec::Hertz {
                young_modulus,
                poisson_ratio,
                restitution,
            } => return self.hertz_contact(young_modulus, poisson_ratio, restitution),
        };
        let mut p = ContactParams::linear(k, g);
        p.tangential_stiffness = self.tangential_stiffness_ratio * k;
        p.tangential_damping = self.tangential_damping_ratio * g;
        if self.rolling == RollingLaw::Spring {
            p.rolling_stiffness = self.rolling_stiffness_ratio * k;
            p.rolling_damping = self.rolling_damping_ratio * g;
        }
        p.sliding_friction = self.friction;
        self.set_common(&mut p);
        p.validate()?;
        Ok(p)
    }

    /// The cohesion law and its constants.
    pub fn cohesion_spec(&self) -> CohesionSpec {
        CohesionSpec {
            law: self.cohesion,
            energy_density: self.cohesion_energy_density,
            surface_energy: self.surface_energy,
            adhesion_force: self.adhesion_force,
            adhesion_stiffness: self.adhesion_stiffness,
        }
    }

    /// The constants that every normal law shares: the laws, μ_r, the rolling arm, the
    /// clip, the cohesion and the twisting constants.
    fn set_common(&self, p: &mut ContactParams) {
        p.model = self.model();
        p.rolling_friction = self.rolling_friction;
        p.rolling_arm = self.rolling_arm;
        p.clip_normal_force = self.clip_normal_force;
        self.cohesion_spec().apply(p);
        p.own_values = self.own_values;
        if self.twisting != TwistingLaw::None {
            p.twisting_stiffness_ratio = self.twisting_stiffness_ratio;
            p.twisting_damping_ratio = self.twisting_damping_ratio;
            p.twisting_friction = self.twisting_friction;
        }
    }

    /// The self-contact of a Hertz material: E* = E/(2(1 − ν²)), G* = E/(4(2 − ν)(1 + ν)),
    /// the damping for e, this material's friction, laws, arm and clip.
    fn hertz_contact(&self, young: f64, poisson: f64, restitution: f64) -> Result<ContactParams> {
        let mut p = ContactParams::hertz_mindlin((young, poisson), None, 1.0, self.friction)?;
        self.set_common(&mut p);
        if self.rolling == RollingLaw::Spring {
            // The spring follows the Hertz stiffness: k_r = κ_r k_n(δ), γ_r = κ_γr γ_n(δ).
            p.rolling_stiffness_ratio = self.rolling_stiffness_ratio;
            p.rolling_damping_ratio = self.rolling_damping_ratio;
        }
        p.set_restitution(restitution)?;
        p.validate()?;
        Ok(p)
    }

    /// The sphere–wall constants when the walls have a friction of their own (the spheres'
    /// `contact` with `wall_friction` and `wall_rolling_friction` in place of μ_p and μ_r);
    /// `None` when the walls are the spheres' material.
    pub fn wall_contact(&self, mass: f64) -> Result<Option<ContactParams>> {
        if self.wall_friction.is_none() && self.wall_rolling_friction.is_none() {
            return Ok(None);
        }
        let mut p = self.contact(mass)?;
        if p.model.rolling == RollingLaw::None && self.wall_rolling_friction.is_some() {
            return Err(UnjamError::invalid(
                "`wall_rolling_friction` needs the rolling spring (`rolling: \"spring\"`)",
            ));
        }
        p.sliding_friction = self.wall_friction.unwrap_or(self.friction);
        p.rolling_friction = self.wall_rolling_friction.unwrap_or(self.rolling_friction);
        p.validate()?;
        Ok(Some(p))
    }
}

/// A material after the run's first: a species of spheres, or the material of some walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeciesSpec {
    /// Name (unique in the run).
    pub name: String,
    /// Density and contact constants with itself.
    pub material: MaterialSpec,
}

/// The contact constants of one pair of materials where they differ from the mixing rule
/// ([`ContactParams::mix`]); every `None` keeps the mixed value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairSpec {
    /// First material index.
    pub a: u16,
    /// Second material index.
    pub b: u16,
    /// The normal law; a collision form uses the pair's reduced mass
    /// m_a m_b / (m_a + m_b) of the two species' mean spheres (a material without spheres
    /// counts as a wall: infinitely heavy).
    pub normal: Option<NormalSpec>,
    /// k_t / k (None: that of the mixed constants).
    pub tangential_stiffness_ratio: Option<f64>,
    /// γ_t / γ_n.
    pub tangential_damping_ratio: Option<f64>,
    /// k_r / k.
    pub rolling_stiffness_ratio: Option<f64>,
    /// γ_r / γ_n.
    pub rolling_damping_ratio: Option<f64>,
    /// μ_p of the pair.
    pub friction: Option<f64>,
    /// μ_r of the pair.
    pub rolling_friction: Option<f64>,
    /// The pair's rolling law, in place of its materials' (a spring takes the pair's ratios;
    /// `epsd2` its μ_r).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling: Option<RollingLaw>,
    /// The pair's cohesion law and its constants, in place of its materials'.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion: Option<CohesionSpec>,
    /// The pair's twisting law, in place of its materials' (with its μ_o, for `sds`; the
    /// ratios κ_k = κ_γ = 2/5 unless the materials' twist gives them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub twisting: Option<(TwistingLaw, f64)>,
    /// The pair's part of one's own with its parameters, in place of its materials' law of
    /// that kind (a built-in law given for the kind of the materials' own part replaces it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own: Option<(PartId, PartValues)>,
}

impl PairSpec {
    /// `base` (the mixed constants) with this pair's changes; `m_eff` is the pair's reduced
    /// mass, kg.
    pub fn apply(&self, base: &ContactParams, m_eff: f64) -> Result<ContactParams> {
        let mut p = *base;
        let ratio = |x: f64, of: f64, default: f64| if of > 0.0 { x / of } else { default };
        let kt = self.tangential_stiffness_ratio.unwrap_or(ratio(
            base.tangential_stiffness,
            base.normal_stiffness,
            2.0 / 7.0,
        ));
        let gt = self.tangential_damping_ratio.unwrap_or(ratio(
            base.tangential_damping,
            base.normal_damping,
            2.0 / 7.0,
        ));
        let kr = self.rolling_stiffness_ratio.unwrap_or(ratio(
            base.rolling_stiffness,
            base.normal_stiffness,
            0.4,
        ));
        let gr = self.rolling_damping_ratio.unwrap_or(ratio(
            base.rolling_damping,
            base.normal_damping,
            0.4,
        ));
        let ratios_given = self.tangential_stiffness_ratio.is_some()
            || self.tangential_damping_ratio.is_some()
            || self.rolling_stiffness_ratio.is_some()
            || self.rolling_damping_ratio.is_some();
        if let Some(f) = self.friction {
            p.sliding_friction = f;
        }
        match self.normal {
            None if ratios_given && base.model.normal != NormalLaw::Linear => {
                return Err(UnjamError::invalid(format!(
                    "the pair's laws are {}: a pair can change only `friction` (and \
                     `rolling_friction` with the rolling spring) of these, or give its own \
                     `normal` law; the linear law's ratios do not apply",
                    base.model.describe()
                )));
            }
            None if ratios_given => {
                p.set_linear(base.normal_stiffness, base.normal_damping, [kt, gt, kr, gr])
            }
            None => {}
            Some(NormalSpec::Hertz {
                young_modulus,
                poisson_ratio,
                restitution,
            }) => {
                if self.tangential_stiffness_ratio.is_some()
                    || self.tangential_damping_ratio.is_some()
                {
                    return Err(UnjamError::invalid(
                        "a Hertz pair's tangential spring is Mindlin's (k_t = 8 G* a): it \
                         takes no `tangential_stiffness_ratio` or `tangential_damping_ratio`",
                    ));
                }
                // LAMMPS's `hertz/material` for a pair i ≠ j: the pair's E and ν, as if
                // both sides had them.
                let mut h = ContactParams::hertz_mindlin(
                    (young_modulus, poisson_ratio),
                    None,
                    restitution,
                    p.sliding_friction,
                )?;
                h.clip_normal_force = p.clip_normal_force;
                h.set_restitution(restitution)?;
                let or = |x: f64| if x > 0.0 { x } else { 0.4 };
                let (kr, gr) = match base.model.normal {
                    NormalLaw::Hertz => (
                        self.rolling_stiffness_ratio
                            .unwrap_or(or(base.rolling_stiffness_ratio)),
                        self.rolling_damping_ratio
                            .unwrap_or(or(base.rolling_damping_ratio)),
                    ),
                    NormalLaw::Linear => (kr, gr),
                };
                p.set_hertz(&h, kr, gr);
            }
            Some(NormalSpec::Constants { stiffness, damping }) => {
                p.set_linear(stiffness, damping, [kt, gt, kr, gr]);
            }
            Some(NormalSpec::Collision {
                collision_time,
                restitution,
            }) => {
                let c = ContactParams::from_collision(collision_time, restitution, m_eff)?;
                p.set_linear(c.normal_stiffness, c.normal_damping, [kt, gt, kr, gr]);
            }
        }
        let rolling = self.rolling.unwrap_or(base.model.rolling);
        if let Some(law) = self.rolling {
            p.model.rolling = law;
            let (spring, hertz) = (
                law == RollingLaw::Spring,
                p.model.normal == NormalLaw::Hertz,
            );
            p.rolling_stiffness = if spring && !hertz {
                kr * p.normal_stiffness
            } else {
                0.0
            };
            p.rolling_damping = if spring && !hertz {
                gr * p.normal_damping
            } else {
                0.0
            };
            // Under Hertz the pair's spring keeps its materials' ratios, or 2/5 (a Hertz pair
            // takes no ratios of its own: see above).
            let or = |x: f64| if x > 0.0 { x } else { 0.4 };
            let (kr, gr) = (
                or(base.rolling_stiffness_ratio),
                or(base.rolling_damping_ratio),
            );
            p.rolling_stiffness_ratio = if spring && hertz { kr } else { 0.0 };
            p.rolling_damping_ratio = if spring && hertz { gr } else { 0.0 };
            if law == RollingLaw::None {
                p.rolling_friction = 0.0;
            }
        }
        if let Some(f) = self.rolling_friction {
            if rolling == RollingLaw::None {
                return Err(UnjamError::invalid(format!(
                    "`rolling_friction` = {f}: the pair's laws ({}) have no rolling resistance",
                    p.model.describe()
                )));
            }
            p.rolling_friction = f;
        }
        if p.model.rolling == RollingLaw::Epsd2 && p.rolling_friction <= 0.0 {
            return Err(UnjamError::invalid(
                "`rolling: \"epsd2\"` needs `rolling_friction` (μ_r > 0): give the pair's",
            ));
        }
        if let Some(c) = self.cohesion {
            c.apply(&mut p);
        }
        if let Some((law, mu_o)) = self.twisting {
            p.model.twisting = law;
            p.twisting_friction = mu_o;
            if law == TwistingLaw::None {
                p.twisting_friction = 0.0;
            } else if p.twisting_stiffness_ratio == 0.0 {
                p.twisting_stiffness_ratio = 0.4;
                p.twisting_damping_ratio = 0.4;
            }
        }
        self.apply_own(&mut p);
        p.validate()?;
        Ok(p)
    }

    /// Whether this pair gives a built-in law of `kind`.
    pub fn gives(&self, kind: PartKind) -> bool {
        match kind {
            PartKind::Rolling => self.rolling.is_some(),
            PartKind::Twisting => self.twisting.is_some(),
            PartKind::Cohesion => self.cohesion.is_some(),
        }
    }

    /// The pair's part of one's own in `p` (the built-in law of its kind then `none`, with
    /// its constants), or the materials' own part dropped where the pair gives a built-in law
    /// of its kind.
    fn apply_own(&self, p: &mut ContactParams) {
        if let Some((id, values)) = self.own {
            p.model.own = Some(id);
            p.own_values = values;
            match id.kind() {
                Some(PartKind::Rolling) => {
                    p.model.rolling = RollingLaw::None;
                    p.rolling_stiffness = 0.0;
                    p.rolling_damping = 0.0;
                    p.rolling_stiffness_ratio = 0.0;
                    p.rolling_damping_ratio = 0.0;
                    p.rolling_friction = 0.0;
                }
                Some(PartKind::Twisting) => {
                    p.model.twisting = TwistingLaw::None;
                    p.twisting_friction = 0.0;
                }
                Some(PartKind::Cohesion) => CohesionSpec::default().apply(p),
                None => {}
            }
        } else if p.model.own_kind().is_some_and(|k| self.gives(k)) {
            p.model.own = None;
            p.own_values = [0.0; MAX_PARAMETERS];
        }
    }
}
