//! Tests of the scenario layer: the Rhai API, the shipped scenarios at a tiny scale, the
//! extraction protocol, checkpoint/resume bit-identity, and the `unjam` command's handling
//! of bad input.

mod api;
mod bad_input;
mod cli;
mod common;
mod contact_laws;
mod examples;
mod extension;
mod extraction;
mod fields;
mod full_disk;
mod kill_soak;
mod meshes;
mod periodic;
mod preparation;
mod protocol_once;
mod report;
mod resume;
mod shear;
mod shipped;
mod silo;
mod sizes;
mod species;
mod studies;
