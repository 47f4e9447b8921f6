//! Species through a script: two materials of spheres and a third of the walls, pair
//! constants, per-species columns that add up to the whole, a criterion that reads one
//! species, `set_contact` on one pair, the species in the snapshots and in `r.particles()`,
//! the same run on any thread count, and a killed run resumed byte for byte.

use unjam::run::manifest::Manifest;

use crate::common::*;

const SCRIPT: &str = r#"
let d = 1e-3;
let r = new_run("mix", #{ dt: 1e-5, seed: 1 });
r.material(#{ name: "glass", density: 2500.0, collision_time: 5e-5, restitution: 0.5,
              friction: 0.5, rolling_friction: 0.05 });
r.material(#{ name: "steel", density: 7800.0, collision_time: 5e-5, restitution: 0.7,
              friction: 0.3 });
r.material(#{ name: "perspex", density: 1200.0, collision_time: 5e-5, restitution: 0.6,
              friction: 0.4 });
r.pair(#{ materials: ["glass", "steel"], collision_time: 5e-5, restitution: 0.6, friction: 0.4 });
r.open_box(#{ width: 6.0 * d, material: "perspex" });
r.fill(#{ count: 90, diameter: d, species: "glass", lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.012] });
r.fill(#{ count: 12, diameter: 2.0 * d, species: "steel", lo: [0.0, 0.0, 0.012], hi: [6e-3, 6e-3, 0.024] });
r.sample(#{ every: 5e-4, phi_region: #{ lo: [1e-3, 1e-3, 0.5e-3], hi: [5e-3, 5e-3, 4e-3] } });
r.snapshots(#{ at_stage_end: true });
r.checkpoints(#{ every_steps: 500 });
r.run_until(#{ name: "settle", check_every: 0.005, max_time: 0.1,
               criterion: |o| o.time > 0.05 && o.species.steel.kinetic_energy < 1e-7 });
r.set_contact(#{ materials: ["steel", "glass"], friction: 0.1 });
r.run_for(#{ name: "more", time: 0.005 });
r.execute();
"#;

#[test]
fn species_columns_add_up_and_set_contact_changes_one_pair() {
    let out = fresh_dir("species");
    let _ = run_text(&out, SCRIPT, &[]).unwrap();
    let rows = read_csv(&out.join("mix/series.csv"));
    assert!(rows.len() > 50);
    for r in &rows[1..] {
        // Each species' count, and the whole's: Σ N_s = N, Σ N_s Z_s = N Z (a contact
        // between species counts once for each), Σ φ_s = φ, and the mass-weighted heights
        // give z_cm (to round-off).
        let (ng, ns) = (r["glass_particles"], r["steel_particles"]);
        assert_eq!((ng, ns), (90.0, 12.0));
        assert_eq!(ng + ns, r["particles"]);
        let zz = ng * r["glass_coordination"] + ns * r["steel_coordination"];
        assert!(
            (zz - r["particles"] * r["coordination"]).abs() < 1e-9,
            "{zz}"
        );
        let phi = r["glass_phi_centres"] + r["steel_phi_centres"];
        assert!((phi - r["phi_centres"]).abs() < 1e-12);
        let (mg, ms) = (2500.0 * 1.0, 7800.0 * 8.0);
        let z = (ng * mg * r["glass_z_cm_m"] + ns * ms * r["steel_z_cm_m"]) / (ng * mg + ns * ms);
        assert!(
            (z - r["z_cm_m"]).abs() < 1e-12,
            "{z} against {}",
            r["z_cm_m"]
        );
    }
    // The criterion read the steel spheres' energy: the settle ended once it was small.
    let m = Manifest::load(&out.join("mix")).unwrap();
    let settle = &m.stages[0];
    assert_eq!(settle.converged, Some(true), "{settle:?}");
    let table = m.materials_now.as_ref().unwrap();
    assert_eq!(table.name(2), "perspex");
    assert_eq!(table.pair(0, 1).sliding_friction, 0.1, "set_contact's pair");
    assert_eq!(table.pair(1, 0).sliding_friction, 0.1);
    assert_eq!(
        table.pair(0, 0).sliding_friction,
        0.5,
        "the other pairs keep theirs"
    );
    assert_eq!(table.pair(1, 1).sliding_friction, 0.3);
    // The walls are perspex: glass–perspex mixed, 2·0.5·0.4/0.9.
    assert!((table.pair(0, 2).sliding_friction - 0.4 / 0.9).abs() < 1e-12);
    // The snapshots name each sphere's species: 90 of material 0, 12 of 1.
    let f =
        unjam::io::vtk::read_points_vtu(&out.join("mix/snapshots/particles_000000.vtu")).unwrap();
    let species = f.array("species").unwrap();
    let steel = species.iter().filter(|&&k| k == 1.0).count();
    assert_eq!((species.len(), steel), (102, 12));
}

#[test]
fn a_run_of_species_is_the_same_on_any_thread_count_and_after_a_resume() {
    let script = fresh_dir("species-script").join("script.rhai");
    std::fs::write(&script, SCRIPT).unwrap();
    let one = fresh_dir("species-1");
    let _ = run_file(&script, env(&one, 1, &[])).unwrap();
    let cut = fresh_dir("species-cut");
    let mut e = env(&cut, 2, &[]);
    e.abort_at_step = Some(2_300);
    assert!(run_file(&script, e).is_err());
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&script, e).unwrap();
    assert_same_run(
        &one.join("mix"),
        &cut.join("mix"),
        "2 threads, killed and resumed",
    );
}

#[test]
fn the_final_particles_name_their_species() {
    // Two fills of different species and sizes: `r.particles()` must give each sphere its
    // fill's species, so a script can split a final state by species (12 steel of 2 mm, 30
    // glass of 1 mm).
    let out = fresh_dir("species-particles");
    let text = r#"
let d = 1e-3;
let r = new_run("two", #{ dt: 1e-5, seed: 1 });
r.material(#{ name: "glass", density: 2500.0, collision_time: 5e-5, restitution: 0.5, friction: 0.5 });
r.material(#{ name: "steel", density: 7800.0, collision_time: 5e-5, restitution: 0.7, friction: 0.3 });
r.open_box(#{ width: 6.0 * d });
r.fill(#{ count: 30, diameter: d, species: "glass", lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.01] });
r.fill(#{ count: 12, diameter: 2.0 * d, species: "steel", lo: [0.0, 0.0, 0.01], hi: [6e-3, 6e-3, 0.03] });
r.run_for(#{ steps: 5 });
r.execute();
let out = #{ glass: 0, steel: 0, glass_big: 0, steel_small: 0 };
for p in r.particles() {
    out[p.species] += 1;
    if p.species == "glass" && p.radius > 0.75 * d { out.glass_big += 1; }
    if p.species == "steel" && p.radius < 0.75 * d { out.steel_small += 1; }
}
out
"#;
    let m = run_text(&out, text, &[]).unwrap().cast::<rhai::Map>();
    let n = |k: &str| m[k].as_int().unwrap();
    assert_eq!((n("glass"), n("steel")), (30, 12), "{m:?}");
    assert_eq!((n("glass_big"), n("steel_small")), (0, 0), "{m:?}");
}

#[test]
fn a_pair_can_give_its_own_cohesion_twisting_and_rolling() {
    // Cohesion between glass and chalk only, a twist spring only against the walls, and no
    // rolling resistance between chalk and the walls: the
    // manifest names those pairs' laws, and every other pair keeps its materials' (the
    // paper's law, in the batched kernel).
    let out = fresh_dir("species-pair-parts");
    let text = r#"
let d = 1e-3;
let r = new_run("parts", #{ dt: 1e-5, seed: 1 });
r.material(#{ name: "glass", density: 2500.0, collision_time: 5e-5, restitution: 0.5, friction: 0.5 });
r.material(#{ name: "chalk", density: 2000.0, collision_time: 5e-5, restitution: 0.5, friction: 0.6 });
r.material(#{ name: "steel", density: 7800.0, collision_time: 5e-5, restitution: 0.5, friction: 0.3 });
r.pair(#{ materials: ["glass", "chalk"], cohesion: "sjkr", cohesion_energy_density: 2e4 });
r.pair(#{ materials: ["glass", "steel"], twisting: "sds", twisting_friction: 0.2 });
r.pair(#{ materials: ["chalk", "steel"], rolling: "none" });
r.open_box(#{ width: 6.0 * d, material: "steel" });
r.fill(#{ count: 40, diameter: d, species: "glass", lo: [0.0, 0.0, 0.0], hi: [6e-3, 6e-3, 0.006] });
r.fill(#{ count: 40, diameter: d, species: "chalk", lo: [0.0, 0.0, 0.006], hi: [6e-3, 6e-3, 0.012] });
r.run_for(#{ name: "pour", time: 0.03 });
r.execute();
"#;
    let _ = run_text(&out, text, &[]).unwrap();
    let m = Manifest::load(&out.join("parts")).unwrap();
    let laws = &m.derived.laws;
    let line = |pair: &str| {
        laws.iter()
            .find(|l| l.starts_with(pair))
            .unwrap_or_else(|| panic!("no {pair} in {laws:?}"))
            .clone()
    };
    assert!(
        line("glass–chalk").contains("linear/linear/spring+sjkr, scalar"),
        "{laws:?}"
    );
    assert!(
        line("glass–steel").contains("linear/linear/spring+twisting-sds, scalar"),
        "{laws:?}"
    );
    assert!(
        line("chalk–steel").contains("linear/linear/none, scalar"),
        "{laws:?}"
    );
    for pair in ["glass–glass", "chalk–chalk", "steel–steel"] {
        let l = line(pair);
        assert!(
            l.contains("linear/linear/spring,") && !l.contains("scalar kernel"),
            "{l}"
        );
    }
}

#[test]
fn a_pair_part_without_its_constant_is_refused_at_its_line() {
    let out = fresh_dir("species-pair-bad");
    let text = r#"
let r = new_run("bad", #{ dt: 1e-5, seed: 1 });
r.material(#{ name: "glass", density: 2500.0, collision_time: 5e-5, restitution: 0.5, friction: 0.5 });
r.material(#{ name: "chalk", density: 2000.0, collision_time: 5e-5, restitution: 0.5, friction: 0.6 });
r.pair(#{ materials: ["glass", "chalk"], cohesion: "sjkr" });
"#;
    let e = run_text(&out, text, &[]).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("needs `cohesion_energy_density`") && msg.contains("script.rhai:5:"),
        "{msg}"
    );
}
