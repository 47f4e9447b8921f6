//! Write a packing that `unjam bench` (or a run's checkpoint) saved as a LAMMPS / LIGGGHTS
//! data file, so that another code times or continues the very same packing.
//! `cargo run --release --example packing_to_lammps -- PACKING.bin OUT.data [--liggghts]`.
//!
//! The box is the bounding box of the packing's plane walls (an open box: its side walls and
//! floor; the top is the highest sphere plus one diameter). Each sphere is written with its
//! id, type 1, diameter, density, centre and velocity (`atom_style sphere` for LAMMPS; with
//! `--liggghts`, `atom_style granular`, which takes the same columns without image flags).
//! Positions in m, velocities in m/s, SI units, every number in exponent form (the readers of
//! both codes take a bounded field: a tiny number in plain decimals overflows it). The contact history is not carried over:
//! other codes start their springs from zero.

use std::fmt::Write as _;

use unjam::io::packing::Packing;
use unjam::world::WallShape;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(input), Some(output)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: packing_to_lammps PACKING.bin OUT.data [--liggghts]");
        std::process::exit(2);
    };
    let liggghts = args.iter().any(|a| a == "--liggghts");
    let packing = match Packing::load(std::path::Path::new(input)) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let s = &packing.state;
    let (mut lo, mut hi) = (
        glam::DVec3::splat(f64::INFINITY),
        glam::DVec3::splat(f64::NEG_INFINITY),
    );
    for (_, w) in &s.walls {
        if matches!(w.shape, WallShape::Plane) {
            // A plane with an axis normal bounds the box on that axis.
            for a in 0..3 {
                if (w.normal[a].abs() - 1.0).abs() < 1e-12 {
                    lo[a] = lo[a].min(w.point[a]);
                    hi[a] = hi[a].max(w.point[a]);
                }
            }
        }
    }
    let top = s
        .particles
        .iter()
        .map(|p| p.position.z + 3.0 * p.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    for a in 0..3 {
        let (pmin, pmax) = s
            .particles
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |m, p| {
                (
                    m.0.min(p.position[a] - p.radius),
                    m.1.max(p.position[a] + p.radius),
                )
            });
        if !lo[a].is_finite() || lo[a] > pmin {
            lo[a] = pmin;
        }
        if !hi[a].is_finite() || hi[a] <= lo[a] || hi[a] < pmax {
            hi[a] = if a == 2 { top } else { pmax };
        }
    }
    hi.z = hi.z.max(top);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "unjam packing {input} ({} spheres, t = {} s)\n\n{} atoms\n1 atom types\n\n{:e} {:e} xlo xhi\n{:e} {:e} ylo yhi\n{:e} {:e} zlo zhi\n\nAtoms{}\n",
        s.particles.len(),
        s.clock.time,
        s.particles.len(),
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        lo.z,
        hi.z,
        if liggghts { "" } else { " # sphere" }
    );
    for p in &s.particles {
        let density = p.mass / (4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3));
        let _ = write!(
            text,
            "{} 1 {:e} {:e} {:e} {:e} {:e}",
            p.id + 1,
            2.0 * p.radius,
            density,
            p.position.x,
            p.position.y,
            p.position.z
        );
        text.push_str(if liggghts { "\n" } else { " 0 0 0\n" });
    }
    text.push_str("\nVelocities\n\n");
    for p in &s.particles {
        let (v, w) = (p.velocity, p.angular_velocity);
        let _ = writeln!(
            text,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            p.id + 1,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z
        );
    }
    if let Err(e) = std::fs::write(output, text) {
        eprintln!("error: {output}: {e}");
        std::process::exit(1);
    }
    eprintln!(
        "{output}: {} spheres in [{:.6}, {:.6}] × [{:.6}, {:.6}] × [{:.6}, {:.6}] m",
        s.particles.len(),
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        lo.z,
        hi.z
    );
}
