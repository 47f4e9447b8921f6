// Chung & Ooi (2011), test 8: test 6 with a resting sphere of R₂ = 3 R₁ (`--set ratio=…`, 3 at most) of
// the same material in place of the plane. Sphere 1 (R₁ = 0.1 m) spins so that its contact
// point slips at V_st = V_cn tan θ and meets sphere 2 head-on at V_cn = 0.2 m/s, θ = 5–85°
// (`--set angles=[…]`), μ_p = 0.4, e = 0.5, Hertz–Mindlin, normal force clipped at zero, no
// gravity; aluminium alloy, or `--set material="nylon"`. Returns per angle
// χ = 7/2 μ_p (1 + e_n) V_cn/V_st with the pair's m*, and β = −V_st'/V_st of the relative
// velocity of the contact points. Theory: as test 6.
let material = param("material", "aluminium");
let props = if material == "aluminium" { [7.0e10, 0.33, 2700.0] }
            else if material == "nylon" { [2.5e9, 0.40, 1000.0] }
            else { throw `material "${material}": expected "aluminium" or "nylon"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let angles = param("angles", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
                              55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0]);
let ratio = param("ratio", 3.0);
let r1 = 0.1; let r2 = ratio * r1; let vn = 0.2; let mu = 0.4; let e = 0.5;
let m1 = rho * 4.0 / 3.0 * PI() * r1 ** 3;
let m2 = rho * 4.0 / 3.0 * PI() * r2 ** 3;
let m_star = m1 * m2 / (m1 + m2);
let r_star = r1 * r2 / (r1 + r2);
let e_star = young / (2.0 * (1.0 - nu * nu));
let t_c = 2.9432 * (15.0 * m_star * vn ** 2 / (16.0 * e_star * r_star ** 0.5)) ** 0.4 / vn;

let results = [];
for angle in angles {
    let vst = vn * (angle * PI() / 180.0).tan();
    let r = new_run(`test8-${material}-${angle}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: e, friction: mu, clip_normal_force: true });
    // A spin about −y moves sphere 1's contact point (at +R₁ x) along +z.
    r.sphere(#{ position: [-r1 - 1e-6, 0.0, 0.0], velocity: [vn, 0.0, 0.0],
                angular_velocity: [0.0, -vst / r1, 0.0], diameter: 2.0 * r1 });
    r.sphere(#{ position: [r2 + 1e-6, 0.0, 0.0], velocity: [0.0, 0.0, 0.0], diameter: 2.0 * r2 });
    r.sample(#{ every_steps: 100 });
    r.run_for(#{ name: "collide", time: 3.0 * t_c });
    r.execute();
    let p = r.particles();
    let vcn = p[1].velocity[0] - p[0].velocity[0];
    let e_n = vcn / vn;
    // The contact points: sphere 1's at +R₁ x, sphere 2's at −R₂ x.
    let after = (p[0].velocity[2] - p[0].angular_velocity[1] * r1)
              - (p[1].velocity[2] + p[1].angular_velocity[1] * r2);
    let chi = 3.5 * mu * (1.0 + e_n) * vn / vst;
    print(`test 8, ${material}, ${angle}°: χ = ${chi}, β = ${-after / vst}`);
    results.push(#{ angle: angle, chi: chi, beta: -after / vst, recoil: after / vcn, e_n: e_n });
}
results
