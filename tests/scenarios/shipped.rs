//! Every scenario in `scenarios/` parses and runs at a tiny scale; the validation scenarios
//! reproduce their analytic results.

use crate::common::*;
use rhai::Dynamic;
use unjam::run::manifest::{Manifest, Status};

/// Tiny-scale overrides of the column scenarios (paper, quick, sensitivity): 150 spheres in
/// a 6d × 6d box, about five layers.
const TINY: [&str; 7] = [
    "particles=150",
    "width_d=6",
    "mu=0.9",
    "pour_max_time=0.03",
    "settle_max_time=0.01",
    "extract_time=0.04",
    "snapshot_every=0.02",
];

#[test]
fn column_scenarios_run_at_a_tiny_scale_and_write_every_output() {
    for name in [
        "paper.rhai",
        "quick.rhai",
        "sensitivity.rhai",
        "sensitivity-tcol.rhai",
    ] {
        let out = fresh_dir(&format!("shipped-{name}"));
        let _ = run_file(&scenario(name), env(&out, 2, &TINY)).unwrap_or_else(|e| panic!("{e}"));
        let run = out.join("mu0.9-seed1");
        let m = Manifest::load(&run).unwrap();
        assert_eq!(m.status, Status::Finished, "{name}");
        let names: Vec<&str> = m.stages.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["pour", "friction", "settle", "extract"], "{name}");
        // paper and quick pour with the calibrated friction (tests/scenarios/preparation.rs),
        // the sensitivity scenarios frictionless, as their baselines were made.
        let pour = m.derived.contact.sliding_friction;
        if name.starts_with("sensitivity") {
            assert_eq!(pour, 0.0, "{name}: frictionless pour");
        } else {
            assert!(pour > 0.0 && pour < 0.2, "{name}: calibrated pour {pour}");
        }
        assert_eq!(
            m.contact_now.sliding_friction, 0.9,
            "{name}: the study's μ_p after the pour"
        );
        assert_eq!(m.contact_now.rolling_friction, 0.05, "{name}");
        for f in [
            "series.csv",
            "removals.csv",
            "particles.pvd",
            "contacts.pvd",
        ] {
            assert!(run.join(f).exists(), "{name}: {f}");
        }
        let series = read_csv(&run.join("series.csv"));
        // Rows every 1 ms from t = 0 to the end.
        assert_eq!(series.len() as u64, m.steps / 100 + 1, "{name}");
        let last = series.last().unwrap();
        assert_eq!(last["particles"] as usize, m.particles);
        assert_eq!(
            last["time_star"],
            last["time_s"] / (1e-3f64 / 9.81).sqrt(),
            "{name}: t* = t/√(d/g)"
        );
        // The costlier observables every 0.01 s (1000 steps), NaN in between; the Coulomb cap
        // holds at every contact (ζ ≤ 1), and the settled column carries force chains.
        for row in &series {
            let detail = (row["step"] as u64).is_multiple_of(1000);
            assert_eq!(
                !row["phi_volume"].is_nan(),
                detail,
                "{name} at step {}",
                row["step"]
            );
            assert_eq!(row["zeta_violations"], 0.0, "{name}");
        }
        assert!(
            series.iter().any(|r| r["chains"] > 0.0),
            "{name}: no force chain found"
        );
        assert!(
            std::fs::read_dir(run.join("snapshots")).unwrap().count() >= 4,
            "{name}"
        );
        assert!(
            !run.join("checkpoint.bin").exists(),
            "{name}: a finished run drops its checkpoint"
        );
    }
}

#[test]
fn collision_scenario_reproduces_the_analytic_restitution() {
    let out = fresh_dir("shipped-collision");
    let d = run_file(&scenario("validation/collision.rhai"), env(&out, 1, &[])).unwrap();
    let (e, exact) = (float(&d, "measured"), float(&d, "analytic"));
    // e = exp(−η π/ω) = 0.551 (protocol §1). At Δt = 2.5e-7 s (230 steps per collision) the
    // contact is entered and left between steps, a first-order error of about Δt/t_col = 0.4 %
    // per crossing; measured here: −0.47 %. 1.5 % is well below the +10 % of Δt = 1e-5 s.
    assert!(
        (e - exact).abs() < 0.015 * exact,
        "e = {e}, analytic {exact}"
    );
    assert!((exact - 0.551).abs() < 5e-4);
    assert!((float(&d, "collision_time") - 5.74e-5).abs() < 5e-8);
}

