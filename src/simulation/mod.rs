//! [`Simulation`]: a bevy `World` with the step schedule, and the checked API through which
//! examples, tests and (later) scenario scripts build and advance a system.
//!
//! Reads and writes the whole world; the physics itself lives in the scheduled systems.

use bevy_ecs::prelude::*;
use bevy_ecs::system::ScheduleSystem;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::physics::broadphase::{NeighborList, single_chunk};
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::schedule::{StageTimes, StepSystems, build_prime_schedule, build_step_schedule};
pub mod column;
mod fix;
pub mod insert;
pub mod packing;
pub mod settle;
mod shear;
pub mod state;
pub mod tile;
mod walls;

use crate::world::{
    AngularVelocity, Fault, Gravity, Guards, Inertia, Mass, MaterialId, Materials, Particle,
    ParticleBundle, ParticleId, PeriodicBox, Position, Radius, SimClock, StepDiagnostics, Threads,
    Velocity, Wall,
};

/// Everything needed to start a simulation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimulationConfig {
    /// Time step Δt, s (the paper: 1e-5).
    pub dt: f64,
    /// Gravity, m/s² (the paper: (0, 0, −9.81)).
    pub gravity: DVec3,
    /// Verlet skin, m (default 0.1 mm = d/10 for the paper's spheres).
    pub skin: f64,
    /// Worker threads for the hot loops (results do not depend on it).
    pub threads: usize,
    /// Material table with per-pair contact parameters.
    pub materials: Materials,
    /// Guard thresholds.
    pub guards: Guards,
    /// Periodic boundaries (default: none).
    pub periodic: PeriodicBox,
}

impl Default for SimulationConfig {
    /// The paper's step and gravity, its contact constants with μ_p = 0.5, all cores.
    fn default() -> Self {
        Self {
            dt: 1e-5,
            gravity: DVec3::new(0.0, 0.0, -crate::units::G),
            skin: 1e-4,
            threads: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            materials: Materials::default(),
            guards: Guards::default(),
            periodic: PeriodicBox::default(),
        }
    }
}

/// The time-step check: Δt against the explicit limit of the stiffest contact present.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityReport {
    /// The limit, s.
    pub limit: f64,
    /// Which contact and mode sets it, e.g. `"glass–wall rolling"`.
    pub stiffest: String,
}

/// A DEM system: the world (particles, walls, resources) and its step schedule.
pub struct Simulation {
    world: World,
    schedule: Schedule,
    prime: Schedule,
    primed: bool,
    limits_checked: bool,
    next_id: u32,
    next_wall: u16,
    executor: crate::schedule::Executor,
}

impl Simulation {
    /// A simulation with no particles and no walls; validates `config`.
    pub fn new(config: SimulationConfig) -> Result<Self> {
        if !(config.dt.is_finite() && config.dt > 0.0) {
            return Err(UnjamError::invalid(format!(
                "time step Δt = {} s must be positive",
                config.dt
            )));
        }
        if !config.gravity.is_finite() {
            return Err(UnjamError::invalid(format!(
                "gravity {} m/s² must be finite",
                crate::units::fmt_vec(config.gravity)
            )));
        }
        if !(config.skin.is_finite() && config.skin > 0.0) {
            return Err(UnjamError::invalid(format!(
                "Verlet skin {} m must be positive",
                config.skin
            )));
        }
        if config.guards.max_overlap_fraction.is_nan() || config.guards.max_overlap_fraction <= 0.0
        {
            return Err(UnjamError::invalid(format!(
                "max_overlap_fraction {} must be positive",
                config.guards.max_overlap_fraction
            )));
        }
        if config.materials.is_empty() {
            return Err(UnjamError::invalid("at least one material is needed"));
        }
        config.materials.validate()?;
        config.periodic.check_shear()?;
        let mut world = World::new();
        world.insert_resource(SimClock::new(config.dt));
        world.insert_resource(Gravity(config.gravity));
        world.insert_resource(Threads::new(config.threads)?);
        world.insert_resource(config.materials);
        world.insert_resource(config.guards);
        world.insert_resource(config.periodic);
        world.insert_resource(NeighborList::new(config.skin));
        world.insert_resource(ContactStore::default());
        world.insert_resource(crate::physics::contact::ContactKernel::default());
        world.insert_resource(WallContactStore::default());
        world.insert_resource(StepDiagnostics::default());
        world.insert_resource(Fault::default());
        world.insert_resource(StageTimes::default());
        let mut sim = Self {
            world,
            schedule: build_step_schedule(),
            prime: build_prime_schedule(),
            primed: false,
            limits_checked: false,
            next_id: 0,
            next_wall: 0,
            executor: crate::schedule::Executor::SingleThreaded,
        };
        sim.initialize_schedules()?;
        Ok(sim)
    }

