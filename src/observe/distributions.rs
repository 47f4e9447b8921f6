//! Distributions at one instant (protocol §4): the normal-force PDF in units of the mean normal
//! force, the PDF of the plasticity index ζ and the force-chain length distribution, as
//! fixed-bin histograms. Reads the contact list's forces and the chains found by
//! [`crate::observe::force_chains`]; the recorder writes them to the run's
//! `distributions.csv`, from which `unjam report` draws PDFs and fits the tail exponent c(t).

use serde::{Deserialize, Serialize};

use crate::observe::force_chains::Chain;

/// Bin width of the normal-force histogram, in units of f̄_n.
pub const NORMAL_FORCE_BIN: f64 = 0.05;
/// Bins of the normal-force histogram: [0, 10 f̄_n).
pub const NORMAL_FORCE_BINS: usize = 200;
/// Bin width of the ζ histogram.
pub const ZETA_BIN: f64 = 0.02;
/// Bins of the ζ histogram: [0, 1]; ζ = 1 exactly (a sliding contact) falls in the last.
pub const ZETA_BINS: usize = 50;
/// Chain lengths 0 … `CHAIN_BINS − 1` particles have their own bin (a chain has ≥ 3).
pub const CHAIN_BINS: usize = 64;

/// A histogram with equal bins from 0.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Histogram {
    /// Values counted (in bins or above them).
    pub n: u64,
    /// The mean of the values in the quantity's own unit (f̄_n in N for the normal force,
    /// ⟨ζ⟩, the mean chain length).
    pub mean: f64,
    /// Bin width, in the histogram's unit (f̄_n, 1, particles).
    pub width: f64,
    /// Counts per bin; bin k covers [k w, (k + 1) w).
    pub counts: Vec<u64>,
    /// Values at or above the last bin's upper edge (for ζ: violations ζ > 1).
    pub overflow: u64,
}

impl Histogram {
    /// Counts `values` (already in the histogram's unit) into `bins` bins of `width`;
    /// `mean` is stored as given. With `closed`, a value equal to the upper edge goes into
    /// the last bin (ζ = 1 of a sliding contact), with a tolerance of 1e-9.
    pub fn of(
        values: impl Iterator<Item = f64>,
        width: f64,
        bins: usize,
        mean: f64,
        closed: bool,
    ) -> Self {
        let mut h = Histogram {
            n: 0,
            mean,
            width,
            counts: vec![0; bins],
            overflow: 0,
        };
        let top = width * bins as f64;
        for x in values {
            h.n += 1;
            if x < top {
                h.counts[((x / width).max(0.0) as usize).min(bins - 1)] += 1;
            } else if closed && x <= top * (1.0 + 1e-9) {
                h.counts[bins - 1] += 1;
            } else {
                h.overflow += 1;
            }
        }
        h
    }

    /// The probability density at each bin centre, normalised to unit area over all values
    /// (∫ P dx = 1 including the overflow), with the bin centres and counts:
    /// (x_k, P_k, count_k).
    pub fn density(&self) -> Vec<(f64, f64, u64)> {
        let total = self.n.max(1) as f64 * self.width;
        self.counts
            .iter()
            .enumerate()
            .map(|(k, &c)| ((k as f64 + 0.5) * self.width, c as f64 / total, c))
            .collect()
    }
}

/// The three distributions of one instant.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Distributions {
    /// Time, s.
    pub time: f64,
    /// f_n / f̄_n over touching pairs with f_n > 0; `mean` = f̄_n, N.
    pub normal_force: Histogram,
    /// ζ = |f_t| / (μ_p f_n) over the same contacts (empty for μ_p = 0).
    pub zeta: Histogram,
    /// Chain lengths, particles.
    pub chain_length: Histogram,
}

/// The distributions of `normal` (f_n of touching pairs with f_n > 0, N), `zeta` (per
/// contact) and `chains`.
pub fn distributions(normal: &[f64], zeta: &[f64], chains: &[Chain]) -> Distributions {
    let mean = if normal.is_empty() {
        f64::NAN
    } else {
        normal.iter().sum::<f64>() / normal.len() as f64
    };
    let zeta_mean = if zeta.is_empty() {
        f64::NAN
    } else {
        zeta.iter().sum::<f64>() / zeta.len() as f64
    };
    let lengths = || chains.iter().map(|c| c.particles.len() as f64);
    let chain_mean = if chains.is_empty() {
        f64::NAN
    } else {
        lengths().sum::<f64>() / chains.len() as f64
    };
    Distributions {
        time: 0.0,
        normal_force: Histogram::of(
            normal.iter().map(|f| f / mean),
            NORMAL_FORCE_BIN,
            NORMAL_FORCE_BINS,
            mean,
            false,
        ),
        zeta: Histogram::of(zeta.iter().copied(), ZETA_BIN, ZETA_BINS, zeta_mean, true),
        chain_length: Histogram::of(lengths(), 1.0, CHAIN_BINS, chain_mean, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_forces_in_units_of_the_mean() {
        // f = {1, 1, 2, 4}: f̄ = 2, f/f̄ = {0.5, 0.5, 1, 2} → bins 10, 20, 40 of width 0.05.
        let d = distributions(&[1.0, 1.0, 2.0, 4.0], &[], &[]);
        let h = &d.normal_force;
        assert_eq!((h.n, h.mean, h.overflow), (4, 2.0, 0));
        assert_eq!((h.counts[10], h.counts[20], h.counts[40]), (2, 1, 1));
        assert_eq!(h.counts.iter().sum::<u64>(), 4);
        // Unit area: Σ P_k w = 1 when nothing overflows.
        let area: f64 = h.density().iter().map(|(_, p, _)| p * h.width).sum();
        assert!((area - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sliding_contacts_stay_in_range_and_violations_overflow() {
        let d = distributions(&[1.0; 4], &[0.0, 0.5, 1.0, 1.5], &[]);
        let h = &d.zeta;
        assert_eq!(
            (h.counts[0], h.counts[25], h.counts[49], h.overflow),
            (1, 1, 1, 1)
        );
        assert_eq!(h.mean, 0.75);
    }

    #[test]
    fn chain_lengths_by_particles() {
        let chain = |n: u32| Chain {
            particles: (0..n).collect(),
            intensity: 1.0,
        };
        let d = distributions(&[], &[], &[chain(3), chain(3), chain(5), chain(100)]);
        let h = &d.chain_length;
        assert_eq!((h.counts[3], h.counts[5], h.overflow, h.n), (2, 1, 1, 4));
        assert_eq!(h.mean, 111.0 / 4.0);
        assert!(d.normal_force.mean.is_nan() && d.normal_force.n == 0);
    }
}
