//! Run-wide resources: the clock, gravity, the thread pool, the guard thresholds and the fault
//! slot through which a system stops the run.

use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::UnjamError;

/// The fixed-step clock.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimClock {
    /// Time step Δt, s.
    pub dt: f64,
    /// Physical time t, s.
    pub time: f64,
    /// Steps completed.
    pub step: u64,
    /// Δt used to advance history springs. Equal to `dt`, except 0 during the force pass that
    /// primes the very first half-kick (so that priming does not advance history).
    pub history_dt: f64,
}

impl SimClock {
    /// A clock at t = 0 with step `dt`.
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            time: 0.0,
            step: 0,
            history_dt: dt,
        }
    }
}

/// Uniform gravitational acceleration g, m/s² (the paper: (0, 0, −9.81)).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gravity(pub DVec3);

/// The rayon pool the hot systems run on (sized by the user; bevy's own pools stay unused so
/// that the two never oversubscribe the cores).
#[derive(Resource, Clone)]
pub struct Threads(pub Arc<rayon::ThreadPool>);

impl Threads {
    /// A pool of `n` threads (`n` ≥ 1).
    pub fn new(n: usize) -> Result<Self, UnjamError> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .thread_name(|i| format!("unjam-{i}"))
            .build()
            .map(|p| Self(Arc::new(p)))
            .map_err(|e| UnjamError::invalid(format!("cannot start {n} threads: {e}")))
    }

    /// Number of threads.
    pub fn count(&self) -> usize {
        self.0.current_num_threads()
    }
}

/// Thresholds of the per-step guards.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Guards {
    /// Largest allowed overlap as a fraction of the smaller radius of a pair (default 0.25).
    pub max_overlap_fraction: f64,
}

impl Default for Guards {
    fn default() -> Self {
        Self {
            max_overlap_fraction: 0.25,
        }
    }
}

/// Set by a system that found the state unusable; the run loop stops at the end of the step
/// and reports it.
#[derive(Resource, Debug, Default, Clone)]
pub struct Fault(pub Option<UnjamError>);

/// What the contact stage saw this step, for the guards and for reports.
#[derive(Resource, Debug, Default, Clone, Copy, PartialEq)]
pub struct StepDiagnostics {
    /// Largest δ / min(R_i, R_j) over particle pairs and δ / R over wall contacts.
    pub max_overlap_fraction: f64,
    /// Particle ids of the pair with that overlap (the second is `u32::MAX` for a wall).
    pub max_overlap_pair: (u32, u32),
    /// What the second half-kick found scanning positions, velocities and angular
    /// velocities for non-finite values (the scan is done there, while the data is in cache);
    /// the finite-state guard takes it (leaving `NotScanned`).
    pub finite_scan: FiniteScan,
}

/// The outcome of the finite-state scan of one step.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub enum FiniteScan {
    /// Not scanned this step (the guard scans by itself).
    #[default]
    NotScanned,
    /// Every x, v and ω is finite.
    AllFinite,
    /// The first row with a non-finite x, v or ω.
    FirstBad(u32),
}
