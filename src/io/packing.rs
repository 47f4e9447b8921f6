//! A packing file: the particles' states, the walls they sit in and a description of how they
//! were made (postcard, compact binary), used to cache the settled packing that benchmarks and
//! examples start from. Plain data: nothing here knows how a packing is built.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::atomic::write_atomic;
use crate::simulation::ParticleState;
use crate::world::Wall;

/// Format version, bumped when the layout changes (old caches are then rebuilt).
pub const PACKING_VERSION: u32 = 2;

/// Particle states plus the walls they sit in.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Packing {
    /// [`PACKING_VERSION`] at writing.
    pub version: u32,
    /// What made it (the builder's parameters, as text): a cache is used only by a builder
    /// that describes itself the same way.
    pub made_by: String,
    /// The walls, in index order.
    pub walls: Vec<Wall>,
    /// Physical time of the state, s.
    pub time: f64,
    /// The particles, in id order.
    pub particles: Vec<ParticleState>,
}

impl Packing {
    /// Writes the packing atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = postcard::to_stdvec(self).map_err(|e| {
            UnjamError::new(
                ErrorKind::Io,
                format!("{}: cannot encode packing: {e}", path.display()),
            )
        })?;
        write_atomic(path, &bytes)
    }

    /// Reads a packing; an error names the file and says what is wrong with it.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display())))?;
        let p: Packing = postcard::from_bytes(&bytes).map_err(|e| {
            UnjamError::new(
                ErrorKind::Io,
                format!("{}: not a packing file: {e}", path.display()),
            )
        })?;
        if p.version != PACKING_VERSION {
            return Err(UnjamError::new(
                ErrorKind::Io,
                format!(
                    "{}: packing version {} (expected {PACKING_VERSION})",
                    path.display(),
                    p.version
                ),
            ));
        }
        Ok(p)
    }
}
