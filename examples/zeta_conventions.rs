//! The plasticity index ζ = f_t/(μ_p f_n) of a finished run's contact snapshots, averaged in
//! the ways the paper's ⟨ζ⟩ could mean: over every contact with f_n > 0 (what `unjam` records),
//! over the strong and the weak network (f_n above or below ⟨f_n⟩, Radjai et al. 1998), force
//! weighted (Σ f_t / μ_p Σ f_n), over the contacts whose midpoint lies inside the run's φ
//! cuboid (the paper's: 2 d from the walls and the floor, up to 25 d), over the contacts that do not slide (ζ < 0.999),
//! and the median.
//!
//!   cargo run --release --example zeta_conventions -- RUN_DIR [RUN_DIR...] > zeta.csv
//!
//! Reads each run's manifest (μ_p, t*, the start of extraction, the cuboid), `contacts.pvd` and
//! the `snapshots/contacts_*.vtp` it lists (points in id order, the touching pairs with f_n and
//! |f_t|). Writes CSV to stdout: run, μ_p, t*, contacts, then one column per average.

use std::path::Path;

use glam::DVec3;
use unjam::io::vtk::{read_points_vtu, read_pvd};
use unjam::report::load::load_run;

/// The averages, in the order of the CSV columns after `contacts`.
const COLUMNS: [&str; 7] = [
    "all",
    "strong",
    "weak",
    "force_weighted",
    "cuboid",
    "not_sliding",
    "median",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        return Err("usage: zeta_conventions RUN_DIR [RUN_DIR...]".into());
    }
    println!("run,mu,time_star,contacts,{}", COLUMNS.join(","));
    for dir in dirs {
        let dir = Path::new(&dir);
        let run = load_run(dir)?;
        let cuboid = run
            .manifest
            .spec
            .sample
            .and_then(|s| s.cuboid)
            .ok_or("the run has no φ cuboid")?;
        for (time, file) in read_pvd(&dir.join("contacts.pvd"))? {
            let t_star = time / run.tau - run.t0;
            if t_star < -1e-9 {
                continue;
            }
            let c = read_points_vtu(&dir.join(&file))?;
            let get = |k: &str| {
                c.arrays
                    .get(k)
                    .map(|a| &a.1)
                    .ok_or(format!("{file}: no {k}"))
            };
            let (pairs, f_n, f_t) = (
                get("connectivity")?,
                get("normal_force")?,
                get("tangential_force")?,
            );
            let mut z = Vec::new();
            let (mut sum_n, mut sum_t, mut n_pos) = (0.0, 0.0, 0usize);
            for ((p, &n), &t) in pairs.chunks_exact(2).zip(f_n).zip(f_t) {
                if n > 0.0 {
                    let a = c.points[p[0] as usize];
                    let b = c.points[p[1] as usize];
                    let m = [
                        0.5 * (a[0] + b[0]),
                        0.5 * (a[1] + b[1]),
                        0.5 * (a[2] + b[2]),
                    ];
                    let inside = DVec3::from(m).cmpgt(cuboid.lo).all()
                        && DVec3::from(m).cmplt(cuboid.hi).all();
                    z.push((n, t / (run.mu * n), inside));
                    sum_n += n;
                    sum_t += t;
                    n_pos += 1;
                }
            }
            if n_pos == 0 {
                continue;
            }
            let f_mean = sum_n / n_pos as f64;
            let mean = |keep: &dyn Fn(&(f64, f64, bool)) -> bool| {
                let (s, k) = z
                    .iter()
                    .filter(|e| keep(e))
                    .fold((0.0, 0usize), |(s, k), e| (s + e.1, k + 1));
                s / k.max(1) as f64
            };
            let mut sorted: Vec<f64> = z.iter().map(|e| e.1).collect();
            sorted.sort_by(f64::total_cmp);
            let values = [
                mean(&|_| true),
                mean(&|e| e.0 > f_mean),
                mean(&|e| e.0 <= f_mean),
                sum_t / (run.mu * sum_n),
                mean(&|e| e.2),
                mean(&|e| e.1 < 0.999),
                sorted[sorted.len() / 2],
            ];
            let cells: Vec<String> = values.iter().map(|v| format!("{v:.4}")).collect();
            println!(
                "{},{},{t_star:.2},{n_pos},{}",
                run.name,
                run.mu,
                cells.join(",")
            );
        }
    }
    Ok(())
}
