//! Size distributions of a fill: the diameters of its spheres, drawn from a seeded random
//! stream of their own (so that a fill's positions do not depend on how its sizes were
//! drawn, and a one-size fill gives the positions it always gave). Reads nothing; returns
//! diameters for [`Placed::add_fill`](crate::protocol::place::Placed::add_fill).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, LogNormal, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::units::fmt_number;

/// The largest ratio of the largest to the smallest diameter of a run that the neighbour
/// search is sized for: its cells are as large as the largest sphere, so a wider spread
/// puts ever more small spheres in one cell (tested against brute force at this ratio).
pub const MAX_SIZE_RATIO: f64 = 3.0;

/// Tries to draw a truncated diameter before the cut-offs are called too narrow.
const MAX_REDRAWS: usize = 1000;

/// How the diameters of a fill are distributed (all in m). Fractions and distributions are
/// by number unless said otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SizeDistribution {
    /// Every sphere the same diameter.
    Mono(f64),
    /// Uniform in [min, max] by number.
    Uniform {
        /// Smallest diameter, m.
        min: f64,
        /// Largest diameter, m.
        max: f64,
    },
    /// Normal with `mean` and `sd`, cut to [min, max] (drawn again outside).
    Normal {
        /// Mean of the untruncated distribution, m.
        mean: f64,
        /// Standard deviation of the untruncated distribution, m.
        sd: f64,
        /// Smallest diameter, m.
        min: f64,
        /// Largest diameter, m.
        max: f64,
    },
    /// Log-normal: ln d is normal with median `median` (m) and standard deviation `sigma`,
    /// cut to [min, max] (drawn again outside).
    LogNormal {
        /// Median diameter, m.
        median: f64,
        /// Standard deviation of ln d.
        sigma: f64,
        /// Smallest diameter, m.
        min: f64,
        /// Largest diameter, m.
        max: f64,
    },
    /// A discrete mixture: `diameters[k]` with number fraction `fractions[k]` (the counts are
    /// exact, rounded by largest remainder, and the order is shuffled).
    Mixture {
        /// The diameters, m.
        diameters: Vec<f64>,
        /// Their number fractions (summing to 1).
        fractions: Vec<f64>,
    },
}

impl SizeDistribution {
    /// A mixture given by volume fractions φ_k: number fractions ∝ φ_k / d_k³.
    pub fn mixture_by_volume(diameters: Vec<f64>, volume_fractions: &[f64]) -> Self {
        let w: Vec<f64> = diameters
            .iter()
            .zip(volume_fractions)
            .map(|(d, f)| f / d.powi(3))
            .collect();
        let sum: f64 = w.iter().sum();
        Self::Mixture {
            diameters,
            fractions: w.iter().map(|x| x / sum).collect(),
        }
    }

    /// The smallest diameter the distribution can give, m.
    pub fn min(&self) -> f64 {
        match self {
            Self::Mono(d) => *d,
            Self::Uniform { min, .. } | Self::Normal { min, .. } | Self::LogNormal { min, .. } => {
                *min
            }
            Self::Mixture { diameters, .. } => diameters.iter().copied().fold(f64::MAX, f64::min),
        }
    }

    /// The largest diameter the distribution can give, m.
    pub fn max(&self) -> f64 {
        match self {
            Self::Mono(d) => *d,
            Self::Uniform { max, .. } | Self::Normal { max, .. } | Self::LogNormal { max, .. } => {
                *max
            }
            Self::Mixture { diameters, .. } => diameters.iter().copied().fold(0.0, f64::max),
        }
    }

