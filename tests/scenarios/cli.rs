//! The `unjam` command: one clear error line and a non-zero exit for bad input, nothing
//! half-written; `--set` and `--resume` through the command line.

use crate::common::*;

#[test]
fn bad_input_gives_one_error_line_and_a_non_zero_exit() {
    let dir = fresh_dir("cli-bad");
    std::fs::write(dir.join("syntax.rhai"), "let a = 1;\nlet b = a +* 2;\n").unwrap();
    std::fs::write(
        dir.join("radius.rhai"),
        "let r = new_run(\"x\");\nr.sphere(#{ position: [0, 0, 0], diameter: -1.0 });\n",
    )
    .unwrap();
    std::fs::write(dir.join("empty.rhai"), "// nothing yet\n\n").unwrap();
    for (script, want) in [
        ("syntax.rhai", "syntax.rhai:2:"),
        ("empty.rhai", "empty.rhai: the script is empty"),
        (
            "radius.rhai",
            "radius.rhai:2:3: sphere: `diameter` = -1 m must be positive",
        ),
        ("missing.rhai", "missing.rhai: No such file"),
    ] {
        let (code, _, err) = unjam(&[script, "-q"], &dir);
        assert_eq!(code, 1, "{script}: {err}");
        let line = err
            .lines()
            .find(|l| l.starts_with("error:"))
            .unwrap_or_else(|| panic!("{err}"));
        assert!(line.contains(want), "{script}: {line}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Nothing left behind by a script that failed before its first run.
    assert!(
        !dir.join("runs").exists() || std::fs::read_dir(dir.join("runs")).unwrap().count() == 0
    );
}

#[test]
fn an_unwritable_or_used_output_folder_is_refused() {
    let dir = fresh_dir("cli-out");
    let script = format!("{TINY_BOX}\nr.run_for(#{{ steps: 5 }});\nr.execute();");
    std::fs::write(dir.join("s.rhai"), &script).unwrap();
    std::fs::write(dir.join("a-file"), "x").unwrap();
    let (code, _, err) = unjam(&["s.rhai", "--out", "a-file/sub", "-q"], &dir);
    assert_eq!(code, 1);
    assert!(
        err.contains("a-file/sub") && err.contains("cannot create the output folder"),
        "{err}"
    );
    let (code, _, err) = unjam(&["s.rhai", "--out", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = unjam(&["s.rhai", "--out", "o", "-q"], &dir);
    assert_eq!(code, 1);
    assert!(
        err.contains("not empty") && err.contains("--resume o"),
        "{err}"
    );
    // Without --out the default folder gets a fresh suffix instead.
    assert_eq!(unjam(&["s.rhai", "-q"], &dir).0, 0);
    assert_eq!(unjam(&["s.rhai", "-q"], &dir).0, 0);
    assert!(
        dir.join("runs/s/tiny/manifest.ron").exists()
            && dir.join("runs/s-2/tiny/manifest.ron").exists()
    );
}

#[test]
fn set_and_resume_through_the_command_line() {
    let dir = fresh_dir("cli-set");
    let script = format!(
        "let n = param(\"steps\", 5);\n{TINY_BOX}\nr.run_for(#{{ steps: n }});\nlet s = r.execute();\nprint(`steps=${{s.steps}}`);"
    );
    std::fs::write(dir.join("s.rhai"), &script).unwrap();
    let (code, out, err) = unjam(&["s.rhai", "--set", "steps=7", "--out", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("steps=7"), "{out}");
    let (code, _, err) = unjam(&["s.rhai", "--set", "stpes=7", "--out", "o2", "-q"], &dir);
    assert_eq!(code, 1);
    assert!(
        err.contains("--set stpes") && err.contains("declared: steps"),
        "{err}"
    );
    // --resume of a finished folder re-runs the recorded script and overrides and skips it.
    let (code, out, err) = unjam(&["--resume", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("steps=7"), "{out}");
    let (code, _, err) = unjam(&["--resume", "o", "--set", "steps=3"], &dir);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn bench_times_each_variant_and_prints_the_stage_profile() {
    // 200 spheres (settled once into the test's own cache), 20 steps on one thread, both
    // executors: one summary line and one profile column per variant.
    let dir = fresh_dir("cli-bench");
    let cache = dir.join("cache");
    let args = [
        "bench",
        "--particles",
        "200",
        "--steps",
        "20",
        "--threads",
        "1",
        "--variants",
        "single,multi+skin=0.2",
        "--cache",
        cache.to_str().unwrap(),
    ];
    let (code, out, err) = unjam(&args, &dir);
    assert_eq!(code, 0, "{err}");
    assert!(cache.join("packing-200-mu0.5.bin").exists());
    for label in ["single+skin=0.1", "multi+skin=0.2"] {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .unwrap_or_else(|| panic!("no summary for {label}:\n{out}"));
        let pps: f64 = line
            .split(',')
            .find(|f| f.contains("M particle-steps/s"))
            .and_then(|f| f.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{line}"));
        assert!(pps > 0.0, "{line}");
    }
    for stage in [
        "neighbour search",
        "contact forces",
        "kick+drift",
        "observables",
    ] {
        let row = out.lines().find(|l| l.trim_start().starts_with(stage));
        assert!(
            row.is_some_and(|r| r.matches('%').count() == 2),
            "{stage}:\n{out}"
        );
    }
    let (code, _, err) = unjam(&["bench", "--variants", "fastest"], &dir);
    assert_eq!(code, 1);
    assert!(err.contains("unknown variant `fastest`"), "{err}");
}

#[test]
fn exit_codes_say_what_failed_and_module_errors_name_the_module() {
    let dir = fresh_dir("cli-codes");
    // A time step above the stability limit: exit code 3.
    let tiny = TINY_BOX.replace("dt: 1e-5", "dt: 1e-3");
    std::fs::write(
        dir.join("dt.rhai"),
        format!("{tiny}\nr.run_for(#{{ time: 0.01 }});\nr.execute();\n"),
    )
    .unwrap();
    let (code, _, err) = unjam(&["dt.rhai", "-q"], &dir);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("stability limit"), "{err}");
    // An error inside a function of an imported module names the module's file and line.
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(
        dir.join("lib/m.rhai"),
        "fn bad() {\n    let r = new_run(\"x\");\n    r.sphere(#{ position: [0, 0, 0], diameter: -1.0 });\n}\n",
    )
    .unwrap();
    std::fs::write(dir.join("main.rhai"), "import \"lib/m\" as m;\nm::bad();\n").unwrap();
    let (code, _, err) = unjam(&["main.rhai", "-q"], &dir);
    assert_eq!(code, 1, "{err}");
    let line = err.lines().find(|l| l.starts_with("error:")).unwrap();
    assert!(line.contains("m.rhai:3:"), "{line}");
    assert!(!line.contains("main.rhai"), "{line}");
}

#[test]
fn a_damaged_checkpoint_is_refused_with_exit_code_6() {
    let dir = fresh_dir("cli-corrupt");
    killed_tiny_quick(&dir);
    let cp = dir.join("out/mu0.5-seed1/checkpoint.bin");
    let mut bytes = std::fs::read(&cp).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x10;
    std::fs::write(&cp, &bytes).unwrap();
    let (code, _, err) = unjam(&["--resume", "out", "-q"], &dir);
    assert_eq!(code, 6, "{err}");
    assert!(err.contains("checksum"), "{err}");
}

#[test]
fn a_count_beyond_the_machines_memory_is_refused_before_allocating() {
    let dir = fresh_dir("cli-huge");
    let quick = scenario("quick.rhai");
    let (code, _, err) = unjam(
        &[
            quick.to_str().unwrap(),
            "-q",
            "--out",
            "out",
            "--set",
            "particles=99999999999",
        ],
        &dir,
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("need about") && err.contains("GiB"), "{err}");
    assert!(
        err.contains("column.rhai:"),
        "named at the fill's line: {err}"
    );
    assert!(!dir.join("out").exists(), "nothing left behind");
}

#[test]
fn an_endless_loop_is_stopped_with_a_clear_error() {
    let dir = fresh_dir("cli-loop");
    std::fs::write(dir.join("top.rhai"), "let x = 0;\nloop { x += 1; }\n").unwrap();
    std::fs::write(
        dir.join("criterion.rhai"),
        format!(
            "{TINY_BOX}\nr.run_until(#{{ criterion: |o| {{ loop {{}} }}, check_every: 0.001, max_time: 0.01 }});\nr.execute();\n"
        ),
    )
    .unwrap();
    for script in ["top.rhai", "criterion.rhai"] {
        let (code, _, err) = unjam(&[script, "-q", "--max-operations", "100000"], &dir);
        assert_eq!(code, 1, "{script}: {err}");
        assert!(
            err.contains("more than 100000 operations") || err.contains("Too many operations"),
            "{script}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn resume_refuses_what_it_cannot_continue_and_says_why() {
    let dir = fresh_dir("cli-resume-refusals");
    killed_tiny_quick(&dir);
    // A deleted checkpoint does not silently restart the run from t = 0.
    std::fs::remove_file(dir.join("out/mu0.5-seed1/checkpoint.bin")).unwrap();
    let (code, _, err) = unjam(&["--resume", "out", "-q"], &dir);
    assert_ne!(code, 0, "{err}");
    assert!(
        err.contains("checkpoint.bin is missing") && err.contains("step 400"),
        "{err}"
    );
    assert!(
        dir.join("out/mu0.5-seed1/series.csv").exists(),
        "nothing was deleted"
    );
    // A run folder that another live process holds is refused, naming the holder. (The lock
    // names this test's own process, which is alive.)
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    std::fs::write(
        dir.join("out/.mu0.5-seed1.lock"),
        format!("{} {}", std::process::id(), host.trim()),
    )
    .unwrap();
    let (code, _, err) = unjam(&["--resume", "out", "-q"], &dir);
    assert_eq!(code, 5, "{err}");
    assert!(
        err.contains("in use by process") && err.contains(&std::process::id().to_string()),
        "{err}"
    );
}

#[test]
fn a_finished_run_skipped_on_resume_explains_why_it_has_no_particles() {
    let dir = fresh_dir("cli-finished-particles");
    let script = format!(
        "{TINY_BOX}\nr.run_for(#{{ steps: 5 }});\nr.execute();\nlet p = r.particles();\nprint(`n=${{p.len()}}`);"
    );
    std::fs::write(dir.join("s.rhai"), &script).unwrap();
    let (code, out, err) = unjam(&["s.rhai", "--out", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("n=60"), "{out}");
    let (code, _, err) = unjam(&["--resume", "o", "-q"], &dir);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("finished in an earlier session"), "{err}");
}

#[test]
fn an_extraction_event_short_of_candidates_stops_unless_told_to_take_all() {
    let dir = fresh_dir("cli-extract-short");
    // 60 spheres, 100 to remove per event: the first event is short.
    for (name, extra, ok) in [
        ("fail", "", false),
        ("take", ", when_short: \"take_all\"", true),
    ] {
        let script = format!(
            "{TINY_BOX}\nr.run_for(#{{ steps: 10 }});\nr.extract(#{{ every_steps: 5, count: 100, below: 1.0, duration: 1e-4{extra} }});\nr.execute();"
        );
        std::fs::write(dir.join(format!("{name}.rhai")), &script).unwrap();
        let out = format!("o-{name}");
        let (code, _, err) = unjam(&[&format!("{name}.rhai"), "--out", &out, "-q"], &dir);
        if ok {
            assert_eq!(code, 0, "{err}");
            let log = std::fs::read_to_string(dir.join(&out).join("tiny/removals.csv")).unwrap();
            let first = log.lines().nth(1).unwrap();
            assert!(
                first.contains(",60,60,"),
                "all 60 candidates removed: {first}"
            );
        } else {
            assert_eq!(code, 1, "{err}");
            assert!(
                err.contains("only 60 spheres") && err.contains("fewer than the 100"),
                "{err}"
            );
        }
    }
}

#[test]
fn small_command_line_mistakes_get_clear_errors() {
    let dir = fresh_dir("cli-polish");
    std::fs::write(dir.join("afile"), "").unwrap();
    let quick = scenario("quick.rhai");
    let (code, _, err) = unjam(&[quick.to_str().unwrap(), "--out", "afile", "-q"], &dir);
    assert_eq!(code, 1);
    assert!(err.contains("is a file, not a folder"), "{err}");
    let (code, _, err) = unjam(&["render", ".", "--time", "NaN"], &dir);
    assert_eq!(code, 1);
    assert!(err.contains("--time NaN"), "{err}");
    let (code, _, err) = unjam(&["render", ".", "--time", "-1"], &dir);
    assert_eq!(code, 1, "a negative number parses as a value: {err}");
    let (code, _, err) = unjam(
        &[quick.to_str().unwrap(), "--threads", "100000", "-q"],
        &dir,
    );
    assert_eq!(code, 1);
    assert!(err.contains("cores"), "{err}");
    // -V names the commit (or says it is unknown), as the manifests do.
    let (code, out, _) = unjam(&["-V"], &dir);
    assert_eq!(code, 0);
    assert!(
        out.starts_with(&format!("unjam {} (", env!("CARGO_PKG_VERSION"))),
        "{out}"
    );
}

#[test]
fn the_bench_cache_does_not_depend_on_the_working_folder_and_its_build_shows_progress() {
    let dir = fresh_dir("cli-bench-cache");
    let cache = dir.join("cache");
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args([
            "bench",
            "--particles",
            "60",
            "--steps",
            "5",
            "--threads",
            "1",
        ])
        .current_dir(&elsewhere)
        .env("UNJAM_CACHE", &cache)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        cache.join("packing-60-mu0.5.bin").exists(),
        "cached where UNJAM_CACHE says"
    );
    assert!(
        !elsewhere.join("target").exists(),
        "nothing under the working folder"
    );
    assert!(
        err.contains("settling: t = "),
        "progress while it builds: {err}"
    );
}

#[test]
fn a_scripts_table_lands_in_its_run_folder_and_a_resumed_script_is_told_the_run_was_skipped() {
    let dir = fresh_dir("cli-write-csv");
    // The table is written after the run, from its final particles: the ids and heights of
    // the 60 spheres, one row each, in id order.
    let script = format!(
        "{TINY_BOX}\nr.run_for(#{{ steps: 5 }});\nlet s = r.execute();\nif s.skipped {{ print(\"skipped\"); }} else {{\n let ids = []; let z = [];\n for p in r.particles() {{ ids.push(p.id); z.push(p.position[2]); }}\n r.write_csv(\"heights\", [\"id\", \"z_m\"], [ids, z]);\n}}"
    );
    std::fs::write(dir.join("s.rhai"), &script).unwrap();
    let (code, out, err) = unjam(&["s.rhai", "--out", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("skipped"), "{out}");
    let table = std::fs::read_to_string(dir.join("o/tiny/heights.csv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[0], "id,z_m");
    assert_eq!(lines.len(), 61, "{table}");
    for (i, line) in lines[1..].iter().enumerate() {
        let (id, z) = line.split_once(',').unwrap();
        assert_eq!(id.parse::<f64>().unwrap(), i as f64);
        let z: f64 = z.parse().unwrap();
        assert!(z > 0.0 && z < 0.1, "{line}");
    }
    // Resumed, the finished run is skipped, and the script is told so: it leaves the table
    // as it was.
    let (code, out, err) = unjam(&["--resume", "o", "-q"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("skipped"), "{out}");
    assert_eq!(
        std::fs::read_to_string(dir.join("o/tiny/heights.csv")).unwrap(),
        table
    );
}

#[test]
fn a_script_saved_with_a_byte_order_mark_runs() {
    // Some editors save UTF-8 with a byte-order mark in front: it is not part of the script.
    let dir = fresh_dir("cli-bom");
    std::fs::write(
        dir.join("bom.rhai"),
        "\u{feff}let r = new_run(\"b\", #{ dt: 1e-5 });\nr.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });\nr.sphere(#{ position: [0.0, 0.0, 0.01], diameter: 0.001 });\nr.run_for(#{ steps: 3 });\nr.execute();\n",
    )
    .unwrap();
    let (code, _, err) = unjam(&["bom.rhai", "-q", "--out", "o"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("o/b/manifest.ron").exists());
}

#[test]
fn output_paths_that_are_files_or_missing_folders_get_clear_answers() {
    let dir = fresh_dir("cli-outputs");
    std::fs::write(
        dir.join("tiny.rhai"),
        "let r = new_run(\"t\", #{ dt: 1e-5 });\nr.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });\nr.sphere(#{ position: [0.0, 0.0, 0.01], diameter: 0.001 });\nr.sample(#{ every_steps: 1 });\nr.run_for(#{ steps: 5 });\nr.execute();\n",
    )
    .unwrap();
    let (code, _, err) = unjam(&["tiny.rhai", "-q", "--out", "o"], &dir);
    assert_eq!(code, 0, "{err}");
    // A plot into folders that do not exist yet makes them, as a run does.
    let (code, _, err) = unjam(
        &[
            "plot",
            "o/t",
            "--x",
            "time_s",
            "--y",
            "particles",
            "--out",
            "new/sub/p",
        ],
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("new/sub/p.png").exists() && dir.join("new/sub/p.svg").exists());
    // A plot with nothing to draw says why, instead of writing an empty figure.
    for (y, log, says) in [
        ("phi_centres", false, "every value is NaN"),
        ("removed", true, "a logarithmic axis drops values ≤ 0"),
    ] {
        let mut args = vec!["plot", "o/t", "--x", "time_s", "--y", y, "--out", "empty"];
        if log {
            args.push("--log");
        }
        let (code, _, err) = unjam(&args, &dir);
        assert_ne!(code, 0, "{y}");
        assert!(err.contains("no point of") && err.contains(says), "{err}");
    }
    // A report or a render into an existing file is named as such.
    std::fs::write(dir.join("f"), "").unwrap();
    let (code, _, err) = unjam(&["report", "o/t", "--out", "f"], &dir);
    assert_ne!(code, 0);
    assert!(err.contains("--out f: is a file, not a folder"), "{err}");
    let (code, _, err) = unjam(&["render", "o/t", "--frames", "f"], &dir);
    assert_ne!(code, 0);
    assert!(err.contains("--frames f: is a file, not a folder"), "{err}");
    // Render given the output folder of a run with snapshots names the run folders in it.
    std::fs::write(
        dir.join("snap.rhai"),
        "let r = new_run(\"s\", #{ dt: 1e-5 });\nr.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });\nr.sphere(#{ position: [0.0, 0.0, 0.01], diameter: 0.001 });\nr.snapshots(#{ at_stage_end: true });\nr.run_for(#{ steps: 5 });\nr.execute();\n",
    )
    .unwrap();
    let (code, _, err) = unjam(&["snap.rhai", "-q", "--out", "so"], &dir);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = unjam(&["render", "so"], &dir);
    assert_ne!(code, 0);
    assert!(
        err.contains("so: an output folder") && err.contains("so/s"),
        "{err}"
    );
    // A run named "report" is not written into by a report of its output folder.
    std::fs::write(
        dir.join("rep.rhai"),
        std::fs::read_to_string(dir.join("tiny.rhai"))
            .unwrap()
            .replace("new_run(\"t\"", "new_run(\"report\""),
    )
    .unwrap();
    let (code, _, err) = unjam(&["rep.rhai", "-q", "--out", "ro"], &dir);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = unjam(&["report", "ro"], &dir);
    assert_ne!(code, 0);
    assert!(
        err.contains("a run's folder (a run named \"report\")"),
        "{err}"
    );
    // A report on a run whose series.csv holds its header alone names it, as left out.
    std::fs::write(
        dir.join("ext.rhai"),
        "let r = new_run(\"x\", #{ dt: 1e-5, seed: 1 });\nr.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });\nr.open_box(#{ width: 0.006 });\nr.fill(#{ count: 60, diameter: 0.001 });\nr.sample(#{ every: 1e-4 });\nr.run_for(#{ name: \"pour\", time: 2e-4 });\nr.extract(#{ every: 1e-4, count: 1, duration: 3e-4 });\nr.execute();\n",
    )
    .unwrap();
    let (code, _, err) = unjam(&["ext.rhai", "-q", "--out", "xo"], &dir);
    assert_eq!(code, 0, "{err}");
    let series = dir.join("xo/x/series.csv");
    let header = std::fs::read_to_string(&series)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    std::fs::write(&series, header + "\n").unwrap();
    let (code, _, err) = unjam(&["report", "xo/x", "--out", "xr"], &dir);
    assert_ne!(code, 0);
    assert!(err.contains("holds its header but no row"), "{err}");
    // `unjam studies` away from its folder of runs names the folder it looked for.
    let (code, _, err) = unjam(&["studies", "nowhere"], &dir);
    assert_ne!(code, 0);
    assert!(
        err.contains("nowhere: no such folder of study runs"),
        "{err}"
    );
}
