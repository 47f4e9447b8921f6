//! `manifest.ron`: what a run is (every parameter after overrides, derived constants, code
//! version) and where it stands (running / finished / failed, steps, wall time). Rewritten
//! atomically at the start, at every checkpoint and at the end, so it always says where a
//! killed run stopped.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::atomic::write_atomic;
use crate::run::plan::RunSpec;

/// Where a run stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Status {
    /// Started and not finished (a killed run stays here: resume it).
    Running,
    /// Every stage done.
    Finished,
    /// Stopped by an error.
    Failed(String),
}

/// Collision time and restitution of one contact kind.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// Effective mass, kg.
    pub effective_mass: f64,
    /// Duration of a head-on collision, s.
    pub collision_time: f64,
    /// Normal restitution.
    pub restitution: f64,
    /// The impact speed the collision is taken at, m/s (a nonlinear law's t_col depends on
    /// it: √(2 g d), a fall through one diameter of the run's first spheres; None for the
    /// linear law, whose t_col and e do not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact_speed: Option<f64>,
}

/// Constants derived from the parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Derived {
    /// The contact constants used (after the collision rule and the ratios).
    pub contact: crate::world::ContactParams,
    /// Reference particle mass, kg.
    pub particle_mass: f64,
    /// Particle–particle collision (m_eff = m/2); None if overdamped.
    pub pair: Option<Collision>,
    /// Particle–wall collision (m_eff = m).
    pub wall: Option<Collision>,
    /// Stability limit of the explicit step, s.
    pub stability_limit: f64,
    /// The contact mode that sets it.
    pub stiffest: String,
    /// The whole-sphere check of fixed worst cases at the run's Δt, made before a packing
    /// exists (see [`observe::stability::worst_cases`](crate::observe::stability::worst_cases)).
    #[serde(default)]
    pub worst_cases: Vec<WorstCase>,
    /// The Rayleigh time step of the smallest sphere of a Hertz material, s (for comparison
    /// with other codes; the check uses `stability_limit`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rayleigh_time_step: Option<f64>,
    /// The laws of every pair of materials and the kernel that evaluates them, one line per
    /// pair: `"glass–glass: linear/linear/spring, batched-avx2 kernel (walls: scalar)"`.
    #[serde(default)]
    pub laws: Vec<String>,
    /// The whole material table, names and constants of every pair (runs with more than
    /// one material; `contact` is that of the first material with itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materials: Option<crate::world::Materials>,
}

/// One fixed configuration of the whole-sphere stability check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCase {
    /// What it is.
    pub case: String,
    /// λ_max of its block at the run's Δt (stable below 4).
    pub lambda: f64,
    /// The longest step it passes, s.
    pub limit: f64,
}

/// One finished stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// Stage name.
    pub name: String,
    /// Physical time at the start, s.
    pub start_time: f64,
    /// Duration, s.
    pub duration: f64,
    /// Steps.
    pub steps: u64,
    /// For `run_until`: whether the criterion was met (false: stopped at max_time).
    pub converged: Option<bool>,
    /// Particles at the end.
    pub particles: usize,
    /// Column height max(z + R) at the end, m.
    pub top: f64,
    /// For extraction: H0 (m), the height below which candidates lie (m), particles removed.
    pub extraction: Option<(f64, f64, u64)>,
    /// The whole-sphere stability check of the contacts at the end (see
    /// [`observe::stability`](crate::observe::stability)); absent in manifests written
    /// before it existed.
    #[serde(default)]
    pub stability: Option<crate::observe::stability::StabilityCheck>,
    /// φ by centre count in the sampled cuboid at the end (the run's `phi_centres` column;
    /// NaN without a cuboid); absent in manifests written before it was recorded.
    #[serde(default)]
    pub phi_centres: Option<f64>,
    /// Mean contacts per sphere (walls excluded) at the end; absent in older manifests.
    #[serde(default)]
    pub coordination: Option<f64>,
}

/// The manifest of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Run name.
    pub name: String,
    /// Where it stands.
    pub status: Status,
    /// The script (path as given) and its declared parameters after overrides.
    pub script: String,
    /// Parameter values as the script saw them.
    pub parameters: BTreeMap<String, String>,
    /// The `--set` overrides.
    pub overrides: Vec<String>,
    /// The plan.
    pub spec: RunSpec,
    /// Derived constants.
    pub derived: Derived,
    /// The contact constants in force now (protocol stages may change friction).
    pub contact_now: crate::world::ContactParams,
    /// The whole material table as it is now (runs with more than one material).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materials_now: Option<crate::world::Materials>,
    /// Threads used.
    pub threads: usize,
    /// Code version: crate version and git commit.
    pub code_version: String,
    /// Start (RFC 3339, UTC).
    pub started: String,
    /// Last update or end (RFC 3339, UTC).
    pub updated: String,
    /// Steps done.
    pub steps: u64,
    /// Physical time, s.
    pub time: f64,
    /// Wall time so far, s (all sessions, resumes included).
    pub wall_time_s: f64,
    /// Times the run was resumed.
    pub resumed: u32,
    /// Particles now.
    pub particles: usize,
    /// Neighbour-list rebuilds.
    pub rebuilds: u64,
    /// Finished stages.
    pub stages: Vec<StageReport>,
    /// Hash of the final particle state (bits of positions and velocities in id order).
    pub state_hash: Option<String>,
    /// Wall time per schedule stage, s (this session).
    pub profile: Vec<(String, f64)>,
    /// Files of the run, relative to its folder.
    pub files: Vec<String>,
    /// A run over several ranks: how many, and how evenly the contact stage's work fell on
    /// them (this session). Absent in a run of one process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranks: Option<RankReport>,
}

/// The ranks of a decomposed run, in its manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RankReport {
    /// Ranks (processes).
    pub ranks: usize,
    /// The work of the contact stage's busiest rank over the mean, averaged over the steps
    /// of this session (1: an even cut; the cut is one of whole blocks, made anew each step).
    pub imbalance_mean: f64,
    /// Its largest value at one step.
    pub imbalance_worst: f64,
}

impl Manifest {
    /// Writes `dir/manifest.ron` atomically.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let text = ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("manifest: {e}")))?;
        write_atomic(&dir.join("manifest.ron"), text.as_bytes())
    }

    /// Reads `dir/manifest.ron`.
    pub fn load(dir: &Path) -> Result<Self> {
        let p = dir.join("manifest.ron");
        let text = std::fs::read_to_string(&p)
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", p.display())))?;
        ron::from_str(&text)
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", p.display())))
    }
}

/// Now, RFC 3339 UTC to the second.
pub fn now() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
}

/// The crate version and the git commit it was built from (if known).
pub fn code_version() -> String {
    format!(
        "unjam {} ({})",
        env!("CARGO_PKG_VERSION"),
        option_env!("UNJAM_GIT_HASH").unwrap_or("git commit unknown")
    )
}

/// What `unjam` records in the output root (`session.ron`), so that `--resume` re-runs the same script with
/// the same overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionRecord {
    /// The script path as given.
    pub script: String,
    /// The `--set` overrides as given (`name=value`).
    pub overrides: Vec<String>,
    /// Start time (RFC 3339).
    pub started: String,
}
