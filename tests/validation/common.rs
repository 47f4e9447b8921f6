//! Shared set-ups for the validation tests.

use glam::DVec3;
use unjam::world::{ContactParams, Materials};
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
