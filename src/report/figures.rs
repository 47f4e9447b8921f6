//! The paper's figure panels built from run data (Figs. 2–7 and the chain-length
//! distribution), one function per panel, each returning a [`Figure`] for [`plot::save`].
//! Time series of several seeds at one μ_p are averaged in bins of t*; per-μ_p values show
//! the mean with ± one standard deviation over seeds. Reads the runs, their analyses and the
//! cross-μ_p fits; writes nothing itself.
//!
//! [`plot::save`]: crate::report::plot::save

use crate::observe::columns::name;
use crate::report::analysis::{Group, RunAnalysis};
use crate::report::fit::{Model, PhiOfTime, Rational, Reciprocal};
use crate::report::load::RunData;
use crate::report::paper;
use crate::report::plot::{BLACK_RGB, Curve, Figure, Mark, friction_colour};

const GREY: (u8, u8, u8) = (120, 120, 120);

/// Everything the panels read.
pub struct Inputs<'a> {
    /// The runs.
    pub runs: &'a [RunData],
    /// Their analyses (same order).
    pub analyses: &'a [RunAnalysis],
    /// The runs grouped by μ_p.
    pub groups: &'a [Group],
    /// Fitted (p1, p2, q1) of φ_c(μ_p), if fitted.
    pub phi_c_fit: Option<&'a [f64]>,
    /// Fitted (p0, q0) of ζ_c(μ_p), if fitted.
    pub zeta_c_fit: Option<&'a [f64]>,
}

/// Mean of (t, y) points in bins of `width` in t (bin centres).
pub fn binned(points: impl Iterator<Item = (f64, f64)>, width: f64) -> Vec<(f64, f64)> {
    let mut bins: std::collections::BTreeMap<i64, (f64, f64, usize)> = Default::default();
    for (t, y) in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        let e = bins
            .entry((t / width).round() as i64)
            .or_insert((0.0, 0.0, 0));
        e.0 += t;
        e.1 += y;
        e.2 += 1;
    }
    bins.values()
        .map(|&(t, y, n)| (t / n as f64, y / n as f64))
        .collect()
}

fn mu_label(mu: f64) -> String {
    format!("μp = {mu:.2}")
}

impl Inputs<'_> {
    /// Per μ_p: column `col` during extraction, seeds averaged in bins of `width` t*.
    fn series(&self, col: &str, width: f64) -> Vec<(f64, Vec<(f64, f64)>)> {
        self.groups
            .iter()
            .map(|g| {
                let pts = g.runs.iter().flat_map(|&k| {
                    let (t, y) = self.runs[k].during(col);
                    t.into_iter().zip(y)
                });
                (g.mu, binned(pts, width))
            })
            .collect()
    }

    fn time_panel(&self, title: &str, col: &str, y_label: &str, width: f64) -> Figure {
        Figure {
            title: title.into(),
            x_label: "t* (since the start of extraction)".into(),
            y_label: y_label.into(),
            curves: self
                .series(col, width)
                .into_iter()
                .map(|(mu, pts)| Curve {
                    label: Some(mu_label(mu)),
                    colour: friction_colour(mu),
                    points: pts,
                    mark: Mark::Line,
                })
                .collect(),
            ..Default::default()
        }
    }

    /// One point per μ_p with ± spread, for value `key`.
    fn per_mu(&self, key: &str) -> Vec<Curve> {
        self.groups
            .iter()
            .map(|g| {
                let (m, s) = g.values.get(key).copied().unwrap_or((f64::NAN, f64::NAN));
                Curve {
                    label: None,
                    colour: friction_colour(g.mu),
                    points: vec![(g.mu, m)],
                    mark: Mark::Errors(vec![s]),
                }
            })
            .collect()
    }

    fn mu_panel(&self, title: &str, key: &str, y_label: &str) -> Figure {
        Figure {
            title: title.into(),
            x_label: "μp".into(),
            y_label: y_label.into(),
            curves: self.per_mu(key),
            x_range: Some(mu_range(self.groups)),
            ..Default::default()
        }
    }
}

fn mu_range(groups: &[Group]) -> (f64, f64) {
    let lo = groups.iter().map(|g| g.mu).fold(0.2, f64::min);
    let hi = groups.iter().map(|g| g.mu).fold(0.9, f64::max);
    (lo - 0.05, hi + 0.05)
}

fn curve_of(f: impl Fn(f64) -> f64, (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    (0..=100)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / 100.0;
            (x, f(x))
        })
        .collect()
}

