//! The observables of a shearing box (Lees–Edwards): its rate, offset and extent, the stress
//! it measured at the step ([`box_stress`](crate::physics::lees_edwards::box_stress)), the
//! solid fraction of the box, and from them the macroscopic friction μ = τ / σ_gg and the
//! inertial number I = |γ̇| d / √(σ_gg / ρ_s) (GDR MiDi, *Eur. Phys. J. E* 14, 341, 2004).
//! Reads the periodic box and the radii; writes nothing. Its `series.csv` columns come only
//! in a run whose box shears.

use serde::{Deserialize, Serialize};

use crate::units::ReducedUnits;
use crate::world::{PeriodicBox, Radius};

/// One row's shear observables (SI).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ShearSample {
    /// γ̇, 1/s.
    pub rate: f64,
    /// The images' offset δ, m, in [0, L_f).
    pub offset: f64,
    /// The box's extent along the gradient axis L_g, m.
    pub extent: f64,
    /// σ_gg, Pa (compression positive).
    pub normal_stress: f64,
    /// τ = −σ_fg, Pa.
    pub shear_stress: f64,
    /// The spheres' volume over the box's, Σ (4/3) π R³ / V.
    pub solid_fraction: f64,
}

impl ShearSample {
    /// The sample of box `p` holding spheres of radii `r`; None unless it shears.
    pub fn of(p: Option<&PeriodicBox>, r: &[Radius]) -> Option<Self> {
        let p = p?;
        let s = p.shear?;
        let l = p.length();
        let volume: f64 = r
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.0.powi(3))
            .sum();
        Some(Self {
            rate: s.rate,
            offset: s.offset,
            extent: l[s.gradient],
            normal_stress: s.normal_stress,
            shear_stress: s.shear_stress,
            solid_fraction: volume / (l.x * l.y * l.z),
        })
    }

    /// μ = τ / σ_gg, signed with γ̇ (NaN while σ_gg ≤ 0).
    pub fn friction(&self) -> f64 {
        if self.normal_stress > 0.0 {
            self.shear_stress / self.normal_stress * self.rate.signum()
        } else {
            f64::NAN
        }
    }

    /// I = |γ̇| d / √(σ_gg / ρ_s), with d and ρ_s of the run's reduced units (NaN while
    /// σ_gg ≤ 0).
    pub fn inertial_number(&self, u: &ReducedUnits) -> f64 {
        if self.normal_stress > 0.0 {
            self.rate.abs() * u.diameter / (self.normal_stress / u.density).sqrt()
        } else {
            f64::NAN
        }
    }

    /// The named values (the columns without their unit suffix, and the criterion keys).
    pub fn values(&self, units: &ReducedUnits) -> [(&'static str, f64); 8] {
        [
            ("shear_rate", self.rate),
            ("shear_offset", self.offset),
            ("box_extent", self.extent),
            ("normal_stress", self.normal_stress),
            ("shear_stress", self.shear_stress),
            ("friction", self.friction()),
            ("inertial_number", self.inertial_number(units)),
            ("solid_fraction", self.solid_fraction),
        ]
    }
}

/// The `series.csv` columns of a shearing box, in [`ShearSample::values`] order.
pub const COLUMNS: [&str; 8] = [
    "shear_rate_1_s",
    "shear_offset_m",
    "box_extent_m",
    "normal_stress_Pa",
    "shear_stress_Pa",
    "friction_mu",
    "inertial_number",
    "solid_fraction_box",
];

/// The columns of a run (none unless its box shears).
pub fn columns(shears: bool) -> Vec<String> {
    if shears {
        COLUMNS.iter().map(|c| c.to_string()).collect()
    } else {
        Vec::new()
    }
}

/// The values of [`columns`] for a row's sample (NaN where a row has none: the initial
/// state's, before any stress was measured).
pub fn row(s: Option<&ShearSample>, shears: bool, units: &ReducedUnits) -> Vec<f64> {
    match (shears, s) {
        (false, _) => Vec::new(),
        (true, Some(s)) => s.values(units).iter().map(|v| v.1).collect(),
        (true, None) => vec![f64::NAN; COLUMNS.len()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn friction_and_inertial_number_from_the_box() {
        let p = PeriodicBox::new(DVec3::ZERO, DVec3::splat(0.01), [true; 3])
            .unwrap()
            .sheared(0, 2, 20.0)
            .unwrap();
        let mut p = p;
        if let Some(s) = p.shear.as_mut() {
            s.normal_stress = 100.0;
            s.shear_stress = 35.0;
        }
        let r = vec![Radius(0.5e-3); 1000];
        let s = ShearSample::of(Some(&p), &r).unwrap();
        assert!((s.friction() - 0.35).abs() < 1e-15);
        // I = 20 · 1e-3 / √(100 / 2500) = 0.1.
        assert!((s.inertial_number(&ReducedUnits::PAPER) - 0.1).abs() < 1e-12);
        // 1000 spheres of d = 1 mm in a 1 cm box: φ = 1000 π/6 · 1e-9 / 1e-6 = π/6.
        assert!((s.solid_fraction - std::f64::consts::PI / 6.0).abs() < 1e-12);
        assert!(ShearSample::of(None, &r).is_none());
    }
}
