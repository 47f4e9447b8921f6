//! How much the coordination number depends on what counts as a contact: Z of the spheres whose
//! centres lie in the run's φ cuboid, counting every neighbour whose surface gap
//! |x_i − x_j| − (r_i + r_j) is below g, for g = 0 (overlapping: the contacts that carry force)
//! and for small positive gaps (near contacts, which a coarser detection or a contact tolerance
//! would count). Song et al.'s φ(Z) line, which the paper compares its Z_c with, concerns the
//! contacts that carry force; this shows how far a looser count would move Z, since the
//! paper does not say how it counts.
//!
//!   cargo run --release --example coordination_gap -- RUN_DIR [RUN_DIR...] > coordination-gap.csv
//!
//! Reads each run's manifest (μ_p, t*, the start of extraction, the cuboid) and
//! `contacts.pvd` with the particle snapshots it lists (`particles_*.vtu`: centres, radii).
//! The cuboid lies 2 d from every wall, so none of its spheres touches one. Writes CSV to
//! stdout: run, μ_p, t*, spheres in the cuboid, then Z for each gap of [`GAPS`] (in d, the
//! mean diameter).

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;
use unjam::report::load::{for_each_contact_snapshot, load_run};

/// The gaps g, in units of the mean diameter.
const GAPS: [f64; 6] = [0.0, 1e-4, 1e-3, 1e-2, 2e-2, 5e-2];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        return Err("usage: coordination_gap RUN_DIR [RUN_DIR...]".into());
    }
    let names: Vec<String> = GAPS.iter().map(|g| format!("z_gap_{g}")).collect();
    println!("run,mu,time_star,spheres,{}", names.join(","));
    for dir in dirs {
        let run = load_run(Path::new(&dir))?;
        let cuboid = run.cuboid().ok_or("the run has no φ cuboid")?;
        for_each_contact_snapshot(&run, |t_star, _, p| {
            let centres: Vec<DVec3> = p.points.iter().map(|x| DVec3::from(*x)).collect();
            let radii = p.array("radius")?;
            let inside = |x: DVec3| x.cmpgt(cuboid.lo).all() && x.cmplt(cuboid.hi).all();
            let z = coordination_by_gap(&centres, radii, &inside);
            let Some((spheres, z)) = z else {
                return Ok(());
            };
            let cells: Vec<String> = z.iter().map(|v| format!("{v:.4}")).collect();
            println!(
                "{},{},{t_star:.2},{spheres},{}",
                run.name,
                run.mu,
                cells.join(",")
            );
            Ok(())
        })?;
    }
    Ok(())
}

/// The spheres inside, and their mean number of neighbours with a surface gap below each of
/// [`GAPS`] (a strict inequality, so g = 0 counts overlapping pairs only). None when no
/// sphere is inside. A cell grid of the largest diameter plus the largest gap finds every
/// candidate among the 27 cells around a sphere.
fn coordination_by_gap(
    centres: &[DVec3],
    radii: &[f64],
    inside: &dyn Fn(DVec3) -> bool,
) -> Option<(usize, [f64; GAPS.len()])> {
    let n = centres.len().min(radii.len());
    let d_mean = 2.0 * radii[..n].iter().sum::<f64>() / n.max(1) as f64;
    let r_max = radii[..n].iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * r_max + GAPS[GAPS.len() - 1] * d_mean;
    let key = |x: DVec3| {
        let k = (x / cell).floor();
        (k.x as i64, k.y as i64, k.z as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, &x) in centres[..n].iter().enumerate() {
        grid.entry(key(x)).or_default().push(i);
    }
    let mut counts = [0usize; GAPS.len()];
    let mut spheres = 0usize;
    for i in (0..n).filter(|&i| inside(centres[i])) {
        spheres += 1;
        let (a, b, c) = key(centres[i]);
        for (dx, dy, dz) in
            (-1..=1).flat_map(|x| (-1..=1).flat_map(move |y| (-1..=1).map(move |z| (x, y, z))))
        {
            let Some(list) = grid.get(&(a + dx, b + dy, c + dz)) else {
                continue;
            };
            for &j in list {
                if j == i {
                    continue;
                }
                let gap = (centres[i] - centres[j]).length() - (radii[i] + radii[j]);
                for (k, g) in GAPS.iter().enumerate() {
                    if gap < g * d_mean {
                        counts[k] += 1;
                    }
                }
            }
        }
    }
    (spheres > 0).then(|| (spheres, counts.map(|c| c as f64 / spheres as f64)))
}
