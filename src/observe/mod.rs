//! Observables: read-only measurements of the state (protocol §4), one file each, each a pure
//! function over plain data. [`sample`] gathers the cheap ones into one time-series row and
//! holds the recording system; [`distributions`] holds the histograms (normal force, ζ, chain
//! length) of the detail rows.

pub mod center_of_mass;
pub mod columns;
pub mod contact_forces;
pub mod coordination;
pub mod distributions;
pub mod fields;
pub mod force_chains;
pub mod force_chains_peters;
pub mod gini;
pub mod kinetic_energy;
pub mod packing_fraction;
pub mod region;
pub mod sample;
pub mod shear;
pub mod species;
pub mod stability;
pub mod wall_loads;
