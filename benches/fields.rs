//! What the coarse-grained fields cost against the steps between two samples, on the settled
//! 30 000-sphere paper packing (μ_p = 0.5, Δt = 1e-5 s), 1 and 2 threads: one step, and one
//! step that records the pair forces followed by a fields sample, for the column's z profile
//! (Lucy, w = R, cells of d/4, as `scenarios/lib/column.rhai` writes it with
//! `fields_every`) and a 3-D grid of cells d (w = d). A sample every 1 ms (100 steps) costs
//! (sample − step) / (100 step) of the run. Figures are in `benches/README.md`.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use unjam::observe::fields::{FieldsSpec, Shape};
use unjam::physics::contact::ForceRecording;
use unjam::run::writers::fields::sample_world;
use unjam::trigger::Periodic;

#[path = "common.rs"]
mod common;

fn benches(c: &mut Criterion) {
    let n = 30_000;
    let d = 1e-3;
    let w = 24.0 * d;
    let top = 1.2 * n as f64 * std::f64::consts::FRAC_PI_6 * d * d * d / (0.55 * w * w) + 4.0 * d;
    let profile = FieldsSpec {
        name: "column".into(),
        kernel: Shape::Lucy,
        width: 0.5 * d,
        lo: DVec3::new(0.0, 0.0, -2.0 * d),
        hi: DVec3::new(w, w, top),
        cells: [1, 1, ((top + 2.0 * d) / (0.25 * d)).round() as usize],
        every_steps: 1,
        window_steps: 1,
        stages: Vec::new(),
    };
    let grid = FieldsSpec {
        name: "grid".into(),
        width: d,
        cells: [24, 24, ((top + 2.0 * d) / d).round() as usize],
        ..profile.clone()
    };
    for threads in [1, 2] {
        let mut sim = common::settled(n, threads);
        let mut g = c.benchmark_group(format!("fields_n{n}_t{threads}"));
        g.sample_size(20);
        g.bench_function("step", |b| b.iter(|| sim.step().unwrap()));
        sim.world_mut()
            .insert_resource(ForceRecording(Periodic::every(1)));
        for spec in [&profile, &grid] {
            g.bench_function(format!("step_and_{}", spec.name), |b| {
                b.iter(|| {
                    sim.step().unwrap();
                    sample_world(sim.world_mut(), spec).unwrap()
                })
            });
        }
        sim.world_mut().remove_resource::<ForceRecording>();
        g.finish();
    }
}

criterion_group!(fields, benches);
criterion_main!(fields);
