//! Reading and writing files. Nothing here runs physics.

pub mod atomic;
pub mod compressed;
pub mod packing;
pub mod series;
pub mod snapshot;
pub mod vtk;
