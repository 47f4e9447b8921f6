//! `unjam plot`: any columns of the `series.csv` of one or more runs against another column,
//! as one PNG and one SVG panel ([`plot::save`](crate::report::plot::save)). The figure
//! of a scenario that has no report of its own: a discharge (`outflow_mass_kg` against
//! `time_s`), a wall's load against the fill, a packing fraction against time.
//!
//! Reads the run folders' `series.csv` (found as `unjam report` finds runs); writes the two
//! files. A column that is not there is an error naming the columns there are.

use std::path::{Path, PathBuf};

use crate::error::{Result, UnjamError};
use crate::report::load::{Table, find_runs};
use crate::report::plot::{Curve, Figure, Mark, save};

/// What to draw.
#[derive(Debug, Clone)]
pub struct SeriesPlot {
    /// The x column.
    pub x: String,
    /// The y columns (one curve per run and column).
    pub y: Vec<String>,
    /// Logarithmic y axis (rows with y ≤ 0 are left out).
    pub log_y: bool,
    /// Logarithmic x axis (rows with x ≤ 0 are left out).
    pub log_x: bool,
    /// Draw points instead of lines.
    pub points: bool,
}

/// Ten distinguishable colours (the "tab10" palette), for runs and columns in turn.
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The column `name` of `table`, or an error naming the file and the columns it has.
fn column<'a>(table: &'a Table, name: &str, file: &Path) -> Result<&'a [f64]> {
    table.col(name).ok_or_else(|| {
        UnjamError::invalid(format!(
            "{}: no column `{name}`; the columns are: {}",
            file.display(),
            table.columns.join(", ")
        ))
    })
}

/// Draws `what` for the runs under `inputs` (run folders, or folders of them) into
/// `<stem>.png` and `<stem>.svg`; returns both paths.
pub fn plot_series(inputs: &[PathBuf], what: &SeriesPlot, stem: &Path) -> Result<Vec<PathBuf>> {
    if what.y.is_empty() {
        return Err(UnjamError::invalid("plot: give at least one --y COLUMN"));
    }
    let runs = find_runs(inputs)?;
    let mut curves = Vec::new();
    for run in &runs {
        let file = run.join("series.csv");
        let table = Table::read(&file)?;
        let x = column(&table, &what.x, &file)?;
        let name = run.file_name().map_or_else(
            || run.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        for y_name in &what.y {
            let y = column(&table, y_name, &file)?;
            let label = match (runs.len(), what.y.len()) {
                (1, 1) => None,
                (1, _) => Some(y_name.clone()),
                (_, 1) => Some(name.clone()),
                _ => Some(format!("{name}: {y_name}")),
            };
            curves.push(Curve {
                label,
                colour: PALETTE[curves.len() % PALETTE.len()],
                points: x.iter().copied().zip(y.iter().copied()).collect(),
                mark: if what.points {
                    Mark::Points
                } else {
                    Mark::Line
                },
            });
        }
    }
    // Nothing drawable (every value NaN, or none positive on a logarithmic axis): an empty
    // figure would say nothing, so the plot says why instead.
    let drawable = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!what.log_x || x > 0.0) && (!what.log_y || y > 0.0)
    };
    if !curves
        .iter()
        .any(|c| c.points.iter().any(|&(x, y)| drawable(x, y)))
    {
        let log = if what.log_y || what.log_x {
            " (a logarithmic axis drops values ≤ 0)"
        } else {
            ""
        };
        return Err(UnjamError::invalid(format!(
            "plot: no point of {} against {} can be drawn: every value is NaN or infinite{log} \
             (phi_centres, for one, is NaN in a run sampled without a phi_region)",
            what.y.join(", "),
            what.x
        )));
    }
    let title = runs.first().map_or_else(String::new, |r| {
        if runs.len() == 1 {
            r.display().to_string()
        } else {
            format!("{} runs", runs.len())
        }
    });
    let fig = Figure {
        title,
        x_label: what.x.clone(),
        y_label: what.y.join(", "),
        curves,
        log_x: what.log_x,
        log_y: what.log_y,
        ..Default::default()
    };
    save(&fig, stem)
}

/// The default file stem: `<first input>/plot_<y>_vs_<x>` (several y columns joined by `+`).
pub fn default_stem(inputs: &[PathBuf], what: &SeriesPlot) -> PathBuf {
    let dir = inputs
        .first()
        .cloned()
        .unwrap_or_else(|| PathBuf::from("."));
    dir.join(format!("plot_{}_vs_{}", what.y.join("+"), what.x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_dir(root: &Path, name: &str, rows: &[(f64, f64)]) -> PathBuf {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("manifest.ron"), "()").unwrap();
        let mut csv = String::from("time_s,outflow_mass_kg\n");
        for (t, m) in rows {
            csv.push_str(&format!("{t},{m}\n"));
        }
        std::fs::write(dir.join("series.csv"), csv).unwrap();
        dir
    }

    #[test]
    fn draws_the_columns_of_several_runs_and_names_a_missing_column() {
        let root = std::env::temp_dir().join(format!("unjam-plot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        run_dir(&root, "a", &[(0.0, 0.0), (0.1, 1e-4), (0.2, 2e-4)]);
        run_dir(&root, "b", &[(0.0, 0.0), (0.1, 2e-4), (0.2, 4e-4)]);
        let what = SeriesPlot {
            x: "time_s".into(),
            y: vec!["outflow_mass_kg".into()],
            log_y: false,
            log_x: false,
            points: false,
        };
        let files = plot_series(std::slice::from_ref(&root), &what, &root.join("p")).unwrap();
        assert_eq!(files.len(), 2);
        for f in &files {
            assert!(
                std::fs::metadata(f).unwrap().len() > 1000,
                "{}",
                f.display()
            );
        }
        let svg = std::fs::read_to_string(root.join("p.svg")).unwrap();
        // plotters writes each text on a line of its own.
        assert!(
            svg.contains("\na\n</text>") && svg.contains("\nb\n</text>"),
            "a legend entry per run"
        );
        let bad = SeriesPlot {
            y: vec!["outflow".into()],
            ..what
        };
        let e = plot_series(std::slice::from_ref(&root), &bad, &root.join("q")).unwrap_err();
        assert!(
            e.message.contains("no column `outflow`") && e.message.contains("outflow_mass_kg"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&root);
    }
}
