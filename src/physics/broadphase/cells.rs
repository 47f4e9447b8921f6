//! The cell grid of the neighbour search: cells of edge ≥ 2 R_max + skin over the particles'
//! bounding box (tiling a periodic box exactly along its axes), binned by a counting sort, the
//! block size of the contact stage, and the half stencil that meets each pair of rows in
//! neighbouring cells once. Reads positions, radii and the periodic box; writes the grid of
//! [`NeighborList`].

use glam::DVec3;
use rayon::prelude::*;

use super::{CellOrder, GridFrame, MIN_BLOCK_ROWS, NeighborList, ROW_CHUNK};
use crate::error::UnjamError;
use crate::physics::contact::BLOCK_ROWS;
use crate::world::{PeriodicBox, Position, Radius};

/// Cell grid geometry, recomputed at every build from the particles' bounding box (and the
/// periodic box along its axes: there the cells tile [lo, hi) exactly).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Grid {
    pub(super) origin: DVec3,
    pub(super) inv_cell: DVec3,
    /// Cells along each storage axis (fastest first): `dims[s]` along world axis `axes[s]`.
    pub(super) dims: [usize; 3],
    /// The world axis of each storage axis, fastest first: the axes sorted by their number of
    /// cells, fewest first (ties in x, y, z order), so that the slowest axis is the one with
    /// the most cells and a layer of cells along it — what the half stencil reaches ahead of
    /// a row — is the thinnest the box allows. In the paper's column (taller than wide) that
    /// is x, y, z as before; in a wide bed a long horizontal axis is the slowest, and in the
    /// 10⁶-sphere bed a layer holds a third of a z-layer (see [`Grid::storage_axes`]).
    pub(super) axes: [usize; 3],
    /// The periodic box, whose axes wrap (positions are binned wrapped into it).
    pub(super) periodic: Option<PeriodicBox>,
}

impl Grid {
    /// The cell of `x`, in storage axes.
    #[inline]
    fn coords(&self, x: DVec3) -> [usize; 3] {
        let x = match &self.periodic {
            None => x,
            Some(p) => p.wrap(x),
        };
        let c = (x - self.origin) * self.inv_cell;
        let [a, b, d] = self.axes;
        [
            (c[a] as usize).min(self.dims[0] - 1),
            (c[b] as usize).min(self.dims[1] - 1),
            (c[d] as usize).min(self.dims[2] - 1),
        ]
    }

    /// The storage order of a grid of `dims` cells along x, y and z: the world axes sorted by
    /// their cells, fewest first, ties in axis order. The cost this order takes back: in a
    /// box W wide and H tall the pair loop reads partners up to a layer of cells ahead of
    /// the row it sweeps, W² / c² cells when z is slowest and W H / c² when the long
    /// horizontal axis is, so a bed 139 d wide and 48 d tall (10⁶ spheres) keeps a working
    /// set 2.9 times smaller in cache, and its step ran 3–12 % faster on one and on two
    /// threads (benches/README.md, 2026-12-25).
    pub(super) fn storage_axes(dims: [usize; 3]) -> [usize; 3] {
        let mut axes = [0, 1, 2];
        axes.sort_by_key(|&k| (dims[k], k));
        axes
    }

    /// Whether each storage axis wraps.
    #[inline]
    fn wraps(&self) -> [bool; 3] {
        let w = self.periodic.map_or([false; 3], |b| b.axes);
        self.axes.map(|k| w[k])
    }

    /// The storage axis of world axis `k`.
    fn storage_of(&self, k: usize) -> usize {
        self.axes.iter().position(|&a| a == k).unwrap_or(k)
    }

    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
}

/// Most cells per particle the grid may use before its cells are enlarged (keeps memory
/// bounded when a few particles fly far from the packing).
const MAX_CELLS_PER_PARTICLE: usize = 8;

