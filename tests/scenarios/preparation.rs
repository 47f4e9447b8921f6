//! The paper's preparation: `calibrate-pour.rhai` writes its pour-friction table, and
//! `paper.rhai` pours each μ_p with the friction that the committed table gives for the
//! paper's φ0 at that μ_p.

use crate::common::*;
use unjam::report::paper;
use unjam::run::manifest::Manifest;

/// The committed calibration (`results/paper/pour-calibration/`): (prep_friction, phi0) rows.
fn committed() -> Vec<(f64, f64)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("results/paper/pour-calibration/pour-calibration.csv");
    read_csv(&path)
        .iter()
        .map(|r| (r["prep_friction"], r["phi0"]))
        .collect()
}

#[test]
fn the_calibration_writes_one_row_per_pour_friction() {
    let out = fresh_dir("calibrate-pour");
    let _ = run_file(
        &scenario("calibrate-pour.rhai"),
        env(
            &out,
            2,
            &[
                "particles=150",
                "width_d=6",
                "phi_top_d=4",
                "pour_frictions=[0.0, 0.3]",
                "pour_max_time=0.03",
                "settle_max_time=0.01",
            ],
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rows = read_csv(&out.join("pour-calibration.csv"));
    assert_eq!(rows.len(), 2);
    for (row, f) in rows.iter().zip([0.0, 0.3]) {
        assert_eq!(row["prep_friction"], f);
        let m = Manifest::load(&out.join(format!("pour{f:?}-seed1"))).unwrap();
        // The pour felt F; no extraction; the row is the settle's end.
        assert_eq!(m.derived.contact.sliding_friction, f);
        let names: Vec<&str> = m.stages.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["pour", "friction", "settle"]);
        let settle = &m.stages[2];
        assert_eq!(row["phi0"], settle.phi_centres.unwrap());
        assert_eq!(row["h0_d"], settle.top / 1e-3);
        assert_eq!(row["z0"], settle.coordination.unwrap());
        assert_eq!(
            row["settle_converged"],
            f64::from(settle.converged == Some(true))
        );
    }
}

#[test]
fn the_committed_calibration_brackets_the_papers_phi0_at_every_mu() {
    let rows = committed();
    for w in rows.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 < w[0].1, "{rows:?}");
    }
    for mu in paper::FRICTIONS {
        let target = paper::phi0(mu).unwrap();
        assert!(
            rows.last().unwrap().1 <= target && target <= rows[0].1,
            "μ_p = {mu}: φ0 {target} outside {rows:?}"
        );
    }
}

#[test]
fn the_paper_scenario_pours_with_the_calibrated_friction() {
    let rows = committed();
    let mu = 0.9;
    let target = paper::phi0(mu).unwrap();
    let k = rows.windows(2).position(|w| w[1].1 <= target).unwrap();
    let (a, b) = (rows[k], rows[k + 1]);
    let want = a.0 + (a.1 - target) / (a.1 - b.1) * (b.0 - a.0);
    let out = fresh_dir("paper-calibrated-pour");
    let tiny = [
        "particles=150",
        "width_d=6",
        "mu=0.9",
        "pour_max_time=0.02",
        "settle_max_time=0.01",
        "extract_time=0.02",
    ];
    let _ =
        run_file(&scenario("paper.rhai"), env(&out, 2, &tiny)).unwrap_or_else(|e| panic!("{e}"));
    let m = Manifest::load(&out.join("mu0.9-seed1")).unwrap();
    // The script's interpolation is the same arithmetic as `want`; 1e-12 allows for the
    // order of its operations.
    let got = m.derived.contact.sliding_friction;
    assert!((got - want).abs() < 1e-12, "{got} against {want}");
    assert_eq!(m.contact_now.sliding_friction, mu);
}

#[test]
fn a_bad_calibration_is_refused_at_its_row() {
    let out = fresh_dir("paper-bad-calibration");
    let table = out.join("bad.csv");
    std::fs::write(
        &table,
        "prep_friction,phi0\n0,0.652\n0.05,0.635\n0.1,0.640\n",
    )
    .unwrap();
    let set = format!("calibration=\"{}\"", table.display());
    let err = run_file(
        &scenario("paper.rhai"),
        env(&out, 1, &["particles=150", "width_d=6", "mu=0.5", &set]),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("row 3") && err.contains("0.64"), "{err}");
    // A table without the calibration's columns is named as such.
    std::fs::write(&table, "f,phi0\n0,0.652\n").unwrap();
    let err = run_file(
        &scenario("paper.rhai"),
        env(
            &fresh_dir("paper-bad-columns"),
            1,
            &["particles=150", "width_d=6", "mu=0.5", &set],
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("no prep_friction"), "{err}");
    // Off the paper's sweep there is no φ0 to aim at: the error says what to set.
    let err = run_file(
        &scenario("paper.rhai"),
        env(
            &fresh_dir("paper-off-sweep"),
            1,
            &["particles=150", "mu=0.35"],
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("0.35") && err.contains("prep_friction"),
        "{err}"
    );
}
