//! Claim: the density field conserves mass: at every window of the pour, while the spheres
//! fall and collide, ∫ ρ dV over a grid that holds their kernels is the spheres' total mass,
//! within 1e-5; and so is the solid fraction's integral their volume.
//!
//! Each sphere's kernel integrates to one, so the integral is exact up to the midpoint
//! rule's error on the grid (Lucy's kernel, w = R, cells of 0.07 w: measured ~2e-7).

use super::{AREA, column, total_mass};

#[test]
fn the_density_field_holds_the_mass_of_every_sphere() {
    let pour = &column().windows["pour"];
    assert_eq!(pour.len(), 10, "one window per sample of the 20 ms pour");
    let volume = total_mass() / 2500.0;
    for w in pour {
        let h = w.dz();
        let m = w.col("density").iter().sum::<f64>() * h * AREA;
        let v = w.col("volume_fraction").iter().sum::<f64>() * h * AREA;
        let t = w.rows[0]["time_s"];
        assert!(
            (m / total_mass() - 1.0).abs() < 1e-5,
            "t = {t}: {m} kg of {}",
            total_mass()
        );
        assert!(
            (v / volume - 1.0).abs() < 1e-5,
            "t = {t}: {v} m³ of {volume}"
        );
    }
}