#[test]
fn chung_ooi_scenarios_rebound_as_hertz_theory_says() {
    // The scripts of Chung & Ooi's tests 1–3 run end to end through the script API (the
    // force-level comparison is tests/validation/chung_ooi.rs): elastic impacts rebound at
    // the impact speed (the step is t_c/1000: 1e-6), and test 3's rebounds are the e asked
    // (the dashpot's half-kick error, 1.1e-3 at e = 0.2; 2e-3 allowed).
    for script in ["test1-two-spheres", "test2-sphere-on-plane"] {
        let out = fresh_dir(&format!("shipped-{script}"));
        let path = scenario(&format!("validation/chung-ooi/{script}.rhai"));
        let d = run_file(&path, env(&out, 1, &[])).unwrap();
        let rebound = float(&d, "rebound");
        assert!((rebound - 1.0).abs() < 1e-5, "{script}: rebound {rebound}");
    }
    let out = fresh_dir("shipped-test3-restitution");
    let path = scenario("validation/chung-ooi/test3-restitution.rhai");
    let d = run_file(&path, env(&out, 1, &[])).unwrap();
    let measured = d.into_array().expect("an array of five restitutions");
    for (e, got) in [0.2, 0.4, 0.6, 0.8, 1.0].iter().zip(measured) {
        let got = got.as_float().unwrap();
        assert!((got / e - 1.0).abs() < 2e-3, "e {e}: measured {got}");
    }
}

/// The rows a Chung & Ooi script returns: one map per impact.
fn rows(d: Dynamic) -> Vec<rhai::Map> {
    d.into_array()
        .expect("an array of impacts")
        .into_iter()
        .map(|m| m.try_cast::<rhai::Map>().expect("a map per impact"))
        .collect()
}

fn key(m: &rhai::Map, k: &str) -> f64 {
    m[k].as_float()
        .unwrap_or_else(|_| panic!("{k} is not a number"))
}

#[test]
fn chung_ooi_scripts_4_to_8_give_the_sliding_limits_and_keep_a_rolling_pair_rolling() {
    // Each script run end to end at a few of its angles (the full sweeps and the bounds
    // below gross sliding are tests/validation/chung_ooi.rs). Gross sliding, the impulse
    // μ_p J_n (a contact slides throughout well above tan θ = 7/2 μ (1 + e)): test 4's
    // e_t = 1 − μ (1 + e_n)/tan θ within 1e-4 (measured 1e-5); test 5's spin −5/2 (1 + e_n)
    // within δ_max/(2R) = 0.4 % (the torque's arm R − δ/2); tests 6 and 8's β = χ − 1 within
    // χ δ_max/R + 1e-4 (the arm again; their normal force is clipped at zero, so J_n bounds
    // the cap's impulse exactly); test 7's pair, whose contact points move together, keeps its
    // spins and gains no tangential speed, to 1e-12.
    let run = |script: &str, set: &[&str]| {
        let out = fresh_dir(&format!("shipped-{script}"));
        let path = scenario(&format!("validation/chung-ooi/{script}.rhai"));
        rows(run_file(&path, env(&out, 1, set)).unwrap())
    };
    for m in run(
        "test4-oblique-constant-speed",
        &["angles=[5.0, 60.0, 85.0]"],
    ) {
        let (angle, e_n) = (key(&m, "angle"), key(&m, "e_n"));
        if angle > 40.0 {
            let want = 1.0 - 0.092 * (1.0 + e_n) / angle.to_radians().tan();
            assert!(
                (key(&m, "e_t") - want).abs() < 1e-4,
                "test 4 at {angle}°: {m:?}"
            );
        }
    }
    for m in run(
        "test5-oblique-constant-normal-speed",
        &["tangential_speeds=[1.0, 30.0, 70.0]"],
    ) {
        if key(&m, "psi1") > 9.1 {
            let want = -2.5 * (1.0 + key(&m, "e_n"));
            assert!((key(&m, "spin") / want - 1.0).abs() < 4e-3, "test 5: {m:?}");
        }
    }
    for script in [
        "test6-spinning-sphere-on-plane",
        "test8-spinning-sphere-meets-larger-sphere",
    ] {
        for material in ["aluminium", "nylon"] {
            let set = format!("material={material}");
            let rows = run(script, &["angles=[40.0, 75.0, 85.0]", &set]);
            for m in rows {
                let (chi, beta) = (key(&m, "chi"), key(&m, "beta"));
                // δ_max/R ≤ 1.3e-3 (nylon on the plane).
                let slack = chi * 1.3e-3 + 1e-4;
                assert!(beta <= chi - 1.0 + slack && beta >= -1.0, "{script}: {m:?}");
                if chi < 1.0 / 1.3 {
                    assert!((beta - (chi - 1.0)).abs() < slack, "{script}: {m:?}");
                }
            }
        }
    }
    for m in run(
        "test7-two-spheres-opposite-spins",
        &["angles=[5.0, 45.0, 85.0]"],
    ) {
        let w = key(&m, "omega");
        assert!((key(&m, "omega_1") - w).abs() <= 1e-12 * w, "test 7: {m:?}");
        assert!((key(&m, "omega_2") + w).abs() <= 1e-12 * w, "test 7: {m:?}");
        assert!(key(&m, "tangential_speed") <= 1e-12, "test 7: {m:?}");
        assert!((key(&m, "e_n") - 0.5).abs() < 2e-3, "test 7: {m:?}");
    }
}

