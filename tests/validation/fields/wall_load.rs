//! Claim: at the floor, the coarse-grained normal stress equals the floor's load per area,
//! within 1 %.
//!
//! The fields spread the floor's contact forces over a kernel's reach about the contact
//! points, so σ_zz is read a little above the floor and carried down to it by the momentum
//! balance: σ_zz(z) + g ∫_{−∞}^{z} ρ dz' is the stress the floor bears. It is compared with
//! the floor's load from `series.csv` (the force the spheres put on wall 1) averaged over
//! the same ten steps the fields sampled (the column rings by ±2 % from step to step, so a
//! single step's load would not do). Measured: 0.002 %.

use super::{AREA, G, column, window};

#[test]
fn the_stress_at_the_floor_is_its_load_per_area() {
    let w = window("bulk");
    let (rho, szz, h) = (w.col("density"), w.szz(), w.dz());
    let mut r = csv::Reader::from_path(column().dir.join("series.csv")).unwrap();
    let fz = r
        .headers()
        .unwrap()
        .iter()
        .position(|c| c == "wall1_fz_N")
        .unwrap();
    let loads: Vec<f64> = r
        .records()
        .map(|x| -x.unwrap()[fz].parse::<f64>().unwrap())
        .collect();
    // The series samples at the fields' steps (both every 2 ms): its last ten rows are the
    // rest stage's ten samples.
    let load = loads[loads.len() - 10..].iter().sum::<f64>() / 10.0 / AREA;
    for z in [3e-3, 4e-3, 5e-3] {
        let i = w.at(z);
        let below = G * (rho[..i].iter().sum::<f64>() + 0.5 * rho[i]) * h;
        let at_floor = szz[i] + below;
        assert!(
            (at_floor / load - 1.0).abs() < 0.01,
            "from z = {z}: {at_floor} Pa against the floor's {load} Pa"
        );
    }
}
