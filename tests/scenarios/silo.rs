//! Walls, insertion and outflow through a script: the shipped silo at a tiny scale (a cylinder, a floor with an
//! orifice and a shutter over it) filled by an insertion stage, then opened; the spheres
//! stay inside the walls, the counts balance at every row (N = inserted − outflow), nothing
//! leaves until the shutter is removed, and a run killed during the discharge resumes
//! bit-identically on another thread count. A servo lid and a spinning wall take the same
//! path through the checkpoint.

use unjam::run::manifest::{Manifest, Status};

use crate::common::*;

/// The shipped silo (`scenarios/examples/silo.rhai`) at a tiny scale: a 10 d silo with a 4 d
/// orifice, 4 batches of 50 spheres (0.9–1.1 mm) every 0.02 s, 0.05 s to settle, 0.1 s of
/// discharge; checkpoints every 1000 steps.
const TINY: [&str; 12] = [
    "silo_d=10",
    "orifice_d=4",
    "batch=50",
    "batches=4",
    "pour_every=0.02",
    "settle_time=0.05",
    "discharge_time=0.1",
    "size_spread=0.1",
    "outflow_below_d=3",
    "checkpoint_every=0.01",
    "snapshot_every=0.02",
    "seed=4",
];
const RUN: &str = "silo-D4.0-mu0.5-seed4";

fn silo() -> std::path::PathBuf {
    scenario("examples/silo.rhai")
}

fn column(rows: &[std::collections::HashMap<String, f64>], name: &str) -> Vec<f64> {
    rows.iter().map(|r| r[name]).collect()
}

#[test]
fn a_silo_fills_by_insertion_holds_until_opened_and_discharges_through_its_orifice() {
    let out = fresh_dir("silo");
    let p = run_file(&silo(), env(&out, 2, &TINY))
        .unwrap()
        .cast::<rhai::Array>();
    let rows = read_csv(&out.join(RUN).join("series.csv"));
    let (n, ins, gone) = (
        column(&rows, "particles"),
        column(&rows, "inserted"),
        column(&rows, "outflow"),
    );
    assert_eq!(*ins.last().unwrap(), 200.0, "4 batches of 50, all placed");
    assert_eq!(rows.last().unwrap()["not_inserted"], 0.0);
    for k in 0..rows.len() {
        assert_eq!(n[k], ins[k] - gone[k], "row {k}: N = inserted − outflow");
    }
    // Nothing leaves before the shutter opens at t = 0.13 s (pour 0.08 s + settle 0.05 s).
    let t = column(&rows, "time_s");
    let opened = t.iter().position(|&t| t > 0.13).unwrap();
    assert_eq!(gone[opened - 1], 0.0, "the shutter holds");
    let left = *gone.last().unwrap();
    assert!(
        left > 10.0,
        "spheres flow out through a 4 d orifice: {left}"
    );
    // The outflow's mass is that of spheres of 0.9–1.1 mm.
    let mass = |dd: f64| 2500.0 * std::f64::consts::PI * dd.powi(3) / 6.0;
    let per = rows.last().unwrap()["outflow_mass_kg"] / left;
    assert!(
        per > mass(0.9e-3) && per < mass(1.1e-3),
        "{per:e} kg per sphere"
    );
    // Every sphere left is inside the cylinder (its overlap with the wall below 1 % of R).
    for s in &p {
        let x =
            unjam::scenario::options::to_vec3(&s.clone_cast::<rhai::Map>()["position"]).unwrap();
        let r = float(s, "radius");
        assert!(
            x.truncate().length() + r < 5e-3 + 0.01 * r,
            "{x:?} outside the silo"
        );
        assert!(x.z > -3e-3 - 2.0 * r, "{x:?} below the outflow plane");
    }
}

