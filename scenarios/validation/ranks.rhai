// The rank-count check's system (tools/mpi-check.sh runs it on 1, 2, 3 and 4 MPI ranks and
// compares the bits): small, but with every part a decomposed step shares between ranks.
// Two species (glass and 1.5 d steel, their pair's own friction) in a box periodic in x
// between two side walls and a floor; a pour by insertion onto the fill; a settle; the far
// side wall under a servo that holds a pressure; then extraction from the bottom half.
// Snapshots carry the contacts (force chains) and checkpoints come every 0.02 s, so a kill
// and a resume can be tried on it too. About 20 000 steps of ≈ 900 spheres: seconds.

let d = param("diameter", 1e-3);
let seed = param("seed", 3);
let glass = param("glass", 700);
let steel = param("steel", 60);
let w = 8.0 * d;

let r = new_run(`ranks-seed${seed}`, #{ dt: 1e-5, seed: seed });
r.material(#{ name: "glass", density: 2500.0, stiffness: 2032.23, damping: 0.0136,
              friction: 0.5, rolling_friction: 0.05 });
r.material(#{ name: "steel", density: 7800.0, stiffness: 4064.46, damping: 0.0272,
              friction: 0.4, rolling_friction: 0.05 });
r.pair(#{ materials: ["glass", "steel"], friction: 0.45 });
r.periodic(#{ x: [0.0, w] });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0] });
let side = r.wall(#{ point: [0.0, w, 0.0], normal: [0.0, -1.0, 0.0] });
r.fill(#{ count: steel, diameter: 1.5 * d, species: "steel", lo: [0.0, 0.0, 0.0],
          hi: [w, w, 6.0 * d] });
r.fill(#{ count: glass, diameter: #{ uniform: [0.9 * d, 1.1 * d] }, species: "glass",
          lo: [0.0, 0.0, 6.0 * d], hi: [w, w, 24.0 * d] });
r.sample(#{ every: 1e-3, detail_every: 0.01 });
r.snapshots(#{ every: 0.05, contacts: true });
r.checkpoints(#{ every: 0.02 });
r.insert(#{ name: "pour", count: 40, diameter: d, species: "glass",
            lo: [0.0, 0.0, 26.0 * d], hi: [w, w, 30.0 * d], velocity: [0.0, 0.0, -0.2],
            every: 0.01, duration: 0.03 });
r.run_for(#{ name: "settle", time: 0.1 });
r.set_wall(#{ name: "press", wall: side,
              servo: #{ pressure: 20.0, area: w * 12.0 * d, max_speed: 0.01 } });
r.run_for(#{ name: "hold", time: 0.02 });
r.extract(#{ name: "extract", every: 0.01, count: 5, below_fraction: 0.5, duration: 0.05 });
r.execute();
