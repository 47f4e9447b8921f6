//! Claim: the steady flow of a shearing box is homogeneous simple shear: the coarse-grained
//! velocity along the flow is linear through the whole gradient period, V_x(z) = γ̇ (z − z₀),
//! with the set rate as its slope, including at the gradient's wrap, where a sphere's images
//! carry its momentum ± m U.

use super::steady::{RATE, steady};

#[test]
fn the_velocity_profile_is_linear_with_the_set_rate() {
    let s = steady();
    let (z, v): (Vec<f64>, Vec<f64>) = s.profile.iter().map(|(z, f)| (*z, f.velocity.x)).unzip();
    let n = z.len() as f64;
    let (mz, mv) = (z.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    let szz: f64 = z.iter().map(|z| (z - mz).powi(2)).sum();
    let szv: f64 = z.iter().zip(&v).map(|(z, v)| (z - mz) * (v - mv)).sum();
    let slope = szv / szz;
    let worst = z
        .iter()
        .zip(&v)
        .map(|(z, v)| (v - mv - slope * (z - mz)).abs())
        .fold(0.0f64, f64::max);
    let u = RATE * s.extent;
    eprintln!("slope {slope} 1/s (γ̇ = {RATE}), worst residual {worst} m/s of U = {u}");
    // 0.05 s of an 800-sphere box: the profile's noise is a few % of U at each point, and
    // the fitted slope's a few %; a missing image velocity at the wrap would put the two
    // end points off by about U / 2 (and the slope by ~ 10 %).
    assert!(
        (slope / RATE - 1.0).abs() < 0.05,
        "slope {slope} 1/s against γ̇ = {RATE} 1/s"
    );
    assert!(
        worst < 0.1 * u,
        "a point is {worst} m/s off the line (U = {u} m/s)"
    );
}
