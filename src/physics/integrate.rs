//! Integration stages (velocity Verlet) and the finite-state guard. Reads forces, torques,
//! masses and inertias; writes positions, velocities, angular velocities, the clock and the
//! finite-state scan of [`StepDiagnostics`] (done by the second half-kick, read by the guard);
//! moves the walls that move ([`move_walls`]).
//!
//! Step n → n+1: v ← v + F/m Δt/2, ω ← ω + T/I Δt/2, x ← x + v Δt ([`kick_and_drift`]);
//! forces at the new positions; v ← v + F/m Δt/2, ω ← ω + T/I Δt/2 ([`kick`]). Second order and
//! symplectic for conservative forces; velocity-dependent contact forces see the half-step
//! velocity, as in LAMMPS `fix nve/sphere`. Spheres: I = 2/5 m R², so ω needs no rotation
//! matrix.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::error::{ErrorKind, UnjamError};
use crate::physics::broadphase::ROW_CHUNK;
use crate::physics::contact::WallContactStore;
use crate::world::{
    AngularVelocity, Fault, FiniteScan, Fixed, Force, Guards, Inertia, Mass, Particle, ParticleId,
    Position, SimClock, StepDiagnostics, Threads, Torque, Velocity, Wall, WallIndex,
};

const CHUNK: usize = ROW_CHUNK * 4;

/// The columns one half-kick reads for a chunk of particles.
struct Loads<'a> {
    f: &'a [Force],
    t: &'a [Torque],
    m: &'a [Mass],
    i: &'a [Inertia],
    fixed: &'a [Fixed],
}

/// v += F/m · h, ω += T/I · h for one chunk of particles (h = Δt/2); a [`Fixed`] sphere gets
/// h = 0, so it keeps v = ω = 0 (a free sphere's factor is bit for bit h/m, as before there
/// were fixed spheres). Its drift x += v Δt then leaves x unchanged.
#[inline]
fn half_kick(v: &mut [Velocity], w: &mut [AngularVelocity], l: &Loads, h: f64) {
    for k in 0..v.len() {
        let h = if l.fixed[k].0 { 0.0 } else { h };
        v[k].0 += l.f[k].0 * (h / l.m[k].0);
        w[k].0 += l.t[k].0 * (h / l.i[k].0);
    }
}

/// System: first half-kick and drift of velocity Verlet.
#[allow(clippy::type_complexity)]
pub fn kick_and_drift(
    mut particles: Query<
        (
            &mut Position,
            &mut Velocity,
            &mut AngularVelocity,
            &Force,
            &Torque,
            &Mass,
            &Inertia,
            &Fixed,
        ),
        With<Particle>,
    >,
    clock: Res<SimClock>,
    threads: Res<Threads>,
) {
    let dt = clock.dt;
    let half = 0.5 * dt;
    let Ok(iter) = particles.contiguous_iter_mut() else {
        return;
    };
    for (mut x, mut v, mut w, f, t, m, i, fixed) in iter {
        let (x, v, w) = (
            x.bypass_change_detection(),
            v.bypass_change_detection(),
            w.bypass_change_detection(),
        );
        threads.0.install(|| {
            (
                x.par_chunks_mut(CHUNK),
                v.par_chunks_mut(CHUNK),
                w.par_chunks_mut(CHUNK),
                f.par_chunks(CHUNK),
                t.par_chunks(CHUNK),
                m.par_chunks(CHUNK),
                i.par_chunks(CHUNK),
                fixed.par_chunks(CHUNK),
            )
                .into_par_iter()
                .for_each(|(x, v, w, f, t, m, i, fixed)| {
                    half_kick(v, w, &Loads { f, t, m, i, fixed }, half);
                    for (x, v) in x.iter_mut().zip(v.iter()) {
                        x.0 += v.0 * dt;
                    }
                });
        });
    }
}

/// The first row of a chunk whose x, v or ω is not finite.
#[inline]
fn first_non_finite(x: &[Position], v: &[Velocity], w: &[AngularVelocity]) -> Option<usize> {
    // Branch-free over the chunk; the search runs only in a chunk that has a bad row.
    let all = x.iter().zip(v).zip(w).fold(true, |ok, ((x, v), w)| {
        ok & x.0.is_finite() & v.0.is_finite() & w.0.is_finite()
    });
    if all {
        return None;
    }
    (0..x.len()).find(|&k| !(x[k].0.is_finite() && v[k].0.is_finite() && w[k].0.is_finite()))
}

