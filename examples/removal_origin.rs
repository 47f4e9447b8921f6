//! Where the removed spheres came from, against the φ cuboid: the paper defines α by counts
//! in its control cuboid, α = N*_e/(Δt_e N*_0), with N*_e the spheres removed per event from
//! inside the cuboid and N*_0 the spheres in it at the start, while a run removes from the
//! whole bottom half of the box. This counts, per extraction event of the first regime
//! (t* < the cuboid φ fit's t_c), how many of the removed spheres had their centre in the
//! cuboid, using their positions in the latest particle snapshot at or before the event.
//!
//!   cargo run --release --example removal_origin -- RUN_DIR [RUN_DIR...] > origin.csv
//!
//! Reads each run's manifest, `removals.csv`, `particles.pvd` and the snapshots it lists
//! (`particles_*.vtu`: id and centre), and its series (the φ fit). Writes CSV to stdout: run,
//! μ_p, events counted, removed per event N_e, removed from inside the cuboid per event N*_e,
//! N*_0, the fraction N*_e/N_e, α* = N*_e/(Δt_e N*_0), the fitted α, and the largest time
//! between an event and the snapshot its positions came from (t*).

use std::collections::HashMap;

use glam::DVec3;
use unjam::io::vtk::{read_points_vtu, read_pvd};
use unjam::report::analysis::analyse;
use unjam::report::load::load_run;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        return Err("usage: removal_origin RUN_DIR [RUN_DIR...]".into());
    }
    println!("run,mu,events,n_e,n_e_cuboid,n0_cuboid,fraction,alpha_cuboid,alpha_fit,max_lag_star");
    for dir in &dirs {
        let dir = std::path::Path::new(dir);
        let run = load_run(dir)?;
        let c = run
            .cuboid()
            .ok_or_else(|| format!("{}: no φ cuboid", dir.display()))?;
        let a = analyse(&run);
        let t_c = a.values.get("t_c").copied().unwrap_or(f64::NAN);
        let alpha = a.values.get("alpha").copied().unwrap_or(f64::NAN);
        // The snapshots: t* since the start of extraction, and id → centre.
        let mut snaps: Vec<(f64, HashMap<u64, DVec3>)> = Vec::new();
        for (time, file) in read_pvd(&dir.join("particles.pvd"))? {
            let t = time / run.tau - run.t0;
            if t < -1e-9 || t > t_c {
                continue;
            }
            let f = read_points_vtu(&dir.join(&file))?;
            let ids = f.array("id")?;
            let map = ids
                .iter()
                .zip(&f.points)
                .map(|(i, p)| (*i as u64, DVec3::from_array(*p)))
                .collect();
            snaps.push((t, map));
        }
        let Some(first) = snaps.first() else {
            return Err(format!(
                "{}: no snapshot from the start of extraction",
                dir.display()
            )
            .into());
        };
        let n0 = first.1.values().filter(|x| c.contains(**x)).count();
        let text = std::fs::read_to_string(dir.join("removals.csv"))?;
        let (mut events, mut removed, mut inside, mut lag) = (0usize, 0usize, 0usize, 0.0f64);
        for line in text.lines().skip(1) {
            let cells: Vec<&str> = line.split(',').collect();
            let t = cells[1].parse::<f64>()? - run.t0;
            if t > t_c {
                break;
            }
            let Some((ts, map)) = snaps.iter().rev().find(|(ts, _)| *ts <= t + 1e-9) else {
                continue;
            };
            lag = lag.max(t - ts);
            events += 1;
            for id in cells[5].split_whitespace() {
                removed += 1;
                if map.get(&id.parse()?).is_some_and(|x| c.contains(*x)) {
                    inside += 1;
                }
            }
        }
        let per = |n: usize| n as f64 / events.max(1) as f64;
        println!(
            "{},{},{events},{:.3},{:.3},{n0},{:.4},{:.4e},{:.4e},{lag:.2}",
            run.name,
            run.mu,
            per(removed),
            per(inside),
            inside as f64 / removed.max(1) as f64,
            per(inside) / (run.dt_e * n0 as f64),
            alpha
        );
    }
    Ok(())
}
