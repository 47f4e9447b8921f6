//! When something periodic happens: one [`Periodic`] trigger for every periodic action of a
//! run — sample rows, N_K peak checks, detail rows, snapshots, checkpoints, `run_until`
//! checks and extraction events (HOOMD-blue's `Periodic` trigger). Pure: reads a step number,
//! writes nothing.

use serde::{Deserialize, Serialize};

/// Fires at the steps `phase + k · every`, k = 0, 1, 2, … (`every` = 0: never).
///
/// A step is the clock's count *after* that many steps: step 0 is the initial state, step
/// `s` the state after `s` steps. Samples, snapshots and checkpoints count from the start of
/// the run (`phase` = 0); `run_until` checks and extraction events from the start of their
/// stage (`phase` = the stage's first step).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Periodic {
    /// Steps between firings (0: never fires).
    pub every: u64,
    /// The first step it fires at.
    pub phase: u64,
}

impl Periodic {
    /// Every `every` steps from step 0.
    pub const fn every(every: u64) -> Self {
        Self { every, phase: 0 }
    }

    /// Every `every` steps from step `phase`.
    pub const fn from_step(every: u64, phase: u64) -> Self {
        Self { every, phase }
    }

    /// Never fires.
    pub const NEVER: Self = Self { every: 0, phase: 0 };

    /// Whether it fires at `step` (k ≥ 0: the phase step included).
    pub fn fires(&self, step: u64) -> bool {
        self.every > 0 && step >= self.phase && (step - self.phase).is_multiple_of(self.every)
    }

    /// Whether it fires at `step` after its phase step (k ≥ 1).
    pub fn fires_after_phase(&self, step: u64) -> bool {
        step > self.phase && self.fires(step)
    }

    /// Whether it can ever fire.
    pub fn is_active(&self) -> bool {
        self.every > 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fires_on_its_grid_only() {
        let t = Periodic::from_step(10, 25);
        let hits: Vec<u64> = (0..70).filter(|&s| t.fires(s)).collect();
        assert_eq!(hits, [25, 35, 45, 55, 65]);
        let later: Vec<u64> = (0..50).filter(|&s| t.fires_after_phase(s)).collect();
        assert_eq!(later, [35, 45]);
        assert!(Periodic::every(3).fires(0) && Periodic::every(3).fires(9));
        assert!(!Periodic::every(3).fires(10));
        assert!((0..100).all(|s| !Periodic::NEVER.fires(s)));
        assert!(!Periodic::NEVER.is_active());
    }
}
