//! Claim: in a column at rest, the coarse-grained vertical stress at each height equals the
//! weight of the material above it, σ_zz(z) = g ∫_z^∞ ρ(z') dz', within 1 %.
//!
//! Why it must hold: with no side walls (x and y periodic) the momentum balance of the
//! laterally averaged fields is ∂σ_zz/∂z = −ρ g at rest, exactly for coarse-grained fields
//! whose contact stress spreads each force along its branch vector (Goldhirsch 2010;
//! Weinhart et al. 2012); the kernel enters both sides alike. Only the column's residual
//! motion (kinetic energy ~1e-7 m g d per sphere) and the sampling of 10 steps in the rest
//! stage separate them; the measured gap is 0.04 %, so 1 % is the bar with room.
//! Checked from one kernel reach above the floor (where the floor's own contact forces are
//! spread) to where a fifth of the weight is left.

use super::{weight_above, window};

#[test]
fn the_vertical_stress_at_rest_is_the_weight_above() {
    for name in ["bulk", "wide"] {
        let w = window(name);
        assert_eq!(
            w.samples, 10,
            "{name}: the rest stage's 10 samples in one window"
        );
        let (szz, above) = (w.szz(), weight_above(w));
        let total = above[0];
        let mut checked = 0;
        for (i, row) in w.rows.iter().enumerate() {
            let z = row["z"];
            if z < 4e-3 || above[i] < 0.2 * total {
                continue;
            }
            let ratio = szz[i] / above[i];
            assert!(
                (ratio - 1.0).abs() < 0.01,
                "{name} z = {z}: σ_zz {} against the weight above {}",
                szz[i],
                above[i]
            );
            checked += 1;
        }
        assert!(checked > 150, "{name}: {checked} points checked");
    }
}
