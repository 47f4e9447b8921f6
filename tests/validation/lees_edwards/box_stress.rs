//! Claim: the stress a shearing box measures for its servo and its series (the virial of
//! its contacts through the sliding images) is the coarse-grained contact stress averaged
//! over the box, σᶜ_zz and σᶜ_xz, at every sample: the two are computed independently (one
//! sums f ⊗ branch over the pairs, the other spreads each branch over a grid along the
//! gradient, wrapping the segments that cross its wrap).

use super::steady::steady;

#[test]
fn the_box_stress_is_the_coarse_grained_contact_stress() {
    let s = steady();
    let mut worst = 0.0f64;
    for (b, zz, xz) in &s.stresses {
        // τ = −σ_xz.
        let e = ((b.contact_normal - zz).abs() + (b.contact_shear + xz).abs()) / b.contact_normal;
        worst = worst.max(e);
        assert!(b.contact_normal > 0.0 && b.kinetic_normal > 0.0);
    }
    eprintln!("worst relative difference {worst}");
    // The profile integrates the branches exactly along z (a difference of the kernel's
    // cumulative) and the grid's mean is a midpoint sum of a smooth profile over 24 cells
    // of 2.3 kernel widths' reach: 1e-6 of the stress is round-off and the sum's error.
    assert!(
        worst < 1e-6,
        "the box's and the fields' contact stress differ by {worst}"
    );
}
