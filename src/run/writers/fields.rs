//! The coarse-grained fields of a run ([`observe::fields`](crate::observe::fields)): each
//! `fields` output samples every `every` steps (in its stages) and writes the average of
//! each window of `window / every` samples, or of the samples a stage's end leaves in an
//! open window (a window never spans two stages): a profile or a box average (at most one resolved axis) as rows of
//! `fields.csv`, a 2-D or 3-D grid as `fields/NAME_NNNNNN.vti` indexed by `fields_NAME.pvd`.
//! The open windows go into each checkpoint, so a resumed run writes the same rows.
//!
//! Reads the particles, the contact lists with this step's recorded pair forces, the wall
//! loads, the walls and the periodic box; appends rows and writes grid files atomically.

use std::path::PathBuf;

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::series::CsvLog;
use crate::io::vtk::{Array, read_pvd, write_image_vti, write_pvd};
use crate::observe::columns::Scales;
use crate::observe::fields::{FieldPoint, FieldsSpec, SYMMETRIC, Sources, Window, sample};
use crate::physics::contact::branches::{Branch, contact_branches};
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::run::writers::{At, Entry, Open, Writer, open_csv, sync_csv};
use crate::world::{
    Mass, Particle, PeriodicBox, Position, Radius, Velocity, Wall, WallIndex, walls_by_index,
};

/// Its line in [`WRITERS`](crate::run::writers::WRITERS).
pub const ENTRY: Entry = Entry {
    name: "fields",
    open,
};

/// Columns of `fields.csv`: the window's end, the output's name, the samples averaged, the
/// grid point (m), then the fields there (SI): ρ (kg/m³), the solid fraction, V (m/s), the
/// kinetic stress (xx, yy, zz, xy, yz, xz) and the contact stress σᶜ_αβ (row-major), Pa,
/// compression positive; the pressure tr σ / 3 in Pa and in units of ρ_s g d.
pub const FIELD_COLUMNS: [&str; 29] = [
    "time_s",
    "time_star",
    "name",
    "samples",
    "x",
    "y",
    "z",
    "density",
    "volume_fraction",
    "velocity_x",
    "velocity_y",
    "velocity_z",
    "kinetic_xx",
    "kinetic_yy",
    "kinetic_zz",
    "kinetic_xy",
    "kinetic_yz",
    "kinetic_xz",
    "contact_xx",
    "contact_xy",
    "contact_xz",
    "contact_yx",
    "contact_yy",
    "contact_yz",
    "contact_zx",
    "contact_zy",
    "contact_zz",
    "pressure",
    "pressure_star",
];

/// What a checkpoint keeps of the writer: each output's open window and grid files so far.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Pending {
    windows: Vec<Window>,
    files: Vec<u64>,
}

struct Fields {
    dir: PathBuf,
    specs: Vec<FieldsSpec>,
    scales: Scales,
    csv: Option<CsvLog>,
    pending: Pending,
    /// The grid files of each output (time s, file), for its collection.
    collections: Vec<Vec<(f64, String)>>,
}

fn io(what: impl std::fmt::Display) -> UnjamError {
    UnjamError::new(ErrorKind::Io, what.to_string())
}

fn open(o: &Open) -> Result<Option<Box<dyn Writer>>> {
    let specs = o.plan.fields.clone();
    if specs.is_empty() {
        return Ok(None);
    }
    let csv = if specs.iter().any(|s| s.dims() <= 1) {
        Some(open_csv(o, "fields.csv", &FIELD_COLUMNS)?)
    } else {
        None
    };
    let pending = match o.resume {
        None => Pending {
            windows: vec![Window::default(); specs.len()],
            files: vec![0; specs.len()],
        },
        Some(_) => {
            let p: Pending = postcard::from_bytes(o.pending)
                .map_err(|e| io(format!("checkpoint: the fields' open windows: {e}")))?;
            if p.windows.len() != specs.len() || p.files.len() != specs.len() {
                return Err(io(
                    "checkpoint: the fields' open windows belong to another plan",
                ));
            }
            p
        }
    };
    if specs.iter().any(|s| s.dims() >= 2) {
        std::fs::create_dir_all(o.dir.join("fields"))
            .map_err(|e| io(format!("{}: {e}", o.dir.display())))?;
    }
    // A resumed run keeps the grid files the checkpoint knew of (a kill may have left later
    // ones, which it writes again).
    let mut collections = Vec::new();
    for (s, &count) in specs.iter().zip(&pending.files) {
        let path = o.dir.join(format!("fields_{}.pvd", s.name));
        let kept = if o.resume.is_some() && s.dims() >= 2 && path.exists() {
            read_pvd(&path)?.into_iter().take(count as usize).collect()
        } else {
            Vec::new()
        };
        collections.push(kept);
    }
    Ok(Some(Box::new(Fields {
        dir: o.dir.to_path_buf(),
        specs,
        scales: o.scales,
        csv,
        pending,
        collections,
    })))
}

