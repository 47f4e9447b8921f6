//! Extraction removes exactly N_e particles per event, only from the region, reproducibly.

use crate::common::*;

#[test]
fn extraction_removes_n_e_per_event_from_the_region_only() {
    let out = fresh_dir("extract");
    // 100 spheres at rest on a lattice without gravity (nothing moves): ids 0–49 have
    // centres at z = 1 mm, ids 50–99 at z = 5 mm. Candidates: z < 3 mm.
    let script = r#"
        let r = new_run("lattice", #{ dt: 1e-5, gravity: 0.0, seed: 11 });
        r.material(#{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 });
        for k in 0..100 {
            let z = if k < 50 { 1e-3 } else { 5e-3 };
            let i = k % 50;
            r.sphere(#{ position: [(i % 10) * 2e-3, (i / 10) * 2e-3, z], diameter: 1e-3 });
        }
        r.sample(#{ every_steps: 100 });
        r.extract(#{ every: 0.002, count: 7, below: 3e-3, duration: 0.01 });
        r.execute()
    "#;
    let d = run_text(&out, script, &[]).unwrap();
    // 0.01 s / 0.002 s = 5 events (at 0, 2, 4, 6, 8 ms) of 7: 35 removed, 65 left.
    assert_eq!(float(&d, "particles"), 65.0);
    let log = std::fs::read_to_string(out.join("lattice/removals.csv")).unwrap();
    let rows: Vec<&str> = log.lines().skip(1).collect();
    assert_eq!(rows.len(), 5);
    let mut all = Vec::new();
    for (k, row) in rows.iter().enumerate() {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(f[2], k.to_string(), "event number");
        assert_eq!(
            f[3],
            (50 - 7 * k).to_string(),
            "candidates: those left below 3 mm"
        );
        assert_eq!(f[4], "7");
        let ids: Vec<u32> = f[5].split(' ').map(|s| s.parse().unwrap()).collect();
        assert_eq!(ids.len(), 7);
        assert!(ids.iter().all(|&i| i < 50), "only from the region: {ids:?}");
        all.extend(ids);
    }
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 35, "never the same particle twice");
    // The series sees the removals.
    let series = read_csv(&out.join("lattice/series.csv"));
    assert_eq!(series.last().unwrap()["particles"], 65.0);
    assert_eq!(series.last().unwrap()["removed"], 35.0);

    // Same seed: the same particles; another seed: others.
    let again = fresh_dir("extract-again");
    let _ = run_text(&again, script, &[]).unwrap();
    assert_eq!(
        std::fs::read_to_string(again.join("lattice/removals.csv")).unwrap(),
        log
    );
    let other = fresh_dir("extract-other");
    let _ = run_text(&other, &script.replace("seed: 11", "seed: 12"), &[]).unwrap();
    assert_ne!(
        std::fs::read_to_string(other.join("lattice/removals.csv")).unwrap(),
        log
    );
}

#[test]
fn of_height_current_follows_the_column_as_it_sinks() {
    // The lattice of the test above plus sphere 100 at z = 20 mm falling at 2 m/s (no
    // gravity) through a gap of the lattice (√2 mm from every lattice sphere: no contact).
    // The top, max(z + R), is 20.5 − 2000 t mm until the falling sphere passes 5 mm. Events
    // every 2 ms, candidates below half the current top: 10.25, 8.25, 6.25 mm (both layers),
    // then 4.25 and 2.75 mm (only the layer at 1 mm). With of_height "initial" the height
    // stays 10.25 mm: both layers stay eligible, and the falling sphere joins them.
    let script = |of_height: &str| {
        format!(
            r#"
        let r = new_run("lattice", #{{ dt: 1e-5, gravity: 0.0, seed: 11 }});
        r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 }});
        for k in 0..100 {{
            let z = if k < 50 {{ 1e-3 }} else {{ 5e-3 }};
            let i = k % 50;
            r.sphere(#{{ position: [(i % 10) * 2e-3, (i / 10) * 2e-3, z], diameter: 1e-3 }});
        }}
        r.sphere(#{{ position: [1e-3, 1e-3, 20e-3], velocity: [0.0, 0.0, -2.0], diameter: 1e-3 }});
        r.sample(#{{ every_steps: 100 }});
        r.checkpoints(#{{ every: 0.001 }});
        r.extract(#{{ every: 0.002, count: 7, below_fraction: 0.5, of_height: "{of_height}",
                     duration: 0.01 }});
        r.execute()
    "#
        )
    };
    let rows = |out: &std::path::Path| -> Vec<(usize, Vec<u32>)> {
        std::fs::read_to_string(out.join("lattice/removals.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|row| {
                let f: Vec<&str> = row.split(',').collect();
                let ids = f[5].split(' ').map(|s| s.parse().unwrap()).collect();
                (f[3].parse().unwrap(), ids)
            })
            .collect()
    };
    let current = fresh_dir("extract-current");
    let _ = run_text(&current, &script("current"), &[]).unwrap();
    let ev = rows(&current);
    assert_eq!(ev.len(), 5);
    for (k, (candidates, _)) in ev.iter().take(3).enumerate() {
        assert_eq!(*candidates, 100 - 7 * k, "event {k}: both layers eligible");
    }
    let left_low = 50
        - ev[..3]
            .iter()
            .flat_map(|e| &e.1)
            .filter(|&&i| i < 50)
            .count();
    assert_eq!(ev[3].0, left_low, "event 3: only the spheres left at 1 mm");
    assert!(
        ev[3..].iter().all(|e| e.1.iter().all(|&i| i < 50)),
        "{ev:?}"
    );

    // Killed at 5 ms (after the checkpoint at 4 ms) and resumed: the rule is not in the
    // checkpoint but in the plan, so events 3 and 4 must again follow the top.
    let cut = fresh_dir("extract-current-cut");
    let path = cut.join("script.rhai");
    std::fs::write(&path, script("current")).unwrap();
    let mut e = env(&cut, 1, &[]);
    e.abort_at_step = Some(500);
    assert!(run_file(&path, e).is_err(), "aborted");
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&path, e).unwrap();
    assert_eq!(rows(&cut), ev, "resumed: the same candidates and removals");

    let initial = fresh_dir("extract-initial");
    let _ = run_text(&initial, &script("initial"), &[]).unwrap();
    let ev = rows(&initial);
    for (k, (candidates, _)) in ev.iter().take(3).enumerate() {
        assert_eq!(*candidates, 100 - 7 * k, "event {k}: H0 fixed at the start");
    }
    // By 6 ms the falling sphere (z = 8 mm) is below the fixed 10.25 mm and eligible too.
    assert_eq!(
        ev[3].0,
        100 - 21 + 1,
        "event 3: the layers and the falling sphere"
    );

    let bad = fresh_dir("extract-bad");
    let err = run_text(&bad, &script("middle"), &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("of_height") && err.contains("middle"), "{err}");
}

#[test]
fn walls_of_their_own_friction_keep_it() {
    // A sphere launched along the floor at v0 = 0.1 m/s. On a floor with the spheres' μ = 0.5
    // it slides until it rolls, then rolls at 5/7 v0 (no rolling friction here): the sliding
    // phase lasts 2 v0/(7 μ g) = 5.8 ms, well inside the 0.05 s run. On a frictionless floor
    // (wall_friction 0) nothing acts along it and it keeps v0. The floor's vertical
    // oscillation is damped within a few ms; 2 % covers what is left of it.
    let script = |extra: &str| {
        format!(
            r#"
        let r = new_run("slide", #{{ dt: 1e-5, seed: 1 }});
        r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 {extra} }});
        r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] }});
        r.sphere(#{{ position: [0.0, 0.0, 5e-4], velocity: [0.1, 0.0, 0.0], diameter: 1e-3 }});
        r.sample(#{{ every_steps: 100 }});
        r.run_for(#{{ time: 0.05 }});
        r.execute()
    "#
        )
    };
    let speed = |extra: &str, name: &str| {
        let out = fresh_dir(name);
        let _ = run_text(&out, &script(extra), &[]).unwrap();
        read_csv(&out.join("slide/series.csv")).last().unwrap()["max_speed_m_s"]
    };
    let rough = speed("", "wall-rough");
    assert!((rough / (0.1 * 5.0 / 7.0) - 1.0).abs() < 0.02, "{rough}");
    let smooth = speed(", wall_friction: 0.0", "wall-smooth");
    assert!((smooth / 0.1 - 1.0).abs() < 0.02, "{smooth}");
}
