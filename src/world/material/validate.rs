//! The checks of a [`ContactParams`]: every constant finite and in its range, and the
//! constants each chosen law needs. Reads the constants; writes nothing.

use super::ContactParams;
use crate::error::{Result, UnjamError};
use crate::world::contact_model::{CohesionLaw, NormalLaw, RollingLaw, TangentialLaw, TwistingLaw};
use crate::world::contact_part::check_values;

impl ContactParams {
    /// Checks every constant is finite and in its physical range (k > 0, everything else ≥ 0).
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("normal_stiffness k", self.normal_stiffness, "N/m"),
            ("normal_damping γ_n", self.normal_damping, "N s/m"),
            ("tangential_stiffness k_t", self.tangential_stiffness, "N/m"),
            ("tangential_damping γ_t", self.tangential_damping, "N s/m"),
            ("sliding_friction μ_p", self.sliding_friction, ""),
            ("rolling_stiffness k_r", self.rolling_stiffness, "N/m"),
            ("rolling_damping γ_r", self.rolling_damping, "N s/m"),
            ("rolling_friction μ_r", self.rolling_friction, ""),
        ];
        for (name, value, unit) in fields {
            if !value.is_finite() || value < 0.0 {
                return Err(UnjamError::invalid(format!(
                    "contact parameter {name} = {value} {unit} must be finite and ≥ 0"
                )));
            }
        }
        if self.model.normal == NormalLaw::Linear && self.normal_stiffness <= 0.0 {
            return Err(UnjamError::invalid(
                "contact parameter normal_stiffness k must be > 0 N/m",
            ));
        }
        if self.sliding_friction > 0.0
            && self.model.tangential == TangentialLaw::Linear
            && self.tangential_stiffness <= 0.0
        {
            return Err(UnjamError::invalid(format!(
                "sliding_friction μ_p = {} needs tangential_stiffness k_t > 0 (the history spring)",
                self.sliding_friction
            )));
        }
        self.validate_nonlinear()?;
        if let Some(id) = self.model.own {
            let part = id.law().map_err(UnjamError::invalid)?;
            check_values(part, &self.own_values[..part.parameters().len()])
                .map_err(UnjamError::invalid)?;
        }
        let rolling_spring = match self.model.normal {
            NormalLaw::Linear => self.rolling_stiffness,
            NormalLaw::Hertz => self.rolling_stiffness_ratio,
        };
        if self.rolling_friction > 0.0
            && self.model.rolling == RollingLaw::Spring
            && rolling_spring <= 0.0
        {
            return Err(UnjamError::invalid(format!(
                "rolling_friction μ_r = {} needs a rolling spring k_r > 0 (rolling_stiffness, or \
                 rolling_stiffness_ratio with Hertz)",
                self.rolling_friction
            )));
        }
        Ok(())
    }

    /// The checks of the Hertz and Mindlin constants: E* > 0 and e in its range for Hertz,
    /// G* > 0 for Mindlin, every one finite.
    fn validate_nonlinear(&self) -> Result<()> {
        let finite = [
            ("contact_modulus E*", self.contact_modulus, "Pa"),
            ("contact_shear_modulus G*", self.contact_shear_modulus, "Pa"),
            ("hertz_damping c", self.hertz_damping, ""),
            (
                "cohesion_energy_density k_c",
                self.cohesion_energy_density,
                "J/m³",
            ),
            (
                "twisting_stiffness_ratio κ_k",
                self.twisting_stiffness_ratio,
                "",
            ),
            (
                "twisting_damping_ratio κ_γ",
                self.twisting_damping_ratio,
                "",
            ),
            ("twisting_friction μ_o", self.twisting_friction, ""),
            (
                "rolling_stiffness_ratio κ_r",
                self.rolling_stiffness_ratio,
                "",
            ),
            ("rolling_damping_ratio κ_γr", self.rolling_damping_ratio, ""),
            ("surface_energy w", self.surface_energy, "J/m²"),
            ("adhesion_force f_a", self.adhesion_force, "N"),
            ("adhesion_stiffness k_a", self.adhesion_stiffness, "N/m"),
        ];
        for (name, value, unit) in finite {
            if !value.is_finite() || value < 0.0 {
                return Err(UnjamError::invalid(format!(
                    "contact parameter {name} = {value} {unit} must be finite and ≥ 0"
                )));
            }
        }
        if self.model.normal == NormalLaw::Hertz {
            if self.contact_modulus <= 0.0 {
                return Err(UnjamError::invalid(
                    "the Hertz normal law needs a contact modulus E* > 0 (young_modulus)",
                ));
            }
            if !(self.restitution > 0.0 && self.restitution <= 1.0) {
                return Err(UnjamError::invalid(format!(
                    "restitution e = {} must lie in (0, 1]",
                    self.restitution
                )));
            }
        }
        match self.model.cohesion {
            CohesionLaw::None => {}
            CohesionLaw::Sjkr if self.cohesion_energy_density <= 0.0 => {
                return Err(UnjamError::invalid(
                    "`cohesion: \"sjkr\"` needs a cohesion energy density k_c > 0 J/m³",
                ));
            }
            CohesionLaw::Jkr if self.model.normal != NormalLaw::Hertz => {
                return Err(UnjamError::invalid(
                    "`cohesion: \"jkr\"` replaces Hertz's elastic force, and needs its E*: use it \
                     with `normal: \"hertz\"`",
                ));
            }
            CohesionLaw::Jkr if self.surface_energy <= 0.0 => {
                return Err(UnjamError::invalid(
                    "`cohesion: \"jkr\"` needs a work of adhesion w > 0 J/m² (surface_energy)",
                ));
            }
            CohesionLaw::LinearAdhesive
                if self.adhesion_force <= 0.0 || self.adhesion_stiffness <= 0.0 =>
            {
                return Err(UnjamError::invalid(format!(
                    "`cohesion: \"linear_adhesive\"` needs adhesion_force f_a > 0 N and \
                     adhesion_stiffness k_a > 0 N/m (got {} N and {} N/m)",
                    self.adhesion_force, self.adhesion_stiffness
                )));
            }
            _ => {}
        }
        if self.model.cohesion != CohesionLaw::None && self.clip_normal_force {
            return Err(UnjamError::invalid(
                "cohesion attracts, and `clip_normal_force` forbids attraction: use one",
            ));
        }
        if self.model.twisting == TwistingLaw::Sds
            && self.twisting_friction > 0.0
            && self.twisting_stiffness_ratio <= 0.0
        {
            return Err(UnjamError::invalid(format!(
                "twisting_friction μ_o = {} needs a twist spring: twisting_stiffness_ratio \
                 κ_k > 0",
                self.twisting_friction
            )));
        }
        if self.model.tangential == TangentialLaw::Mindlin
            && self.sliding_friction > 0.0
            && self.contact_shear_modulus <= 0.0
        {
            return Err(UnjamError::invalid(
                "the Mindlin tangential law needs a shear modulus G* > 0 (young_modulus and \
                 poisson_ratio)",
            ));
        }
        Ok(())
    }
}
