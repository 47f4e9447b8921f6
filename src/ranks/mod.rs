//! One system over several processes (ranks): the [`Transport`] that moves numbers between
//! them, the [`Ranks`] resource a decomposed run carries, and the cut of the contact stage's
//! blocks into runs of whole blocks, one per rank ([`cut_blocks`]).
//!
//! Every rank holds the whole state: positions, velocities, spins, walls, the neighbour list
//! and the contact history (replicated data, as DL_POLY Classic and the first parallel MD codes
//! did). What is split is the contact stage, nine tenths of a step: each rank evaluates the
//! tasks of its own blocks only (`physics::forces`), then every rank gets every other
//! rank's rows of force and torque and its wall contacts (`physics::share`), so everything after the
//! contact stage — integration, walls, extraction, observables — runs on identical data on
//! every rank. A row receives the same additions in the same order as in one process (the
//! block tasks fix that order), so the bits are those of one process for any rank count.
//! The pair history of the tasks a rank did not run is gathered only when something else
//! reads it: a rebuild of the lists, an observable, a checkpoint ([`Ranks::pairs_stale`]).
//!
//! Reads and writes nothing in the world by itself. Transports: [`threads`] (ranks as threads
//! of one process, for tests and for Rust users) and, with the `mpi` feature, `mpi` (Open MPI
//! through the `mpi` crate).

use std::ops::Range;
use std::sync::Arc;

use bevy_ecs::prelude::*;

#[cfg(feature = "mpi")]
pub mod mpi;
pub mod threads;

/// Moves numbers between the ranks of one run. Every call is collective: every rank makes
/// the same calls in the same order (they run the same code on the same state).
pub trait Transport: Send + Sync {
    /// This rank, 0-based.
    fn rank(&self) -> usize;
    /// How many ranks.
    fn size(&self) -> usize;
    /// Every rank's `mine` into `out`, rank 0's first: `counts[k]` is rank k's length,
    /// known to every rank, and `out` is as long as their sum.
    fn all_gather_f64(&self, mine: &[f64], counts: &[usize], out: &mut [f64]);
    /// [`all_gather_f64`](Self::all_gather_f64) for bytes.
    fn all_gather_u8(&self, mine: &[u8], counts: &[usize], out: &mut [u8]);
    /// Waits until every rank has called it.
    fn barrier(&self);
}

/// The ranks of a decomposed run (a resource; absent in a run of one process).
#[derive(Resource, Clone)]
pub struct Ranks {
    /// The transport between them.
    pub transport: Arc<dyn Transport>,
    /// Whether the pair history of the tasks other ranks ran is out of date here: set by the
    /// contact stage, cleared by [`share_pairs`](crate::physics::share::share_pairs).
    pub pairs_stale: bool,
}

impl Ranks {
    /// The ranks of `transport`.
    pub fn new(transport: Arc<dyn Transport>) -> Self {
        Self {
            transport,
            pairs_stale: false,
        }
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.transport.rank()
    }

    /// How many ranks.
    pub fn size(&self) -> usize {
        self.transport.size()
    }
}

impl std::fmt::Debug for Ranks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Ranks({} of {})", self.rank(), self.size())
    }
}

/// Cuts blocks of work `costs` into `ranks` runs of whole blocks with sums as near equal as
/// whole blocks allow: rank k gets blocks `cuts[k]..cuts[k + 1]` (empty where there are more
/// ranks than blocks). Run k ends at the first block boundary whose prefix sum reaches k + 1
/// shares of the total. A function of the costs alone, so every rank computes the same cut.
pub fn cut_blocks(costs: &[u64], ranks: usize) -> Vec<usize> {
    let total: u128 = costs.iter().map(|&c| c as u128).sum();
    let mut cuts = vec![0; ranks + 1];
    let (mut b, mut prefix) = (0usize, 0u128);
    for (k, cut) in cuts.iter_mut().enumerate().skip(1) {
        // Blocks while the prefix stays at or below k shares (prefix · ranks ≤ k · total),
        // and the block that crosses it if that lands nearer the share.
        while b < costs.len() {
            let next = prefix + costs[b] as u128;
            let share = k as u128 * total;
            if next * ranks as u128 <= share
                || (prefix * (ranks as u128) < share
                    && next * ranks as u128 - share < share - prefix * ranks as u128)
            {
                prefix = next;
                b += 1;
            } else {
                break;
            }
        }
        *cut = if k == ranks { costs.len() } else { b };
    }
    cuts
}

/// The rows `blocks[cuts[k]]..blocks[cuts[k + 1]]` of each rank k, where `blocks` holds each
/// block's first row and then the row count.
pub fn rank_rows(blocks: &[u32], cuts: &[usize]) -> Vec<Range<usize>> {
    cuts.windows(2)
        .map(|c| blocks[c[0]] as usize..blocks[c[1]] as usize)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_covers_every_block_once_in_order() {
        for costs in [
            vec![5u64; 15],
            vec![1, 100, 1, 1, 1],
            vec![7],
            vec![],
            (1..40).collect(),
        ] {
            for ranks in 1..6 {
                let cuts = cut_blocks(&costs, ranks);
                assert_eq!(cuts.len(), ranks + 1);
                assert_eq!((cuts[0], cuts[ranks]), (0, costs.len()));
                assert!(cuts.windows(2).all(|c| c[0] <= c[1]), "{cuts:?}");
            }
        }
    }

    #[test]
    fn equal_blocks_are_shared_out_evenly() {
        // 15 blocks of one cost over 2 ranks: 7 and 8 (or 8 and 7); over 3: 5 each.
        let cuts = cut_blocks(&[1; 15], 3);
        assert_eq!(cuts, vec![0, 5, 10, 15]);
        let cuts = cut_blocks(&[1; 15], 2);
        assert!(cuts == vec![0, 7, 15] || cuts == vec![0, 8, 15], "{cuts:?}");
        // Ten times the cost in the first block: it is a rank's share alone.
        let cuts = cut_blocks(&[10, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], 2);
        assert_eq!(cuts, vec![0, 1, 11]);
    }
}
