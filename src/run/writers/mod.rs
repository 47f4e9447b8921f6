//! The writers of a run folder, one type and one file each, behind [`Writer`]: `series.csv`
//! ([`series`]), `distributions.csv` ([`distributions`]), `removals.csv` ([`removals`]), the
//! ParaView snapshots ([`snapshots`]) and the coarse-grained fields ([`fields`]). [`WRITERS`] lists them, one line each; a run opens
//! those its plan asks for, in that order, and records at each checkpoint how far each one's
//! file is durable, under its name, so that a resumed run continues every file without a row
//! twice.
//!
//! A writer writes at one of two moments of the cycle after a step ([`Phase`]): with the
//! rows, histograms and events the step left (before the stages advance), or on the state
//! between steps (after them: the state the next step starts from, with any sphere an
//! insertion just placed). Its own [`Periodic`] trigger says at which steps.
//!
//! *Adding an output:* its encoder in `io/` if it is a new format, one file here with a type
//! that implements [`Writer`] and an [`Entry`], and that entry's line in [`WRITERS`].
//! Reads nothing and writes nothing by itself.

pub mod distributions;
pub mod fields;
pub mod removals;
pub mod series;
pub mod snapshots;

use std::path::Path;

use crate::error::Result;
use crate::io::series::CsvLog;
use crate::observe::columns::{FlowCounts, Scales};
use crate::observe::distributions::Distributions;
use crate::observe::sample::Sample;
use crate::observe::species::SpeciesSample;
use crate::physics::contact::WallLoad;
use crate::protocol::extract::ExtractionEvent;
use crate::run::extension::Extensions;
use crate::run::plan::RunSpec;
use crate::simulation::Simulation;
use crate::trigger::Periodic;

/// What a writer is opened with.
pub struct Open<'a> {
    /// The run folder (it exists).
    pub dir: &'a Path,
    /// The plan.
    pub plan: &'a RunSpec,
    /// The reduced units.
    pub scales: Scales,
    /// The extensions whose columns end each series row.
    pub extensions: &'a Extensions,
    /// For a resumed run: where it restarts, and how far this writer's file had been made
    /// durable at the checkpoint (`None` for a new run).
    pub resume: Option<Resume>,
    /// For a resumed run: what the writer held between writes at the checkpoint
    /// ([`Writer::pending`]; empty for a new run or a writer that holds nothing).
    pub pending: &'a [u8],
}

/// Where a resumed run restarts, for one writer.
#[derive(Debug, Clone, Copy)]
pub struct Resume {
    /// The step the checkpoint holds.
    pub step: u64,
    /// Its time, s.
    pub time: f64,
    /// The length the writer recorded at the checkpoint ([`Writer::sync`]).
    pub length: u64,
}

/// What one step left for the writers, taken from the recorder and the protocol once.
#[derive(Default)]
pub struct StepData {
    /// The series rows it sampled.
    pub rows: Vec<Sample>,
    /// The histograms of its detail rows.
    pub distributions: Vec<Distributions>,
    /// The wall loads of each row.
    pub wall_loads: Vec<Vec<WallLoad>>,
    /// The per-species values of each row.
    pub species: Vec<Vec<SpeciesSample>>,
    /// Its extraction events.
    pub events: Vec<ExtractionEvent>,
    /// Spheres extracted so far.
    pub removed: u64,
    /// Spheres inserted and deleted so far.
    pub flow: FlowCounts,
}

/// The moment of the cycle after a step at which a writer writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// With what the step left, before the stages advance (and, before the first step, the
    /// initial state).
    Rows,
    /// On the state between steps, after the stages advanced.
    State,
}

/// What a writer writes from.
pub struct At<'a> {
    /// The system.
    pub sim: &'a mut Simulation,
    /// The plan.
    pub plan: &'a RunSpec,
    /// The stage in force (its index in the plan).
    pub stage: usize,
    /// True once, before the first step: the initial state.
    pub initial: bool,
    /// What the step left (empty in the [`Phase::State`] pass).
    pub data: &'a StepData,
}

/// One output of a run folder.
pub trait Writer {
    /// The name its length is recorded under in a checkpoint.
    fn name(&self) -> &'static str;
    /// When in the cycle after a step it writes (default: with the rows the step left).
    fn phase(&self) -> Phase {
        Phase::Rows
    }
    /// At which steps it writes (default: every step, whatever the recorder took; the
    /// recorder's own trigger says when it samples).
    fn trigger(&self) -> Periodic {
        Periodic::every(1)
    }
    /// Writes what it writes at this step.
    fn write(&mut self, at: &mut At) -> Result<()>;
    /// A stage has just ended (default: nothing).
    fn stage_ended(&mut self, _sim: &mut Simulation) -> Result<()> {
        Ok(())
    }
    /// Writes the state now, whatever the trigger: a failed run's last state (default:
    /// nothing).
    fn write_now(&mut self, _sim: &mut Simulation) -> Result<()> {
        Ok(())
    }
    /// Makes its file durable and returns how far it goes, for a checkpoint.
    fn sync(&mut self) -> Result<u64>;
    /// What it holds between writes that a resumed run needs to write the same files (an
    /// open averaging window), encoded, for a checkpoint (default: nothing).
    fn pending(&self) -> Result<Option<Vec<u8>>> {
        Ok(None)
    }
}

/// How an [`Entry`] opens its writer.
pub type OpenFn = fn(&Open) -> Result<Option<Box<dyn Writer>>>;

/// One line of [`WRITERS`]: a writer's name and how to open it (`None` when the plan writes
/// no such file).
pub struct Entry {
    /// The name its length is recorded under ([`Writer::name`]).
    pub name: &'static str,
    /// Creates its file for a new run, or reopens it cut back to the recorded length.
    pub open: OpenFn,
}

/// Every writer, in the order they write.
pub const WRITERS: &[Entry] = &[
    series::ENTRY,
    distributions::ENTRY,
    removals::ENTRY,
    snapshots::ENTRY,
    fields::ENTRY,
];

/// A CSV writer's log: created with `header` for a new run, or reopened cut back to the
/// length recorded at the checkpoint (`o.resume`).
pub fn open_csv(o: &Open, name: &str, header: &[&str]) -> Result<CsvLog> {
    let path = o.dir.join(name);
    match o.resume {
        None => CsvLog::create(&path, header),
        Some(r) => CsvLog::resume(&path, r.length, header),
    }
}

/// Makes a CSV writer's log durable and returns its length ([`Writer::sync`]).
pub fn sync_csv(log: &mut CsvLog) -> Result<u64> {
    log.sync()?;
    Ok(log.len())
}
