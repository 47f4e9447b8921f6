// Validation: a sphere on a plane tilted by `angle` degrees (gravity tilted instead of the
// floor) with μ_p above 2/7 tan θ rolls without slipping at a = 5/7 g sin θ. Returns the
// measured acceleration v/T beside it. The test suite runs it.
let angle = param("angle", 20.0);
let mu = param("mu", 0.5);
let t = param("time", 0.05);
let g = 9.81;
let th = angle * PI() / 180.0;
let r = new_run("incline", #{ dt: 1e-6, gravity: [g * th.sin(), 0.0, -g * th.cos()] });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: mu });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
r.sphere(#{ position: [0.0, 0.0, 0.5e-3], diameter: 1e-3 });
r.run_for(#{ name: "roll", time: t });
r.execute();
let p = r.particles()[0];
let a = p.velocity[0] / t;
let expected = 5.0 / 7.0 * g * th.sin();
print(`incline ${angle}°: a = ${a} m/s², rolling without slip ${expected} m/s²`);
#{ measured: a, expected: expected, spin: p.angular_velocity[1] }
