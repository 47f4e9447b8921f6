//! Regions of space that observables measure in: the paper's control cuboid for φ. Plain data,
//! read by [`packing_fraction`](crate::observe::packing_fraction) and the sample recorder;
//! writes nothing.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An axis-aligned box, m (the paper's control cuboid for φ: x, y ∈ [2d, 22d], z ∈ [2d, 25d]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cuboid {
    /// Lower corner, m.
    pub lo: DVec3,
    /// Upper corner, m.
    pub hi: DVec3,
}

impl Cuboid {
    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        (self.hi - self.lo).max(DVec3::ZERO).element_product()
    }

    /// Whether `x` lies inside (closed box).
    pub fn contains(&self, x: DVec3) -> bool {
        x.cmpge(self.lo).all() && x.cmple(self.hi).all()
    }
}
