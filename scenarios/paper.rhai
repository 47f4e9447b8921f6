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
// Preparation: the paper does not describe one, but its φ0 ≈ 0.63–0.65 implies a dense
// column (protocol §2), which a pour with the study's friction does not give (it freezes loose at
// φ ≈ 0.57). So the pour runs frictionless (prep_friction = prep_rolling_friction = 0) until
// at rest, then μ_p and μ_r are switched on and the column settles to rest again. Settle
// criterion: total kinetic energy < 1e-5 N m g d and still falling, checked every 0.01 s.
// The time each took is in the run's manifest.ron and the summary.
import "lib/column" as column;

let p = column::parameters(column::paper_defaults());
column::sweep(p)