    /// Checks the parameters: positive, finite diameters; min < max; a ratio max/min of at
    /// most [`MAX_SIZE_RATIO`]; fractions that are non-negative and sum to 1.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(UnjamError::invalid(m));
        let positive = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(UnjamError::invalid(format!(
                    "`{name}` = {} m must be positive",
                    fmt_number(v)
                )))
            }
        };
        match self {
            Self::Mono(d) => positive("diameter", *d)?,
            Self::Uniform { min, max } => {
                positive("min", *min)?;
                positive("max", *max)?;
            }
            Self::Normal { mean, sd, min, max } => {
                positive("mean", *mean)?;
                positive("sd", *sd)?;
                positive("min", *min)?;
                positive("max", *max)?;
                if !(*min < *mean + 3.0 * sd && *max > *mean - 3.0 * sd) {
                    return bad(format!(
                        "cut-offs [{}, {}] m miss the distribution (mean {} m, sd {} m)",
                        fmt_number(*min),
                        fmt_number(*max),
                        fmt_number(*mean),
                        fmt_number(*sd)
                    ));
                }
            }
            Self::LogNormal {
                median,
                sigma,
                min,
                max,
            } => {
                positive("median", *median)?;
                if !(sigma.is_finite() && *sigma > 0.0) {
                    return bad(format!("`sigma` = {} must be positive", fmt_number(*sigma)));
                }
                positive("min", *min)?;
                positive("max", *max)?;
                let (lo, hi) = (median * (-3.0 * sigma).exp(), median * (3.0 * sigma).exp());
                if !(*min < hi && *max > lo) {
                    return bad(format!(
                        "cut-offs [{}, {}] m miss the distribution (median {} m, sigma {})",
                        fmt_number(*min),
                        fmt_number(*max),
                        fmt_number(*median),
                        fmt_number(*sigma)
                    ));
                }
            }
            Self::Mixture {
                diameters,
                fractions,
            } => {
                if diameters.is_empty() || diameters.len() != fractions.len() {
                    return bad(format!(
                        "a mixture needs as many fractions as diameters ({} and {})",
                        diameters.len(),
                        fractions.len()
                    ));
                }
                for d in diameters {
                    positive("diameters", *d)?;
                }
                if fractions.iter().any(|f| !(f.is_finite() && *f >= 0.0)) {
                    return bad("`fractions` must be ≥ 0".into());
                }
                let sum: f64 = fractions.iter().sum();
                if (sum - 1.0).abs() > 1e-6 {
                    return bad(format!("`fractions` sum to {}, not 1", fmt_number(sum)));
                }
            }
        }
        let (lo, hi) = (self.min(), self.max());
        if hi < lo {
            return bad(format!(
                "`min` = {} m must not exceed `max` = {} m",
                fmt_number(lo),
                fmt_number(hi)
            ));
        }
        if hi > MAX_SIZE_RATIO * lo * (1.0 + 1e-12) {
            return bad(format!(
                "diameters from {} to {} m span a ratio of {:.3}; the neighbour search is \
                 sized for a ratio of at most {MAX_SIZE_RATIO}",
                fmt_number(lo),
                fmt_number(hi),
                hi / lo
            ));
        }
        Ok(())
    }

    /// `n` diameters (m) from `seed`, in the order drawn (a mixture: shuffled). A truncated
    /// distribution whose cut-offs keep too little of it to draw from is an error.
    pub fn draw(&self, n: usize, seed: u64) -> Result<Vec<f64>> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // A stream of its own: the positions use stream 0 of the same seed.
        rng.set_stream(1);
        let truncated = |rng: &mut ChaCha8Rng, f: &dyn Fn(&mut ChaCha8Rng) -> f64, lo, hi| {
            for _ in 0..MAX_REDRAWS {
                let d = f(rng);
                if d >= lo && d <= hi {
                    return Ok(d);
                }
            }
            Err(UnjamError::invalid(format!(
                "the cut-offs [{}, {}] m keep less than 1/{MAX_REDRAWS} of the distribution",
                fmt_number(lo),
                fmt_number(hi)
            )))
        };
        match self {
            Self::Mono(d) => Ok(vec![*d; n]),
            Self::Uniform { min, max } => Ok((0..n)
                .map(|_| {
                    if max > min {
                        rng.random_range(*min..=*max)
                    } else {
                        *min
                    }
                })
                .collect()),
            Self::Normal { mean, sd, min, max } => {
                let dist = Normal::new(*mean, *sd)
                    .map_err(|e| UnjamError::invalid(format!("normal sizes: {e}")))?;
                (0..n)
                    .map(|_| truncated(&mut rng, &|r| dist.sample(r), *min, *max))
                    .collect()
            }
            Self::LogNormal {
                median,
                sigma,
                min,
                max,
            } => {
                let dist = LogNormal::new(median.ln(), *sigma)
                    .map_err(|e| UnjamError::invalid(format!("log-normal sizes: {e}")))?;
                (0..n)
                    .map(|_| truncated(&mut rng, &|r| dist.sample(r), *min, *max))
                    .collect()
            }
            Self::Mixture {
                diameters,
                fractions,
            } => {
                // Exact counts: floor of n f_k, the rest to the largest remainders.
                let want: Vec<f64> = fractions.iter().map(|f| f * n as f64).collect();
                let mut counts: Vec<usize> = want.iter().map(|w| w.floor() as usize).collect();
                let mut order: Vec<usize> = (0..want.len()).collect();
                order.sort_by(|&a, &b| {
                    (want[b] - want[b].floor())
                        .total_cmp(&(want[a] - want[a].floor()))
                        .then(a.cmp(&b))
                });
                let short = n - counts.iter().sum::<usize>();
                for &k in order.iter().take(short) {
                    counts[k] += 1;
                }
                let mut out: Vec<f64> = diameters
                    .iter()
                    .zip(&counts)
                    .flat_map(|(d, c)| std::iter::repeat_n(*d, *c))
                    .collect();
                // Fisher–Yates with the size stream.
                for i in (1..out.len()).rev() {
                    let j = rng.random_range(0..=i);
                    out.swap(i, j);
                }
                Ok(out)
            }
        }
    }
}

