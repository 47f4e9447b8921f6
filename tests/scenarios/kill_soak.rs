//! Kills survived: a run killed again and again at random moments (SIGKILL and SIGTERM, during
//! the pour, the settle, extraction events, snapshot and checkpoint writes) and resumed each
//! time on another thread count ends bit-identical to an uninterrupted run, and every file it
//! leaves is readable after every kill. `UNJAM_SOAK_KILLS` sets the number of kills (8 in
//! the suite; `UNJAM_SOAK_KILLS=20 cargo test --release kill_soak` for the long soak).

use std::process::{Child, Command};
use std::time::{Duration, Instant};

use crate::common::*;

/// The `--set` values of these runs.
fn sets() -> [&'static str; 8] {
    tiny_quick("snapshot_every=0.01")
}

fn start(dir: &std::path::Path, resume: bool, threads: usize) -> Child {
    let quick = scenario("quick.rhai");
    let mut args: Vec<String> = if resume {
        vec!["--resume".into(), "out".into()]
    } else {
        let mut a = vec![
            quick.to_string_lossy().into_owned(),
            "--out".into(),
            "out".into(),
        ];
        for s in sets() {
            a.extend(["--set".into(), s.into()]);
        }
        a
    };
    args.extend(["-q".into(), "--threads".into(), threads.to_string()]);
    Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args(&args)
        .current_dir(dir)
        .spawn()
        .unwrap()
}

/// Every file of the run folder is readable: the manifest parses, each CSV has its header and
/// whole lines only, every snapshot the collections list exists.
fn check_readable(run: &std::path::Path) {
    if !run.join("manifest.ron").exists() {
        return;
    }
    unjam::run::manifest::Manifest::load(run).unwrap();
    for csv in ["series.csv", "distributions.csv", "removals.csv"] {
        let p = run.join(csv);
        if let Ok(text) = std::fs::read_to_string(&p) {
            assert!(
                text.is_empty() || text.ends_with('\n'),
                "{csv} ends in a partial line"
            );
            let mut lines = text.lines();
            let header = lines.next().unwrap_or("");
            let n = header.split(',').count();
            for l in lines {
                assert_eq!(
                    l.split(',').count(),
                    n,
                    "{csv}: a line of another width: {l}"
                );
            }
        }
    }
    for pvd in ["particles.pvd", "contacts.pvd"] {
        if run.join(pvd).exists() {
            for (_, f) in unjam::io::vtk::read_pvd(&run.join(pvd)).unwrap() {
                assert!(run.join(&f).exists(), "{pvd} lists the missing {f}");
            }
        }
    }
}

#[test]
fn kill_soak_resumed_runs_end_bit_identical() {
    let kills: usize = std::env::var("UNJAM_SOAK_KILLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(8);
    let whole = fresh_dir("soak-whole");
    let _ = run_file(&scenario("quick.rhai"), env(&whole, 2, &sets())).unwrap();
    let reference = whole.join("mu0.5-seed1");
    // An uninterrupted run's wall time sets the range of the kill moments.
    let dir = fresh_dir("soak-cut");
    let t0 = Instant::now();
    let mut probe = start(&dir, false, 2);
    assert!(probe.wait().unwrap().success());
    let span = t0.elapsed().as_secs_f64();
    std::fs::remove_dir_all(dir.join("out")).unwrap();
    // A small deterministic generator for the moments (xorshift).
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut done, mut killed, mut resume, mut starts) = (false, 0, false, 0);
    while !done {
        starts += 1;
        assert!(
            starts <= 3 * kills + 3,
            "a process that fails by itself is not resumed forever"
        );
        let threads = 1 + (killed % 2);
        let mut child = start(&dir, resume, threads);
        if killed < kills {
            // 2–12 % of an uninterrupted run after the start: the set-up, the pour, the
            // settle, extraction events, snapshot and checkpoint writes all get hit, and the
            // run still needs many resumes to finish.
            std::thread::sleep(Duration::from_secs_f64((0.02 + 0.1 * next()) * span));
            if child.try_wait().unwrap().is_none() {
                if killed % 3 == 2 {
                    let _ = Command::new("kill")
                        .args(["-TERM", &child.id().to_string()])
                        .status();
                } else {
                    child.kill().unwrap();
                }
                killed += 1;
            }
            done = child.wait().unwrap().success();
        } else {
            assert!(child.wait().unwrap().success(), "the last resume finishes");
            done = true;
        }
        check_readable(&dir.join("out/mu0.5-seed1"));
        resume = dir.join("out/session.ron").exists();
    }
    let run = dir.join("out/mu0.5-seed1");
    let resumed = unjam::run::manifest::Manifest::load(&run).unwrap().resumed;
    assert_same_run(
        &reference,
        &run,
        &format!("after {killed} kills and {resumed} resumes"),
    );
    eprintln!("kill soak: {killed} kills, resumed {resumed} times, bit-identical");
}
