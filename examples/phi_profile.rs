//! φ(z, t) and Z(z, t) of a column run, from each particle snapshot, in horizontal slabs:
//! the packing fraction by centre count and the mean contacts per sphere (walls included), in
//! the core (the run's φ cuboid footprint, 2 d from the side walls) and in the wall layer (the
//! rest of the box's footprint, the box taken to span 0 to the cuboid's far edge plus its near
//! margin, as paper.rhai samples). It shows where a change of φ in the cuboid happens: inside
//! the extraction region (below H0/2) or above it, against the walls or in the core.
//! docs/paper-reproduction.md uses it for the compaction after t_c and the Δt comparison.
//!
//!   cargo run --release --example phi_profile -- [--slab D] RUN_DIR [RUN_DIR...] > profile.csv
//!
//! Reads each run's manifest (the cuboid, the start of extraction, H0) and `particles.pvd`
//! with the snapshots it lists (`particles_*.vtu`: centres and radii). Writes CSV to stdout:
//! run, t* since the start of extraction, the slab's bottom and top (d), the spheres whose
//! centres lie in it, and φ. Slabs run from the cuboid's floor (2 d) up to the column's top
//! at t* = 0, `--slab` d tall (default 5).

use glam::DVec3;
use unjam::io::vtk::{read_points_vtu, read_pvd};
use unjam::observe::region::Cuboid;
use unjam::report::load::load_run;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut slab = 5.0;
    if let Some(k) = args.iter().position(|a| a == "--slab") {
        slab = args
            .get(k + 1)
            .and_then(|s| s.parse().ok())
            .filter(|s: &f64| *s > 0.0)
            .ok_or("--slab takes a height in d, > 0")?;
        args.drain(k..k + 2);
    }
    if args.is_empty() {
        return Err("usage: phi_profile [--slab D] RUN_DIR [RUN_DIR...]".into());
    }
    // Every run's manifest, cuboid and snapshot list first, so that a wrong folder is
    // refused before anything is written.
    let mut runs = Vec::new();
    for dir in &args {
        let dir = std::path::Path::new(dir);
        let run = load_run(dir)?;
        let c = run
            .cuboid()
            .ok_or_else(|| format!("{}: the run sampled no φ cuboid", dir.display()))?;
        let snapshots = read_pvd(&dir.join("particles.pvd"))?;
        runs.push((dir, run, c, snapshots));
    }
    println!("run,t_star,region,z_lo_d,z_hi_d,spheres,phi,z");
    for (dir, run, c, snapshots) in runs {
        let d = run.manifest.spec.mean_diameter().unwrap_or(1e-3);
        for (time, file) in snapshots {
            let t = time / run.tau - run.t0;
            let f = read_points_vtu(&dir.join(&file))?;
            let radius = f.array("radius")?;
            let contacts = f.array("coordination")?;
            let walls = f.array("wall_contacts")?;
            let spheres: Vec<(DVec3, f64, f64)> = f
                .points
                .iter()
                .enumerate()
                .map(|(i, p)| (DVec3::from_array(*p), radius[i], contacts[i] + walls[i]))
                .collect();
            let span = c.hi + c.lo;
            let mut lo = c.lo.z;
            while lo < run.h0 * d {
                let hi = lo + slab * d;
                let core = Cuboid {
                    lo: DVec3::new(c.lo.x, c.lo.y, lo),
                    hi: DVec3::new(c.hi.x, c.hi.y, hi),
                };
                let whole = Cuboid {
                    lo: DVec3::new(0.0, 0.0, lo),
                    hi: DVec3::new(span.x, span.y, hi),
                };
                for region in ["core", "wall"] {
                    let inside = |x: DVec3| {
                        let in_core = core.contains(x);
                        whole.contains(x) && (in_core == (region == "core"))
                    };
                    let volume = if region == "core" {
                        core.volume()
                    } else {
                        whole.volume() - core.volume()
                    };
                    let (mut n, mut v, mut z) = (0usize, 0.0, 0.0);
                    for (x, r, k) in &spheres {
                        if inside(*x) {
                            n += 1;
                            v += 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
                            z += k;
                        }
                    }
                    println!(
                        "{},{t:.2},{region},{:.2},{:.2},{n},{:.5},{:.3}",
                        run.name,
                        lo / d,
                        hi / d,
                        v / volume,
                        z / n.max(1) as f64
                    );
                }
                lo = hi;
            }
        }
    }
    Ok(())
}
