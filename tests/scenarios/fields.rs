//! The `fields` output through a script: a pile poured into a box writes a profile along z
//! into `fields.csv` and a 3-D grid as VTI files with their collection; the files are the
//! same bytes on any thread count and after a kill in the middle of an averaging window
//! (the open window goes into the checkpoint); the grid's density integrates to the
//! spheres' mass; recording the contact forces for them changes no result; and `unjam plot` draws
//! the profile.

use unjam::io::vtk::{read_points_vtu, read_pvd};

use crate::common::*;

const PILE: &str = r#"
let d = 1e-3;
let r = new_run("pile", #{ dt: 1e-5, seed: 3 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.open_box(#{ width: 6.0 * d });
r.fill(#{ count: 150, diameter: d, lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.012] });
r.sample(#{ every: 5e-4 });
r.fields(#{ name: "profile", width: 0.5 * d, lo: [0.0, 0.0, -2e-3], hi: [6e-3, 6e-3, 0.014],
            cells: [1, 1, 64], every_steps: 100, window_steps: 700 });
r.fields(#{ name: "grid", kernel: "gaussian", width: 0.6 * d, lo: [-2e-3, -2e-3, -2e-3],
            hi: [8e-3, 8e-3, 0.014], cells: [20, 20, 32], every_steps: 500, window_steps: 1500 });
r.checkpoints(#{ every_steps: 500 });
r.run_for(#{ name: "pour", time: 0.05 });
r.run_for(#{ name: "rest", time: 0.01 });
r.execute();
"#;

#[test]
fn fields_are_the_same_on_any_thread_count_and_after_a_kill_inside_a_window() {
    let script = fresh_dir("fields-script").join("script.rhai");
    std::fs::write(&script, PILE).unwrap();
    let one = fresh_dir("fields-1");
    let _ = run_file(&script, env(&one, 1, &[])).unwrap();
    let run = one.join("pile");
    // 5000 steps of pour: 7 windows of 7 samples and one of 1 left at the stage's end; the
    // rest stage's 1000 steps: a window of 7, then the 3 left at its end.
    let rows = read_csv(&run.join("fields.csv"));
    let windows: Vec<f64> = {
        let mut s: Vec<f64> = rows.iter().map(|r| r["samples"]).collect();
        s.dedup_by(|a, b| a == b);
        s
    };
    assert_eq!(rows.len() % 64, 0);
    let per_window: Vec<f64> = rows.chunks(64).map(|c| c[0]["samples"]).collect();
    assert_eq!(
        per_window,
        [7.0, 7.0, 7.0, 7.0, 7.0, 7.0, 7.0, 1.0, 7.0, 3.0],
        "{windows:?}"
    );
    // The grid: 10 samples in the pour (windows of 3: three, and one of 1), 2 in the rest.
    let grids = read_pvd(&run.join("fields_grid.pvd")).unwrap();
    assert_eq!(grids.len(), 5, "{grids:?}");
    let g = read_points_vtu(&run.join(&grids[4].1)).unwrap();
    let rho = g.array("density").unwrap();
    assert_eq!(rho.len(), 20 * 20 * 32);
    // Every sphere's kernel lies in the grid: its density integrates to the spheres' mass.
    let cell = (10e-3 / 20.0) * (10e-3 / 20.0) * (16e-3 / 32.0);
    let mass = 150.0 * 2500.0 * std::f64::consts::PI / 6.0 * 1e-9;
    let m = rho.iter().sum::<f64>() * cell;
    assert!((m / mass - 1.0).abs() < 1e-3, "{m} of {mass} kg");
    let stress = g.array("stress").unwrap();
    assert_eq!(stress.len(), 9 * rho.len());

    let cut = fresh_dir("fields-cut");
    let mut e = env(&cut, 2, &[]);
    // Killed at step 1250: the profile's window holds 2 samples of 7, the grid's 1 of 3.
    e.abort_at_step = Some(1250);
    assert!(run_file(&script, e).is_err());
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    assert_same_run(
        &run,
        &cut.join("pile"),
        "2 threads, killed inside a window and resumed",
    );

    // Sampling changes nothing: the same pile without its fields ends in the same state.
    let plain: String = PILE
        .lines()
        .filter(|l| {
            !l.contains("r.fields(")
                && !l.trim_start().starts_with("cells:")
                && !l.trim_start().starts_with("hi:")
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(!plain.contains("fields"), "{plain}");
    let bare = fresh_dir("fields-none");
    let _ = run_text(&bare, &plain, &[]).unwrap();
    let a = unjam::run::manifest::Manifest::load(&run).unwrap();
    let b = unjam::run::manifest::Manifest::load(&bare.join("pile")).unwrap();
    assert_eq!(
        a.state_hash, b.state_hash,
        "the fields changed the trajectory"
    );

    let (code, out, err) = unjam(
        &[
            "plot",
            run.to_str().unwrap(),
            "--fields",
            "profile",
            "--y",
            "pressure_star",
        ],
        &one,
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(
        run.join("fields_profile_pressure_star.png").exists(),
        "{out}"
    );
}

#[test]
fn a_mesh_floor_enters_the_contact_stress_as_a_plane_does() {
    // A pile at rest on a floor in a box periodic in x and y, the floor a 72-triangle mesh
    // or the plane z = 0. At rest the box-averaged contact stress satisfies the virial
    // theorem, V σᶜ_zz = g Σ m z, only if the floor's contacts enter with their force and
    // their branch to the contact point (half the total is theirs: the pile is four layers
    // deep; without their branch the ratio is 0.74). Bar 2 %: the pile's residual motion
    // after 0.3 s (measured 1e-5 on the mesh, 1e-4 on the plane).
    let dir = fresh_dir("fields-mesh");
    unjam::io::stl::write_triangles(&dir.join("floor.stl"), &floor_cells_mm()).unwrap();
    let run = |name: &str, floor: &str| {
        let text = format!(
            r#"let r = new_run("{name}", #{{ dt: 1e-5, seed: 2 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 }});
r.periodic(#{{ x: [0.0, 0.006], y: [0.0, 0.006] }});
{floor}
r.fill(#{{ count: 150, diameter: 0.001, lo: [0.0, 0.0, 0.0], hi: [0.006, 0.006, 0.012] }});
r.fields(#{{ name: "box", width: 0.0005, lo: [0.0, 0.0, -0.001], hi: [0.006, 0.006, 0.014],
            cells: [1, 1, 1], every: 1e-3, window: 0.01, stages: ["rest"] }});
r.run_for(#{{ name: "settle", time: 0.3 }});
r.run_for(#{{ name: "rest", time: 0.01 }});
r.execute();
r.particles()
"#
        );
        let parts = run_text(&dir, &text, &[]).unwrap().cast::<rhai::Array>();
        let mass = 2500.0 * std::f64::consts::PI / 6.0 * 1e-9;
        let moment: f64 = parts
            .iter()
            .map(|p| {
                let m = p.clone_cast::<rhai::Map>();
                mass * unjam::scenario::options::to_vec3(&m["position"]).unwrap().z
            })
            .sum();
        let rows = read_csv(&dir.join(name).join("fields.csv"));
        let volume = 36e-6 * 15e-3;
        (rows[0]["contact_zz"] * volume, 9.81 * moment)
    };
    for (name, floor) in [
        ("mesh", r#"r.mesh(#{ file: "floor.stl", scale: 0.001 });"#),
        (
            "plane",
            r#"r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });"#,
        ),
    ] {
        let (virial, weight_moment) = run(name, floor);
        assert!(
            (virial / weight_moment - 1.0).abs() < 0.02,
            "{name}: V σ_zz = {virial} against g Σ m z = {weight_moment}"
        );
    }
}
