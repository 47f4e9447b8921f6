//! A shearing box through a script: a loose gas of 300 spheres in a box periodic along x, y
//! and z, sheared along x up z under a pressure servo, then at a doubled rate (`set_shear`)
//! at a fixed extent. The files (series with its shear columns, a fields profile along the
//! gradient, snapshots) are the same bytes on 1 and 2 threads and after a kill and resume;
//! the box shrank to the pressure and kept its extent once fixed; and spheres crossed into
//! the rows above and below.

use crate::common::*;

const SHEAR: &str = r#"
let d = 1e-3;
let l = 8e-3;
let r = new_run("shear", #{ dt: 1e-5, seed: 5, gravity: 0.0 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.periodic(#{ x: [0.0, l], y: [0.0, l], z: [0.0, l] });
r.shear(#{ flow: "x", gradient: "z", rate: 20.0, pressure: 100.0, max_speed: 0.05 });
r.fill(#{ count: 300, diameter: #{ uniform: [0.9e-3, 1.1e-3] }, lo: [0.0, 0.0, 0.0], hi: [l, l, l] });
r.sample(#{ every_steps: 100 });
r.fields(#{ name: "profile", width: 0.6 * d, lo: [0.0, 0.0, 2.5e-3], hi: [l, l, 5.5e-3],
            cells: [1, 1, 12], every_steps: 100, window_steps: 500, stages: ["fast"] });
r.snapshots(#{ every: 0.01 });
r.checkpoints(#{ every_steps: 700 });
r.run_for(#{ name: "compress", time: 0.08 });
r.set_shear(#{ name: "faster", rate: 40.0, fixed_extent: true });
r.run_for(#{ name: "fast", time: 0.01 });
r.execute();
"#;

#[test]
fn a_shearing_box_is_the_same_on_any_thread_count_and_after_a_kill() {
    let script = fresh_dir("shear-script").join("script.rhai");
    std::fs::write(&script, SHEAR).unwrap();
    let one = fresh_dir("shear-1");
    let _ = run_file(&script, env(&one, 1, &[])).unwrap();
    let run = one.join("shear");
    let rows = read_csv(&run.join("series.csv"));
    let last = &rows[rows.len() - 1];
    let extent = |r: &std::collections::HashMap<String, f64>| r["box_extent_m"];
    // The servo shrank the box from 8 mm (φ ≈ 0.3) towards the packing at 100 Pa, and the
    // fixed stage kept the extent to the bit.
    let fixed: Vec<f64> = rows
        .iter()
        .filter(|r| r["stage"] == 2.0)
        .map(extent)
        .collect();
    assert!(fixed.len() >= 10);
    assert!(fixed.iter().all(|&e| e == fixed[0]), "{fixed:?}");
    assert!(fixed[0] < 7e-3, "the box did not shrink: {} m", fixed[0]);
    assert_eq!(last["shear_rate_1_s"], 40.0);
    assert!(last["normal_stress_Pa"] > 0.0 && last["contacts"] > 0.0);
    // Spheres went up and down through the gradient's wrap (unwrapped, into other rows).
    let snaps = unjam::io::vtk::read_pvd(&run.join("particles.pvd")).unwrap();
    assert!(snaps.len() > 5);
    let last_snap = unjam::io::vtk::read_points_vtu(&run.join(&snaps[snaps.len() - 1].1)).unwrap();
    let image = last_snap.array("image").unwrap();
    let rows_off = image.chunks(3).filter(|i| i[2] != 0.0).count();
    assert!(rows_off > 0, "no sphere left the box's row");
    let state = unjam::run::manifest::Manifest::load(&run).unwrap();
    assert!(state.state_hash.is_some());

    let two = fresh_dir("shear-2");
    let _ = run_file(&script, env(&two, 2, &[])).unwrap();
    assert_same_run(&run, &two.join("shear"), "2 threads");

    let cut = fresh_dir("shear-cut");
    let mut e = env(&cut, 2, &[]);
    e.abort_at_step = Some(8300);
    assert!(run_file(&script, e).is_err());
    let mut e = env(&cut, 1, &[]);
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    assert_same_run(
        &run,
        &cut.join("shear"),
        "killed in the fixed stage, resumed on 1 thread",
    );
}
