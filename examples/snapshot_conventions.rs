//! The plasticity index and the coordination number of a finished run's snapshots, computed
//! in each of the ways the paper's words allow (it does not say which contacts it averages):
//!
//! - ⟨ζ⟩, ζ = f_t/(μ_p f_n): over every contact with f_n > 0 (what `unjam` records), over the
//!   strong and the weak network (f_n above or below ⟨f_n⟩, Radjai et al. 1998), force weighted
//!   (Σ f_t / μ_p Σ f_n), over the contacts whose midpoint lies in the run's φ cuboid, over
//!   the contacts that do not slide (ζ < 0.999), and the median;
//! - Z: 2 × particle pairs / N over the whole column (what `unjam` records), and over the
//!   particles whose centres lie in the φ cuboid (the volume φ_c is measured in, so the one to
//!   set against Song et al.'s φ(Z) line), with and without rattlers (fewer than 2 contacts,
//!   particle or wall, peeled iteratively over the whole column, as the recorder does; a
//!   threshold of 4 would peel these hypostatic packings, Z < 4, away entirely).
//!
//!   cargo run --release --example snapshot_conventions -- RUN_DIR [RUN_DIR...] > conv.csv
//!
//! Reads each run's manifest (μ_p, t*, the start of extraction, the cuboid), `contacts.pvd`
//! and the snapshots it lists (`contacts_*.vtp`: points in id order and the touching pairs
//! with f_n and |f_t|; `particles_*.vtu`: the wall contacts per particle). Writes CSV to
//! stdout: run, μ_p, t*, contacts with f_n > 0, then one column per average.

use std::path::Path;

use glam::DVec3;
use unjam::observe::region::Cuboid;
use unjam::report::load::{for_each_contact_snapshot, load_run};

/// The ζ averages, in the order of their CSV columns.
const ZETA: [&str; 7] = [
    "all",
    "strong",
    "weak",
    "force_weighted",
    "cuboid",
    "not_sliding",
    "median",
];

/// The coordination numbers, in the order of their CSV columns.
const COORDINATION: [&str; 3] = ["z_column", "z_cuboid", "z_cuboid_no_rattlers"];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        return Err("usage: snapshot_conventions RUN_DIR [RUN_DIR...]".into());
    }
    println!(
        "run,mu,time_star,contacts,{},{}",
        ZETA.join(","),
        COORDINATION.join(",")
    );
    for dir in dirs {
        let dir = Path::new(&dir);
        let run = load_run(dir)?;
        let cuboid = run.cuboid().ok_or("the run has no φ cuboid")?;
        for_each_contact_snapshot(&run, |t_star, c, p| {
            let pairs: Vec<(usize, usize)> = c
                .array("connectivity")?
                .chunks_exact(2)
                .map(|q| (q[0] as usize, q[1] as usize))
                .collect();
            let (f_n, f_t) = (c.array("normal_force")?, c.array("tangential_force")?);
            let centres: Vec<DVec3> = c.points.iter().map(|x| DVec3::from(*x)).collect();
            let walls = p.array("wall_contacts")?;
            let inside = |x: DVec3| x.cmpgt(cuboid.lo).all() && x.cmplt(cuboid.hi).all();
            let Some(zeta) = zeta_averages(&pairs, f_n, f_t, run.mu, &centres, &inside) else {
                return Ok(());
            };
            let z = coordination(&pairs, walls, &centres, &cuboid);
            let cells: Vec<String> = zeta.iter().chain(&z).map(|v| format!("{v:.4}")).collect();
            let touching = f_n.iter().filter(|&&f| f > 0.0).count();
            println!(
                "{},{},{t_star:.2},{touching},{}",
                run.name,
                run.mu,
                cells.join(",")
            );
            Ok(())
        })?;
    }
    Ok(())
}

/// The ζ averages of [`ZETA`] over the contacts with f_n > 0; `None` when there are none.
fn zeta_averages(
    pairs: &[(usize, usize)],
    f_n: &[f64],
    f_t: &[f64],
    mu: f64,
    centres: &[DVec3],
    inside: &dyn Fn(DVec3) -> bool,
) -> Option<[f64; 7]> {
    // (f_n, ζ, midpoint in the cuboid) per contact.
    let z: Vec<(f64, f64, bool)> = pairs
        .iter()
        .zip(f_n.iter().zip(f_t))
        .filter(|(_, (n, _))| **n > 0.0)
        .map(|(&(i, j), (&n, &t))| (n, t / (mu * n), inside(0.5 * (centres[i] + centres[j]))))
        .collect();
    if z.is_empty() {
        return None;
    }
    let sum_n: f64 = z.iter().map(|e| e.0).sum();
    let sum_t: f64 = f_n
        .iter()
        .zip(f_t)
        .filter(|(n, _)| **n > 0.0)
        .map(|(_, t)| t)
        .sum();
    let f_mean = sum_n / z.len() as f64;
    let mean = |keep: &dyn Fn(&(f64, f64, bool)) -> bool| {
        let (s, k) = z
            .iter()
            .filter(|e| keep(e))
            .fold((0.0, 0usize), |(s, k), e| (s + e.1, k + 1));
        s / k.max(1) as f64
    };
    let mut sorted: Vec<f64> = z.iter().map(|e| e.1).collect();
    sorted.sort_by(f64::total_cmp);
    Some([
        mean(&|_| true),
        mean(&|e| e.0 > f_mean),
        mean(&|e| e.0 <= f_mean),
        sum_t / (mu * sum_n),
        mean(&|e| e.2),
        mean(&|e| e.1 < 0.999),
        sorted[sorted.len() / 2],
    ])
}

/// The coordination numbers of [`COORDINATION`]: touching pairs (as written, f_n of either
/// sign) and wall contacts per particle.
fn coordination(
    pairs: &[(usize, usize)],
    walls: &[f64],
    centres: &[DVec3],
    cuboid: &Cuboid,
) -> [f64; 3] {
    let n = centres.len();
    let inside: Vec<bool> = centres
        .iter()
        .map(|x| x.cmpgt(cuboid.lo).all() && x.cmplt(cuboid.hi).all())
        .collect();
    let counts = |alive: &[bool]| {
        let mut k: Vec<usize> = (0..n)
            .map(|r| if alive[r] { walls[r] as usize } else { 0 })
            .collect();
        for &(i, j) in pairs {
            if alive[i] && alive[j] {
                k[i] += 1;
                k[j] += 1;
            }
        }
        k
    };
    let cuboid_mean = |k: &[usize], alive: &[bool]| {
        let (s, m) = (0..n)
            .filter(|&r| inside[r] && alive[r])
            .fold((0usize, 0usize), |(s, m), r| (s + k[r], m + 1));
        s as f64 / m.max(1) as f64
    };
    let all = vec![true; n];
    let k = counts(&all);
    let z_cuboid = cuboid_mean(&k, &all);
    // Peel rattlers (fewer than `min` contacts) until none is left.
    let without = |min: usize| {
        let mut alive = all.clone();
        let mut k_alive = k.clone();
        loop {
            let peel: Vec<usize> = (0..n).filter(|&r| alive[r] && k_alive[r] < min).collect();
            if peel.is_empty() {
                break;
            }
            for r in peel {
                alive[r] = false;
            }
            k_alive = counts(&alive);
        }
        cuboid_mean(&k_alive, &alive)
    };
    [
        2.0 * pairs.len() as f64 / n.max(1) as f64,
        z_cuboid,
        without(2),
    ]
}
