//! The measurement behind "contacts are a pair-keyed resource, not entities" (`lib.rs`).
//!
//! Same settled 30 000-sphere packing, same contact law, one thread, same serial force loop
//! (per contact: geometry, `evaluate`, ± force into a per-particle array), two storages:
//! - `resource`: the [`ContactStore`] struct-of-arrays, indexed by pair;
//! - `entities`: one entity per candidate pair with table components (rows, history springs,
//!   R_eff), iterated as contiguous slices; at a neighbour-list rebuild every contact entity is
//!   despawned and the new list spawned in bulk, with history moved by the (id, id) key.
//!
//! Timed: the force loop, and the rebuild (entities: despawn + spawn + history map; resource:
//! the broadphase's own rebuild, which also bins and sorts the particles).

use bevy_ecs::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use rustc_hash::FxHashMap;
use unjam::physics::contact::{ContactGeometry, ContactStore, evaluate};
use unjam::world::{AngularVelocity, Materials, Particle, Position, Radius, Velocity};

#[path = "common.rs"]
mod common;

#[derive(Component, Clone, Copy)]
struct PairRows {
    i: u32,
    j: u32,
    key: (u32, u32),
    r_eff: f64,
}

#[derive(Component, Clone, Copy, Default)]
struct Springs {
    tangential: DVec3,
    rolling: DVec3,
}

#[derive(Component)]
struct ContactMarker;

type Kinematics = (Vec<DVec3>, Vec<DVec3>, Vec<DVec3>, Vec<f64>);

fn kinematics(world: &mut World) -> Kinematics {
    let mut q =
        world.query_filtered::<(&Position, &Velocity, &AngularVelocity, &Radius), With<Particle>>();
    let (p, v, w, r) = q.contiguous_iter(world).unwrap().next().unwrap();
    (
        p.iter().map(|x| x.0).collect(),
        v.iter().map(|x| x.0).collect(),
        w.iter().map(|x| x.0).collect(),
        r.iter().map(|x| x.0).collect(),
    )
}

/// Replaces every contact entity by the store's current pairs, moving history by key.
fn respawn_contacts(world: &mut World, store: &ContactStore) {
    let mut q = world.query_filtered::<(Entity, &PairRows, &Springs), With<ContactMarker>>();
    let mut history: FxHashMap<(u32, u32), Springs> = FxHashMap::default();
    let mut old = Vec::new();
    for (e, rows, s) in q.iter(world) {
        history.insert(rows.key, *s);
        old.push(e);
    }
    for e in old {
        world.despawn(e);
    }
    let batch: Vec<_> = (0..store.len())
        .map(|k| {
            let key = store.key(k);
            let rows = PairRows {
                i: store.rows(k).0,
                j: store.rows(k).1,
                key,
                r_eff: store.effective_radius(k),
            };
            let fresh = Springs {
                tangential: store.state(k).tangential,
                rolling: store.state(k).rolling,
            };
            (
                ContactMarker,
                rows,
                history.get(&key).copied().unwrap_or(fresh),
            )
        })
        .collect();
    world.spawn_batch(batch);
}

fn bench(c: &mut Criterion) {
    let mut sim = common::settled(30_000, 1);
    let params = *sim.world().resource::<Materials>().pair(0, 0);
    let store = sim.world().resource::<ContactStore>().clone();
    let (x, v, w, r) = kinematics(sim.world_mut());
    let n = x.len();
    let dt = 1e-5;
    let mut g = c.benchmark_group("contact_storage_n30000_t1");
    g.sample_size(20);

    let mut tangential: Vec<DVec3> = (0..store.len())
        .map(|k| store.state(k).tangential)
        .collect();
    let mut rolling: Vec<DVec3> = (0..store.len()).map(|k| store.state(k).rolling).collect();
    let mut force = vec![DVec3::ZERO; n];
    g.bench_function("resource_force_loop", |b| {
        b.iter(|| {
            force.iter_mut().for_each(|f| *f = DVec3::ZERO);
            for k in 0..store.len() {
                let (a, bb) = (store.rows(k).0 as usize, store.rows(k).1 as usize);
                if let Some(geo) = ContactGeometry::spheres(
                    x[a],
                    x[bb],
                    r[a],
                    r[bb],
                    store.effective_radius(k),
                    v[a],
                    v[bb],
                    w[a],
                    w[bb],
                ) {
                    let out = evaluate(
                        &geo,
                        &params,
                        &mut tangential[k],
                        &mut rolling[k],
                        &mut 0.0,
                        dt,
                    );
                    force[a] += out.force;
                    force[bb] -= out.force;
                }
            }
        })
    });

    let mut world = World::new();
    respawn_contacts(&mut world, &store);
    let mut q = world.query_filtered::<(&PairRows, &mut Springs), With<ContactMarker>>();
    g.bench_function("entities_force_loop", |b| {
        b.iter(|| {
            force.iter_mut().for_each(|f| *f = DVec3::ZERO);
            for (rows, mut springs) in q.contiguous_iter_mut(&mut world).unwrap() {
                let springs = springs.bypass_change_detection();
                for (p, s) in rows.iter().zip(springs.iter_mut()) {
                    let (a, bb) = (p.i as usize, p.j as usize);
                    if let Some(geo) = ContactGeometry::spheres(
                        x[a], x[bb], r[a], r[bb], p.r_eff, v[a], v[bb], w[a], w[bb],
                    ) {
                        let out = evaluate(
                            &geo,
                            &params,
                            &mut s.tangential,
                            &mut s.rolling,
                            &mut 0.0,
                            dt,
                        );
                        force[a] += out.force;
                        force[bb] -= out.force;
                    }
                }
            }
        })
    });
    g.bench_function("entities_rebuild", |b| {
        b.iter(|| respawn_contacts(&mut world, &store))
    });
    g.bench_function("resource_rebuild", |b| {
        b.iter(|| sim.rebuild_neighbor_list().unwrap())
    });
    g.finish();
}

criterion_group!(contact_storage, bench);
criterion_main!(contact_storage);