/// System: second half-kick of velocity Verlet. It also scans the state it leaves for
/// non-finite values, chunk by chunk while the chunk is in cache, and records the outcome in
/// [`StepDiagnostics::finite_scan`] for [`check_finite_state`] (saving that guard a pass over
/// x, v and ω every step).
#[allow(clippy::type_complexity)]
pub fn kick(
    mut particles: Query<
        (
            &Position,
            &mut Velocity,
            &mut AngularVelocity,
            &Force,
            &Torque,
            &Mass,
            &Inertia,
            &Fixed,
        ),
        With<Particle>,
    >,
    clock: Res<SimClock>,
    threads: Res<Threads>,
    mut diagnostics: ResMut<StepDiagnostics>,
) {
    let half = 0.5 * clock.dt;
    let Ok(iter) = particles.contiguous_iter_mut() else {
        return;
    };
    let mut scan = FiniteScan::AllFinite;
    let mut offset = 0;
    for (x, mut v, mut w, f, t, m, i, fixed) in iter {
        let (v, w) = (v.bypass_change_detection(), w.bypass_change_detection());
        let bad = threads.0.install(|| {
            (
                x.par_chunks(CHUNK),
                v.par_chunks_mut(CHUNK),
                w.par_chunks_mut(CHUNK),
                f.par_chunks(CHUNK),
                t.par_chunks(CHUNK),
                m.par_chunks(CHUNK),
                i.par_chunks(CHUNK),
                fixed.par_chunks(CHUNK),
            )
                .into_par_iter()
                .enumerate()
                .filter_map(|(c, (x, v, w, f, t, m, i, fixed))| {
                    half_kick(v, w, &Loads { f, t, m, i, fixed }, half);
                    first_non_finite(x, v, w).map(|k| c * CHUNK + k)
                })
                .min()
        });
        if let (FiniteScan::AllFinite, Some(k)) = (scan, bad) {
            scan = FiniteScan::FirstBad((offset + k) as u32);
        }
        offset += x.len();
    }
    diagnostics.finite_scan = scan;
}

/// System: moves the walls that move, with the particles' drift: each wall's point by
/// v_w Δt, and a slot's hole by its spin ([`Wall::advance`]). A wall at rest is not touched.
pub fn move_walls(mut walls: Query<&mut Wall>, clock: Res<SimClock>) {
    for mut w in &mut walls {
        if w.moves() {
            w.advance(clock.dt);
        }
    }
}

/// System: after the force pass, sets each servo wall's velocity along its normal from the
/// normal load the spheres put on it this step ([`Servo`](crate::world::wall::Servo)). Runs
/// at the end of the step, so the velocity a checkpoint stores is the one the next step uses.
pub fn steer_servo_walls(mut walls: Query<(&mut Wall, &WallIndex)>, store: Res<WallContactStore>) {
    for (mut w, index) in &mut walls {
        let Some(servo) = w.servo else { continue };
        let n = w.normal;
        let load: f64 = (0..store.len())
            .filter(|&k| store.wall(k) == index.0)
            .map(|k| store.load(k).force.dot(n))
            .sum();
        w.velocity = servo.speed(load) * n;
    }
}

/// System: advances the clock by one step.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.step += 1;
    clock.time = clock.step as f64 * clock.dt;
}

/// System: stops the run (through [`Fault`]) when a position, velocity or angular velocity is
/// not finite, or when the deepest overlap of the step exceeds [`Guards::max_overlap_fraction`].
/// The message names the particle id(s), the step and the values.
#[allow(clippy::type_complexity)]
pub fn check_finite_state(
    particles: Query<(&Position, &Velocity, &AngularVelocity, &ParticleId), With<Particle>>,
    mut diagnostics: ResMut<StepDiagnostics>,
    guards: Res<Guards>,
    clock: Res<SimClock>,
    threads: Res<Threads>,
    mut fault: ResMut<Fault>,
) {
    // The kick's scan holds for this step only: taken here, so that a later pass without a
    // kick (the priming pass) scans by itself whatever ran before it.
    let finite_scan = std::mem::take(&mut diagnostics.finite_scan);
    if fault.0.is_some() {
        return;
    }
    let Ok(iter) = particles.contiguous_iter() else {
        return;
    };
    let mut offset = 0;
    for (x, v, w, id) in iter {
        let bad = match finite_scan {
            // The kick scanned this step: nothing to do, or the row it found.
            FiniteScan::AllFinite => None,
            FiniteScan::FirstBad(row) => {
                (row as usize).checked_sub(offset).filter(|&k| k < x.len())
            }
            // No kick this step (the priming pass): scan here, in fixed chunks (a
            // per-element parallel search would synchronise on every element).
            FiniteScan::NotScanned => threads.0.install(|| {
                x.par_chunks(CHUNK)
                    .zip(v.par_chunks(CHUNK))
                    .zip(w.par_chunks(CHUNK))
                    .enumerate()
                    .filter_map(|(c, ((x, v), w))| first_non_finite(x, v, w).map(|k| c * CHUNK + k))
                    .min()
            }),
        };
        offset += x.len();
        if let Some(k) = bad {
            fault.0 = Some(UnjamError::new(
                ErrorKind::NonFinite,
                format!(
                    "non-finite state of particle {} at step {} (t = {:.6e} s): x = {} m, \
                     v = {} m/s, ω = {} rad/s",
                    id[k].0,
                    clock.step,
                    clock.time,
                    crate::units::fmt_vec(x[k].0),
                    crate::units::fmt_vec(v[k].0),
                    crate::units::fmt_vec(w[k].0)
                ),
            ));
            return;
        }
    }
    if diagnostics.max_overlap_fraction > guards.max_overlap_fraction {
        let (a, b) = diagnostics.max_overlap_pair;
        let partner = if b == u32::MAX {
            "a wall".to_string()
        } else {
            format!("particle {b}")
        };
        fault.0 = Some(UnjamError::new(
            ErrorKind::ExcessiveOverlap,
            format!(
                "runaway overlap at step {} (t = {:.6e} s): particle {a} and {partner} overlap by \
                 {:.3} of the radius, above the limit {:.3} (time step too large, stiffness too \
                 low, a load too large for it, such as a gravity or a wall speed far above the \
                 intended, or particles placed inside each other)",
                clock.step,
                clock.time,
                diagnostics.max_overlap_fraction,
                guards.max_overlap_fraction
            ),
        ));
    }
}
