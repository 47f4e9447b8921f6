//! # unjam — discrete-element simulations of frictional spheres on a bevy_ecs schedule
//!
//! Built to reproduce Salinas et al., *Unjamming in a 3D granular system* (MercuryDPM in the
//! paper): 30 000 frictional spheres settle in a box, then are pulled out from the bottom half.
//! Physics is SI inside; [`units`] converts to the paper's reduced units.
//!
//! ## Architecture map
//!
//! - [`world`] — data only. Particles are entities that all carry the same components
//!   ([`ParticleBundle`](world::ParticleBundle): [`Position`](world::Position),
//!   [`Velocity`](world::Velocity), [`AngularVelocity`](world::AngularVelocity),
//!   [`Force`](world::Force), [`Torque`](world::Torque), [`Radius`](world::Radius),
//!   [`Mass`](world::Mass), [`Inertia`](world::Inertia), [`ParticleId`](world::ParticleId),
//!   [`MaterialId`](world::MaterialId)), so they live in one bevy table and every hot system
//!   takes each component as one contiguous slice (`contiguous_iter_mut` +
//!   `bypass_change_detection`). Walls are entities with a [`Wall`](world::Wall) (a plane, a
//!   plane with a hole, or a cylinder; fixed, moving, spinning or servo-driven). Contact constants are per material pair in [`Materials`](world::Materials).
//! - [`schedule`] — the one place that orders a step:
//!   `Protocol → KickDrift → Broadphase → Contacts → BodyForces → Kick → Check → Observe`
//!   ([`StepSystems`](schedule::StepSystems)), single-threaded executor, ambiguity
//!   detection as an error. Parallelism is inside systems (rayon, fixed chunking).
//! - [`physics`] — the systems: [`broadphase`](physics::broadphase) (cell list + Verlet skin),
//!   [`contact`](physics::contact) (the contact law, one file per part with its typed
//!   parameters; the pair loops in [`kernel`](physics::contact::kernel); the pair-keyed
//!   stores), [`tasks`](physics::tasks) (the contact stage's block tasks),
//!   [`forces`](physics::forces), [`integrate`](physics::integrate) (velocity Verlet and the
//!   finite-state guard).
//! - [`protocol`] — actions that change the state: placement (fill), outflow and the extraction system
//!   ([`extract_particles`](protocol::extract::extract_particles), in the `Protocol` slot).
//! - [`observe`] — read-only observables (protocol §4) and the time-series recorder
//!   ([`record_samples`](observe::sample::record_samples), in the `Observe` slot).
//! - [`io`] — file formats only: atomic writes, append-only CSV logs, VTU/VTP/PVD encoders.
//! - [`run`] — the run layer, no Rhai: executes a [`RunSpec`](run::plan::RunSpec) into a run
//!   folder (manifest, series, snapshots, checkpoints) and resumes it bit-identically;
//!   [`trigger`] is the one periodic trigger it and the systems use.
//! - [`scenario`] — Rhai scripts: the API that builds run plans, and the criteria.
//! - [`Simulation`] — the checked API: build a system, step it, get errors instead of panics;
//!   [`simulation`] also holds what drives one: the paper's column, settling, insertion and
//!   the packing cache.
//!
//! ## Contacts: a pair-keyed resource, not entities (measured)
//!
//! The design card asked to measure contact entities against a pair-keyed contact resource.
//! Both run the same contact law over the same settled 30 000-sphere packing
//! (`cargo bench --bench contact_storage`, see `benches/README.md`):
//!
//! //! | 30 000 spheres, 1 thread | pair-keyed resource | contact entities |
//! |---|---|---|
//! | force loop over all candidate pairs | 4.42 ms | 4.06 ms |
//! | rebuild | 23.9 ms (the whole broadphase: binning, re-sorting, pair search, history) | 27.9 ms for despawning and respawning the contacts with their history alone, on top of the same binning and search |
//!
//! The loops run at the same speed (±10 % noise on this machine): both are struct-of-arrays
//! slices. Entities cost more than the whole rebuild again at every neighbour-list rebuild
//! (every ~15 steps while a column is poured), and the contact stage reorders pairs by block
//! at each build, which entities would turn into more churn.
//!
//! Contacts therefore live in [`ContactStore`](physics::contact::ContactStore): struct-of-arrays
//! indexed by pair, keyed by the two particles' stable ids, with history carried across
//! neighbour-list rebuilds by that key (so it survives removals of other particles).
//!
//! ## Determinism
//!
//! Every parallel loop works on fixed chunks (independent of the thread count) and writes only
//! its own slots; per-particle force sums run over the pairs in a fixed order. The same initial
//! state gives bit-identical trajectories for any number of threads.
// Denied everywhere; allowed only where the contact stage calls its kernel compiled for a
// SIMD instruction set the CPU has just reported, and for its cache-prefetch hint
// (`physics::forces`).
#![deny(unsafe_code)]
#![deny(missing_docs)]

#[cfg(test)]
mod architecture_test;
pub mod bench;
pub mod error;
pub mod io;
pub mod observe;
pub mod physics;
pub mod protocol;
pub mod ranks;
pub mod report;
pub mod run;
pub mod scenario;
pub mod schedule;
pub mod simulation;
pub mod trigger;
pub mod units;
pub mod world;

pub use error::{ErrorKind, Result, UnjamError};
pub use simulation::{ParticleState, Simulation, SimulationConfig, StabilityReport};