    fn initialize_schedules(&mut self) -> Result<()> {
        for schedule in [&mut self.schedule, &mut self.prime] {
            if let Err(e) = schedule.initialize(&mut self.world) {
                return Err(UnjamError::new(
                    ErrorKind::Layout,
                    format!(
                        "step schedule: {}",
                        e.to_string(schedule.graph(), &self.world)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Over [`Ranks`](crate::ranks::Ranks), brings the other ranks' contact history here for
    /// what reads the lists between steps (a no-op where it is current). Collective.
    pub fn share_contacts(&mut self) {
        let world = &mut self.world;
        if world
            .get_resource::<crate::ranks::Ranks>()
            .is_some_and(|r| r.pairs_stale)
        {
            world.resource_scope(|world, mut ranks: Mut<crate::ranks::Ranks>| {
                world.resource_scope(|world, mut pairs: Mut<ContactStore>| {
                    let walls = world.resource::<WallContactStore>();
                    crate::physics::share::share_pairs(&mut ranks, &mut pairs, walls);
                });
            });
        }
    }

    /// The world, read-only.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, for systems and tests that need direct access. Adding or removing
    /// particles here is allowed (the broadphase notices); changing a particle's components
    /// set is not.
    pub fn world_mut(&mut self) -> &mut World {
        self.limits_checked = false;
        &mut self.world
    }

    /// One resource of the world, mutably, without giving up the checked time step (unlike
    /// [`Simulation::world_mut`], which makes the next step recheck Δt against the stability
    /// limit, an O(N) pass). Changing [`Materials`] through it also triggers the recheck.
    /// `None` if the world has no such resource.
    pub fn resource_mut<R: Resource<Mutability = bevy_ecs::component::Mutable>>(
        &mut self,
    ) -> Option<Mut<'_, R>> {
        if std::any::TypeId::of::<R>() == std::any::TypeId::of::<Materials>() {
            self.limits_checked = false;
        }
        self.world.get_resource_mut::<R>()
    }

    /// Adds systems to one of the open slots (`Protocol`, `Observe`) of the step.
    pub fn add_systems<M>(
        &mut self,
        slot: StepSystems,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Result<()> {
        if !matches!(slot, StepSystems::Protocol | StepSystems::Observe) {
            return Err(UnjamError::invalid(format!(
                "{slot:?} is a core stage: systems may only be added to Protocol or Observe"
            )));
        }
        self.schedule.add_systems(systems.in_set(slot));
        self.initialize_schedules()
    }

    /// Adds a solid sphere of `radius` (m) and `density` (kg/m³) of material `material` at
    /// `position` with velocity `velocity`; returns its id.
    pub fn add_sphere(
        &mut self,
        material: u16,
        position: DVec3,
        radius: f64,
        density: f64,
        velocity: DVec3,
    ) -> Result<ParticleId> {
        self.spawn_spheres(material, radius, density, [(position, velocity)])
            .map(|ids| ids[0])
    }

    /// Adds many solid spheres of one radius at once; returns their ids in order.
    pub fn spawn_spheres(
        &mut self,
        material: u16,
        radius: f64,
        density: f64,
        states: impl IntoIterator<Item = (DVec3, DVec3)>,
    ) -> Result<Vec<ParticleId>> {
        self.spawn_sized_spheres(
            material,
            density,
            states.into_iter().map(|(x, v)| (x, v, radius)),
        )
    }

    /// Adds many solid spheres at once, each (position m, velocity m/s, radius m); returns
    /// their ids in order.
    pub fn spawn_sized_spheres(
        &mut self,
        material: u16,
        density: f64,
        states: impl IntoIterator<Item = (DVec3, DVec3, f64)>,
    ) -> Result<Vec<ParticleId>> {
        if !(density.is_finite() && density > 0.0) {
            return Err(UnjamError::invalid(format!(
                "density {} kg/m³ must be positive",
                crate::units::fmt_number(density)
            )));
        }
        let n = self.world.resource::<Materials>().len();
        if material as usize >= n {
            return Err(UnjamError::invalid(format!(
                "material {material} does not exist ({n} materials)"
            )));
        }
        let mut bundles = Vec::new();
        for (x, v, radius) in states {
            if !(radius.is_finite() && radius > 0.0) {
                return Err(UnjamError::invalid(format!(
                    "sphere radius {} m must be positive",
                    crate::units::fmt_number(radius)
                )));
            }
            if !(x.is_finite() && v.is_finite()) {
                return Err(UnjamError::invalid(format!(
                    "sphere at {} m with velocity {} m/s: state must be finite",
                    crate::units::fmt_vec(x),
                    crate::units::fmt_vec(v)
                )));
            }
            let id = self.next_id;
            self.next_id = self.next_id.checked_add(1).ok_or_else(|| {
                UnjamError::invalid("more than 2³² particles were created in this run")
            })?;
            bundles.push(
                ParticleBundle::solid_sphere(id, material, x, radius, density).with_velocity(v),
            );
        }
        let ids = bundles.iter().map(|b| b.id).collect();
        self.world.spawn_batch(bundles);
        self.limits_checked = false;
        Ok(ids)
    }

    /// Removes the particles with the given ids (unknown ids are ignored); returns how many
    /// were removed. Every other contact keeps its history.
    pub fn remove_particles(&mut self, ids: &[ParticleId]) -> usize {
        let wanted: rustc_hash::FxHashSet<u32> = ids.iter().map(|i| i.0).collect();
        let mut q = self
            .world
            .query_filtered::<(Entity, &ParticleId), With<Particle>>();
        let doomed: Vec<Entity> = q
            .iter(&self.world)
            .filter(|(_, id)| wanted.contains(&id.0))
            .map(|(e, _)| e)
            .collect();
        for &e in &doomed {
            self.world.despawn(e);
        }
        doomed.len()
    }

    /// Number of particles.
    pub fn particle_count(&mut self) -> usize {
        let mut q = self.world.query_filtered::<(), With<Particle>>();
        q.iter(&self.world).count()
    }

    /// Physical time, s.
    pub fn time(&self) -> f64 {
        self.world.resource::<SimClock>().time
    }

    /// Steps completed.
    pub fn steps(&self) -> u64 {
        self.world.resource::<SimClock>().step
    }

    /// Time step, s.
    pub fn dt(&self) -> f64 {
        self.world.resource::<SimClock>().dt
    }

    /// Rebuilds the neighbour lists now (carrying history over), without stepping.
    pub fn rebuild_neighbor_list(&mut self) -> Result<()> {
        use bevy_ecs::system::RunSystemOnce;
        self.world.resource_mut::<NeighborList>().force_rebuild = true;
        self.world
            .run_system_once(crate::physics::broadphase::update_neighbor_list)
            .map_err(|e| UnjamError::new(ErrorKind::Layout, e.to_string()))?;
        self.take_fault()
    }

    /// Wall time per stage since the start (or the last [`Simulation::reset_profile`]).
    pub fn profile(&self) -> &StageTimes {
        self.world.resource::<StageTimes>()
    }

    /// Zeroes the per-stage wall-time totals.
    pub fn reset_profile(&mut self) {
        *self.world.resource_mut::<StageTimes>() = StageTimes::default();
    }

    /// Number of neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.world.resource::<NeighborList>().rebuilds
    }

    /// Checks Δt against the explicit stability limit of the stiffest contact between the
    /// particles and walls present (see
    /// [`ContactParams::stability_limit`](crate::world::ContactParams::stability_limit)).
    pub fn stability(&mut self) -> StabilityReport {
        let materials = self.world.resource::<Materials>().clone();
        // Per material: the smallest mass, radius and inertia present (the stiffest case).
        let mut least: Vec<Option<(f64, f64, f64)>> = vec![None; materials.len()];
        let mut q = self
            .world
            .query::<(&MaterialId, &Mass, &Radius, &Inertia)>();
        for (mat, m, r, i) in q.iter(&self.world) {
            let e = least[mat.0 as usize].get_or_insert((m.0, r.0, i.0));
            *e = (e.0.min(m.0), e.1.min(r.0), e.2.min(i.0));
        }
        let mut wq = self.world.query::<&Wall>();
        let wall_materials: Vec<u16> = wq.iter(&self.world).map(|w| w.material).collect();
        // Nonlinear laws are checked at the deepest overlap the guard lets through.
        let fraction = self
            .world
            .resource::<crate::world::Guards>()
            .max_overlap_fraction;
        let mut best = StabilityReport {
            limit: f64::INFINITY,
            stiffest: "no contact".into(),
        };
        // Keeps the stiffest mode; `what` names the pair only when it is kept.
        let mut consider = |(limit, mode): (f64, &str), what: &dyn Fn() -> String| {
            if limit < best.limit {
                best = StabilityReport {
                    limit,
                    stiffest: format!("{} {mode}", what()),
                };
            }
        };
        for (a, pa) in least.iter().enumerate() {
            let Some((m, r, i)) = *pa else { continue };
            let name_a = materials.name(a as u16);
            for (b, pb) in least.iter().enumerate().skip(a) {
                let Some(partner) = *pb else { continue };
                let overlap = fraction * r.min(partner.1);
                let mode = materials.pair(a as u16, b as u16).stability_limit(
                    m,
                    r,
                    i,
                    Some(partner),
                    overlap,
                );
                consider(mode, &|| format!("{name_a}–{}", materials.name(b as u16)));
            }
            for &w in &wall_materials {
                let mode = materials
                    .pair(a as u16, w)
                    .stability_limit(m, r, i, None, fraction * r);
                consider(mode, &|| format!("{name_a}–wall({})", materials.name(w)));
            }
        }
        best
    }

    /// The whole-sphere stability check over the contacts touching now (see
    /// [`observe::stability`](crate::observe::stability)): each sphere's 6 × 6 block of its
    /// contacts' springs and dashpots at this Δt.
    pub fn whole_sphere_stability(&mut self) -> crate::observe::stability::StabilityCheck {
        self.share_contacts();
        crate::observe::stability::check_world(&mut self.world)
    }

    fn check_time_step(&mut self) -> Result<()> {
        let report = self.stability();
        let dt = self.dt();
        if dt >= report.limit {
            return Err(UnjamError::new(
                ErrorKind::TimeStepTooLarge,
                format!(
                    "time step Δt = {dt:.4e} s is above the stability limit {:.4e} s of the \
                     stiffest contact ({}); use Δt < {:.4e} s",
                    report.limit, report.stiffest, report.limit
                ),
            ));
        }
        self.limits_checked = true;
        Ok(())
    }

    fn take_fault(&mut self) -> Result<()> {
        match self.world.resource_mut::<Fault>().0.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Runs the step schedule on `executor` (see [`Executor`](crate::schedule::Executor)).
    pub fn set_executor(&mut self, executor: crate::schedule::Executor) -> Result<()> {
        crate::schedule::set_executor(&mut self.schedule, executor);
        self.executor = executor;
        self.initialize_schedules()
    }

    /// How the contact stage evaluates particle pairs (the default is
    /// [`ContactKernel::default`](crate::physics::contact::ContactKernel): batched, on
    /// AVX-512 on an AMD processor that has it, else on AVX2 where the machine has it; every
    /// choice gives the same bits).
    pub fn contact_kernel(&self) -> crate::physics::contact::ContactKernel {
        *self
            .world
            .resource::<crate::physics::contact::ContactKernel>()
    }

    /// Chooses the kernel of the particle–particle contacts (both give the same bits).
    pub fn set_contact_kernel(&mut self, kernel: crate::physics::contact::ContactKernel) {
        self.world.insert_resource(kernel);
    }

    /// Changes the Verlet skin (m) and forces a rebuild at the next step.
    pub fn set_skin(&mut self, skin: f64) -> Result<()> {
        if !(skin.is_finite() && skin > 0.0) {
            return Err(UnjamError::invalid(format!(
                "Verlet skin {skin} m must be positive"
            )));
        }
        let mut list = self.world.resource_mut::<NeighborList>();
        list.skin = skin;
        list.force_rebuild = true;
        Ok(())
    }

    /// Advances one step of Δt. Refuses to start with a time step above the stability limit;
    /// stops with an error naming the particle on a non-finite state or a runaway overlap.
    pub fn step(&mut self) -> Result<()> {
        if !self.limits_checked {
            self.check_time_step()?;
        }
        if !self.primed {
            let mut clock = *self.world.resource::<SimClock>();
            let dt = clock.history_dt;
            clock.history_dt = 0.0;
            self.world.insert_resource(clock);
            self.prime.run(&mut self.world);
            self.world.resource_mut::<SimClock>().history_dt = dt;
            self.primed = true;
            self.take_fault()?;
        }
        // Run the whole step on the pool, so that the systems' own `install` calls are inline
        // and no step pays a hand-over between the caller's thread and a pool thread.
        // The multi-threaded executor blocks its calling thread while bevy's pool runs the
        // systems, and those hand their loops to the rayon pool: run it from outside the pool,
        // or a one-thread pool would wait on itself.
        let pool = self.world.resource::<Threads>().0.clone();
        let (schedule, world) = (&mut self.schedule, &mut self.world);
        match self.executor {
            crate::schedule::Executor::SingleThreaded => pool.install(|| schedule.run(world)),
            crate::schedule::Executor::MultiThreaded => schedule.run(world),
        }
        self.world.clear_trackers();
        self.take_fault()
    }

    /// Advances `steps` steps, stopping at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Copies of every particle's state, sorted by id.
    pub fn particles(&mut self) -> Vec<ParticleState> {
        let mut q = self.world.query_filtered::<(
            &ParticleId,
            &Position,
            &Velocity,
            &AngularVelocity,
            &Radius,
            &Mass,
            &MaterialId,
        ), With<Particle>>();
        let mut out: Vec<ParticleState> = q
            .iter(&self.world)
            .map(|(id, x, v, w, r, m, k)| ParticleState {
                id: id.0,
                position: x.0,
                velocity: v.0,
                angular_velocity: w.0,
                radius: r.0,
                mass: m.0,
                material: k.0,
            })
            .collect();
        out.sort_by_key(|p| p.id);
        out
    }

    /// A hash of the exact bits of every particle's position, velocity and angular velocity,
    /// in id order: equal hashes mean bit-identical states.
    pub fn state_hash(&mut self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for p in self.particles() {
            eat(p.id as u64);
            for v in [p.position, p.velocity, p.angular_velocity] {
                eat(v.x.to_bits());
                eat(v.y.to_bits());
                eat(v.z.to_bits());
            }
        }
        h
    }

    /// Contiguous slices of positions and ids (one table), for read-only analysis.
    pub fn positions(&mut self) -> Result<Vec<(u32, DVec3)>> {
        let mut q = self
            .world
            .query_filtered::<(&ParticleId, &Position), With<Particle>>();
        let chunk = match q.contiguous_iter(&self.world) {
            Ok(it) => single_chunk(it, |c| c.0.len())?,
            Err(e) => return Err(UnjamError::new(ErrorKind::Layout, e.to_string())),
        };
        Ok(chunk
            .map(|(ids, x)| ids.iter().zip(x).map(|(i, x)| (i.0, x.0)).collect())
            .unwrap_or_default())
    }
}

/// One particle's state, copied out of the world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParticleState {
    /// Stable id.
    pub id: u32,
    /// Centre, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Its material (species): the index into the run's material table.
    pub material: u16,
}

impl Simulation {
    /// Materials as they are now.
    pub fn materials(&self) -> &Materials {
        self.world.resource::<Materials>()
    }

    /// Replaces the material table (e.g. to switch friction between protocol stages); the
    /// contact history is kept, and springs above a lowered Coulomb cap are cut back at the
    /// next force pass.
    pub fn set_materials(&mut self, materials: Materials) -> Result<()> {
        materials.validate()?;
        if materials.len() != self.materials().len() {
            return Err(UnjamError::invalid(format!(
                "set_materials: {} materials given, the simulation has {}",
                materials.len(),
                self.materials().len()
            )));
        }
        self.world.insert_resource(materials);
        self.limits_checked = false;
        Ok(())
    }

    /// Gravity, m/s².
    pub fn gravity(&self) -> DVec3 {
        self.world.resource::<Gravity>().0
    }

    /// The next particle id to be assigned (for checkpoints).
    pub(crate) fn next_id(&self) -> u32 {
        self.next_id
    }

    /// Marks this simulation as restored from a checkpoint: ids continue from `next_id`, and
    /// the stored forces of the last pass stand (no priming pass before the first step).
    pub(crate) fn continue_from(&mut self, next_id: u32) {
        self.next_id = next_id;
        self.primed = true;
    }
}
