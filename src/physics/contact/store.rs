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
use serde::{Deserialize, Serialize};

use crate::io::memory::held;

/// The per-step state of one contact: its history springs and this step's forces — exactly
/// one 64-byte cache line. Whether it touches is kept apart (`ContactStore::touching`), so
/// that the contact test of a pair that does not touch never loads this line.
///
/// Every law keeps this one size, the rolling spring included (zero where the laws do not
/// roll; the twist spring, rarer, has an array of its own). A store sized by the laws — a
/// 40-byte state and the rolling springs in an array of their own, kept only where the laws
/// roll (`benches/ablations/rolling-history-apart.patch`) — was measured side by side on the
/// 30 000-sphere packings: 2–4 % faster for the laws without rolling resistance on one
/// thread and no faster on two, but 2.5–5 % slower for the paper's law, whose state then
/// spans two streams (`benches/README.md`, 2026-12-24).
#[derive(Debug, Default, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct ContactState {
    /// Tangential history spring ξ_t, m (zero when not touching).
    pub tangential: DVec3,
    /// Rolling history spring ξ_r, m.
    pub rolling: DVec3,
    /// Signed normal force f_n this step, N; 0.0 when the pair does not touch.
    pub normal_force: f64,
    /// |F_t|² this step, N² (squared: the hot loop takes no root; observables do).
    pub tangential_force_sq: f64,
}

/// One contact as a checkpoint stores it: its [`ContactState`], whether it touched, and its
/// twist spring (since checkpoint version 8; a checkpoint of another version is refused, see
/// `run::checkpoint::CHECKPOINT_VERSION`).
#[derive(Debug, Default, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactRecord {
    /// Tangential history spring ξ_t, m.
    pub tangential: DVec3,
    /// Rolling history spring ξ_r, m.
    pub rolling: DVec3,
    /// Signed normal force f_n, N.
    pub normal_force: f64,
    /// |F_t|², N².
    pub tangential_force_sq: f64,
    /// Whether the pair overlapped at that step.
    pub touching: bool,
    /// Twist spring ξ_o, m (0 in runs without a twisting law).
    pub twist: f64,
}

impl ContactRecord {
    /// The record of a contact in state `s` with twist spring `twist`, touching or not.
    pub fn new(s: ContactState, twist: f64, touching: bool) -> Self {
        Self {
            tangential: s.tangential,
            rolling: s.rolling,
            normal_force: s.normal_force,
            tangential_force_sq: s.tangential_force_sq,
            touching,
            twist,
        }
    }

    /// The state part.
    pub fn state(&self) -> ContactState {
        ContactState {
            tangential: self.tangential,
            rolling: self.rolling,
            normal_force: self.normal_force,
            tangential_force_sq: self.tangential_force_sq,
        }
    }
}

/// The twist springs of restored `records`: empty when none is wound (the next rebuild sizes
/// the array for the run's laws).
fn history_twist<'a>(records: impl Iterator<Item = &'a ContactRecord> + Clone) -> Vec<f64> {
    if records.clone().all(|r| r.twist == 0.0) {
        Vec::new()
    } else {
        records.map(|r| r.twist).collect()
    }
}

fn touching_states<'a>(
    state: &'a [ContactState],
    touching: &'a [bool],
) -> impl Iterator<Item = (usize, &'a ContactState)> {
    state
        .iter()
        .zip(touching)
        .enumerate()
        .filter(|(_, (_, t))| **t)
        .map(|(k, (s, _))| (k, s))
}

/// Most rows per block of the contact stage, unless two layers of cells hold more. The
/// broadphase picks the block size from the state alone (see `NeighborList::block_rows`): the
/// work split, and so every sum, is the same for any thread count.
pub const BLOCK_ROWS: usize = 2048;

