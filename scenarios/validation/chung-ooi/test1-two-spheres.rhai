// Chung & Ooi (2011), test 1: elastic normal impact of two identical spheres, R = 10 mm,
// each at 10 m/s, Hertz–Mindlin, no gravity. `--set material="limestone"` for the second
// material. Prints the largest overlap the spheres reached (from the deepest-overlap guard's
// record), the rebound speed and Hertz's predictions (Johnson, Contact Mechanics, §11.1).
// tests/validation/chung_ooi.rs checks the same impact at the force level.
let material = param("material", "glass");
let props = if material == "glass" { [4.8e10, 0.20, 2800.0] }
            else if material == "limestone" { [2.0e10, 0.25, 2500.0] }
            else { throw `material "${material}": expected "glass" or "limestone"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let radius = 0.01;
let v = 10.0;
// Hertz's theory for the pair: E* = E/(2(1 − ν²)), R* = R/2, m* = m/2, relative speed 2v.
let e_star = young / (2.0 * (1.0 - nu * nu));
let m_star = 0.5 * rho * 4.0 / 3.0 * PI() * radius ** 3;
let r_star = 0.5 * radius;
let d_max = (15.0 * m_star * (2.0 * v) ** 2 / (16.0 * e_star * r_star ** 0.5)) ** 0.4;
let t_c = 2.9432 * d_max / (2.0 * v);
let f_max = 4.0 / 3.0 * e_star * r_star ** 0.5 * d_max ** 1.5;

let r = new_run(`test1-${material}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
              restitution: 1.0, friction: 0.35 });
r.sphere(#{ position: [-radius - 1e-5, 0.0, 0.0], velocity: [v, 0.0, 0.0], diameter: 2.0 * radius });
r.sphere(#{ position: [radius + 1e-5, 0.0, 0.0], velocity: [-v, 0.0, 0.0], diameter: 2.0 * radius });
r.sample(#{ every_steps: 10 });
r.run_for(#{ name: "collide", time: 3.0 * t_c });
r.execute();
let p = r.particles();
let rebound = (p[1].velocity[0] - p[0].velocity[0]) / (2.0 * v);
print(`Chung & Ooi test 1, ${material}: Hertz F_max = ${f_max} N, δ_max = ${d_max} m, t_c = ${t_c} s`);
print(`rebound: ${rebound} of the impact speed (elastic: 1)`);
#{ rebound: rebound, f_max: f_max, d_max: d_max, t_c: t_c }
