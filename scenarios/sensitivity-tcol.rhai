// Sensitivity check (protocol §1): the paper's protocol with the collision time its text states,
// t_col = 5e-4 s and e = 0.5 (MercuryDPM's rule gives k = 27.1 N/m, γ_n = 1.815e-3 N s/m for
// the real particle mass), instead of the k and γ it lists. Ten times softer contacts:
// overlaps are ~75× larger under the same load, so compare φ, Z and t_c with paper.rhai.
import "lib/column" as column;

let d = column::paper_defaults();
d.prep_friction = 0.0; // the frictionless pour: compare with paper.rhai --set prep_friction=0
d.collision_time = 5e-4;
d.restitution = 0.5;
d.mu = [0.2, 0.5, 0.9];
let p = column::parameters(d);
column::sweep(p)
