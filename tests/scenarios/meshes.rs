//! The `mesh` verb: a wall from an STL file. A run on a meshed floor writes the mesh's load
//! in `series.csv` like any wall's; every bad mesh or option is refused at its line, naming
//! what is wrong.

use glam::DVec3;
use unjam::io::stl::write_triangles;

use crate::common::*;

/// The square [0, 6 mm]² in z = 0 as two triangles, in millimetres.
fn floor_mm() -> Vec<[DVec3; 3]> {
    let (a, b, c, d) = (
        DVec3::ZERO,
        DVec3::new(6.0, 0.0, 0.0),
        DVec3::new(6.0, 6.0, 0.0),
        DVec3::new(0.0, 6.0, 0.0),
    );
    vec![[a, b, c], [a, c, d]]
}

/// A script on a box whose floor is the mesh `mesh_line` (line 3) over a plane floor 1 mm
/// below; 60 spheres poured in.
fn script(mesh_line: &str) -> String {
    format!(
        r#"let r = new_run("m", #{{ dt: 1e-5, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 }});
{mesh_line}
r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0] }});
r.wall(#{{ point: [0.006, 0.0, 0.0], normal: [-1.0, 0.0, 0.0] }});
r.wall(#{{ point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0] }});
r.wall(#{{ point: [0.0, 0.006, 0.0], normal: [0.0, -1.0, 0.0] }});
r.wall(#{{ point: [0.0, 0.0, -0.001], normal: [0.0, 0.0, 1.0] }});
r.fill(#{{ count: 60, diameter: 0.001, lo: [0.0, 0.0, 0.0], hi: [0.006, 0.006, 0.006] }});
r.sample(#{{ every: 1e-3 }});
r.run_for(#{{ time: 0.05 }});
r.execute();
"#
    )
}

#[test]
fn a_meshed_floor_carries_the_pour() {
    let dir = fresh_dir("mesh-floor");
    write_triangles(&dir.join("floor.stl"), &floor_mm()).unwrap();
    let text = script(r#"r.mesh(#{ file: "floor.stl", scale: 0.001 });"#);
    let _ = run_text(&dir, &text, &[]).unwrap();
    let rows = read_csv(&dir.join("m").join("series.csv"));
    let last = rows.last().unwrap();
    let key = rows[0]
        .keys()
        .find(|k| k.as_str() == "wall1_fz_N")
        .unwrap_or_else(|| {
            panic!(
                "no load column of the mesh (wall 1) in {:?}",
                rows[0].keys()
            )
        })
        .clone();
    // 0.05 s after the pour starts the spheres lie on the mesh: it carries their weight
    // (pushed down), the plane floor below it nothing.
    let weight = 60.0 * 2500.0 * std::f64::consts::PI / 6.0 * 1e-9 * 9.81;
    let fz = last[&key];
    assert!(fz < -0.5 * weight, "the mesh carries {fz} N of {weight} N");
    let below = key.replace("wall1_", "wall6_");
    assert_eq!(last[&below], 0.0, "the plane under the mesh was reached");
}

#[test]
fn bad_meshes_and_options_are_refused_at_their_line() {
    let dir = fresh_dir("mesh-bad");
    write_triangles(&dir.join("floor.stl"), &floor_mm()).unwrap();
    let mut flat = floor_mm();
    flat.push([
        DVec3::ZERO,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(3.0, 3.0, 0.0),
    ]);
    write_triangles(&dir.join("degenerate.stl"), &flat).unwrap();
    std::fs::write(dir.join("empty.stl"), "").unwrap();
    std::fs::write(
        dir.join("notes.stl"),
        "a text file named .stl, long enough to be taken for a binary header by a careless reader",
    )
    .unwrap();
    // A ramp: the floor's square rising along x (its triangles tilted towards x).
    let ramp: Vec<[DVec3; 3]> = floor_mm()
        .iter()
        .map(|t| t.map(|v| DVec3::new(v.x, v.y, 0.1 * v.x)))
        .collect();
    write_triangles(&dir.join("ramp.stl"), &ramp).unwrap();
    let cases: [(&str, &str); 10] = [
        (r#"r.mesh(#{ file: "floor.stl" });"#, "missing `scale`"),
        (
            r#"r.mesh(#{ file: "floor.stl", scale: 0.0 });"#,
            "`scale` = 0 must be positive",
        ),
        (
            r#"r.mesh(#{ file: "empty.stl", scale: 0.001 });"#,
            "empty.stl is empty",
        ),
        (
            r#"r.mesh(#{ file: "notes.stl", scale: 0.001 });"#,
            "is not a binary STL file",
        ),
        (
            r#"r.mesh(#{ file: "missing.stl", scale: 0.001 });"#,
            "cannot read the STL file",
        ),
        (
            r#"r.mesh(#{ file: "degenerate.stl", scale: 0.001 });"#,
            "triangle 2 is degenerate",
        ),
        (
            r#"r.mesh(#{ file: "floor.stl", scale: 0.001, size: 2 });"#,
            "unknown option `size`",
        ),
        // In a box periodic along x the mesh must be a prism along x spanning the period.
        (
            r#"r.periodic(#{ x: [0.0, 0.008] }); r.mesh(#{ file: "floor.stl", scale: 0.001 });"#,
            "spans x = 0–0.006 m, not the periodic box's 0–0.008 m",
        ),
        (
            r#"r.periodic(#{ x: [0.0, 0.006] }); r.mesh(#{ file: "ramp.stl", scale: 0.001 });"#,
            "varies along the periodic axis x: its triangle 0 is not parallel",
        ),
        (
            r#"r.periodic(#{ x: [0.0, 0.006] }); r.mesh(#{ file: "floor.stl", scale: 0.001, velocity: [0.01, 0.0, 0.0] });"#,
            "moves along the periodic axis x",
        ),
    ];
    for (line, says) in cases {
        let e = run_text(&dir, &script(line), &[]).unwrap_err();
        assert_eq!(e.line, Some(3), "{line}: {e:?}");
        assert!(
            e.message.contains(says),
            "{line}: `{}` lacks `{says}`",
            e.message
        );
    }
    // A mesh that cuts a sphere placed before it.
    let text = script(
        r#"r.sphere(#{ position: [0.003, 0.003, 0.0003], diameter: 0.001 }); r.mesh(#{ file: "floor.stl", scale: 0.001 });"#,
    );
    let e = run_text(&dir, &text, &[]).unwrap_err();
    assert_eq!(e.line, Some(3));
    assert!(e.message.contains("cuts"), "{}", e.message);
}

#[test]
fn a_run_on_a_spinning_mesh_resumes_bit_identically() {
    // The meshed floor turns at 20 rad/s under the pour (its triangles sweep under the
    // spheres, the lists follow it); killed between two checkpoints and resumed on another
    // thread count, the run writes the same files and ends in the same state.
    let text = script(
        r#"r.mesh(#{ file: "floor.stl", scale: 0.001, point: [0.003, 0.003, 0.0], angular_velocity: 20.0 });
r.checkpoints(#{ every_steps: 700 });
r.snapshots(#{ every: 0.01 });"#,
    );
    let folder = |name: &str| {
        let dir = fresh_dir(name);
        write_triangles(&dir.join("floor.stl"), &floor_mm()).unwrap();
        std::fs::write(dir.join("script.rhai"), &text).unwrap();
        dir
    };
    let whole = folder("mesh-spin-whole");
    let _ = run_file(&whole.join("script.rhai"), env(&whole, 2, &[])).unwrap();
    let cut = folder("mesh-spin-cut");
    let mut e = env(&cut, 1, &[]);
    e.abort_at_step = Some(3100);
    let err = run_file(&cut.join("script.rhai"), e).unwrap_err();
    assert!(err.message.contains("aborted"), "{err:?}");
    let mut e = env(&cut, 2, &[]);
    e.resume = true;
    let _ = run_file(&cut.join("script.rhai"), e).unwrap();
    let m = unjam::run::manifest::Manifest::load(&cut.join("m")).unwrap();
    assert_eq!(m.resumed, 1);
    assert_same_run(&whole.join("m"), &cut.join("m"), "a spinning mesh resumed");
    // The snapshots hold the mesh at its pose, one file per snapshot.
    let pvd = |f: &str| unjam::io::vtk::read_pvd(&whole.join("m").join(f)).unwrap();
    assert_eq!(pvd("meshes.pvd").len(), pvd("particles.pvd").len());
    let first = std::fs::read(whole.join("m/snapshots/meshes_000000.vtp")).unwrap();
    let head = String::from_utf8_lossy(&first[..first.len().min(600)]).to_string();
    assert!(
        head.contains("NumberOfPolys=\"2\"") && head.contains("force_on_wall"),
        "{head}"
    );
}

/// A solid cube of side 2 mm from (2, 2, 2) mm, as 12 triangles with their normals out.
fn solid_cube_mm() -> Vec<[DVec3; 3]> {
    let mut soup = unjam::world::mesh::closed_box_faces(2.0, 2.0, 2.0);
    for t in &mut soup {
        t.swap(1, 2);
        *t = t.map(|p| p + DVec3::splat(2.0));
    }
    soup
}

#[test]
fn spheres_inside_a_solid_mesh_are_refused_at_their_line() {
    let dir = fresh_dir("mesh-solid");
    write_triangles(&dir.join("cube.stl"), &solid_cube_mm()).unwrap();
    let run = |lines: &str| {
        let text = format!(
            r#"let r = new_run("m", #{{ dt: 1e-5, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5 }});
{lines}
r.run_for(#{{ time: 0.001 }});
r.execute();
"#
        );
        run_text(&dir, &text, &[])
    };
    let mesh = r#"r.mesh(#{ file: "cube.stl", scale: 0.001 });"#;
    // A fill whose region lies in the cube's solid: nothing can be placed there.
    let e = run(&format!(
        "{mesh}\nr.fill(#{{ count: 5, diameter: 0.0002, lo: [0.0025, 0.0025, 0.0025], hi: [0.0035, 0.0035, 0.0035] }});"
    ))
    .unwrap_err();
    assert_eq!(e.line, Some(4), "{e:?}");
    assert!(
        e.message
            .contains("behind or across wall #1 (the mesh cube.stl"),
        "{}",
        e.message
    );
    // A sphere in the solid's middle (1 mm from every face, more than the search reach):
    // declared before the mesh, the mesh hides it; declared after, the sphere is refused.
    let sphere = r#"r.sphere(#{ position: [0.003, 0.003, 0.003], diameter: 0.0002 });"#;
    let e = run(&format!("{sphere}\n{mesh}")).unwrap_err();
    assert_eq!(e.line, Some(4), "{e:?}");
    assert!(e.message.contains("behind it"), "{}", e.message);
    let e = run(&format!("{mesh}\n{sphere}")).unwrap_err();
    assert_eq!(e.line, Some(4), "{e:?}");
    assert!(e.message.contains("lies behind wall #1"), "{}", e.message);
    // Beside the cube, a fill is placed.
    let _ = run(&format!(
        "{mesh}\nr.fill(#{{ count: 5, diameter: 0.001, lo: [0.0, 0.0, 0.0], hi: [0.002, 0.002, 0.006] }});"
    ))
    .unwrap();
}

#[test]
fn a_sphere_rolls_across_the_periodic_face_on_a_mesh_as_on_a_plane() {
    // A box periodic along x (6 mm): the floor is a 72-triangle mesh spanning the period,
    // or the plane z = 0. A sphere set rolling along x (v = 0.1 m/s, ω = v/R) crosses the
    // box's face three times in 0.2 s; on the mesh it meets the triangles of the period's
    // other end after each crossing, and keeps its springs. Its end state matches the plane
    // run to 1e-9 (relative): the mesh's face contact is the plane's, up to round-off in the
    // nearest point.
    let dir = fresh_dir("mesh-periodic");
    // The floor as 6 × 6 cells of 1 mm, two triangles each: crossing the face at x = 6 mm
    // the sphere passes to triangles with no vertex in common, found through the images.
    write_triangles(&dir.join("floor.stl"), &floor_cells_mm()).unwrap();
    let run = |name: &str, floor: &str| {
        let text = format!(
            r#"let r = new_run("{name}", #{{ dt: 1e-5, seed: 1 }});
r.material(#{{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5, rolling_friction: 0.01 }});
r.periodic(#{{ x: [0.0, 0.006] }});
{floor}
r.sphere(#{{ position: [0.0055, 0.003, 0.0005], velocity: [0.1, 0.0, 0.0], angular_velocity: [0.0, 200.0, 0.0], diameter: 0.001 }});
r.sample(#{{ every: 1e-3 }});
r.run_for(#{{ time: 0.2 }});
r.execute();
r.particles()
"#
        );
        run_text(&dir, &text, &[]).unwrap().cast::<rhai::Array>()
    };
    let state = |a: &rhai::Array| {
        let m = a[0].clone_cast::<rhai::Map>();
        let v = |k: &str| unjam::scenario::options::to_vec3(&m[k]).unwrap();
        (v("position"), v("velocity"))
    };
    let (xm, vm) = state(&run(
        "mesh",
        r#"r.mesh(#{ file: "floor.stl", scale: 0.001 });"#,
    ));
    let (xp, vp) = state(&run(
        "plane",
        r#"r.wall(#{ point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });"#,
    ));
    // It went round: past x = 6, 12 and 18 mm from 5.5 mm (positions stay unwrapped), still
    // rolling (its rolling resistance slows it by 5/7 μ_r g ≈ 0.07 m/s²).
    assert!(xp.x > 0.018 && vp.x > 0.05, "{xp} {vp}");
    assert!((xm - xp).length() < 1e-9 * xp.length(), "{xm} against {xp}");
    assert!((vm - vp).length() < 1e-9 * vp.length(), "{vm} against {vp}");
}

#[test]
fn a_mesh_turns_at_an_angular_velocity_given_as_a_function_of_time() {
    // ω(t) = 20 rad/s given as a function drives the floor exactly as the number 20 does (the
    // same files); ω(t) = 400 t (a spin-up) differs, and a run killed during it resumes
    // bit-identically on another thread count (the function is evaluated again from the plan).
    let spin = |w: &str| {
        script(&format!(
            r#"let floor = r.mesh(#{{ file: "floor.stl", scale: 0.001, point: [0.003, 0.003, 0.0] }}); r.set_wall(#{{ wall: floor, angular_velocity: {w} }});
r.checkpoints(#{{ every_steps: 700 }});
r.snapshots(#{{ every: 0.01 }});"#
        ))
    };
    let go = |name: &str, w: &str, threads: usize, abort: Option<u64>, resume: bool| {
        let dir = std::env::temp_dir().join(format!("unjam-test-{name}-{}", std::process::id()));
        if !resume {
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            write_triangles(&dir.join("floor.stl"), &floor_mm()).unwrap();
            std::fs::write(dir.join("script.rhai"), spin(w)).unwrap();
        }
        let mut e = env(&dir, threads, &[]);
        e.abort_at_step = abort;
        e.resume = resume;
        (run_file(&dir.join("script.rhai"), e), dir)
    };
    let (r, number) = go("mesh-omega-number", "20.0", 2, None, false);
    let _ = r.unwrap();
    let (r, function) = go("mesh-omega-function", "|t| 20.0", 1, None, false);
    let _ = r.unwrap();
    assert_same_run(&number.join("m"), &function.join("m"), "ω as a function");
    let (r, ramp) = go("mesh-omega-ramp", "|t| 400.0 * t", 2, None, false);
    let _ = r.unwrap();
    let series = |d: &std::path::Path| std::fs::read(d.join("m/series.csv")).unwrap();
    assert_ne!(
        series(&ramp),
        series(&number),
        "the spin-up changed nothing"
    );
    let (r, _) = go("mesh-omega-cut", "|t| 400.0 * t", 1, Some(3100), false);
    assert!(r.unwrap_err().message.contains("aborted"));
    let (r, cut) = go("mesh-omega-cut", "|t| 400.0 * t", 2, None, true);
    let _ = r.unwrap();
    assert_same_run(&ramp.join("m"), &cut.join("m"), "a spin-up resumed");
}
