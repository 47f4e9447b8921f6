//! The numbers of the paper's analysis (protocol §4–5) for one run and for a group of runs at
//! one μ_p: the φ(t) fit, the plateau values after t_c, the tail exponent c(t), the z_cm
//! slopes against the paper's prediction, N_K, the chain-length scale. Reads [`RunData`];
//! writes plain numbers, by name, so that seeds average the same way for every quantity.

use std::collections::BTreeMap;

use crate::observe::columns::name;
use crate::report::fit::{
    ExponentialLog, Model, PhiFit, PhiRelaxationFit, PhiWithRelaxation, fit, fit_phi,
    fit_phi_relaxation, fit_tail, line,
};
use crate::report::load::RunData;

/// Bins with fewer values than this are left out of the PDF tail fits (the Poisson error of
/// ln P is 1/√count: 30 % at 10).
pub const TAIL_MIN_COUNT: u64 = 10;

/// The paper's straight-line estimate of α uses t* < 60 (caption of its Fig. 3).
pub const ALPHA_LINE_UNTIL: f64 = 60.0;

/// One run's numbers.
#[derive(Debug, Clone)]
pub struct RunAnalysis {
    /// Run name.
    pub name: String,
    /// μ_p.
    pub mu: f64,
    /// Seed.
    pub seed: u64,
    /// Scalar results by key (see [`QUANTITIES`]); NaN where not measurable.
    pub values: BTreeMap<&'static str, f64>,
    /// The φ(t) fit (centre count).
    pub phi_fit: Option<PhiFit>,
    /// The same data fitted with a relaxation after the kink (centre count).
    pub phi_relaxation: Option<PhiRelaxationFit>,
    /// c(t): (t*, c) per normal-force histogram during extraction.
    pub tail: Vec<(f64, f64)>,
}

/// A scalar of the report: key, label, unit.
pub struct Quantity {
    /// Key in [`RunAnalysis::values`].
    pub key: &'static str,
    /// What it is.
    pub label: &'static str,
}

