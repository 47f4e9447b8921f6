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

/// Particle–particle candidate pairs within the cut-off R_i + R_j + skin, with history.
///
/// Pairs are grouped by the row of i (`row_start` is the CSR offset per row), in an order that
/// depends only on the state, never on the thread count. The contact stage works on fixed
/// chunks of [`PAIR_CHUNK`] pairs; each chunk adds its forces into its own small buffer that
/// covers the rows its pairs touch (`windows`), and each particle then sums the buffers that
/// cover it in chunk order — no atomics, no races, the same bits for any thread count.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactStore {
    /// Row of particle i (the smaller id) per pair.
    pub i: Vec<u32>,
    /// Row of particle j per pair.
    pub j: Vec<u32>,
    /// CSR offsets: pairs `row_start[r]..row_start[r + 1]` have i = r. Length rows + 1.
    pub row_start: Vec<u32>,
    /// Particle id of each row when the list was built.
    pub ids: Vec<u32>,
    /// Tangential history spring ξ_t per pair, m (zero when not touching).
    pub tangential: Vec<DVec3>,
    /// Rolling history spring ξ_r per pair, m.
    pub rolling: Vec<DVec3>,
    /// Signed normal force f_n this step, N; 0.0 when the pair does not touch.
    pub normal_force: Vec<f64>,
    /// Squared magnitude of the tangential force |F_t|² this step, N².
    pub tangential_force_sq: Vec<f64>,
    /// R_eff = R_i R_j/(R_i + R_j) per pair, m (radii never change: computed at the build).
    pub effective_radius: Vec<f64>,
    /// Whether the pair overlapped this step.
    pub touching: Vec<bool>,
    /// Per pair chunk: the lowest and highest row its pairs touch.
    pub windows: Vec<(u32, u32)>,
    /// Per pair chunk: force and torque added to each row of its window this step.
    pub scratch: Vec<Vec<(DVec3, DVec3)>>,
    /// CSR offsets into `sources` per chunk of `ROW_CHUNK` rows.
    pub source_start: Vec<u32>,
    /// Pair chunks whose window overlaps each row chunk, in chunk order.
    pub sources: Vec<u32>,
}

/// Pairs per parallel work item (fixed: results do not depend on the thread count).
pub const PAIR_CHUNK: usize = 2048;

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
        self.touching.iter().filter(|&&t| t).count()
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
    /// Tangential history spring per pair, m.
    pub tangential: Vec<DVec3>,
    /// Rolling history spring per pair, m.
    pub rolling: Vec<DVec3>,
    /// Signed normal force this step, N (0.0 when not touching).
    pub normal_force: Vec<f64>,
    /// |F_t|² this step, N².
    pub tangential_force_sq: Vec<f64>,
    /// Whether the pair touched this step.
    pub touching: Vec<bool>,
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
