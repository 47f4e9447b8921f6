//! Claim: the contact stress integrated over a box holding every sphere equals the virial of
//! all contacts, which at rest is g Σ m_i z_i (the virial theorem with the floor at z = 0),
//! within 1 %; and the profile integrates to the box average.
//!
//! At static equilibrium Σ_i x_i ⊗ (F_i^contact + m_i g) = 0; with the branch vectors of the
//! contacts (the wall's to its contact point, at z ≈ 0 on the floor) that is
//! V σᶜ_zz = Σ_c f_z (x_i − x_j)_z = g Σ m_i z_i. The box average of the fields is by
//! construction the virial over its volume, so this checks the branch vectors and forces the
//! contact stage recorded against the masses and heights alone. Σ m z is taken from the
//! density profile (its first moment, exact for a convolution with a symmetric kernel).
//! Measured: 0.04 % (the residual motion). The profile's integral matches the box average
//! to the midpoint rule's error (~1e-6; bar 1e-4).

use super::{AREA, G, window};

#[test]
fn the_integrated_contact_stress_is_the_virial_of_the_contacts() {
    let profile = window("bulk");
    let box_avg = &window("box").rows[0];
    let volume = AREA * (40e-3 + 1e-3);
    let (rho, h) = (profile.col("density"), profile.dz());
    let moment: f64 = rho
        .iter()
        .zip(profile.col("z"))
        .map(|(r, z)| r * z)
        .sum::<f64>()
        * h
        * AREA;
    let virial = box_avg["contact_zz"] * volume;
    assert!(
        (virial / (G * moment) - 1.0).abs() < 0.01,
        "V σ_zz = {virial} against g Σ m z = {}",
        G * moment
    );
    for c in ["contact_xx", "contact_zz", "contact_xz"] {
        let integral = profile.col(c).iter().sum::<f64>() * h * AREA;
        let whole = box_avg[c] * volume;
        assert!(
            (integral - whole).abs() < 1e-4 * virial.abs(),
            "{c}: profile {integral} against box {whole}"
        );
    }
}