/// The times of the normal-force PDFs of Fig. 4a: t* = 0, 100, 300 when the run is that
/// long (the paper's choice), else 0, half and the end.
pub fn pdf_times(duration: f64) -> [f64; 3] {
    if duration >= 300.0 {
        [0.0, 100.0, 300.0]
    } else {
        [0.0, duration / 2.0, duration]
    }
}

/// Fig. 2a: N_K(t) per μ_p (the peak per sampling interval, in 1 t* bins) with a smoothed
/// curve (10 t* bins).
pub fn nk(inp: &Inputs) -> Figure {
    let mut f = inp.time_panel(
        "Fig. 2a: particles with K > m g d / 5",
        name::N_K_PEAK,
        "N_K",
        1.0,
    );
    for c in &mut f.curves {
        c.label = None;
    }
    for (mu, pts) in inp.series(name::N_K_PEAK, 10.0) {
        f.curves.push(Curve {
            label: Some(mu_label(mu)),
            colour: friction_colour(mu),
            points: pts,
            mark: Mark::Thick,
        });
    }
    f
}

/// Fig. 2b: z_cm(t), with the paper's late-slope prediction from each μ_p's z_cm⁰.
pub fn zcm(inp: &Inputs) -> Figure {
    inp.time_panel("Fig. 2b: centre of mass", name::Z_CM_D, "z_cm / d", 1.0)
}

/// Fig. 3a: Z(t).
pub fn coordination(inp: &Inputs) -> Figure {
    inp.time_panel(
        "Fig. 3a: coordination number (particle contacts)",
        name::COORDINATION,
        "Z",
        1.0,
    )
}

/// Fig. 3b: Z_c(μ_p).
pub fn z_c(inp: &Inputs) -> Figure {
    inp.mu_panel("Fig. 3b: critical coordination number", "z_c", "Z_c")
}

/// Fig. 3c: φ(t) (centre count) with the fit per μ_p that says what φ does after t_c: the
/// decrease to φ_k at the kink t_k, then φ_k + Δ (1 − e^(−(t − t_k)/τ)) ([`PhiWithRelaxation`](crate::report::fit::PhiWithRelaxation);
/// Δ = 0 is the paper's plateau; a straight drift where τ exceeds the run); the paper's
/// flat model where that fit failed.
pub fn phi(inp: &Inputs) -> Figure {
    let mut f = inp.time_panel(
        "Fig. 3c: packing fraction in the control cuboid",
        name::PHI_CENTRES,
        "φ (centre count)",
        1.0,
    );
    for g in inp.groups {
        let p = |k| g.values.get(k).map_or(f64::NAN, |v| v.0);
        let (phi0, alpha, phi_c) = (p("phi0"), p("alpha"), p("phi_c"));
        if !(phi0.is_finite() && alpha.is_finite() && phi_c.is_finite()) {
            continue;
        }
        let (phi_k, t_k, delta, tau) = (p("phi_k"), p("t_k"), p("phi_delta"), p("phi_tau"));
        let relaxed = phi_k.is_finite() && t_k.is_finite() && delta.is_finite();
        let end = g
            .runs
            .iter()
            .map(|&k| inp.runs[k].duration())
            .fold(0.0, f64::max);
        // Each fit in its μ_p's colour; one legend entry says what the dashes are.
        let first = !f.curves.iter().any(|c| c.mark == Mark::Dashed);
        let points = if relaxed {
            // Δ is the change up to the end of the run; τ is absent where the change is a
            // drift (the shape is then a straight line from the kink).
            let shape = |t: f64| {
                let u = (t - t_k) / (end - t_k);
                if tau.is_finite() {
                    (1.0 - (-(t - t_k) / tau).exp()) / (1.0 - (-(end - t_k) / tau).exp())
                } else {
                    u
                }
            };
            curve_of(
                |t| {
                    if t < t_k {
                        (phi0 * (1.0 - alpha * t)).max(phi_k)
                    } else {
                        phi_k + delta * shape(t)
                    }
                },
                (0.0, end),
            )
        } else {
            curve_of(|t| PhiOfTime.value(t, &[phi0, alpha, phi_c]), (0.0, end))
        };
        f.curves.push(Curve {
            label: first
                .then(|| "fit: φ0 (1 − α t*), then φ_k + Δ (1 − exp(−(t* − t_k)/τ))".into()),
            colour: friction_colour(g.mu),
            points,
            mark: Mark::Dashed,
        });
    }
    f
}