/// The sources of this step's fields, from the world.
struct Frame {
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    mass: Vec<f64>,
    volume: Vec<f64>,
    branches: Vec<crate::physics::contact::branches::Branch>,
    periodic: Option<PeriodicBox>,
}

impl Frame {
    /// The fields of `spec` from this frame, on `threads`.
    fn sample(&self, spec: &FieldsSpec, threads: &rayon::ThreadPool) -> Vec<f64> {
        let src = Sources {
            pos: &self.pos,
            vel: &self.vel,
            mass: &self.mass,
            volume: &self.volume,
            branches: &self.branches,
        };
        threads.install(|| sample(spec, self.periodic.as_ref(), &src))
    }

    fn of(world: &mut World, step: u64) -> Result<Self> {
        let mut q =
            world.query_filtered::<(&Position, &Velocity, &Mass, &Radius), With<Particle>>();
        let rows: Vec<(Position, Velocity, Mass, Radius)> =
            q.iter(world).map(|(x, v, m, r)| (*x, *v, *m, *r)).collect();
        let mut walls = Vec::new();
        walls_by_index(&mut walls, world.query::<(&Wall, &WallIndex)>().iter(world));
        let periodic = world
            .get_resource::<PeriodicBox>()
            .copied()
            .filter(PeriodicBox::is_periodic);
        let pos: Vec<Position> = rows.iter().map(|r| r.0).collect();
        let rad: Vec<Radius> = rows.iter().map(|r| r.3).collect();
        let branches = if rows.is_empty() {
            Vec::new()
        } else {
            contact_branches(
                world.resource::<ContactStore>(),
                world.resource::<WallContactStore>(),
                &walls,
                (&pos, &rad),
                periodic.as_ref(),
            )
            .ok_or_else(|| {
                UnjamError::new(
                    ErrorKind::Layout,
                    format!(
                        "fields: the contact forces of step {step} were not recorded (the \
                         contact stage records them at the fields' steps)"
                    ),
                )
            })?
        };
        // In a shearing box each sphere and branch start is taken to its image in the box,
        // with that image's velocity (the grid's own wrap knows no sliding rows).
        let (pos, vel, branches) = match periodic.filter(|p| p.shear.is_some()) {
            None => (
                pos.iter().map(|p| p.0).collect(),
                rows.iter().map(|r| r.1.0).collect(),
                branches,
            ),
            Some(p) => (
                pos.iter().map(|x| p.wrap(x.0)).collect(),
                rows.iter().map(|r| p.wrap_velocity(r.0.0, r.1.0)).collect(),
                branches
                    .into_iter()
                    .map(|b| Branch {
                        start: p.wrap(b.start),
                        ..b
                    })
                    .collect(),
            ),
        };
        Ok(Self {
            pos,
            vel,
            mass: rows.iter().map(|r| r.2.0).collect(),
            volume: rad
                .iter()
                .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.0.powi(3))
                .collect(),
            branches,
            periodic,
        })
    }
}

/// The fields of `spec` at the state of `world` now (one sample, `COMPONENTS` sums per
/// point), as the writer takes them: the contact stage must have recorded this step's pair
/// forces ([`ForceRecording`](crate::physics::contact::ForceRecording)). For benches and
/// Rust users who sample on their own schedule.
pub fn sample_world(world: &mut World, spec: &FieldsSpec) -> Result<Vec<f64>> {
    let step = world.resource::<crate::world::SimClock>().step;
    let frame = Frame::of(world, step)?;
    let threads = world.resource::<crate::world::Threads>().0.clone();
    Ok(frame.sample(spec, &threads))
}

