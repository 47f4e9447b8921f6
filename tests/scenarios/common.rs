//! Helpers: run a script in-process into a fresh temporary output folder.

use std::path::{Path, PathBuf};

use rhai::Dynamic;
use unjam::scenario::{RunEnv, ScriptError, Session, run_script};

/// A fresh, empty folder under the system temp dir.
pub fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unjam-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The environment for running into `out` on `threads` threads.
pub fn env(out: &Path, threads: usize, overrides: &[&str]) -> RunEnv {
    RunEnv {
        threads,
        overrides: overrides.iter().map(|s| s.to_string()).collect(),
        ..RunEnv::new(out, "test")
    }
}

/// Runs the script file `path` with `env`.
pub fn run_file(path: &Path, env: RunEnv) -> Result<Dynamic, ScriptError> {
    let text = std::fs::read_to_string(path).unwrap();
    run_script(path, &text, Session::new(env).unwrap())
}

/// Runs script `text` (written to `out/script.rhai`) into `out`.
pub fn run_text(out: &Path, text: &str, overrides: &[&str]) -> Result<Dynamic, ScriptError> {
    let p = out.join("script.rhai");
    std::fs::write(&p, text).unwrap();
    run_file(&p, env(out, 2, overrides))
}

/// Path of a shipped scenario.
pub fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// A float field of a script map.
pub fn float(v: &Dynamic, key: &str) -> f64 {
    let m = v.clone().cast::<rhai::Map>();
    let x = m.get(key).unwrap_or_else(|| panic!("no `{key}` in {v}"));
    x.as_float()
        .or_else(|_| x.as_int().map(|i| i as f64))
        .unwrap()
}

/// The rows of a CSV file as maps column → value.
pub fn read_csv(path: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(|s| s.to_string()).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .zip(rec.iter())
                .filter_map(|(h, v)| v.parse::<f64>().ok().map(|x| (h.clone(), x)))
                .collect()
        })
        .collect()
}

/// A tiny system script prefix: `n` spheres of 1 mm in a 6d × 6d box.
pub const TINY_BOX: &str = r#"
let r = new_run("tiny", #{ dt: 1e-5, seed: 3 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5, rolling_friction: 0.05 });
r.open_box(#{ width: 6e-3 });
r.fill(#{ count: 60, diameter: 1e-3, seed: 3 });
"#;

/// The weight of [`TINY_BOX`]'s 60 spheres (1 mm, 2500 kg/m³) under g = 9.81 m/s², N.
pub fn tiny_box_weight() -> f64 {
    60.0 * 2500.0 * std::f64::consts::PI * 1e-9 / 6.0 * 9.81
}

/// Runs the `unjam` command in `cwd`: (exit code, stdout, stderr).
pub fn unjam(args: &[&str], cwd: &Path) -> (i32, String, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Starts the quick scenario at a tiny scale (200 spheres, μ_p = 0.5, checkpoints every
/// 200 steps) into `cwd/out` and stops it as a kill would after step 500 (last checkpoint at
/// step 400); returns the run's folder.
pub fn killed_tiny_quick(cwd: &Path) -> PathBuf {
    let quick = scenario("quick.rhai");
    let mut args = vec![quick.to_str().unwrap(), "-q", "--out", "out"];
    for s in [
        "particles=200",
        "mu=0.5",
        "pour_max_time=0.02",
        "settle_max_time=0.01",
        "extract_time=0.02",
        "checkpoint_every=0.002",
    ] {
        args.extend(["--set", s]);
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_unjam"))
        .args(&args)
        .current_dir(cwd)
        .env("UNJAM_ABORT_AT_STEP", "500")
        .output()
        .unwrap();
    assert!(!o.status.success(), "the testing hook stops the run");
    cwd.join("out/mu0.5-seed1")
}

/// Asserts that run folder `run` holds what `reference` holds: the same final state hash and
/// byte-identical CSV files, snapshot and field collections, snapshots and field grids;
/// `context` names the case.
pub fn assert_same_run(reference: &Path, run: &Path, context: &str) {
    let a = unjam::run::manifest::Manifest::load(reference).unwrap();
    let b = unjam::run::manifest::Manifest::load(run).unwrap();
    assert_eq!(a.state_hash, b.state_hash, "final state, {context}");
    let mut files: Vec<PathBuf> = [
        "series.csv",
        "distributions.csv",
        "removals.csv",
        "particles.pvd",
        "contacts.pvd",
        "wall_contacts.pvd",
        "meshes.pvd",
        "fields.csv",
    ]
    .iter()
    .map(PathBuf::from)
    .filter(|f| reference.join(f).exists())
    .collect();
    for e in std::fs::read_dir(reference).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        if name.starts_with("fields_") && name.ends_with(".pvd") {
            files.push(PathBuf::from(name));
        }
    }
    for folder in ["snapshots", "fields"] {
        if let Ok(rd) = std::fs::read_dir(reference.join(folder)) {
            let mut snaps: Vec<PathBuf> = rd
                .map(|e| Path::new(folder).join(e.unwrap().file_name()))
                .collect();
            snaps.sort();
            files.extend(snaps);
        }
    }
    assert!(files.len() > 4, "the reference wrote its files");
    for f in files {
        assert_eq!(
            std::fs::read(reference.join(&f)).unwrap(),
            std::fs::read(run.join(&f)).unwrap_or_default(),
            "{}, {context}",
            f.display()
        );
    }
}

/// The quick scenario at a tiny scale (200 spheres, μ_p = 0.5, a few thousand steps of each
/// stage, checkpoints every 200 steps), with snapshots every `snapshot_every` (s, as written
/// after `snapshot_every=`): the `--set` values of the resume, kill and full-disk tests.
pub fn tiny_quick(snapshot_every: &'static str) -> [&'static str; 8] {
    [
        "particles=200",
        "mu=0.5",
        "pour_max_time=0.05",
        "settle_max_time=0.02",
        "extract_time=0.06",
        "checkpoint_every=0.002",
        snapshot_every,
        "sample_every=5e-4",
    ]
}

/// A 6 mm × 6 mm floor at z = 0 in millimetres, as 6 × 6 cells of 1 mm with two triangles
/// each (72 triangles): a sphere crossing it meets many triangles, and one crossing the face
/// of a 6 mm periodic box passes to triangles with no vertex in common.
pub fn floor_cells_mm() -> Vec<[glam::DVec3; 3]> {
    (0..36)
        .flat_map(|k| {
            let (i, j) = ((k % 6) as f64, (k / 6) as f64);
            let p = |a: f64, b: f64| glam::DVec3::new(i + a, j + b, 0.0);
            [
                [p(0., 0.), p(1., 0.), p(1., 1.)],
                [p(0., 0.), p(1., 1.), p(0., 1.)],
            ]
        })
        .collect()
}
