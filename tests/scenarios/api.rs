//! The script API: parameters and `--set`, criteria that stop a stage, clear errors.

use crate::common::*;

#[test]
fn set_overrides_a_declared_parameter_with_type_coercion() {
    let out = fresh_dir("param");
    let script = r#"let x = param("x", 1.5); let v = param("v", [0.2, 0.9]); let s = param("s", "paper"); #{ x: x, n: v.len(), v0: v[0], s: s }"#;
    let d = run_text(&out, script, &[]).unwrap();
    assert_eq!(float(&d, "x"), 1.5);
    assert_eq!(float(&d, "n"), 2.0);
    // An integer where a float is expected is accepted; a scalar for an array default
    // becomes a one-element array (one point of a sweep per process); a bare word is a string.
    let d = run_text(&out, script, &["x=3", "v=0.5", "s=quick"]).unwrap();
    assert_eq!(float(&d, "x"), 3.0);
    assert_eq!(float(&d, "n"), 1.0);
    assert_eq!(float(&d, "v0"), 0.5);
    let m = d.cast::<rhai::Map>();
    assert_eq!(m["s"].to_string(), "quick");
}

#[test]
fn set_of_an_undeclared_or_mistyped_parameter_is_an_error() {
    let out = fresh_dir("param-bad");
    let e = run_text(&out, r#"let x = param("x", 1.5); x"#, &["y=2"]).unwrap_err();
    assert!(
        e.message.contains("--set y") && e.message.contains("declared: x"),
        "{e}"
    );
    let e = run_text(&out, r#"let x = param("x", 1.5); x"#, &["x=\"a\""]).unwrap_err();
    assert!(
        e.message.contains("expected f64") || e.message.contains("expected"),
        "{e}"
    );
    assert_eq!(e.line, Some(1), "{e}");
}

#[test]
fn a_criterion_stops_its_stage_at_the_first_check_where_it_holds() {
    let out = fresh_dir("criterion");
    // Checked every 100 steps (1 ms); true from t ≥ 5 ms: the stage runs exactly 500 steps.
    let script = format!(
        "{TINY_BOX}
        r.run_until(#{{ name: \"wait\", criterion: |o| o.time >= 0.005 - 1e-12, check_every_steps: 100, max_time: 1.0 }});
        r.run_until(#{{ name: \"never\", criterion: |o| o.particles > 1000, check_every: 1e-3, max_time: 0.002 }});
        let s = r.execute();
        #{{ wait: s.stages[0].steps, wait_ok: s.stages[0].converged, never: s.stages[1].steps, never_ok: s.stages[1].converged }}"
    );
    let d = run_text(&out, &script, &[]).unwrap();
    let m = d.cast::<rhai::Map>();
    assert_eq!(m["wait"].as_int().unwrap(), 500);
    assert!(m["wait_ok"].as_bool().unwrap());
    // Not met: stops at max_time = 2 ms = 200 steps, and says so.
    assert_eq!(m["never"].as_int().unwrap(), 200);
    assert!(!m["never_ok"].as_bool().unwrap());
}

#[test]
fn criteria_see_the_observables_and_the_previous_check() {
    let out = fresh_dir("criterion-obs");
    // The column falls from rest: kinetic energy rises between the first checks, so "still
    // falling" cannot hold at the second check; previous is () at the first.
    let script = format!(
        "{TINY_BOX}
        r.run_until(#{{ criterion: |o| if o.previous == () {{ false }} else {{ o.kinetic_energy > o.previous.kinetic_energy && o.z_cm > 0.0 && o.n_k >= 0 && o.coordination >= 0.0 && o.max_speed > 0.0 }}, check_every_steps: 100, max_time: 0.05 }});
        r.execute().stages[0].steps"
    );
    let d = run_text(&out, &script, &[]).unwrap();
    assert_eq!(
        d.as_int().unwrap(),
        200,
        "second check, energy rising during the fall"
    );
}

#[test]
fn bad_values_name_the_line_and_the_value() {
    let out = fresh_dir("bad-values");
    let material =
        "r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });";
    // (line 3 of the script, what the error must say)
    let cases = [
        (
            "r.fill(#{ count: 10, diameter: -1e-3 });",
            "`diameter` = -0.001 m must be positive",
        ),
        (
            "r.fill(#{ count: 100000, diameter: 1e-3, lo: [0,0,0], hi: [6e-3, 6e-3, 6e-3] });",
            "random addition jams near 0.38",
        ),
        (
            "r.fill(#{ count: 10, diametre: 1e-3 });",
            "unknown option `diametre`",
        ),
        (
            "r.fill(#{ count: \"ten\", diameter: 1e-3 });",
            "`count` must be a non-negative integer",
        ),
        (
            "r.extract(#{ every: 0.02, count: 3, below_fraction: 1.5, duration: 1.0 });",
            "`below_fraction` = 1.5 must lie in (0, 1]",
        ),
        ("r.frobnicate(1);", "Function not found: frobnicate"),
        (
            "r.sample(#{ every: 1e-3, chains: \"longest\" });",
            "`chains` = \"longest\": use \"paper\"",
        ),
        (
            "r.sphere(#{ position: [0, 0], diameter: 1e-3 });",
            "`position` must be an array of three numbers",
        ),
    ];
    for (line, want) in cases {
        let script = format!("let r = new_run(\"x\");\n{material}\n{line}\n");
        let e = run_text(&out, &script, &[]).unwrap_err();
        assert!(e.message.contains(want), "{line}: got `{e}`");
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.column.is_some(), "{e}");
    }
    // μ < 0 and e outside (0, 1] at the material line itself.
    for (bad, want) in [
        ("friction: -0.1", "`friction` = -0.1 must be ≥ 0"),
        (
            "friction: 0.5, rolling_friction: -1",
            "`rolling_friction` = -1 must be ≥ 0",
        ),
    ] {
        let script = format!(
            "let r = new_run(\"x\");\nr.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, {bad} }});\n"
        );
        let e = run_text(&out, &script, &[]).unwrap_err();
        assert!(e.message.contains(want), "{bad}: got `{e}`");
        assert_eq!(e.line, Some(2), "{e}");
    }
    let e = run_text(&out, "let r = new_run(\"x\");\nr.material(#{ density: 2500.0, collision_time: 5e-4, restitution: 1.5, friction: 0.5 });\n", &[]).unwrap_err();
    assert!(
        e.message.contains("`restitution` = 1.5 must lie in (0, 1]"),
        "{e}"
    );
}

#[test]
fn a_time_step_above_the_stability_limit_is_refused_before_anything_is_written() {
    let out = fresh_dir("dt");
    let script = format!(
        "{}\nr.run_for(#{{ time: 0.01 }});\nr.execute();",
        TINY_BOX.replace("dt: 1e-5", "dt: 3e-5")
    );
    let e = run_text(&out, &script, &[]).unwrap_err();
    assert!(e.message.contains("above the stability limit 1.955"), "{e}");
    assert!(
        e.message.contains("rolling"),
        "names the stiffest mode: {e}"
    );
    assert!(
        !out.join("tiny").exists(),
        "no run folder for a refused run"
    );
}

#[test]
fn a_syntax_error_has_its_place() {
    let out = fresh_dir("syntax");
    let e = run_text(&out, "let x = 1;\nlet y = (x + ;\n", &[]).unwrap_err();
    assert_eq!(e.line, Some(2), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}:2:", out.join("script.rhai").display())),
        "{e}"
    );
}

#[test]
fn both_chain_criteria_find_chains_in_a_settled_column() {
    // 60 spheres poured for 0.06 s: a few layers at rest under gravity carry chains by both
    // criteria; the criterion is recorded in the plan.
    for criterion in ["paper", "paper_particle_mean", "peters"] {
        let out = fresh_dir(&format!("chains-{criterion}"));
        let script = format!(
            "{TINY_BOX}
            r.sample(#{{ every: 0.01, chains: \"{criterion}\" }});
            r.run_for(#{{ time: 0.06 }});
            r.execute();"
        );
        let _ = run_text(&out, &script, &[]).unwrap_or_else(|e| panic!("{e}"));
        let series = read_csv(&out.join("tiny/series.csv"));
        let last = series.last().unwrap();
        assert!(last["chains"] > 0.0, "{criterion}: no chain at the end");
        assert!(last["chain_mean_length"] >= 3.0, "{criterion}");
        let manifest = std::fs::read_to_string(out.join("tiny/manifest.ron")).unwrap();
        let want = match criterion {
            "paper" => "Paper",
            "paper_particle_mean" => "PaperParticleMean",
            _ => "Peters",
        };
        assert!(manifest.contains(&format!("chains: {want}")), "{criterion}");
    }
}

#[test]
fn a_misspelt_observable_in_a_criterion_is_an_error_naming_it() {
    // `o.kinetic_enrgy` must not read as `()` (which compares false, so the stage would run
    // to max_time and the run would go on as if nothing were wrong).
    let out = fresh_dir("criterion-misspelt");
    let script = format!(
        "{TINY_BOX}\nr.run_until(#{{ name: \"pour\", criterion: |o| o.kinetic_enrgy < 1.0, check_every: 0.001, max_time: 0.01 }});\nr.execute()"
    );
    let e = run_text(&out, &script, &[]).unwrap_err();
    assert!(e.message.contains("`kinetic_enrgy`"), "{e}");
    assert!(
        e.message.contains("kinetic_energy") && e.message.contains("previous"),
        "the error lists what a criterion can read: {e}"
    );
    // The line of the criterion itself is named.
    let line = script
        .lines()
        .position(|l| l.contains("kinetic_enrgy"))
        .unwrap()
        + 1;
    assert!(e.message.contains(&format!("line {line},")), "{e}");
    // A criterion that returns no boolean is an error too.
    let out = fresh_dir("criterion-not-bool");
    let script = format!(
        "{TINY_BOX}\nr.run_until(#{{ name: \"pour\", criterion: |o| o.kinetic_energy, check_every: 0.001, max_time: 0.01 }});\nr.execute()"
    );
    let e = run_text(&out, &script, &[]).unwrap_err();
    assert!(e.message.contains("must return true or false"), "{e}");
}

#[test]
fn a_two_component_gravity_is_named_as_a_wrong_vector() {
    let out = fresh_dir("gravity-2d");
    let e = run_text(
        &out,
        r#"let r = new_run("g", #{ gravity: [0, -9.81] });"#,
        &[],
    )
    .unwrap_err();
    assert!(
        e.message
            .contains("`gravity` must be an array of three numbers"),
        "{e}"
    );
    assert_eq!(e.line, Some(1), "{e}");
    // A number is the size of g along −z, and three numbers are the vector.
    for ok in ["9.81", "[0.0, 0.0, -9.81]"] {
        let script = format!(r#"let r = new_run("g", #{{ gravity: {ok} }}); 1"#);
        let _ = run_text(&out, &script, &[]).unwrap_or_else(|e| panic!("{ok}: {e}"));
    }
}

#[test]
fn series_csv_records_the_load_on_every_wall() {
    // 60 spheres poured into an open box (five walls) for 0.3 s: at the end the walls carry
    // the spheres' weight. A single row still rings at the contact frequency (a few 0.1 %,
    // tests/validation/wall_loads.rs), so the mean over the last 0.05 s is compared, to 2 %.
    let out = fresh_dir("wall-loads");
    let script = format!(
        "{TINY_BOX}\nr.sample(#{{ every: 1e-4 }});\nr.run_for(#{{ time: 0.3 }});\nr.execute();"
    );
    let _ = run_text(&out, &script, &[]).unwrap();
    let rows = read_csv(&out.join("tiny/series.csv"));
    for k in 1..=5 {
        for c in ["fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"] {
            assert!(rows[0].contains_key(&format!("wall{k}_{c}")), "wall{k}_{c}");
        }
    }
    assert!(!rows[0].contains_key("wall6_fz_N"));
    let weight = tiny_box_weight();
    let last = &rows[rows.len() - 500..];
    let mean: f64 = last
        .iter()
        .map(|r| (1..=5).map(|k| r[&format!("wall{k}_fz_N")]).sum::<f64>())
        .sum::<f64>()
        / last.len() as f64;
    assert!((mean + weight).abs() < 0.02 * weight, "{mean} vs −{weight}");
}

#[test]
fn a_criterion_can_read_the_load_on_a_wall() {
    // Stop the pour when the floor carries half the spheres' weight: the spheres start
    // 0.5–3.5 mm up and reach the floor within ≈ 30 ms, so the stage ends well before its
    // 0.3 s limit, at a check where the floor's fz (force on the floor, N) is below −W/2.
    let out = fresh_dir("wall-criterion");
    let weight = tiny_box_weight();
    let script = format!(
        "{TINY_BOX}\nr.sample(#{{ every: 1e-3 }});\nr.run_until(#{{ name: \"pour\", criterion: |o| o.walls.len() == 5 && o.walls[0].fz < -0.5 * {weight}, check_every: 1e-3, max_time: 0.3 }});\nr.execute();"
    );
    let _ = run_text(&out, &script, &[]).unwrap();
    let m = unjam::run::manifest::Manifest::load(&out.join("tiny")).unwrap();
    let pour = &m.stages[0];
    assert_eq!(pour.converged, Some(true), "{pour:?}");
    let end = pour.start_time + pour.duration;
    assert!(end > 0.005 && end < 0.1, "ended at {end} s");
    let rows = read_csv(&out.join("tiny/series.csv"));
    let last = rows.last().unwrap();
    assert!(last["wall1_fz_N"] < -0.5 * weight, "{}", last["wall1_fz_N"]);
}
