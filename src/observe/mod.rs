//! Observables: read-only measurements of the state (SPEC §4), one file each, each a pure
//! function over plain data. (The recording systems and the full SPEC §4 list arrive with the
//! observables issue.)

pub mod center_of_mass;
pub mod coordination;
pub mod kinetic_energy;
pub mod sample;