/// The per-run scalars, in report order.
pub const QUANTITIES: &[Quantity] = &[
    Quantity {
        key: "n0",
        label: "N0: particles at the start of extraction",
    },
    Quantity {
        key: "h0",
        label: "H0 (d)",
    },
    Quantity {
        key: "prep_time",
        label: "preparation time before extraction (s)",
    },
    Quantity {
        key: "phi0_centres",
        label: "φ0 measured at t* = 0 (centre count)",
    },
    Quantity {
        key: "phi0_volume",
        label: "φ0 measured at t* = 0 (exact volume)",
    },
    Quantity {
        key: "z0",
        label: "Z0 at t* = 0",
    },
    Quantity {
        key: "phi0",
        label: "φ0 of the φ(t) fit",
    },
    Quantity {
        key: "alpha",
        label: "α of the φ(t) fit (per t*)",
    },
    Quantity {
        key: "alpha_line",
        label: "α of a straight line for t* < 60",
    },
    Quantity {
        key: "alpha_predicted",
        label: "α predicted N_e/(N_below Δt_e)",
    },
    Quantity {
        key: "t_c",
        label: "t_c of the φ(t) fit",
    },
    Quantity {
        key: "phi_c",
        label: "φ_c of the φ(t) fit",
    },
    Quantity {
        key: "phi_fit_r2",
        label: "R² of the φ(t) fit",
    },
    Quantity {
        key: "phi_k",
        label: "φ_k: φ at the kink of the fit with a relaxation after it",
    },
    Quantity {
        key: "t_k",
        label: "t_k: the kink of the fit with a relaxation",
    },
    Quantity {
        key: "phi_delta",
        label: "Δ: the change of φ from the kink to the end of the run (0 for the paper's plateau)",
    },
    Quantity {
        key: "phi_tau",
        label: "τ: the time scale of that change (t*; none where it exceeds the run: a drift)",
    },
    Quantity {
        key: "phi_late",
        label: "φ_k + Δ: φ of the fit with a relaxation at the end of the run",
    },
    Quantity {
        key: "phi_end",
        label: "φ over the last 20 t*",
    },
    Quantity {
        key: "phi_c_volume",
        label: "φ_c of the fit to φ by exact volume",
    },
    Quantity {
        key: "z_c",
        label: "Z_c (plateau after t_c)",
    },
    Quantity {
        key: "z_c_walls",
        label: "Z_c with wall contacts",
    },
    Quantity {
        key: "z_c_no_rattlers",
        label: "Z_c without rattlers",
    },
    Quantity {
        key: "zeta_c",
        label: "ζ_c (plateau of ⟨ζ⟩)",
    },
    Quantity {
        key: "zeta_c_strong",
        label: "ζ_c over the strong network, f_n > f̄_n (plateau)",
    },
    Quantity {
        key: "zeta_gini_0",
        label: "G^ζ at t* = 0",
    },
    Quantity {
        key: "zeta_gini_c",
        label: "G^ζ_c (plateau)",
    },
    Quantity {
        key: "zeta_violations",
        label: "contacts with ζ > 1 (largest count in a row)",
    },
    Quantity {
        key: "chain_gini_0",
        label: "G^F at t* = 0",
    },
    Quantity {
        key: "chain_gini_c",
        label: "G^F_c (plateau)",
    },
    Quantity {
        key: "chains_0",
        label: "force chains at t* = 0",
    },
    Quantity {
        key: "chains_c",
        label: "force chains (plateau)",
    },
    Quantity {
        key: "chain_intensity_0",
        label: "⟨F⟩* at t* = 0 (ρ d³ g)",
    },
    Quantity {
        key: "chain_intensity_c",
        label: "⟨F⟩* (plateau)",
    },
    Quantity {
        key: "chain_length_scale",
        label: "λ of P(L) ∝ exp(−L/λ) after t_c (particles)",
    },
    Quantity {
        key: "c_0",
        label: "c at t* = 0",
    },
    Quantity {
        key: "c_c",
        label: "c (plateau after t_c)",
    },
    Quantity {
        key: "c_c_spread",
        label: "c: standard deviation after t_c",
    },
    Quantity {
        key: "nk_0",
        label: "N_K peak per interval, first 20 t*",
    },
    Quantity {
        key: "nk_c",
        label: "N_K peak per interval (plateau)",
    },
    Quantity {
        key: "nk_rotation_0",
        label: "N_K with rotation, peak per interval, first 20 t*",
    },
    Quantity {
        key: "nk_rotation_c",
        label: "N_K with rotation, peak per interval (plateau)",
    },
    Quantity {
        key: "stability_failing_0",
        label: "spheres failing the whole-sphere stability check, fraction at t* = 0",
    },
    Quantity {
        key: "stability_failing_c",
        label: "spheres failing the whole-sphere stability check, fraction after t_c",
    },
    Quantity {
        key: "stability_bulk_max",
        label: "bulk spheres failing the whole-sphere stability check, most at once",
    },
    Quantity {
        key: "zcm_0",
        label: "z_cm at t* = 0 (d)",
    },
    Quantity {
        key: "zcm_rise",
        label: "z_cm slope before its maximum (d per t*)",
    },
    Quantity {
        key: "t_zcm_max",
        label: "t* of the z_cm maximum",
    },
    Quantity {
        key: "zcm_late_slope",
        label: "late z_cm slope (d per t*)",
    },
    Quantity {
        key: "zcm_predicted_slope",
        label: "predicted late slope −z_cm⁰ N_e/(N0 Δt_e)",
    },
];

