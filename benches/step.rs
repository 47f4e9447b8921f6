//! Criterion benches on the settled paper packing (N = 30 000, μ_p = 0.5, Δt = 1e-5 s): one full
//! step, and the neighbour-list rebuild, contact-force and integration stages alone, for 1 and
//! 2 threads. Figures and the machine are in `benches/README.md`.

use bevy_ecs::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};
use unjam::physics::broadphase::NeighborList;
use unjam::physics::{broadphase, forces, integrate};
use unjam::world::Threads;

#[path = "common.rs"]
mod common;

fn stage<M>(system: impl IntoScheduleConfigs<bevy_ecs::system::ScheduleSystem, M>) -> Schedule {
    let mut s = Schedule::default();
    // As in the step schedule: bevy's multi-threaded executor inside a rayon worker would
    // block on bevy's own pool.
    s.set_executor(bevy_ecs::schedule::SingleThreadedExecutor::new());
    s.add_systems(system);
    s
}

fn benches(c: &mut Criterion) {
    let n = 30_000;
    for threads in [1, 2] {
        let mut sim = common::settled(n, threads);
        let mut g = c.benchmark_group(format!("n{n}_t{threads}"));
        g.sample_size(20);
        g.throughput(criterion::Throughput::Elements(n as u64));
        g.bench_function("full_step", |b| b.iter(|| sim.step().unwrap()));

        let pool = sim.world().resource::<Threads>().0.clone();
        let mut rebuild = stage(broadphase::update_neighbor_list);
        g.bench_function("neighbor_rebuild", |b| {
            b.iter(|| {
                let world = sim.world_mut();
                world.resource_mut::<NeighborList>().force_rebuild = true;
                pool.install(|| rebuild.run(world));
            })
        });
        let mut contacts = stage(forces::accumulate_contact_forces);
        g.bench_function("contact_forces", |b| {
            b.iter(|| pool.install(|| contacts.run(sim.world_mut())))
        });
        let mut integrate = stage((integrate::kick_and_drift, integrate::kick).chain());
        g.bench_function("integrate", |b| {
            b.iter(|| pool.install(|| integrate.run(sim.world_mut())))
        });
        g.finish();
    }
}

criterion_group!(step, benches);
criterion_main!(step);
