//! The material table: the names of a run's materials and one [`ContactParams`] per pair of
//! them (particle species and wall materials share one index space).
//!
//! Data only; read by the contact systems in [`physics`](crate::physics) for every contact.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::world::material::ContactParams;

/// The material table: names and one [`ContactParams`] per unordered pair of materials
/// (particle species and wall materials share one index space).
#[derive(Resource, Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Materials {
    names: Vec<String>,
    table: Vec<ContactParams>,
}

impl Default for Materials {
    /// One material, `"glass"`, with the paper's constants ([`ContactParams::default`]).
    fn default() -> Self {
        Self::uniform("glass", ContactParams::default())
    }
}

impl Materials {
    /// Index of the run's first material, that of the spheres which name no species.
    /// Further species and the walls' own materials follow it in declaration order (and
    /// `"walls"`, for the walls' own friction, after them). Every place that means "the first
    /// material" says `Materials::SPHERES`.
    pub const SPHERES: u16 = 0;

    /// A single material whose self-contact (and wall contact) uses `params`.
    pub fn uniform(name: &str, params: ContactParams) -> Self {
        Self {
            names: vec![name.to_string()],
            table: vec![params],
        }
    }

    /// Adds a material whose contacts with every existing material (and itself) use `params`;
    /// returns its index.
    pub fn add(&mut self, name: &str, params: ContactParams) -> u16 {
        let n = self.names.len();
        let mut table = Vec::with_capacity((n + 1) * (n + 1));
        for a in 0..=n {
            for b in 0..=n {
                table.push(if a < n && b < n {
                    self.table[a * n + b]
                } else {
                    params
                });
            }
        }
        self.names.push(name.to_string());
        self.table = table;
        n as u16
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True if there is no material.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Name of material `id`.
    pub fn name(&self, id: u16) -> &str {
        &self.names[id as usize]
    }

    /// Sets the parameters of the pair (a, b) (and (b, a)).
    pub fn set_pair(&mut self, a: u16, b: u16, params: ContactParams) -> Result<()> {
        params.validate()?;
        let n = self.len();
        if a as usize >= n || b as usize >= n {
            return Err(UnjamError::invalid(format!(
                "material pair ({a}, {b}) does not exist: there are {n} materials"
            )));
        }
        self.table[a as usize * n + b as usize] = params;
        self.table[b as usize * n + a as usize] = params;
        Ok(())
    }

    /// Parameters of the pair (a, b).
    #[inline]
    pub fn pair(&self, a: u16, b: u16) -> &ContactParams {
        &self.table[a as usize * self.names.len() + b as usize]
    }

    /// Parameters of the spheres with themselves.
    pub fn spheres(&self) -> &ContactParams {
        self.pair(Self::SPHERES, Self::SPHERES)
    }

    /// Whether a pair's laws include a twisting part, built in or of one's own (then the
    /// contacts keep a twist spring).
    pub fn twists(&self) -> bool {
        self.table.iter().any(|p| {
            p.model.twisting != crate::world::contact_model::TwistingLaw::None
                || p.model.own_kind() == Some(crate::world::contact_part::PartKind::Twisting)
        })
    }

    /// The dense table, row-major `[a * len + b]`, for the hot loops.
    pub fn table(&self) -> &[ContactParams] {
        &self.table
    }

    /// Checks every pair's parameters.
    pub fn validate(&self) -> Result<()> {
        for a in 0..self.len() {
            for b in a..self.len() {
                self.pair(a as u16, b as u16).validate().map_err(|e| {
                    UnjamError::invalid(format!(
                        "materials {} – {}: {}",
                        self.names[a], self.names[b], e.message
                    ))
                })?;
            }
        }
        Ok(())
    }
}
