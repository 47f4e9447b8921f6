//! Coarse-grained continuum fields (Goldhirsch, *Granular Matter* 12, 239, 2010; Weinhart,
//! Thornton, Luding & Bokhove, *Granular Matter* 14, 289, 2012): density, solid fraction,
//! momentum and velocity, and the kinetic and contact stress tensors, on a grid, from the
//! particles and the contacts of one step, and their averages over a time window.
//!
//! With a kernel φ of per-axis width w ([`kernel`]), at a grid point r:
//!
//! - density ρ(r) = Σ_i m_i φ(r − x_i), kg/m³; solid fraction ν(r) = Σ_i V_i φ(r − x_i);
//! - momentum j(r) = Σ_i m_i v_i φ(r − x_i), kg/(m² s); velocity V = j / ρ, m/s;
//! - kinetic stress σᵏ = Σ_i m_i (v_i − V)(v_i − V) φ = Σ_i m_i v_i v_i φ − ρ V V, Pa;
//! - contact stress σᶜ_αβ(r) = Σ_c f_α (x_i − x_j)_β ∫₀¹ φ(r − x_i − s (x_j − x_i)) ds, Pa,
//!   over the touching pairs (f the force on i) and, with the contact point c for x_j, the
//!   sphere–wall contacts ([`Branch`]).
//!
//! Stresses are compression positive (the granular convention: σ_zz at rest is the weight
//! above). Over a window the sums are averaged sample by sample and V, σᵏ are formed from the
//! averages, so the kinetic stress holds the fluctuations about the window's mean flow.
//!
//! An axis with one cell is averaged over the grid's extent [lo, hi] along it (the kernel is
//! uniform there, 1/L): a profile along z is `cells: [1, 1, n]`, the box average is
//! `[1, 1, 1]`. The other (resolved) axes carry the kernel, normalised in their number d.
//! The line integral is exact in one dimension (a difference of the kernel's cumulative) and
//! by Gauss–Legendre quadrature along the segment in two and three.
//!
//! Pure functions over plain data: reads positions, velocities, masses, volumes and
//! branches; writes the caller's arrays.

pub mod kernel;
mod spec;

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use crate::physics::contact::branches::Branch;
use crate::world::PeriodicBox;
pub use kernel::{Kernel, Shape};
pub use spec::{FieldsSpec, MAX_POINTS};

/// Values accumulated per grid point: mass, volume, momentum (3), momentum flux m v v (6, in
/// the order of [`SYMMETRIC`]) and the contact stress (9, row-major αβ).
pub const COMPONENTS: usize = 20;
const MASS: usize = 0;
const MOMENTUM: usize = 2;
const FLUX: usize = 5;
const CONTACT: usize = 11;

/// The pairs (α, β) of the six stored components of a symmetric tensor: xx, yy, zz, xy, yz,
/// xz (ParaView's order for a six-component tensor).
pub const SYMMETRIC: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

/// What one step gives the fields: the particles (positions as the contact stage saw them,
/// velocities, masses, volumes) and the contacts.
pub struct Sources<'a> {
    /// Centres, m (unwrapped).
    pub pos: &'a [DVec3],
    /// Velocities, m/s.
    pub vel: &'a [DVec3],
    /// Masses, kg.
    pub mass: &'a [f64],
    /// Volumes, m³.
    pub volume: &'a [f64],
    /// The touching contacts.
    pub branches: &'a [Branch],
}

/// Gauss–Legendre nodes and weights on [−1, 1] for 2, 4 and 8 points (Abramowitz & Stegun,
/// table 25.4).
const GL2: [(f64, f64); 2] = [
    (-0.577_350_269_189_625_8, 1.0),
    (0.577_350_269_189_625_8, 1.0),
];
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// The grid as the deposit loops see it.
struct Layout {
    kernel: Kernel,
    lo: DVec3,
    h: DVec3,
    n: [usize; 3],
    resolved: [bool; 3],
    /// The period along each axis (0 where open).
    period: DVec3,
    box_lo: DVec3,
    /// Averaged axes that need no clip: periodic ones the grid spans whole.
    spans: [bool; 3],
    lo_avg: DVec3,
    hi_avg: DVec3,
    /// 1 / Π L over the averaged axes, 1/m^(3−d).
    inv_avg: f64,
    /// In a shearing box whose gradient axis the grid resolves: (gradient, flow, U). A
    /// sphere's images one period up and down then carry its momentum ± m U along the flow.
    slide: Option<(usize, usize, f64)>,
}

