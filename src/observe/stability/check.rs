//! The whole-sphere check over a packing: every sphere's block from the contacts touching now,
//! the failing spheres by site and the worst one. Reads the contact lists, the particles'
//! columns, the walls, the materials and the periodic box (as slices, or from a `World` by
//! [`check_world`]); writes nothing.

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{At, LIMIT, SphereBlock, gershgorin};
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::world::{
    Inertia, Mass, MaterialId, Materials, Particle, ParticleId, PeriodicBox, Position, Radius,
    SimClock, Wall, WallIndex,
};

/// Where a sphere sits: its wall contacts (none: bulk; one: against a wall; more: in an edge
/// or corner).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Site {
    /// No wall contact.
    Bulk,
    /// One wall contact.
    Wall,
    /// Two or more wall contacts (an edge or a corner).
    Edge,
}

impl Site {
    /// The site of a sphere with `walls` wall contacts.
    pub fn of(walls: usize) -> Self {
        match walls {
            0 => Site::Bulk,
            1 => Site::Wall,
            _ => Site::Edge,
        }
    }

    /// `bulk`, `wall` or `edge`.
    pub fn name(self) -> &'static str {
        match self {
            Site::Bulk => "bulk",
            Site::Wall => "wall",
            Site::Edge => "edge",
        }
    }
}

/// The sphere of a [`StabilityCheck`] with the largest λ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorstSphere {
    /// Particle id.
    pub id: u32,
    /// λ_max of its block at the run's Δt.
    pub lambda: f64,
    /// Its centre, m.
    pub position: DVec3,
    /// Its site.
    pub site: Site,
    /// Its sphere contacts.
    pub sphere_contacts: usize,
    /// Its wall contacts.
    pub wall_contacts: usize,
    /// The longest step its block passes, s.
    pub limit: f64,
}

/// The whole-sphere check over a packing at one Δt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityCheck {
    /// Δt checked, s.
    pub dt: f64,
    /// Spheres checked.
    pub spheres: usize,
    /// Of them, spheres without a wall contact.
    #[serde(default)]
    pub bulk: usize,
    /// Failing spheres without a wall contact.
    pub failing_bulk: usize,
    /// Failing spheres with one wall contact.
    pub failing_wall: usize,
    /// Failing spheres with two or more wall contacts.
    pub failing_edge: usize,
    /// The sphere with the largest λ (none without contacts).
    pub worst: Option<WorstSphere>,
}

impl StabilityCheck {
    /// All failing spheres.
    pub fn failing(&self) -> usize {
        self.failing_bulk + self.failing_wall + self.failing_edge
    }

    /// The failing fraction of the bulk spheres (0 with none).
    pub fn failing_bulk_fraction(&self) -> f64 {
        if self.bulk == 0 {
            0.0
        } else {
            self.failing_bulk as f64 / self.bulk as f64
        }
    }

    /// The failing fraction of the spheres (0 with none).
    pub fn failing_fraction(&self) -> f64 {
        if self.spheres == 0 {
            0.0
        } else {
            self.failing() as f64 / self.spheres as f64
        }
    }

    /// One line for the console and the error messages.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "whole-sphere stability at Δt = {:.3e} s: {} of {} spheres fail (bulk {}, wall {}, \
             edge {})",
            self.dt,
            self.failing(),
            self.spheres,
            self.failing_bulk,
            self.failing_wall,
            self.failing_edge
        );
        if let Some(w) = &self.worst {
            s.push_str(&format!(
                "; worst: sphere {} ({}, {} sphere and {} wall contacts) at ({:.4}, {:.4}, \
                 {:.4}) m, λ = {:.2} (stable below 4), stable for Δt < {:.3e} s",
                w.id,
                w.site.name(),
                w.sphere_contacts,
                w.wall_contacts,
                w.position.x,
                w.position.y,
                w.position.z,
                w.lambda,
                w.limit
            ));
        }
        s
    }
}

/// One sphere's inputs to the check: its block, mass, inertia, id, centre and wall contacts.
#[derive(Debug, Clone)]
pub struct SphereInput {
    /// Its block.
    pub block: SphereBlock,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg m².
    pub inertia: f64,
    /// Particle id.
    pub id: u32,
    /// Centre, m.
    pub position: DVec3,
    /// Wall contacts among the block's contacts.
    pub wall_contacts: usize,
}

/// Checks every sphere's block at step `dt` (s). A sphere whose Gershgorin bound is below 4
/// passes without its eigenvalue; the worst sphere's λ is found by taking the spheres in
/// falling order of that bound until it drops below the largest λ found.
pub fn check(spheres: &[SphereInput], dt: f64) -> StabilityCheck {
    let mut out = StabilityCheck {
        dt,
        spheres: spheres.len(),
        bulk: spheres.iter().filter(|s| s.wall_contacts == 0).count(),
        failing_bulk: 0,
        failing_wall: 0,
        failing_edge: 0,
        worst: None,
    };
    let mut bounds: Vec<(f64, usize)> = spheres
        .iter()
        .enumerate()
        .filter(|(_, s)| s.block.contacts > 0)
        .map(|(k, s)| (gershgorin(&s.block.scaled(s.mass, s.inertia, dt)), k))
        .collect();
    // Falling bound, then rising index: a fixed order, so ties go to the same sphere.
    bounds.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut worst: Option<(f64, usize)> = None;
    for &(bound, k) in &bounds {
        if bound < LIMIT && worst.is_some_and(|(l, _)| bound <= l) {
            break;
        }
        let s = &spheres[k];
        let lambda = s.block.lambda(s.mass, s.inertia, dt);
        if lambda >= LIMIT {
            match Site::of(s.wall_contacts) {
                Site::Bulk => out.failing_bulk += 1,
                Site::Wall => out.failing_wall += 1,
                Site::Edge => out.failing_edge += 1,
            }
        }
        if worst.is_none_or(|(l, _)| lambda > l) {
            worst = Some((lambda, k));
        }
    }
    out.worst = worst.map(|(lambda, k)| {
        let s = &spheres[k];
        WorstSphere {
            id: s.id,
            lambda,
            position: s.position,
            site: Site::of(s.wall_contacts),
            sphere_contacts: s.block.contacts - s.wall_contacts,
            wall_contacts: s.wall_contacts,
            limit: s.block.limit(s.mass, s.inertia),
        }
    });
    out
}

