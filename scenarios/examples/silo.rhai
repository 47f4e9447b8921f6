// A flat-bottomed silo discharging through a round orifice: a cylinder of `silo_d` sphere
// diameters, a floor with a hole of `orifice_d` diameters and a shutter over it. Spheres are
// poured in by batches (an insertion stage), settle, and flow out once the shutter is removed;
// those that fall `outflow_below_d` diameters below the floor are deleted and counted, so the
// discharge rate is the slope of `outflow_mass_kg` in series.csv. The size spread draws the
// diameters uniformly in [1 − s, 1 + s] d.
//
//   unjam scenarios/examples/silo.rhai --set orifice_d=6 --set mu=0.3
//
// At the defaults (4000 spheres) it runs in a few minutes on two cores.

let d = param("diameter", 1e-3);
let silo_d = param("silo_d", 20.0);
let orifice_d = param("orifice_d", 6.0);
let batch = param("batch", 500);
let batches = param("batches", 8);
let pour_every = param("pour_every", 0.03);
let settle_time = param("settle_time", 0.1);
let discharge_time = param("discharge_time", 0.5);
let spread = param("size_spread", 0.05);
let mu = param("mu", 0.5);
let outflow_below_d = param("outflow_below_d", 5.0);
let checkpoint_every = param("checkpoint_every", 0.1);
let snapshot_every = param("snapshot_every", 0.05);
let seed = param("seed", 1);

let r = new_run(`silo-D${orifice_d}-mu${mu}-seed${seed}`, #{ dt: 1e-5, seed: seed });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: mu,
              rolling_friction: 0.05 });
let radius = 0.5 * silo_d * d;
r.cylinder(#{ point: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], diameter: silo_d * d });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], hole_diameter: orifice_d * d });
let shutter = r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
r.outflow(#{ below: -outflow_below_d * d, every_steps: 10 });
r.sample(#{ every: 1e-3, detail_every: 0.01 });
r.snapshots(#{ every: snapshot_every, contacts: true });
r.checkpoints(#{ every: checkpoint_every });
// Each batch falls into the silo from a slab above what is already there: the slab's
// height grows with the batches poured (one batch fills ≈ batch · d³ / (0.6 · π R²)).
let layer = batch * d * d * d / (0.6 * 3.14159 * radius * radius);
r.insert(#{ name: "pour", count: batch, diameter: #{ uniform: [(1.0 - spread) * d, (1.0 + spread) * d] },
            lo: [-radius, -radius, 2.0 * d + batches * layer],
            hi: [radius, radius, 2.0 * d + batches * layer + 4.0 * layer + 4.0 * d],
            velocity: [0.0, 0.0, -0.3], every: pour_every, duration: batches * pour_every });
r.run_for(#{ name: "settle", time: settle_time });
r.set_wall(#{ name: "open", wall: shutter, remove: true });
r.run_for(#{ name: "discharge", time: discharge_time });
r.execute();
r.particles()
