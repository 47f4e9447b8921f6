// Chung & Ooi (2011), test 7: two identical spheres (R = 0.1 m) meet head-on at ±0.2 m/s
// spinning at equal and opposite angular velocities ω₁ = −ω₂ = ω about the same axis,
// ω = V_cn/R tan θ for θ = 5–85° (`--set angles=[…]`), μ_p = 0.4, e = 0.5, Hertz–Mindlin, no
// gravity; aluminium alloy (E = 70 GPa, ν = 0.33, ρ = 2700), or `--set material="copper"`
// (120 GPa, 0.35, 8900). Their contact points move together: nothing tangential may happen,
// so each sphere must leave with its spin and no tangential velocity. Returns per angle ω,
// both spheres' spins after, the largest tangential speed and e_n.
let material = param("material", "aluminium");
let props = if material == "aluminium" { [7.0e10, 0.33, 2700.0] }
            else if material == "copper" { [1.2e11, 0.35, 8900.0] }
            else { throw `material "${material}": expected "aluminium" or "copper"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let angles = param("angles", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
                              55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0]);
let radius = 0.1; let vn = 0.2; let mu = 0.4; let e = 0.5;
// The pair: E* = E/(2(1 − ν²)), R* = R/2, m* = m/2, relative speed 2 V_cn.
let e_star = young / (2.0 * (1.0 - nu * nu));
let m_star = 0.5 * rho * 4.0 / 3.0 * PI() * radius ** 3;
let t_c = 2.9432 * (15.0 * m_star * (2.0 * vn) ** 2 / (16.0 * e_star * (0.5 * radius) ** 0.5)) ** 0.4 / (2.0 * vn);

let results = [];
for angle in angles {
    let w = vn / radius * (angle * PI() / 180.0).tan();
    let r = new_run(`test7-${material}-${angle}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: e, friction: mu });
    r.sphere(#{ position: [-radius - 1e-6, 0.0, 0.0], velocity: [vn, 0.0, 0.0],
                angular_velocity: [0.0, w, 0.0], diameter: 2.0 * radius });
    r.sphere(#{ position: [radius + 1e-6, 0.0, 0.0], velocity: [-vn, 0.0, 0.0],
                angular_velocity: [0.0, -w, 0.0], diameter: 2.0 * radius });
    r.sample(#{ every_steps: 100 });
    r.run_for(#{ name: "collide", time: 3.0 * t_c });
    r.execute();
    let p = r.particles();
    let e_n = (p[1].velocity[0] - p[0].velocity[0]) / (2.0 * vn);
    let slip = 0.0;
    for q in p {
        let s = (q.velocity[1] ** 2 + q.velocity[2] ** 2).sqrt();
        if s > slip { slip = s; }
    }
    print(`test 7, ${material}, ω = ${w}: ω₁' = ${p[0].angular_velocity[1]}, ω₂' = ${p[1].angular_velocity[1]}, tangential speed ${slip}, e_n = ${e_n}`);
    results.push(#{ omega: w, omega_1: p[0].angular_velocity[1], omega_2: p[1].angular_velocity[1],
                    tangential_speed: slip, e_n: e_n });
}
results
