//! The contacts of a step whose forces were recorded, as branch segments: for each touching
//! particle pair the segment from centre i to centre j (its nearest image) with the force on
//! i; for each touching sphere–wall contact the segment from the centre to the contact point
//! with the force on the sphere. This is what a contact stress needs: σ = f ⊗ (x_i − x_j) per
//! pair, f ⊗ (x_i − c) per wall contact, spread along the segment (Weinhart et al., *Granular
//! Matter* 14, 289, 2012, eq. 13). The segment of a pair runs through the contact point, so
//! it is the two spheres' halves of the branch one after the other.
//!
//! Reads the pair lists, the recorded pair forces, the wall loads, the walls and the
//! positions and radii; writes nothing.

use glam::DVec3;

use crate::physics::contact::store::NO_FACET;
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::world::{PeriodicBox, Position, Radius, Wall};

/// One contact as a segment from `start` along `vector` carrying `force`: the contact
/// contributes −force ⊗ vector to the stress integral (compression positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branch {
    /// Where the segment starts: the centre of sphere i, m (unwrapped).
    pub start: DVec3,
    /// From there to the other end: x_j − x_i for a pair (the nearest image), c − x_i for a
    /// wall contact at point c, m.
    pub vector: DVec3,
    /// The force on sphere i, N.
    pub force: DVec3,
}

/// The branches of every touching contact, pairs in list order then wall contacts in list
/// order; `None` when this step's pair forces were not recorded (see
/// [`ForceRecording`](crate::physics::contact::ForceRecording)). `walls` are the walls by
/// index; positions and radii are those the contact stage saw.
pub fn contact_branches(
    pairs: &ContactStore,
    wall_pairs: &WallContactStore,
    walls: &[Wall],
    (pos, rad): (&[Position], &[Radius]),
    periodic: Option<&PeriodicBox>,
) -> Option<Vec<Branch>> {
    if pairs.force.len() != pairs.len() || !pairs.is_built_for(pos.len()) {
        return None;
    }
    let mut out = Vec::with_capacity(pairs.touching_count() + wall_pairs.wall.len());
    for (k, _) in pairs.touching_states() {
        let (i, j) = (pairs.i[k] as usize, pairs.j[k] as usize);
        let d = pos[j].0 - pos[i].0;
        out.push(Branch {
            start: pos[i].0,
            vector: periodic.map_or(d, |p| p.minimum_image(d)),
            force: pairs.force[k],
        });
    }
    for (k, _) in wall_pairs.touching_states() {
        let r = wall_pairs.row(k) as usize;
        let Some(wall) = walls.get(wall_pairs.wall(k) as usize) else {
            continue;
        };
        let (x, radius) = (pos[r].0, rad[r].0);
        let (gap, outward) = match (wall.mesh(), wall_pairs.facet(k)) {
            (Some(mesh), facet) if facet != NO_FACET => {
                let (gap, n, _) = mesh.gap(facet as usize, wall.to_body(x));
                (gap, wall.to_world_direction(n))
            }
            _ => wall.nearest(x),
        };
        // The contact point lies in the middle of the overlap, R − δ/2 = (R + gap)/2 from
        // the centre (as the contact law puts it).
        out.push(Branch {
            start: x,
            vector: -0.5 * (radius + gap) * outward,
            force: wall_pairs.load(k).force,
        });
    }
    Some(out)
}
