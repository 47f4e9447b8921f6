// Sensitivity runs (docs/paper-reproduction.md): the paper's protocol at one third of its
// size, so that each choice the paper leaves open can be varied against a baseline at the
// same scale. 10 000 spheres in the paper's 24d × 24d box (the column is ≈ 15 d tall instead
// of 45 d), 10 spheres removed every 0.02 s (the paper's rate relative to N0: 30/30 000),
// φ counted in the cuboid 2 d from the walls up to 9 d (the paper's cuboid reaches 25/45 of
// the column), μ_p = 0.9 (where the differences from the paper are largest), 3 s of
// extraction (t_c ≈ 1.9 s there, so over 1 s of plateau). Each variant is one --set:
//
//   unjam scenarios/sensitivity.rhai --out runs/sens-base                     # baseline
//   unjam scenarios/sensitivity.rhai --set rolling_arm=lammps                 # arm R_eff
//   unjam scenarios/sensitivity.rhai --set dt=5e-6                            # Δt/2
//   unjam scenarios/sensitivity.rhai --set tangential_damping_ratio=1 --set rolling_damping_ratio=1
//   unjam scenarios/sensitivity.rhai --set rest_time=0.5                      # rest 0.5 s more
//   unjam scenarios/sensitivity.rhai --set wall_friction=0 --set wall_rolling_friction=0
//   unjam scenarios/sensitivity.rhai --set extract_of_height=current          # H(t)/2
//   unjam scenarios/sensitivity.rhai --set prep_friction=0.1                  # looser pour
//
// Every parameter of lib/column.rhai's paper_defaults can be set the same way.
import "lib/column" as column;

let d = column::paper_defaults();
d.prep_friction = 0.0; // the frictionless pour of the committed baselines (results/sensitivity/)
d.particles = 10000;
d.extract_count = 10;
d.phi_top_d = 9.0;
d.extract_time = 3.0;
d.mu = [0.9];
let p = column::parameters(d);
column::sweep(p)
