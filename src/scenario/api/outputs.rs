//! `sample`, `snapshots`, `fields` and `checkpoints`: what a run writes, and how often. Reads the
//! script's options; writes the plan's output settings.

use rhai::{Engine, Map};

use crate::observe::fields::{FieldsSpec, Shape};
use crate::observe::region::Cuboid;
use crate::observe::sample::ChainCriterion;
use crate::run::plan::{SampleSpec, SnapshotSpec};
use crate::scenario::api::RunHandle;
use crate::scenario::options::{Opts, Required, ScriptResult, fail};
use crate::units::fmt_vec;

/// Registers this family of verbs on `engine`.
pub(super) fn register_outputs(engine: &mut Engine) {
    engine.register_fn(
        "sample",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "sample",
                options,
                &[
                    "every",
                    "every_steps",
                    "peak_every",
                    "peak_every_steps",
                    "detail_every",
                    "detail_every_steps",
                    "phi_region",
                    "chains",
                ],
            )?;
            r.building("sample", |b| {
                if b.spec.sample.is_some() {
                    return fail(
                        "sample",
                        "this run samples already: call `sample` once, with every option",
                    );
                }
                let chains = match o.string("chains")?.as_deref() {
                    None | Some("paper") => ChainCriterion::Paper,
                    Some("paper_particle_mean") => ChainCriterion::PaperParticleMean,
                    Some("peters") => ChainCriterion::Peters,
                    Some(other) => {
                        return fail(
                            "sample",
                            format!("`chains` = \"{other}\": use \"paper\" (protocol §4), \"paper_particle_mean\" (its threshold as the mean over particles) or \"peters\" (Peters et al. 2005)"),
                        );
                    }
                };
                let dt = b.spec.dt;
                let every = o
                    .steps("every", "every_steps", dt)?
                    .or_missing("sample", "give `every` (s) or `every_steps`")?;
                let peak = o.steps("peak_every", "peak_every_steps", dt)?.unwrap_or(0);
                let detail = o
                    .steps("detail_every", "detail_every_steps", dt)?
                    .unwrap_or(0);
                let cuboid = match o.map("phi_region")? {
                    None => None,
                    Some(m) => {
                        let c = Opts::new("sample.phi_region", m, &["lo", "hi"])?;
                        let lo = c
                            .vec3("lo")?
                            .or_missing("sample", "phi_region needs `lo` [x, y, z] (m)")?;
                        let hi = c
                            .vec3("hi")?
                            .or_missing("sample", "phi_region needs `hi` [x, y, z] (m)")?;
                        if hi.cmple(lo).any() {
                            return fail(
                                "sample",
                                format!("phi_region: hi {} must exceed lo {}", fmt_vec(hi), fmt_vec(lo)),
                            );
                        }
                        Some(Cuboid { lo, hi })
                    }
                };
                b.spec.sample = Some(SampleSpec {
                    every_steps: every,
                    peak_every_steps: peak,
                    detail_every_steps: detail,
                    cuboid,
                    chains,
                });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "snapshots",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "snapshots",
                options,
                &["every", "every_steps", "at_stage_end", "contacts"],
            )?;
            r.building("snapshots", |b| {
                let every = o.steps("every", "every_steps", b.spec.dt)?;
                b.spec.snapshots = Some(SnapshotSpec {
                    every_steps: every,
                    at_stage_end: o.bool("at_stage_end")?.unwrap_or(true),
                    contacts: o.bool("contacts")?.unwrap_or(true),
                });
                Ok(())
            })
        },
    );

    engine.register_fn(
        "fields",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new(
                "fields",
                options,
                &[
                    "name",
                    "kernel",
                    "width",
                    "lo",
                    "hi",
                    "cells",
                    "every",
                    "every_steps",
                    "window",
                    "window_steps",
                    "stages",
                ],
            )?;
            r.building("fields", |b| {
                let name = o
                    .string("name")?
                    .unwrap_or_else(|| match b.spec.fields.len() {
                        0 => "fields".to_string(),
                        n => format!("fields{}", n + 1),
                    });
                if !crate::scenario::api::valid_name(&name) {
                    return fail(
                        "fields",
                        format!("`name` = \"{name}\": use letters, digits, '.', '_' and '-'"),
                    );
                }
                if b.spec.fields.iter().any(|f| f.name == name) {
                    return fail(
                        "fields",
                        format!("`name` = \"{name}\" is taken: give each fields output its own"),
                    );
                }
                let kernel = match o.string("kernel")?.as_deref() {
                    None | Some("lucy") => Shape::Lucy,
                    Some("gaussian") => Shape::Gaussian,
                    Some(other) => {
                        return fail(
                            "fields",
                            format!("`kernel` = \"{other}\": use \"lucy\" or \"gaussian\""),
                        );
                    }
                };
                let width = o.positive("width", "m")?.or_missing(
                    "fields",
                    "missing `width` (m): the kernel's standard deviation per axis",
                )?;
                let lo = o
                    .vec3("lo")?
                    .or_missing("fields", "missing `lo` [x, y, z] (m)")?;
                let hi = o
                    .vec3("hi")?
                    .or_missing("fields", "missing `hi` [x, y, z] (m)")?;
                let cells = o.numbers("cells")?.or_missing(
                    "fields",
                    "missing `cells` [nx, ny, nz] (1: averaged along that axis)",
                )?;
                let whole = |x: f64| x.fract() == 0.0 && (0.0..=1e9).contains(&x);
                if cells.len() != 3 || !cells.iter().all(|&c| whole(c)) {
                    return fail(
                        "fields",
                        format!("`cells` = {cells:?}: give three whole numbers [nx, ny, nz]"),
                    );
                }
                let dt = b.spec.dt;
                let every = o.steps("every", "every_steps", dt)?.or_missing(
                    "fields",
                    "give `every` (s) or `every_steps`: how often it samples",
                )?;
                let window = o.steps("window", "window_steps", dt)?.unwrap_or(every);
                let spec = FieldsSpec {
                    name,
                    kernel,
                    width,
                    lo,
                    hi,
                    cells: [cells[0] as usize, cells[1] as usize, cells[2] as usize],
                    every_steps: every,
                    window_steps: window,
                    stages: o.strings("stages")?.unwrap_or_default(),
                };
                let periodic = b
                    .spec
                    .periodic
                    .filter(crate::world::PeriodicBox::is_periodic);
                let r_max = b.spec.max_diameter().map(|d| 0.5 * d);
                if let Err(e) = spec.check(periodic.as_ref(), r_max) {
                    return fail("fields", e);
                }
                b.spec.fields.push(spec);
                Ok(())
            })
        },
    );

    engine.register_fn(
        "checkpoints",
        |r: &mut RunHandle, options: Map| -> ScriptResult<()> {
            let o = Opts::new("checkpoints", options, &["every", "every_steps"])?;
            r.building("checkpoints", |b| {
                b.spec.checkpoint_every_steps = o
                    .steps("every", "every_steps", b.spec.dt)?
                    .or_missing("checkpoints", "give `every` (s) or `every_steps`")?;
                Ok(())
            })
        },
    );
}