/// Particle–particle candidate pairs within the cut-off R_i + R_j + skin, with history.
///
/// Particles are sorted in cell order and cut into blocks of at most [`BLOCK_ROWS`] rows (or
/// two layers of cells, where those hold more). Within the pairs of each block (those whose i
/// lies in it) come first the pairs whose j lies in the same block, then those reaching into the previous block, the next block, and anything
/// farther (`block_pairs`). The contact stage adds forces straight into the particles, one task
/// per block (each owns blocks b and b + 1; an odd task waits for its two even neighbours),
/// then the far pairs — no two running tasks touch the same particle, and every particle sums
/// its contacts in an order fixed by the state alone, so the bits do not depend on the thread
/// count.
#[derive(Resource, Debug, Default, Clone)]
pub struct ContactStore {
    /// Row of particle i (the smaller id) per pair.
    pub(crate) i: Vec<u32>,
    /// Row of particle j per pair.
    pub(crate) j: Vec<u32>,
    /// History and forces per pair.
    pub(crate) state: Vec<ContactState>,
    /// Whether each pair overlapped this step.
    pub(crate) touching: Vec<bool>,
    /// Twist spring ξ_o per pair, m: as long as `state` in a run with a twisting law, empty
    /// otherwise (so the paper's law carries no twist).
    pub(crate) twist: Vec<f64>,
    /// R_eff = R_i R_j/(R_i + R_j) per pair, m (radii never change: computed at the build).
    pub(crate) effective_radius: Vec<f64>,
    /// Particle id of each row when the list was built.
    pub(crate) ids: Vec<u32>,
    /// First row of each block, then the row count. Length blocks + 1.
    pub(crate) blocks: Vec<u32>,
    /// Per block: offsets of its [inner, to previous block, to next block, far] pairs and
    /// the end.
    pub(crate) block_pairs: Vec<[u32; 5]>,
    /// CSR by row of i: `owner_pairs[owner_start[r]..owner_start[r + 1]]` are the pairs with
    /// i = r (used to carry history over at the next build).
    pub(crate) owner_start: Vec<u32>,
    /// See `owner_start`.
    pub(crate) owner_pairs: Vec<u32>,
    /// The force on i of each pair at a step whose forces are recorded ([`ForceRecording`]),
    /// N (zero for a pair that does not touch); empty at every other step.
    pub(crate) force: Vec<DVec3>,
}

/// The steps after which the contact stage records the force vector of every particle pair
/// (the store's `force`), for an observable that needs more than the magnitudes the
/// history keeps (the coarse-grained contact stress). A step the trigger fires at (the count
/// after it) records; no other step pays for it. Recording changes no result.
#[derive(Resource, Debug, Default, Clone, Copy, PartialEq)]
pub struct ForceRecording(pub crate::trigger::Periodic);

impl ContactStore {
    /// Heap bytes held: (history and forces, the pair lists and their indices), for the
    /// memory budget of `unjam bench`.
    pub fn heap_bytes(&self) -> (usize, usize) {
        let history = held(&self.state) + held(&self.twist) + held(&self.force);
        let lists = held(&self.i)
            + held(&self.j)
            + held(&self.touching)
            + held(&self.effective_radius)
            + held(&self.ids)
            + held(&self.blocks)
            + held(&self.block_pairs)
            + held(&self.owner_start)
            + held(&self.owner_pairs);
        (history, lists)
    }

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

    /// (pair index, state) of every pair touching this step.
    pub fn touching_states(&self) -> impl Iterator<Item = (usize, &ContactState)> {
        touching_states(&self.state, &self.touching)
    }

    /// Whether the lists were built for the `rows` particle rows there are now (false before
    /// the first force pass and between a removal or insertion and the next rebuild).
    pub fn is_built_for(&self, rows: usize) -> bool {
        self.ids.len() == rows
    }

    /// The particle id of each row when the lists were built.
    pub fn row_ids(&self) -> &[u32] {
        &self.ids
    }

    /// The particle rows (i, j) of pair `k`.
    pub fn rows(&self, k: usize) -> (u32, u32) {
        (self.i[k], self.j[k])
    }

    /// The history and forces of pair `k`.
    pub fn state(&self, k: usize) -> &ContactState {
        &self.state[k]
    }

