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
/// depends only on the state, never on the thread count. For each row, `partner_start` /
/// `partner_pairs` list the pairs in which that row is j, so forces are summed per particle in
/// a fixed order.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactStore {
    /// Row of particle i (the smaller id) per pair.
    pub i: Vec<u32>,
    /// Row of particle j per pair.
    pub j: Vec<u32>,
    /// CSR offsets: pairs `row_start[r]..row_start[r + 1]` have i = r. Length rows + 1.
    pub row_start: Vec<u32>,
    /// CSR offsets into `partner_pairs` of the pairs whose j is a row. Length rows + 1.
    pub partner_start: Vec<u32>,
    /// Pair indices grouped by the row of j.
    pub partner_pairs: Vec<u32>,
    /// Particle id of each row when the list was built.
    pub ids: Vec<u32>,
    /// Tangential history spring ξ_t per pair, m (zero when not touching).
    pub tangential: Vec<DVec3>,
    /// Rolling history spring ξ_r per pair, m.
    pub rolling: Vec<DVec3>,
    /// Force on i this step, N (zero when not touching).
    pub force: Vec<DVec3>,
    /// Torque on i this step, N m.
    pub torque_i: Vec<DVec3>,
    /// Torque on j this step, N m.
    pub torque_j: Vec<DVec3>,
    /// Signed normal force f_n this step, N; exactly 0.0 when the pair does not touch.
    pub normal_force: Vec<f64>,
    /// Whether the pair overlapped this step.
    pub touching: Vec<bool>,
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
    /// Force on the particle this step, N.
    pub force: Vec<DVec3>,
    /// Torque on the particle this step, N m.
    pub torque: Vec<DVec3>,
    /// Signed normal force this step, N (0.0 when not touching).
    pub normal_force: Vec<f64>,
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