#[test]
fn a_silo_killed_during_its_discharge_resumes_bit_identically() {
    let whole = fresh_dir("silo-whole");
    let _ = run_file(&silo(), env(&whole, 2, &TINY)).unwrap();
    let a = Manifest::load(&whole.join(RUN)).unwrap();
    assert_eq!(a.status, Status::Finished);
    // Step 19 500: in the discharge (from 13 000), between the checkpoints at 19 000 and
    // 20 000.
    let cut = fresh_dir("silo-cut");
    let mut e = env(&cut, 1, &TINY);
    e.abort_at_step = Some(19_500);
    assert!(run_file(&silo(), e).is_err());
    let mut e = env(&cut, 2, &TINY);
    e.resume = true;
    let _ = run_file(&silo(), e).unwrap();
    assert_same_run(&whole.join(RUN), &cut.join(RUN), "silo resumed");
}

const PRESS: &str = r#"
let d = 1e-3;
let r = new_run("press", #{ dt: 1e-5, seed: 2 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.3 });
r.open_box(#{ width: 6.0 * d });
let lid = r.wall(#{ point: [0.0, 0.0, 5.5 * d], normal: [0.0, 0.0, -1.0] });
let away = r.wall(#{ point: [3.0 * d, 3.0 * d, -5.0 * d], normal: [0.0, 0.0, 1.0] });
r.fill(#{ count: 80, diameter: d, lo: [0.0, 0.0, 0.0], hi: [6.0 * d, 6.0 * d, 5.0 * d] });
r.sample(#{ every: 1e-3 });
r.checkpoints(#{ every_steps: 1000 });
r.snapshots(#{ every: 0.02 });
r.run_for(#{ name: "fall", time: 0.03 });
r.set_wall(#{ name: "press", wall: lid, servo: #{ pressure: 400.0, area: 36e-6, max_speed: 0.02 } });
r.set_wall(#{ name: "turn", wall: 0, angular_velocity: 0.5 });
r.set_wall(#{ name: "lower", wall: away, velocity: |t| [0.0, 0.0, -0.1 * t], every_steps: 10 });
r.run_for(#{ name: "hold", time: 0.25 });
r.execute()
"#;

/// Writes `text` as `script.rhai` into a fresh folder `name` and returns its path.
fn out_script(name: &str, text: &str) -> std::path::PathBuf {
    let p = fresh_dir(name).join("script.rhai");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_servo_lid_and_a_moving_wall_resume_bit_identically_and_the_lid_holds_its_pressure() {
    let whole = fresh_dir("press-whole");
    let _ = run_text(&whole, PRESS, &[]).unwrap();
    let rows = read_csv(&whole.join("press/series.csv"));
    // The lid (wall 6) carries 400 Pa × 36 mm² = 14.4 mN once it has come down (≈ 3.5 mm
    // at 0.02 m/s, 0.18 s): the mean of the last 40 rows within 5 % (the rows ring with the
    // contacts' vibration, and the slowly turning floor shears the packing under it).
    let tail = &rows[rows.len() - 40..];
    let lid = tail.iter().map(|r| r["wall6_fz_N"]).sum::<f64>() / 40.0;
    assert!((lid - 0.0144).abs() < 0.05 * 0.0144, "lid load {lid} N");
    // The far wall moved down (at 0.1 t m/s, evaluated every 10 steps) and touched nothing.
    assert!(rows.iter().all(|r| r["wall7_fz_N"] == 0.0));
    // The last sphere–wall contact snapshot (the end of the run, the same step as the last
    // row) holds each contact's force on its wall: the lid's add up to its load in the row.
    let run = whole.join("press");
    let snaps = unjam::io::vtk::read_pvd(&run.join("wall_contacts.pvd")).unwrap();
    let last = unjam::io::vtk::read_points_vtu(&run.join(&snaps.last().unwrap().1)).unwrap();
    let (wall, f) = (
        last.array("wall").unwrap(),
        last.array("force_on_wall").unwrap(),
    );
    let on_lid: f64 = (0..wall.len())
        .filter(|&c| wall[c] == 6.0)
        .map(|c| f[3 * c + 2])
        .sum();
    let row = rows.last().unwrap()["wall6_fz_N"];
    // The same forces summed in another order: 1e-12 relative.
    assert!(
        (on_lid - row).abs() < 1e-12 * row.abs(),
        "{on_lid} against {row}"
    );
    assert!(
        last.points.len() == 2 * wall.len(),
        "a centre and a contact point per line"
    );
    let path = out_script("press-script", PRESS);
    let cut = fresh_dir("press-cut");
    let mut e = env(&cut, 2, &[]);
    e.abort_at_step = Some(19_500);
    assert!(run_file(&path, e).is_err());
    let mut e = env(&cut, 1, &[]);
    e.resume = true;
    let _ = run_file(&path, e).unwrap();
    assert_same_run(&whole.join("press"), &cut.join("press"), "press resumed");
}

const LIFT: &str = r#"
let r = new_run("lift", #{ dt: 1e-5 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
r.sphere(#{ position: [0.0, 0.0, 0.5e-3], diameter: 1e-3 });
r.run_for(#{ name: "rest", time: 0.02 });
r.set_wall(#{ name: "lift", wall: 0, velocity: |t| [0.0, 0.0, 0.02 * (t - 0.02)], every_steps: 1 });
r.run_for(#{ name: "rising", time: 0.05 });
r.execute();
r.particles()
"#;

#[test]
fn a_wall_velocity_given_as_a_function_of_time_moves_the_wall_by_its_integral() {
    // The floor rises at v(t) = 0.02 (t − 0.02) m/s from t = 0.02 s to 0.07 s: by
    // ∫ v dt = 0.01 × 0.05² = 2.5e-5 m, and the sphere on it with it (its overlap changes by
    // m a / k ≈ 1e-11 m under the 0.02 m/s² lift).
    let out = fresh_dir("lift");
    let p = run_text(&out, LIFT, &[]).unwrap().cast::<rhai::Array>();
    let x = unjam::scenario::options::to_vec3(&p[0].clone_cast::<rhai::Map>()["position"]).unwrap();
    let delta = 2500.0 * std::f64::consts::PI * 1e-9 / 6.0 * 9.81 / 2032.23;
    let rise = x.z - (0.5e-3 - delta);
    // 2e-8 m (0.1 %): the floor moves by v(t_n) Δt each step, a Riemann sum of the
    // integral (error ≈ 0.02 × 0.05 × Δt / 2 = 5e-9 m), and the sphere's rest at 0.02 s.
    assert!((rise - 2.5e-5).abs() < 2e-8, "rose {rise:e} m");
    // A function that does not give a velocity stops the run, naming the stage.
    let bad = LIFT.replace("[0.0, 0.0, 0.02 * (t - 0.02)]", "\"up\"");
    let e = run_text(&fresh_dir("lift-bad"), &bad, &[]).unwrap_err();
    assert!(
        e.message.contains("velocity function of stage `lift`")
            && e.message.contains("three finite numbers"),
        "{e}"
    );
}

#[test]
fn an_insertion_batch_with_no_room_inserts_what_fits_and_counts_the_rest() {
    // 100 spheres of 1 mm into a 4 mm × 4 mm × 2 mm slab: random addition fits at most
    // ≈ 0.38 × 32 mm³ / 0.52 mm³ ≈ 23 (fewer beside the walls), so most are left out.
    let script = r#"
let r = new_run("full", #{ dt: 1e-5 });
r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
r.open_box(#{ width: 4e-3 });
r.sample(#{ every_steps: 10 });
r.insert(#{ count: 100, diameter: 1e-3, lo: [0.0, 0.0, 0.0], hi: [4e-3, 4e-3, 2e-3],
            every_steps: 100, steps: 100 });
r.execute();
"#;
    let out = fresh_dir("insert-full");
    let _ = run_text(&out, script, &[]).unwrap();
    let last = read_csv(&out.join("full/series.csv")).pop().unwrap();
    let (n, missed) = (last["inserted"], last["not_inserted"]);
    assert!(n > 0.0 && n < 30.0, "{n} inserted");
    assert_eq!(
        n + missed,
        100.0,
        "each sphere of the batch is inserted or counted missing"
    );
    assert_eq!(last["particles"], n);
}
