//! The fits of the paper's analysis (protocol §4–5), each a least-squares problem solved by the
//! `levenberg-marquardt` crate: the piecewise-linear φ(t), the rational φ_c(μ_p) and
//! ζ_c(μ_p), the stretched-exponential tail of the normal-force PDF and the exponential
//! chain-length distribution. Straight lines (α for t* < 60, the late z_cm slope) are
//! ordinary least squares in closed form. Reads plain (x, y) data; writes fitted parameters.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

/// A model y = f(x; p) with its gradient ∂f/∂p, for [`fit`].
pub trait Model {
    /// Number of parameters.
    const PARAMS: usize;
    /// f(x; p).
    fn value(&self, x: f64, p: &[f64]) -> f64;
    /// ∂f/∂p_k at x, into `grad` (length [`Model::PARAMS`]).
    fn gradient(&self, x: f64, p: &[f64], grad: &mut [f64]);
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Fitted parameters.
    pub params: Vec<f64>,
    /// Coefficient of determination R² = 1 − SS_res/SS_tot (unweighted, on y).
    pub r_squared: f64,
    /// Points used.
    pub points: usize,
    /// Whether the optimiser reported convergence.
    pub converged: bool,
}

struct Problem<'a, M: Model> {
    model: &'a M,
    x: &'a [f64],
    y: &'a [f64],
    w: &'a [f64],
    p: DVector<f64>,
}

impl<M: Model> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, M> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let p = self.p.as_slice();
        let r = DVector::from_iterator(
            self.x.len(),
            (0..self.x.len()).map(|k| self.w[k] * (self.model.value(self.x[k], p) - self.y[k])),
        );
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let p = self.p.as_slice();
        let mut j = DMatrix::zeros(self.x.len(), M::PARAMS);
        let mut g = vec![0.0; M::PARAMS];
        for k in 0..self.x.len() {
            self.model.gradient(self.x[k], p, &mut g);
            for (c, gc) in g.iter().enumerate() {
                j[(k, c)] = self.w[k] * gc;
            }
        }
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// Least-squares fit of `model` to (x, y) with weights `w` (residual w_k (f(x_k) − y_k);
/// None: all 1) from the initial guess `p0`. None with fewer points than parameters or
/// non-finite results.
pub fn fit<M: Model>(
    model: &M,
    x: &[f64],
    y: &[f64],
    w: Option<&[f64]>,
    p0: &[f64],
) -> Option<Fit> {
    assert_eq!(p0.len(), M::PARAMS);
    if x.len() < M::PARAMS || x.len() != y.len() {
        return None;
    }
    let ones = vec![1.0; x.len()];
    let problem = Problem {
        model,
        x,
        y,
        w: w.unwrap_or(&ones),
        p: DVector::from_column_slice(p0),
    };
    let (solved, report) = LevenbergMarquardt::new()
        .with_patience(200)
        .minimize(problem);
    let params: Vec<f64> = solved.p.iter().copied().collect();
    if !params.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(Fit {
        r_squared: r_squared(x, y, |t| model.value(t, &params)),
        points: x.len(),
        converged: report.termination.was_successful(),
        params,
    })
}

/// R² of the predictions `f` against y.
pub fn r_squared(x: &[f64], y: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = x.iter().zip(y).map(|(&t, &v)| (v - f(t)).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        f64::NAN
    }
}

/// φ(t) = max(φ0 (1 − α t), φ_c): the linear decrease of the first regime from the start of
/// extraction, then the plateau; parameters (φ0, α, φ_c). The kink is at
/// t_c = (1 − φ_c/φ0)/α, so that φ_c = φ0 (1 − α t_c) (protocol §5 reads the paper's formula this
/// way: φ0 is the initial packing fraction).
pub struct PhiOfTime;

impl Model for PhiOfTime {
    const PARAMS: usize = 3;
    fn value(&self, t: f64, p: &[f64]) -> f64 {
        (p[0] * (1.0 - p[1] * t)).max(p[2])
    }
    fn gradient(&self, t: f64, p: &[f64], g: &mut [f64]) {
        if p[0] * (1.0 - p[1] * t) >= p[2] {
            g.copy_from_slice(&[1.0 - p[1] * t, -p[0] * t, 0.0]);
        } else {
            g.copy_from_slice(&[0.0, 0.0, 1.0]);
        }
    }
}

/// The fitted φ(t) of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhiFit {
    /// φ0: packing fraction at the start of extraction.
    pub phi0: f64,
    /// α per unit t*.
    pub alpha: f64,
    /// t_c, t* since the start of extraction.
    pub t_c: f64,
    /// φ_c.
    pub phi_c: f64,
    /// R² of the fit.
    pub r_squared: f64,
}

