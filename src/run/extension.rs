//! Extensions from Rust: a user crate adds its own systems to a run and its own columns to
//! `series.csv` without forking, by handing [`Extension`]s to [`run::execute`](crate::run::execute)
//! in [`RunEnv::extensions`](crate::run::RunEnv). `examples/custom_column.rs` shows one.
//!
//! Reads and writes whatever the extension's systems touch; the run layer calls
//! [`Extension::install`] when it builds a run and again when it restores one from a
//! checkpoint, and [`Extension::values`] each time it writes a row.

use std::sync::Arc;

use bevy_ecs::world::World;

use crate::error::Result;
use crate::simulation::Simulation;

/// A piece of a run supplied from Rust: systems and series columns.
pub trait Extension: Send + Sync {
    /// Adds the extension's systems (to the `Protocol` or `Observe` slot, with
    /// [`Simulation::add_systems`]) and the resources they need. Called when the run is
    /// built and again when it is restored from a checkpoint: state the extension keeps must
    /// be derivable from the world, or it will not survive a resume bit-identically.
    fn install(&self, sim: &mut Simulation) -> Result<()>;

    /// The names of its `series.csv` columns (written after the walls' columns); none by
    /// default.
    fn columns(&self) -> Vec<String> {
        Vec::new()
    }

    /// The values of those columns now, one per column, read when a row is written (after the
    /// step the row was sampled at).
    fn values(&self, world: &World) -> Vec<f64> {
        let _ = world;
        Vec::new()
    }
}

/// The extensions of a run, in order.
#[derive(Clone, Default)]
pub struct Extensions(pub Vec<Arc<dyn Extension>>);

impl std::fmt::Debug for Extensions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Extensions({} columns: {:?})",
            self.0.len(),
            self.columns()
        )
    }
}

impl Extensions {
    /// Installs every extension into `sim`.
    pub fn install(&self, sim: &mut Simulation) -> Result<()> {
        self.0.iter().try_for_each(|e| e.install(sim))
    }

    /// Every extension's column names, in order.
    pub fn columns(&self) -> Vec<String> {
        self.0.iter().flat_map(|e| e.columns()).collect()
    }

    /// Every extension's values now, in column order; an extension that gives the wrong
    /// number of values is padded with NaN or cut, so that rows stay whole.
    pub fn values(&self, world: &World) -> Vec<f64> {
        let mut out = Vec::new();
        for e in &self.0 {
            let n = e.columns().len();
            let mut v = e.values(world);
            v.resize(n, f64::NAN);
            out.extend(v);
        }
        out
    }
}

/// The ranks of a decomposed run, as an extension: installed into every run the
/// session builds or restores, so that its contact stage is split over them.
impl Extension for crate::ranks::Ranks {
    fn install(&self, sim: &mut Simulation) -> Result<()> {
        sim.world_mut()
            .insert_resource(crate::ranks::Ranks::new(self.transport.clone()));
        Ok(())
    }
}