    /// Whether pair `k` touched this step.
    pub fn is_touching(&self, k: usize) -> bool {
        self.touching[k]
    }

    /// The twist spring ξ_o of pair `k`, m (0 in a run without a twisting law).
    pub fn twist(&self, k: usize) -> f64 {
        self.twist.get(k).copied().unwrap_or(0.0)
    }

    /// R_eff of pair `k`, m.
    pub fn effective_radius(&self, k: usize) -> f64 {
        self.effective_radius[k]
    }

    /// (row i, row j, state) of every pair touching this step.
    pub fn touching_pairs(&self) -> impl Iterator<Item = (u32, u32, &ContactState)> {
        self.touching_states()
            .map(|(k, s)| (self.i[k], self.j[k], s))
    }

    /// The (smaller id, larger id) key of pair `k`.
    pub fn key(&self, k: usize) -> (u32, u32) {
        (self.ids[self.i[k] as usize], self.ids[self.j[k] as usize])
    }

    /// A store that holds only history, to be carried into the lists by the next rebuild:
    /// `row_ids[r]` is the id of particle row r, `pairs` the (row i, row j, record) triples.
    /// Used to restore a checkpoint; the broadphase must rebuild before the next force pass.
    pub fn from_history(row_ids: Vec<u32>, pairs: &[(u32, u32, ContactRecord)]) -> Self {
        let n = row_ids.len();
        let mut owner_start = vec![0u32; n + 1];
        for p in pairs {
            owner_start[p.0 as usize + 1] += 1;
        }
        for r in 0..n {
            owner_start[r + 1] += owner_start[r];
        }
        let mut fill = owner_start.clone();
        let mut owner_pairs = vec![0u32; pairs.len()];
        for (k, p) in pairs.iter().enumerate() {
            owner_pairs[fill[p.0 as usize] as usize] = k as u32;
            fill[p.0 as usize] += 1;
        }
        Self {
            i: pairs.iter().map(|p| p.0).collect(),
            j: pairs.iter().map(|p| p.1).collect(),
            state: pairs.iter().map(|p| p.2.state()).collect(),
            touching: pairs.iter().map(|p| p.2.touching).collect(),
            twist: history_twist(pairs.iter().map(|p| &p.2)),
            ids: row_ids,
            owner_start,
            owner_pairs,
            ..Default::default()
        }
    }
}

/// The facet of a wall pair whose wall is not a mesh.
pub const NO_FACET: u32 = u32::MAX;

/// Particle–wall candidate pairs (distance below R + skin), grouped by particle row, with
/// history and this step's forces.
#[derive(Resource, Debug, Default, Clone)]
pub struct WallContactStore {
    /// CSR offsets per particle row. Length rows + 1.
    pub(crate) row_start: Vec<u32>,
    /// Particle row per pair.
    pub(crate) row: Vec<u32>,
    /// Wall index per pair.
    pub(crate) wall: Vec<u16>,
    /// The triangle of a mesh wall's pair, [`NO_FACET`] for the other walls. A mesh's pairs
    /// of one sphere follow each other in ascending triangle order.
    pub(crate) facet: Vec<u32>,
    /// History and forces per pair.
    pub(crate) state: Vec<ContactState>,
    /// Whether each pair overlapped this step.
    pub(crate) touching: Vec<bool>,
    /// Twist spring ξ_o per pair, m (empty in a run without a twisting law).
    pub(crate) twist: Vec<f64>,
    /// Force and torque each pair put on its particle this step (zero when not touching):
    /// the walls' loads are summed from these. Rewritten every step, so not history.
    pub(crate) load: Vec<WallLoad>,
}

/// The force (N) and torque (N m) of one sphere–wall contact on its sphere, this step.
#[derive(Debug, Default, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallLoad {
    /// Force on the sphere, N.
    pub force: glam::DVec3,
    /// Torque on the sphere about its centre, N m.
    pub torque: glam::DVec3,
}

