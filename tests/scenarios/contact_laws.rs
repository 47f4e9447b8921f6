//! The contact laws with history beyond the paper's, through a script: a pile of spheres with
//! `twisting: "sds"`, and one of JKR-cohesive Hertz spheres, each names its laws in the
//! manifest, gives the same bits on any thread count, and a run killed between checkpoints
//! resumes byte for byte (the twist springs and the JKR necks are history, carried over every
//! rebuild and stored in the checkpoint).

use unjam::run::manifest::Manifest;

use crate::common::*;

const TWISTING: &str = r#"
let d = 1e-3;
let r = new_run("pile", #{ dt: 1e-5, seed: 3 });
r.material(#{ density: 2500.0, collision_time: 5e-5, restitution: 0.5, friction: 0.5,
              rolling_friction: 0.05, twisting: "sds", twisting_friction: 0.1 });
r.open_box(#{ width: 6.0 * d });
r.fill(#{ count: 120, diameter: d, lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.012] });
r.sample(#{ every: 5e-4 });
r.snapshots(#{ every: 0.01, contacts: true });
r.checkpoints(#{ every_steps: 500 });
r.run_for(#{ name: "pour", time: 0.08 });
r.execute();
"#;

const JKR: &str = r#"
let d = 1e-3;
let r = new_run("pile", #{ dt: 2e-6, seed: 3 });
r.material(#{ density: 2500.0, normal: "hertz", young_modulus: 1e7, poisson_ratio: 0.25,
              restitution: 0.5, friction: 0.5, cohesion: "jkr", surface_energy: 0.05 });
r.open_box(#{ width: 6.0 * d });
r.fill(#{ count: 120, diameter: d, lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.012] });
r.sample(#{ every: 5e-4 });
r.snapshots(#{ every: 0.01, contacts: true });
r.checkpoints(#{ every_steps: 2500 });
r.run_for(#{ name: "pour", time: 0.08 });
r.execute();
"#;

#[test]
fn a_twisting_pile_is_the_same_on_any_thread_count_and_after_a_resume() {
    let m = same_after_resume("twist", TWISTING, 6_200, "+twisting-sds");
    assert_eq!(m.derived.contact.twisting_friction, 0.1);
    assert_eq!(
        m.derived.contact.twisting_stiffness_ratio, 0.4,
        "the default κ_k"
    );
}

#[test]
fn a_jkr_pile_is_the_same_on_any_thread_count_and_after_a_resume() {
    let m = same_after_resume("jkr", JKR, 31_000, "hertz/mindlin/none+jkr");
    assert_eq!(m.derived.contact.surface_energy, 0.05);
}

/// Runs `text` on 1 thread, then again killed at step `kill` and resumed on 2 threads, and
/// compares the two; the manifest's laws must name `law`. Returns the manifest.
fn same_after_resume(name: &str, text: &str, kill: u64, law: &str) -> Manifest {
    let script = fresh_dir(&format!("{name}-script")).join("script.rhai");
    std::fs::write(&script, text).unwrap();
    let one = fresh_dir(&format!("{name}-1"));
    let _ = run_file(&script, env(&one, 1, &[])).unwrap();
    let m = Manifest::load(&one.join("pile")).unwrap();
    assert!(
        m.derived.laws.iter().any(|l| l.contains(law)),
        "{:?}",
        m.derived.laws
    );
    let cut = fresh_dir(&format!("{name}-cut"));
    let mut e = env(&cut, 2, &[]);
    e.abort_at_step = Some(kill);
    assert!(run_file(&script, e).is_err());
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    assert_same_run(
        &one.join("pile"),
        &cut.join("pile"),
        "2 threads, killed and resumed",
    );
    m
}