/// Fig. 3d: φ_c(μ_p) with our rational fit and the paper's.
pub fn phi_c(inp: &Inputs) -> Figure {
    let mut f = inp.mu_panel("Fig. 3d: critical packing fraction", "phi_c", "φ_c");
    let r = mu_range(inp.groups);
    if let Some(p) = inp.phi_c_fit {
        f.curves.push(Curve {
            label: Some("fit (p1 μ + p2)/(μ + q1)".into()),
            colour: BLACK_RGB,
            points: curve_of(|m| Rational.value(m, p), r),
            mark: Mark::Line,
        });
    }
    f.curves.push(Curve {
        label: Some("paper's fit".into()),
        colour: GREY,
        points: curve_of(paper::phi_c, r),
        mark: Mark::Dashed,
    });
    f
}

/// Fig. 3d inset: Z_c against φ_c with Song et al.'s random-loose-packing line
/// Z = 2√3 φ/(1 − φ).
pub fn z_c_phi_c(inp: &Inputs) -> Figure {
    let mut curves: Vec<Curve> = inp
        .groups
        .iter()
        .map(|g| {
            let (z, s) = g.values["z_c"];
            Curve {
                label: None,
                colour: friction_colour(g.mu),
                points: vec![(g.values["phi_c"].0, z)],
                mark: Mark::Errors(vec![s]),
            }
        })
        .collect();
    let phis: Vec<f64> = inp
        .groups
        .iter()
        .map(|g| g.values["phi_c"].0)
        .filter(|v| v.is_finite())
        .collect();
    let lo = phis.iter().copied().fold(0.52, f64::min) - 0.01;
    let hi = phis.iter().copied().fold(0.60, f64::max) + 0.01;
    curves.push(Curve {
        label: Some("Song et al. 2008: φ = Z/(Z + 2√3)".into()),
        colour: GREY,
        points: curve_of(paper::song_z, (lo, hi)),
        mark: Mark::Dashed,
    });
    Figure {
        title: "Fig. 3d inset: Z_c against φ_c".into(),
        x_label: "φ_c".into(),
        y_label: "Z_c".into(),
        curves,
        x_range: Some((lo, hi)),
        ..Default::default()
    }
}

/// Fig. 4a: normal-force PDFs at three times (one μ_p: the one nearest 0.4, as in the paper)
/// with the fitted tails A exp(−(f/f̄)^c).
pub fn force_pdf(inp: &Inputs) -> Figure {
    let Some(g) = inp
        .groups
        .iter()
        .min_by(|a, b| (a.mu - 0.4).abs().total_cmp(&(b.mu - 0.4).abs()))
    else {
        return Figure::default();
    };
    let run = &inp.runs[g.runs[0]];
    let colours = [(30, 60, 200), (20, 150, 60), (200, 40, 30)];
    let mut curves = Vec::new();
    for (k, t) in pdf_times(run.duration()).into_iter().enumerate() {
        let Some(h) = run.histogram_at("normal_force", t) else {
            continue;
        };
        let d = h.hist.density();
        curves.push(Curve {
            label: Some(format!("t* = {:.0}", h.t)),
            colour: colours[k],
            points: d.iter().map(|p| (p.0, p.1)).collect(),
            mark: Mark::Points,
        });
        let x: Vec<f64> = d.iter().map(|p| p.0).collect();
        let p: Vec<f64> = d.iter().map(|p| p.1).collect();
        let c: Vec<u64> = d.iter().map(|p| p.2).collect();
        if let Some((a, c, _)) =
            crate::report::fit::fit_tail(&x, &p, &c, crate::report::analysis::TAIL_MIN_COUNT)
        {
            curves.push(Curve {
                label: Some(format!("A exp(−(f/⟨f⟩)^c), c = {c:.2}")),
                colour: colours[k],
                points: curve_of(|x| a * (-x.powf(c)).exp(), (1.0, 8.0)),
                mark: Mark::Dashed,
            });
        }
    }
    Figure {
        title: format!("Fig. 4a: normal-force PDF, μp = {:.2} ({})", g.mu, run.name),
        x_label: "f_n / mean f_n".into(),
        y_label: "PDF".into(),
        curves,
        log_y: true,
        x_range: Some((0.0, 8.0)),
        ..Default::default()
    }
}

