//! Criterion bench of this machine's memory, as the contact stage uses it, at working sets
//! from L1 to far beyond the L3: (1) a stream that reads and rewrites 64-byte records in
//! order, as the stage does the contact state of each candidate pair; (2) a gather of
//! 128-byte records, as the stage reads the partner sphere's columns, once at random over
//! the whole set and once within a window that slides along the set, as cell order keeps a
//! sphere's partners within a few layers of rows of it. The VM exposes no hardware counters:
//! these curves, set beside the step's cost at each N and the sizes of its arrays, are what
//! says which level of the hierarchy a step at that N lives in. Figures are in
//! `benches/README.md`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

/// A 64-byte record, the size of the contact state.
#[derive(Clone, Copy, Default)]
#[repr(C, align(64))]
struct Record([f64; 8]);

/// A 128-byte record, about a sphere's columns that the stage gathers.
#[derive(Clone, Copy, Default)]
#[repr(C)]
struct Sphere([f64; 16]);

/// Working sets, bytes: 256 KiB (L2) to 512 MiB (memory).
const SIZES: [usize; 8] = [
    1 << 18,
    1 << 20,
    4 << 20,
    16 << 20,
    32 << 20,
    64 << 20,
    128 << 20,
    512 << 20,
];

/// Pseudo-random indices below `n` (a fixed xorshift: the same on every run).
fn indices(n: usize, count: usize, window: usize) -> Vec<u32> {
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    (0..count)
        .map(|k| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            if window >= n {
                (x % n as u64) as u32
            } else {
                // Around the k-th row of a sweep over the set, ± window / 2.
                let centre = (k as u64 * n as u64 / count as u64) as i64;
                let off = (x % window as u64) as i64 - window as i64 / 2;
                (centre + off).clamp(0, n as i64 - 1) as u32
            }
        })
        .collect()
}

fn stream(c: &mut Criterion) {
    let mut g = c.benchmark_group("stream_64B_read_write");
    g.sample_size(10);
    for &bytes in &SIZES {
        let n = bytes / 64;
        let mut v = vec![Record([1.0; 8]); n];
        g.throughput(Throughput::Bytes(2 * bytes as u64));
        g.bench_with_input(BenchmarkId::from_parameter(bytes >> 10), &n, |b, _| {
            b.iter(|| {
                for r in v.iter_mut() {
                    r.0[0] += r.0[7] * 1e-9;
                    r.0[3] += r.0[5] * 1e-9;
                }
                black_box(&v);
            })
        });
    }
    g.finish();
}

fn gather(c: &mut Criterion) {
    const COUNT: usize = 1 << 20;
    for (name, window_bytes) in [
        ("gather_128B_random", usize::MAX),
        ("gather_128B_window_2MiB", 2 << 20),
    ] {
        let mut g = c.benchmark_group(name);
        g.sample_size(10);
        g.throughput(Throughput::Elements(COUNT as u64));
        for &bytes in &SIZES {
            let n = bytes / 128;
            let v = vec![Sphere([1.0; 16]); n];
            let idx = indices(n, COUNT, window_bytes / 128);
            g.bench_with_input(BenchmarkId::from_parameter(bytes >> 10), &n, |b, _| {
                b.iter(|| {
                    let mut s = 0.0;
                    for &k in &idx {
                        let p = &v[k as usize].0;
                        s += p[0] + p[9];
                    }
                    black_box(s)
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, stream, gather);
criterion_main!(benches);
