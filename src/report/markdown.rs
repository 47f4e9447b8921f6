//! `report.md`: the runs, t_c beside the paper's Table 1, every number beside the paper's,
//! every quantity per μ_p, the figures and pictures, and how each number is computed. Reads
//! the loaded runs, their analyses and the report's rows; returns the text.

use std::fmt::Write as _;
use std::path::PathBuf;

use crate::report::analysis::{self, Group, RunAnalysis};
use crate::report::load::RunData;
use crate::report::plot::{mu_str, num};
use crate::report::table::Row;

/// Pictures of the packing (force-coloured, `unjam render`) at the start of extraction, at
/// the unjamming point t_c and at the end, for the first run of each μ_p that wrote
/// snapshots: (μ_p, [(caption, file name)]).
pub type Pictures = Vec<(f64, Vec<(String, String)>)>;

/// The text of `report.md`.
pub fn markdown(
    runs: &[RunData],
    analyses: &[RunAnalysis],
    groups: &[Group],
    rows: &[Row],
    figures: &[(&str, String)],
    pictures: &Pictures,
    skipped: &[(PathBuf, String)],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# unjam report\n");
    let _ = writeln!(
        s,
        "{} runs at {} values of μ_p, written by {} on {}. Every number below is also in \
         `report.csv`, as the same string. Times t* are in units of √(d/g) since the start of \
         extraction; forces in ρ d³ g (docs/protocol.md §3).\n",
        runs.len(),
        groups.len(),
        crate::run::manifest::code_version(),
        crate::run::manifest::now()
    );
    let _ = writeln!(s, "## Runs\n");
    let _ = writeln!(
        s,
        "| run | μ_p | seed | status | N0 | H0 (d) | φ0 centres | φ0 volume | Z0 | preparation (s) | folder |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (r, a) in runs.iter().zip(analyses) {
        let v = |k: &str| num(a.values.get(k).copied().unwrap_or(f64::NAN));
        let status = match &r.manifest.status {
            crate::run::manifest::Status::Finished => "finished".to_string(),
            crate::run::manifest::Status::Running => "running".to_string(),
            crate::run::manifest::Status::Failed(w) => format!("failed: {w}"),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {status} | {} | {} | {} | {} | {} | {} | `{}` |",
            r.name,
            mu_str(r.mu),
            r.seed,
            v("n0"),
            v("h0"),
            v("phi0_centres"),
            v("phi0_volume"),
            v("z0"),
            v("prep_time"),
            r.dir.display()
        );
    }
    if !skipped.is_empty() {
        let _ = writeln!(
            s,
            "\nLeft out (not yet at extraction, or not readable): {}.",
            skipped
                .iter()
                .map(|(d, why)| format!("`{}` ({why})", d.display()))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let _ = writeln!(s, "\n## t_c beside the paper's Table 1\n");
    let _ = writeln!(
        s,
        "| μ_p | ours | ± | runs | paper | ours − paper |\n|---|---|---|---|---|---|"
    );
    for r in rows
        .iter()
        .filter(|r| r.section == "paper" && r.quantity == "t_c (Table 1)")
    {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            r.mu, r.ours, r.spread, r.n, r.paper, r.difference
        );
    }
    let _ = writeln!(
        s,
        "\n## Every number of docs/protocol.md §5 beside the paper\n"
    );
    let _ = writeln!(
        s,
        "± is the standard deviation over seeds (0 with one seed).\n"
    );
    let _ = writeln!(
        s,
        "| quantity | μ_p | ours | ± | runs | paper | ours − paper |\n|---|---|---|---|---|---|---|"
    );
    for r in rows.iter().filter(|r| r.section == "paper") {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.quantity, r.mu, r.ours, r.spread, r.n, r.paper, r.difference
        );
    }
    let _ = writeln!(s, "\n## Every quantity per μ_p\n");
    let _ = writeln!(
        s,
        "| quantity | μ_p | mean | ± | runs |\n|---|---|---|---|---|"
    );
    for r in rows.iter().filter(|r| r.section == "per_mu") {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.quantity, r.mu, r.ours, r.spread, r.n
        );
    }
    if !pictures.is_empty() {
        let _ = writeln!(
            s,
            "\n## The packing at the start, at t_c and at the end\n\nSpheres coloured by \
             the sum of their contact-force magnitudes over m g, logarithmic from 0.1 (dark) to \
             100 (light) — `unjam render RUN_DIR --colour force`; the nearest snapshot to each \
             time is drawn (snapshots are every `snapshot_every`).\n"
        );
        for (mu, row) in pictures {
            let cells: Vec<String> = row
                .iter()
                .map(|(cap, file)| format!("![{cap}]({file})<br>{cap}"))
                .collect();
            let _ = writeln!(
                s,
                "**μ_p = {mu:.2}**\n\n| {} |\n|{}\n",
                cells.join(" | "),
                "---|".repeat(cells.len())
            );
        }
    }
    let _ = writeln!(s, "\n## Figures\n");
    for (stem, title) in figures {
        let _ = writeln!(
            s,
            "### {title}\n\n![{title}]({stem}.png)\n\n([SVG]({stem}.svg))\n"
        );
    }
    let _ = writeln!(s, "## How the numbers are computed\n");
    let _ = writeln!(
        s,
        "- **φ(t) fit:** φ(t) = max(φ0 (1 − α t), φ_c) over every row during extraction (φ by \
         centre count, the paper's definition), by Levenberg–Marquardt; t_c = (1 − φ_c/φ0)/α is \
         where the line meets the plateau. docs/protocol.md §5 reads the paper's formula this way (its φ0 is \
         the initial packing fraction).\n\
         - **φ after the kink:** the same rows fitted with φ0 (1 − α t) down to φ_k at t_k, \
         then φ_k + Δ (1 − e^(−(t − t_k)/τ)) (Δ = 0 is the paper's plateau): Δ is the change from \
         the kink to the end of the run, and τ is left out where it exceeds the run (a drift). \
         Fig. 3c draws this fit.\n\
         - **Plateaus** (Z_c, ζ_c, G^ζ_c, G^F_c, c, N_K): the mean over all rows after t_c (after \
         the last third of the run when φ(t) could not be fitted).\n\
         - **Z** counts particle–particle contacts over all particles; with wall contacts and \
         without rattlers (fewer than 2 contacts, peeled iteratively) are in the per-μ_p table. \
         Song et al.'s line is compared with Z_c without rattlers, as their theory counts \
         mechanically active contacts.\n\
         - **c(t):** ln P(f_n/f̄_n) = ln A − (f_n/f̄_n)^c fitted to the normal-force histogram \
         (bins of 0.05 f̄_n) above f̄_n, bins with at least {} contacts, weighted by √count.\n\
         - **Chains** follow docs/protocol.md §4 (both contacts above the mean normal force, branch vectors \
         within 30°, the mutually straightest continuation at a branch). λ is fitted to ln P(L) \
         for chain lengths with at least 5 chains after t_c.\n\
         - **Late z_cm slope:** a straight line through z_cm(t) after both its maximum and t_c; \
         the prediction is −z_cm⁰ N_e/(N0 Δt_e).\n\
         - **α predicted:** the fraction of the bottom half removed per t*, N_e/(N_below Δt_e), \
         with N_below the candidates at the first extraction (the paper's N*_e/(Δt_e N*_0) \
         counts the cuboid instead).\n\
         - Fits over μ_p use the mean per μ_p; with as many μ_p values as parameters the fit is \
         exact and its R² says nothing (see the degrees of freedom).",
        analysis::TAIL_MIN_COUNT
    );
    s
}
