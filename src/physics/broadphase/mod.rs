//! Neighbour search (broadphase): a cell list with a Verlet skin. Reads positions, radii, ids,
//! walls and the periodic box; writes the candidate pairs of [`ContactStore`](crate::physics::contact::ContactStore) and
//! [`WallContactStore`](crate::physics::contact::WallContactStore) and moves each surviving pair's history into the new lists.
//!
//! The list is rebuilt only when the largest displacement since the last build exceeds half
//! the skin (then no pair can have closed the gap R_i + R_j + skin without being listed), or
//! when particles were added or removed. In a shearing box the images across the gradient's
//! wrap also move by the change of the offset δ and of the extent L_g, so there the bound is
//! 2 max |Δx| + |Δδ| + |ΔL_g| ≤ skin. This file holds the Verlet bookkeeping and the
//! system; `cells.rs` the grid and its half stencil, `pairs.rs` the pair lists and the
//! history carry-over.
//!
//! A list may be built as a [`Window`] of a larger system's rows: over that system's grid and
//! blocks, so that a domain of a decomposed run sums its own rows' contacts as the whole
//! system does (docs/scaling.md).

mod cells;
mod pairs;

pub(crate) use pairs::rebuild;

use bevy_ecs::prelude::*;
use glam::DVec3;
use rayon::prelude::*;

use crate::error::{ErrorKind, UnjamError};
use crate::physics::params::{Boundaries, ContactLists, StepContext};
use crate::world::{
    AngularVelocity, Fixed, Force, Inertia, Mass, MaterialId, Particle, ParticleId, PeriodicBox,
    Position, Radius, Threads, Torque, Velocity, Wall, WallIndex,
};
use cells::Grid;

/// Fewest rows per block of the contact stage (see `NeighborList::block_rows`).
pub const MIN_BLOCK_ROWS: usize = 256;

/// Rows per parallel work item. Fixed, so the work split (and every result) is the same for
/// any thread count.
pub const ROW_CHUNK: usize = 1024;

/// The order in which the cell grid stores its axes, fastest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CellOrder {
    /// The axis with the fewest cells fastest and the one with the most slowest (ties in x,
    /// y, z order): the thinnest layers of cells the box allows (see `cells.rs`).
    #[default]
    FewestFastest,
    /// x fastest, z slowest, whatever the box (the order before 2026-12-25; `unjam bench
    /// --variants cells=xyz` times it against the default).
    XyzAlways,
}

/// What the cell grid is built from: the bounding box of the particles' centres, the
/// largest radius and the particle count (which bounds the number of cells).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GridFrame {
    /// Lowest corner of the centres' bounding box, m.
    pub lo: DVec3,
    /// Highest corner, m.
    pub hi: DVec3,
    /// Largest radius, m.
    pub r_max: f64,
    /// Particles in the system.
    pub particles: usize,
}

/// A window of a larger system's rows: the list is built as that system's would be, over
/// its grid and its blocks, for the rows it holds. A domain of a decomposed run holds a
/// contiguous run of the system's rows (its own and its ghosts, in the system's row
/// order); built with the system's frame and block size and its first row's place, every
/// pair among its rows is listed in the system's order and falls in the system's block,
/// so each row whose partners are all held sums its contacts in the same order, and so to
/// the same bits, as in the whole system (docs/scaling.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// The system's grid frame.
    pub frame: GridFrame,
    /// The system's row of this list's row 0.
    pub first_row: usize,
    /// The system's rows per block of the contact stage.
    pub block_rows: usize,
}

