//! `unjam report`: the paper's analysis from run folders. Reads one or many runs (a μ_p
//! sweep, several seeds per μ_p, folders from a cluster job array), fits and averages them
//! ([`analysis`], [`mod@fit`]), and writes into the output folder: one PNG and one SVG per
//! figure panel of the paper ([`figures`]), `report.md` with every number of protocol §5 beside
//! the paper's, and `report.csv` with the same numbers as the same strings.

pub mod analysis;
pub mod field_plot;
pub mod figures;
pub mod fit;
pub mod image;
pub mod load;
pub mod markdown;
pub mod paper;
pub mod plot;
pub mod render;
pub mod render_overlay;
pub mod series_plot;
pub mod studies;
pub mod table;

use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::atomic::write_atomic;
use analysis::{Group, QUANTITIES, RunAnalysis, analyse, group};
use fit::{Fit, Rational, Reciprocal, fit};
use load::{RunData, find_runs, load_run};
use markdown::{Pictures, markdown};
use plot::mu_str;
pub use table::Row;
use table::csv_text;

/// What `unjam report` wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// The output folder.
    pub out: PathBuf,
    /// Runs read.
    pub runs: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The numbers.
    pub rows: Vec<Row>,
}

pub use plot::num;

/// The cross-μ_p fits.
struct MuFits {
    phi_c: Option<Fit>,
    zeta_c: Option<Fit>,
    /// The same form fitted to ζ_c over the strong network (runs that record it).
    zeta_c_strong: Option<Fit>,
}

fn fit_over_mu(groups: &[Group]) -> MuFits {
    let pts = |key: &str| -> (Vec<f64>, Vec<f64>) {
        groups
            .iter()
            .map(|g| (g.mu, g.values[key].0))
            .filter(|p| p.1.is_finite())
            .unzip()
    };
    let (m, y) = pts("phi_c");
    let phi_c = fit(&Rational, &m, &y, None, &paper::PHI_C_FIT);
    let (m, y) = pts("zeta_c");
    let zeta_c = fit(&Reciprocal, &m, &y, None, &paper::ZETA_C_FIT);
    let (m, y) = pts("zeta_c_strong");
    let zeta_c_strong = fit(&Reciprocal, &m, &y, None, &paper::ZETA_C_FIT);
    MuFits {
        phi_c,
        zeta_c,
        zeta_c_strong,
    }
}

/// Runs the whole report: reads `inputs`, writes into `out`.
pub fn report(inputs: &[PathBuf], out: &Path) -> Result<Report> {
    let mut dirs = find_runs(inputs)?;
    // The same folder given twice (or through two paths) is one run, not two seeds.
    let mut seen = std::collections::BTreeSet::new();
    dirs.retain(|d| seen.insert(std::fs::canonicalize(d).unwrap_or_else(|_| d.clone())));
    // A sweep in progress has runs that have not reached extraction: report the others and
    // say which were left out and why.
    let mut runs: Vec<RunData> = Vec::new();
    let mut skipped: Vec<(PathBuf, String)> = Vec::new();
    for d in &dirs {
        match load_run(d) {
            Ok(r) => runs.push(r),
            Err(e) => skipped.push((d.clone(), e.message)),
        }
    }
    if runs.is_empty() {
        let (d, why) = &skipped[0];
        return Err(UnjamError::invalid(format!(
            "no run to report: {why}{}",
            if skipped.len() > 1 {
                format!(" (and {} more like {})", skipped.len() - 1, d.display())
            } else {
                String::new()
            }
        )));
    }
    for (d, why) in &skipped {
        eprintln!("unjam report: left out {}: {why}", d.display());
    }
    runs.sort_by(|a, b| a.mu.total_cmp(&b.mu).then(a.seed.cmp(&b.seed)));
    let analyses: Vec<RunAnalysis> = runs.iter().map(analyse).collect();
    let groups = group(&analyses);
    let fits = fit_over_mu(&groups);
    std::fs::create_dir_all(out)
        .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", out.display())))?;
    let inputs_f = figures::Inputs {
        runs: &runs,
        analyses: &analyses,
        groups: &groups,
        phi_c_fit: fits.phi_c.as_ref().map(|f| f.params.as_slice()),
        zeta_c_fit: fits.zeta_c.as_ref().map(|f| f.params.as_slice()),
    };
    let mut files = Vec::new();
    let mut figure_list = Vec::new();
    for (stem, fig) in figures::all(&inputs_f) {
        files.extend(plot::save(&fig, &out.join(stem))?);
        figure_list.push((stem, fig.title.clone()));
    }
    let pictures = pictures(&runs, &analyses, &groups, out, &mut files)?;
    let rows = rows(&runs, &groups, &fits);
    let md = markdown(
        &runs,
        &analyses,
        &groups,
        &rows,
        &figure_list,
        &pictures,
        &skipped,
    );
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    files.push(out.join("report.md"));
    write_atomic(&out.join("report.csv"), csv_text(&rows).as_bytes())?;
    files.push(out.join("report.csv"));
    Ok(Report {
        out: out.to_path_buf(),
        runs: runs.len(),
        files,
        rows,
    })
}

