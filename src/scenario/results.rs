//! The script verbs that run a plan and read what it left: `run.execute()` (hands the plan
//! to [`run::execute`](crate::run::execute) with the script's criteria and returns the summary
//! map), `run.particles()` and `run.initial_state_hash()`. Reads the run's manifest and final
//! state; writes nothing itself.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};

use crate::run::execute;
use crate::scenario::Session;
use crate::scenario::api::RunHandle;
use crate::scenario::criteria::ScriptCriteria;
use crate::scenario::options::{ScriptResult, fail, from_vec3};

/// Registers the verbs on `engine`.
pub fn register(engine: &mut Engine, session: Arc<Session>) {
    let s = session.clone();
    engine.register_fn(
        "execute",
        move |ctx: NativeCallContext, r: &mut RunHandle| -> ScriptResult<Map> {
            let (spec, criteria) =
                r.building("execute", |b| Ok((b.spec.clone(), b.criteria.clone())))?;
            if spec.stages.is_empty() {
                return fail(
                    "execute",
                    format!(
                        "run `{}` has no stages: add run_for, run_until or extract",
                        spec.name
                    ),
                );
            }
            s.check_overrides_declared()
                .map_err(|e| format!("execute: {e}"))?;
            let params = s.declared();
            let mut criteria = ScriptCriteria {
                ctx: &ctx,
                closures: &criteria,
            };
            let (manifest, particles) =
                execute(&spec, s.env(), &params, &mut criteria).map_err(carry)?;
            r.with(|b| {
                b.executed = true;
                b.particles = particles;
                Ok(())
            })?;
            Ok(summary_map(&manifest))
        },
    );

    engine.register_fn(
        "initial_state_hash",
        |r: &mut RunHandle| -> ScriptResult<String> {
            let spec = r.with(|b| Ok(b.spec.clone()))?;
            let (mut sim, _, _) = crate::run::build::build(&spec, 1, true).map_err(carry)?;
            Ok(format!("{:016x}", sim.state_hash()))
        },
    );

    engine.register_fn("particles", |r: &mut RunHandle| -> ScriptResult<Array> {
        r.with(|b| {
            if !b.executed {
                return fail("particles", "call execute() first");
            }
            let particles = match &b.particles {
                Ok(p) => p,
                Err(why) => return fail("particles", why),
            };
            Ok(particles
                .iter()
                .map(|p| {
                    let mut m = Map::new();
                    m.insert("id".into(), (p.id as i64).into());
                    m.insert("position".into(), from_vec3(p.position));
                    m.insert("velocity".into(), from_vec3(p.velocity));
                    m.insert("angular_velocity".into(), from_vec3(p.angular_velocity));
                    m.insert("radius".into(), p.radius.into());
                    m.insert("mass".into(), p.mass.into());
                    Dynamic::from_map(m)
                })
                .collect())
        })
    });
}

/// A run's error as a script error that keeps its kind (for the exit code).
fn carry(e: crate::error::UnjamError) -> Box<rhai::EvalAltResult> {
    rhai::EvalAltResult::ErrorRuntime(Dynamic::from(e), rhai::Position::NONE).into()
}

fn summary_map(m: &crate::run::manifest::Manifest) -> Map {
    let mut out = Map::new();
    out.insert("name".into(), m.name.clone().into());
    out.insert("status".into(), format!("{:?}", m.status).into());
    out.insert("steps".into(), (m.steps as i64).into());
    out.insert("time".into(), m.time.into());
    out.insert("wall_time".into(), m.wall_time_s.into());
    out.insert("particles".into(), (m.particles as i64).into());
    out.insert("rebuilds".into(), (m.rebuilds as i64).into());
    if let Some(p) = m.derived.pair {
        out.insert("pair_collision_time".into(), p.collision_time.into());
        out.insert("pair_restitution".into(), p.restitution.into());
    }
    if let Some(w) = m.derived.wall {
        out.insert("wall_collision_time".into(), w.collision_time.into());
        out.insert("wall_restitution".into(), w.restitution.into());
    }
    let stages: Array = m
        .stages
        .iter()
        .map(|s| {
            let mut x = Map::new();
            x.insert("name".into(), s.name.clone().into());
            x.insert("duration".into(), s.duration.into());
            x.insert("steps".into(), (s.steps as i64).into());
            x.insert(
                "converged".into(),
                s.converged.map_or(Dynamic::UNIT, Dynamic::from),
            );
            x.insert("particles".into(), (s.particles as i64).into());
            x.insert("top".into(), s.top.into());
            if let Some((h0, z, n)) = s.extraction {
                x.insert("h0".into(), h0.into());
                x.insert("below".into(), z.into());
                x.insert("removed".into(), (n as i64).into());
            }
            Dynamic::from_map(x)
        })
        .collect();
    out.insert("stages".into(), stages.into());
    out
}
