//! The script verbs that run a plan and read what it left: `run.execute()` (hands the plan
//! to [`run::execute`](crate::run::execute) with the script's criteria and returns the summary
//! map), `run.particles()`, `run.initial_state_hash()`, `run.write_csv(name, header,
//! columns)` and `write_csv(name, header, columns)` (a table of the whole session), and
//! `read_csv(path)` (a numeric table such a call wrote, for a script that calibrates one run
//! on another's result). Reads the run's manifest and final state and the tables a script
//! names; writes only the tables a script asks for, each into `<run folder>/<name>.csv` or
//! `<output folder>/<name>.csv` at once (atomically).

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
            let skipped = particles.as_ref().is_err_and(|no| no.skipped);
            r.with(|b| {
                b.executed = true;
                b.note(crate::scenario::api::USED);
                b.particles = particles;
                Ok(())
            })?;
            let mut summary = summary_map(&manifest);
            summary.insert("skipped".into(), skipped.into());
            Ok(summary)
        },
    );

    engine.register_fn(
        "initial_state_hash",
        |r: &mut RunHandle| -> ScriptResult<String> {
            let spec = r.with(|b| {
                b.note(crate::scenario::api::USED);
                Ok(b.spec.clone())
            })?;
            let (mut sim, _, _) = crate::run::build::build(&spec, 1, true).map_err(carry)?;
            Ok(format!("{:016x}", sim.state_hash()))
        },
    );

    engine.register_fn("particles", |r: &mut RunHandle| -> ScriptResult<Array> {
        r.with(|b| {
            if !b.is_executed() {
                return fail("particles", "call execute() first");
            }
            let particles = match &b.particles {
                Ok(p) => p,
                Err(no) => return fail("particles", &no.why),
            };
            let names = b.spec.material_names();
            Ok(particles
                .iter()
                .map(|p| {
                    let mut m = Map::new();
                    let species = names.get(p.material as usize).cloned().unwrap_or_default();
                    m.insert("species".into(), species.into());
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

    let s = session.clone();
    engine.register_fn(
        "write_csv",
        move |name: &str, header: Array, columns: Array| -> ScriptResult<()> {
            let text = csv_table(name, &header, &columns).map_err(|m| format!("write_csv: {m}"))?;
            let path = s.env().out_root.join(format!("{name}.csv"));
            crate::io::atomic::write_atomic(&path, text.as_bytes()).map_err(carry)
        },
    );

    let s = session;
    engine.register_fn(
        "write_csv",
        move |r: &mut RunHandle, name: &str, header: Array, columns: Array| -> ScriptResult<()> {
            let run = r.with(|b| {
                if !b.is_executed() {
                    return fail(
                        "write_csv",
                        "call execute() first (the table goes into the run's folder)",
                    );
                }
                Ok(b.spec.name.clone())
            })?;
            let text = csv_table(name, &header, &columns).map_err(|m| format!("write_csv: {m}"))?;
            let path = s.env().out_root.join(run).join(format!("{name}.csv"));
            crate::io::atomic::write_atomic(&path, text.as_bytes()).map_err(carry)
        },
    );
}

/// Registers `read_csv(path)`, a relative `path` taken from `base` (the script's folder, as
/// for `import`), so that a script reads the same table from whatever folder it is run.
pub fn register_read(engine: &mut Engine, base: std::path::PathBuf) {
    engine.register_fn("read_csv", move |path: &str| -> ScriptResult<Map> {
        let full = base.join(path);
        let text = std::fs::read_to_string(&full)
            .map_err(|e| format!("read_csv: cannot read `{}`: {e}", full.display()))?;
        read_table(&text).map_err(|m| format!("read_csv: `{}` {m}", full.display()).into())
    });
}

/// The tables a run writes itself, which `write_csv` may not replace.
const RUN_TABLES: [&str; 3] = ["series", "distributions", "removals"];

/// `write_csv`'s table as CSV text: `header` names the columns (unique, without commas,
/// quotes or line breaks), `columns` holds one array of numbers per column, all of one length.
/// Numbers are written in Rust's shortest round-trip form.
fn csv_table(name: &str, header: &Array, columns: &Array) -> Result<String, String> {
    if !crate::scenario::api::valid_name(name) || name.contains('.') {
        return Err(format!(
            "table name `{name}`: use letters, digits, `_` and `-` (it becomes `{name}.csv`)"
        ));
    }
    if RUN_TABLES.contains(&name) {
        return Err(format!(
            "`{name}.csv` is a table the run writes itself; choose another name"
        ));
    }
    let mut names = Vec::with_capacity(header.len());
    for (i, h) in header.iter().enumerate() {
        let h = h
            .clone()
            .into_string()
            .map_err(|t| format!("header[{i}] is a {t}, not a string"))?;
        if h.is_empty() || h.contains([',', '"', '\n', '\r']) {
            return Err(format!(
                "header[{i}] = {h:?}: a column name must be non-empty, without commas, quotes or line breaks"
            ));
        }
        if names.contains(&h) {
            return Err(format!("header[{i}] = {h:?} names a column twice"));
        }
        names.push(h);
    }
    if names.is_empty() || columns.len() != names.len() {
        return Err(format!(
            "{} column names but {} columns: give one array of numbers per name",
            names.len(),
            columns.len()
        ));
    }
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(columns.len());
    for (c, column) in columns.iter().enumerate() {
        let column = column.read_lock::<Array>().ok_or_else(|| {
            format!(
                "column `{}` is a {}, not an array",
                names[c],
                column.type_name()
            )
        })?;
        let mut v = Vec::with_capacity(column.len());
        for (i, x) in column.iter().enumerate() {
            v.push(crate::scenario::options::as_f64(x).ok_or_else(|| {
                format!(
                    "column `{}`[{i}] is a {}, not a number",
                    names[c],
                    x.type_name()
                )
            })?);
        }
        if let Some(first) = values.first()
            && first.len() != v.len()
        {
            return Err(format!(
                "column `{}` has {} rows but `{}` has {}",
                names[c],
                v.len(),
                names[0],
                first.len()
            ));
        }
        values.push(v);
    }
    let mut text = names.join(",");
    text.push('\n');
    for row in 0..values[0].len() {
        let cells: Vec<String> = values.iter().map(|v| format!("{}", v[row])).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    Ok(text)
}

/// A numeric CSV table (a header of names, then rows of numbers, as `write_csv` writes) as a
/// map from each column name to its array of numbers. The error names the line at fault.
fn read_table(text: &str) -> Result<Map, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, head)) = lines.next() else {
        return Err("is empty: a table starts with a line of column names".into());
    };
    let names: Vec<&str> = head.split(',').map(str::trim).collect();
    let mut columns: Vec<Array> = vec![Array::new(); names.len()];
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(format!(
                "line {}: {} cells under {} column names",
                i + 1,
                cells.len(),
                names.len()
            ));
        }
        for (c, cell) in cells.iter().enumerate() {
            let x: f64 = cell.parse().map_err(|_| {
                format!(
                    "line {}, column `{}`: `{cell}` is not a number",
                    i + 1,
                    names[c]
                )
            })?;
            columns[c].push(x.into());
        }
    }
    let mut out = Map::new();
    for (name, column) in names.into_iter().zip(columns) {
        if out.insert(name.into(), column.into()).is_some() {
            return Err(format!("names column `{name}` twice"));
        }
    }
    Ok(out)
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
            if let Some(phi) = s.phi_centres {
                x.insert("phi".into(), phi.into());
            }
            if let Some(z) = s.coordination {
                x.insert("coordination".into(), z.into());
            }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn column(t: &Map, name: &str) -> Vec<f64> {
        t[name]
            .clone()
            .into_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    }

    #[test]
    fn a_written_table_reads_back_with_the_same_numbers() {
        let header: Array = vec!["f".into(), "phi".into()];
        let columns: Array = vec![
            Dynamic::from_array(vec![0.0.into(), 0.05.into()]),
            Dynamic::from_array(vec![0.652.into(), (1.0f64 / 3.0).into()]),
        ];
        let text = csv_table("calibration", &header, &columns).unwrap();
        let t = read_table(&text).unwrap();
        assert_eq!(column(&t, "f"), [0.0, 0.05]);
        // Shortest round-trip form: the bits come back.
        assert_eq!(column(&t, "phi"), [0.652, 1.0 / 3.0]);
    }

    #[test]
    fn a_bad_table_names_its_line_and_cell() {
        assert!(read_table("").unwrap_err().contains("empty"));
        let e = read_table("a,b\n1,2\n3\n").unwrap_err();
        assert!(e.contains("line 3") && e.contains("1 cells"), "{e}");
        let e = read_table("a,b\n1,x\n").unwrap_err();
        assert!(
            e.contains("line 2") && e.contains("`b`") && e.contains("`x`"),
            "{e}"
        );
        assert!(read_table("a,a\n1,2\n").unwrap_err().contains("twice"));
    }
}
