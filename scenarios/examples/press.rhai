// Confined compression: spheres settled in a `width_d` × `width_d` box, then pressed by a
// servo lid to each pressure of `pressures` (Pa) in turn, held for `hold_time` each. The lid
// first comes down at `approach_speed` until it carries a fifth of the first pressure's load;
// then a servo sets its velocity from the load the spheres put on it (scenarios/README:
// `set_wall`'s servo). series.csv has the lid's load (`wall6_fz_N`), the floor's (`wall1_fz_N`:
// less than the lid's plus the weight, by what the side walls hold by friction: Janssen) and
// the packing's height (`top_m`), so the compression curve is
//
//   unjam plot runs/press --x wall6_fz_N --y top_m --points
//
// The servo's speed limit is set from a stiffness estimate, one contact of stiffness k per
// d² of lid: v_max = ½ L* / (k_eff Δt), a quarter of its stability bound.

let d = param("diameter", 1e-3);
let width_d = param("width_d", 10.0);
let count = param("particles", 1000);
let pressures = param("pressures", [100.0, 300.0, 1000.0]);
let hold_time = param("hold_time", 0.25);
let approach_speed = param("approach_speed", 0.05);
let mu = param("mu", 0.5);
let seed = param("seed", 1);
let k = 2032.23;
let dt = 1e-5;

let w = width_d * d;
let area = w * w;
// The fill region: φ = 0.2 of a box w × w × h (the walls keep centres R from them).
let h = count * 0.5236 * d * d * d / (0.2 * area);
let r = new_run(`press-mu${mu}-seed${seed}`, #{ dt: dt, seed: seed });
r.material(#{ density: 2500.0, stiffness: k, damping: 0.0136, friction: mu,
              rolling_friction: 0.05 });
r.open_box(#{ width: w });
let lid = r.wall(#{ point: [0.0, 0.0, h + d], normal: [0.0, 0.0, -1.0] });
r.fill(#{ count: count, diameter: d, seed: seed, lo: [0.0, 0.0, 0.0], hi: [w, w, h] });
r.sample(#{ every: 1e-3, detail_every: 0.01 });
r.snapshots(#{ every: 0.05, at_stage_end: true });
r.checkpoints(#{ every: 0.1 });
r.run_until(#{ name: "settle", check_every: 0.01, max_time: 0.5,
               criterion: |o| o.kinetic_energy < 1e-5 * o.particles * o.mgd });
let first = pressures[0] * area;
r.set_wall(#{ name: "lower", wall: lid, velocity: [0.0, 0.0, -approach_speed] });
r.run_until(#{ name: "approach", check_every_steps: 1, max_time: 1.0, on_timeout: "fail",
               criterion: |o| o.walls[5].fz > 0.2 * first });
let k_eff = (w / d) * (w / d) * k;
for p in pressures {
    let load = p * area;
    r.set_wall(#{ name: `press-${p}`, wall: lid,
                  servo: #{ load: load, max_speed: 0.5 * load / (k_eff * dt) } });
    r.run_for(#{ name: `hold-${p}`, time: hold_time });
}
r.execute()