/// Fig. 4b: the tail exponent c(t) per μ_p (5 t* bins) and its mean over μ_p.
pub fn tail_exponent(inp: &Inputs) -> Figure {
    let mut curves = Vec::new();
    for g in inp.groups {
        let pts = g
            .runs
            .iter()
            .flat_map(|&k| inp.analyses[k].tail.iter().copied());
        curves.push(Curve {
            label: Some(mu_label(g.mu)),
            colour: friction_colour(g.mu),
            points: binned(pts, 5.0),
            mark: Mark::Line,
        });
    }
    let all = inp.analyses.iter().flat_map(|a| a.tail.iter().copied());
    curves.push(Curve {
        label: Some("mean over μp".into()),
        colour: BLACK_RGB,
        points: binned(all, 5.0),
        mark: Mark::Thick,
    });
    Figure {
        title: "Fig. 4b: tail exponent c of the normal-force PDF".into(),
        x_label: "t* (since the start of extraction)".into(),
        y_label: "c".into(),
        curves,
        ..Default::default()
    }
}

/// Fig. 5a: the ζ PDF at t* = 300 (or the run's end) per μ_p.
pub fn zeta_pdf(inp: &Inputs) -> Figure {
    let mut curves = Vec::new();
    let mut at = 300.0f64;
    for g in inp.groups {
        let run = &inp.runs[g.runs[0]];
        let t = run.duration().min(300.0);
        at = at.min(t);
        if let Some(h) = run.histogram_at("zeta", t) {
            curves.push(Curve {
                label: Some(mu_label(g.mu)),
                colour: friction_colour(g.mu),
                points: h.hist.density().iter().map(|p| (p.0, p.1)).collect(),
                mark: Mark::Line,
            });
        }
    }
    Figure {
        title: format!("Fig. 5a: PDF of the plasticity index at t* ≈ {at:.0}"),
        x_label: "ζ = f_t / (μp f_n)".into(),
        y_label: "PDF".into(),
        curves,
        x_range: Some((0.0, 1.0)),
        ..Default::default()
    }
}

/// Fig. 5b: ⟨ζ⟩(t).
pub fn zeta_mean(inp: &Inputs) -> Figure {
    inp.time_panel(
        "Fig. 5b: mean plasticity index",
        name::ZETA_MEAN,
        "⟨ζ⟩",
        1.0,
    )
}

/// Fig. 5c: ζ_c(μ_p) over all contacts (circles in the μ_p colours) with our fit
/// p0/(μ + q0) and the paper's; black squares: ζ_c over the strong network (f_n above the
/// mean), for the runs that record it.
pub fn zeta_c(inp: &Inputs) -> Figure {
    let mut f = inp.mu_panel("Fig. 5c: critical plasticity index", "zeta_c", "ζ_c");
    if let Some(first) = f.curves.first_mut() {
        first.label = Some("ζ_c, all contacts".into());
    }
    let r = mu_range(inp.groups);
    let strong: Vec<(f64, f64)> = inp
        .groups
        .iter()
        .filter_map(|g| g.values.get("zeta_c_strong").map(|v| (g.mu, v.0)))
        .filter(|p| p.1.is_finite())
        .collect();
    if !strong.is_empty() {
        f.curves.push(Curve {
            label: Some("ζ_c, strong network (f_n > mean)".into()),
            colour: BLACK_RGB,
            points: strong,
            mark: Mark::Squares,
        });
    }
    if let Some(p) = inp.zeta_c_fit {
        f.curves.push(Curve {
            label: Some("our fit p0/(μp + q0)".into()),
            colour: BLACK_RGB,
            points: curve_of(|m| Reciprocal.value(m, p), r),
            mark: Mark::Line,
        });
    }
    f.curves.push(Curve {
        label: Some("paper's fit".into()),
        colour: GREY,
        points: curve_of(paper::zeta_c, r),
        mark: Mark::Dashed,
    });
    f
}

/// Fig. 6a: G^ζ(t).
pub fn zeta_gini(inp: &Inputs) -> Figure {
    inp.time_panel("Fig. 6: Gini coefficient of ζ", name::ZETA_GINI, "G^ζ", 1.0)
}

/// Fig. 6b: the plateau G^ζ_c(μ_p).
pub fn zeta_gini_c(inp: &Inputs) -> Figure {
    inp.mu_panel("Fig. 6: plateau of G^ζ", "zeta_gini_c", "G^ζ_c")
}

/// Fig. 7a: ⟨F⟩*(t).
pub fn chain_intensity(inp: &Inputs) -> Figure {
    inp.time_panel(
        "Fig. 7a: mean force-chain intensity",
        "chain_mean_intensity_star",
        "⟨F⟩ / (ρ d³ g)",
        1.0,
    )
}

