//! Time S steps on the settled paper packing and print the per-stage profile.
//! `cargo run --release --example bench -- [--particles N] [--steps S] [--threads T] [--mu MU]`.
//! The settled packing is cached under `target/unjam-cache/`.

use std::time::Instant;

use unjam::protocol::column::Column;
use unjam::protocol::settle::SettleCriterion;
use unjam::schedule::StepSystems;
use unjam::world::ContactParams;

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    match args.iter().position(|a| a == name) {
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| {
                eprintln!("error: {name} needs a value");
                std::process::exit(2)
            }),
        None => default,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = arg(&args, "--particles", 30_000);
    let steps: u64 = arg(&args, "--steps", 2000);
    let threads: usize = arg(&args, "--threads", 2);
    let mu: f64 = arg(&args, "--mu", 0.5);
    let column = Column {
        particles: n,
        threads,
        contact: ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(mu, 0.05),
        ..Default::default()
    };
    let path = std::path::PathBuf::from(format!("target/unjam-cache/packing-{n}-mu{mu}.bin"));
    let criterion = SettleCriterion {
        max_time: 1.0,
        ..Default::default()
    };
    let t = Instant::now();
    let mut sim = match column.settled_cached(&path, &criterion) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1)
        }
    };
    eprintln!(
        "packing ready in {:.1} s ({})",
        t.elapsed().as_secs_f64(),
        path.display()
    );
    sim.run(200).expect("warm-up");
    sim.reset_profile();
    let rebuilds = sim.rebuilds();
    let t = Instant::now();
    sim.run(steps).expect("timed run");
    let wall = t.elapsed().as_secs_f64();
    let n = sim.particle_count();
    let pps = n as f64 * steps as f64 / wall;
    println!(
        "{n} particles, {steps} steps, {threads} threads: {:.3} ms/step, {:.2} M particle-steps/s, {:.1} ns/particle-step, {} rebuilds",
        wall / steps as f64 * 1e3,
        pps / 1e6,
        1e9 / pps,
        sim.rebuilds() - rebuilds
    );
    {
        let c = sim
            .world()
            .resource::<unjam::physics::contact::ContactStore>();
        let w = sim
            .world()
            .resource::<unjam::physics::contact::WallContactStore>();
        println!(
            "  {} candidate pairs ({} touching), {} wall candidates",
            c.len(),
            c.touching_count(),
            w.len()
        );
    }
    let p = sim.profile();
    let total = p.total().as_secs_f64();
    for (i, stage) in StepSystems::ALL.iter().enumerate() {
        let s = p.totals[i].as_secs_f64();
        println!(
            "  {:<20} {:>9.3} ms/step {:>6.1} %",
            stage.name(),
            s / steps as f64 * 1e3,
            100.0 * s / total
        );
    }
}
