//! The paper's contact law ([`evaluate_lanes`]), the linear law without rolling resistance
//! ([`evaluate_lanes_sliding`]) and Hertz–Mindlin ([`evaluate_lanes_hertz`]) evaluated for
//! [`LANES`] touching pairs at once: the same arithmetic
//! as [`evaluate`](super::evaluate), operation for operation, on struct-of-arrays lanes, so that
//! the compiler turns it into SIMD (8 f64 lanes with AVX-512, 4 with AVX2, 2 with SSE2) and the
//! Coulomb caps become blends instead of branches.
//!
//! Reads a [`PairBatch`] filled by the contact stage (the pair's separation, radii, relative
//! velocity, angular velocities, history springs and constants); writes into it the force and
//! torques of each lane, the updated springs, f_n, |F_t|² and the overlap fraction.
//!
//! Bit-identical to [`evaluate`](super::evaluate): every lane performs the same IEEE
//! operations in the same order (Rust never fuses a multiply and an add on its own, and each
//! selected value is what the scalar branch returns), so trajectories do not depend on the
//! instruction set the machine offers, nor on how pairs fall into batches. A unit test checks
//! this on every instruction set the machine has.

use bevy_ecs::prelude::*;

use crate::physics::contact::linear_spring_dashpot::NormalParams;
use crate::physics::contact::rolling_resistance::RollingParams;
use crate::physics::contact::tangential_spring::TangentialParams;
use crate::world::ContactParams;

mod lane_law;
pub(crate) use lane_law::{LANE_HERTZ, LANE_PAPER, LANE_SLIDING};
pub use lane_law::{LaneLaw, LaneModel};

/// Pairs per batch: one AVX-512 register of f64.
pub const LANES: usize = 8;

type Lane = [f64; LANES];

/// Inputs and outputs of up to [`LANES`] touching pairs (i, j), one array per quantity.
#[derive(Debug, Clone, Default)]
pub struct PairBatch {
    /// Separation x_j − x_i, m.
    pub d: [Lane; 3],
    /// |x_j − x_i|², m².
    pub dist_sq: Lane,
    /// R_i, m.
    pub ri: Lane,
    /// R_j, m.
    pub rj: Lane,
    /// R_eff, m.
    pub r_eff: Lane,
    /// v_i − v_j, m/s.
    pub v: [Lane; 3],
    /// ω_i, rad/s.
    pub wi: [Lane; 3],
    /// ω_j, rad/s.
    pub wj: [Lane; 3],
    /// Tangential history spring ξ_t, m (read, then overwritten with the new one).
    pub tangential: [Lane; 3],
    /// Rolling history spring ξ_r, m (read, then overwritten).
    pub rolling: [Lane; 3],
    /// The contact constants of each lane's material pair.
    pub params: LaneParams,
    /// Force on i, N.
    pub force: [Lane; 3],
    /// Torque on i, N m.
    pub torque_i: [Lane; 3],
    /// Torque on j, N m.
    pub torque_j: [Lane; 3],
    /// Signed normal force f_n, N.
    pub normal_force: Lane,
    /// |F_t|², N².
    pub tangential_force_sq: Lane,
    /// δ / min(R_i, R_j).
    pub overlap_fraction: Lane,
    /// m* = m_i m_j/(m_i + m_j), kg (read by the Hertz–Mindlin lanes only).
    pub m_eff: Lane,
}

/// One capped spring–dashpot's constants per lane (the sliding or the rolling spring).
#[derive(Debug, Clone, Default)]
pub struct LaneSpring {
    /// Stiffness k_t or k_r, N/m.
    pub stiffness: Lane,
    /// −1/k (the quotient the scalar law takes per sliding contact, taken once), m/N.
    pub back: Lane,
    /// Damping γ_t or γ_r, N s/m.
    pub damping: Lane,
    /// Friction μ_p or μ_r.
    pub friction: Lane,
}

/// The constants of [`ContactParams`] per lane, in the form the lanes use them.
#[derive(Debug, Clone, Default)]
pub struct LaneParams {
    /// k, N/m.
    pub normal_stiffness: Lane,
    /// γ_n, N s/m.
    pub normal_damping: Lane,
    /// 1.0 where the normal force is clipped at zero, 0.0 elsewhere.
    pub clip: Lane,
    /// The sliding spring.
    pub tangential: LaneSpring,
    /// The rolling spring.
    pub rolling: LaneSpring,
    /// The rolling arm per R_eff (a = this × R_eff).
    pub arm: Lane,
    /// E*, Pa (Hertz).
    pub modulus: Lane,
    /// G*, Pa (Mindlin).
    pub shear_modulus: Lane,
    /// The Hertz damping coefficient c.
    pub hertz_damping: Lane,
}