/// The particles' columns the check reads (one row per particle, in the contact lists' row
/// order).
#[derive(Debug, Clone, Copy)]
pub struct Particles<'a> {
    /// Centres.
    pub position: &'a [Position],
    /// Radii.
    pub radius: &'a [Radius],
    /// Masses.
    pub mass: &'a [Mass],
    /// Moments of inertia.
    pub inertia: &'a [Inertia],
    /// Ids.
    pub id: &'a [ParticleId],
    /// Materials.
    pub material: &'a [MaterialId],
}

/// Every sphere's block from the contacts touching now: `walls` by wall index, `periodic`
/// the periodic box where there is one (pairs at their nearest image).
pub fn sphere_inputs(
    p: Particles,
    pairs: &ContactStore,
    wall_pairs: &WallContactStore,
    walls: &[Wall],
    materials: &Materials,
    periodic: Option<&PeriodicBox>,
) -> Vec<SphereInput> {
    let mut out: Vec<SphereInput> = (0..p.position.len())
        .map(|r| SphereInput {
            block: SphereBlock::default(),
            mass: p.mass[r].0,
            inertia: p.inertia[r].0,
            id: p.id[r].0,
            position: p.position[r].0,
            wall_contacts: 0,
        })
        .collect();
    if !pairs.is_built_for(out.len()) {
        return out;
    }
    for (k, _) in pairs.touching_states() {
        let (a, b) = pairs.rows(k);
        let (a, b) = (a as usize, b as usize);
        let d = p.position[b].0 - p.position[a].0;
        let d = periodic.map_or(d, |q| q.minimum_image(d));
        let dist = d.length();
        if dist == 0.0 || !dist.is_finite() {
            continue;
        }
        let n = d / dist;
        let (ra, rb) = (p.radius[a].0, p.radius[b].0);
        let overlap = ra + rb - dist;
        let params = materials.pair(p.material[a].0, p.material[b].0);
        let r_eff = pairs.effective_radius(k);
        let rolling_arm = params.rolling_arm.arm(r_eff);
        let (ma, mb) = (p.mass[a].0, p.mass[b].0);
        let at = At {
            overlap,
            effective_radius: r_eff,
            effective_mass: ma * mb / (ma + mb),
        };
        out[a]
            .block
            .add(n, ra - 0.5 * overlap, rolling_arm, params, at);
        out[b]
            .block
            .add(-n, rb - 0.5 * overlap, rolling_arm, params, at);
    }
    for (k, _) in wall_pairs.touching_states() {
        let r = wall_pairs.row(k) as usize;
        let Some(wall) = walls.get(wall_pairs.wall(k) as usize) else {
            continue;
        };
        let (gap, outward) = wall_pairs.surface_gap(k, walls, p.position[r].0);
        let radius = p.radius[r].0;
        let overlap = radius - gap;
        let params = materials.pair(p.material[r].0, wall.material);
        let rolling_arm = params.rolling_arm.arm(radius);
        let at = At {
            overlap,
            effective_radius: radius,
            effective_mass: p.mass[r].0,
        };
        out[r]
            .block
            .add(-outward, radius - 0.5 * overlap, rolling_arm, params, at);
        out[r].wall_contacts += 1;
    }
    out
}

/// The check of `world` now: its particles, contact lists, walls, materials and periodic box at
/// its clock's Δt.
pub fn check_world(world: &mut World) -> StabilityCheck {
    let dt = world.resource::<SimClock>().dt;
    let mut walls = Vec::new();
    let mut wq = world.query::<(&Wall, &WallIndex)>();
    crate::world::walls_by_index(&mut walls, wq.iter(world));
    let mut q = world.query_filtered::<(
        &Position,
        &Radius,
        &Mass,
        &Inertia,
        &ParticleId,
        &MaterialId,
    ), With<Particle>>();
    let chunk = q
        .contiguous_iter(world)
        .ok()
        .and_then(|mut it| it.find(|c| !c.0.is_empty()));
    let (position, radius, mass, inertia, id, material) =
        chunk.unwrap_or((&[], &[], &[], &[], &[], &[]));
    let inputs = sphere_inputs(
        Particles {
            position,
            radius,
            mass,
            inertia,
            id,
            material,
        },
        world.resource::<ContactStore>(),
        world.resource::<WallContactStore>(),
        &walls,
        world.resource::<Materials>(),
        world
            .get_resource::<PeriodicBox>()
            .filter(|p| p.is_periodic()),
    );
    check(&inputs, dt)
}