/// Fits [`PhiOfTime`] to φ(t) (t in t* since the start of extraction). The initial guess:
/// φ0 and α from a straight line through the first fifth of the data, φ_c the mean of the
/// last fifth; the optimiser then moves all three. None with fewer than 10 points or no
/// decrease.
pub fn fit_phi(t: &[f64], phi: &[f64]) -> Option<PhiFit> {
    let n = t.len();
    if n < 10 {
        return None;
    }
    let head = (n / 5).max(3);
    let (a, b) = line(&t[..head], &phi[..head])?;
    let tail = &phi[n - n / 5..];
    let phi_c0 = tail.iter().sum::<f64>() / tail.len() as f64;
    let alpha0 = if a > 0.0 && b < 0.0 { -b / a } else { 1e-3 };
    // The guess must cross: φ_c below φ0.
    let p0 = [a, alpha0, phi_c0.min(a * 0.999)];
    let f = fit(&PhiOfTime, t, phi, None, &p0)?;
    let (phi0, alpha, phi_c) = (f.params[0], f.params[1], f.params[2]);
    Some(PhiFit {
        phi0,
        alpha,
        t_c: if alpha > 0.0 {
            (1.0 - phi_c / phi0) / alpha
        } else {
            f64::NAN
        },
        phi_c,
        r_squared: f.r_squared,
    })
}

/// φ(t) = max(φ0 (1 − α t), c + s t): the first regime's decrease, then a straight line of
/// slope s instead of the paper's flat plateau; parameters (φ0, α, c, s). With s = 0 it is
/// [`PhiOfTime`]. The kink, where the lines meet, is at t_k = (φ0 − c)/(φ0 α + s), with
/// φ_k = c + s t_k: the lowest φ of the fitted curve for s ≥ 0. It says what φ does after t_c
/// (a plateau when s is zero within the seed scatter, a drift otherwise).
pub struct PhiWithDrift;

impl Model for PhiWithDrift {
    const PARAMS: usize = 4;
    fn value(&self, t: f64, p: &[f64]) -> f64 {
        (p[0] * (1.0 - p[1] * t)).max(p[2] + p[3] * t)
    }
    fn gradient(&self, t: f64, p: &[f64], g: &mut [f64]) {
        if p[0] * (1.0 - p[1] * t) >= p[2] + p[3] * t {
            g.copy_from_slice(&[1.0 - p[1] * t, -p[0] * t, 0.0, 0.0]);
        } else {
            g.copy_from_slice(&[0.0, 0.0, 1.0, t]);
        }
    }
}

/// The fitted [`PhiWithDrift`] of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhiDriftFit {
    /// φ0.
    pub phi0: f64,
    /// α per unit t*.
    pub alpha: f64,
    /// The kink t_k, t* since the start of extraction.
    pub t_k: f64,
    /// φ at the kink, φ_k.
    pub phi_k: f64,
    /// The slope after the kink, s, per unit t*.
    pub drift: f64,
    /// R² of the fit.
    pub r_squared: f64,
}

impl PhiDriftFit {
    /// The parameters of [`PhiWithDrift`], (φ0, α, c, s).
    pub fn params(&self) -> [f64; 4] {
        [
            self.phi0,
            self.alpha,
            self.phi_k - self.drift * self.t_k,
            self.drift,
        ]
    }
}

/// Fits [`PhiWithDrift`] to φ(t), starting from the paper's model fitted first (`flat`) with
/// s = 0. None where the kink falls outside the data (no second line to fit).
pub fn fit_phi_drift(t: &[f64], phi: &[f64], flat: &PhiFit) -> Option<PhiDriftFit> {
    let p0 = [flat.phi0, flat.alpha, flat.phi_c, 0.0];
    let f = fit(&PhiWithDrift, t, phi, None, &p0)?;
    let [phi0, alpha, c, s] = [f.params[0], f.params[1], f.params[2], f.params[3]];
    let t_k = (phi0 - c) / (phi0 * alpha + s);
    let end = t.last().copied().unwrap_or(0.0);
    (t_k.is_finite() && t_k > 0.0 && t_k < end).then_some(PhiDriftFit {
        phi0,
        alpha,
        t_k,
        phi_k: c + s * t_k,
        drift: s,
        r_squared: f.r_squared,
    })
}

/// y = (p1 μ + p2)/(μ + q1): the paper's φ_c(μ_p); parameters (p1, p2, q1).
pub struct Rational;

impl Model for Rational {
    const PARAMS: usize = 3;
    fn value(&self, m: f64, p: &[f64]) -> f64 {
        (p[0] * m + p[1]) / (m + p[2])
    }
    fn gradient(&self, m: f64, p: &[f64], g: &mut [f64]) {
        let d = m + p[2];
        g.copy_from_slice(&[m / d, 1.0 / d, -(p[0] * m + p[1]) / (d * d)]);
    }
}

