//! Reading run folders for the report: `manifest.ron` (μ_p, seed, stages, the extraction
//! settings), `series.csv` (by column name) and `distributions.csv`; and, for the studies that
//! recompute observables, the contact snapshots. Times are turned into t* since the start of
//! extraction, the paper's clock. Reads only; writes nothing.

use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, Result, UnjamError};
use crate::io::vtk::{PointFile, read_points_vtu, read_pvd};
use crate::observe::columns::name;
use crate::observe::distributions::Histogram;
use crate::run::manifest::{Manifest, Status};
use crate::run::plan::StageSpec;

fn err(path: &Path, msg: impl std::fmt::Display) -> UnjamError {
    UnjamError::new(ErrorKind::Io, format!("{}: {msg}", path.display()))
}

/// A CSV of numbers by column (non-numbers read as NaN).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names, in file order.
    pub columns: Vec<String>,
    /// Values per column.
    pub data: Vec<Vec<f64>>,
}

/// Files written before the recorder wrote NaN for them hold 0 in the count columns `chains`
/// and `rattlers` on rows without the costly observables (9 rows in 10): those become NaN
/// here, told by `coordination_no_rattlers` (measured on exactly those rows), so that a plateau is a mean
/// over measured rows only.
fn mask_unmeasured_counts(series: &mut Table) {
    let Some(k) = series
        .columns
        .iter()
        .position(|c| c == name::COORDINATION_NO_RATTLERS)
    else {
        return;
    };
    let measured: Vec<bool> = series.data[k].iter().map(|v| !v.is_nan()).collect();
    for column in [name::CHAINS, name::RATTLERS] {
        if let Some(c) = series.columns.iter().position(|c| c == column) {
            for (v, &m) in series.data[c].iter_mut().zip(&measured) {
                if !m {
                    *v = f64::NAN;
                }
            }
        }
    }
}

