//! The silo study's page block, numbers and figures (`unjam studies`): every run's W, the
//! Beverloo fits beside the published constants, W per orifice over seeds, the fill-height and
//! friction checks, and the variants run by run. Reads a [`Silo`] and its [`Variant`]s;
//! writes markdown, [`FitRow`]s and figures (saved by the caller).

use std::path::Path;

use crate::report::plot::{Curve, Figure, Mark, friction_colour, num};
use crate::report::studies::silo::{
    Beverloo, Discharge, PUBLISHED_C, PUBLISHED_K, Silo, TRANSIENT_S, Variant, WINDOW_S, in_sweep,
};
use crate::report::studies::{FitRow, Section, image, mean_sd};
use crate::units::fmt_number as par;

fn g_per_s(w: f64) -> String {
    num(w * 1e3)
}

fn spread_label(s: f64) -> String {
    if s == 0.0 {
        "one size".into()
    } else {
        format!("[{}, {}] d", par(1.0 - s), par(1.0 + s))
    }
}

/// The page block, numbers and figures of the study.
pub fn section(s: &Silo, link: &Path) -> Section {
    let mut md = String::new();
    let mut rows = Vec::new();
    let d = s.runs.first().map_or(1e-3, |r| r.diameter);
    md.push_str(&format!(
        "Every run ({} in all). W is the mean over windows of {} s from {} s after the \
         opening, ± their standard deviation; ρ_b = ρ φ at the end of the settle.\n\n",
        s.runs.len(),
        WINDOW_S,
        TRANSIENT_S
    ));
    md.push_str("| run | D/d | sizes | μ_p | spheres | seed | ρ_b (kg/m³) | W (g/s) | windows | flow |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &s.runs {
        let (w, sd) = r.w();
        let flow = match r.clogged_at {
            Some(t) => format!("**clogged** at {} s", num(t)),
            None => "steady".into(),
        };
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} ± {} | {} | {} |\n",
            r.name,
            par(r.orifice_d),
            spread_label(r.spread),
            par(r.mu),
            r.particles,
            r.seed,
            num(r.rho_b),
            g_per_s(w),
            g_per_s(sd),
            r.windows.len(),
            flow
        ));
    }

    // The fits beside the published constants.
    md.push_str(&format!(
        "\nBeverloo's constants, fitted to the runs at μ_p = {} with the full fill that did \
         not clog (W^{{2/5}} against D, a straight line; ± one standard error):\n\n",
        par(s.mu)
    ));
    md.push_str("| sizes | points | D/d | ρ_b (kg/m³) | C | k | R² of the line | published C | published k |\n|---|---|---|---|---|---|---|---|---|\n");
    for (spread, fit) in &s.fits {
        let set: Vec<&Discharge> = s.steady(s.mu, *spread, None);
        let lo = set
            .iter()
            .map(|r| r.orifice_d)
            .fold(f64::INFINITY, f64::min);
        let hi = set
            .iter()
            .map(|r| r.orifice_d)
            .fold(f64::NEG_INFINITY, f64::max);
        match fit {
            Some(f) => {
                md.push_str(&format!(
                    "| {} | {} | {}–{} | {} | {} ± {} | {} ± {} | {} | {}–{} | ≈ {} |\n",
                    spread_label(*spread),
                    f.line.n,
                    par(lo),
                    par(hi),
                    num(f.rho_b),
                    num(f.c.0),
                    num(f.c.1),
                    num(f.k.0),
                    num(f.k.1),
                    num(f.line.r_squared),
                    PUBLISHED_C.0,
                    PUBLISHED_C.1,
                    PUBLISHED_K
                ));
                let tag = if *spread == 0.0 {
                    "one size".to_string()
                } else {
                    format!("spread {spread}")
                };
                for (name, (value, spread)) in [("C", f.c), ("k", f.k)] {
                    rows.push(FitRow {
                        study: "silo",
                        quantity: format!("Beverloo {name} ({tag})"),
                        value,
                        spread,
                        n: f.line.n,
                    });
                }
            }
            None => md.push_str(&format!(
                "| {} | {} | – | – | too few steady runs to fit | | | | |\n",
                spread_label(*spread),
                set.len()
            )),
        }
    }

    // W per D over seeds (one size, main μ_p, full fill).
    let mono = s.fits.iter().find(|(sp, _)| *sp == 0.0).and_then(|f| f.1);
    let mut ds: Vec<f64> = s
        .runs
        .iter()
        .filter(|r| in_sweep(r, s.mu, s.particles, 0.0))
        .map(|r| r.orifice_d)
        .collect();
    ds.sort_by(f64::total_cmp);
    ds.dedup();
    md.push_str(&format!(
        "\nW per orifice (one size, μ_p = {}, full fill): the mean over seeds ± their standard \
         deviation (clogged runs left out), beside the fit and beside Beverloo's law with \
         C = 0.58, k = {} and our ρ_b:\n\n",
        par(s.mu),
        PUBLISHED_K
    ));
    md.push_str("| D/d | steady runs | clogged | W (g/s) | fit (g/s) | C = 0.58, k = 1.5 (g/s) |\n|---|---|---|---|---|---|\n");
    let typical = mono.map(|f| Beverloo {
        c: (0.58, 0.0),
        k: (PUBLISHED_K, 0.0),
        ..f
    });
    for &dd in &ds {
        let set: Vec<&Discharge> = s
            .runs
            .iter()
            .filter(|r| in_sweep(r, s.mu, s.particles, 0.0) && r.orifice_d == dd)
            .collect();
        let steady: Vec<f64> = set
            .iter()
            .filter(|r| r.clogged_at.is_none())
            .map(|r| r.w().0)
            .collect();
        let (w, sd) = mean_sd(&steady);
        let orifice = dd * d;
        md.push_str(&format!(
            "| {} | {} | {} | {} ± {} | {} | {} |\n",
            par(dd),
            steady.len(),
            set.len() - steady.len(),
            g_per_s(w),
            g_per_s(sd),
            mono.map_or("–".into(), |f| g_per_s(f.w(orifice, d, s.g))),
            typical.map_or("–".into(), |f| g_per_s(f.w(orifice, d, s.g)))
        ));
        if !steady.is_empty() {
            rows.push(FitRow {
                study: "silo",
                quantity: format!("W at D = {} d, one size (kg/s)", par(dd)),
                value: w,
                spread: sd,
                n: steady.len(),
            });
        }
    }

    // The fill height: the half fill against the full fill at its D, and the first window
    // against the last in every steady full-fill run.
    md.push_str("\nDoes W depend on the fill height?\n\n");
    for half in s.runs.iter().filter(|r| r.particles < s.particles) {
        let full: Vec<f64> = s
            .steady(half.mu, half.spread, Some(half.orifice_d))
            .iter()
            .map(|r| r.w().0)
            .collect();
        let (wf, sdf) = mean_sd(&full);
        let (wh, sdh) = half.w();
        md.push_str(&format!(
            "- With {} spheres instead of {} (D = {} d), W = {} ± {} g/s against {} ± {} g/s: \
             a ratio of {}.\n",
            half.particles,
            s.particles,
            par(half.orifice_d),
            g_per_s(wh),
            g_per_s(sdh),
            g_per_s(wf),
            g_per_s(sdf),
            num(wh / wf)
        ));
        rows.push(FitRow {
            study: "silo",
            quantity: format!("W half fill / W full fill at D = {} d", par(half.orifice_d)),
            value: wh / wf,
            spread: f64::NAN,
            n: 1 + full.len(),
        });
    }
    let trend: Vec<f64> = s
        .runs
        .iter()
        .filter(|r| r.particles == s.particles && r.clogged_at.is_none() && r.windows.len() >= 2)
        .map(|r| r.windows[r.windows.len() - 1] / r.windows[0])
        .collect();
    let (tr, tr_sd) = mean_sd(&trend);
    md.push_str(&format!(
        "- Within the full-fill runs, the last window's W over the first's: {} ± {} ({} runs), \
         while the fill sinks.\n",
        num(tr),
        num(tr_sd),
        trend.len()
    ));
    rows.push(FitRow {
        study: "silo",
        quantity: "W last window / W first window".into(),
        value: tr,
        spread: tr_sd,
        n: trend.len(),
    });

    // Friction at one D.
    let mut mus: Vec<(f64, f64)> = s
        .runs
        .iter()
        .filter(|r| r.particles == s.particles && r.spread == 0.0 && r.seed == 1)
        .filter(|r| {
            s.runs
                .iter()
                .any(|o| o.orifice_d == r.orifice_d && (o.mu - r.mu).abs() > 1e-9)
        })
        .map(|r| (r.mu, r.orifice_d))
        .collect();
    mus.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(&(_, at)) = mus.first() {
        md.push_str(&format!(
            "\nFriction at D = {} d (one size, seed 1): W, and the C it implies with the one-size \
             fit's k and each run's own ρ_b:\n\n| μ_p | ρ_b (kg/m³) | W (g/s) | W / W(μ_p = {}) | C |\n|---|---|---|---|---|\n",
            par(at),
            par(s.mu)
        ));
        // The seed-1 full-fill one-size run at D = `at` with friction μ.
        let at_friction = |mu: f64| {
            s.runs.iter().find(|r| {
                r.orifice_d == at
                    && r.particles == s.particles
                    && r.spread == 0.0
                    && r.seed == 1
                    && (r.mu - mu).abs() < 1e-9
            })
        };
        let base = at_friction(s.mu).map_or(f64::NAN, |r| r.w().0);
        for (mu, _) in &mus {
            let Some(r) = at_friction(*mu) else {
                continue;
            };
            let w = r.w().0;
            let c = mono.map_or(f64::NAN, |f| {
                let gap = at * d - f.k.0 * d;
                w / (r.rho_b * s.g.sqrt() * gap.max(0.0).powf(2.5))
            });
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} |\n",
                par(*mu),
                num(r.rho_b),
                g_per_s(w),
                num(w / base),
                num(c)
            ));
            rows.push(FitRow {
                study: "silo",
                quantity: format!("W at D = {} d, mu_p = {} (kg/s)", par(at), par(*mu)),
                value: w,
                spread: r.w().1,
                n: 1,
            });
        }
    }

    md.push('\n');
    md.push_str(&image(
        link,
        "silo_beverloo",
        "W^(2/5) against D with the fits",
    ));
    md.push_str(&image(link, "silo_discharge", "outflow mass against time"));
    Section {
        markdown: md,
        rows,
        figures: figures(s),
    }
}