/// Verlet-list bookkeeping and the cell-list scratch buffers.
#[derive(Resource, Debug, Clone)]
pub struct NeighborList {
    /// Verlet skin, m: pairs closer than R_i + R_j + reach + skin are listed.
    pub skin: f64,
    /// How far beyond contact a contact may act, m (0 unless a cohesion law reaches: JKR's
    /// neck, the linear adhesive's range). Set at each rebuild from the materials and the
    /// largest sphere.
    pub reach: f64,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    /// Rebuild at the next broadphase regardless of displacements.
    pub force_rebuild: bool,
    /// Rebuild at every step (a benchmark setting: it measures the rebuild itself; the
    /// results are those of the Verlet policy, since a list built every step holds every
    /// touching pair too, but the pair order, and so the round-off, differs).
    pub rebuild_every_step: bool,
    /// Permute particles into cell order at each rebuild (default: on; off only to measure
    /// what the ordering buys).
    pub sort_particles: bool,
    /// The order of the cells' axes in storage (default: the fewest cells fastest; the
    /// other only to measure what that order buys).
    pub cell_order: CellOrder,
    /// Build as a window of a larger system's rows (None: the rows are the whole system).
    pub window: Option<Window>,
    /// The frame of the last build.
    frame: GridFrame,
    /// The rows per block of the last build.
    block_rows: usize,
    reference: Vec<DVec3>,
    /// The walls (by index) as they were at the last build: a moving wall's surface must
    /// not travel more than half the skin between builds.
    wall_reference: Vec<Wall>,
    /// A shearing box's image offset δ and gradient extent L_g at the last build (the pairs
    /// across the gradient's wrap move apart by their changes as well).
    shear_reference: Option<(f64, f64)>,
    rows: usize,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_rows: Vec<u32>,
    grid: Grid,
}

impl NeighborList {
    /// A list with Verlet skin `skin` (m), to be built at the first step.
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            reach: 0.0,
            rebuilds: 0,
            force_rebuild: true,
            rebuild_every_step: false,
            sort_particles: true,
            cell_order: CellOrder::default(),
            window: None,
            frame: GridFrame::default(),
            block_rows: 0,
            reference: Vec::new(),
            wall_reference: Vec::new(),
            shear_reference: None,
            rows: 0,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_rows: Vec::new(),
            grid: Grid::default(),
        }
    }

    /// Heap bytes held by the Verlet reference positions and the cell grid, for the memory
    /// budget of `unjam bench`.
    pub fn heap_bytes(&self) -> usize {
        use crate::io::memory::held;
        held(&self.reference)
            + held(&self.wall_reference)
            + held(&self.cell_of)
            + held(&self.cell_start)
            + held(&self.cell_rows)
    }

    /// The grid frame of the last build (what a window of this system is built with).
    pub fn frame(&self) -> GridFrame {
        self.frame
    }

    /// The contact stage's rows per block at the last build.
    pub fn rows_per_block(&self) -> usize {
        self.block_rows
    }

    /// Largest displacement since the last build, m (0 before the first build).
    pub fn max_displacement(&self, positions: &[Position], threads: &Threads) -> f64 {
        if self.reference.len() != positions.len() {
            return f64::INFINITY;
        }
        threads.0.install(|| {
            positions
                .par_chunks(ROW_CHUNK * 4)
                .zip(self.reference.par_chunks(ROW_CHUNK * 4))
                .map(|(p, r)| {
                    p.iter()
                        .zip(r)
                        .map(|(p, r)| (p.0 - *r).length_squared())
                        .fold(0.0f64, f64::max)
                })
                .reduce(|| 0.0, f64::max)
                .sqrt()
        })
    }

    /// Whether a moving wall has travelled more than half the skin since the last build (or
    /// the walls changed): with the particles' half-skin bound, no sphere can then have
    /// reached a wall it is not listed against.
    fn walls_moved<'a>(&self, walls: impl Iterator<Item = (&'a Wall, &'a WallIndex)>) -> bool {
        let mut count = 0;
        let moved = walls.into_iter().any(|(w, i)| {
            count += 1;
            self.wall_reference.get(i.0 as usize).is_none_or(|w0| {
                w.active != w0.active || (w.moves() && w.displacement_since(w0) > 0.5 * self.skin)
            })
        });
        moved || count != self.wall_reference.len()
    }

    /// How far a shearing box's images have moved relative to the box since the last build,
    /// m: |Δδ| + |ΔL_g| (0 without shear; infinite when the box began to shear since).
    fn shear_travel(&self, periodic: Option<&PeriodicBox>) -> f64 {
        let now = periodic.and_then(Self::shear_of);
        match (now, self.shear_reference) {
            (None, None) => 0.0,
            (Some((d, l)), Some((d0, l0))) => {
                let lf = periodic.map_or(0.0, |p| p.shear.map_or(0.0, |s| p.length()[s.flow]));
                let dd = d - d0;
                (dd - lf * (dd / lf).round()).abs() + (l - l0).abs()
            }
            _ => f64::INFINITY,
        }
    }

    /// (δ, L_g) of a shearing box.
    fn shear_of(p: &PeriodicBox) -> Option<(f64, f64)> {
        p.shear.map(|s| (s.offset, p.length()[s.gradient]))
    }
}

