//! The Rhai side of `run_until` criteria (and of the other script functions the run calls, a
//! wall velocity of time): the observables a criterion closure receives, as a
//! script value `o` whose fields are the names of
//! [`observe::columns`](crate::observe::columns) (`o.kinetic_energy`, `o.n_k`, …, and
//! `o.previous`, the same at the previous check of the stage or `()` at the first, and
//! `o.walls[k].fz` and the like, the load on wall k, `o.species.NAME.z_cm` and the like,
//! one species' observables, and `o.shear.friction` and the like, a shearing box's). Reading
//! a name that is not there is an error that lists the names that are — a misspelt name never
//! reads as `()`. Reads the observables; writes nothing.

use std::collections::BTreeMap;

use rhai::{Dynamic, Engine, EvalAltResult, FnPtr, NativeCallContext, Position};

use crate::observe::columns::{Observables, Value, criterion_keys, criterion_values};
use crate::run::Criteria;

/// The observables of one criterion check, as a script sees them.
#[derive(Debug, Clone)]
pub struct ObservableMap {
    values: BTreeMap<&'static str, Dynamic>,
    previous: Option<Box<ObservableMap>>,
}

impl ObservableMap {
    fn of(o: &Observables) -> Self {
        let values = criterion_values(o)
            .into_iter()
            .map(|(k, v)| {
                let d = match v {
                    Value::Int(i) => Dynamic::from(i),
                    Value::Real(x) => Dynamic::from(x),
                };
                (k, d)
            })
            .collect();
        let mut values: BTreeMap<&'static str, Dynamic> = values;
        // `o.walls[k]`: the load on wall k (0-based, declaration order) as a map of its
        // force (fx, fy, fz; N) and torque about its point (tx, ty, tz; N m).
        let walls: rhai::Array = o
            .walls
            .iter()
            .map(|l| {
                let mut m = rhai::Map::new();
                for (k, v) in [
                    ("fx", l.force.x),
                    ("fy", l.force.y),
                    ("fz", l.force.z),
                    ("tx", l.torque.x),
                    ("ty", l.torque.y),
                    ("tz", l.torque.z),
                ] {
                    m.insert(k.into(), v.into());
                }
                Dynamic::from_map(m)
            })
            .collect();
        values.insert("walls", Dynamic::from_array(walls));
        // `o.species.NAME`: one species' observables (runs with several), a map of
        // particles, z_cm, kinetic_energy, coordination and phi_centres.
        let mut species = rhai::Map::new();
        for (name, s) in o.species_names.iter().zip(o.species) {
            let mut m = rhai::Map::new();
            for (k, v) in crate::observe::species::criterion_values(s) {
                m.insert(k.into(), v.into());
            }
            species.insert(name.as_str().into(), Dynamic::from_map(m));
        }
        values.insert("species", Dynamic::from_map(species));
        // `o.shear`: a shearing box's observables (shear_rate, shear_offset, box_extent,
        // normal_stress, shear_stress, friction, inertial_number, solid_fraction; SI), or
        // `()` in a box that does not shear.
        let shear = o.sample.shear.map_or(Dynamic::UNIT, |s| {
            let mut m = rhai::Map::new();
            for (k, v) in s.values(&o.scales.units) {
                m.insert(k.into(), v.into());
            }
            Dynamic::from_map(m)
        });
        values.insert("shear", shear);
        Self {
            values,
            previous: None,
        }
    }

    fn get(&mut self, key: &str) -> Result<Dynamic, Box<EvalAltResult>> {
        if key == "previous" {
            return Ok(self
                .previous
                .as_ref()
                .map_or(Dynamic::UNIT, |p| Dynamic::from((**p).clone())));
        }
        self.values.get(key).cloned().ok_or_else(|| {
            EvalAltResult::ErrorRuntime(
                format!(
                    "the observables have no `{key}`; a criterion can read: previous, walls, species, shear, {}",
                    criterion_keys().join(", ")
                )
                .into(),
                Position::NONE,
            )
            .into()
        })
    }
}

