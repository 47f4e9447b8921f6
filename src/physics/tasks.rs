//! The block tasks of the contact stage: particle rows are cut into blocks, and task b owns
//! the force and torque rows of blocks b and b + 1. Even tasks start at once; odd task b is
//! spawned by whichever of its two even neighbours hands back its last block, so there is no
//! barrier between the two phases and no two running tasks touch the same row. Every row thus
//! sums its contacts in an order fixed by the state alone (its even task's pairs, then its odd
//! task's), whatever the threads do. Reads nothing itself; hands rows and pair states from
//! task to task.

use std::sync::Mutex;

use glam::DVec3;

use crate::physics::contact::WallLoad;
use crate::physics::contact::kernel::{Deepest, Sink, StateSlice, deeper};
use crate::world::{Force, Torque};

/// Consecutive particle rows: `force[k]` and `torque[k]` are row `base + k`.
pub(crate) struct Rows<'a> {
    pub(crate) force: &'a mut [Force],
    pub(crate) torque: &'a mut [Torque],
    pub(crate) base: usize,
}

impl Sink for Rows<'_> {
    #[inline(always)]
    fn add(&mut self, a: usize, b: usize, f: DVec3, (ti, tj): (DVec3, DVec3)) {
        let (a, b) = (a - self.base, b - self.base);
        self.force[a].0 += f;
        self.torque[a].0 += ti;
        self.force[b].0 -= f;
        self.torque[b].0 += tj;
    }
}

/// Pairs whose row a lies in the first block and row b in the second.
pub(crate) struct Across<'s, 'a>(pub(crate) &'s mut Rows<'a>, pub(crate) &'s mut Rows<'a>);

impl Sink for Across<'_, '_> {
    #[inline(always)]
    fn add(&mut self, a: usize, b: usize, f: DVec3, (ti, tj): (DVec3, DVec3)) {
        let (a, b) = (a - self.0.base, b - self.1.base);
        self.0.force[a].0 += f;
        self.0.torque[a].0 += ti;
        self.1.force[b].0 -= f;
        self.1.torque[b].0 += tj;
    }
}

/// The pairs of one contact-stage task (see
/// [`accumulate_contact_forces`](crate::physics::forces::accumulate_contact_forces)).
#[derive(Default)]
pub(crate) struct TaskWork<'a> {
    pub(crate) wall: StateSlice<'a>,
    pub(crate) wall_load: &'a mut [WallLoad],
    pub(crate) inner: StateSlice<'a>,
    pub(crate) next: StateSlice<'a>,
    pub(crate) prev: StateSlice<'a>,
}

/// An odd task's blocks as the even tasks hand them back, and its pairs.
pub(crate) struct Waiting<'a> {
    pub(crate) low: Option<Rows<'a>>,
    pub(crate) high: Option<Rows<'a>>,
    pub(crate) work: Option<TaskWork<'a>>,
}

/// (deepest pair contact, deepest wall contact).
pub(crate) type Deepest2 = (Deepest, Deepest);

/// Pins a task closure's signature to one lifetime of rows and pairs.
pub(crate) fn task_fn<'a, F>(f: F) -> F
where
    F: Fn(
        usize,
        Rows<'a>,
        Option<Rows<'a>>,
        TaskWork<'a>,
    ) -> (Deepest2, Rows<'a>, Option<Rows<'a>>),
{
    f
}

/// The contact stage's tasks over `nb` blocks: even tasks start at once; each odd task is
/// spawned by whichever of its two even neighbours finishes last.
pub(crate) struct BlockTasks<'r, 'a, R> {
    pub(crate) run: &'r R,
    pub(crate) waiting: Vec<Mutex<Waiting<'a>>>,
    pub(crate) deepest: Mutex<Deepest2>,
    pub(crate) nb: usize,
}

impl<'r, 'a, R> BlockTasks<'r, 'a, R>
where
    R: Fn(
            usize,
            Rows<'a>,
            Option<Rows<'a>>,
            TaskWork<'a>,
        ) -> (Deepest2, Rows<'a>, Option<Rows<'a>>)
        + Sync,
{
    fn merge(&self, d: Deepest2) {
        let mut g = self.deepest.lock().expect("no task panicked");
        *g = (deeper(g.0, d.0), deeper(g.1, d.1));
    }

    /// Even task c, then its blocks c and c + 1 go to odd tasks c − 1 and c + 1.
    pub(crate) fn even<'s>(
        &'s self,
        s: &rayon::Scope<'s>,
        c: usize,
        low: Rows<'a>,
        high: Option<Rows<'a>>,
        w: TaskWork<'a>,
    ) where
        'a: 's,
    {
        let (d, low, high) = (self.run)(c, low, high, w);
        self.merge(d);
        if c > 0 {
            self.hand(s, c - 1, |slot| slot.high = Some(low));
        }
        if let Some(high) = high {
            self.hand(s, c + 1, |slot| slot.low = Some(high));
        }
    }

    /// Gives odd task b one of its blocks; spawns it once it has all it needs.
    fn hand<'s>(&'s self, s: &rayon::Scope<'s>, b: usize, give: impl FnOnce(&mut Waiting<'a>))
    where
        'a: 's,
    {
        let ready = {
            let mut slot = self.waiting[b].lock().expect("no task panicked");
            give(&mut slot);
            if slot.low.is_some() && (slot.high.is_some() || b + 1 == self.nb) {
                Some((slot.low.take(), slot.high.take(), slot.work.take()))
            } else {
                None
            }
        };
        if let Some((Some(low), high, Some(w))) = ready {
            s.spawn(move |_| {
                let (d, _, _) = (self.run)(b, low, high, w);
                self.merge(d);
            });
        }
    }
}
