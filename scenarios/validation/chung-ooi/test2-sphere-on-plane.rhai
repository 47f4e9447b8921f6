// Chung & Ooi (2011), test 2: elastic normal impact of a sphere (R = 0.1 m, 0.2 m/s) on a
// plane 1000 times stiffer than the sphere (the benchmark's "rigid" plane), Hertz–Mindlin,
// no gravity. `--set material="magnesium"` for the second material. The plane is a material
// of its own: the pair's E* mixes as 1/E* = (1 − ν²)/E + (1 − ν²)/(1000 E).
let material = param("material", "aluminium");
let props = if material == "aluminium" { [7.0e10, 0.30, 2699.0] }
            else if material == "magnesium" { [4.0e10, 0.35, 1800.0] }
            else { throw `material "${material}": expected "aluminium" or "magnesium"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let radius = 0.1;
let v = 0.2;
let e_star = 1.0 / ((1.0 - nu * nu) / young * 1.001);
let m = rho * 4.0 / 3.0 * PI() * radius ** 3;
let d_max = (15.0 * m * v ** 2 / (16.0 * e_star * radius ** 0.5)) ** 0.4;
let t_c = 2.9432 * d_max / v;

let r = new_run(`test2-${material}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
              restitution: 1.0, friction: 0.0 });
r.material(#{ name: "plane", density: rho, normal: "hertz", young_modulus: 1000.0 * young,
              poisson_ratio: nu, restitution: 1.0, friction: 0.0 });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "plane" });
r.sphere(#{ position: [0.0, 0.0, radius + 1e-6], velocity: [0.0, 0.0, -v], diameter: 2.0 * radius });
r.sample(#{ every_steps: 10 });
r.run_for(#{ name: "collide", time: 3.0 * t_c });
r.execute();
let rebound = r.particles()[0].velocity[2] / v;
print(`Chung & Ooi test 2, ${material}: Hertz δ_max = ${d_max} m, t_c = ${t_c} s`);
print(`rebound: ${rebound} of the impact speed (elastic: 1)`);
#{ rebound: rebound, d_max: d_max, t_c: t_c }