/// Returns the only non-empty chunk of a contiguous query, `None` if there are no entities, or
/// a layout error if the particles are spread over several tables.
pub(crate) fn single_chunk<T>(
    iter: impl Iterator<Item = T>,
    len: impl Fn(&T) -> usize,
) -> Result<Option<T>, UnjamError> {
    let mut found = None;
    for chunk in iter {
        if len(&chunk) == 0 {
            continue;
        }
        if found.is_some() {
            return Err(UnjamError::new(
                ErrorKind::Layout,
                "particles are split over several ECS tables: every particle must carry exactly \
                 the ParticleBundle components (do not insert or remove components on particles)",
            ));
        }
        found = Some(chunk);
    }
    Ok(found)
}

/// System: rebuilds the neighbour lists when needed (see the module docs). At a rebuild the
/// particles' component values are first permuted into cell order (z, y, x), so that
/// neighbours sit in nearby rows and the contact loops stream through memory; entities keep
/// their place, the [`ParticleId`] moves with the data. Identify particles by id, not by
/// `Entity`.
#[allow(clippy::type_complexity)]
pub fn update_neighbor_list(
    mut list: ResMut<NeighborList>,
    contacts: ContactLists,
    mut removed: RemovedComponents<Particle>,
    mut particles: Query<
        (
            &mut Position,
            &mut Velocity,
            &mut AngularVelocity,
            &mut Force,
            &mut Torque,
            &mut Radius,
            &mut Mass,
            &mut Inertia,
            &mut ParticleId,
            &mut MaterialId,
            &mut Fixed,
        ),
        With<Particle>,
    >,
    bounds: Boundaries,
    step: StepContext,
    (materials, ranks): (
        Option<Res<crate::world::Materials>>,
        Option<ResMut<crate::ranks::Ranks>>,
    ),
) {
    let ContactLists {
        mut pairs,
        walls: mut wall_pairs,
    } = contacts;
    let Boundaries { walls, periodic } = bounds;
    let StepContext { threads, mut fault } = step;
    let periodic = periodic.map(|p| *p).filter(PeriodicBox::is_periodic);
    let twisting = materials.as_ref().is_some_and(|m| m.twists());
    // Laws that twist, and contacts that have no twist springs yet (the laws changed, or a
    // checkpoint held none): rebuilt now, so that every contact has its spring.
    let twist_missing = twisting && pairs.twist.len() != pairs.len();
    let structural = removed.read().count() > 0 || twist_missing;
    let chunk = match particles.contiguous_iter_mut() {
        Ok(it) => single_chunk(it, |c| c.0.len()),
        Err(e) => Err(UnjamError::new(ErrorKind::Layout, e.to_string())),
    };
    let mut c = match chunk {
        Ok(Some(c)) => c,
        Ok(None) => {
            if list.rows != 0 || list.force_rebuild {
                let walls: Vec<(u16, Wall)> = Vec::new();
                rebuild(
                    &mut list,
                    &mut pairs,
                    &mut wall_pairs,
                    &[],
                    &[],
                    &[],
                    &walls,
                    &threads,
                    twisting,
                );
            }
            return;
        }
        Err(e) => {
            fault.0 = Some(e);
            return;
        }
    };
    let structural = structural || c.0.len() != list.rows;
    if !structural
        && !list.force_rebuild
        && !list.rebuild_every_step
        && !list.walls_moved(walls.iter())
        && list.max_displacement(c.0.bypass_change_detection(), &threads)
            <= 0.5 * (list.skin - list.shear_travel(periodic.as_ref()))
    {
        return;
    }
    // A decomposed run carries every pair's history over: from the ranks that ran it.
    if let Some(mut ranks) = ranks {
        crate::physics::share::share_pairs(&mut ranks, &mut pairs, &wall_pairs);
    }
    // A cohesion that acts beyond contact: the cut-off reaches as far as the largest sphere's
    // contact may (the reach grows with R*, which is at most the largest radius).
    list.reach = match &materials {
        Some(m) if m.table().iter().any(|p| p.model.reaches()) => {
            let r_max = list.window.map_or_else(
                || c.5.iter().map(|r| r.0).fold(0.0, f64::max),
                |w| w.frame.r_max,
            );
            m.table()
                .iter()
                .map(|p| crate::physics::contact::reach(p, r_max, true))
                .fold(0.0, f64::max)
        }
        _ => 0.0,
    };
    let built = threads.0.install(|| {
        list.build_cells(
            c.0.bypass_change_detection(),
            c.5.bypass_change_detection(),
            periodic,
        )
    });
    if let Err(e) = built {
        fault.0 = Some(e);
        return;
    }
    list.shear_reference = periodic.as_ref().and_then(NeighborList::shear_of);
    if list.sort_particles {
        let order = std::mem::take(&mut list.cell_rows);
        let o = &order;
        // The columns are independent: one task each.
        let (c0, c1, c2, c3, c4) = (&mut c.0, &mut c.1, &mut c.2, &mut c.3, &mut c.4);
        let (c5, c6, c7, c8, c9) = (&mut c.5, &mut c.6, &mut c.7, &mut c.8, &mut c.9);
        let c10 = &mut c.10;
        threads.0.install(|| {
            rayon::scope(|s| {
                s.spawn(|_| permute(c0.bypass_change_detection(), o));
                s.spawn(|_| permute(c1.bypass_change_detection(), o));
                s.spawn(|_| permute(c2.bypass_change_detection(), o));
                s.spawn(|_| permute(c3.bypass_change_detection(), o));
                s.spawn(|_| permute(c4.bypass_change_detection(), o));
                s.spawn(|_| permute(c5.bypass_change_detection(), o));
                s.spawn(|_| permute(c6.bypass_change_detection(), o));
                s.spawn(|_| permute(c7.bypass_change_detection(), o));
                s.spawn(|_| permute(c8.bypass_change_detection(), o));
                s.spawn(|_| permute(c9.bypass_change_detection(), o));
                permute(c10.bypass_change_detection(), o);
            })
        });
        // Rows are now in cell order: cell k holds rows cell_start[k]..cell_start[k + 1].
        list.cell_rows = (0..order.len() as u32).collect();
    }
    let mut wall_list: Vec<(u16, Wall)> = walls.iter().map(|(w, i)| (i.0, *w)).collect();
    wall_list.sort_by_key(|w| w.0);
    let (pos, rad, ids) = (
        c.0.bypass_change_detection(),
        c.5.bypass_change_detection(),
        c.8.bypass_change_detection(),
    );
    rebuild(
        &mut list,
        &mut pairs,
        &mut wall_pairs,
        pos,
        rad,
        ids,
        &wall_list,
        &threads,
        twisting,
    );
}

/// Reorders `data` so that new row k holds old row `order[k]`.
fn permute<T: Copy>(data: &mut [T], order: &[u32]) {
    let old: Vec<T> = data.to_vec();
    for (d, &o) in data.iter_mut().zip(order) {
        *d = old[o as usize];
    }
}
