// The paper's protocol scaled down for a first look (and for the tests): 2000 spheres in a
// 10d × 10d box (the column is ≈ 30 d tall), μ_p = 0.2, 0.5, 0.9, and 1 s of extraction of 2
// particles every 0.02 s — the paper's removal rate relative to N0 (30/30000 ≈ 2/2000).
// A couple of minutes on 2 cores. Everything else is as in paper.rhai.
import "lib/column" as column;

let d = column::paper_defaults();
d.particles = 2000;
d.width_d = 10.0;
d.mu = [0.2, 0.5, 0.9];
d.extract_count = 2;
d.extract_time = 1.0;
d.pour_max_time = 0.6;
d.settle_max_time = 0.3;
d.snapshot_every = 0.25;
d.checkpoint_every = 0.05;
let p = column::parameters(d);
column::sweep(p)
