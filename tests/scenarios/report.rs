//! `unjam report` on the quick scenario's outputs (at a tiny scale: three μ_p, two seeds):
//! every figure panel is written as PNG and SVG, report.md holds exactly the numbers of
//! report.csv, and the numbers come from the runs (N0 and H0 checked against the run files).

use std::process::Command;

use crate::common::*;
use unjam::run::manifest::Manifest;

const STEMS: [&str; 19] = [
    "fig2a_nk",
    "fig2b_zcm",
    "fig3a_coordination",
    "fig3b_z_c",
    "fig3c_phi",
    "fig3d_phi_c",
    "fig3d_inset_z_c_phi_c",
    "fig4a_normal_force_pdf",
    "fig4b_tail_exponent",
    "fig5a_zeta_pdf",
    "fig5b_zeta_mean",
    "fig5c_zeta_c",
    "fig6a_zeta_gini",
    "fig6b_zeta_gini_c",
    "fig7a_chain_intensity",
    "fig7b_chain_gini",
    "fig7c_chain_gini_c",
    "chain_count",
    "chain_lengths",
];

/// Parses report.csv (quoted fields with commas are handled by the csv crate).
fn read_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect()
}

#[test]
fn report_on_quick_writes_every_figure_and_numbers_that_match_the_csv() {
    let out = fresh_dir("report-quick");
    let runs = out.join("runs");
    // 150 spheres, 3 μ_p × 2 seeds, 15 extraction events of 2 spheres.
    let overrides = [
        "particles=150",
        "width_d=6",
        "mu=[0.2, 0.5, 0.9]",
        "seed=[1, 2]",
        "pour_max_time=0.03",
        "settle_max_time=0.01",
        "extract_count=2",
        "extract_time=0.3",
        "snapshot_every=0.1",
    ];
    let _ = run_file(&scenario("quick.rhai"), env(&runs, 2, &overrides))
        .unwrap_or_else(|e| panic!("{e}"));
    let report = out.join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args([
            "report",
            runs.to_str().unwrap(),
            "--out",
            report.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in STEMS {
        let png = std::fs::read(report.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        // An empty 800 × 560 white panel compresses to ~3 kB; axes, text and curves add more.
        assert!(png.len() > 10_000, "{stem}.png: {} bytes", png.len());
        let svg = std::fs::read_to_string(report.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<text"),
            "{stem}.svg"
        );
    }
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let rows = read_rows(&report.join("report.csv"));
    assert!(rows.len() > 100, "{} rows", rows.len());
    for r in &rows {
        // section, quantity, mu, ours, spread, n, paper, difference
        let line = if r[0] == "paper" {
            format!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                r[1], r[2], r[3], r[4], r[5], r[6], r[7]
            )
        } else {
            format!("| {} | {} | {} | {} | {} |", r[1], r[2], r[3], r[4], r[5])
        };
        assert!(md.contains(&line), "report.md lacks the CSV row {line}");
    }
    for stem in STEMS {
        assert!(
            md.contains(&format!("]({stem}.png)")),
            "report.md does not show {stem}"
        );
    }
    // A sweep in progress: a run that has not reached extraction is left out and named, and
    // a folder given twice counts once.
    let pending = out.join("pending");
    std::fs::create_dir_all(&pending).unwrap();
    let script = format!("{TINY_BOX}\nr.run_for(#{{ steps: 5 }});\nr.execute()");
    let _ = run_text(&pending, &script, &[]).unwrap();
    let partial = out.join("report-partial");
    let seed1 = runs.join("mu0.2-seed1");
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args([
            "report",
            runs.to_str().unwrap(),
            pending.join("tiny").to_str().unwrap(),
            seed1.to_str().unwrap(),
            "--out",
            partial.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("left out") && err.contains("tiny"), "{err}");
    let md2 = std::fs::read_to_string(partial.join("report.md")).unwrap();
    assert!(
        md2.starts_with("# unjam report\n\n6 runs at 3 values"),
        "{md2}"
    );
    assert!(
        md2.contains("Left out") && md2.contains("tiny"),
        "named in report.md"
    );
    // The numbers are the runs': N0 and H0 (in d) per μ_p, averaged over the two seeds.
    for mu in [0.2, 0.5, 0.9] {
        let (mut n0, mut h0) = (0.0, 0.0);
        for seed in [1, 2] {
            let dir = runs.join(format!("mu{mu}-seed{seed}"));
            let m = Manifest::load(&dir).unwrap();
            let ex = m.stages.iter().find(|s| s.name == "extract").unwrap();
            h0 += ex.extraction.unwrap().0 / 1e-3 / 2.0;
            let series = read_csv(&dir.join("series.csv"));
            let t0 = ex.start_time;
            let start = series.iter().rfind(|r| r["time_s"] <= t0 + 1e-12).unwrap();
            n0 += start["particles"] / 2.0;
        }
        let find = |label: &str| -> f64 {
            rows.iter()
                .find(|r| r[0] == "per_mu" && r[1].starts_with(label) && r[2] == format!("{mu:.2}"))
                .unwrap_or_else(|| panic!("{label} at {mu}"))[3]
                .parse()
                .unwrap()
        };
        assert_eq!(find("N0"), n0, "N0 at μ_p = {mu}");
        // 4 significant digits.
        assert!(
            (find("H0") - h0).abs() < 5e-4 * h0,
            "H0 at μ_p = {mu}: {} vs {h0}",
            find("H0")
        );
    }
    // Pictures of the packing at the start, t_c and the end of each μ_p, shown in report.md.
    for mu in ["0.20", "0.50", "0.90"] {
        let name = format!("render_mu{mu}_start.png");
        let png = std::fs::read(report.join(&name)).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        assert!(
            md.contains(&format!("]({name})")),
            "{name} not in report.md"
        );
    }
    // `unjam render`: one picture, and one frame per snapshot.
    let run = runs.join("mu0.5-seed1");
    let pic = out.join("active.png");
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args([
            "render",
            run.to_str().unwrap(),
            "--colour",
            "active",
            "--cut",
            "--time",
            "0.05",
        ])
        .args(["--out", pic.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&pic).unwrap().starts_with(b"\x89PNG"));
    let frames = out.join("frames");
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args([
            "render",
            run.to_str().unwrap(),
            "--frames",
            frames.to_str().unwrap(),
            "--width",
            "120",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let snapshots = std::fs::read_dir(run.join("snapshots"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".vtu")
        })
        .count();
    assert_eq!(std::fs::read_dir(&frames).unwrap().count(), snapshots);
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args(["render", run.to_str().unwrap(), "--colour", "pink"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "clap rejects an unknown colouring"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("`pink`"));
    // Bad input: a folder without runs names the folder.
    let o = Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args(["report", report.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("holds no run folder"), "{err}");
}