/// The variants' block: each steady run beside the main study's steady runs at the same D
/// (one size, main μ_p, full fill, every seed).
pub fn variants_block(s: &Silo, variants: &[Variant]) -> (String, Vec<FitRow>) {
    let mut md = String::new();
    let mut rows = Vec::new();
    if variants.iter().all(|v| v.runs.is_empty()) {
        return (md, rows);
    }
    md.push_str(&format!(
        "\nVariants: the same script with other values, each run beside the main study's at \
         its D (one size, μ_p = {}, full fill; mean over seeds):\n\n\
         | folder | `--set` | run | ρ_b (kg/m³) | W (g/s) | main W (g/s) | ratio |\n\
         |---|---|---|---|---|---|---|\n",
        par(s.mu)
    ));
    for v in variants {
        for r in &v.runs {
            let main: Vec<f64> = s
                .steady(s.mu, 0.0, Some(r.orifice_d))
                .iter()
                .map(|m| m.w().0)
                .collect();
            let (wm, _) = mean_sd(&main);
            let (w, sd) = r.w();
            let flow = if r.clogged_at.is_some() {
                " (clogged)"
            } else {
                ""
            };
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} ± {}{} | {} | {} |\n",
                v.folder,
                v.overrides.join(" "),
                r.name,
                num(r.rho_b),
                g_per_s(w),
                g_per_s(sd),
                flow,
                g_per_s(wm),
                num(w / wm)
            ));
            rows.push(FitRow {
                study: "silo",
                quantity: format!(
                    "W {}/{} / W main at D = {} d",
                    v.folder,
                    r.name,
                    par(r.orifice_d)
                ),
                value: w / wm,
                spread: f64::NAN,
                n: 1 + main.len(),
            });
        }
    }
    (md, rows)
}

