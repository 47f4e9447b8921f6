//! The physics stages of a step: neighbour search ([`broadphase`]), contact laws and storage
//! ([`contact`]), force accumulation ([`forces`]) and integration ([`integrate`]).
//!
//! Nothing here imports `script` or `io`. The order of these systems is set in
//! [`schedule`](crate::schedule) only.

pub mod broadphase;
pub mod contact;
pub mod forces;
pub mod integrate;
pub mod tasks;
