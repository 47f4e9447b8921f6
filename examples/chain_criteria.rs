//! The force-chain statistics of a finished run by both chain criteria, from its contact
//! snapshots: the paper's (contact directions within 30°, forces above the mean) and Peters et
//! al.'s (2005: principal stress directions within 45°), side by side per snapshot; and the
//! paper's rule on the contacts inside the run's φ cuboid only (`paper_cuboid`); and the paper's
//! chains with the total normal force along each chain as the intensity instead of the mean
//! (`paper_total`), and with the mean contact-force magnitude |f| = (f_n² + f_t²)^½ along it
//! (`paper_magnitude`), two other readings of its G^F; and the paper's rule with its f̄ read as
//! the mean over the particles of each particle's mean contact force (`paper_particle_mean`)
//! instead of the mean over contacts; and, for the sensitivity to f̄, the paper's rule with
//! f̄ taken 10 % below and above the contact mean (`paper_0.9mean`, `paper_1.1mean`).
//!
//!   cargo run --release --example chain_criteria -- RUN_DIR [RUN_DIR...] > chains.csv
//!
//! Reads each run's manifest (for t*, the start of extraction and the cuboid), `contacts.pvd` and the
//! `snapshots/contacts_*.vtp` it lists (points in id order, the touching pairs and their f_n;
//! radii from the matching `particles_*.vtu`). Writes CSV to stdout: run, μ_p, t*, criterion,
//! chains, mean length, ⟨F⟩* (mean chain intensity in ρ d³ g) and G^F.

use std::path::Path;

use glam::DVec3;
use unjam::observe::force_chains::{
    Chain, chain_stats, contact_mean_normal_force, find_chains, find_chains_above,
    particle_mean_normal_force,
};
use unjam::observe::force_chains_peters::{PETERS_ANGLE, find_chains_peters};
use unjam::observe::sample::CHAIN_ANGLE;
use unjam::report::load::{for_each_contact_snapshot, load_run};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        return Err("usage: chain_criteria RUN_DIR [RUN_DIR...]".into());
    }
    println!("run,mu,time_star,criterion,chains,mean_length,mean_intensity_star,gini_f");
    for dir in dirs {
        let dir = Path::new(&dir);
        let run = load_run(dir)?;
        let cuboid = run.cuboid().ok_or("the run has no φ cuboid")?;
        for_each_contact_snapshot(&run, |t_star, contacts, particles| {
            let centres: Vec<DVec3> = contacts.points.iter().map(|p| DVec3::from(*p)).collect();
            let radii = particles.array("radius")?;
            let pairs = contacts.array("connectivity")?;
            // f_n in ρ d³ g: both criteria are unchanged by the force unit.
            let f_n = contacts.array("normal_force_star")?;
            // |f| in the same unit: f_t scaled by the snapshot's f_n*/f_n.
            let f_n_si = contacts.array("normal_force")?;
            let f_t_si = contacts.array("tangential_force")?;
            let magnitude: std::collections::HashMap<(u32, u32), f64> = pairs
                .chunks_exact(2)
                .zip(f_n.iter().zip(f_n_si.iter().zip(f_t_si)))
                .map(|(p, (&star, (&si, &ft)))| {
                    let unit = if si > 0.0 { star / si } else { 0.0 };
                    let key = (p[0].min(p[1]) as u32, p[0].max(p[1]) as u32);
                    (key, star.hypot(ft * unit))
                })
                .collect();
            let touching: Vec<(u32, u32, f64)> = pairs
                .chunks_exact(2)
                .zip(f_n)
                .map(|(p, &f)| (p[0] as u32, p[1] as u32, f))
                .collect();
            let paper = find_chains(&centres, &touching, CHAIN_ANGLE);
            let per_particle = find_chains_above(
                &centres,
                &touching,
                CHAIN_ANGLE,
                particle_mean_normal_force(centres.len(), &touching),
                None,
            );
            let peters = find_chains_peters(&centres, radii, &touching, PETERS_ANGLE);
            let contact_mean = contact_mean_normal_force(&touching);
            let below =
                find_chains_above(&centres, &touching, CHAIN_ANGLE, 0.9 * contact_mean, None);
            let above =
                find_chains_above(&centres, &touching, CHAIN_ANGLE, 1.1 * contact_mean, None);
            // The paper's rule on the contacts between spheres centred in the φ cuboid only
            // (the mean force that selects chain contacts is then the cuboid's).
            let inside = |k: u32| {
                let x = centres[k as usize];
                x.cmpgt(cuboid.lo).all() && x.cmplt(cuboid.hi).all()
            };
            let in_cuboid: Vec<(u32, u32, f64)> = touching
                .iter()
                .copied()
                .filter(|&(i, j, _)| inside(i) && inside(j))
                .collect();
            let cuboid_chains = find_chains(&centres, &in_cuboid, CHAIN_ANGLE);
            // F as the sum of f_n over the chain's contacts (one fewer than its particles).
            let total: Vec<Chain> = paper
                .iter()
                .map(|c| Chain {
                    intensity: c.intensity * (c.particles.len() - 1) as f64,
                    particles: c.particles.clone(),
                })
                .collect();
            // F as the mean |f| over the chain's contacts: the same chains, whose contacts
            // were chosen by f_n (the paper's condition 2).
            let by_magnitude: Vec<Chain> = paper
                .iter()
                .map(|c| {
                    let sum: f64 = c
                        .particles
                        .windows(2)
                        .map(|w| magnitude[&(w[0].min(w[1]), w[0].max(w[1]))])
                        .sum();
                    Chain {
                        intensity: sum / (c.particles.len() - 1) as f64,
                        particles: c.particles.clone(),
                    }
                })
                .collect();
            for (name, chains) in [
                ("paper", &paper),
                ("peters", &peters),
                ("paper_cuboid", &cuboid_chains),
                ("paper_total", &total),
                ("paper_magnitude", &by_magnitude),
                ("paper_particle_mean", &per_particle),
                ("paper_0.9mean", &below),
                ("paper_1.1mean", &above),
            ] {
                print_row(&run.name, run.mu, t_star, name, chains);
            }
            Ok(())
        })?;
    }
    Ok(())
}

fn print_row(run: &str, mu: f64, t_star: f64, criterion: &str, chains: &[Chain]) {
    let s = chain_stats(chains);
    println!(
        "{run},{mu},{t_star:.2},{criterion},{},{:.4},{:.4},{:.4}",
        s.count, s.mean_length, s.mean_intensity, s.intensity_gini
    );
}
