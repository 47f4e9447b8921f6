//! Claim: a system decomposed over 2, 3 or 4 ranks — each running the contact-stage tasks of
//! its own run of whole blocks and receiving the other ranks' rows of force and torque and
//! their wall contacts after each step, and their pair history when the lists are rebuilt or
//! the state is captured — follows the single process's trajectory bit for bit, contact
//! history included, through settling, rebuilds and removals (docs/scaling.md). The ranks
//! are threads of one process here (`ranks::threads`); the MPI build runs the same code
//! between processes (`tools/mpi-check.sh`). The test fails when a rank skips the
//! pairs between its first block and the block before it, or when the history is not
//! shared at a rebuild (the trajectories part within a few hundred steps).

use std::sync::Arc;

use unjam::ranks::{Ranks, threads::ThreadRanks};
use unjam::simulation::column::Column;
use unjam::simulation::state::SimulationState;
use unjam::world::ParticleId;

/// (state hash, rebuilds, captured state's bytes) after the run, on `ranks` ranks (None: one
/// process) — rank `me`'s view.
fn run(transport: Option<Arc<dyn unjam::ranks::Transport>>) -> (u64, u64, Vec<u8>) {
    let column = Column {
        particles: 3000,
        width_d: 10.0,
        threads: 1,
        seed: 11,
        ..Default::default()
    };
    let mut s = column.build().unwrap();
    if let Some(t) = transport {
        s.world_mut().insert_resource(Ranks::new(t));
    }
    s.run(3000).unwrap();
    // Removals reshuffle the rows and move the cut between the ranks.
    let removed: Vec<ParticleId> = (0..3000).step_by(37).map(ParticleId).collect();
    s.remove_particles(&removed);
    s.run(1500).unwrap();
    let state = SimulationState::capture(&mut s).unwrap();
    let bytes = postcard::to_allocvec(&(&state.pairs, &state.wall_pairs)).unwrap();
    (s.state_hash(), s.rebuilds(), bytes)
}

#[test]
fn two_three_and_four_ranks_give_the_single_process_bits() {
    let one = run(None);
    assert!(one.1 >= 20, "only {} rebuilds", one.1);
    for size in [2, 3, 4] {
        let views: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = ThreadRanks::group(size)
                .into_iter()
                .map(|t| s.spawn(move || run(Some(t))))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (rank, v) in views.iter().enumerate() {
            assert_eq!(
                (v.0, v.1),
                (one.0, one.1),
                "{size} ranks, rank {rank}: state hash and rebuilds"
            );
            assert!(
                v.2 == one.2,
                "{size} ranks, rank {rank}: the contact history differs from one process's"
            );
        }
    }
}