/// y = p0/(μ + q0): the paper's ζ_c(μ_p); parameters (p0, q0).
pub struct Reciprocal;

impl Model for Reciprocal {
    const PARAMS: usize = 2;
    fn value(&self, m: f64, p: &[f64]) -> f64 {
        p[0] / (m + p[1])
    }
    fn gradient(&self, m: f64, p: &[f64], g: &mut [f64]) {
        let d = m + p[1];
        g.copy_from_slice(&[1.0 / d, -p[0] / (d * d)]);
    }
}

/// ln P = ln A − x^c: the stretched-exponential tail of the normal-force PDF with
/// x = f_n/f̄_n (protocol §4); parameters (ln A, c).
pub struct StretchedTail;

impl Model for StretchedTail {
    const PARAMS: usize = 2;
    fn value(&self, x: f64, p: &[f64]) -> f64 {
        p[0] - x.powf(p[1])
    }
    fn gradient(&self, x: f64, p: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[1.0, -x.powf(p[1]) * x.ln()]);
    }
}

/// Fits [`StretchedTail`] to a density at bin centres x_k > 1 (in units of the mean) from
/// the bin counts: residuals on ln P_k weighted by √count_k (the Poisson error of ln P_k is
/// 1/√count_k); bins with fewer than `min_count` values are left out. Returns (A, c, R² on
/// ln P).
pub fn fit_tail(
    x: &[f64],
    density: &[f64],
    counts: &[u64],
    min_count: u64,
) -> Option<(f64, f64, f64)> {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut ws = Vec::new();
    for k in 0..x.len() {
        if x[k] > 1.0 && counts[k] >= min_count && density[k] > 0.0 {
            xs.push(x[k]);
            ys.push(density[k].ln());
            ws.push((counts[k] as f64).sqrt());
        }
    }
    if xs.len() < 4 {
        return None;
    }
    let f = fit(&StretchedTail, &xs, &ys, Some(&ws), &[0.0, 1.0])?;
    Some((f.params[0].exp(), f.params[1], f.r_squared))
}

/// ln P = a − L/λ: an exponential distribution of chain lengths L; parameters (a, λ).
pub struct ExponentialLog;

impl Model for ExponentialLog {
    const PARAMS: usize = 2;
    fn value(&self, l: f64, p: &[f64]) -> f64 {
        p[0] - l / p[1]
    }
    fn gradient(&self, l: f64, p: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[1.0, l / (p[1] * p[1])]);
    }
}

