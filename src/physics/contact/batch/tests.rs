//! Unit tests of `batch`.
use glam::DVec3;

use super::*;
use crate::physics::contact::{ContactGeometry, evaluate};
use crate::world::RollingArm;

/// A small deterministic generator (xorshift) for the random contacts (the kernel's tests
/// use it too).
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    /// Uniform in [0, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn sym(&mut self, scale: f64) -> f64 {
        (2.0 * self.next() - 1.0) * scale
    }
    pub(crate) fn vec(&mut self, scale: f64) -> DVec3 {
        DVec3::new(self.sym(scale), self.sym(scale), self.sym(scale))
    }
}

/// One lane's inputs: centres, radii, velocities, spins and springs.
struct LaneInput {
    xi: DVec3,
    xj: DVec3,
    ri: f64,
    rj: f64,
    vi: DVec3,
    vj: DVec3,
    wi: DVec3,
    wj: DVec3,
    tangential: DVec3,
    rolling: DVec3,
}

/// Writes `x` into lane `l` of `b` (constants apart) and returns the pair's geometry.
fn load_lane(b: &mut PairBatch, l: usize, x: &LaneInput) -> ContactGeometry {
    let r_eff = crate::physics::contact::effective_radius(x.ri, x.rj);
    let d = x.xj - x.xi;
    for c in 0..3 {
        b.d[c][l] = d[c];
        b.v[c][l] = (x.vi - x.vj)[c];
        b.wi[c][l] = x.wi[c];
        b.wj[c][l] = x.wj[c];
        b.tangential[c][l] = x.tangential[c];
        b.rolling[c][l] = x.rolling[c];
    }
    b.dist_sq[l] = d.length_squared();
    (b.ri[l], b.rj[l], b.r_eff[l]) = (x.ri, x.rj, r_eff);
    ContactGeometry::spheres(x.xi, x.xj, x.ri, x.rj, r_eff, x.vi, x.vj, x.wi, x.wj).unwrap()
}

/// What the scalar law gave for one lane: its forces, springs and overlap fraction.
type Expected = (crate::physics::contact::ContactForces, DVec3, DVec3, f64);

/// Checks every output bit of lane `l` against the scalar law's.
fn assert_lane(b: &PairBatch, l: usize, (out, t, r, frac): &Expected) {
    let got = |a: &[Lane; 3]| DVec3::new(a[0][l], a[1][l], a[2][l]);
    let bits = |v: DVec3| v.to_array().map(f64::to_bits);
    assert_eq!(bits(got(&b.force)), bits(out.force), "force, lane {l}");
    assert_eq!(bits(got(&b.torque_i)), bits(out.torque_i), "torque i");
    assert_eq!(bits(got(&b.torque_j)), bits(out.torque_j), "torque j");
    assert_eq!(bits(got(&b.tangential)), bits(*t), "tangential spring");
    assert_eq!(bits(got(&b.rolling)), bits(*r), "rolling spring");
    assert_eq!(b.normal_force[l].to_bits(), out.normal_force.to_bits());
    assert_eq!(
        b.tangential_force_sq[l].to_bits(),
        out.tangential_force_sq.to_bits()
    );
    assert_eq!(b.overlap_fraction[l].to_bits(), frac.to_bits());
}

/// Fills a batch with random touching contacts — sticking and sliding, clipped and not,
/// frictionless and frictional, both rolling arms — and checks every output bit against
/// the scalar law: the paper's law, or without `rolling` the linear law without rolling
/// resistance (its springs still random, which the law zeroes or, clipped, keeps).
fn check_against_scalar(run: impl Fn(&mut PairBatch, f64), rolling: bool) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let dt = 1e-5;
    for round in 0..500 {
        let mut b = PairBatch::default();
        let mut expected = Vec::new();
        for l in 0..LANES {
            let (ri, rj) = (
                5e-4 * (0.8 + 0.4 * rng.next()),
                5e-4 * (0.8 + 0.4 * rng.next()),
            );
            let dir = rng.vec(1.0).normalize();
            let xi = rng.vec(1e-2);
            let xj = xi + dir * (ri + rj) * (1.0 - 0.02 * rng.next());
            let (vi, vj, wi, wj) = (rng.vec(0.1), rng.vec(0.1), rng.vec(50.0), rng.vec(50.0));
            let mut p = ContactParams::linear(2032.23, 0.0136)
                .with_mercury_ratios(if l % 4 == 0 { 0.0 } else { rng.next() }, 0.05);
            p.clip_normal_force = round % 2 == 0;
            if !rolling {
                p.model = crate::world::ContactModel::LINEAR_SLIDING;
            }
            p.rolling_arm = if l % 3 == 0 {
                RollingArm::Lammps
            } else {
                RollingArm::MercuryDpm
            };
            // Springs from tiny (sticking) to large (sliding).
            let scale = if l % 2 == 0 { 1e-9 } else { 1e-5 };
            let (mut t, mut r) = (rng.vec(scale), rng.vec(scale));
            let lane = LaneInput {
                xi,
                xj,
                ri,
                rj,
                vi,
                vj,
                wi,
                wj,
                tangential: t,
                rolling: r,
            };
            let g = load_lane(&mut b, l, &lane);
            b.set_params(l, &p);
            let out = evaluate(&g, &p, &mut t, &mut r, &mut 0.0, dt);
            expected.push((out, t, r, g.overlap / ri.min(rj)));
        }
        run(&mut b, dt);
        for (l, e) in expected.iter().enumerate() {
            assert_lane(&b, l, e);
        }
    }
}