impl WallContactStore {
    /// Heap bytes held (history, loads and the pair lists), for the memory budget of
    /// `unjam bench`.
    pub fn heap_bytes(&self) -> usize {
        held(&self.row_start)
            + held(&self.row)
            + held(&self.wall)
            + held(&self.facet)
            + held(&self.state)
            + held(&self.touching)
            + held(&self.twist)
            + held(&self.load)
    }

    /// Number of candidate particle–wall pairs.
    pub fn len(&self) -> usize {
        self.wall.len()
    }

    /// True if there is none.
    pub fn is_empty(&self) -> bool {
        self.wall.is_empty()
    }

    /// (pair index, state) of every particle–wall pair touching this step.
    pub fn touching_states(&self) -> impl Iterator<Item = (usize, &ContactState)> {
        touching_states(&self.state, &self.touching)
    }

    /// Number of particle–wall pairs touching this step.
    pub fn touching_count(&self) -> usize {
        self.touching.iter().filter(|&&t| t).count()
    }

    /// The wall pairs of particle row `r`.
    pub fn pairs_of_row(&self, r: usize) -> std::ops::Range<usize> {
        self.row_start[r] as usize..self.row_start[r + 1] as usize
    }

    /// Particle row of pair `k`.
    pub fn row(&self, k: usize) -> u32 {
        self.row[k]
    }

    /// Wall index of pair `k`.
    pub fn wall(&self, k: usize) -> u16 {
        self.wall[k]
    }

    /// The mesh triangle of pair `k` ([`NO_FACET`] for a wall that is not a mesh).
    pub fn facet(&self, k: usize) -> u32 {
        self.facet.get(k).copied().unwrap_or(NO_FACET)
    }

    /// (gap, outward unit vector) of pair `k`'s sphere centred at `x` against its wall
    /// (`walls` by index): against its triangle for a mesh wall, as
    /// [`Wall::nearest`](crate::world::Wall::nearest) for the others.
    pub fn surface_gap(
        &self,
        k: usize,
        walls: &[crate::world::Wall],
        x: glam::DVec3,
    ) -> (f64, glam::DVec3) {
        let wall = &walls[self.wall[k] as usize];
        match (self.facet(k), wall.mesh()) {
            (f, Some(mesh)) if f != NO_FACET => {
                let (d, n, _) = wall.facet_gap(&mesh, f, x);
                (d, n)
            }
            _ => wall.nearest(x),
        }
    }

    /// The history and forces of pair `k`.
    pub fn state(&self, k: usize) -> &ContactState {
        &self.state[k]
    }

    /// Whether pair `k` touched this step.
    pub fn is_touching(&self, k: usize) -> bool {
        self.touching[k]
    }

    /// The twist spring ξ_o of pair `k`, m (0 in a run without a twisting law).
    pub fn twist(&self, k: usize) -> f64 {
        self.twist.get(k).copied().unwrap_or(0.0)
    }

    /// The force and torque pair `k` put on its sphere this step (zero before the first
    /// contact evaluation after a rebuild or a restore).
    pub fn load(&self, k: usize) -> WallLoad {
        self.load.get(k).copied().unwrap_or_default()
    }

    /// The history-only counterpart of [`ContactStore::from_history`]: `pairs` are
    /// (particle row, wall index, mesh triangle or [`NO_FACET`], record), sorted by row, then
    /// wall, then triangle; `rows` is the number of particle rows.
    pub fn from_history(rows: usize, pairs: &[(u32, u16, u32, ContactRecord)]) -> Self {
        let mut row_start = vec![0u32; rows + 1];
        for p in pairs {
            row_start[p.0 as usize + 1] += 1;
        }
        for r in 0..rows {
            row_start[r + 1] += row_start[r];
        }
        Self {
            row_start,
            row: pairs.iter().map(|p| p.0).collect(),
            wall: pairs.iter().map(|p| p.1).collect(),
            facet: pairs.iter().map(|p| p.2).collect(),
            state: pairs.iter().map(|p| p.3.state()).collect(),
            touching: pairs.iter().map(|p| p.3.touching).collect(),
            twist: history_twist(pairs.iter().map(|p| &p.3)),
            load: Vec::new(),
        }
    }
}