impl Layout {
    fn new(spec: &FieldsSpec, periodic: Option<&PeriodicBox>) -> Self {
        let resolved = spec.resolved();
        let mut period = DVec3::ZERO;
        let mut box_lo = DVec3::ZERO;
        let mut spans = [false; 3];
        let mut inv_avg = 1.0;
        for a in 0..3 {
            if let Some(p) = periodic.filter(|p| p.axes[a]) {
                period[a] = p.length()[a];
                box_lo[a] = p.lo[a];
                let tol = 1e-9 * period[a];
                spans[a] = !resolved[a]
                    && (spec.lo[a] - p.lo[a]).abs() <= tol
                    && (spec.hi[a] - p.hi[a]).abs() <= tol;
            }
            if !resolved[a] {
                inv_avg /= spec.hi[a] - spec.lo[a];
            }
        }
        let slide = periodic
            .and_then(|p| p.shear.map(|sh| (sh, p.row_velocity()[sh.flow])))
            .filter(|(sh, _)| resolved[sh.gradient])
            .map(|(sh, u)| (sh.gradient, sh.flow, u));
        Self {
            slide,
            kernel: spec.kernel(),
            lo: spec.lo,
            h: spec.spacing(),
            n: spec.cells,
            resolved,
            period,
            box_lo,
            spans,
            lo_avg: spec.lo,
            hi_avg: spec.hi,
            inv_avg,
        }
    }

    /// `x` wrapped into the periodic box along its periodic axes.
    fn wrap(&self, x: DVec3) -> DVec3 {
        let mut x = x;
        for a in 0..3 {
            let l = self.period[a];
            if l > 0.0 {
                x[a] = self.box_lo[a] + (x[a] - self.box_lo[a]).rem_euclid(l);
            }
        }
        x
    }

    /// The grid indices along resolved axis `a` within `reach` (m) of the interval
    /// [x0, x1], each with its offset g − x0 (to x0's nearest image on a periodic axis).
    fn near(&self, a: usize, (x0, x1): (f64, f64), reach: f64, out: &mut Vec<(usize, f64)>) {
        self.near_images(a, (x0, x1), reach, out, true);
    }

    /// [`near`](Self::near), over the nearest images of the interval along a periodic axis
    /// (`images`) or over the interval itself only.
    fn near_images(
        &self,
        a: usize,
        (x0, x1): (f64, f64),
        reach: f64,
        out: &mut Vec<(usize, f64)>,
        images: bool,
    ) {
        out.clear();
        if !self.resolved[a] {
            out.push((0, 0.0));
            return;
        }
        let l = self.period[a];
        let shifts: &[f64] = if l > 0.0 && images {
            &[-1.0, 0.0, 1.0]
        } else {
            &[0.0]
        };
        let (lo, hi) = (x0.min(x1), x0.max(x1));
        for &s in shifts {
            let (a0, a1) = (lo + s * l, hi + s * l);
            let first = ((a0 - reach - self.lo[a]) / self.h[a] - 0.5)
                .ceil()
                .max(0.0);
            let last = ((a1 + reach - self.lo[a]) / self.h[a] - 0.5).floor();
            if last < first || first >= self.n[a] as f64 {
                continue;
            }
            let last = (last as usize).min(self.n[a] - 1);
            for i in first as usize..=last {
                let g = self.lo[a] + (i as f64 + 0.5) * self.h[a];
                out.push((i, g - (x0 + s * l)));
            }
        }
    }

    /// Adds `scale` φ(r − x) `vals` at every grid point r within the kernel of `x` (over the
    /// resolved axes only), into components `offset..` of `acc`.
    fn deposit(
        &self,
        x: DVec3,
        scale: f64,
        (offset, vals): (usize, &[f64]),
        acc: &mut [f64],
        scratch: &mut [Vec<(usize, f64)>; 3],
    ) {
        let c = self.kernel.cutoff();
        // A shearing box's sphere is deposited image by image along the gradient (see
        // `particle`).
        let own = self.slide.map(|s| s.0);
        for a in 0..3 {
            self.near_images(a, (x[a], x[a]), c, &mut scratch[a], own != Some(a));
        }
        let [nx, ny, _] = self.n;
        for &(iz, dz) in &scratch[2] {
            for &(iy, dy) in &scratch[1] {
                for &(ix, dx) in &scratch[0] {
                    let phi = self.kernel.value(dx * dx + dy * dy + dz * dz);
                    if phi == 0.0 {
                        continue;
                    }
                    let base = ((iz * ny + iy) * nx + ix) * COMPONENTS + offset;
                    let w = scale * phi;
                    let dst = &mut acc[base..base + vals.len()];
                    for (a, v) in dst.iter_mut().zip(vals) {
                        *a += w * v;
                    }
                }
            }
        }
    }

    /// The averaged axes' weight of a point: 1/Π L inside the grid's extent, 0 outside.
    fn averaged_weight(&self, x: DVec3) -> f64 {
        for a in 0..3 {
            if self.resolved[a] || self.spans[a] {
                continue;
            }
            if x[a] < self.lo_avg[a] || x[a] >= self.hi_avg[a] {
                return 0.0;
            }
        }
        self.inv_avg
    }

