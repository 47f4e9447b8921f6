//! Size distributions through a script: a fill's `diameter` as a distribution, sizes in
//! their range with the asked mean, the reduced units on the mean diameter, the same run on
//! any thread count, and bad distributions refused at their line.

use crate::common::*;

const SCRIPT: &str = r#"
let r = new_run("poly", #{ dt: 5e-6, seed: 2 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.open_box(#{ width: 8e-3 });
r.fill(#{ count: 300, diameter: #{ uniform: [0.8e-3, 1.2e-3] } });
r.fill(#{ count: 100, diameter: #{ mixture: [0.6e-3, 1.2e-3], volume_fractions: [0.5, 0.5] },
          lo: [0.0, 0.0, 10e-3], hi: [8e-3, 8e-3, 16e-3], seed: 5 });
r.sample(#{ every: 1e-3 });
r.run_for(#{ time: 0.02 });
r.execute();
r.particles()
"#;

#[test]
fn a_fill_draws_its_diameters_from_its_distribution_and_reduced_units_use_the_mean() {
    let out = fresh_dir("sizes");
    let p = run_text(&out, SCRIPT, &[]).unwrap().cast::<rhai::Array>();
    assert_eq!(p.len(), 400);
    let d: Vec<f64> = p.iter().map(|s| 2.0 * float(s, "radius")).collect();
    let (uniform, mixture) = d.split_at(300);
    assert!(uniform.iter().all(|x| (0.8e-3..=1.2e-3).contains(x)));
    // Mean 1 mm; the sample's standard error is 1.15e-4/√300 = 6.7e-6 m: 3e-5 is 4.5 of them.
    let mean_u = uniform.iter().sum::<f64>() / 300.0;
    assert!((mean_u - 1e-3).abs() < 3e-5, "{mean_u}");
    // Equal volumes of 0.6 and 1.2 mm: 8 small for each large, so 89 and 11 of 100.
    let small = mixture
        .iter()
        .filter(|x| (**x - 0.6e-3).abs() < 1e-12)
        .count();
    assert_eq!(small, 89);
    // The manifest records the distribution and the number-mean diameter, and z_cm_d is
    // z_cm in units of the run's mean diameter.
    let m = unjam::run::manifest::Manifest::load(&out.join("poly")).unwrap();
    assert!(m.spec.fills[0].sizes.is_some());
    let mean_all = m.spec.mean_diameter().unwrap();
    let want = (uniform.iter().sum::<f64>() + mixture.iter().sum::<f64>()) / 400.0;
    assert!(
        (mean_all / want - 1.0).abs() < 1e-12,
        "{mean_all} vs {want}"
    );
    let rows = read_csv(&out.join("poly/series.csv"));
    let last = rows.last().unwrap();
    assert!((last["z_cm_d"] * mean_all / last["z_cm_m"] - 1.0).abs() < 1e-9);
}

#[test]
fn a_polydisperse_run_is_the_same_on_one_and_two_threads() {
    let hash = |threads: usize| {
        let out = fresh_dir(&format!("sizes-threads-{threads}"));
        let p = out.join("script.rhai");
        std::fs::write(&p, SCRIPT).unwrap();
        let _ = run_file(&p, env(&out, threads, &[])).unwrap();
        unjam::run::manifest::Manifest::load(&out.join("poly"))
            .unwrap()
            .state_hash
    };
    assert_eq!(hash(1), hash(2));
}

#[test]
fn a_bad_distribution_is_refused_at_its_line_naming_the_value() {
    let out = fresh_dir("sizes-bad");
    for (diameter, want) in [
        ("#{ uniform: [0.5e-3, 2e-3] }", "ratio of 4.000"),
        (
            "#{ mixture: [1e-3, 2e-3], number_fractions: [0.5, 0.6] }",
            "sum to 1.1",
        ),
        ("#{ gamma: [1e-3, 2.0] }", "unknown option `gamma`"),
        (
            "#{ uniform: [1e-3] }",
            "`diameter.uniform` must be [min, max (m)]",
        ),
        (
            "#{ normal: [1e-3, 1e-4], cut: [2e-3, 3e-3] }",
            "miss the distribution",
        ),
        (
            "#{ uniform: [1e-3, 1.2e-3], normal: [1e-3, 1e-4] }",
            "names one distribution",
        ),
    ] {
        let script = format!(
            "let r = new_run(\"x\");\nr.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 }});\nr.open_box(#{{ width: 8e-3 }});\nr.fill(#{{ count: 50, diameter: {diameter} }});\n"
        );
        let e = run_text(&out, &script, &[]).unwrap_err();
        assert!(e.message.contains(want), "{diameter}: {e}");
        assert_eq!(e.line, Some(4), "{e}");
    }
}
