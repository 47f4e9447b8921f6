//! The Gini coefficient of a sample (protocol §4), used for G^ζ over contacts and G^F over force
//! chains. Reads nothing but its argument.

/// G = (1/n) (n + 1 − 2 Σ_i (n + 1 − i) x_i / Σ_i x_i) for x_1 ≤ … ≤ x_n (i from 1): 0 when
/// all values are equal, (n − 1)/n when one value holds everything. Sorts a copy; NaN for an
/// empty sample or one that sums to zero. Values must be ≥ 0.
pub fn gini(values: &[f64]) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    let mut x = values.to_vec();
    x.sort_by(f64::total_cmp);
    let total: f64 = x.iter().sum();
    if total <= 0.0 {
        return f64::NAN;
    }
    let weighted: f64 = x.iter().enumerate().map(|(k, v)| (n - k) as f64 * v).sum();
    (n as f64 + 1.0 - 2.0 * weighted / total) / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn hand_checkable_samples() {
        assert_eq!(gini(&[3.0; 10]), 0.0);
        // One non-zero of n: (n − 1)/n.
        let mut one = vec![0.0; 8];
        one[3] = 5.0;
        assert!((gini(&one) - 7.0 / 8.0).abs() < 1e-15);
        // {1, 2, 3, 4}: (1/4)(5 − 2·20/10) = 0.25, in any order.
        assert!((gini(&[4.0, 1.0, 3.0, 2.0]) - 0.25).abs() < 1e-15);
        assert!(gini(&[]).is_nan() && gini(&[0.0, 0.0]).is_nan());
    }

    #[test]
    fn continuous_distributions() {
        // Uniform on [0, 1]: G = 1/3; exponential: G = 1/2. With n = 200 000 the sampling
        // error of G is ~1/√n ≈ 2e-3 (σ of the estimator is below that); allow 5e-3.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let u: Vec<f64> = (0..200_000).map(|_| rng.random::<f64>()).collect();
        assert!((gini(&u) - 1.0 / 3.0).abs() < 5e-3, "{}", gini(&u));
        let e: Vec<f64> = u.iter().map(|x| -(1.0 - x).ln()).collect();
        assert!((gini(&e) - 0.5).abs() < 5e-3, "{}", gini(&e));
    }
}