    /// The part [s0, s1] of the segment x + s b, s ∈ [0, 1], inside the grid's extent along
    /// the averaged axes (None: outside).
    fn clip(&self, x: DVec3, b: DVec3) -> Option<(f64, f64)> {
        let (mut s0, mut s1) = (0.0f64, 1.0f64);
        for a in 0..3 {
            if self.resolved[a] || self.spans[a] {
                continue;
            }
            let (lo, hi) = (self.lo_avg[a], self.hi_avg[a]);
            if b[a].abs() < 1e-300 {
                if x[a] < lo || x[a] >= hi {
                    return None;
                }
                continue;
            }
            let (t0, t1) = ((lo - x[a]) / b[a], (hi - x[a]) / b[a]);
            s0 = s0.max(t0.min(t1));
            s1 = s1.min(t0.max(t1));
        }
        (s1 > s0).then_some((s0, s1))
    }

    fn particle(
        &self,
        x: DVec3,
        v: DVec3,
        m: f64,
        vol: f64,
        acc: &mut [f64],
        s: &mut [Vec<(usize, f64)>; 3],
    ) {
        let x = self.wrap(x);
        let w = self.averaged_weight(x);
        if w == 0.0 {
            return;
        }
        let vals = |v: DVec3| {
            [
                m,
                vol,
                m * v.x,
                m * v.y,
                m * v.z,
                m * v.x * v.x,
                m * v.y * v.y,
                m * v.z * v.z,
                m * v.x * v.y,
                m * v.y * v.z,
                m * v.x * v.z,
            ]
        };
        match self.slide {
            None => self.deposit(x, w, (MASS, &vals(v)), acc, s),
            Some((g, f, u)) => {
                // The images k = −1, 0, 1 periods up the gradient move k U faster along the
                // flow (the grid averages over the flow, so their offset along it does not
                // matter).
                for k in [-1.0, 0.0, 1.0] {
                    let mut y = x;
                    y[g] += k * self.period[g];
                    let vk = v + DVec3::AXES[f] * (k * u);
                    self.deposit(y, w, (MASS, &vals(vk)), acc, s);
                }
            }
        }
    }

    fn branch(&self, br: &Branch, acc: &mut [f64], s: &mut [Vec<(usize, f64)>; 3]) {
        let x = self.wrap(br.start);
        let b = br.vector;
        let Some((s0, s1)) = self.clip(x, b) else {
            return;
        };
        let mut t = [0.0; 9];
        for al in 0..3 {
            for be in 0..3 {
                t[3 * al + be] = -br.force[al] * b[be];
            }
        }
        if self.kernel.dims == 1 {
            // The averaged axes' 1/Π L once, not at every point.
            t.iter_mut().for_each(|v| *v *= self.inv_avg);
        }
        let w = self.kernel.width;
        match self.kernel.dims {
            0 => {
                for (m, v) in t.iter().enumerate() {
                    acc[CONTACT + m] += self.inv_avg * (s1 - s0) * v;
                }
            }
            1 => {
                let a = (0..3).find(|&a| self.resolved[a]).unwrap_or(2);
                let (e0, e1) = (x[a] + s0 * b[a], x[a] + s1 * b[a]);
                self.near(a, (e0, e1), self.kernel.cutoff(), &mut s[0]);
                let ba = b[a];
                let short = (ba * (s1 - s0)).abs() < 1e-4 * w;
                let stride = [1, self.n[0], self.n[0] * self.n[1]][a];
                for &(i, d0) in &s[0] {
                    // d0 = g − e0; the offset of g from the segment's start x is d0 + s0 b.
                    let d = d0 + s0 * ba;
                    let integral = if short {
                        let u = d - 0.5 * (s0 + s1) * ba;
                        (s1 - s0) * self.kernel.value(u * u)
                    } else {
                        (self.kernel.cumulative(d - s0 * ba) - self.kernel.cumulative(d - s1 * ba))
                            / ba
                    };
                    if integral == 0.0 {
                        continue;
                    }
                    let base = i * stride * COMPONENTS + CONTACT;
                    let dst = &mut acc[base..base + 9];
                    for (a, v) in dst.iter_mut().zip(&t) {
                        *a += integral * v;
                    }
                }
            }
            _ => {
                let mut res = b;
                for a in 0..3 {
                    if !self.resolved[a] {
                        res[a] = 0.0;
                    }
                }
                let len = res.length() * (s1 - s0);
                let nodes: &[(f64, f64)] = if len <= 0.5 * w {
                    &GL2
                } else if len <= 2.0 * w {
                    &GL4
                } else {
                    &GL8
                };
                let (mid, half) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
                for &(xi, wq) in nodes {
                    let p = x + (mid + half * xi) * b;
                    self.deposit(p, self.inv_avg * half * wq, (CONTACT, &t), acc, s);
                }
            }
        }
    }
}

