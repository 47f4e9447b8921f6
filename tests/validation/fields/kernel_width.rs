//! Claim: the kernel's width changes the fields as coarse-graining theory says: a field is
//! the particle distribution convolved with the kernel, so (i) the density profile's mean
//! height does not depend on w and its variance grows by exactly Δ(w²) (both kernels are
//! normalised to per-axis variance w²), and (ii) where the field is linear in z (σ_zz in the
//! bulk of a column at rest) a wider kernel leaves it unchanged, while across the floor's
//! layer it smears it.
//!
//! (i) holds to the midpoint rule's error on the grid (~1e-6 of w²; bar 1e-3 of Δ(w²)).
//! (ii): a symmetric kernel leaves a linear function unchanged; σ_zz is linear up to the
//! layering of the packing, which both widths (R and 2R) already average, so they agree to
//! 0.1 % in the bulk (measured 0.02 %); within a diameter of the floor the wide kernel must
//! fall below the narrow one, which has already risen to the weight there.

use super::window;

fn moments(name: &str) -> (f64, f64) {
    let w = window(name);
    let (rho, z) = (w.col("density"), w.col("z"));
    let m0: f64 = rho.iter().sum();
    let m1: f64 = rho.iter().zip(&z).map(|(r, z)| r * z).sum::<f64>() / m0;
    let m2: f64 = rho.iter().zip(&z).map(|(r, z)| r * z * z).sum::<f64>() / m0;
    (m1, m2 - m1 * m1)
}

#[test]
fn a_wider_kernel_smears_the_fields_by_its_variance() {
    let (r, d) = (0.5e-3, 1e-3);
    let (mean_n, var_n) = moments("bulk");
    let (mean_w, var_w) = moments("wide");
    let dw2 = d * d - r * r;
    assert!(
        (mean_w - mean_n).abs() < 1e-6 * r,
        "mean height {mean_n} → {mean_w}"
    );
    assert!(
        ((var_w - var_n) / dw2 - 1.0).abs() < 1e-3,
        "variance grew by {} for Δw² = {dw2}",
        var_w - var_n
    );
    let (narrow, wide) = (window("bulk"), window("wide"));
    let (sn, sw) = (narrow.szz(), wide.szz());
    for z in [5e-3, 10e-3, 15e-3, 20e-3] {
        let i = narrow.at(z);
        assert!(
            (sw[i] / sn[i] - 1.0).abs() < 1e-3,
            "z = {z}: {} against {}",
            sw[i],
            sn[i]
        );
    }
    let i = narrow.at(1e-3);
    assert!(
        sw[i] < 0.95 * sn[i],
        "at 1 mm the wide kernel reaches below the floor: {} vs {}",
        sw[i],
        sn[i]
    );
}
