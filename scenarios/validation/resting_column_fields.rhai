// Validation: the coarse-grained fields of a column at rest. Frictional spheres (μ_p = 0.5)
// are poured onto a floor in a box periodic in x and y (no side walls: nothing but the floor
// carries the weight), settled, and held at rest for 0.02 s while four `fields` outputs
// sample:
//   "pour"  — a density profile along z at every 2 ms of the pour (mass conservation while
//             the spheres move);
//   "bulk"  — profiles along z, Lucy kernel of width w = R, averaged over the rest stage;
//   "wide"  — the same with w = 2R (how the width changes the fields);
//   "box"   — the average over a box holding every sphere and contact (the virial).
// tests/validation/fields_resting_column.rs compares them with the weight above each height,
// with the floor's load, with the virial theorem and with coarse-graining theory.
let count = param("count", 2000);
let width = param("width", 8e-3);
let seed = param("seed", 1);
let d = 1e-3;
let r = new_run(`column-fields-seed${seed}`, #{ dt: 1e-5, seed: seed });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.periodic(#{ x: [0.0, width], y: [0.0, width] });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
// Loose at φ ≈ 0.16, so the pour starts dilute; the column settles to about 27 mm.
let height = count * 0.5236e-9 / (0.16 * width * width);
r.fill(#{ count: count, diameter: d, lo: [0.0, 0.0, 0.0], hi: [width, width, height] });
r.sample(#{ every: 0.002 });
// The profiles run from below the floor to above the fill, so they hold every sphere's
// kernel (Lucy's cut-off is w / √(2/21) = 3.24 w).
let top = height + 8e-3;
r.fields(#{ name: "pour", width: 0.5 * d, lo: [0.0, 0.0, -2e-3], hi: [width, width, top],
            cells: [1, 1, 600], every: 0.002, stages: ["pour"] });
r.fields(#{ name: "bulk", width: 0.5 * d, lo: [0.0, 0.0, -4e-3], hi: [width, width, 40e-3],
            cells: [1, 1, 440], every: 0.002, window: 0.02, stages: ["rest"] });
r.fields(#{ name: "wide", width: d, lo: [0.0, 0.0, -4e-3], hi: [width, width, 40e-3],
            cells: [1, 1, 440], every: 0.002, window: 0.02, stages: ["rest"] });
r.fields(#{ name: "box", width: 0.5 * d, lo: [0.0, 0.0, -1e-3], hi: [width, width, 40e-3],
            cells: [1, 1, 1], every: 0.002, window: 0.02, stages: ["rest"] });
r.run_for(#{ name: "pour", time: 0.02 });
r.run_until(#{ name: "settle", check_every: 0.01, max_time: 2.0, on_timeout: "fail",
               criterion: |o| o.time > 0.2 && o.kinetic_energy < 1e-6 * o.particles * o.mgd });
r.run_for(#{ name: "rest", time: 0.02 });
r.execute();