fn figures(s: &Silo) -> Vec<(String, Figure)> {
    let d = s.runs.first().map_or(1e-3, |r| r.diameter);
    let mut lin = Figure {
        title: "Silo discharge: Beverloo's law".into(),
        x_label: "D / d".into(),
        y_label: "W^(2/5) (kg/s)^(2/5)".into(),
        ..Default::default()
    };
    for (i, (spread, fit)) in s.fits.iter().enumerate() {
        let colour = if i == 0 { (0, 0, 160) } else { (170, 0, 0) };
        let set: Vec<&Discharge> = s.steady(s.mu, *spread, None);
        lin.curves.push(Curve {
            label: Some(spread_label(*spread)),
            colour,
            points: set
                .iter()
                .map(|r| (r.orifice_d, r.w().0.powf(0.4)))
                .collect(),
            mark: if i == 0 { Mark::Points } else { Mark::Squares },
        });
        if let Some(f) = fit {
            let hi = set.iter().map(|r| r.orifice_d).fold(0.0, f64::max);
            lin.curves.push(Curve {
                label: Some(format!("fit C = {}, k = {}", num(f.c.0), num(f.k.0))),
                colour,
                points: vec![(f.k.0, 0.0), (hi, f.line.a + f.line.b * hi * d)],
                mark: Mark::Line,
            });
        }
    }
    let mut curves = Figure {
        title: format!("Outflow, one size, μ_p = {}, seed 1", par(s.mu)),
        x_label: "time since the opening (s)".into(),
        y_label: "outflow mass (g)".into(),
        ..Default::default()
    };
    let mut set: Vec<&Discharge> = s
        .runs
        .iter()
        .filter(|r| in_sweep(r, s.mu, s.particles, 0.0) && r.seed == 1)
        .collect();
    set.sort_by(|a, b| a.orifice_d.total_cmp(&b.orifice_d));
    let n = set.len().max(2) as f64 - 1.0;
    for (i, r) in set.iter().enumerate() {
        curves.curves.push(Curve {
            label: Some(format!("D = {} d", par(r.orifice_d))),
            colour: friction_colour(0.2 + 0.7 * i as f64 / n),
            points: r.curve.iter().map(|(t, m)| (*t, m * 1e3)).collect(),
            mark: Mark::Line,
        });
    }
    vec![
        ("silo_beverloo".into(), lin),
        ("silo_discharge".into(), curves),
    ]
}
