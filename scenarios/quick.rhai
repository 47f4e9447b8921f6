// The paper's protocol scaled down for a first look (and for the tests): 2000 spheres in a
// 10d × 10d box (the column is ≈ 18 d tall), μ_p = 0.2, 0.5, 0.9, and 1 s of extraction of 4
// particles every 0.02 s — twice the paper's removal rate relative to N0 (30/30000 = 2/2000),
// so that the column unjams within the 1 s. φ is measured up to 10 d (the paper's cuboid
// reaches 25 d of a 45 d column). About 3 minutes on 2 cores. Everything else is as in
// paper.rhai.
import "lib/column" as column;

let d = column::paper_defaults();
d.particles = 2000;
d.width_d = 10.0;
d.mu = [0.2, 0.5, 0.9];
d.extract_count = 4;
d.phi_top_d = 10.0;
d.extract_time = 1.0;
d.pour_max_time = 0.5;
d.settle_max_time = 0.3;
d.snapshot_every = 0.25;
d.checkpoint_every = 0.05;
let p = column::parameters(d);
column::sweep(p)
