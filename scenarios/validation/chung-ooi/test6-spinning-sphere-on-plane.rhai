// Chung & Ooi (2011), test 6: a sphere (R = 0.1 m) spinning so that its contact point slips
// at V_st = V_cn tan θ hits a plane 1000 times stiffer head-on at V_cn = 0.2 m/s, θ = 5–85°
// (`--set angles=[…]`), μ_p = 0.4, e = 0.5, Hertz–Mindlin, no gravity; aluminium alloy
// (E = 70 GPa, ν = 0.33, ρ = 2700), or `--set material="nylon"` (2.5 GPa, 0.4, 1000). The
// normal force is clipped at zero (`clip_normal_force`), so the impulse the Coulomb cap
// allows is μ_p J_n. Returns per angle χ = 7/2 μ_p (1 + e_n) V_cn/V_st, the tangential
// restitution of the contact point β = −V_st'/V_st and the recoil tangent V_st'/V_cn'.
// Theory: β ≤ χ − 1 always, β = χ − 1 in gross sliding (χ < 1, well below it).
let material = param("material", "aluminium");
let props = if material == "aluminium" { [7.0e10, 0.33, 2700.0] }
            else if material == "nylon" { [2.5e9, 0.40, 1000.0] }
            else { throw `material "${material}": expected "aluminium" or "nylon"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let angles = param("angles", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
                              55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0]);
let radius = 0.1; let vn = 0.2; let mu = 0.4; let e = 0.5;
let e_star = 1.0 / ((1.0 - nu * nu) / young * 1.001);
let m = rho * 4.0 / 3.0 * PI() * radius ** 3;
let t_c = 2.9432 * (15.0 * m * vn ** 2 / (16.0 * e_star * radius ** 0.5)) ** 0.4 / vn;

let results = [];
for angle in angles {
    let vst = vn * (angle * PI() / 180.0).tan();
    let r = new_run(`test6-${material}-${angle}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: e, friction: mu, clip_normal_force: true });
    r.material(#{ name: "plane", density: rho, normal: "hertz", young_modulus: 1000.0 * young,
                  poisson_ratio: nu, restitution: e, friction: mu, clip_normal_force: true });
    r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "plane" });
    // A spin about −y moves the contact point (at −R z) along +x: V_st = v_x − ω_y R.
    r.sphere(#{ position: [0.0, 0.0, radius + 1e-6], velocity: [0.0, 0.0, -vn],
                angular_velocity: [0.0, -vst / radius, 0.0], diameter: 2.0 * radius });
    r.sample(#{ every_steps: 100 });
    r.run_for(#{ name: "collide", time: 3.0 * t_c });
    r.execute();
    let p = r.particles()[0];
    let e_n = p.velocity[2] / vn;
    let after = p.velocity[0] - p.angular_velocity[1] * radius;
    let chi = 3.5 * mu * (1.0 + e_n) * vn / vst;
    print(`test 6, ${material}, ${angle}°: χ = ${chi}, β = ${-after / vst}, tan recoil = ${after / p.velocity[2]}`);
    results.push(#{ angle: angle, chi: chi, beta: -after / vst, recoil: after / p.velocity[2], e_n: e_n });
}
results
