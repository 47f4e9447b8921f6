// The pour-friction calibration behind paper.rhai's default preparation: the paper's column
// starts denser at small μ_p than at large (its fits imply φ0 = 0.648 at μ_p = 0.2 down to
// 0.626 at 0.9), so its preparation felt some friction; a frictionless pour gives 0.652 at
// every μ_p. This script pours and settles the paper's column (lib/column.rhai: fill, pour
// with friction F, switch to μ_p = calibration_mu, settle to rest) once per F of
// pour_frictions, and writes the table
//
//   <output folder>/pour-calibration.csv: prep_friction, phi0 (φ by centre count in the
//   paper's cuboid at the end of the settle), h0_d (the column's top, d), z0 (contacts per
//   sphere), settle_converged (1 where the settle met its criterion)
//
// from which paper.rhai interpolates, per μ_p, the F that gives the paper's φ0. The committed
// table is made by
//
//   unjam scenarios/calibrate-pour.rhai --out runs/pour-calibration
//   tools/collect-results.sh results/paper/pour-calibration runs/pour-calibration
//
// The pour does not know μ_p (the study's friction is switched on after it), and the settle
// that follows moves φ0 by less than the seed scatter (docs/paper-reproduction.md measures
// this), so one μ_p calibrates every μ_p. About 25 min on 2 cores at full scale.
import "lib/column" as column;

let d = column::paper_defaults();
d.pour_frictions = [0.0, 0.025, 0.05, 0.075, 0.1, 0.125];
d.calibration_mu = 0.5;
d.extract_time = 0.0; // the preparation only
d.snapshot_every = 10.0; // no snapshot before the end of the settle
d.seed = 1;
let p = column::parameters(d);

let frictions = [];
let phi0 = [];
let h0 = [];
let z0 = [];
let converged = [];
for f in p.pour_frictions {
    let q = p;
    q.prep_friction = f;
    q.run_name = `pour${f}-seed${p.seed}`;
    let s = column::run_column(q, p.calibration_mu, p.seed);
    let settle = ();
    for stage in s.stages {
        if stage.name == "settle" {
            settle = stage;
        }
    }
    frictions.push(f);
    phi0.push(settle.phi);
    h0.push(settle.top / p.diameter);
    z0.push(settle.coordination);
    converged.push(if settle.converged { 1 } else { 0 });
}
write_csv("pour-calibration", ["prep_friction", "phi0", "h0_d", "z0", "settle_converged"],
          [frictions, phi0, h0, z0, converged]);