impl LaneSpring {
    #[inline(always)]
    fn set(&mut self, l: usize, p: &TangentialParams) {
        self.stiffness[l] = p.stiffness;
        self.back[l] = -1.0 / p.stiffness;
        self.damping[l] = p.damping;
        self.friction[l] = p.friction;
    }

    #[inline(always)]
    fn at(&self, l: usize) -> Spring {
        Spring {
            k: self.stiffness[l],
            back: self.back[l],
            g: self.damping[l],
            mu: self.friction[l],
        }
    }
}

/// One lane's spring constants: k, −1/k, γ, μ.
#[derive(Clone, Copy)]
struct Spring {
    k: f64,
    back: f64,
    g: f64,
    mu: f64,
}

/// A SIMD instruction set the batched contact stage is compiled for (chosen at run time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The target's baseline (SSE2 on x86-64: 2 lanes).
    Baseline,
    /// AVX2 (4 lanes).
    Avx2,
    /// AVX-512F (8 lanes).
    Avx512,
}

impl Isa {
    /// The widest instruction set this machine offers.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }

    /// Every instruction set this machine offers, narrowest first.
    pub fn available() -> Vec<Self> {
        let best = Self::detect();
        [Isa::Baseline, Isa::Avx2, Isa::Avx512]
            .into_iter()
            .filter(|&i| i as u8 <= best as u8)
            .collect()
    }

    /// `baseline`, `avx2` or `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

/// How the contact stage evaluates particle–particle pairs. Both give the same bits (see the
/// module header); the choice is a speed knob for `unjam bench`.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKernel {
    /// One pair at a time through [`evaluate`](super::evaluate), branching on contact and on
    /// the Coulomb caps (the reference implementation).
    Scalar,
    /// Touching pairs gathered into [`PairBatch`]es of [`LANES`] and evaluated by
    /// [`evaluate_lanes`] compiled for the given instruction set.
    Batched(Isa),
}

impl Default for ContactKernel {
    /// Batched, on the instruction set that measured fastest on the machine's make: AVX-512
    /// on an AMD processor that has it, AVX2 on any other. In the same `unjam bench` runs
    /// (`benches/README.md`) AVX-512 was 5–10 % slower than AVX2 on a Xeon (Sapphire Rapids)
    /// VM, and 4–5 % faster for the paper's law and 2–4 % for Hertz–Mindlin on an AMD EPYC
    /// one. The bits are the same on every choice.
    fn default() -> Self {
        ContactKernel::Batched(match Isa::detect() {
            Isa::Avx512 if made_by_amd() => Isa::Avx512,
            Isa::Avx512 => Isa::Avx2,
            isa => isa,
        })
    }
}

/// Whether the processor reports AMD as its maker (CPUID leaf 0: "AuthenticAMD").
fn made_by_amd() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        // CPUID leaf 0 exists on every x86-64 processor; the vendor's first four letters
        // are in EBX.
        let leaf = std::arch::x86_64::__cpuid(0);
        leaf.ebx == u32::from_le_bytes(*b"Auth")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

