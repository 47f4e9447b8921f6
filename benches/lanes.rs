//! Criterion bench of the contact law's arithmetic alone: one [`PairBatch`] of touching pairs
//! evaluated again and again by each lane function (the paper's law, the linear law without
//! rolling resistance, Hertz–Mindlin), compiled for AVX2, so that its data stays in L1 and
//! nothing is gathered or scattered. Set beside the contact stage's cost per touching pair
//! (`unjam bench`), it says how much of that cost is the law and how much the data's traffic.
//! Figures are in `benches/README.md`.

use criterion::{Criterion, criterion_group, criterion_main};
use unjam::physics::contact::batch::{
    LANES, PairBatch, evaluate_lanes, evaluate_lanes_hertz, evaluate_lanes_sliding,
};
use unjam::world::{ContactModel, ContactParams};

/// A batch of pairs overlapping by 0.02–0.16 % of the diameter (the bench packing's range),
/// moving and spinning, with loaded springs, and the constants `p` in every lane.
fn batch(p: &ContactParams) -> PairBatch {
    let mut b = PairBatch::default();
    for l in 0..LANES {
        let dir = [0.3 + 0.01 * l as f64, 0.5, 0.8];
        let norm = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let dist = 1e-3 * (1.0 - 2e-4 * (1.0 + l as f64));
        for (c, x) in dir.iter().enumerate() {
            b.d[c][l] = x / norm * dist;
            b.v[c][l] = 1e-3 * (c as f64 - 1.0);
            b.wi[c][l] = 0.1 * c as f64;
            b.wj[c][l] = -0.1;
            b.tangential[c][l] = 1e-8;
            b.rolling[c][l] = 1e-8;
        }
        b.dist_sq[l] = dist * dist;
        (b.ri[l], b.rj[l], b.r_eff[l], b.m_eff[l]) = (5e-4, 5e-4, 2.5e-4, 6.5e-7);
        b.set_params(l, p);
    }
    b
}

/// Which lane function: 0 the paper's law, 1 without rolling, 2 Hertz–Mindlin. Chosen inside
/// the loop's function so that the (always inlined) lanes are compiled with its features.
#[inline(always)]
fn evaluate(b: &mut PairBatch, law: u8, dt: f64, times: usize) {
    for _ in 0..times {
        match law {
            0 => evaluate_lanes(b, dt),
            1 => evaluate_lanes_sliding(b, dt),
            _ => evaluate_lanes_hertz(b, dt),
        }
        std::hint::black_box(&mut *b);
    }
}

/// [`evaluate`] compiled for AVX2, the default kernel's instruction set.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn repeat(b: &mut PairBatch, law: u8, dt: f64, times: usize) {
    evaluate(b, law, dt, times)
}

/// [`evaluate`] on the target's baseline.
#[cfg(not(target_arch = "x86_64"))]
fn repeat(b: &mut PairBatch, law: u8, dt: f64, times: usize) {
    evaluate(b, law, dt, times)
}

fn benches(c: &mut Criterion) {
    // The bench packing's constants: the paper's law, and Hertz–Mindlin matched to it.
    let paper = ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(2.0 / 7.0, 0.05);
    let mut sliding = paper;
    sliding.model = ContactModel::LINEAR_SLIDING;
    let hertz = ContactParams::hertz_mindlin((3.195633e8, 0.25), None, 0.5509, 0.5).unwrap();
    let laws = [
        ("paper", paper, 0, 1e-5),
        ("sliding", sliding, 1, 1e-5),
        ("hertz_mindlin", hertz, 2, 2.5e-6),
    ];
    let mut g = c.benchmark_group("lanes");
    const TIMES: usize = 1000;
    g.throughput(criterion::Throughput::Elements((TIMES * LANES) as u64));
    for (name, p, law, dt) in laws {
        let mut b = batch(&p);
        // SAFETY (x86-64): the lanes are compiled for AVX2, which every machine this bench
        // is meant for has; the bench refuses to run without it.
        #[cfg(target_arch = "x86_64")]
        assert!(std::arch::is_x86_feature_detected!("avx2"), "needs AVX2");
        #[allow(unsafe_code, unused_unsafe)]
        g.bench_function(name, |bench| {
            bench.iter(|| unsafe { repeat(&mut b, law, dt, TIMES) })
        });
    }
    g.finish();
}

criterion_group!(lanes, benches);
criterion_main!(lanes);