impl Table {
    /// Reads a CSV file with a header line (or its gzipped copy `path.gz`, see
    /// [`open_table`](crate::io::compressed::open_table)).
    pub fn read(path: &Path) -> Result<Self> {
        let file = crate::io::compressed::open_table(path).map_err(|e| err(path, e))?;
        let mut r = csv::Reader::from_reader(file);
        let columns: Vec<String> = r
            .headers()
            .map_err(|e| err(path, e))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut data = vec![Vec::new(); columns.len()];
        for (line, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| err(path, format!("line {}: {e}", line + 2)))?;
            for (k, v) in rec.iter().enumerate().take(columns.len()) {
                data[k].push(v.parse().unwrap_or(f64::NAN));
            }
        }
        Ok(Self { columns, data })
    }

    /// The values of `name`.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(&self.data[k])
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One histogram line of `distributions.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct DistRow {
    /// t* since the start of extraction.
    pub t: f64,
    /// `normal_force`, `zeta` or `chain_length`.
    pub kind: String,
    /// The histogram as the recorder made it (its `density` gives the PDF).
    pub hist: Histogram,
}

/// One run folder, read.
#[derive(Debug, Clone)]
pub struct RunData {
    /// Run name.
    pub name: String,
    /// Its folder.
    pub dir: PathBuf,
    /// μ_p of the extraction stage.
    pub mu: f64,
    /// Seed.
    pub seed: u64,
    /// The manifest.
    pub manifest: Manifest,
    /// Start of extraction, t* of the run clock.
    pub t0: f64,
    /// Extraction interval Δt_e, t*.
    pub dt_e: f64,
    /// Spheres removed per event N_e.
    pub n_e: u64,
    /// H0 (top of the column at the start of extraction), d.
    pub h0: f64,
    /// The time unit √(d/g), s.
    pub tau: f64,
    /// Time series; `t` holds t* since the start of extraction.
    pub series: Table,
    /// t* since the start of extraction, per row of `series`.
    pub t: Vec<f64>,
    /// Histograms, in file order.
    pub distributions: Vec<DistRow>,
}

impl RunData {
    /// The φ cuboid the run sampled in, if it had one.
    pub fn cuboid(&self) -> Option<crate::observe::region::Cuboid> {
        self.manifest.spec.sample.and_then(|s| s.cuboid)
    }

    /// The values of series column `name` during extraction (t ≥ 0) with their times; rows
    /// where it is not finite are left out.
    pub fn during(&self, name: &str) -> (Vec<f64>, Vec<f64>) {
        let Some(y) = self.series.col(name) else {
            return (Vec::new(), Vec::new());
        };
        self.t
            .iter()
            .zip(y)
            .filter(|(t, y)| **t >= -1e-9 && y.is_finite())
            .map(|(t, y)| (*t, *y))
            .unzip()
    }

    /// The value of `name` at the start of extraction (the last finite value at t ≤ 0).
    pub fn at_start(&self, name: &str) -> f64 {
        let Some(y) = self.series.col(name) else {
            return f64::NAN;
        };
        self.t
            .iter()
            .zip(y)
            .filter(|(t, y)| **t <= 1e-9 && y.is_finite())
            .map(|(_, y)| *y)
            .next_back()
            .unwrap_or(f64::NAN)
    }

    /// The histograms of `kind` during extraction.
    pub fn histograms<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a DistRow> + 'a {
        self.distributions
            .iter()
            .filter(move |d| d.kind == kind && d.t >= -1e-9)
    }

    /// The counts of the histograms of `kind` at t* ≥ `from`, summed bin by bin.
    pub fn summed_counts(&self, kind: &str, from: f64) -> Vec<u64> {
        let mut counts: Vec<u64> = Vec::new();
        for h in self.histograms(kind).filter(|h| h.t >= from) {
            if counts.len() < h.hist.counts.len() {
                counts.resize(h.hist.counts.len(), 0);
            }
            for (k, c) in h.hist.counts.iter().enumerate() {
                counts[k] += c;
            }
        }
        counts
    }

    /// The histogram of `kind` closest to t*.
    pub fn histogram_at<'a>(&'a self, kind: &'a str, t: f64) -> Option<&'a DistRow> {
        self.histograms(kind)
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
    }

    /// Duration of extraction, t*.
    pub fn duration(&self) -> f64 {
        self.t.iter().copied().fold(0.0, f64::max)
    }
}

/// The run folders under `inputs`: each input is a run folder (it holds `manifest.ron`) or
/// a folder of them (an output root, or a folder of roots from a job array), searched two
/// levels deep. Sorted by (μ_p, seed) after loading.
pub fn find_runs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    for input in inputs {
        if !input.is_dir() {
            return Err(err(input, "not a folder"));
        }
        if input.join("manifest.ron").exists() {
            found.push(input.clone());
            continue;
        }
        let before = found.len();
        for level in [1, 2] {
            if found.len() > before {
                break;
            }
            let mut dirs = vec![input.clone()];
            for _ in 0..level {
                let mut next = Vec::new();
                for d in &dirs {
                    let mut entries: Vec<PathBuf> = std::fs::read_dir(d)
                        .map_err(|e| err(d, e))?
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.is_dir())
                        .collect();
                    entries.sort();
                    next.extend(entries);
                }
                dirs = next;
            }
            found.extend(dirs.into_iter().filter(|d| d.join("manifest.ron").exists()));
        }
        if found.len() == before {
            // The user named the wrong folder: bad input, not a failed read.
            return Err(UnjamError::invalid(format!(
                "{}: holds no run folder (no manifest.ron one or two levels down)",
                input.display()
            )));
        }
    }
    Ok(found)
}

/// Calls `f(t*, contacts, particles)` for every contact snapshot of `run` from the start of
/// extraction on, in time order: `contacts` is its `snapshots/contacts_*.vtp` (points in id
/// order, the touching pairs as `connectivity`, with `normal_force`, `tangential_force` and
/// `normal_force_star`), `particles` the matching `particles_*.vtu` (radius, wall contacts, …).
pub fn for_each_contact_snapshot(
    run: &RunData,
    mut f: impl FnMut(f64, &PointFile, &PointFile) -> Result<()>,
) -> Result<()> {
    for (time, file) in read_pvd(&run.dir.join("contacts.pvd"))? {
        let t_star = time / run.tau - run.t0;
        if t_star < -1e-9 {
            continue;
        }
        let contacts = read_points_vtu(&run.dir.join(&file))?;
        let particles = read_points_vtu(
            &run.dir
                .join(file.replace("contacts_", "particles_"))
                .with_extension("vtu"),
        )?;
        f(t_star, &contacts, &particles)?;
    }
    Ok(())
}

/// Reads one run folder. It must have an extraction stage that has started.
pub fn load_run(dir: &Path) -> Result<RunData> {
    let manifest = Manifest::load(dir)?;
    let (stage, every, count) = manifest
        .spec
        .stages
        .iter()
        .enumerate()
        .find_map(|(k, s)| match s {
            StageSpec::Extract {
                every_steps, count, ..
            } => Some((k, *every_steps, *count)),
            _ => None,
        })
        .ok_or_else(|| err(dir, "the run has no extraction stage: nothing to report"))?;
    let units = crate::units::ReducedUnits {
        // The number-mean diameter (the run's own reduced units).
        diameter: manifest
            .spec
            .mean_diameter()
            .ok_or_else(|| err(dir, "no particle size in the plan"))?,
        gravity: manifest.spec.gravity.length(),
        density: manifest
            .spec
            .material
            .as_ref()
            .map_or(2500.0, |m| m.density),
    };
    // The extraction stage's report once it ended; while it runs, the settle stage's end.
    let start = match manifest.stages.get(stage) {
        Some(r) => Some((r.start_time, r.extraction.map(|e| e.0))),
        None if manifest.stages.len() == stage => manifest
            .stages
            .last()
            .map(|r| (r.start_time + r.duration, None)),
        None => None,
    };
    let Some((t0_s, h0)) = start else {
        return Err(err(dir, "extraction has not started yet"));
    };
    if let Status::Failed(why) = &manifest.status {
        eprintln!(
            "warning: {}: the run failed ({why}); reporting what it wrote",
            dir.display()
        );
    }
    let mut series = Table::read(&dir.join("series.csv"))?;
    // A series of its header alone (cut before its first row, or emptied): nothing to report.
    if series.col(name::TIME_S).is_some_and(|t| t.is_empty()) {
        return Err(err(
            &dir.join("series.csv"),
            "holds its header but no row: the run wrote no sample to report",
        ));
    }
    mask_unmeasured_counts(&mut series);
    let t0 = units.time(t0_s);
    let t: Vec<f64> = series
        .col(name::TIME_S)
        .ok_or_else(|| err(&dir.join("series.csv"), "no time_s column"))?
        .iter()
        .map(|&s| units.time(s) - t0)
        .collect();
    let h0 = match h0 {
        Some(h) => units.length(h),
        None => {
            let top = series.col(name::TOP_D).unwrap_or(&[]);
            t.iter()
                .zip(top)
                .filter(|(t, _)| **t <= 1e-9)
                .map(|(_, h)| *h)
                .next_back()
                .unwrap_or(f64::NAN)
        }
    };
    let distributions = read_distributions(&dir.join("distributions.csv"), t0)?;
    Ok(RunData {
        name: manifest.name.clone(),
        dir: dir.to_path_buf(),
        mu: manifest.contact_now.sliding_friction,
        seed: manifest.spec.seed,
        t0,
        dt_e: units.time(every as f64 * manifest.spec.dt),
        n_e: count as u64,
        h0,
        tau: units.time_unit(),
        series,
        t,
        distributions,
        manifest,
    })
}

fn read_distributions(path: &Path, t0: f64) -> Result<Vec<DistRow>> {
    if !crate::io::compressed::table_exists(path) {
        return Ok(Vec::new());
    }
    let file = crate::io::compressed::open_table(path).map_err(|e| err(path, e))?;
    let mut r = csv::Reader::from_reader(file);
    let mut out = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let bad = |what: &str| err(path, format!("line {}: {what}", line + 2));
        let rec = rec.map_err(|e| bad(&e.to_string()))?;
        let num = |k: usize| -> Result<f64> {
            rec.get(k)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(&format!("column {} is not a number", k + 1)))
        };
        let counts = rec
            .get(7)
            .unwrap_or("")
            .split_whitespace()
            .map(|c| c.parse::<u64>())
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| bad(&format!("counts: {e}")))?;
        out.push(DistRow {
            t: num(1)? - t0,
            kind: rec.get(2).unwrap_or("").to_string(),
            hist: Histogram {
                n: num(3)? as u64,
                mean: num(4)?,
                width: num(5)?,
                overflow: num(6)? as u64,
                counts,
            },
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An old file's chain count of 0 on a row without the costly observables is "not
    /// measured", not "no chains": only measured rows (and a real 0 on one of them) survive.
    #[test]
    fn unmeasured_counts_become_nan_and_measured_zeros_stay() {
        let nan = f64::NAN;
        let mut t = Table {
            columns: vec![
                "coordination_no_rattlers".into(),
                "chains".into(),
                "rattlers".into(),
            ],
            data: vec![
                vec![4.5, nan, nan, 4.4, nan],
                vec![4000.0, 0.0, 0.0, 0.0, 0.0],
                vec![120.0, 0.0, 0.0, 118.0, 0.0],
            ],
        };
        mask_unmeasured_counts(&mut t);
        let chains = t.col(name::CHAINS).unwrap();
        assert_eq!(chains[0], 4000.0);
        assert_eq!(chains[3], 0.0, "a measured 0 is kept");
        assert!(chains[1].is_nan() && chains[2].is_nan() && chains[4].is_nan());
        let finite: Vec<f64> = t
            .col(name::RATTLERS)
            .unwrap()
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        assert_eq!(finite, vec![120.0, 118.0]);
    }
}
