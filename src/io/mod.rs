//! Reading and writing files, and handing back the memory a large load freed. Nothing here
//! runs physics.

pub mod atomic;
pub mod compressed;
pub mod memory;
pub mod series;
pub mod stl;
pub mod vtk;
