//! Ranks as MPI processes (feature `mpi`): a [`Transport`] over Open MPI's world
//! communicator, through the `mpi` crate (rsmpi). `mpirun -np N unjam script.rhai` starts N
//! processes; each calls [`MpiRanks::start`] once.
//!
//! Reads and writes nothing but the messages.

// The communicator is a handle that rsmpi does not mark Send or Sync. MPI is initialised
// with `MPI_THREAD_SERIALIZED` and every call here comes from the one thread that runs the
// step at a time, which is what that level allows.
#![allow(unsafe_code)]

use std::sync::Arc;

use mpi::Threading;
use mpi::datatype::PartitionMut;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::{Communicator, CommunicatorCollectives, Equivalence};

use super::Transport;

/// This process's place among the MPI ranks; MPI is finalised when it is dropped.
pub struct MpiRanks {
    world: SimpleCommunicator,
    rank: usize,
    size: usize,
    _universe: Universe,
}

// SAFETY: see the file header (serialised calls at MPI_THREAD_SERIALIZED).
unsafe impl Send for MpiRanks {}
// SAFETY: as above.
unsafe impl Sync for MpiRanks {}

impl MpiRanks {
    /// Whether this process was started by an MPI launcher (`mpirun`, `srun`): Open MPI, PMI
    /// and PMIx each set a rank variable.
    pub fn launched() -> bool {
        ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
            .iter()
            .any(|v| std::env::var_os(v).is_some())
    }

    /// Initialises MPI (at most once in a process). Returns None when MPI cannot give the
    /// serialised threading this needs.
    pub fn start() -> Option<Arc<MpiRanks>> {
        let (universe, threading) = mpi::initialize_with_threading(Threading::Serialized)?;
        if threading < Threading::Serialized {
            return None;
        }
        let world = universe.world();
        Some(Arc::new(MpiRanks {
            rank: world.rank() as usize,
            size: world.size() as usize,
            world,
            _universe: universe,
        }))
    }

    /// Ends every rank of the job with exit status `code` (after an error on one rank, the
    /// others would wait for it forever).
    pub fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }

    fn gather<T: Equivalence + Copy>(&self, mine: &[T], counts: &[usize], out: &mut [T]) {
        let counts: Vec<i32> = counts.iter().map(|&c| c as i32).collect();
        let displs: Vec<i32> = counts
            .iter()
            .scan(0i32, |at, &c| {
                let d = *at;
                *at += c;
                Some(d)
            })
            .collect();
        let mut part = PartitionMut::new(out, &counts[..], &displs[..]);
        self.world.all_gather_varcount_into(mine, &mut part);
    }
}

impl Transport for MpiRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn all_gather_f64(&self, mine: &[f64], counts: &[usize], out: &mut [f64]) {
        self.gather(mine, counts, out);
    }

    fn all_gather_u8(&self, mine: &[u8], counts: &[usize], out: &mut [u8]) {
        self.gather(mine, counts, out);
    }

    fn barrier(&self) {
        self.world.barrier();
    }
}
