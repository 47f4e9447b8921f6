//! The settled 30 000-sphere packing every bench starts from (paper parameters, μ_p = 0.5),
//! built once and cached under `target/unjam-cache/`.

use unjam::Simulation;
use unjam::protocol::column::Column;
use unjam::protocol::settle::SettleCriterion;
use unjam::world::ContactParams;

pub fn settled(particles: usize, threads: usize) -> Simulation {
    let column = Column {
        particles,
        threads,
        contact: ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(0.5, 0.05),
        ..Default::default()
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join(format!("target/unjam-cache/packing-{particles}-mu0.5.bin"));
    let criterion = SettleCriterion {
        max_time: 1.0,
        ..Default::default()
    };
    let mut sim = column
        .settled_cached(&path, &criterion)
        .expect("settled packing");
    sim.run(200)
        .expect("warm-up: contacts re-form their history");
    sim
}
