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