fn mean_std(v: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// Mean and sample standard deviation of the finite values (0 for one value).
pub fn summary(v: &[f64]) -> (f64, f64) {
    mean_std(v)
}

/// Analyses one run.
pub fn analyse(run: &RunData) -> RunAnalysis {
    let mut v: BTreeMap<&'static str, f64> = BTreeMap::new();
    let (t_phi, phi) = run.during(name::PHI_CENTRES);
    let phi_fit = fit_phi(&t_phi, &phi);
    let end = run.duration();
    // The plateau window: after t_c, or the last third where φ(t) could not be fitted.
    let t_c = phi_fit.map_or(f64::NAN, |f| f.t_c);
    let from = if t_c.is_finite() && t_c < end {
        t_c
    } else {
        2.0 * end / 3.0
    };
    let plateau = |name: &str| {
        let (t, y) = run.during(name);
        let after: Vec<f64> = t
            .iter()
            .zip(&y)
            .filter(|(t, _)| **t >= from)
            .map(|(_, y)| *y)
            .collect();
        mean_std(&after)
    };
    v.insert("n0", run.at_start(name::PARTICLES));
    v.insert("h0", run.h0);
    v.insert("prep_time", run.t0 * run.tau);
    v.insert("phi0_centres", run.at_start(name::PHI_CENTRES));
    v.insert("phi0_volume", run.at_start(name::PHI_VOLUME));
    v.insert("z0", run.at_start(name::COORDINATION));
    if let Some(f) = phi_fit {
        v.insert("phi0", f.phi0);
        v.insert("alpha", f.alpha);
        v.insert("t_c", f.t_c);
        v.insert("phi_c", f.phi_c);
        v.insert("phi_fit_r2", f.r_squared);
    }
    let early: (Vec<f64>, Vec<f64>) = t_phi
        .iter()
        .zip(&phi)
        .filter(|(t, _)| **t < ALPHA_LINE_UNTIL)
        .map(|(t, p)| (*t, *p))
        .unzip();
    if let Some((a, b)) = line(&early.0, &early.1) {
        v.insert("alpha_line", -b / a);
    }
    if let Some(below) = first_candidates(run) {
        v.insert("alpha_predicted", run.n_e as f64 / (below * run.dt_e));
    }
    let phi_relaxation = phi_fit.and_then(|f| fit_phi_relaxation(&t_phi, &phi, &f));
    if let Some(f) = phi_relaxation {
        // Where τ exceeds the time left after the kink the data show a drift, not its end:
        // Δ and τ then trade off (only Δ/τ is fixed), so the change is read within the run.
        let late = PhiWithRelaxation.value(end, &f.params());
        v.insert("phi_k", f.phi_k);
        v.insert("t_k", f.t_k);
        v.insert("phi_delta", late - f.phi_k);
        v.insert(
            "phi_tau",
            if f.tau < end - f.t_k { f.tau } else { f64::NAN },
        );
        v.insert("phi_late", late);
    }
    let last: Vec<f64> = t_phi
        .iter()
        .zip(&phi)
        .filter(|(t, _)| **t >= end - 20.0)
        .map(|(_, p)| *p)
        .collect();
    v.insert("phi_end", mean_std(&last).0);
    let (tv, pv) = run.during("phi_volume");
    if let Some(f) = fit_phi(&tv, &pv) {
        v.insert("phi_c_volume", f.phi_c);
    }
    for (key, col) in [
        ("z_c", name::COORDINATION),
        ("z_c_walls", name::COORDINATION_WALLS),
        ("z_c_no_rattlers", name::COORDINATION_NO_RATTLERS),
        ("zeta_c", name::ZETA_MEAN),
        ("zeta_c_strong", name::ZETA_MEAN_STRONG),
        ("zeta_gini_c", name::ZETA_GINI),
        ("chain_gini_c", name::CHAIN_GINI),
        ("chains_c", name::CHAINS),
        ("chain_intensity_c", name::CHAIN_MEAN_INTENSITY_STAR),
        ("nk_c", name::N_K_PEAK),
        ("nk_rotation_c", name::N_K_ROTATION_PEAK),
    ] {
        v.insert(key, plateau(col).0);
    }
    for (key, col) in [
        ("zeta_gini_0", name::ZETA_GINI),
        ("chain_gini_0", name::CHAIN_GINI),
        ("chains_0", name::CHAINS),
        ("chain_intensity_0", name::CHAIN_MEAN_INTENSITY_STAR),
        ("zcm_0", name::Z_CM_D),
    ] {
        v.insert(key, run.at_start(col));
    }
    let (_, viol) = run.during("zeta_violations");
    v.insert("zeta_violations", viol.iter().copied().fold(0.0, f64::max));
    for (key, col) in [
        ("nk_0", name::N_K_PEAK),
        ("nk_rotation_0", name::N_K_ROTATION_PEAK),
    ] {
        let (tk, nk) = run.during(col);
        let first: Vec<f64> = tk
            .iter()
            .zip(&nk)
            .filter(|(t, _)| **t < 20.0)
            .map(|(_, n)| *n)
            .collect();
        v.insert(key, mean_std(&first).0);
    }

    // The whole-sphere stability check, on the rows that measured it: the failing fraction at
    // the start and after t_c, and the most bulk spheres failing at once during extraction.
    v.insert(
        "stability_failing_0",
        run.at_start(name::STABILITY_FAILING_FRACTION),
    );
    v.insert(
        "stability_failing_c",
        plateau(name::STABILITY_FAILING_FRACTION).0,
    );
    let (_, bulk) = run.during(name::STABILITY_FAILING_BULK);
    v.insert(
        "stability_bulk_max",
        bulk.iter().copied().fold(f64::NAN, f64::max),
    );

    // z_cm: the rise to its maximum, then the late fall after max(t_max, t_c).
    let (tz, z) = run.during(name::Z_CM_D);
    if let Some(kmax) = (0..z.len()).max_by(|&a, &b| z[a].total_cmp(&z[b])) {
        let t_max = tz[kmax];
        v.insert("t_zcm_max", t_max);
        if let Some((_, b)) = line(&tz[..=kmax], &z[..=kmax]) {
            v.insert("zcm_rise", b);
        }
        let late_from = t_max.max(if t_c.is_finite() { t_c } else { 0.0 });
        let late: (Vec<f64>, Vec<f64>) = tz
            .iter()
            .zip(&z)
            .filter(|(t, _)| **t >= late_from)
            .map(|(t, z)| (*t, *z))
            .unzip();
        if late.0.len() > 10
            && let Some((_, b)) = line(&late.0, &late.1)
        {
            v.insert("zcm_late_slope", b);
        }
    }
    let n0 = run.at_start(name::PARTICLES);
    v.insert(
        "zcm_predicted_slope",
        -run.at_start(name::Z_CM_D) * run.n_e as f64 / (n0 * run.dt_e),
    );

    // c(t) from every normal-force histogram.
    let tail: Vec<(f64, f64)> = run
        .histograms("normal_force")
        .filter_map(|h| {
            let d = h.hist.density();
            let x: Vec<f64> = d.iter().map(|p| p.0).collect();
            let p: Vec<f64> = d.iter().map(|p| p.1).collect();
            let c: Vec<u64> = d.iter().map(|p| p.2).collect();
            fit_tail(&x, &p, &c, TAIL_MIN_COUNT).map(|(_, c, _)| (h.t, c))
        })
        .collect();
    if let Some(&(_, c0)) = tail.first() {
        v.insert("c_0", c0);
    }
    let after: Vec<f64> = tail.iter().filter(|p| p.0 >= from).map(|p| p.1).collect();
    let (cm, cs) = mean_std(&after);
    v.insert("c_c", cm);
    v.insert("c_c_spread", cs);

    // Chain lengths after t_c, summed: λ of an exponential fit to ln P(L).
    let counts = run.summed_counts("chain_length", from);
    v.insert("chain_length_scale", chain_length_scale(&counts));
    RunAnalysis {
        name: run.name.clone(),
        mu: run.mu,
        seed: run.seed,
        values: v,
        phi_fit,
        phi_relaxation,
        tail,
    }
}

/// λ of P(L) ∝ exp(−L/λ) fitted to ln counts (weights √count, bins with ≥ 5), or NaN.
pub fn chain_length_scale(counts: &[u64]) -> f64 {
    let (mut l, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new());
    for (k, &c) in counts.iter().enumerate() {
        if c >= 5 {
            l.push(k as f64);
            y.push((c as f64).ln());
            w.push((c as f64).sqrt());
        }
    }
    let Some((a, b)) = line(&l, &y) else {
        return f64::NAN;
    };
    let guess = if b < 0.0 { -1.0 / b } else { 2.0 };
    fit(&ExponentialLog, &l, &y, Some(&w), &[a, guess]).map_or(f64::NAN, |f| f.params[1])
}

/// Candidates (centres below the extraction height) at the first extraction event, from
/// `removals.csv`.
fn first_candidates(run: &RunData) -> Option<f64> {
    let t = crate::report::load::Table::read(&run.dir.join("removals.csv")).ok()?;
    t.col("candidates")?.first().copied()
}

/// The runs of one μ_p.
#[derive(Debug, Clone)]
pub struct Group {
    /// μ_p.
    pub mu: f64,
    /// Indices into the run list.
    pub runs: Vec<usize>,
    /// Mean and spread (sample standard deviation over seeds; 0 for one seed) by key.
    pub values: BTreeMap<&'static str, (f64, f64)>,
    /// How many of the runs have a finite value, by key (fewer than `runs` where older runs
    /// lack a column).
    pub counts: BTreeMap<&'static str, usize>,
}

impl Group {
    /// The number of runs behind `values[key]` (0 for a key not analysed).
    pub fn count(&self, key: &str) -> usize {
        self.counts.get(key).copied().unwrap_or(0)
    }
}

/// Groups analyses by μ_p (to 1e-9), in increasing μ_p.
pub fn group(runs: &[RunAnalysis]) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        match groups.iter_mut().find(|g| (g.mu - r.mu).abs() < 1e-9) {
            Some(g) => g.runs.push(k),
            None => groups.push(Group {
                mu: r.mu,
                runs: vec![k],
                values: BTreeMap::new(),
                counts: BTreeMap::new(),
            }),
        }
    }
    groups.sort_by(|a, b| a.mu.total_cmp(&b.mu));
    for g in &mut groups {
        for q in QUANTITIES {
            let vals: Vec<f64> = g
                .runs
                .iter()
                .map(|&k| runs[k].values.get(q.key).copied().unwrap_or(f64::NAN))
                .collect();
            g.values.insert(q.key, mean_std(&vals));
            g.counts
                .insert(q.key, vals.iter().filter(|v| v.is_finite()).count());
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(mu: f64, seed: u64, values: &[(&'static str, f64)]) -> RunAnalysis {
        RunAnalysis {
            name: format!("mu{mu}-seed{seed}"),
            mu,
            seed,
            values: values.iter().copied().collect(),
            phi_fit: None,
            phi_relaxation: None,
            tail: Vec::new(),
        }
    }

    #[test]
    fn a_group_counts_only_the_runs_that_measured_a_quantity() {
        // Three seeds at μ_p = 0.5; the first predates the stability columns (NaN there).
        let runs = [
            run(0.5, 1, &[("t_c", 140.0), ("stability_failing_0", f64::NAN)]),
            run(0.5, 2, &[("t_c", 142.0), ("stability_failing_0", 0.05)]),
            run(0.5, 3, &[("t_c", 144.0), ("stability_failing_0", 0.07)]),
            run(0.9, 1, &[("t_c", 150.0)]),
        ];
        let groups = group(&runs);
        assert_eq!(groups.len(), 2);
        let g = &groups[0];
        assert_eq!(
            (g.runs.len(), g.count("t_c"), g.count("stability_failing_0")),
            (3, 3, 2)
        );
        let (m, s) = g.values["stability_failing_0"];
        assert!((m - 0.06).abs() < 1e-12 && (s - 2e-4f64.sqrt()).abs() < 1e-12);
        // A run without the key at all counts as not measured.
        assert_eq!(groups[1].count("stability_failing_0"), 0);
        assert_eq!(groups[1].count("t_c"), 1);
    }
}
