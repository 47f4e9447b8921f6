//! The coarse-graining kernels φ of the continuum fields: a truncated Gaussian and Lucy's
//! polynomial, each normalised over the d resolved axes of a grid (d = 0, 1, 2, 3) and each
//! given by its per-axis standard deviation w, so that the two smear a field by the same
//! amount to leading order (f_CG = f + (w²/2) ∇²f + …, Goldhirsch, *Granular Matter* 12, 239,
//! 2010, §4). Pure functions; reads nothing, writes nothing.

use serde::{Deserialize, Serialize};

/// The shape of a kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// φ ∝ exp(−r²/2σ²) for r < 3σ (MercuryCG's cut-off), renormalised to unit integral.
    Gaussian,
    /// Lucy's φ ∝ (1 + 3r/c)(1 − r/c)³ for r < c (Lucy, *Astron. J.* 82, 1013, 1977; the
    /// kernel of Weinhart et al., *Granular Matter* 14, 289, 2012).
    Lucy,
}

impl Shape {
    /// The name a script gives it.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Gaussian => "gaussian",
            Shape::Lucy => "lucy",
        }
    }
}

/// A kernel of shape `shape` and per-axis standard deviation `width` w (m), normalised in
/// `dims` dimensions: ∫ φ d^d r = 1 and ∫ x_k² φ d^d r = w² along each resolved axis.
///
/// For the Gaussian that fixes σ = w / √τ_d, where τ_d = P(χ²_{d+2} < 9) / P(χ²_d < 9) is what
/// the cut at 3σ leaves of the per-axis variance (0.9733, 0.9495, 0.9178 for d = 1, 2, 3).
/// For Lucy it fixes the cut-off c = w / √v_d with v_d = 2/21, 5/56, 1/12 (the per-axis
/// second moment of Lucy's kernel in units of c²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    /// Its shape.
    pub shape: Shape,
    /// Per-axis standard deviation w, m.
    pub width: f64,
    /// Resolved dimensions d (0: the grid averages over every axis).
    pub dims: usize,
    /// Where φ ends, m (3σ or c).
    cutoff: f64,
    /// The Gaussian's σ, m (unused for Lucy).
    sigma: f64,
    /// The normalisation A_d of φ(r) = A_d f(r).
    norm: f64,
}

/// P(χ²_d < 9), d = 1…5, from the closed forms (erf and e^{−9/2}).
fn chi2_below_9(d: usize) -> f64 {
    let e = (-4.5f64).exp();
    let p1 = libm::erf(3.0 / std::f64::consts::SQRT_2);
    let p3 = p1 - (2.0 / std::f64::consts::PI).sqrt() * 3.0 * e;
    match d {
        1 => p1,
        2 => 1.0 - e,
        3 => p3,
        4 => 1.0 - e * (1.0 + 4.5),
        // P(χ²_{k+2} < x) = P(χ²_k < x) − (x/2)^{k/2} e^{−x/2} / Γ(k/2 + 1), k = 3.
        5 => p3 - 4.5f64.powf(1.5) * e / (0.75 * std::f64::consts::PI.sqrt()),
        _ => 1.0,
    }
}

impl Kernel {
    /// The kernel of `shape` with per-axis standard deviation `width` (m, > 0) over `dims`
    /// resolved axes (0…3).
    pub fn new(shape: Shape, width: f64, dims: usize) -> Self {
        use std::f64::consts::PI;
        let d = dims.min(3);
        let (cutoff, sigma, norm) = match shape {
            Shape::Gaussian => {
                let tau = if d == 0 {
                    1.0
                } else {
                    chi2_below_9(d + 2) / chi2_below_9(d)
                };
                let s = width / tau.sqrt();
                let norm = 1.0 / ((2.0 * PI * s * s).powf(d as f64 / 2.0) * chi2_below_9(d));
                (3.0 * s, s, norm)
            }
            Shape::Lucy => {
                let v = [1.0, 2.0 / 21.0, 5.0 / 56.0, 1.0 / 12.0][d];
                let c = width / f64::sqrt(v);
                let norm = match d {
                    0 => 1.0,
                    1 => 5.0 / (4.0 * c),
                    2 => 5.0 / (PI * c * c),
                    _ => 105.0 / (16.0 * PI * c * c * c),
                };
                (c, 0.0, norm)
            }
        };
        Self {
            shape,
            width,
            dims: d,
            cutoff,
            sigma,
            norm,
        }
    }

    /// Where φ ends, m: 3σ for the Gaussian, c for Lucy.
    #[inline]
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// φ at squared distance `r2` (m²) over the resolved axes, 1/m^d (0 beyond the cut-off;
    /// 1 with no resolved axis).
    #[inline]
    pub fn value(&self, r2: f64) -> f64 {
        if self.dims == 0 {
            return 1.0;
        }
        let c = self.cutoff;
        if r2 >= c * c {
            return 0.0;
        }
        match self.shape {
            Shape::Gaussian => self.norm * (-0.5 * r2 / (self.sigma * self.sigma)).exp(),
            Shape::Lucy => {
                let u = r2.sqrt() / c;
                let m = 1.0 - u;
                self.norm * (1.0 + 3.0 * u) * m * m * m
            }
        }
    }

