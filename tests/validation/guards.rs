//! Claims: bad input and numerical blow-ups stop with a message naming the value, the particle
//! and the step — never a panic or silent garbage.

use glam::DVec3;
use unjam::world::{AngularVelocity, ContactParams, ParticleId, Velocity, Wall};
use unjam::{ErrorKind, Simulation, SimulationConfig};

use super::common::*;

#[test]
fn time_step_above_the_stability_limit_is_refused_with_both_numbers() {
    let mut s = sim(ContactParams::default(), 4e-5, DVec3::ZERO, 1);
    s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
    s.add_sphere(0, DVec3::new(0.0, 0.0, 1e-3), RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    let e = s.step().unwrap_err();
    assert_eq!(e.kind, ErrorKind::TimeStepTooLarge);
    assert!(e.message.contains("4.0000e-5"), "{}", e.message);
    assert!(
        e.message.contains("1.9553e-5") || e.message.contains("limit"),
        "{}",
        e.message
    );
    let limit = s.stability().limit;
    assert!(e.message.contains(&format!("{limit:.4e}")), "{}", e.message);
}

/// Two resting spheres apart; after `steps` steps the second one's velocity (or, with
/// `spin`, its angular velocity) is set to `bad`; returns the error of the next step.
fn poisoned_step(steps: u64, spin: bool, bad: DVec3) -> unjam::UnjamError {
    let mut s = sim(ContactParams::default(), 1e-5, DVec3::ZERO, 1);
    s.add_sphere(0, DVec3::ZERO, RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    let id = s
        .add_sphere(0, DVec3::X * 0.01, RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    s.run(steps).unwrap();
    let w = s.world_mut();
    let mut q = w.query::<(&ParticleId, &mut Velocity, &mut AngularVelocity)>();
    for (pid, mut v, mut ang) in q.iter_mut(w) {
        if *pid == id {
            if spin {
                ang.0 = bad;
            } else {
                v.0 = bad;
            }
        }
    }
    s.step().unwrap_err()
}

#[test]
fn non_finite_state_names_the_particle_and_step() {
    let e = poisoned_step(3, true, DVec3::new(f64::NAN, 0.0, 0.0));
    assert_eq!(e.kind, ErrorKind::NonFinite);
    assert!(e.message.contains("particle 1 at step 4"), "{}", e.message);
}

/// Claim: a non-finite value is caught before any kick too (the priming pass before the
/// first step, where the guard scans by itself instead of reading the kick's scan).
#[test]
fn non_finite_state_before_the_first_step_is_caught_by_the_priming_pass() {
    let e = poisoned_step(0, false, DVec3::new(0.0, f64::INFINITY, 0.0));
    assert_eq!(e.kind, ErrorKind::NonFinite);
    assert!(e.message.contains("particle 1 at step 0"), "{}", e.message);
}

#[test]
fn runaway_overlap_names_both_particles() {
    let mut s = sim(ContactParams::default(), 1e-5, DVec3::ZERO, 1);
    s.add_sphere(0, DVec3::ZERO, RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    s.add_sphere(0, DVec3::X * 0.5 * RADIUS, RADIUS, DENSITY, DVec3::ZERO)
        .unwrap();
    let e = s.step().unwrap_err();
    assert_eq!(e.kind, ErrorKind::ExcessiveOverlap);
    assert!(
        e.message.contains("particle 0 and particle 1"),
        "{}",
        e.message
    );
}

#[test]
fn bad_parameters_are_refused_before_anything_runs() {
    let mut s = sim(ContactParams::default(), 1e-5, DVec3::ZERO, 1);
    let e = s
        .add_sphere(0, DVec3::ZERO, -1e-3, DENSITY, DVec3::ZERO)
        .unwrap_err();
    assert!(e.message.contains("-0.001"), "{}", e.message);
    assert!(
        s.add_sphere(3, DVec3::ZERO, RADIUS, DENSITY, DVec3::ZERO)
            .is_err(),
        "unknown material"
    );
    let bad = ContactParams {
        rolling_friction: -0.05,
        ..Default::default()
    };
    let r = Simulation::new(SimulationConfig {
        materials: unjam::world::Materials::uniform("x", bad),
        ..Default::default()
    });
    assert!(r.err().unwrap().message.contains("μ_r = -0.05"));
    let r = Simulation::new(SimulationConfig {
        dt: -1.0,
        ..Default::default()
    });
    assert_eq!(r.err().unwrap().kind, ErrorKind::InvalidParameter);
}
