// Validation: a head-on collision of two spheres of 1 mm with the paper's contact constants,
// no gravity. Returns the measured restitution beside the analytic one of the linear
// spring–dashpot (printed at start as the particle–particle e). The test suite runs it.
let dt = param("dt", 2.5e-7);     // 230 steps per collision
let v = param("speed", 0.1);          // each sphere, m/s
let r = new_run("collision", #{ dt: dt, gravity: 0.0 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5,
              rolling_friction: 0.05 });
r.sphere(#{ position: [0.0, 0.0, 0.0], velocity: [v, 0.0, 0.0], diameter: 1e-3 });
r.sphere(#{ position: [1.001e-3, 0.0, 0.0], velocity: [-v, 0.0, 0.0], diameter: 1e-3 });
r.sample(#{ every_steps: 10 });
r.run_for(#{ name: "collide", time: 3e-4 });
let s = r.execute();
let p = r.particles();
let e = (p[1].velocity[0] - p[0].velocity[0]) / (2.0 * v);
print(`restitution: measured ${e}, analytic ${s.pair_restitution}`);
#{ measured: e, analytic: s.pair_restitution, collision_time: s.pair_collision_time }
