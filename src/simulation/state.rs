//! The physical state of a [`Simulation`], whole: the clock, materials, walls, particles with
//! this step's forces and the contact history keyed by particle id ([`SimulationState`]).
//! Restored, it steps to the same bits as the original. Checkpoints
//! ([`run::checkpoint`](crate::run::checkpoint)) and the cached packings
//! ([`simulation::packing`](crate::simulation::packing)) hold one. Reads and rebuilds the world; writes no file.

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::physics::broadphase::NeighborList;
use crate::physics::contact::{ContactRecord, ContactStore, WallContactStore};
use crate::simulation::{Simulation, SimulationConfig};
use crate::world::{
    AngularVelocity, Gravity, Guards, Inertia, Mass, MaterialId, Materials, Particle,
    ParticleBundle, ParticleId, Position, Radius, SimClock, Velocity, Wall, WallIndex,
};

/// One particle's full state, including this step's force and torque, for checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StoredParticle {
    /// Stable id.
    pub id: u32,
    /// Material index.
    pub material: u16,
    /// Centre, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: DVec3,
    /// Force of the last force pass, N (velocity Verlet starts the next step with it).
    pub force: DVec3,
    /// Torque of the last force pass, N m.
    pub torque: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg m².
    pub inertia: f64,
    /// Glued in place ([`Fixed`](crate::world::Fixed)).
    pub fixed: bool,
}

/// Everything a [`Simulation`] needs to continue bit-identically: the clock, materials,
/// walls, particles in storage order (forces included) and the contact history keyed by
/// particle id.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimulationState {
    /// The clock (Δt, t, step).
    pub clock: SimClock,
    /// Gravity, m/s².
    pub gravity: DVec3,
    /// Verlet skin, m.
    pub skin: f64,
    /// Guard thresholds.
    pub guards: Guards,
    /// Periodic boundaries.
    #[serde(default)]
    pub periodic: crate::world::PeriodicBox,
    /// Materials as they are now (protocol stages may have changed friction).
    pub materials: Materials,
    /// Walls with their indices.
    pub walls: Vec<(u16, Wall)>,
    /// Particles in storage (row) order.
    pub particles: Vec<StoredParticle>,
    /// Particle pairs of the neighbour list: (id i, id j, history and forces).
    pub pairs: Vec<(u32, u32, ContactRecord)>,
    /// Particle–wall pairs: (particle id, wall index, triangle of a mesh wall or
    /// [`NO_FACET`](crate::physics::contact::store::NO_FACET), history and forces).
    pub wall_pairs: Vec<(u32, u16, u32, ContactRecord)>,
    /// Next particle id to assign.
    pub next_id: u32,
    /// Neighbour-list rebuilds so far.
    pub rebuilds: u64,
}

