// Chung & Ooi (2011), test 3: normal impacts of a sphere (R = 2.5 mm, 3.9 m/s) on a plane
// 1000 times stiffer, at restitutions 0.2 … 1.0, Hertz–Mindlin, no gravity.
// `--set material="cast_iron"` for the second material. Prints e measured beside e asked.
let material = param("material", "alumina");
let props = if material == "alumina" { [3.8e11, 0.23, 4000.0] }
            else if material == "cast_iron" { [1.0e11, 0.25, 7000.0] }
            else { throw `material "${material}": expected "alumina" or "cast_iron"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let radius = 0.0025;
let v = param("speed", 3.9);
let e_star = 1.0 / ((1.0 - nu * nu) / young * 1.001);
let m = rho * 4.0 / 3.0 * PI() * radius ** 3;
let t_c = 2.9432 * (15.0 * m * v ** 2 / (16.0 * e_star * radius ** 0.5)) ** 0.4 / v;

let measured = [];
for e in [0.2, 0.4, 0.6, 0.8, 1.0] {
    let r = new_run(`test3-${material}-e${e}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: e, friction: 0.0 });
    r.material(#{ name: "plane", density: rho, normal: "hertz", young_modulus: 1000.0 * young,
                  poisson_ratio: nu, restitution: e, friction: 0.0 });
    r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "plane" });
    r.sphere(#{ position: [0.0, 0.0, radius + 1e-6], velocity: [0.0, 0.0, -v], diameter: 2.0 * radius });
    r.sample(#{ every_steps: 10 });
    r.run_for(#{ name: "collide", time: 3.0 * t_c });
    r.execute();
    let got = r.particles()[0].velocity[2] / v;
    print(`Chung & Ooi test 3, ${material}: e asked ${e}, measured ${got}`);
    measured.push(got);
}
measured