/// Straight line y = a + b x by ordinary least squares: (a, b); None with fewer than two
/// distinct x.
pub fn line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    if x.len() < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    Some((my - b * mx, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Gaussian noise by Box–Muller.
    fn noise(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
        use rand::RngExt;
        let (u, v): (f64, f64) = (rng.random(), rng.random());
        sigma * (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    #[test]
    fn phi_of_time_recovers_known_parameters() {
        // The paper's μ_p = 0.5 values: φ0 = 0.633, α = 9.5e-4, t_c = 139.7 → φ_c =
        // 0.633 (1 − 0.1327) = 0.549; samples every 0.1 t* over 396, noise σ = 2e-3 (the
        // scatter of φ in a 20 × 20 × 23 d cuboid, about 7 spheres of 11 000).
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (phi0, alpha, t_c) = (0.633, 9.5e-4, 139.7);
        let phi_c = phi0 * (1.0 - alpha * t_c);
        let t: Vec<f64> = (0..3960).map(|k| k as f64 * 0.1).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&s| PhiOfTime.value(s, &[phi0, alpha, phi_c]) + noise(&mut rng, 2e-3))
            .collect();
        let f = fit_phi(&t, &y).unwrap();
        // With 1400 points on the slope the standard errors are ~1e-4 (φ0), ~5e-6 (α),
        // ~1 (t_c); allow about 3σ.
        assert!((f.phi0 - phi0).abs() < 5e-4, "{f:?}");
        assert!((f.alpha - alpha).abs() / alpha < 0.03, "{f:?}");
        assert!((f.t_c - t_c).abs() < 4.0, "{f:?}");
        assert!((f.phi_c - phi_c).abs() < 3e-4, "{f:?}");
        assert!(f.r_squared > 0.9, "{f:?}");
    }

    #[test]
    fn the_drift_fit_recovers_a_rising_plateau_and_finds_none_on_a_flat_one() {
        // The committed μ_p = 0.5 run's shape: φ0 = 0.652, α = 9e-4, a kink at t* = 160, then
        // φ rising by 0.009 over the last 236 t* (s = 3.8e-5 per t*); noise σ = 2e-3 as
        // above. The paper's flat fit puts φ_c at a mean over the rise, above the kink; the
        // drift fit must find the kink's φ_k and s (standard error of s with 2360 points
        // over 236 t*: σ/(√n · 68 t*) ≈ 6e-7; allow 5e-6).
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (phi0, alpha, t_k, s) = (0.652, 9e-4, 160.0, 3.8e-5);
        let phi_k = phi0 * (1.0 - alpha * t_k);
        let p = [phi0, alpha, phi_k - s * t_k, s];
        let t: Vec<f64> = (0..3960).map(|k| k as f64 * 0.1).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| PhiWithDrift.value(x, &p) + noise(&mut rng, 2e-3))
            .collect();
        let flat = fit_phi(&t, &y).unwrap();
        assert!(flat.phi_c > phi_k + 1e-3, "{flat:?}");
        let f = fit_phi_drift(&t, &y, &flat).unwrap();
        assert!((f.drift - s).abs() < 5e-6, "{f:?}");
        assert!((f.phi_k - phi_k).abs() < 5e-4, "{f:?}");
        assert!((f.t_k - t_k).abs() < 6.0, "{f:?}");
        // A flat plateau: s comes back zero within the same error.
        let q = [phi0, alpha, phi_k, 0.0];
        let y: Vec<f64> = t
            .iter()
            .map(|&x| PhiWithDrift.value(x, &q) + noise(&mut rng, 2e-3))
            .collect();
        let f = fit_phi_drift(&t, &y, &fit_phi(&t, &y).unwrap()).unwrap();
        assert!(f.drift.abs() < 5e-6, "{f:?}");
    }

    #[test]
    fn rational_and_reciprocal_recover_the_papers_fits() {
        // Synthetic φ_c(μ_p) and ζ_c(μ_p) on the paper's eight μ_p with noise σ = 1e-3 (φ_c)
        // and 5e-3 (ζ_c); the fitted curves must come back within 4σ at every μ_p (the
        // parameters themselves are strongly correlated: a fit is judged by its curve).
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mu: Vec<f64> = (2..=9).map(|k| k as f64 / 10.0).collect();
        let p = [0.5248, 0.0329, 0.0404];
        let y: Vec<f64> = mu
            .iter()
            .map(|&m| Rational.value(m, &p) + noise(&mut rng, 1e-3))
            .collect();
        let f = fit(&Rational, &mu, &y, None, &[0.5, 0.0, 0.0]).unwrap();
        for &m in &mu {
            assert!((Rational.value(m, &f.params) - Rational.value(m, &p)).abs() < 4e-3);
        }
        assert!(f.r_squared > 0.9, "{f:?}");
        let q = [0.4747, 0.4417];
        let z: Vec<f64> = mu
            .iter()
            .map(|&m| Reciprocal.value(m, &q) + noise(&mut rng, 5e-3))
            .collect();
        let g = fit(&Reciprocal, &mu, &z, None, &[1.0, 1.0]).unwrap();
        // 8 points, σ = 5e-3: p0 and q0 to within ~5 %.
        assert!((g.params[0] - q[0]).abs() / q[0] < 0.05, "{g:?}");
        assert!((g.params[1] - q[1]).abs() / q[1] < 0.05, "{g:?}");
        assert!(g.r_squared > 0.99, "{g:?}");
    }

    #[test]
    fn tail_exponent_from_a_sampled_stretched_exponential() {
        // 200 000 draws of x on [0, 10) with P(x) ∝ exp(−x^c), c = 0.8 (rejection from a
        // uniform proposal: accept with probability exp(−x^c); truncation at 10 only changes
        // the normalisation, which A absorbs), binned as the recorder bins f_n/f̄_n; the fit
        // of the bins above x = 1 must return c within 0.03 (Poisson noise on ~100
        // populated bins).
        use rand::RngExt;
        let c = 0.8f64;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut counts = vec![0u64; 200];
        let mut n = 0u64;
        while n < 200_000 {
            let x = 10.0 * rng.random::<f64>();
            if rng.random::<f64>() < (-x.powf(c)).exp() {
                n += 1;
                counts[((x / 0.05) as usize).min(199)] += 1;
            }
        }
        let x: Vec<f64> = (0..200).map(|k| (k as f64 + 0.5) * 0.05).collect();
        let density: Vec<f64> = counts
            .iter()
            .map(|&k| k as f64 / (n as f64 * 0.05))
            .collect();
        let (_, got, r2) = fit_tail(&x, &density, &counts, 10).unwrap();
        assert!((got - c).abs() < 0.03, "c = {got}");
        assert!(r2 > 0.99);
    }

    #[test]
    fn line_is_exact_on_a_line() {
        let (a, b) = line(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12);
        assert!(line(&[1.0, 1.0], &[0.0, 1.0]).is_none());
    }
}
