//! Units: SI inside, and the paper's reduced units for output (protocol §3).
//!
//! Reads nothing, writes nothing: pure conversions.

/// Standard gravity used by the paper, m/s².
pub const G: f64 = 9.81;

/// The paper's reduced units for a sphere diameter `d` (m), density `rho` (kg/m³) and gravity
/// `g` (m/s²).
///
/// - time: t* = t / √(d/g) (protocol §3; √(d/g) = 0.010096 s for d = 1 mm, so 4 s ≈ 396);
/// - force: f* = f / (ρ d³ g) (protocol §3; ρ d³ g = 2.4525e-5 N for the paper — not m g);
/// - length: z / d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedUnits {
    /// Particle diameter d, m.
    pub diameter: f64,
    /// Particle density ρ, kg/m³.
    pub density: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
}

impl ReducedUnits {
    /// The paper's values: d = 1 mm, ρ = 2500 kg/m³, g = 9.81 m/s².
    pub const PAPER: Self = Self {
        diameter: 1e-3,
        density: 2500.0,
        gravity: G,
    };

    /// The time unit √(d/g), s.
    pub fn time_unit(&self) -> f64 {
        (self.diameter / self.gravity).sqrt()
    }

    /// The force unit ρ d³ g, N.
    pub fn force_unit(&self) -> f64 {
        self.density * self.diameter.powi(3) * self.gravity
    }

    /// t* = t / √(d/g).
    pub fn time(&self, t: f64) -> f64 {
        t / self.time_unit()
    }

    /// f* = f / (ρ d³ g).
    pub fn force(&self, f: f64) -> f64 {
        f / self.force_unit()
    }

    /// A length in diameters.
    pub fn length(&self, l: f64) -> f64 {
        l / self.diameter
    }
}

/// A unit as it follows a number in a message: ` N` for `N`, nothing for a pure number.
pub fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A number for a message: at most 10 significant digits, so that float noise
/// (`0.060000000000000005`) reads as the value meant (`0.06`).
pub fn fmt_number(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.9e}").parse().unwrap_or(x);
    format!("{rounded}")
}

/// A vector for a message: `[x, y, z]` with [`fmt_number`] components (not `DVec3(..)`).
pub fn fmt_vec(v: glam::DVec3) -> String {
    format!(
        "[{}, {}, {}]",
        fmt_number(v.x),
        fmt_number(v.y),
        fmt_number(v.z)
    )
}

/// A duration in seconds for a message: [`fmt_number`] and the unit.
pub fn seconds(t: f64) -> String {
    format!("{} s", fmt_number(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_show_numbers_without_float_noise() {
        assert_eq!(fmt_number(0.060000000000000005), "0.06");
        assert_eq!(seconds(3.0 * 0.1), "0.3 s");
        assert_eq!(fmt_number(1e-5), "0.00001");
        assert_eq!(fmt_number(2032.23), "2032.23");
        assert_eq!(fmt_number(f64::NAN), "NaN");
        assert_eq!(
            fmt_vec(glam::DVec3::new(0.1 + 0.2, -1.0, 0.0)),
            "[0.3, -1, 0]"
        );
    }

    #[test]
    fn paper_units_match_spec_section_3() {
        let u = ReducedUnits::PAPER;
        // protocol §3 quotes √(d/g) = 0.010096 s and ρd³g = 2.4525e-5 N (5 significant digits).
        assert!((u.time_unit() - 0.010096).abs() < 5e-7);
        assert!((u.force_unit() - 2.4525e-5).abs() < 5e-9);
        // 4 s of extraction ≈ 396 time units.
        assert!((u.time(4.0) - 396.2).abs() < 0.1);
    }
}
