// The paper (Salinas et al., protocol §1–2): 30 000 spheres of 1 mm in a 24d × 24d box, poured,
// settled to rest, then 4 s of extraction (30 particles every 0.02 s from the bottom half),
// for μ_p = 0.2, 0.3, …, 0.9. One run folder per (μ_p, seed).
//
//   unjam scenarios/paper.rhai                        # the whole sweep
//   unjam scenarios/paper.rhai --set mu=0.5 --seed 2  # one point (a cluster array task)
//
// Contact constants (protocol §1): k = 2032.23 N/m, γ_n = 0.0136 N s/m, k_t = 2/7 k,
// γ_t = 2/7 γ_n, k_r = 2/5 k, γ_r = 2/5 γ_n, μ_r = 0.05, Δt = 1e-5 s. See lib/column.rhai for
// why these are not what the paper's stated t_col = 5e-4 s would give.
//
// Preparation: the paper does not describe one, but its fits imply the φ0 each μ_p started from
// (φ_c/(1 − α t_c): 0.648 at μ_p = 0.2 down to 0.626 at 0.9, protocol §2). A pour with the
// study's friction freezes loose (φ ≈ 0.57); a frictionless one gives 0.652 at every μ_p. So
// each μ_p pours with the small friction that gives the paper's φ0 there, read from the
// committed calibration (results/paper/pour-calibration/, made by calibrate-pour.rhai), then
// μ_p and μ_r are switched on and the column settles to rest again. `--set prep_friction=0`
// pours frictionless instead. Settle criterion: total kinetic energy < 1e-5 N m g d and still
// falling, checked every 0.01 s. The time each took is in the run's manifest.ron and the
// summary.
import "lib/column" as column;

let p = column::parameters(column::paper_defaults());
column::sweep(p)
