//! One `fields` output as the plan holds it: the grid, the kernel, the sampling, and the
//! checks that refuse what cannot be computed. Plain data; reads and writes nothing.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::kernel::{Kernel, Shape};
use crate::world::PeriodicBox;

/// A fields output of a run: where, how smooth, how often.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldsSpec {
    /// Its name (rows of `fields.csv` and the grid files carry it).
    pub name: String,
    /// The kernel's shape.
    pub kernel: Shape,
    /// Per-axis standard deviation of the kernel, m.
    pub width: f64,
    /// Lower corner of the grid, m.
    pub lo: DVec3,
    /// Upper corner, m.
    pub hi: DVec3,
    /// Cells along x, y, z (1: averaged over that axis).
    pub cells: [usize; 3],
    /// Steps between samples.
    pub every_steps: u64,
    /// Steps per averaging window (a multiple of `every_steps`).
    pub window_steps: u64,
    /// The stages it samples in, by name (empty: every stage).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<String>,
}

/// Most grid points one fields output may have.
pub const MAX_POINTS: usize = 1 << 22;

impl FieldsSpec {
    /// Which axes the kernel resolves (more than one cell).
    pub fn resolved(&self) -> [bool; 3] {
        self.cells.map(|n| n > 1)
    }

    /// Resolved dimensions d.
    pub fn dims(&self) -> usize {
        self.resolved().iter().filter(|&&r| r).count()
    }

    /// Grid points.
    pub fn points(&self) -> usize {
        self.cells.iter().product()
    }

    /// Cell edges, m.
    pub fn spacing(&self) -> DVec3 {
        let n = DVec3::new(
            self.cells[0] as f64,
            self.cells[1] as f64,
            self.cells[2] as f64,
        );
        (self.hi - self.lo) / n
    }

    /// The grid point of index `p` (x fastest): the cell centre.
    pub fn point(&self, p: usize) -> DVec3 {
        let [nx, ny, _] = self.cells;
        let idx = [p % nx, (p / nx) % ny, p / (nx * ny)];
        let h = self.spacing();
        DVec3::new(
            self.lo.x + (idx[0] as f64 + 0.5) * h.x,
            self.lo.y + (idx[1] as f64 + 0.5) * h.y,
            self.lo.z + (idx[2] as f64 + 0.5) * h.z,
        )
    }

    /// The kernel.
    pub fn kernel(&self) -> Kernel {
        Kernel::new(self.kernel, self.width, self.dims())
    }

    /// Refuses a spec that cannot be computed, naming the value at fault: an empty or
    /// non-finite region, a grid with no cell, too many points, a width that is not
    /// positive, below the largest sphere radius `r_max` (m, where known: the kernel must
    /// smooth over a particle), or whose kernel reaches beyond the grid along a resolved
    /// axis or past half a periodic box; a region out of the periodic box along a periodic
    /// axis; a window that is not a whole number of samples.
    pub fn check(&self, periodic: Option<&PeriodicBox>, r_max: Option<f64>) -> Result<(), String> {
        let axis = ["x", "y", "z"];
        if !(self.lo.is_finite() && self.hi.is_finite()) || self.hi.cmple(self.lo).any() {
            return Err(format!(
                "the region from {:?} to {:?} m is empty or not finite (need hi > lo on every axis)",
                self.lo.to_array(),
                self.hi.to_array()
            ));
        }
        if let Some(k) = self.cells.iter().position(|&n| n == 0) {
            return Err(format!(
                "`cells` = {:?} has no cell along {}: give at least 1 (1 averages over that axis)",
                self.cells, axis[k]
            ));
        }
        if self
            .cells
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .is_none_or(|p| p > MAX_POINTS)
        {
            return Err(format!(
                "`cells` = {:?} is more than {MAX_POINTS} grid points",
                self.cells
            ));
        }
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(format!("`width` = {} m must be positive", self.width));
        }
        if let Some(r) = r_max
            && self.width < r * (1.0 - 1e-12)
        {
            return Err(format!(
                "`width` = {} m is below the largest sphere radius {r} m: the fields would \
                 resolve single spheres, not a continuum (use at least the radius)",
                self.width
            ));
        }
        let k = self.kernel();
        let extent = self.hi - self.lo;
        for a in 0..3 {
            if self.cells[a] > 1 && k.cutoff() > extent[a] {
                return Err(format!(
                    "`width` = {} m: the kernel reaches {} m, beyond the grid's {} m along {}",
                    self.width,
                    k.cutoff(),
                    extent[a],
                    axis[a]
                ));
            }
        }
        if let Some((p, s)) = periodic.and_then(|p| p.shear.map(|s| (p, s))) {
            let tol = 1e-9 * p.length()[s.flow];
            if (self.lo[s.flow] - p.lo[s.flow]).abs() > tol
                || (self.hi[s.flow] - p.hi[s.flow]).abs() > tol
            {
                return Err(format!(
                    "the region from {} to {} m along {} must span the shearing box's flow \
                     axis, [{}, {}] m",
                    self.lo[s.flow], self.hi[s.flow], axis[s.flow], p.lo[s.flow], p.hi[s.flow]
                ));
            }
            if self.cells[s.flow] > 1 {
                return Err(format!(
                    "`cells` = {:?}: in a shearing box the grid must average over the flow \
                     axis {} (one cell along it), since the images across the gradient's \
                     wrap are displaced along it",
                    self.cells, axis[s.flow]
                ));
            }
        }
        if let Some(p) = periodic {
            for (a, name) in axis.iter().enumerate() {
                if !p.axes[a] {
                    continue;
                }
                let tol = 1e-12 * p.length()[a];
                if self.lo[a] < p.lo[a] - tol || self.hi[a] > p.hi[a] + tol {
                    return Err(format!(
                        "the region from {} to {} m along {} reaches out of the periodic box \
                         [{}, {}] m",
                        self.lo[a], self.hi[a], name, p.lo[a], p.hi[a]
                    ));
                }
                if self.cells[a] > 1 && 2.0 * k.cutoff() >= p.length()[a] {
                    return Err(format!(
                        "`width` = {} m: the kernel reaches {} m, more than half the periodic \
                         box's {} m along {}",
                        self.width,
                        k.cutoff(),
                        p.length()[a],
                        name
                    ));
                }
            }
        }
        if self.every_steps == 0 || self.window_steps == 0 {
            return Err("`every` and `window` must be at least one step".into());
        }
        if !self.window_steps.is_multiple_of(self.every_steps) {
            return Err(format!(
                "`window` = {} steps is not a whole number of samples of {} steps",
                self.window_steps, self.every_steps
            ));
        }
        Ok(())
    }
}