#[test]
fn incline_scenario_rolls_without_slipping() {
    let out = fresh_dir("shipped-incline");
    let d = run_file(&scenario("validation/incline.rhai"), env(&out, 1, &[])).unwrap();
    let (a, exact) = (float(&d, "measured"), float(&d, "expected"));
    // a = 5/7 g sin θ for μ_p = 0.5 > 2/7 tan 20° = 0.10. The tangential spring builds up in
    // the first ~t_col = 8e-5 s of 0.05 s, so v/T is exact to ~1e-3; measured: 7e-6.
    assert!(
        (a - exact).abs() < 1e-3 * exact,
        "a = {a}, expected {exact}"
    );
    // Rolling without slip: ω_y = v/R.
    let v = a * 0.05;
    assert!((float(&d, "spin") - v / 5e-4).abs() < 1e-3 * v / 5e-4);
}

/// A small column (600 spheres in 8d × 8d) long enough to settle into a contact network.
const SMALL: [&str; 6] = [
    "particles=600",
    "width_d=8",
    "mu=0.5",
    "pour_max_time=0.15",
    "settle_max_time=0.02",
    "extract_time=0.01",
];

#[test]
fn the_whole_sphere_check_records_the_settled_packing_and_refuses_an_unstable_bulk() {
    // The paper's constants: a few spheres fail (mostly against the walls), the run goes on
    // and its manifest says where.
    let out = fresh_dir("stability-paper");
    let _ =
        run_file(&scenario("quick.rhai"), env(&out, 2, &SMALL)).unwrap_or_else(|e| panic!("{e}"));
    let m = Manifest::load(&out.join("mu0.5-seed1")).unwrap();
    assert_eq!(m.status, Status::Finished);
    let settle = m.stages.iter().find(|s| s.name == "settle").unwrap();
    let check = settle
        .stability
        .expect("the settle stage records the check");
    assert_eq!(check.spheres, 600);
    assert!(
        check.bulk > 0 && check.failing_bulk_fraction() < 0.1,
        "{check:?}"
    );
    let worst = check.worst.expect("a settled packing has contacts");
    assert!(worst.lambda > 0.0 && worst.limit > 0.0);
    assert_eq!(
        m.derived.worst_cases.len(),
        2,
        "the fixed cases are in the manifest"
    );
    // The series repeats the check on every row with the costlier observables (every 1000
    // steps) and only there; at the settle's last step (a criterion check, so such a row) it
    // finds what the stage record found.
    let series = read_csv(&out.join("mu0.5-seed1/series.csv"));
    for row in &series {
        let detail = (row["step"] as u64).is_multiple_of(1000) && row["step"] > 0.0;
        assert_eq!(
            !row["stability_lambda_max"].is_nan(),
            detail,
            "at step {}",
            row["step"]
        );
        if detail {
            let failing = row["stability_failing_bulk"]
                + row["stability_failing_wall"]
                + row["stability_failing_edge"];
            assert_eq!(
                row["stability_failing_fraction"],
                failing / row["particles"]
            );
        }
    }
    let settle_end: u64 = m
        .stages
        .iter()
        .take_while(|s| s.name != "extract")
        .map(|s| s.steps)
        .sum();
    let row = series
        .iter()
        .find(|r| r["step"] as u64 == settle_end)
        .expect("a row at the settle's end");
    assert_eq!(row["stability_failing_bulk"], check.failing_bulk as f64);
    assert_eq!(row["stability_failing_wall"], check.failing_wall as f64);
    assert_eq!(row["stability_failing_edge"], check.failing_edge as f64);
    assert_eq!(row["stability_lambda_max"], worst.lambda);
    assert_eq!(row["stability_worst_z_d"], worst.position.z / 1e-3);

    // γ_t = γ_r = γ_n (the sensitivity variant that never settled): most bulk spheres fail,
    // and the run stops after its settle with the reason.
    let out = fresh_dir("stability-equal-dampings");
    let mut overrides = SMALL.to_vec();
    overrides.extend(["tangential_damping_ratio=1", "rolling_damping_ratio=1"]);
    let err = run_file(&scenario("quick.rhai"), env(&out, 2, &overrides)).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("bulk spheres") && text.contains("whole-sphere stability"),
        "{text}"
    );
    let m = Manifest::load(&out.join("mu0.5-seed1")).unwrap();
    assert!(matches!(m.status, Status::Failed(_)), "{:?}", m.status);
}
