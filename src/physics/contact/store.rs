//! Contact storage: [`ContactStore`] holds the particle pairs of the neighbour list with their
//! history springs and this step's forces, in struct-of-arrays form indexed by pair;
//! [`WallContactStore`] does the same for particle–wall pairs.
//!
//! Written by the broadphase (pairs, history transfer) and by the contact system (history,
//! forces); read by observables.
//!
//! Pairs are keyed by the stable [`ParticleId`](crate::world::ParticleId)s of the two spheres,
//! oriented so that i has the smaller id: history is carried over every neighbour-list rebuild
//! by that key, so it survives removals and the row reshuffles they cause.

use bevy_ecs::prelude::*;
use glam::DVec3;

/// The per-step state of one contact: its history springs and this step's forces.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// Tangential history spring ξ_t, m (zero when not touching).
    pub tangential: DVec3,
    /// Rolling history spring ξ_r, m.
    pub rolling: DVec3,
    /// Signed normal force f_n this step, N; 0.0 when the pair does not touch.
    pub normal_force: f64,
    /// |F_t|² this step, N² (squared: the hot loop takes no root; observables do).
    pub tangential_force_sq: f64,
    /// Whether the pair overlapped this step.
    pub touching: bool,
}

/// Rows per block of the contact stage (fixed: the work split, and so every sum, is the same
/// for any thread count).
pub const BLOCK_ROWS: usize = 2048;

/// Particle–particle candidate pairs within the cut-off R_i + R_j + skin, with history.
///
/// Particles are sorted in cell order and cut into blocks of [`BLOCK_ROWS`] rows. Within the
/// pairs of each block (those whose i lies in it) come first the pairs whose j lies in the
/// same block, then those reaching into the previous block, the next block, and anything
/// farther (`block_pairs`). The contact stage adds forces straight into the particles, in two
/// parallel phases over even and odd blocks (each task owns blocks b and b + 1), then the far
/// pairs — no two tasks touch the same particle, and every particle sums its contacts in an
/// order fixed by the state alone, so the bits do not depend on the thread count.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactStore {
    /// Row of particle i (the smaller id) per pair.
    pub i: Vec<u32>,
    /// Row of particle j per pair.
    pub j: Vec<u32>,
    /// History and forces per pair.
    pub state: Vec<ContactState>,
    /// R_eff = R_i R_j/(R_i + R_j) per pair, m (radii never change: computed at the build).
    pub effective_radius: Vec<f64>,
    /// Particle id of each row when the list was built.
    pub ids: Vec<u32>,
    /// First row of each block, then the row count. Length blocks + 1.
    pub blocks: Vec<u32>,
    /// Per block: offsets of its [inner, to previous block, to next block, far] pairs and
    /// the end.
    pub block_pairs: Vec<[u32; 5]>,
    /// CSR by row of i: `owner_pairs[owner_start[r]..owner_start[r + 1]]` are the pairs with
    /// i = r (used to carry history over at the next build).
    pub owner_start: Vec<u32>,
    /// See `owner_start`.
    pub owner_pairs: Vec<u32>,
}

impl ContactStore {
    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True if there is no candidate pair.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Number of pairs touching this step.
    pub fn touching_count(&self) -> usize {
        self.state.iter().filter(|s| s.touching).count()
    }

    /// The (smaller id, larger id) key of pair `k`.
    pub fn key(&self, k: usize) -> (u32, u32) {
        (self.ids[self.i[k] as usize], self.ids[self.j[k] as usize])
    }
}

/// Particle–wall candidate pairs (distance below R + skin), grouped by particle row, with
/// history and this step's forces.
#[derive(Resource, Debug, Default, Clone)]
pub struct WallContactStore {
    /// CSR offsets per particle row. Length rows + 1.
    pub row_start: Vec<u32>,
    /// Particle row per pair.
    pub row: Vec<u32>,
    /// Wall index per pair.
    pub wall: Vec<u16>,
    /// History and forces per pair.
    pub state: Vec<ContactState>,
}

impl WallContactStore {
    /// Number of candidate particle–wall pairs.
    pub fn len(&self) -> usize {
        self.wall.len()
    }

    /// True if there is none.
    pub fn is_empty(&self) -> bool {
        self.wall.is_empty()
    }
}
