// Chung & Ooi (2011), test 5: oblique impacts of a sphere (R = 10 mm) on a plane 1000 times
// stiffer at a normal speed of 5 m/s and tangential speeds of 0.1–70 m/s
// (`--set tangential_speeds=[…]`), μ_p = 0.3, elastic, Hertz–Mindlin, no gravity; steel
// (E = 208 GPa, ν = 0.3, ρ = 7850), or `--set material="polyethylene"` (1 GPa, 0.4, 1400).
// Prints and returns Maw, Barber & Fawcett's normalised incident angle ψ₁ = v_t/(μ v_n),
// recoil angle of the contact point ψ₂ = (v_t' − ω R)/(μ v_n') and spin R ω/(μ v_n). In gross
// sliding (ψ₁ > 7) the theory is ψ₂ = ψ₁ − 7/2 (1 + e_n)/e_n and R ω/(μ v_n) = 5/2 (1 + e_n).
let material = param("material", "steel");
let props = if material == "steel" { [2.08e11, 0.30, 7850.0] }
            else if material == "polyethylene" { [1.0e9, 0.40, 1400.0] }
            else { throw `material "${material}": expected "steel" or "polyethylene"` };
let young = props[0]; let nu = props[1]; let rho = props[2];
let speeds = param("tangential_speeds", [0.1, 0.3, 0.5, 1.0, 5.0, 10.0, 15.0, 20.0, 30.0,
                                         40.0, 50.0, 70.0]);
let radius = 0.01; let vn = 5.0; let mu = 0.3;
let e_star = 1.0 / ((1.0 - nu * nu) / young * 1.001);
let m = rho * 4.0 / 3.0 * PI() * radius ** 3;
let t_c = 2.9432 * (15.0 * m * vn ** 2 / (16.0 * e_star * radius ** 0.5)) ** 0.4 / vn;

let results = [];
for vt in speeds {
    let r = new_run(`test5-${material}-${vt}`, #{ dt: t_c / 1000.0, gravity: 0.0 });
    r.material(#{ density: rho, normal: "hertz", young_modulus: young, poisson_ratio: nu,
                  restitution: 1.0, friction: mu });
    r.material(#{ name: "plane", density: rho, normal: "hertz", young_modulus: 1000.0 * young,
                  poisson_ratio: nu, restitution: 1.0, friction: mu });
    r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0], material: "plane" });
    r.sphere(#{ position: [0.0, 0.0, radius + 1e-6], velocity: [vt, 0.0, -vn],
                diameter: 2.0 * radius });
    r.sample(#{ every_steps: 100 });
    r.run_for(#{ name: "collide", time: 2.0 * t_c });
    r.execute();
    let p = r.particles()[0];
    let spin = p.angular_velocity[1];
    let psi1 = vt / (mu * vn);
    let psi2 = (p.velocity[0] - spin * radius) / (mu * p.velocity[2]);
    // (A sphere moving +x spins +y as it rolls; Chung & Ooi plot the spin negative.)
    let w = -spin * radius / (mu * vn);
    print(`test 5, ${material}: ψ₁ = ${psi1}, ψ₂ = ${psi2}, Rω/(μ v_n) = ${w}`);
    results.push(#{ psi1: psi1, psi2: psi2, spin: w, e_n: p.velocity[2] / vn });
}
results
