//! Shared set-ups for the validation tests.

use glam::DVec3;
use unjam::world::{ContactParams, Materials, PeriodicBox};
use unjam::{Simulation, SimulationConfig};

/// The paper's sphere: d = 1 mm, ρ = 2500 kg/m³.
pub const RADIUS: f64 = 0.5e-3;
pub const DENSITY: f64 = 2500.0;

pub fn mass() -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3) * DENSITY
}

pub fn inertia() -> f64 {
    0.4 * mass() * RADIUS * RADIUS
}

/// A simulation with one material of `params`, step `dt`, gravity `g` and `threads` threads.
pub fn sim(params: ContactParams, dt: f64, g: DVec3, threads: usize) -> Simulation {
    Simulation::new(SimulationConfig {
        dt,
        gravity: g,
        skin: 0.1e-3,
        threads,
        materials: Materials::uniform("glass", params),
        ..Default::default()
    })
    .expect("valid configuration")
}

/// One sphere of the paper's size, at rest with its bottom at `z0` (m) above a floor at
/// z = 0 (a negative `z0` starts it overlapped), under `params`, step `dt` and gravity `g`.
pub fn sphere_on_floor(params: ContactParams, dt: f64, g: DVec3, z0: f64) -> Simulation {
    let mut s = sim(params, dt, g, 1);
    s.add_wall(unjam::world::Wall::plane(DVec3::ZERO, DVec3::Z, 0))
        .unwrap();
    s.add_sphere(
        0,
        DVec3::new(0.0, 0.0, RADIUS + z0),
        RADIUS,
        DENSITY,
        DVec3::ZERO,
    )
    .unwrap();
    s
}

/// A simulation of spheres of `ContactParams::default()` in the periodic box `periodic`, with
/// no gravity, step `dt`, `threads` threads and a skin of 0.1 mm.
pub fn gas(periodic: PeriodicBox, dt: f64, threads: usize) -> Simulation {
    Simulation::new(SimulationConfig {
        dt,
        gravity: DVec3::ZERO,
        skin: 0.1e-3,
        threads,
        materials: Materials::uniform("glass", ContactParams::default()),
        periodic,
        ..Default::default()
    })
    .expect("valid configuration")
}

/// Uniform numbers in [0, 1) from a seed: a 64-bit linear congruential generator with Knuth's
/// MMIX constants, its top 53 bits (reproducible placements, no dependency).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number.
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` spheres at random in `periodic` (from its lower corner to `hi`), of radius `radius(u)`
/// for a uniform u, no two closer than `gap` (R_i + R_j) at their nearest image.
pub fn random_spheres(
    periodic: &PeriodicBox,
    hi: DVec3,
    n: usize,
    rng: &mut Lcg,
    radius: impl Fn(f64) -> f64,
    gap: f64,
) -> Vec<(DVec3, f64)> {
    let mut placed: Vec<(DVec3, f64)> = Vec::new();
    while placed.len() < n {
        let r = radius(rng.next());
        let x = periodic.lo + DVec3::new(rng.next(), rng.next(), rng.next()) * (hi - periodic.lo);
        if placed
            .iter()
            .all(|(y, q)| periodic.minimum_image(x - *y).length() > gap * (r + q))
        {
            placed.push((x, r));
        }
    }
    placed
}

/// The pairs the contact lists hold, by (smaller id, larger id).
pub fn listed(s: &Simulation) -> std::collections::BTreeSet<(u32, u32)> {
    let c = s
        .world()
        .resource::<unjam::physics::contact::ContactStore>();
    (0..c.len()).map(|k| c.key(k)).collect()
}

/// Every pair closer than R_i + R_j + `skin` at its nearest image in the simulation's box as
/// it is now (all N² pairs).
pub fn pairs_within(s: &mut Simulation, skin: f64) -> std::collections::BTreeSet<(u32, u32)> {
    let periodic = *s.world().resource::<PeriodicBox>();
    let p = s.particles();
    let mut out = std::collections::BTreeSet::new();
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            let cut = a.radius + b.radius + skin;
            if periodic
                .minimum_image(b.position - a.position)
                .length_squared()
                < cut * cut
            {
                out.insert((a.id.min(b.id), a.id.max(b.id)));
            }
        }
    }
    out
}