impl SimulationState {
    /// The full state of `sim` now. Forces a neighbour-list rebuild at the next step
    /// (a restored simulation has to rebuild, so the uninterrupted run rebuilds at the same
    /// step: both then continue bit-identically).
    pub fn capture(sim: &mut Simulation) -> Result<Self> {
        sim.share_contacts();
        let world = sim.world_mut();
        let mut q = world.query_filtered::<(
            &ParticleId,
            &MaterialId,
            &Position,
            &Velocity,
            &AngularVelocity,
            &crate::world::Force,
            &crate::world::Torque,
            &Radius,
            &Mass,
            &Inertia,
            &crate::world::Fixed,
        ), With<Particle>>();
        let particles: Vec<StoredParticle> = q
            .iter(world)
            .map(|(id, mat, x, v, w, f, t, r, m, i, fixed)| StoredParticle {
                id: id.0,
                material: mat.0,
                position: x.0,
                velocity: v.0,
                angular_velocity: w.0,
                force: f.0,
                torque: t.0,
                radius: r.0,
                mass: m.0,
                inertia: i.0,
                fixed: fixed.0,
            })
            .collect();
        let row_order: Vec<u32> = particles.iter().map(|p| p.id).collect();
        let store = world.resource::<ContactStore>();
        let walls_store = world.resource::<WallContactStore>();
        let pairs: Vec<(u32, u32, ContactRecord)> = if store.is_built_for(row_order.len()) {
            (0..store.len())
                .map(|k| {
                    let (a, b) = store.key(k);
                    (
                        a,
                        b,
                        ContactRecord::new(*store.state(k), store.twist(k), store.is_touching(k)),
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        let wall_pairs: Vec<(u32, u16, u32, ContactRecord)> = if store.is_built_for(row_order.len())
        {
            (0..walls_store.len())
                .map(|k| {
                    (
                        store.row_ids()[walls_store.row(k) as usize],
                        walls_store.wall(k),
                        walls_store.facet(k),
                        ContactRecord::new(
                            *walls_store.state(k),
                            walls_store.twist(k),
                            walls_store.is_touching(k),
                        ),
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut wq = world.query::<(&Wall, &WallIndex)>();
        let mut walls: Vec<(u16, Wall)> = wq.iter(world).map(|(w, i)| (i.0, *w)).collect();
        walls.sort_by_key(|w| w.0);
        let list = world.resource::<NeighborList>();
        let state = SimulationState {
            clock: *world.resource::<SimClock>(),
            gravity: world.resource::<Gravity>().0,
            skin: list.skin,
            guards: *world.resource::<Guards>(),
            periodic: world
                .get_resource::<crate::world::PeriodicBox>()
                .copied()
                .unwrap_or_default(),
            materials: world.resource::<Materials>().clone(),
            walls,
            particles,
            pairs,
            wall_pairs,
            next_id: 0,
            rebuilds: list.rebuilds,
        };
        world.resource_mut::<NeighborList>().force_rebuild = true;
        Ok(Self {
            next_id: sim.next_id(),
            ..state
        })
    }

    /// Rebuilds the simulation on `threads` threads; stepping it gives the same bits as
    /// stepping the original.
    pub fn restore(&self, threads: usize) -> Result<Simulation> {
        let state = self;
        let mut sim = Simulation::new(SimulationConfig {
            dt: state.clock.dt,
            gravity: state.gravity,
            skin: state.skin,
            threads,
            materials: state.materials.clone(),
            guards: state.guards,
            periodic: state.periodic,
        })?;
        for (k, (index, wall)) in state.walls.iter().enumerate() {
            if *index as usize != k {
                return Err(UnjamError::invalid(format!(
                    "checkpoint: wall indices must run 0, 1, …; found {index} at place {k}"
                )));
            }
            sim.add_wall(*wall)?;
        }
        let bundles: Vec<ParticleBundle> = state
            .particles
            .iter()
            .map(|p| ParticleBundle {
                particle: Particle,
                id: ParticleId(p.id),
                material: MaterialId(p.material),
                position: Position(p.position),
                velocity: Velocity(p.velocity),
                angular_velocity: AngularVelocity(p.angular_velocity),
                force: crate::world::Force(p.force),
                torque: crate::world::Torque(p.torque),
                radius: Radius(p.radius),
                mass: Mass(p.mass),
                inertia: Inertia(p.inertia),
                fixed: crate::world::Fixed(p.fixed),
            })
            .collect();
        sim.world_mut().spawn_batch(bundles);
        // Contact history by row of the restored table (rows are in the saved order).
        let max_id = state.particles.iter().map(|p| p.id).max().unwrap_or(0) as usize;
        let mut row_of = vec![u32::MAX; max_id + 1];
        for (r, p) in state.particles.iter().enumerate() {
            row_of[p.id as usize] = r as u32;
        }
        let row = |id: u32| row_of.get(id as usize).copied().filter(|&r| r != u32::MAX);
        let pairs: Vec<(u32, u32, ContactRecord)> = state
            .pairs
            .iter()
            .filter_map(|&(a, b, s)| Some((row(a)?, row(b)?, s)))
            .collect();
        let mut wall_pairs: Vec<(u32, u16, u32, ContactRecord)> = state
            .wall_pairs
            .iter()
            .filter_map(|&(a, w, f, s)| Some((row(a)?, w, f, s)))
            .collect();
        wall_pairs.sort_by_key(|p| (p.0, p.1, p.2));
        let ids: Vec<u32> = state.particles.iter().map(|p| p.id).collect();
        let n = ids.len();
        sim.world_mut()
            .insert_resource(ContactStore::from_history(ids, &pairs));
        sim.world_mut()
            .insert_resource(WallContactStore::from_history(n, &wall_pairs));
        sim.world_mut().insert_resource(state.clock);
        let mut list = sim.world_mut().resource_mut::<NeighborList>();
        list.force_rebuild = true;
        list.rebuilds = state.rebuilds;
        // Forces of the last pass are part of the state: no priming pass.
        sim.continue_from(state.next_id);
        Ok(sim)
    }
}
