//! The open writers of a run folder ([`writers`](crate::run::writers), one per file) and
//! what a checkpoint records of them. After each step the run calls [`Outputs::write_rows`]
//! (what the step left: taken once from the recorder's [`SampleBuffer`] and the protocol's
//! [`Extraction`], then handed to each writer of that phase whose trigger fires), then, once
//! the stages have advanced, [`Outputs::write_state`]; [`Outputs::sync`] makes every file
//! durable and records how far each goes ([`OutputState`]), so that a resumed run continues
//! them without a row twice.
//!
//! The writers run between steps, not in the step schedule: they do I/O that can fail and
//! whose position is part of a checkpoint, and the physics schedule stays free of both.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::observe::columns::Scales;
use crate::observe::sample::SampleBuffer;
use crate::protocol::extract::Extraction;
use crate::run::extension::Extensions;
use crate::run::plan::RunSpec;
use crate::run::writers::{At, Open, Phase, Resume, StepData, WRITERS, Writer};
use crate::simulation::Simulation;

pub use crate::run::writers::distributions::DISTRIBUTION_COLUMNS;
pub use crate::run::writers::removals::REMOVAL_COLUMNS;
pub use crate::run::writers::series::series_header;

/// How far each writer's file had been written and made durable at a checkpoint: (writer
/// name, length) in the order of [`WRITERS`], for the writers the plan opened; then what
/// a writer holds between writes, by name (the open averaging windows of the fields).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OutputState(pub Vec<(String, u64)>, pub Vec<(String, Vec<u8>)>);

/// The open writers of a run.
pub struct Outputs {
    writers: Vec<Box<dyn Writer>>,
}

impl Outputs {
    /// Creates the files of a new run in `dir` (which must exist).
    pub fn create(
        dir: &Path,
        plan: &RunSpec,
        scales: Scales,
        extensions: &Extensions,
    ) -> Result<Self> {
        let mut writers = Vec::new();
        for e in WRITERS {
            let o = Open {
                dir,
                plan,
                scales,
                extensions,
                resume: None,
                pending: &[],
            };
            writers.extend((e.open)(&o)?);
        }
        Ok(Self { writers })
    }

    /// Reopens the files of a run in `dir`, cut back to their lengths at the checkpoint of
    /// step `step` and time `time` (s).
    pub fn resume(
        dir: &Path,
        plan: &RunSpec,
        scales: Scales,
        (at, step, time): (&OutputState, u64, f64),
        extensions: &Extensions,
    ) -> Result<Self> {
        let mut writers = Vec::new();
        for e in WRITERS {
            // A writer the plan does not open has no length; one it opens must have one.
            let length = at.0.iter().find(|(n, _)| n == e.name).map(|&(_, l)| l);
            let pending =
                at.1.iter()
                    .find(|(n, _)| n == e.name)
                    .map(|(_, p)| p.as_slice());
            let o = Open {
                dir,
                plan,
                scales,
                extensions,
                resume: Some(Resume {
                    step,
                    time,
                    length: length.unwrap_or(0),
                }),
                pending: pending.unwrap_or_default(),
            };
            if let Some(w) = (e.open)(&o)? {
                if length.is_none() {
                    return Err(UnjamError::new(
                        ErrorKind::Io,
                        format!(
                            "the checkpoint records no length for {}: it was written for \
                             another plan",
                            e.name
                        ),
                    ));
                }
                writers.push(w);
            }
        }
        Ok(Self { writers })
    }

    /// Writes what the step left: its series rows (and, before the first step, the initial
    /// state's row), histograms and extraction events. `stage` is the stage in force.
    pub fn write_rows(
        &mut self,
        sim: &mut Simulation,
        plan: &RunSpec,
        stage: usize,
        initial: bool,
    ) -> Result<()> {
        let removed = sim.world().resource::<Extraction>().removed;
        let flow = sim
            .world()
            .get_resource::<crate::protocol::flow::Flow>()
            .map(|f| f.counts)
            .unwrap_or_default();
        let mut data = sim
            .resource_mut::<SampleBuffer>()
            .map(|mut b| StepData {
                rows: std::mem::take(&mut b.rows),
                distributions: std::mem::take(&mut b.distributions),
                wall_loads: std::mem::take(&mut b.wall_loads),
                species: std::mem::take(&mut b.species),
                ..Default::default()
            })
            .unwrap_or_default();
        data.removed = removed;
        data.flow = flow;
        data.events = sim
            .resource_mut::<Extraction>()
            .map(|mut e| std::mem::take(&mut e.log))
            .unwrap_or_default();
        self.write(Phase::Rows, sim, plan, stage, initial, &data)
    }

    /// Writes what writes on the state between steps (the periodic snapshots), once the
    /// stages have advanced.
    pub fn write_state(
        &mut self,
        sim: &mut Simulation,
        plan: &RunSpec,
        stage: usize,
    ) -> Result<()> {
        self.write(Phase::State, sim, plan, stage, false, &StepData::default())
    }

    fn write(
        &mut self,
        phase: Phase,
        sim: &mut Simulation,
        plan: &RunSpec,
        stage: usize,
        initial: bool,
        data: &StepData,
    ) -> Result<()> {
        let step = sim.steps();
        if (self.writers.iter()).any(|w| w.phase() == phase && w.trigger().fires(step)) {
            sim.share_contacts();
        }
        let mut at = At {
            sim,
            plan,
            stage,
            initial,
            data,
        };
        for w in &mut self.writers {
            if w.phase() == phase && w.trigger().fires(step) {
                w.write(&mut at)?;
            }
        }
        Ok(())
    }

    /// A stage has just ended (a snapshot, if the plan asks for one at each stage's end).
    pub fn stage_ended(&mut self, sim: &mut Simulation) -> Result<()> {
        sim.share_contacts();
        for w in &mut self.writers {
            w.stage_ended(sim)?;
        }
        Ok(())
    }

    /// The state now, whatever the triggers (a failed run's last state, for a look in
    /// ParaView), from the writers that write states.
    pub fn write_now(&mut self, sim: &mut Simulation) -> Result<()> {
        for w in &mut self.writers {
            w.write_now(sim)?;
        }
        Ok(())
    }

    /// Makes every file durable and returns how far each goes, for a checkpoint.
    pub fn sync(&mut self) -> Result<OutputState> {
        let mut lengths = Vec::new();
        let mut pending = Vec::new();
        for w in &mut self.writers {
            lengths.push((w.name().to_string(), w.sync()?));
            if let Some(p) = w.pending()? {
                pending.push((w.name().to_string(), p));
            }
        }
        Ok(OutputState(lengths, pending))
    }
}
