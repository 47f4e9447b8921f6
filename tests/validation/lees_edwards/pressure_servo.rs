//! Claim: under the pressure servo a shearing box holds its normal stress at the set
//! pressure: the mean σ_gg over 0.1 s of steady shear (strain 2, 1000 samples) is P.

use super::steady::{PRESSURE, steady};

#[test]
fn the_servo_holds_the_normal_stress_at_the_pressure() {
    let s = &steady().normal;
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    // The standard error from 10 blocks of 100 samples (0.01 s each, ~ 10 collision
    // times: the blocks are close to independent).
    let blocks: Vec<f64> = s
        .chunks(100)
        .map(|b| b.iter().sum::<f64>() / b.len() as f64)
        .collect();
    let var = blocks.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (blocks.len() - 1) as f64;
    let se = (var / blocks.len() as f64).sqrt();
    eprintln!("σ_gg = {mean} ± {se} Pa (P = {PRESSURE})");
    // The servo's fixed point is where clamp((σ − P)/P, −1, 1) averages to zero; σ rarely
    // leaves [0, 2P] in steady flow, so the mean of σ is P to within the noise of the mean.
    // Bar: 3 standard errors, and at least 2 % (the blocks are only close to independent).
    let bar = (3.0 * se).max(0.02 * PRESSURE);
    assert!(
        (mean - PRESSURE).abs() < bar,
        "⟨σ_gg⟩ = {mean} Pa against P = {PRESSURE} Pa (bar {bar} Pa)"
    );
}