impl ContactKernel {
    /// Parses `scalar`, `batched` (the default), `batched-widest` or `batched-baseline`,
    /// `batched-avx2`, `batched-avx512`; refuses an instruction set the machine lacks.
    pub fn parse(s: &str) -> Result<Self, String> {
        let kernel = match s {
            "scalar" => ContactKernel::Scalar,
            "batched" => ContactKernel::default(),
            "batched-widest" => ContactKernel::Batched(Isa::detect()),
            "batched-baseline" => ContactKernel::Batched(Isa::Baseline),
            "batched-avx2" => ContactKernel::Batched(Isa::Avx2),
            "batched-avx512" => ContactKernel::Batched(Isa::Avx512),
            _ => {
                return Err(format!(
                    "unknown contact kernel `{s}` (scalar, batched, batched-widest, \
                     batched-baseline, batched-avx2, batched-avx512)"
                ));
            }
        };
        if let ContactKernel::Batched(isa) = kernel
            && !Isa::available().contains(&isa)
        {
            return Err(format!("this machine has no {} instructions", isa.name()));
        }
        Ok(kernel)
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(self) -> String {
        match self {
            ContactKernel::Scalar => "scalar".into(),
            ContactKernel::Batched(isa) => format!("batched-{}", isa.name()),
        }
    }
}

impl PairBatch {
    /// Writes the constants of `p` into lane `l`, from its typed parts.
    #[inline(always)]
    pub fn set_params(&mut self, l: usize, p: &ContactParams) {
        let (normal, rolling) = (NormalParams::of(p), RollingParams::of(p));
        let q = &mut self.params;
        q.normal_stiffness[l] = normal.stiffness;
        q.normal_damping[l] = normal.damping;
        q.clip[l] = if normal.clip { 1.0 } else { 0.0 };
        q.tangential.set(l, &TangentialParams::of(p));
        q.rolling.set(l, &rolling.spring());
        q.arm[l] = rolling.arm.arm(1.0);
        q.modulus[l] = p.contact_modulus;
        q.shear_modulus[l] = p.contact_shear_modulus;
        q.hertz_damping[l] = p.hertz_damping;
    }
}

/// One capped spring–dashpot, as
/// [`tangential_force`](super::tangential_spring::tangential_force): returns
/// (F, new ξ) for spring `s`, normal `n`, velocity `v`, constants `c`, |f_n| `f_abs`; with
/// `never_along` the slip reset is
/// [`NeverAlongTheSlip`](super::tangential_spring::SlipReset::NeverAlongTheSlip).
#[inline(always)]
fn capped_spring(
    s: [f64; 3],
    n: [f64; 3],
    v: [f64; 3],
    c: Spring,
    f_abs: f64,
    dt: f64,
    never_along: bool,
) -> ([f64; 3], [f64; 3]) {
    let Spring { k, back, g, mu } = c;
    let s_n = (s[0] * n[0]) + (s[1] * n[1]) + (s[2] * n[2]);
    let mut xi = [0.0; 3];
    let mut f = [0.0; 3];
    for c in 0..3 {
        xi[c] = (s[c] - s_n * n[c]) + v[c] * dt;
        f[c] = (-k) * xi[c] - g * v[c];
    }
    let cap = mu * f_abs;
    let f_sq = (f[0] * f[0]) + (f[1] * f[1]) + (f[2] * f[2]);
    let slip = f_sq > cap * cap;
    let scale = cap / f_sq.sqrt();
    let stuck = mu == 0.0;
    let mut f_slip = [0.0; 3];
    let mut held = [0.0; 3];
    for c in 0..3 {
        f_slip[c] = f[c] * scale;
        held[c] = f_slip[c] + g * v[c];
    }
    // `NeverAlongTheSlip`: a held spring force against the capped force is dropped.
    let along = (held[0] * f_slip[0]) + (held[1] * f_slip[1]) + (held[2] * f_slip[2]) < 0.0;
    let drop = never_along && along;
    for c in 0..3 {
        let xi_slip = if drop { 0.0 } else { held[c] * back };
        let fc = if slip { f_slip[c] } else { f[c] };
        let xc = if slip { xi_slip } else { xi[c] };
        f[c] = if stuck { 0.0 } else { fc };
        xi[c] = if stuck { 0.0 } else { xc };
    }
    (f, xi)
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

/// The geometry and kinematics of lane `l`, as [`ContactGeometry::separated`] and the start
/// of [`evaluate`](super::evaluate) compute them, operation for operation: the unit normal,
/// the radii, the overlap, the arms R − δ/2, the spins, the contact point's relative velocity
/// v_c and its normal part v_n.
///
/// [`ContactGeometry::separated`]: super::ContactGeometry::separated
struct LaneContact {
    n: [f64; 3],
    ri: f64,
    rj: f64,
    overlap: f64,
    arm_i: f64,
    arm_j: f64,
    wi: [f64; 3],
    wj: [f64; 3],
    vc: [f64; 3],
    v_n: f64,
}

impl LaneContact {
    #[inline(always)]
    fn of(b: &PairBatch, l: usize) -> Self {
        let at = |a: &[Lane; 3]| [a[0][l], a[1][l], a[2][l]];
        let dist = b.dist_sq[l].sqrt();
        let inv = 1.0 / dist;
        let d = at(&b.d);
        let n = [d[0] * inv, d[1] * inv, d[2] * inv];
        let (ri, rj) = (b.ri[l], b.rj[l]);
        let overlap = (ri + rj) - dist;
        let arm_i = ri - 0.5 * overlap;
        let arm_j = rj - 0.5 * overlap;
        let (wi, wj, v) = (at(&b.wi), at(&b.wj), at(&b.v));
        let lever = [
            arm_i * wi[0] + arm_j * wj[0],
            arm_i * wi[1] + arm_j * wj[1],
            arm_i * wi[2] + arm_j * wj[2],
        ];
        let spin = cross(lever, n);
        let vc = [v[0] + spin[0], v[1] + spin[1], v[2] + spin[2]];
        let v_n = (vc[0] * n[0]) + (vc[1] * n[1]) + (vc[2] * n[2]);
        Self {
            n,
            ri,
            rj,
            overlap,
            arm_i,
            arm_j,
            wi,
            wj,
            vc,
            v_n,
        }
    }
}

/// What the law gave lane `l`, to be stored into the batch by [`store`](Self::store).
struct LaneOut {
    /// Clipped to zero: exerts nothing and keeps its springs (as the scalar law).
    kept: bool,
    f_n: f64,
    n: [f64; 3],
    f_t: [f64; 3],
    xi_t: [f64; 3],
    torque_i: [f64; 3],
    torque_j: [f64; 3],
    xi_r: [f64; 3],
    overlap_fraction: f64,
}

impl LaneOut {
    /// Writes the force −f_n n + F_t, the torques, the springs, f_n, |F_t|² and the overlap
    /// fraction into lane `l`. A kept contact writes zeros as the scalar law does (+0.0) and
    /// its springs as they were. Every lane stores unconditionally and selects the value, so
    /// the compiler blends instead of emitting masked stores (slow on x86).
    #[inline(always)]
    fn store(self, b: &mut PairBatch, l: usize) {
        let Self {
            kept,
            f_n,
            n,
            f_t,
            xi_t,
            torque_i,
            torque_j,
            xi_r,
            overlap_fraction,
        } = self;
        for c in 0..3 {
            let f = f_t[c] - f_n * n[c];
            b.force[c][l] = if kept { 0.0 } else { f };
            b.torque_i[c][l] = if kept { 0.0 } else { torque_i[c] };
            b.torque_j[c][l] = if kept { 0.0 } else { torque_j[c] };
            b.tangential[c][l] = if kept { b.tangential[c][l] } else { xi_t[c] };
            b.rolling[c][l] = if kept { b.rolling[c][l] } else { xi_r[c] };
        }
        b.normal_force[l] = f_n;
        b.tangential_force_sq[l] = if kept {
            0.0
        } else {
            (f_t[0] * f_t[0]) + (f_t[1] * f_t[1]) + (f_t[2] * f_t[2])
        };
        b.overlap_fraction[l] = overlap_fraction;
    }
}

/// The contact law on every lane of `b` (lanes past the pairs filled hold stale but finite
/// data or zeros; their results are ignored). `dt` is Δt, s.
#[inline(always)]
pub fn evaluate_lanes(b: &mut PairBatch, dt: f64) {
    linear_lanes::<true>(b, dt);
}

/// The linear law without rolling resistance
/// ([`ContactModel::LINEAR_SLIDING`](crate::world::ContactModel::LINEAR_SLIDING)) on every
/// lane of `b`: [`evaluate_lanes`] without the rolling spring, whose history the scalar law
/// zeroes (it keeps it where the contact is clipped to zero, as the scalar law). `dt` is Δt, s.
#[inline(always)]
pub fn evaluate_lanes_sliding(b: &mut PairBatch, dt: f64) {
    linear_lanes::<false>(b, dt);
}

/// The linear normal and tangential laws on every lane, with the rolling spring where
/// `ROLLING`.
#[inline(always)]
fn linear_lanes<const ROLLING: bool>(b: &mut PairBatch, dt: f64) {
    for l in 0..LANES {
        let at = |a: &[Lane; 3]| [a[0][l], a[1][l], a[2][l]];
        let LaneContact {
            n,
            ri,
            rj,
            overlap,
            arm_i,
            arm_j,
            wi,
            wj,
            vc,
            v_n,
        } = LaneContact::of(b, l);
        let q = &b.params;
        let f_lin = q.normal_stiffness[l] * overlap + q.normal_damping[l] * v_n;
        let f_n = if q.clip[l] != 0.0 {
            f_lin.max(0.0)
        } else {
            f_lin
        };
        let f_abs = f_n.abs();
        // A contact clipped to zero exerts nothing and keeps its springs (as the scalar law).
        let kept = q.clip[l] != 0.0 && f_n == 0.0;
        let v_t = [vc[0] - v_n * n[0], vc[1] - v_n * n[1], vc[2] - v_n * n[2]];
        let (f_t, xi_t) = capped_spring(
            at(&b.tangential),
            n,
            v_t,
            q.tangential.at(l),
            f_abs,
            dt,
            false,
        );
        let nft = cross(n, f_t);
        let (mut torque_i, mut torque_j) = ([0.0; 3], [0.0; 3]);
        let mut xi_r = [0.0; 3];
        if ROLLING {
            // `RollingArm::arm` multiplies R_eff by 2 or 1: the same product, bit for bit.
            let arm = q.arm[l] * b.r_eff[l];
            let w_rel = [wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]];
            let roll = cross(w_rel, n);
            let v_r = [arm * roll[0], arm * roll[1], arm * roll[2]];
            let (f_r, new_r) =
                capped_spring(at(&b.rolling), n, v_r, q.rolling.at(l), f_abs, dt, false);
            xi_r = new_r;
            let nfr = cross(n, f_r);
            for c in 0..3 {
                let m_r = arm * nfr[c];
                torque_i[c] = arm_i * nft[c] + m_r;
                torque_j[c] = arm_j * nft[c] - m_r;
            }
        } else {
            // Rolling `none`: the scalar law adds a zero torque (+0.0 on i, −0.0 on j) and
            // zeroes the rolling spring.
            for c in 0..3 {
                torque_i[c] = arm_i * nft[c] + 0.0;
                torque_j[c] = arm_j * nft[c] - 0.0;
            }
        }
        let out = LaneOut {
            kept,
            f_n,
            n,
            f_t,
            xi_t,
            torque_i,
            torque_j,
            xi_r,
            overlap_fraction: overlap / ri.min(rj),
        };
        out.store(b, l);
    }
}

/// Hertz–Mindlin without rolling resistance
/// ([`ContactModel::HERTZ_MINDLIN`](crate::world::ContactModel::HERTZ_MINDLIN)) on every lane of
/// `b`: the arithmetic of [`evaluate`](super::evaluate) with
/// [`hertz::normal_force`](super::hertz::normal_force) and
/// [`mindlin::spring_at`](super::mindlin::spring_at), operation for operation, so that the
/// bits are the scalar law's (the Coulomb caps and the zero-damping branches become blends).
/// Reads the lanes' m* as well. `dt` is Δt, s.
#[inline(always)]
pub fn evaluate_lanes_hertz(b: &mut PairBatch, dt: f64) {
    for l in 0..LANES {
        let at = |a: &[Lane; 3]| [a[0][l], a[1][l], a[2][l]];
        let LaneContact {
            n,
            ri,
            rj,
            overlap,
            arm_i,
            arm_j,
            vc,
            v_n,
            ..
        } = LaneContact::of(b, l);
        let q = &b.params;
        let (modulus, c, m_eff, r_eff) = (q.modulus[l], q.hertz_damping[l], b.m_eff[l], b.r_eff[l]);
        // hertz::normal_force
        let root = (r_eff * overlap).sqrt();
        let elastic = 4.0 / 3.0 * modulus * root * overlap;
        let k_n = 2.0 * modulus * root;
        let damped = elastic + c * (m_eff * k_n).sqrt() * v_n;
        let f_lin = if c == 0.0 { elastic } else { damped };
        let f_n = if q.clip[l] != 0.0 {
            f_lin.max(0.0)
        } else {
            f_lin
        };
        let f_abs = f_n.abs();
        let kept = q.clip[l] != 0.0 && f_n == 0.0;
        let v_t = [vc[0] - v_n * n[0], vc[1] - v_n * n[1], vc[2] - v_n * n[2]];
        // mindlin::spring_at
        let k_t = 8.0 * q.shear_modulus[l] * (r_eff * overlap).sqrt();
        let g_t = if c == 0.0 {
            0.0
        } else {
            c * (m_eff * k_t).sqrt()
        };
        let spring = Spring {
            k: k_t,
            back: -1.0 / k_t,
            g: g_t,
            mu: q.tangential.friction[l],
        };
        let (f_t, xi_t) = capped_spring(at(&b.tangential), n, v_t, spring, f_abs, dt, true);
        let nft = cross(n, f_t);
        // Rolling `none`: the scalar law adds a zero torque (+0.0 on i, −0.0 on j) and zeroes
        // the rolling spring.
        let (mut torque_i, mut torque_j) = ([0.0; 3], [0.0; 3]);
        for c in 0..3 {
            torque_i[c] = arm_i * nft[c] + 0.0;
            torque_j[c] = arm_j * nft[c] - 0.0;
        }
        let out = LaneOut {
            kept,
            f_n,
            n,
            f_t,
            xi_t,
            torque_i,
            torque_j,
            xi_r: [0.0; 3],
            overlap_fraction: overlap / ri.min(rj),
        };
        out.store(b, l);
    }
}

#[cfg(test)]
pub(crate) mod tests;