/// Registers the observables type (its fields and `o["name"]`) on `engine`.
pub fn register(engine: &mut Engine) {
    engine
        .register_type_with_name::<ObservableMap>("Observables")
        .register_indexer_get(|o: &mut ObservableMap, key: &str| o.get(key))
        .register_fn("to_string", |o: &mut ObservableMap| {
            let fields: Vec<String> = o.values.iter().map(|(k, v)| format!("{k}: {v}")).collect();
            format!("#{{{}}}", fields.join(", "))
        });
}

/// The script's criteria: closures called within the script's context.
pub struct ScriptCriteria<'a> {
    /// The context of the `execute()` call.
    pub ctx: &'a NativeCallContext<'a>,
    /// The closures, by criterion index.
    pub closures: &'a [FnPtr],
}

impl ScriptCriteria<'_> {
    /// Calls script function `index` with `arg` within the script's context; an error says
    /// where in the script it arose.
    fn call(&self, index: usize, arg: Dynamic) -> Result<Dynamic, String> {
        let closure = self
            .closures
            .get(index)
            .ok_or_else(|| format!("no script function {index}"))?;
        closure
            .call_within_context(self.ctx, (arg,))
            .map_err(|e| innermost(&e))
    }
}

impl Criteria for ScriptCriteria<'_> {
    fn check(
        &mut self,
        index: usize,
        now: &Observables,
        previous: Option<&Observables>,
    ) -> Result<bool, String> {
        let mut o = ObservableMap::of(now);
        o.previous = previous.map(|p| Box::new(ObservableMap::of(p)));
        let v = self.call(index, Dynamic::from(o)).map_err(|e| {
            // Reading a property of (): the usual causes, named.
            if !e.contains("for type '()'") {
                return e;
            }
            let species = if now.species_names.is_empty() {
                "this run has one species, so `o.species` is empty".to_string()
            } else {
                format!("this run's species are {}", now.species_names.join(", "))
            };
            let first = if previous.is_none() {
                "; this is the stage's first check, where `o.previous` is ()"
            } else {
                ""
            };
            format!(
                "{e} (a value read there is (): `o.previous` is () at a stage's first check, so \
                 test `o.previous != ()` first{first}; `o.species.NAME` is () for a name that is \
                 not a species: {species})"
            )
        })?;
        v.as_bool()
            .map_err(|t| format!("the criterion must return true or false, got {t}"))
    }

    fn vector(&mut self, index: usize, t: f64) -> Result<glam::DVec3, String> {
        let v = self.call(index, Dynamic::from(t))?;
        crate::scenario::options::to_vec3(&v)
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                format!("the function must return three finite numbers [vx, vy, vz] (m/s), got {v}")
            })
    }

    fn number(&mut self, index: usize, t: f64) -> Result<f64, String> {
        let v = self.call(index, Dynamic::from(t))?;
        v.as_float()
            .ok()
            .or_else(|| v.as_int().ok().map(|i| i as f64))
            .filter(|w| w.is_finite())
            .ok_or_else(|| {
                format!("the function must return a finite number (rad/s about the wall's axis), got {v}")
            })
    }
}

/// The error inside the closure call, with the line and column where it arose.
fn innermost(e: &EvalAltResult) -> String {
    match e {
        EvalAltResult::ErrorInFunctionCall(_, _, inner, _) => innermost(inner),
        EvalAltResult::ErrorRuntime(v, pos) => at(pos, &v.to_string()),
        other => {
            let mut m = other.to_string();
            if let Some(k) = m.rfind(" (line ") {
                m.truncate(k);
            }
            at(&other.position(), &m)
        }
    }
}

fn at(pos: &Position, message: &str) -> String {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: {message}"),
        _ => message.to_string(),
    }
}