/// As [`check_against_scalar`], for Hertz–Mindlin: random moduli, restitutions (1 among
/// them: no damping), frictions (0 among them), clipped and not, masses of each pair.
fn check_hertz_against_scalar(run: impl Fn(&mut PairBatch, f64)) {
    let mut rng = Rng(0x7f4a_7c15_9e37_79b9);
    let dt = 1e-6;
    // The damping of a few restitutions, clipped and not, found once (each is a
    // bisection over integrated collisions).
    let calibrated: Vec<[(f64, f64); 2]> = [0.25, 0.5, 0.8]
        .iter()
        .map(|&e| {
            [false, true].map(|clip| {
                let c = crate::world::contact_model::hertz_damping_for(e, clip).unwrap();
                (e, c)
            })
        })
        .collect();
    for round in 0..300 {
        let mut b = PairBatch::default();
        let mut expected = Vec::new();
        for l in 0..LANES {
            let (ri, rj) = (
                5e-4 * (0.8 + 0.4 * rng.next()),
                5e-4 * (0.8 + 0.4 * rng.next()),
            );
            let dir = rng.vec(1.0).normalize();
            let xi = rng.vec(1e-2);
            let xj = xi + dir * (ri + rj) * (1.0 - 0.01 * rng.next());
            let (vi, vj, wi, wj) = (rng.vec(0.3), rng.vec(0.3), rng.vec(50.0), rng.vec(50.0));
            let clip = round % 2 == 0;
            let (e, c) = if l % 4 == 0 {
                (1.0, 0.0)
            } else {
                calibrated[(rng.next() * 3.0) as usize % 3][clip as usize]
            };
            let mu = if l % 5 == 0 { 0.0 } else { rng.next() };
            let mut p = ContactParams::hertz_mindlin(
                (1e7 * (1.0 + 9.0 * rng.next()), 0.45 * rng.next()),
                Some((1e7 * (1.0 + 9.0 * rng.next()), 0.45 * rng.next())),
                1.0,
                mu,
            )
            .unwrap();
            p.clip_normal_force = clip;
            (p.restitution, p.hertz_damping) = (e, c);
            let scale = if l % 2 == 0 { 1e-9 } else { 1e-5 };
            let (mut t, mut r) = (rng.vec(scale), rng.vec(scale));
            let (mi, mj) = (1e-6 * (0.5 + rng.next()), 1e-6 * (0.5 + rng.next()));
            let m_eff = mi * mj / (mi + mj);
            let lane = LaneInput {
                xi,
                xj,
                ri,
                rj,
                vi,
                vj,
                wi,
                wj,
                tangential: t,
                rolling: r,
            };
            let g = load_lane(&mut b, l, &lane).with_mass(m_eff);
            b.m_eff[l] = m_eff;
            b.set_params(l, &p);
            let out = evaluate(&g, &p, &mut t, &mut r, &mut 0.0, dt);
            expected.push((out, t, r, g.overlap / ri.min(rj)));
        }
        run(&mut b, dt);
        for (l, e) in expected.iter().enumerate() {
            assert_lane(&b, l, e);
        }
    }
}

/// A test that `$check` holds for the lane function `$lanes` compiled for the baseline and
/// for every instruction set the machine has (`$extra`: the check's further arguments).
macro_rules! on_every_instruction_set {
    ($test:ident, $lanes:ident, $check:ident $(, $extra:expr)*) => {
        #[test]
        #[allow(unsafe_code)]
        fn $test() {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn avx2(b: &mut PairBatch, dt: f64) {
                $lanes(b, dt)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f")]
            fn avx512(b: &mut PairBatch, dt: f64) {
                $lanes(b, dt)
            }
            $check($lanes $(, $extra)*);
            #[cfg(target_arch = "x86_64")]
            for isa in Isa::available() {
                match isa {
                    Isa::Baseline => {}
                    // SAFETY: `Isa::available` lists only instruction sets the CPU reports.
                    Isa::Avx2 => $check(|b, dt| unsafe { avx2(b, dt) } $(, $extra)*),
                    Isa::Avx512 => $check(|b, dt| unsafe { avx512(b, dt) } $(, $extra)*),
                }
            }
        }
    };
}

on_every_instruction_set!(
    hertz_lanes_reproduce_the_scalar_law_bit_for_bit_on_every_instruction_set,
    evaluate_lanes_hertz,
    check_hertz_against_scalar
);

on_every_instruction_set!(
    lanes_reproduce_the_scalar_law_bit_for_bit_on_every_instruction_set,
    evaluate_lanes,
    check_against_scalar,
    true
);

on_every_instruction_set!(
    lanes_without_rolling_reproduce_the_scalar_law_bit_for_bit_on_every_instruction_set,
    evaluate_lanes_sliding,
    check_against_scalar,
    false
);

#[test]
fn the_maker_read_from_cpuid_is_the_one_linux_reports() {
    // The default kernel's choice rests on it; /proc/cpuinfo names the vendor independently.
    let Ok(info) = std::fs::read_to_string("/proc/cpuinfo") else {
        return;
    };
    let Some(vendor) = info
        .lines()
        .find(|l| l.starts_with("vendor_id"))
        .and_then(|l| l.split(':').nth(1))
    else {
        return;
    };
    assert_eq!(made_by_amd(), vendor.trim() == "AuthenticAMD", "{vendor}");
}
