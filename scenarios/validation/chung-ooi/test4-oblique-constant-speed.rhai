// Chung & Ooi (2011), test 4: oblique impacts of a sphere (alumina, R = 2.5 mm) on a plane
// 1000 times stiffer at |v| = 3.9 m/s over incident angles 5–85° (`--set angles=[…]`),
// μ_p = 0.092, e = 0.98, Hertz–Mindlin, no gravity. Prints and returns per angle the
// tangential restitution e_t = v_t'/v_t of the centre, the rebound spin ω (rad/s) and the
// rebound angle of the contact point atan((v_t' − ω R)/v_n') (°). In gross sliding,
// tan θ > 7/2 μ (1 + e), the theory is e_t = 1 − μ (1 + e_n)/tan θ and
// ω R = 5/2 μ (1 + e_n) v_n. tests/validation/chung_ooi.rs checks the same impacts closely.
let angles = param("angles", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
                              55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0]);
let young = 3.8e11; let nu = 0.23; let rho = 4000.0;
let radius = 0.0025; let speed = 3.9; let mu = 0.092; let e = 0.98;
let e_star = 1.0 / ((1.0 - nu * nu) / young * 1.001);
let m = rho * 4.0 / 3.0 * PI() * radius ** 3;

let results = [];
for angle in angles {
    let th = angle * PI() / 180.0;
    let vt = speed * th.sin();
    let vn = speed * th.cos();
    // Hertz's contact time at this normal speed (Johnson, Contact Mechanics, §11.1).
    let t_c = 2.9432 * (15.0 * m * vn ** 2 / (16.0 * e_star * radius ** 0.5)) ** 0.4 / vn;
    let r = new_run(`test4-${angle}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: e, friction: mu });
    r.material(#{ name: "plane", density: rho, normal: "hertz", young_modulus: 1000.0 * young,
                  poisson_ratio: nu, restitution: e, friction: mu });
    r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "plane" });
    r.sphere(#{ position: [0.0, 0.0, radius + 1e-6], velocity: [vt, 0.0, -vn],
                diameter: 2.0 * radius });
    r.sample(#{ every_steps: 100 });
    r.run_for(#{ name: "collide", time: 1e-6 / vn + 2.0 * t_c });
    r.execute();
    let p = r.particles()[0];
    let spin = p.angular_velocity[1];
    let rebound = ((p.velocity[0] - spin * radius) / p.velocity[2]).atan() * 180.0 / PI();
    let e_t = p.velocity[0] / vt;
    print(`test 4, ${angle}°: e_t = ${e_t}, ω = ${spin} rad/s, rebound ${rebound}°, e_n = ${p.velocity[2] / vn}`);
    results.push(#{ angle: angle, e_t: e_t, spin: spin, rebound: rebound, e_n: p.velocity[2] / vn });
}
results