impl Fields {
    fn emit(&mut self, k: usize, time: f64) -> Result<()> {
        let spec = &self.specs[k];
        let window = std::mem::take(&mut self.pending.windows[k]);
        let points = window.fields();
        let units = self.scales.units;
        let stress_unit = units.density * units.gravity * units.diameter;
        if spec.dims() <= 1 {
            let log = self.csv.as_mut().expect("a profile opens fields.csv");
            for (p, f) in points.iter().enumerate() {
                let x = spec.point(p);
                let mut row = vec![
                    x.x,
                    x.y,
                    x.z,
                    f.density,
                    f.volume_fraction,
                    f.velocity.x,
                    f.velocity.y,
                    f.velocity.z,
                ];
                row.extend(f.kinetic);
                row.extend(f.contact);
                row.push(f.pressure());
                row.push(f.pressure() / stress_unit);
                let values: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
                log.write_line(&format!(
                    "{time:?},{:?},{},{},{}",
                    units.time(time),
                    spec.name,
                    window.samples,
                    values.join(",")
                ))?;
            }
            return Ok(());
        }
        let n = self.pending.files[k];
        let file = format!("fields/{}_{n:06}.vti", spec.name);
        let each = |f: &dyn Fn(&FieldPoint) -> Vec<f64>| -> Vec<f64> {
            points.iter().flat_map(f).collect()
        };
        let stress =
            |f: &FieldPoint| -> Vec<f64> { (0..9).map(|m| f.stress(m / 3, m % 3)).collect() };
        let arrays = [
            Array::F64("density", 1, each(&|f| vec![f.density])),
            Array::F64("volume_fraction", 1, each(&|f| vec![f.volume_fraction])),
            Array::F64("velocity", 3, each(&|f| f.velocity.to_array().to_vec())),
            Array::F64("kinetic_stress", 6, each(&|f| f.kinetic.to_vec())),
            Array::F64("contact_stress", 9, each(&|f| f.contact.to_vec())),
            Array::F64("stress", 9, each(&stress)),
            Array::F64("pressure", 1, each(&|f| vec![f.pressure()])),
            Array::F64(
                "pressure_star",
                1,
                each(&|f| vec![f.pressure() / stress_unit]),
            ),
        ];
        let h = spec.spacing();
        write_image_vti(
            &self.dir.join(&file),
            spec.point(0).to_array(),
            h.to_array(),
            spec.cells,
            &arrays,
        )?;
        self.pending.files[k] += 1;
        self.collections[k].push((time, file));
        write_pvd(
            &self.dir.join(format!("fields_{}.pvd", spec.name)),
            &self.collections[k],
        )
    }
}

// The stored symmetric order is the one the columns name.
const _: () = assert!(SYMMETRIC[4].0 == 1 && SYMMETRIC[4].1 == 2);

impl Writer for Fields {
    fn name(&self) -> &'static str {
        ENTRY.name
    }

    fn write(&mut self, at: &mut At) -> Result<()> {
        if at.initial {
            return Ok(());
        }
        let step = at.sim.steps();
        let stage = at.plan.stages.get(at.stage).map(|s| s.name());
        let samples = |s: &FieldsSpec| {
            step.is_multiple_of(s.every_steps)
                && (s.stages.is_empty() || stage.is_some_and(|n| s.stages.iter().any(|x| x == n)))
        };
        let due: Vec<bool> = self.specs.iter().map(samples).collect();
        let frame = if due.contains(&true) {
            Some(Frame::of(at.sim.world_mut(), step)?)
        } else {
            None
        };
        let threads = at.sim.world().resource::<crate::world::Threads>().0.clone();
        for (k, due) in due.into_iter().enumerate() {
            if let (true, Some(frame)) = (due, &frame) {
                let f = frame.sample(&self.specs[k], &threads);
                self.pending.windows[k].add(&f);
            }
            // A window is full after window / every samples.
            let spec = &self.specs[k];
            if self.pending.windows[k].samples >= spec.window_steps / spec.every_steps {
                self.emit(k, at.sim.time())?;
            }
        }
        Ok(())
    }

    /// A window never spans two stages: one still open when a stage ends is written then,
    /// with the samples it holds.
    fn stage_ended(&mut self, sim: &mut crate::simulation::Simulation) -> Result<()> {
        for k in 0..self.specs.len() {
            if self.pending.windows[k].samples > 0 {
                self.emit(k, sim.time())?;
            }
        }
        Ok(())
    }

    fn sync(&mut self) -> Result<u64> {
        match &mut self.csv {
            Some(log) => sync_csv(log),
            None => Ok(0),
        }
    }

    fn pending(&self) -> Result<Option<Vec<u8>>> {
        postcard::to_stdvec(&self.pending)
            .map(Some)
            .map_err(|e| io(format!("checkpoint: the fields' open windows: {e}")))
    }
}
