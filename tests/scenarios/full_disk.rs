//! A full disk: a run whose output folder fills up stops with a clear error (exit code 5, no
//! panic), its last good checkpoint survives, and once there is space again `--resume`
//! finishes it bit-identical to a run that never ran out. The disk is a small tmpfs mounted for
//! the test (the suite runs as root on its machines); where mounting is not allowed the test
//! says so and checks nothing.

use std::process::Command;

use crate::common::*;

/// The `--set` values of these runs.
fn sets() -> [&'static str; 8] {
    tiny_quick("snapshot_every=0.002")
}

struct Mount(std::path::PathBuf);

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_stops_the_run_cleanly_and_resume_finishes_it() {
    let whole = fresh_dir("full-whole");
    let _ = run_file(&scenario("quick.rhai"), env(&whole, 2, &sets())).unwrap();
    let reference = whole.join("mu0.5-seed1");

    let disk = fresh_dir("full-disk");
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
        .arg(&disk)
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("full-disk test: cannot mount a tmpfs here; nothing checked");
        return;
    }
    let _mount = Mount(disk.clone());
    let quick = scenario("quick.rhai");
    let mut args = vec![quick.to_str().unwrap(), "-q", "--out", "out"];
    for s in &sets() {
        args.extend(["--set", s]);
    }
    let (code, _, err) = unjam(&args, &disk);
    assert_eq!(code, 5, "a full disk is a file error: {err}");
    assert!(
        err.contains("No space left") || err.contains("space"),
        "the error says what happened: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let run = disk.join("out/mu0.5-seed1");
    assert!(
        run.join("checkpoint.bin").exists(),
        "the last checkpoint survives"
    );
    // Space again: the same folder, a larger disk.
    let grown = Command::new("mount")
        .args(["-o", "remount,size=64m"])
        .arg(&disk)
        .status()
        .unwrap();
    assert!(grown.success());
    let (code, _, err) = unjam(&["--resume", "out", "-q"], &disk);
    assert_eq!(code, 0, "{err}");
    assert_same_run(&reference, &run, "after a full disk and a resume");
}
