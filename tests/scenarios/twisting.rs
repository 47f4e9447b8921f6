//! Twisting resistance through a script: a pile of spheres with `twisting: "sds"` names its
//! laws in the manifest, gives the same bits on any thread count, and a run killed between
//! checkpoints resumes byte for byte (the twist springs are history, carried over every
//! rebuild and stored in the checkpoint).

use unjam::run::manifest::Manifest;

use crate::common::*;

const SCRIPT: &str = r#"
let d = 1e-3;
let r = new_run("twist", #{ dt: 1e-5, seed: 3 });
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

#[test]
fn a_twisting_pile_is_the_same_on_any_thread_count_and_after_a_resume() {
    let script = fresh_dir("twist-script").join("script.rhai");
    std::fs::write(&script, SCRIPT).unwrap();
    let one = fresh_dir("twist-1");
    let _ = run_file(&script, env(&one, 1, &[])).unwrap();
    let m = Manifest::load(&one.join("twist")).unwrap();
    assert!(
        m.derived.laws.iter().any(|l| l.contains("+twisting-sds")),
        "{:?}",
        m.derived.laws
    );
    assert_eq!(m.derived.contact.twisting_friction, 0.1);
    assert_eq!(
        m.derived.contact.twisting_stiffness_ratio, 0.4,
        "the default κ_k"
    );
    let cut = fresh_dir("twist-cut");
    let mut e = env(&cut, 2, &[]);
    e.abort_at_step = Some(6_200);
    assert!(run_file(&script, e).is_err());
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    assert_same_run(
        &one.join("twist"),
        &cut.join("twist"),
        "2 threads, killed and resumed",
    );
}