/// Fig. 7b: G^F(t) with the paper's plateau 0.284.
pub fn chain_gini(inp: &Inputs) -> Figure {
    let mut f = inp.time_panel(
        "Fig. 7b: Gini coefficient of the chain intensities",
        "chain_gini",
        "G^F",
        1.0,
    );
    let end = inp.runs.iter().map(RunData::duration).fold(0.0, f64::max);
    f.curves.push(Curve {
        label: Some("paper: 0.284".into()),
        colour: GREY,
        points: vec![(0.0, paper::GINI_F_C), (end, paper::GINI_F_C)],
        mark: Mark::Dashed,
    });
    f
}

/// Fig. 7c: G^F_c(μ_p) with the paper's 0.284.
pub fn chain_gini_c(inp: &Inputs) -> Figure {
    let mut f = inp.mu_panel("Fig. 7c: plateau of G^F", "chain_gini_c", "G^F_c");
    let r = mu_range(inp.groups);
    f.curves.push(Curve {
        label: Some("paper: 0.284".into()),
        colour: GREY,
        points: vec![(r.0, paper::GINI_F_C), (r.1, paper::GINI_F_C)],
        mark: Mark::Dashed,
    });
    f
}

/// Number of force chains against time.
pub fn chain_count(inp: &Inputs) -> Figure {
    inp.time_panel("Number of force chains", name::CHAINS, "chains", 1.0)
}

/// The chain-length distribution P(L) after t_c per μ_p (summed over times and seeds).
pub fn chain_lengths(inp: &Inputs) -> Figure {
    let mut curves = Vec::new();
    for g in inp.groups {
        let mut counts: Vec<u64> = Vec::new();
        for &k in &g.runs {
            let t_c = inp.analyses[k].values.get("t_c").copied().unwrap_or(0.0);
            let from = if t_c.is_finite() { t_c } else { 0.0 };
            let run = inp.runs[k].summed_counts("chain_length", from);
            if counts.len() < run.len() {
                counts.resize(run.len(), 0);
            }
            for (b, c) in run.iter().enumerate() {
                counts[b] += c;
            }
        }
        let total: u64 = counts.iter().sum();
        if total == 0 {
            continue;
        }
        curves.push(Curve {
            label: Some(mu_label(g.mu)),
            colour: friction_colour(g.mu),
            points: counts
                .iter()
                .enumerate()
                .map(|(l, &c)| (l as f64, c as f64 / total as f64))
                .collect(),
            mark: Mark::Line,
        });
    }
    Figure {
        title: "Force-chain length distribution after t_c".into(),
        x_label: "chain length L (particles)".into(),
        y_label: "P(L)".into(),
        curves,
        log_y: true,
        ..Default::default()
    }
}

/// Every panel with its file stem, in report order.
pub fn all(inp: &Inputs) -> Vec<(&'static str, Figure)> {
    vec![
        ("fig2a_nk", nk(inp)),
        ("fig2b_zcm", zcm(inp)),
        ("fig3a_coordination", coordination(inp)),
        ("fig3b_z_c", z_c(inp)),
        ("fig3c_phi", phi(inp)),
        ("fig3d_phi_c", phi_c(inp)),
        ("fig3d_inset_z_c_phi_c", z_c_phi_c(inp)),
        ("fig4a_normal_force_pdf", force_pdf(inp)),
        ("fig4b_tail_exponent", tail_exponent(inp)),
        ("fig5a_zeta_pdf", zeta_pdf(inp)),
        ("fig5b_zeta_mean", zeta_mean(inp)),
        ("fig5c_zeta_c", zeta_c(inp)),
        ("fig6a_zeta_gini", zeta_gini(inp)),
        ("fig6b_zeta_gini_c", zeta_gini_c(inp)),
        ("fig7a_chain_intensity", chain_intensity(inp)),
        ("fig7b_chain_gini", chain_gini(inp)),
        ("fig7c_chain_gini_c", chain_gini_c(inp)),
        ("chain_count", chain_count(inp)),
        ("chain_lengths", chain_lengths(inp)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binning_averages_within_bins() {
        let b = binned(
            [(0.1, 1.0), (0.2, 3.0), (1.0, 5.0), (f64::NAN, 9.0)].into_iter(),
            1.0,
        );
        assert_eq!(b.len(), 2);
        assert!((b[0].0 - 0.15).abs() < 1e-12 && b[0].1 == 2.0);
        assert_eq!(b[1], (1.0, 5.0));
    }
}
