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

/// A [`Transport`] that counts what its rank receives from the others (the bench's measure
/// of the traffic a step costs).
pub struct Counted {
    inner: Arc<dyn Transport>,
    received: std::sync::atomic::AtomicU64,
}

impl Counted {
    /// Counts what passes through `inner`.
    pub fn new(inner: Arc<dyn Transport>) -> Self {
        Self {
            inner,
            received: 0.into(),
        }
    }

    /// Bytes this rank has received from other ranks so far.
    pub fn received(&self) -> u64 {
        self.received.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn count(&self, counts: &[usize], width: usize) {
        let others = counts.iter().sum::<usize>() - counts[self.inner.rank()];
        self.received.fetch_add(
            (others * width) as u64,
            std::sync::atomic::Ordering::Relaxed,
        );
    }
}

impl Transport for Counted {
    fn rank(&self) -> usize {
        self.inner.rank()
    }

    fn size(&self) -> usize {
        self.inner.size()
    }

    fn all_gather_f64(&self, mine: &[f64], counts: &[usize], out: &mut [f64]) {
        self.count(counts, 8);
        self.inner.all_gather_f64(mine, counts, out);
    }

    fn all_gather_u8(&self, mine: &[u8], counts: &[usize], out: &mut [u8]) {
        self.count(counts, 1);
        self.inner.all_gather_u8(mine, counts, out);
    }

    fn barrier(&self) {
        self.inner.barrier();
    }
}

/// The ranks of a decomposed run (a resource; absent in a run of one process).
#[derive(Resource, Clone)]
pub struct Ranks {
    /// The transport between them.
    pub transport: Arc<dyn Transport>,
    /// Whether the pair history of the tasks other ranks ran is out of date here: set by the
    /// contact stage, cleared by [`share_pairs`](crate::physics::share::share_pairs).
    pub pairs_stale: bool,
    /// How evenly the contact stage's work was cut, over the steps so far.
    pub balance: Balance,
}

/// How evenly the contact stage's work falls on the ranks: at each step, the work of the
/// rank with the most (its blocks' pairs, rows and wall pairs) over the mean, 1 where the cut
/// is even; its mean and its largest value over the steps of this session.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Balance {
    /// Steps counted.
    pub steps: u64,
    /// Sum of the steps' ratios (the mean is this over `steps`).
    pub sum: f64,
    /// The largest ratio of one step.
    pub worst: f64,
}

impl Balance {
    /// Counts one step whose largest rank had `ratio` times the mean work.
    pub fn record(&mut self, ratio: f64) {
        self.steps += 1;
        self.sum += ratio;
        self.worst = self.worst.max(ratio);
    }

    /// The mean ratio (1 before any step).
    pub fn mean(&self) -> f64 {
        if self.steps == 0 {
            1.0
        } else {
            self.sum / self.steps as f64
        }
    }
}

impl Ranks {
    /// The ranks of `transport`.
    pub fn new(transport: Arc<dyn Transport>) -> Self {
        Self {
            transport,
            pairs_stale: false,
            balance: Balance::default(),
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

/// The work of the rank with the most over the mean, for blocks of work `costs` cut at
/// `cuts` ([`cut_blocks`]); 1 where there is no work.
pub fn imbalance(costs: &[u64], cuts: &[usize]) -> f64 {
    let total: u64 = costs.iter().sum();
    let most = cuts
        .windows(2)
        .map(|c| costs[c[0]..c[1]].iter().sum::<u64>())
        .max()
        .unwrap_or(0);
    if total == 0 {
        1.0
    } else {
        most as f64 * (cuts.len() - 1) as f64 / total as f64
    }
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
    fn the_imbalance_is_the_largest_share_over_the_mean() {
        // 15 equal blocks over 2 ranks: 8 against a mean of 7.5.
        let costs = [1; 15];
        let cuts = cut_blocks(&costs, 2);
        assert_eq!(imbalance(&costs, &cuts), 8.0 / 7.5);
        assert_eq!(imbalance(&costs, &cut_blocks(&costs, 3)), 1.0);
        assert_eq!(imbalance(&[0, 0], &[0, 1, 2]), 1.0);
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
