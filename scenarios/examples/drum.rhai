// A rotating drum: spheres in a horizontal cylinder of `drum_d` sphere diameters and `length_d`
// long (its axis along y, closed by two end plates), filled to about a third, settled, then
// spun at `rpm` revolutions per minute about its axis. The drum and its end plates turn
// together (they are a drum's wall, moving, with their geometry unchanged); the bed climbs the
// rising side and flows down its surface. The dynamic angle of repose can be read off the
// snapshots (`unjam render RUN --colour height`), the drum's torque from the walls' columns
// of series.csv (`wall1_ty_Nm`: the spheres' torque on the drum about its axis).
//
//   unjam scenarios/examples/drum.rhai --set rpm=20 --set mu=0.3

let d = param("diameter", 1e-3);
let drum_d = param("drum_d", 30.0);
let length_d = param("length_d", 8.0);
let count = param("particles", 2000);
let rpm = param("rpm", 15.0);
let mu = param("mu", 0.5);
let mu_r = param("rolling_friction", 0.05);
let settle_time = param("settle_time", 0.3);
let spin_time = param("spin_time", 1.0);
let checkpoint_every = param("checkpoint_every", 0.1);
let snapshot_every = param("snapshot_every", 0.05);
let seed = param("seed", 1);

let r = new_run(`drum-rpm${rpm}-mu${mu}-seed${seed}`, #{ dt: 1e-5, seed: seed });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: mu,
              rolling_friction: mu_r });
let radius = 0.5 * drum_d * d;
let length = length_d * d;
let drum = r.cylinder(#{ point: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], diameter: drum_d * d });
let front = r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0] });
let back = r.wall(#{ point: [0.0, length, 0.0], normal: [0.0, -1.0, 0.0] });
// The fill: the box around the drum's section, below its axis plus a margin; positions
// outside the drum are refused, so the count is what fits in that part of the drum.
r.fill(#{ count: count, diameter: d, seed: seed,
          lo: [-radius, 0.0, -radius], hi: [radius, length, 0.3 * radius] });
r.sample(#{ every: 1e-3, detail_every: 0.01 });
r.snapshots(#{ every: snapshot_every, contacts: true });
r.checkpoints(#{ every: checkpoint_every });
r.run_until(#{ name: "settle", check_every: 0.01, max_time: settle_time,
               criterion: |o| o.kinetic_energy < 1e-5 * o.particles * o.mgd });
// ω about +y (right-handed): the drum's bottom moves towards −x, so the bed climbs at −x.
let omega = rpm * 2.0 * 3.14159265358979 / 60.0;
r.set_wall(#{ name: "spin", wall: drum, angular_velocity: [0.0, omega, 0.0] });
r.set_wall(#{ name: "spin-front", wall: front, angular_velocity: [0.0, omega, 0.0] });
r.set_wall(#{ name: "spin-back", wall: back, angular_velocity: [0.0, omega, 0.0] });
r.run_for(#{ name: "rotate", time: spin_time });
r.execute()