    /// The one-dimensional kernel's cumulative ∫_{−∞}^{u} φ(s) ds (for `dims` = 1): 0 below
    /// −cut-off, 1 above it. The line integral of φ along a branch vector is a difference of
    /// two of these.
    #[inline]
    pub fn cumulative(&self, u: f64) -> f64 {
        let c = self.cutoff;
        if u <= -c {
            return 0.0;
        }
        if u >= c {
            return 1.0;
        }
        match self.shape {
            Shape::Gaussian => {
                let std = |x: f64| 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2);
                let tail = std(-3.0);
                (std(u / self.sigma) - tail) / (1.0 - 2.0 * tail)
            }
            Shape::Lucy => {
                // (5/4)(t − 2t³ + 2t⁴ − 3t⁵/5), by Horner.
                let t = (u / c).abs();
                let half = 1.25 * t * (1.0 + t * t * (-2.0 + t * (2.0 - 0.6 * t)));
                0.5 + half.copysign(u)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ over the resolved axes by the midpoint rule on a fine grid (h = cut-off / 200): the
    /// normalisation and the per-axis second moment. The rule's error on these smooth,
    /// compactly supported integrands is far below the 1e-5 tolerance (Lucy's kernel has a
    /// continuous second derivative at r = c; the Gaussian's jump at 3σ is 1 % of its peak and
    /// costs O(h) ≈ 1e-6 of the integral).
    fn moments(k: &Kernel) -> (f64, f64) {
        let c = k.cutoff();
        let n = 400usize;
        let h = 2.0 * c / n as f64;
        let x = |i: usize| -c + (i as f64 + 0.5) * h;
        let (mut m0, mut m2) = (0.0, 0.0);
        match k.dims {
            1 => {
                for i in 0..n {
                    let p = k.value(x(i) * x(i)) * h;
                    m0 += p;
                    m2 += p * x(i) * x(i);
                }
            }
            2 => {
                for i in 0..n {
                    for j in 0..n {
                        let p = k.value(x(i) * x(i) + x(j) * x(j)) * h * h;
                        m0 += p;
                        m2 += p * x(i) * x(i);
                    }
                }
            }
            _ => {
                let n = 160;
                let h = 2.0 * c / n as f64;
                let x = |i: usize| -c + (i as f64 + 0.5) * h;
                for i in 0..n {
                    for j in 0..n {
                        for l in 0..n {
                            let p = k.value(x(i) * x(i) + x(j) * x(j) + x(l) * x(l)) * h.powi(3);
                            m0 += p;
                            m2 += p * x(i) * x(i);
                        }
                    }
                }
            }
        }
        (m0, m2)
    }

    #[test]
    fn kernels_integrate_to_one_with_the_given_width() {
        let w = 1.3e-3;
        for shape in [Shape::Gaussian, Shape::Lucy] {
            for d in 1..=3 {
                let k = Kernel::new(shape, w, d);
                let (m0, m2) = moments(&k);
                // 3-D: a coarser grid (160³), whose error on the Gaussian's edge is ~1e-4.
                let tol = if d == 3 { 3e-4 } else { 1e-5 };
                assert!((m0 - 1.0).abs() < tol, "{shape:?} d={d}: ∫φ = {m0}");
                assert!(
                    (m2 / (w * w) - 1.0).abs() < 10.0 * tol,
                    "{shape:?} d={d}: ⟨x²⟩ = {m2}"
                );
            }
        }
    }

    #[test]
    fn the_cumulative_is_the_integral_of_the_one_dimensional_kernel() {
        for shape in [Shape::Gaussian, Shape::Lucy] {
            let k = Kernel::new(shape, 1e-3, 1);
            let c = k.cutoff();
            assert_eq!(k.cumulative(-1.01 * c), 0.0);
            assert_eq!(k.cumulative(1.01 * c), 1.0);
            assert!((k.cumulative(0.0) - 0.5).abs() < 1e-15);
            // Trapezoid from −c to u, 20 000 intervals: error ~1e-9 here.
            for &u in &[-0.7 * c, -0.1 * c, 0.35 * c, 0.9 * c] {
                let n = 20_000;
                let h = (u + c) / n as f64;
                let s: f64 = (0..=n)
                    .map(|i| {
                        let x = -c + i as f64 * h;
                        let f = k.value(x * x);
                        if i == 0 || i == n { 0.5 * f } else { f }
                    })
                    .sum::<f64>()
                    * h;
                assert!(
                    (k.cumulative(u) - s).abs() < 1e-6,
                    "{shape:?} u={u}: {} vs {s}",
                    k.cumulative(u)
                );
            }
        }
    }
}
