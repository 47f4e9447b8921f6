//! Walls: infinite planes, each an entity with a [`Wall`] component. In contacts a wall is a
//! partner of infinite mass and infinite radius, evaluated by the same contact law as a
//! particle pair.

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An infinite plane through `point` with unit `normal` pointing into the domain. A sphere of
/// radius R at x touches it when its signed distance (x − point)·normal is below R.
#[derive(Component, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// A point on the plane, m.
    pub point: DVec3,
    /// Unit normal pointing into the domain.
    pub normal: DVec3,
    /// Material index of the wall (contact parameters come from the particle–wall pair).
    pub material: u16,
}

/// Position of a wall in the order walls were added; keys particle–wall contact history.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct WallIndex(pub u16);

/// Puts `walls` into `out` by their [`WallIndex`] (`out[k]` is wall k), reusing `out`'s
/// memory: the one list of walls that the contact stage, the recorder and
/// [`Simulation::wall_loads`](crate::Simulation::wall_loads) index by a contact's wall.
pub fn walls_by_index<'a>(
    out: &mut Vec<Wall>,
    walls: impl IntoIterator<Item = (&'a Wall, &'a WallIndex)>,
) {
    out.clear();
    for (w, i) in walls {
        let i = i.0 as usize;
        if out.len() <= i {
            out.resize(i + 1, *w);
        }
        out[i] = *w;
    }
}

impl Wall {
    /// A plane through `point` with inward `normal` (normalised here).
    pub fn plane(point: DVec3, normal: DVec3, material: u16) -> Self {
        Self {
            point,
            normal: normal.normalize(),
            material,
        }
    }

    /// Signed distance of `x` from the plane, positive inside the domain, m.
    #[inline]
    pub fn distance(&self, x: DVec3) -> f64 {
        (x - self.point).dot(self.normal)
    }

    /// The paper's container: a floor at z = 0 and four lateral walls enclosing
    /// [0, lx] × [0, ly], open at the top.
    pub fn open_box(lx: f64, ly: f64, material: u16) -> [Wall; 5] {
        [
            Wall::plane(DVec3::ZERO, DVec3::Z, material),
            Wall::plane(DVec3::ZERO, DVec3::X, material),
            Wall::plane(DVec3::new(lx, 0.0, 0.0), -DVec3::X, material),
            Wall::plane(DVec3::ZERO, DVec3::Y, material),
            Wall::plane(DVec3::new(0.0, ly, 0.0), -DVec3::Y, material),
        ]
    }
}
