//! Extensions from Rust: a system of the user's own in the `Observe` slot and a column of its
//! own in `series.csv`, through `RunEnv::extensions`. The column holds what the system
//! computed at every row, and a run killed and resumed writes the same file (the extension is
//! installed again on restore).

use std::sync::Arc;

use bevy_ecs::prelude::*;
use unjam::Simulation;
use unjam::run::extension::{Extension, Extensions};
use unjam::run::manifest::Manifest;
use unjam::schedule::StepSystems;
use unjam::world::{Particle, Position};

use crate::common::*;

/// Σ z of the spheres after the last step, m.
#[derive(Resource, Default)]
struct HeightSum(f64);

fn sum_heights(q: Query<&Position, With<Particle>>, mut out: ResMut<HeightSum>) {
    out.0 = q.iter().map(|x| x.0.z).sum();
}

struct HeightColumn;

impl Extension for HeightColumn {
    fn install(&self, sim: &mut Simulation) -> unjam::Result<()> {
        sim.world_mut().insert_resource(HeightSum::default());
        sim.add_systems(StepSystems::Observe, sum_heights)
    }

    fn columns(&self) -> Vec<String> {
        vec!["height_sum_m".into()]
    }

    fn values(&self, world: &World) -> Vec<f64> {
        vec![world.resource::<HeightSum>().0]
    }
}

const SCRIPT: &str = r#"
let r = new_run("ext", #{ dt: 1e-5 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.open_box(#{ width: 6e-3 });
r.fill(#{ count: 80, diameter: 1e-3 });
r.sample(#{ every: 1e-3 });
r.checkpoints(#{ every_steps: 1000 });
r.run_for(#{ time: 0.03 });
r.execute();
"#;

fn with_extension(mut e: unjam::run::RunEnv) -> unjam::run::RunEnv {
    e.extensions = Extensions(vec![Arc::new(HeightColumn)]);
    e
}

#[test]
fn an_extension_adds_its_system_and_its_column_and_survives_a_resume() {
    let script = fresh_dir("ext-script").join("script.rhai");
    std::fs::write(&script, SCRIPT).unwrap();
    let whole = fresh_dir("ext-whole");
    let _ = run_file(&script, with_extension(env(&whole, 2, &[]))).unwrap();
    let rows = read_csv(&whole.join("ext/series.csv"));
    // The column is the mean height times N: z_cm (the mean centre height of equal
    // spheres) × N, to round-off (1e-12 relative).
    for r in &rows[1..] {
        let want = r["z_cm_m"] * r["particles"];
        assert!(
            (r["height_sum_m"] - want).abs() < 1e-12 * want,
            "{} against {want}",
            r["height_sum_m"]
        );
    }
    let cut = fresh_dir("ext-cut");
    let mut e = with_extension(env(&cut, 1, &[]));
    e.abort_at_step = Some(2_500);
    assert!(run_file(&script, e).is_err());
    let mut e = with_extension(env(&cut, 2, &[]));
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    let (a, b) = (
        Manifest::load(&whole.join("ext")).unwrap(),
        Manifest::load(&cut.join("ext")).unwrap(),
    );
    assert_eq!(a.state_hash, b.state_hash);
    assert_eq!(
        std::fs::read(whole.join("ext/series.csv")).unwrap(),
        std::fs::read(cut.join("ext/series.csv")).unwrap()
    );
}