impl NeighborList {
    /// Bins particles into cells of edge ≥ 2 R_max + skin (counting sort, stable in row order).
    /// Fails when a periodic axis has room for fewer than three cells (then a pair could be
    /// listed twice, or not at its nearest image).
    pub(super) fn build_cells(
        &mut self,
        pos: &[Position],
        rad: &[Radius],
        periodic: Option<PeriodicBox>,
    ) -> Result<(), UnjamError> {
        let n = pos.len();
        if n == 0 {
            self.grid = Grid {
                origin: DVec3::ZERO,
                inv_cell: DVec3::ONE,
                dims: [1, 1, 1],
                axes: [0, 1, 2],
                periodic: None,
            };
            self.cell_start = vec![0, 0];
            self.cell_rows.clear();
            self.cell_of.clear();
            return Ok(());
        }
        let (lo, hi, r_max) = pos
            .par_chunks(ROW_CHUNK * 4)
            .zip(rad.par_chunks(ROW_CHUNK * 4))
            .map(|(p, r)| {
                let mut lo = DVec3::splat(f64::INFINITY);
                let mut hi = DVec3::splat(f64::NEG_INFINITY);
                let mut rm = 0.0f64;
                for (p, r) in p.iter().zip(r) {
                    lo = lo.min(p.0);
                    hi = hi.max(p.0);
                    rm = rm.max(r.0);
                }
                (lo, hi, rm)
            })
            .reduce(
                || {
                    (
                        DVec3::splat(f64::INFINITY),
                        DVec3::splat(f64::NEG_INFINITY),
                        0.0,
                    )
                },
                |a, b| (a.0.min(b.0), a.1.max(b.1), a.2.max(b.2)),
            );
        let local = GridFrame {
            lo,
            hi,
            r_max,
            particles: n,
        };
        // A window is binned in its whole system's grid.
        self.frame = self.window.map_or(local, |w| w.frame);
        let GridFrame {
            lo,
            hi,
            r_max,
            particles,
        } = self.frame;
        let mut cell = 2.0 * r_max + self.skin + self.reach;
        let extent = (hi - lo).max(DVec3::splat(cell));
        let max_cells = (MAX_CELLS_PER_PARTICLE * particles).max(64);
        let axes = periodic.map_or([false; 3], |p| p.axes);
        let dims_for = |cell: f64| {
            let mut d = (extent / cell).floor() + DVec3::ONE;
            if let Some(p) = &periodic {
                for k in 0..3 {
                    if axes[k] {
                        d[k] = (p.length()[k] / cell).floor();
                    }
                }
            }
            d
        };
        let dims = loop {
            let d = dims_for(cell);
            let total = d.x * d.y * d.z;
            if total <= max_cells as f64 {
                break [d.x as usize, d.y as usize, d.z as usize];
            }
            cell *= (total / max_cells as f64).cbrt().max(1.01);
        };
        let mut origin = lo;
        let mut inv_cell = DVec3::splat(1.0 / cell);
        if let Some(p) = &periodic {
            for k in 0..3 {
                if axes[k] {
                    if dims[k] < 3 {
                        return Err(UnjamError::invalid(format!(
                            "the periodic box is {} m long along {}, less than three neighbour \
                             cells of 2 R_max + skin = {} m: enlarge the box (or reduce the \
                             skin)",
                            p.length()[k],
                            ["x", "y", "z"][k],
                            2.0 * r_max + self.skin + self.reach
                        )));
                    }
                    origin[k] = p.lo[k];
                    inv_cell[k] = dims[k] as f64 / p.length()[k];
                }
            }
        }
        let axes = match self.cell_order {
            CellOrder::FewestFastest => Grid::storage_axes(dims),
            CellOrder::XyzAlways => [0, 1, 2],
        };
        self.grid = Grid {
            origin,
            inv_cell,
            dims: axes.map(|k| dims[k]),
            axes,
            periodic,
        };
        let grid = self.grid;
        let ncell = dims[0] * dims[1] * dims[2];
        self.cell_of.clear();
        self.cell_of
            .extend(pos.iter().map(|p| grid.index(grid.coords(p.0)) as u32));
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_rows.clear();
        self.cell_rows.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..ncell].to_vec();
        for (r, &c) in self.cell_of.iter().enumerate() {
            self.cell_rows[fill[c as usize] as usize] = r as u32;
            fill[c as usize] += 1;
        }
        Ok(())
    }

    /// Rows per block of the contact stage: four times the fullest layer of cells (in cell
    /// order a neighbour lies at most about one layer of rows away, so nearly every pair stays
    /// within its block or the next, and few go to the serial far phase), clamped to
    /// [`MIN_BLOCK_ROWS`, `BLOCK_ROWS`], but never under two layers. Small systems thus still
    /// split into several blocks and run on several threads, and a wide box (a layer of more
    /// than `BLOCK_ROWS / 2` rows: 300 000 spheres in 76 d × 76 d) does not send most of its
    /// pairs to the serial far phase. A function of the state only, never of the thread count.
    pub(super) fn block_rows(&self) -> usize {
        if let Some(w) = &self.window {
            return w.block_rows;
        }
        let [nx, ny, nz] = self.grid.dims;
        let layer = nx * ny;
        let fullest = (0..nz)
            .map(|z| {
                let (a, b) = (z * layer, ((z + 1) * layer).min(self.cell_start.len() - 1));
                (self.cell_start[b] - self.cell_start[a]) as usize
            })
            .max()
            .unwrap_or(0);
        (4 * fullest)
            .clamp(MIN_BLOCK_ROWS, BLOCK_ROWS)
            .max(2 * fullest)
    }

    /// The rows that a domain owning rows `own` of this list must hold: `own` and, on
    /// either side, every row in a cell within reach of the half stencil from one of its
    /// cells, in storage order: a layer of cells, a row of them and one cell more, or two
    /// layers where a fast axis wraps. The rest of those rows are its ghosts. None where the
    /// rows are not sorted into cell order, or where the slowest axis wraps or the box
    /// shears: a domain's partners are then not one contiguous run of rows.
    pub fn halo(&self, own: std::ops::Range<usize>) -> Option<std::ops::Range<usize>> {
        let g = &self.grid;
        let wraps = g.wraps();
        let sheared = g.periodic.is_some_and(|p| p.shear.is_some());
        if !self.sort_particles || wraps[2] || sheared || own.end > self.cell_rows.len() {
            return None;
        }
        if own.is_empty() {
            return Some(own);
        }
        let [dx, dy, _] = g.dims;
        let reach = if wraps[0] || wraps[1] {
            2 * dx * dy
        } else {
            dx * dy + dx + 1
        };
        let start = &self.cell_start;
        let cell_of = |r: usize| start.partition_point(|&s| s as usize <= r) - 1;
        let (low, high) = (cell_of(own.start), cell_of(own.end - 1));
        let last = start.len() - 2;
        Some(
            start[low.saturating_sub(reach)] as usize..start[(high + reach).min(last) + 1] as usize,
        )
    }

    /// Calls `f(run)` for each run of rows that may pair with the row in slot `p` of
    /// `cell_rows` (row r, at `x`) and comes after it in the half stencil. In the grid's
    /// storage axes ([`Grid::axes`], called x, y and z here, fastest to slowest): the rest of
    /// r's cell and the next cell along x, the three cells along x of the next y-row, and the
    /// nine of the next z-layer. Each unordered pair of rows in neighbouring cells is thus met
    /// once, from the row that comes first in (z, y, x) cell order, or slot order within a
    /// cell. Along a periodic axis the neighbours wrap (it has at least three cells, so no
    /// pair is met twice); at its ends a run of cells along x comes as two runs.
    #[inline]
    pub(super) fn for_each_forward_run(&self, p: usize, x: DVec3, mut f: impl FnMut(&[u32])) {
        let g = &self.grid;
        if let Some(shear) = g.periodic.and_then(|b| b.shear) {
            return self.for_each_forward_run_sheared(p, x, shear, f);
        }
        let c = g.coords(x);
        let wraps = g.wraps();
        let [dx, dy, _] = g.dims;
        let runs = &self.cell_rows;
        let start = &self.cell_start;
        let row_of = |z: usize, y: usize| (z * dy + y) * dx;
        // The next cell along an axis, wrapping where periodic, none at a wall.
        let next = |k: usize| -> Option<usize> {
            if c[k] + 1 < g.dims[k] {
                Some(c[k] + 1)
            } else if wraps[k] {
                Some(0)
            } else {
                None
            }
        };
        // The cells x − 1..=x + 1 of one (z, y) row of cells, as one or two runs.
        let around_x = |row: usize, f: &mut dyn FnMut(&[u32])| {
            let x_wraps = wraps[0] && (c[0] == 0 || c[0] == dx - 1);
            if x_wraps {
                let (near, far) = if c[0] == 0 {
                    ((0, 1), dx - 1)
                } else {
                    ((dx - 2, dx - 1), 0)
                };
                f(&runs[start[row + near.0] as usize..start[row + near.1 + 1] as usize]);
                f(&runs[start[row + far] as usize..start[row + far + 1] as usize]);
            } else {
                let (l, h) = (c[0].saturating_sub(1), (c[0] + 1).min(dx - 1));
                f(&runs[start[row + l] as usize..start[row + h + 1] as usize]);
            }
        };
        // This cell after slot p, and the next cell along x (adjacent in storage unless x
        // wraps).
        let here = row_of(c[2], c[1]);
        match next(0) {
            Some(nx) if nx == c[0] + 1 => f(&runs[p + 1..start[here + nx + 1] as usize]),
            Some(nx) => {
                f(&runs[p + 1..start[here + c[0] + 1] as usize]);
                f(&runs[start[here + nx] as usize..start[here + nx + 1] as usize]);
            }
            None => f(&runs[p + 1..start[here + c[0] + 1] as usize]),
        }
        if let Some(ny) = next(1) {
            around_x(row_of(c[2], ny), &mut f);
        }
        if let Some(nz) = next(2) {
            let (ys, m) = if wraps[1] && c[1] == 0 {
                ([dy - 1, 0, 1], 3)
            } else if wraps[1] && c[1] == dy - 1 {
                ([dy - 2, dy - 1, 0], 3)
            } else {
                let (l, h) = (c[1].saturating_sub(1), (c[1] + 1).min(dy - 1));
                ([l, l + 1, h], h - l + 1)
            };
            for &y in &ys[..m] {
                around_x(row_of(nz, y), &mut f);
            }
        }
    }

    /// [`for_each_forward_run`](Self::for_each_forward_run) in a shearing box (Lees–Edwards):
    /// the images across the gradient axis's wrap are displaced along the flow by δ, by no
    /// whole number of cells, so the half stencil leaves out every cell across that wrap,
    /// and a row in the last layer of cells along the gradient meets instead the whole flow
    /// row of cells of the first layer, for each of the three neighbouring rows along the
    /// third axis. Each pair across the wrap is so met once, from its upper sphere, whatever
    /// δ is; each other pair as by the plain stencil. Cell by cell (a run per cell, or per
    /// flow row where the flow axis is the fastest storage axis), for every orientation of the
    /// two axes.
    fn for_each_forward_run_sheared(
        &self,
        p: usize,
        x: DVec3,
        shear: crate::world::Shear,
        mut f: impl FnMut(&[u32]),
    ) {
        let g = &self.grid;
        let c = g.coords(x);
        let wraps = g.wraps();
        let dims = g.dims;
        // The gradient and flow axes, in storage axes.
        let (gr, fl) = (g.storage_of(shear.gradient), g.storage_of(shear.flow));
        let (runs, start) = (&self.cell_rows, &self.cell_start);
        let cell = |cc: [usize; 3]| {
            let i = g.index(cc);
            &runs[start[i] as usize..start[i + 1] as usize]
        };
        // A neighbour's coordinate along axis k, wrapping where periodic except across the
        // gradient's wrap.
        let step = |k: usize, o: i64| -> Option<usize> {
            let n = c[k] as i64 + o;
            if (0..dims[k] as i64).contains(&n) {
                Some(n as usize)
            } else if wraps[k] && k != gr {
                Some(n.rem_euclid(dims[k] as i64) as usize)
            } else {
                None
            }
        };
        f(&runs[p + 1..start[g.index(c) + 1] as usize]);
        for oz in -1..=1i64 {
            for oy in -1..=1i64 {
                for ox in -1..=1i64 {
                    // The forward half: (oz, oy, ox) after (0, 0, 0) in (z, y, x) order.
                    if (oz, oy, ox) <= (0, 0, 0) {
                        continue;
                    }
                    let (Some(nx), Some(ny), Some(nz)) = (step(0, ox), step(1, oy), step(2, oz))
                    else {
                        continue;
                    };
                    f(cell([nx, ny, nz]));
                }
            }
        }
        if c[gr] + 1 != dims[gr] {
            return;
        }
        let t = 3 - gr - fl;
        for ot in -1..=1i64 {
            let Some(nt) = step(t, ot) else { continue };
            let mut cc = [0; 3];
            cc[gr] = 0;
            cc[t] = nt;
            if fl == 0 {
                // The flow row is contiguous in storage.
                let first = g.index(cc);
                f(&runs[start[first] as usize..start[first + dims[0]] as usize]);
            } else {
                for k in 0..dims[fl] {
                    cc[fl] = k;
                    f(cell(cc));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;

    #[test]
    fn storage_axes_put_the_fewest_cells_fastest_and_keep_ties_in_axis_order() {
        // The paper's column: 22 × 22 × 44 cells keeps x, y, z.
        assert_eq!(Grid::storage_axes([22, 22, 44]), [0, 1, 2]);
        // The 10⁶-sphere bed: 126 × 126 × 43 cells stores z fastest, x, then y slowest.
        assert_eq!(Grid::storage_axes([126, 126, 43]), [2, 0, 1]);
        // A cube keeps x, y, z; a long x row is slowest.
        assert_eq!(Grid::storage_axes([5, 5, 5]), [0, 1, 2]);
        assert_eq!(Grid::storage_axes([40, 3, 9]), [1, 2, 0]);
    }
}
