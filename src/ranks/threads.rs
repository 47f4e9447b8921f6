//! Ranks as threads of one process: a [`Transport`] over shared memory, for tests and for
//! Rust users who want the decomposition without MPI. Each rank is one thread that owns its
//! own [`Simulation`](crate::Simulation); a collective waits for all of them.
//!
//! Reads and writes only its own exchange slots.

use std::sync::{Arc, Barrier, Mutex};

use super::Transport;

/// The slots of one exchange, one per rank.
struct Exchange {
    f64s: Vec<Vec<f64>>,
    u8s: Vec<Vec<u8>>,
}

/// One rank of a group made by [`ThreadRanks::group`].
pub struct ThreadRanks {
    rank: usize,
    size: usize,
    shared: Arc<(Mutex<Exchange>, Barrier)>,
}

impl ThreadRanks {
    /// `size` ranks that exchange through shared memory; hand one to each thread.
    pub fn group(size: usize) -> Vec<Arc<dyn Transport>> {
        let shared = Arc::new((
            Mutex::new(Exchange {
                f64s: vec![Vec::new(); size],
                u8s: vec![Vec::new(); size],
            }),
            Barrier::new(size),
        ));
        (0..size)
            .map(|rank| {
                Arc::new(ThreadRanks {
                    rank,
                    size,
                    shared: shared.clone(),
                }) as Arc<dyn Transport>
            })
            .collect()
    }

    fn gather<T: Copy>(
        &self,
        mine: &[T],
        counts: &[usize],
        out: &mut [T],
        slots: impl Fn(&mut Exchange) -> &mut Vec<Vec<T>>,
    ) {
        assert_eq!(counts.len(), self.size, "one count per rank");
        assert_eq!(mine.len(), counts[self.rank], "this rank's count");
        let (lock, barrier) = &*self.shared;
        slots(&mut lock.lock().expect("no rank panicked"))[self.rank] = mine.to_vec();
        barrier.wait();
        {
            let mut ex = lock.lock().expect("no rank panicked");
            let mut at = 0;
            for part in slots(&mut ex).iter() {
                out[at..at + part.len()].copy_from_slice(part);
                at += part.len();
            }
        }
        // Nobody refills a slot before every rank has read it.
        barrier.wait();
    }
}

impl Transport for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn all_gather_f64(&self, mine: &[f64], counts: &[usize], out: &mut [f64]) {
        self.gather(mine, counts, out, |e| &mut e.f64s);
    }

    fn all_gather_u8(&self, mine: &[u8], counts: &[usize], out: &mut [u8]) {
        self.gather(mine, counts, out, |e| &mut e.u8s);
    }

    fn barrier(&self) {
        self.shared.1.wait();
    }
}
