//! A run killed after a checkpoint and resumed gives bit-identical results: the same final
//! state hash, the same time series and extraction log, the same snapshots — also when the
//! resumed part runs on another number of threads.

use crate::common::*;
use unjam::run::manifest::{Manifest, Status};

/// The quick scenario at a tiny scale, with checkpoints every 2 ms.
fn tiny() -> [&'static str; 8] {
    tiny_quick("snapshot_every=0.02")
}

fn files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["", "snapshots"] {
        let mut names: Vec<_> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .map(|e| e.path())
            .collect();
        names.sort();
        for p in names {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if name != "manifest.ron" {
                out.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    out
}

#[test]
fn killed_and_resumed_run_is_bit_identical() {
    let quick = scenario("quick.rhai");
    let whole = fresh_dir("resume-whole");
    let _ = run_file(&quick, env(&whole, 2, &tiny())).unwrap();
    let a = Manifest::load(&whole.join("mu0.5-seed1")).unwrap();
    assert_eq!(a.status, Status::Finished);
    // The kill comes during extraction (pour ≤ 5000 + settle ≤ 2000 steps), between two
    // checkpoints, after rows were appended past the last one.
    let kill = a.steps - 2300;
    let cut = fresh_dir("resume-cut");
    let mut e = env(&cut, 1, &tiny());
    e.abort_at_step = Some(kill);
    let err = run_file(&quick, e).unwrap_err();
    assert!(err.message.contains("aborted"), "{err}");
    let m = Manifest::load(&cut.join("mu0.5-seed1")).unwrap();
    assert_eq!(
        m.status,
        Status::Running,
        "a killed run says it is still running"
    );
    assert!(
        m.steps < kill && m.steps > 0,
        "the manifest says where the last checkpoint was"
    );
    let mut e = env(&cut, 3, &tiny());
    e.resume = true;
    let _ = run_file(&quick, e).unwrap();
    let b = Manifest::load(&cut.join("mu0.5-seed1")).unwrap();
    assert_eq!(b.status, Status::Finished);
    assert_eq!(b.resumed, 1);
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.state_hash, b.state_hash);
    assert!(a.state_hash.is_some());
    let (fa, fb) = (
        files(&whole.join("mu0.5-seed1")),
        files(&cut.join("mu0.5-seed1")),
    );
    assert_eq!(
        fa.iter().map(|f| &f.0).collect::<Vec<_>>(),
        fb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x.1 == y.1, "{} differs after resume", x.0);
    }
    // Resuming a finished run does nothing and keeps it.
    let mut e = env(&cut, 2, &tiny());
    e.resume = true;
    let _ = run_file(&quick, e).unwrap();
    assert_eq!(Manifest::load(&cut.join("mu0.5-seed1")).unwrap(), b);
}

#[test]
fn a_second_run_into_the_same_folder_is_refused() {
    let out = fresh_dir("twice");
    let script = format!("{TINY_BOX}\nr.run_for(#{{ steps: 10 }});\nr.execute();");
    let _ = run_text(&out, &script, &[]).unwrap();
    let before = std::fs::read(out.join("tiny/manifest.ron")).unwrap();
    let e = run_text(&out, &script, &[]).unwrap_err();
    assert!(
        e.message.contains("exists already") && e.message.contains("--resume"),
        "{e}"
    );
    assert_eq!(
        std::fs::read(out.join("tiny/manifest.ron")).unwrap(),
        before,
        "untouched"
    );
}

#[test]
fn resuming_with_other_parameters_is_refused() {
    let quick = scenario("quick.rhai");
    let out = fresh_dir("resume-changed");
    let mut e = env(&out, 2, &tiny());
    e.abort_at_step = Some(3000);
    run_file(&quick, e).unwrap_err();
    let mut changed: Vec<&str> = tiny().to_vec();
    changed[1] = "mu=[0.5]";
    changed.push("extract_count=3");
    let mut e = env(&out, 2, &changed);
    e.resume = true;
    let err = run_file(&quick, e).unwrap_err();
    assert!(err.message.contains("different run"), "{err}");
}

#[test]
fn a_blow_up_marks_the_run_failed_with_the_reason() {
    let out = fresh_dir("blowup");
    // Two spheres closing at 40 m/s: the overlap passes 25 % of R within a step or two.
    let script = r#"
        let r = new_run("crash", #{ dt: 1e-5, gravity: 0.0 });
        r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
        r.sphere(#{ position: [0.0, 0.0, 0.0], velocity: [20.0, 0.0, 0.0], diameter: 1e-3 });
        r.sphere(#{ position: [1.2e-3, 0.0, 0.0], velocity: [-20.0, 0.0, 0.0], diameter: 1e-3 });
        r.snapshots(#{ every_steps: 1000 });
        r.run_for(#{ time: 0.001 });
        r.execute()
    "#;
    let e = run_text(&out, script, &[]).unwrap_err();
    assert!(e.message.contains("run `crash` failed at t ="), "{e}");
    assert!(e.message.contains("overlap"), "{e}");
    assert_eq!(e.line, Some(8), "{e}");
    let m = Manifest::load(&out.join("crash")).unwrap();
    match m.status {
        Status::Failed(why) => assert!(why.contains("overlap"), "{why}"),
        s => panic!("status {s:?}"),
    }
    assert_eq!(m.state_hash, None);
}
