//! Claim: a contiguous window of a system's rows — one domain's own rows, whole blocks of the
//! contact stage, and the ghosts within the stencil's reach on either side — built with the system's grid
//! frame and block size, gives each of its own rows the system's forces, torques and motion
//! bit for bit, step after step, when its ghosts get their owners' state after each step and
//! the domains are made anew at each of the system's rebuilds (as a migration would). This is
//! what lets a run decomposed into slabs of whole blocks keep the single process's bits on
//! any number of ranks (docs/scaling.md). The test fails when a window keeps its own grid
//! frame, counts its blocks from its own first row, lets a block's parity change, or holds a
//! row of cells fewer than its halo.

use bevy_ecs::prelude::*;
use glam::DVec3;
use unjam::physics::broadphase::{NeighborList, Window};
use unjam::simulation::Simulation;
use unjam::simulation::column::Column;
use unjam::simulation::state::SimulationState;
use unjam::world::{AngularVelocity, Force, Particle, ParticleId, Position, Torque, Velocity};

/// One row's state: id, x, v, ω, F, T.
type Row = (u32, [DVec3; 5]);

fn rows(sim: &mut Simulation) -> Vec<Row> {
    let world = sim.world_mut();
    let mut q = world.query_filtered::<(
        &ParticleId,
        &Position,
        &Velocity,
        &AngularVelocity,
        &Force,
        &Torque,
    ), With<Particle>>();
    q.iter(world)
        .map(|(id, x, v, w, f, t)| (id.0, [x.0, v.0, w.0, f.0, t.0]))
        .collect()
}

/// Overwrites rows `range` of `sim` (its own rows, in row order) with `from`, as a ghost
/// refresh does.
fn refresh(sim: &mut Simulation, range: std::ops::Range<usize>, from: &[Row]) {
    let world = sim.world_mut();
    let mut q = world.query_filtered::<(
        &ParticleId,
        &mut Position,
        &mut Velocity,
        &mut AngularVelocity,
        &mut Force,
        &mut Torque,
    ), With<Particle>>();
    for (r, (id, mut x, mut v, mut w, mut f, mut t)) in q.iter_mut(world).enumerate() {
        if range.contains(&r) {
            let (fid, s) = &from[r - range.start];
            assert_eq!(id.0, *fid, "ghost row {r} holds another sphere");
            (x.0, v.0, w.0, f.0, t.0) = (s[0], s[1], s[2], s[3], s[4]);
        }
    }
}

/// Bit patterns of a row's state.
fn bits(r: &Row) -> (u32, [[u64; 3]; 5]) {
    (r.0, r.1.map(|v| v.to_array().map(f64::to_bits)))
}

type Domain = (Simulation, std::ops::Range<usize>, std::ops::Range<usize>);

/// Three domains of whole blocks of the system whose rows are now `reference`, each with
/// the ghosts of its halo (`NeighborList::halo`: the rows within the stencil's reach, about
/// a layer of cells on either side), restored from `start`, the state before the system's
/// last step, and stepped once, as the system was. The second domain's ghosts start in an
/// odd block, and no ghost run starts at a block's first row.
fn decompose(
    start: &SimulationState,
    full: &Simulation,
    reference: &[Row],
) -> (Vec<Domain>, usize) {
    let (frame, rpb) = {
        let list = full.world().resource::<NeighborList>();
        (list.frame(), list.rows_per_block())
    };
    let n = reference.len();
    let nb = n.div_ceil(rpb);
    assert!(
        nb >= 8,
        "{nb} blocks of {rpb} rows: too few for three domains"
    );
    let first = 2 * nb.div_ceil(6);
    let cuts = [0, first, first + 3, nb].map(|b| (b * rpb).min(n));
    let list = full.world().resource::<NeighborList>();
    let domains = cuts
        .windows(2)
        .enumerate()
        .map(|(k, c)| {
            let own = c[0]..c[1];
            let held = list
                .halo(own.clone())
                .expect("a column without a periodic axis");
            // The halo is the stencil's reach: a layer of cells and a little more.
            assert!(
                held.start + rpb / 2 >= own.start && held.end <= own.end + rpb / 2,
                "halo {held:?} of {own:?}: more than half a block ({rpb} rows) of ghosts"
            );
            let ids: std::collections::HashSet<u32> =
                reference[held.clone()].iter().map(|r| r.0).collect();
            let mut part = start.clone();
            part.particles.retain(|p| ids.contains(&p.id));
            // Two threads in one domain: the bits do not depend on the thread count.
            let mut sim = part.restore(1 + k % 2).unwrap();
            sim.world_mut().resource_mut::<NeighborList>().window = Some(Window {
                frame,
                first_row: held.start,
                block_rows: rpb,
            });
            sim.step().unwrap();
            (sim, held, own)
        })
        .collect();
    (domains, nb)
}

#[test]
fn a_window_of_whole_blocks_gives_its_rows_the_systems_bits() {
    let column = Column {
        particles: 4000,
        width_d: 8.0,
        threads: 1,
        seed: 11,
        ..Default::default()
    };
    let mut full = column.build().unwrap();
    full.run(10_000).unwrap();
    // A wide skin (0.4 d), so that the lists last for several steps of the settling column.
    full.set_skin(0.4 * column.diameter).unwrap();
    full.run(10).unwrap();
    // The state before each step; the first capture makes the system rebuild at its next
    // step (as a restored one does), sorting its rows into cell order.
    let mut start = SimulationState::capture(&mut full).unwrap();
    full.step().unwrap();
    let mut reference = rows(&mut full);
    let n = reference.len();
    let (mut compared, mut rebuilt) = (0, 0);
    let mut step = 0;
    while step < 120 {
        // A new decomposition at every rebuild of the system: its rows were sorted anew,
        // and each domain takes its new run of them (as a migration gives it).
        let (mut domains, nb) = decompose(&start, &full, &reference);
        let rebuilds = full.rebuilds();
        loop {
            step += 1;
            for (sim, held, own) in &mut domains {
                let mine = rows(sim);
                assert_eq!(mine.len(), held.len());
                for r in own.clone() {
                    assert_eq!(
                        bits(&mine[r - held.start]),
                        bits(&reference[r]),
                        "step {step}: row {r} (domain rows {own:?} of {nb} blocks) differs \
                         from the whole system's"
                    );
                }
                compared += own.len();
            }
            start = SimulationState::capture(&mut full).unwrap();
            // (Capturing asks for a rebuild; the system goes on as it would have.)
            full.world_mut()
                .resource_mut::<NeighborList>()
                .force_rebuild = false;
            full.step().unwrap();
            if full.rebuilds() != rebuilds {
                // The system rebuilt at this step (a decomposed run agrees on that by a
                // reduction of the largest displacement): the domains are made anew.
                reference = rows(&mut full);
                rebuilt += 1;
                break;
            }
            // Each domain's ghosts get their owners' state after the last step, as the
            // exchange gives them, then the domain steps.
            for (sim, held, own) in &mut domains {
                let h = held.start;
                refresh(sim, 0..own.start - h, &reference[h..own.start]);
                refresh(
                    sim,
                    own.end - h..held.end - h,
                    &reference[own.end..held.end],
                );
                sim.step().unwrap();
            }
            reference = rows(&mut full);
            if step >= 120 {
                break;
            }
        }
    }
    eprintln!("{compared} row-steps compared over {step} steps and {rebuilt} rebuilds, {n} rows");
    assert!(rebuilt >= 2, "only {rebuilt} rebuilds in {step} steps");
    assert!(
        compared >= 100 * n,
        "only {compared} row-steps compared ({n} rows)"
    );
}
