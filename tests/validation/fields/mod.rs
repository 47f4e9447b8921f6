//! The coarse-grained fields of a column at rest (`scenarios/validation/resting_column_fields.rhai`):
//! 2000 frictional spheres settled on a floor in a box periodic in x and y, so that the floor
//! alone carries the weight. One run serves every claim of this folder (it runs once, on
//! first use); each file checks one.

mod kernel_width;
mod mass;
mod virial;
mod wall_load;
mod weight_above;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use unjam::scenario::{RunEnv, Session, run_script};

/// g, m/s².
pub const G: f64 = 9.81;
/// The box's footprint, m² (8 mm × 8 mm).
pub const AREA: f64 = 64e-6;
/// The spheres' total mass, kg: 2000 of d = 1 mm, ρ = 2500 kg/m³.
pub fn total_mass() -> f64 {
    2000.0 * 2500.0 * std::f64::consts::PI / 6.0 * 1e-9
}

/// One window of one fields output: its points' rows, by column.
pub struct Window {
    pub samples: u64,
    pub rows: Vec<BTreeMap<String, f64>>,
}

impl Window {
    /// Column `c` at every point.
    pub fn col(&self, c: &str) -> Vec<f64> {
        self.rows.iter().map(|r| r[c]).collect()
    }

    /// The grid spacing along z, m.
    pub fn dz(&self) -> f64 {
        self.rows[1]["z"] - self.rows[0]["z"]
    }

    /// σ_zz = σᵏ_zz + σᶜ_zz at every point, Pa.
    pub fn szz(&self) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r["kinetic_zz"] + r["contact_zz"])
            .collect()
    }

    /// The point nearest height z, m.
    pub fn at(&self, z: f64) -> usize {
        (0..self.rows.len())
            .min_by(|&a, &b| {
                (self.rows[a]["z"] - z)
                    .abs()
                    .total_cmp(&(self.rows[b]["z"] - z).abs())
            })
            .unwrap()
    }
}

/// The run: its folder, and the windows of `fields.csv` by output name, in time order.
pub struct Column {
    pub dir: PathBuf,
    pub windows: BTreeMap<String, Vec<Window>>,
}

/// The run, made once.
pub fn column() -> &'static Column {
    static RUN: OnceLock<Column> = OnceLock::new();
    RUN.get_or_init(|| {
        let out =
            std::env::temp_dir().join(format!("unjam-validation-fields-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/validation/resting_column_fields.rhai");
        let env = RunEnv {
            threads: 1,
            quiet: true,
            ..RunEnv::new(&out, "resting_column_fields")
        };
        let text = std::fs::read_to_string(&path).unwrap();
        let _ =
            run_script(&path, &text, Session::new(env).unwrap()).unwrap_or_else(|e| panic!("{e}"));
        let dir = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .find(|e| e.path().join("fields.csv").exists())
            .unwrap()
            .path();
        let mut r = csv::Reader::from_path(dir.join("fields.csv")).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let mut windows: BTreeMap<String, Vec<Window>> = BTreeMap::new();
        let mut last: Option<(String, String)> = None;
        for rec in r.records() {
            let rec = rec.unwrap();
            let (name, time) = (rec[2].to_string(), rec[0].to_string());
            let row: BTreeMap<String, f64> = header
                .iter()
                .zip(rec.iter())
                .filter(|(h, _)| h.as_str() != "name")
                .map(|(h, v)| (h.clone(), v.parse().unwrap()))
                .collect();
            let list = windows.entry(name.clone()).or_default();
            if last.as_ref() != Some(&(name.clone(), time.clone())) {
                list.push(Window {
                    samples: row["samples"] as u64,
                    rows: Vec::new(),
                });
            }
            list.last_mut().unwrap().rows.push(row);
            last = Some((name, time));
        }
        Column { dir, windows }
    })
}

/// The window of output `name` (the last one).
pub fn window(name: &str) -> &'static Window {
    column().windows[name].last().unwrap()
}

/// g ∫_z^∞ ρ dz' at every point (midpoint rule: half the point's own cell), Pa.
pub fn weight_above(w: &Window) -> Vec<f64> {
    let (rho, h) = (w.col("density"), w.dz());
    let mut out = vec![0.0; rho.len()];
    let mut acc = 0.0;
    for i in (0..rho.len()).rev() {
        out[i] = G * (acc + 0.5 * rho[i] * h);
        acc += rho[i] * h;
    }
    out
}