/// The number mean of `diameters`, m (the reduced units' d of a polydisperse run).
pub fn mean(diameters: &[f64]) -> f64 {
    diameters.iter().sum::<f64>() / diameters.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_sizes_fill_their_interval_evenly() {
        let d = SizeDistribution::Uniform {
            min: 0.8e-3,
            max: 1.2e-3,
        }
        .draw(20_000, 1)
        .unwrap();
        assert!(d.iter().all(|x| (0.8e-3..=1.2e-3).contains(x)));
        // Mean 1e-3 m, sd (b − a)/√12 = 1.155e-4 m; the sample mean's error is sd/√n ≈
        // 8e-7 m, so 4e-6 m is 5 standard errors.
        assert!((mean(&d) - 1e-3).abs() < 4e-6, "{}", mean(&d));
        let below = d.iter().filter(|x| **x < 0.9e-3).count() as f64 / 2e4;
        assert!((below - 0.25).abs() < 0.015, "{below}");
    }

    #[test]
    fn truncated_normal_and_log_normal_stay_within_their_cut_offs() {
        let n = SizeDistribution::Normal {
            mean: 1e-3,
            sd: 1e-4,
            min: 0.9e-3,
            max: 1.3e-3,
        }
        .draw(10_000, 2)
        .unwrap();
        assert!(n.iter().all(|x| (0.9e-3..=1.3e-3).contains(x)));
        // Cut at −1 sd: the mean of the truncated normal is μ + σ φ(−1)/(1 − Φ(−1)) (upper
        // cut at +3 sd neglected) = 1e-3 + 1e-4 · 0.2420/0.8413 = 1.0288e-3 m; the sample's
        // standard error is ≈ 0.8e-6 m.
        assert!((mean(&n) - 1.0288e-3).abs() < 5e-6, "{}", mean(&n));
        let l = SizeDistribution::LogNormal {
            median: 1e-3,
            sigma: 0.1,
            min: 0.8e-3,
            max: 1.25e-3,
        }
        .draw(10_000, 3)
        .unwrap();
        assert!(l.iter().all(|x| (0.8e-3..=1.25e-3).contains(x)));
        let mut s = l.clone();
        s.sort_by(f64::total_cmp);
        // The median survives a symmetric cut in ln d (ln 0.8 ≈ −ln 1.25).
        assert!((s[5000] / 1e-3 - 1.0).abs() < 0.01, "{}", s[5000]);
    }

    #[test]
    fn a_mixture_has_exact_counts_and_converts_volume_fractions() {
        let m = SizeDistribution::Mixture {
            diameters: vec![1e-3, 2e-3],
            fractions: vec![0.7, 0.3],
        };
        let d = m.draw(101, 4).unwrap();
        let small = d.iter().filter(|x| **x == 1e-3).count();
        assert_eq!(small, 71, "70.7 rounds up by the larger remainder");
        assert_ne!(
            d[..71].iter().filter(|x| **x == 1e-3).count(),
            71,
            "shuffled"
        );
        // Equal volumes of d and 2d: 8 times as many small spheres.
        let SizeDistribution::Mixture { fractions, .. } =
            SizeDistribution::mixture_by_volume(vec![1e-3, 2e-3], &[0.5, 0.5])
        else {
            unreachable!()
        };
        assert!((fractions[0] - 8.0 / 9.0).abs() < 1e-12);
    }

    #[test]
    fn bad_distributions_are_refused_naming_the_value() {
        let e = SizeDistribution::Uniform {
            min: 1e-3,
            max: 4e-3,
        }
        .validate()
        .unwrap_err();
        assert!(e.message.contains("ratio of 4.000"), "{}", e.message);
        let e = SizeDistribution::Mixture {
            diameters: vec![1e-3, 2e-3],
            fractions: vec![0.5, 0.6],
        }
        .validate()
        .unwrap_err();
        assert!(e.message.contains("sum to 1.1"), "{}", e.message);
        let e = SizeDistribution::Uniform {
            min: 1.2e-3,
            max: 1e-3,
        }
        .validate()
        .unwrap_err();
        assert!(e.message.contains("must not exceed"), "{}", e.message);
    }

    #[test]
    fn sizes_are_reproducible_and_a_seed_changes_them() {
        let u = SizeDistribution::Uniform {
            min: 0.9e-3,
            max: 1.1e-3,
        };
        assert_eq!(u.draw(50, 7).unwrap(), u.draw(50, 7).unwrap());
        assert_ne!(u.draw(50, 7).unwrap(), u.draw(50, 8).unwrap());
    }
}