/// The fields of one step on the grid of `spec`: `COMPONENTS` sums per point (x fastest).
/// The sources are cut into a number of pieces fixed by the grid's size (never by the thread
/// count), each summed into its own grid, and the grids are added in piece order: the same
/// bits on any number of threads.
pub fn sample(spec: &FieldsSpec, periodic: Option<&PeriodicBox>, src: &Sources) -> Vec<f64> {
    let layout = Layout::new(spec, periodic);
    let len = spec.points() * COMPONENTS;
    // At most 16 pieces, and at most 64 MiB of piece grids.
    let pieces = ((64usize << 20) / (8 * len).max(1)).clamp(1, 16);
    let np = src.pos.len();
    let nb = src.branches.len();
    let grids: Vec<Vec<f64>> = (0..pieces)
        .into_par_iter()
        .map(|k| {
            let mut acc = vec![0.0; len];
            let mut s: [Vec<(usize, f64)>; 3] = Default::default();
            for i in np * k / pieces..np * (k + 1) / pieces {
                layout.particle(
                    src.pos[i],
                    src.vel[i],
                    src.mass[i],
                    src.volume[i],
                    &mut acc,
                    &mut s,
                );
            }
            for c in nb * k / pieces..nb * (k + 1) / pieces {
                layout.branch(&src.branches[c], &mut acc, &mut s);
            }
            acc
        })
        .collect();
    let mut out = vec![0.0; len];
    for g in &grids {
        for (o, v) in out.iter_mut().zip(g) {
            *o += v;
        }
    }
    out
}

/// The running sums of one averaging window.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Samples added.
    pub samples: u64,
    /// Their sums, `COMPONENTS` per point.
    pub sum: Vec<f64>,
}

impl Window {
    /// Adds one step's fields.
    pub fn add(&mut self, frame: &[f64]) {
        if self.sum.len() != frame.len() {
            self.sum = vec![0.0; frame.len()];
        }
        for (s, f) in self.sum.iter_mut().zip(frame) {
            *s += f;
        }
        self.samples += 1;
    }

    /// The window's fields at each point (empty before any sample).
    pub fn fields(&self) -> Vec<FieldPoint> {
        if self.samples == 0 {
            return Vec::new();
        }
        let inv = 1.0 / self.samples as f64;
        self.sum
            .chunks_exact(COMPONENTS)
            .map(|c| FieldPoint::of(c, inv))
            .collect()
    }
}

/// The fields at one grid point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FieldPoint {
    /// ρ, kg/m³.
    pub density: f64,
    /// ν, the solid fraction.
    pub volume_fraction: f64,
    /// j, kg/(m² s).
    pub momentum: DVec3,
    /// V = j / ρ, m/s (zero where ρ = 0).
    pub velocity: DVec3,
    /// σᵏ (xx, yy, zz, xy, yz, xz), Pa.
    pub kinetic: [f64; 6],
    /// σᶜ_αβ, row-major, Pa.
    pub contact: [f64; 9],
}

impl FieldPoint {
    fn of(c: &[f64], inv: f64) -> Self {
        let rho = c[MASS] * inv;
        let j = DVec3::new(c[MOMENTUM], c[MOMENTUM + 1], c[MOMENTUM + 2]) * inv;
        let v = if rho > 0.0 { j / rho } else { DVec3::ZERO };
        let mut kinetic = [0.0; 6];
        for (m, &(a, b)) in SYMMETRIC.iter().enumerate() {
            kinetic[m] = c[FLUX + m] * inv - j[a] * v[b];
        }
        let mut contact = [0.0; 9];
        for (m, x) in contact.iter_mut().enumerate() {
            *x = c[CONTACT + m] * inv;
        }
        Self {
            density: rho,
            volume_fraction: c[1] * inv,
            momentum: j,
            velocity: v,
            kinetic,
            contact,
        }
    }

    /// σ_αβ = σᵏ_αβ + σᶜ_αβ, Pa.
    pub fn stress(&self, a: usize, b: usize) -> f64 {
        let k = SYMMETRIC
            .iter()
            .position(|&p| p == (a.min(b), a.max(b)))
            .map_or(0.0, |m| self.kinetic[m]);
        k + self.contact[3 * a + b]
    }

    /// The pressure p = tr σ / 3, Pa.
    pub fn pressure(&self) -> f64 {
        (0..3).map(|a| self.stress(a, a)).sum::<f64>() / 3.0
    }
}

#[cfg(test)]
mod tests;
