//! The paper's reported values (protocol §5; Salinas et al., Table 1 and the fits of Figs. 3d
//! and 5c), for the side-by-side columns of the report. Reads nothing.

/// μ_p of the paper's sweep.
pub const FRICTIONS: [f64; 8] = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

/// Table 1: t_c per μ_p of [`FRICTIONS`].
pub const T_C: [f64; 8] = [121.8, 136.8, 139.7, 144.4, 142.0, 151.4, 152.5, 150.5];

/// φ_c(μ_p) = (p1 μ_p + p2)/(μ_p + q1) (Fig. 3d; R² = 0.9897).
pub const PHI_C_FIT: [f64; 3] = [0.5248, 0.0329, 0.0404];
/// R² of the paper's φ_c fit.
pub const PHI_C_R2: f64 = 0.9897;

/// ζ_c(μ_p) = p0/(μ_p + q0) (Fig. 5c; R² = 0.9995).
pub const ZETA_C_FIT: [f64; 2] = [0.4747, 0.4417];
/// R² of the paper's ζ_c fit.
pub const ZETA_C_R2: f64 = 0.9995;

/// α per unit t* (Fig. 3c; independent of μ_p).
pub const ALPHA: f64 = 9.5e-4;
/// H0 ≈ 45 d.
pub const H0: f64 = 45.0;
/// The universal plateau of G^F.
pub const GINI_F_C: f64 = 0.284;
/// c ≈ 1 at the start of extraction.
pub const C_START: f64 = 1.0;
/// c = 0.8 ± 0.1 after t_c.
pub const C_PLATEAU: f64 = 0.8;
/// The late z_cm slope ≈ −0.011 d per unit t*.
pub const ZCM_LATE_SLOPE: f64 = -0.011;

/// The paper's t_c at `mu` (None off its sweep).
pub fn t_c(mu: f64) -> Option<f64> {
    FRICTIONS
        .iter()
        .position(|m| (m - mu).abs() < 1e-6)
        .map(|k| T_C[k])
}

/// The paper's φ_c fit at `mu`.
pub fn phi_c(mu: f64) -> f64 {
    (PHI_C_FIT[0] * mu + PHI_C_FIT[1]) / (mu + PHI_C_FIT[2])
}

/// The paper's ζ_c fit at `mu`.
pub fn zeta_c(mu: f64) -> f64 {
    ZETA_C_FIT[0] / (mu + ZETA_C_FIT[1])
}

/// φ0 implied by the paper's fit at `mu` (protocol §5): φ_c/(1 − α t_c).
pub fn phi0(mu: f64) -> Option<f64> {
    t_c(mu).map(|t| phi_c(mu) / (1.0 - ALPHA * t))
}

/// Song, Wang & Makse (2008): the random-loose-packing line φ = Z/(Z + 2√3), as Z(φ).
pub fn song_z(phi: f64) -> f64 {
    2.0 * 3f64.sqrt() * phi / (1.0 - phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_values_follow_from_the_fits() {
        // protocol §5: φ_c 0.573 at μ_p = 0.2 and 0.537 at 0.9; ζ_c 0.740 and 0.354; φ0 0.648,
        // 0.633, 0.626 at 0.2, 0.5, 0.9 (to the three digits docs/protocol.md gives).
        assert!((phi_c(0.2) - 0.573).abs() < 1e-3 && (phi_c(0.9) - 0.537).abs() < 1e-3);
        assert!((zeta_c(0.2) - 0.740).abs() < 1e-3 && (zeta_c(0.9) - 0.354).abs() < 1e-3);
        for (mu, want) in [(0.2, 0.648), (0.5, 0.633), (0.9, 0.626)] {
            assert!((phi0(mu).unwrap() - want).abs() < 1.5e-3, "{mu}");
        }
        assert_eq!(t_c(0.35), None);
        // Song's line passes through (φ, Z) = (0.5, 2√3).
        assert!((song_z(0.5) - 2.0 * 3f64.sqrt()).abs() < 1e-12);
    }
}
