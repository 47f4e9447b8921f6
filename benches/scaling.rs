//! Criterion bench of the cost per particle-step against N: one full step of the settled
//! column at the paper's height (24 √(N / 30 000) d wide, `unjam::bench::settled_column`,
//! the packings `unjam bench` times: 1 000 000 spheres tiled from 5 × 5 settled blocks) at
//! 30 000, 300 000 and 1 000 000 spheres, on 1 and 2 threads. Building the two large
//! packings the first time takes minutes (they are cached). `UNJAM_SCALING_N=30000,300000`
//! limits the sizes. Figures are in `benches/README.md`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let sizes: Vec<usize> = std::env::var("UNJAM_SCALING_N")
        .ok()
        .map(|s| s.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![30_000, 300_000, 1_000_000]);
    for &n in &sizes {
        for threads in [1, 2] {
            let mut sim = unjam::bench::settled_column(n, threads).expect("settled column");
            sim.run(200)
                .expect("warm-up: the list rebuilt on this thread count");
            let mut g = c.benchmark_group(format!("column_n{n}_t{threads}"));
            g.sample_size(10);
            g.throughput(Throughput::Elements(n as u64));
            g.bench_function("full_step", |b| b.iter(|| sim.step().unwrap()));
            g.finish();
        }
    }
}

criterion_group!(scaling, benches);
criterion_main!(scaling);
