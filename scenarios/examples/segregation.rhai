// Size segregation by vibration (the "Brazil-nut" effect): a bed of small glass spheres
// with `large` steel spheres of `ratio` times their diameter, in a box periodic in x and y,
// on a floor that oscillates vertically as z(t) = A sin(2π f t) (its velocity is given as a
// function of time, evaluated every step). Shaken at Γ = A (2π f)² / g above 1, the large
// spheres rise to the top. series.csv has each species' centre-of-mass height
// (`glass_z_cm_m`, `steel_z_cm_m`) and count, so the segregation is
//
//   unjam plot runs/segregation --x time_s --y glass_z_cm_m,steel_z_cm_m
//
// At the defaults (2060 spheres, 3 s of shaking at Γ = 3.6: 2 min 55 s on a 2-core machine)
// the steel spheres' mean height rose from 1.8 mm to 5.3 mm (means over the first and last
// 0.1 s of shaking) while the glass's stayed at 9.8–10.1 mm, still rising at the end.
//
// Δt is 5e-6 s, half the paper's: a glass sphere resting on steel ones carries the glass–steel
// pair's constants (twice as stiff as glass on glass), and at 1e-5 s the whole-sphere
// stability check fails for a third of the bulk (λ up to 6.9; at 5e-6 s the worst is 3.1).
//
// Two species with their own density and collision constants: the glass–steel contacts
// take the harmonic mean of the two materials' constants (MercuryDPM's rule), except the
// friction, given for the pair.

let d = param("diameter", 1e-3);
let small = param("small", 2000);
let large = param("large", 60);
let ratio = param("ratio", 2.0);
let width_d = param("width_d", 12.0);
let amplitude = param("amplitude", 1.0) * d;
let frequency = param("frequency", 30.0);
let shake_time = param("shake_time", 3.0);
let seed = param("seed", 1);

let w = width_d * d;
let r = new_run(`segregation-seed${seed}`, #{ dt: 5e-6, seed: seed });
r.material(#{ name: "glass", density: 2500.0, collision_time: 5e-5, restitution: 0.5,
              friction: 0.5, rolling_friction: 0.05 });
r.material(#{ name: "steel", density: 7800.0, collision_time: 5e-5, restitution: 0.7,
              friction: 0.4, rolling_friction: 0.05 });
r.pair(#{ materials: ["glass", "steel"], friction: 0.45 });
r.periodic(#{ x: [0.0, w], y: [0.0, w] });
let floor = r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "glass" });
// The large spheres start at the bottom, under the small ones.
let h_large = large * 0.5236 * (ratio * d) * (ratio * d) * (ratio * d) / (0.2 * w * w) + ratio * d;
r.fill(#{ count: large, diameter: ratio * d, species: "steel", lo: [0.0, 0.0, 0.0],
          hi: [w, w, h_large] });
let h_small = small * 0.5236 * d * d * d / (0.2 * w * w);
r.fill(#{ count: small, diameter: d, species: "glass", lo: [0.0, 0.0, h_large],
          hi: [w, w, h_large + h_small] });
r.sample(#{ every: 2e-3, detail_every: 0.05 });
r.snapshots(#{ every: 0.25, at_stage_end: true });
r.checkpoints(#{ every: 0.25 });
r.run_until(#{ name: "settle", check_every: 0.01, max_time: 1.0,
               criterion: |o| o.time > 0.2 && o.kinetic_energy < 1e-5 * o.particles * o.mgd });
let omega = 2.0 * PI() * frequency;
let a_w = amplitude * omega;
r.set_wall(#{ name: "shake", wall: floor, velocity: |t| [0.0, 0.0, a_w * (omega * t).cos()] });
r.run_for(#{ name: "shaking", time: shake_time });
r.execute();