fn pictures(
    runs: &[RunData],
    analyses: &[RunAnalysis],
    groups: &[Group],
    out: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Pictures> {
    let opts = crate::report::render::RenderOptions {
        colour: crate::report::render::Colouring::Force,
        cut: false,
        width: 260,
    };
    let mut all = Vec::new();
    for g in groups {
        let k = g.runs[0];
        let run = &runs[k];
        if !run.dir.join("particles.pvd").exists() {
            continue;
        }
        let t_c = analyses[k].values.get("t_c").copied().unwrap_or(f64::NAN);
        let mut row = Vec::new();
        for (what, t_star) in [("start", 0.0), ("t_c", t_c), ("end", run.duration())] {
            if !t_star.is_finite() {
                continue;
            }
            let want = (run.t0 + t_star) * run.tau;
            let name = format!("render_mu{:.2}_{what}.png", g.mu);
            let t =
                crate::report::render::render_run(&run.dir, Some(want), &opts, &out.join(&name))?;
            files.push(out.join(&name));
            row.push((format!("{what}: t* = {:.0}", t / run.tau - run.t0), name));
        }
        all.push((g.mu, row));
    }
    Ok(all)
}

fn row(
    section: &'static str,
    quantity: &str,
    mu: String,
    (m, s): (f64, f64),
    n: usize,
    paper: Option<f64>,
    paper_text: &str,
) -> Row {
    Row {
        section,
        quantity: quantity.to_string(),
        mu,
        ours: num(m),
        spread: num(s),
        n,
        paper: match paper {
            Some(p) => num(p),
            None => paper_text.to_string(),
        },
        difference: paper.map_or(String::new(), |p| num(m - p)),
    }
}

fn rows(runs: &[RunData], groups: &[Group], fits: &MuFits) -> Vec<Row> {
    let mut out = Vec::new();
    let per = |out: &mut Vec<Row>,
               key: &str,
               label: &str,
               paper: &dyn Fn(f64) -> Option<f64>,
               text: &str| {
        for g in groups {
            out.push(row(
                "paper",
                label,
                mu_str(g.mu),
                g.values[key],
                g.count(key),
                paper(g.mu),
                text,
            ));
        }
    };
    let none = |_: f64| None;
    per(&mut out, "h0", "H0 (d)", &|_| Some(paper::H0), "");
    per(
        &mut out,
        "phi0",
        "φ0 of the φ(t) fit (paper: implied φ_c/(1 − α t_c))",
        &paper::phi0,
        "–",
    );
    per(
        &mut out,
        "phi0_volume",
        "φ0 by exact volume at t* = 0",
        &paper::phi0,
        "–",
    );
    per(&mut out, "alpha", "α (per t*)", &|_| Some(paper::ALPHA), "");
    per(
        &mut out,
        "alpha_line",
        "α of a straight line for t* < 60",
        &|_| Some(paper::ALPHA),
        "",
    );
    per(
        &mut out,
        "alpha_predicted",
        "α predicted from the protocol, N_e/(N_below Δt_e)",
        &|_| Some(paper::ALPHA),
        "",
    );
    per(&mut out, "t_c", "t_c (Table 1)", &paper::t_c, "–");
    per(
        &mut out,
        "phi_c",
        "φ_c (paper: its rational fit)",
        &|m| Some(paper::phi_c(m)),
        "",
    );
    per(
        &mut out,
        "phi_k",
        "φ_k at the kink of the fit with a relaxation after t_c (paper: its φ_c fit)",
        &|m| Some(paper::phi_c(m)),
        "",
    );
    per(
        &mut out,
        "phi_delta",
        "Δ: the change of φ from the kink to the end (paper: a plateau, Δ = 0)",
        &none,
        "0",
    );
    per(
        &mut out,
        "phi_late",
        "φ_k + Δ: φ of that fit at the end (paper: its φ_c fit)",
        &|m| Some(paper::phi_c(m)),
        "",
    );
    let n = runs.len();
    let fit_rows = |out: &mut Vec<Row>,
                    name: &str,
                    f: &Option<Fit>,
                    names: &[&str],
                    paper: &[f64],
                    r2: f64| {
        let dof = f
            .as_ref()
            .map_or(0, |f| f.points.saturating_sub(f.params.len()));
        for (k, pname) in names.iter().enumerate() {
            let v = f.as_ref().map_or(f64::NAN, |f| f.params[k]);
            out.push(row(
                "paper",
                &format!("{name}: {pname}"),
                "all".into(),
                (v, f64::NAN),
                n,
                Some(paper[k]),
                "",
            ));
        }
        let r = f.as_ref().map_or(f64::NAN, |f| f.r_squared);
        out.push(row(
            "paper",
            &format!("{name}: R² ({dof} degrees of freedom)"),
            "all".into(),
            (r, f64::NAN),
            n,
            Some(r2),
            "",
        ));
    };
    fit_rows(
        &mut out,
        "φ_c(μ_p) = (p1 μ + p2)/(μ + q1)",
        &fits.phi_c,
        &["p1", "p2", "q1"],
        &paper::PHI_C_FIT,
        paper::PHI_C_R2,
    );
    per(
        &mut out,
        "z_c",
        "Z_c (paper: decreases with μ_p)",
        &none,
        "decreases with μ_p",
    );
    for g in groups {
        let phi_c = g.values["phi_c"].0;
        out.push(row(
            "paper",
            "Z_c without rattlers (paper: on Song's line Z = 2√3 φ_c/(1 − φ_c))",
            mu_str(g.mu),
            g.values["z_c_no_rattlers"],
            g.count("z_c_no_rattlers"),
            phi_c.is_finite().then(|| paper::song_z(phi_c)),
            "–",
        ));
    }
    per(
        &mut out,
        "c_0",
        "tail exponent c at t* = 0",
        &|_| Some(paper::C_START),
        "",
    );
    per(
        &mut out,
        "c_c",
        "tail exponent c after t_c (paper: 0.8 ± 0.1)",
        &|_| Some(paper::C_PLATEAU),
        "",
    );
    per(
        &mut out,
        "zeta_c",
        "ζ_c (paper: its fit p0/(μ + q0))",
        &|m| Some(paper::zeta_c(m)),
        "",
    );
    fit_rows(
        &mut out,
        "ζ_c(μ_p) = p0/(μ + q0)",
        &fits.zeta_c,
        &["p0", "q0"],
        &paper::ZETA_C_FIT,
        paper::ZETA_C_R2,
    );
    per(
        &mut out,
        "zeta_c_strong",
        "ζ_c over the strong network f_n > f̄_n (paper: its fit)",
        &|m| Some(paper::zeta_c(m)),
        "",
    );
    fit_rows(
        &mut out,
        "strong-network ζ_c(μ_p) = p0/(μ + q0)",
        &fits.zeta_c_strong,
        &["p0", "q0"],
        &paper::ZETA_C_FIT,
        paper::ZETA_C_R2,
    );
    per(
        &mut out,
        "zeta_violations",
        "contacts with ζ > 1",
        &|_| Some(0.0),
        "",
    );
    per(
        &mut out,
        "zeta_gini_0",
        "G^ζ at t* = 0",
        &none,
        "decreases to a plateau",
    );
    per(
        &mut out,
        "zeta_gini_c",
        "G^ζ_c (paper: higher for larger μ_p)",
        &none,
        "higher for larger μ_p",
    );
    per(
        &mut out,
        "chain_gini_c",
        "G^F_c (paper: 0.284 for all μ_p)",
        &|_| Some(paper::GINI_F_C),
        "",
    );
    per(
        &mut out,
        "chains_0",
        "force chains at t* = 0",
        &none,
        "decrease toward unjamming",
    );
    per(
        &mut out,
        "chains_c",
        "force chains after t_c",
        &none,
        "decrease toward unjamming",
    );
    per(
        &mut out,
        "chain_intensity_0",
        "⟨F⟩* at t* = 0",
        &none,
        "decreases toward unjamming",
    );
    per(
        &mut out,
        "chain_intensity_c",
        "⟨F⟩* after t_c",
        &none,
        "decreases toward unjamming",
    );
    per(
        &mut out,
        "chain_length_scale",
        "λ of P(L) ∝ exp(−L/λ)",
        &none,
        "exponential",
    );
    per(
        &mut out,
        "nk_0",
        "N_K, first 20 t*",
        &none,
        "grows, then saturates",
    );
    per(
        &mut out,
        "nk_c",
        "N_K after t_c",
        &none,
        "grows, then saturates",
    );
    per(
        &mut out,
        "nk_rotation_c",
        "N_K with rotation after t_c",
        &none,
        "grows, then saturates",
    );
    per(
        &mut out,
        "zcm_rise",
        "z_cm slope before its maximum (d per t*)",
        &none,
        "rises linearly",
    );
    per(&mut out, "t_zcm_max", "t* of the z_cm maximum", &none, "–");
    per(
        &mut out,
        "zcm_late_slope",
        "late z_cm slope (d per t*)",
        &|_| Some(paper::ZCM_LATE_SLOPE),
        "",
    );
    per(
        &mut out,
        "zcm_predicted_slope",
        "late z_cm slope predicted −z_cm⁰ N_e/(N0 Δt_e)",
        &|_| Some(paper::ZCM_LATE_SLOPE),
        "",
    );
    for g in groups {
        for q in QUANTITIES {
            out.push(row(
                "per_mu",
                q.label,
                mu_str(g.mu),
                g.values[q.key],
                g.count(q.key),
                None,
                "",
            ));
        }
    }
    out
}
