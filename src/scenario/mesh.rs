//! The script verb `mesh`: a wall from a triangle mesh in an STL file (ASCII or binary),
//!
//! ```text
//! let k = r.mesh(#{ file: "hopper.stl", scale: 0.001, rotate: #{ axis: [1, 0, 0], degrees: 90 },
//!                   translate: [0.0, 0.0, 0.05], material: "steel",
//!                   point: [0, 0, 0], axis: [0, 0, 1], velocity: [0, 0, 0], angular_velocity: 0 });
//! ```
//!
//! The file's coordinates are multiplied by `scale` (required: STL carries no units; 0.001
//! for a file in millimetres), turned by `rotate` about the file's origin, then moved by
//! `translate` (m). `point` (default: the centre of the placed mesh's bounds) and `axis`
//! (default z) are the axis a mesh spins about with `angular_velocity` (rad/s, or a vector
//! along the axis); `velocity` (m/s) translates it. `set_wall` changes both later, as for any
//! wall. The welded, checked mesh ([`TriMesh::new`]) is refused at this line with the
//! triangle at fault, and what welding or orientation repaired is printed as a warning.
//! Returns the wall's index, as `wall` does. Reads the STL file (relative to the script's
//! folder); writes the run being built and the mesh registry.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use rhai::{Engine, Map, NativeCallContext};

use crate::scenario::api::RunHandle;
use crate::scenario::boundaries::{add_wall, with_motion};
use crate::scenario::options::{Opts, Required, ScriptResult, fail};
use crate::world::Wall;
use crate::world::mesh::TriMesh;

/// Registers `mesh`; files are found relative to `base` (the script's folder).
pub fn register_mesh(engine: &mut Engine, base: PathBuf) {
    engine.register_fn(
        "mesh",
        move |ctx: NativeCallContext, r: &mut RunHandle, options: Map| -> ScriptResult<i64> {
            let o = Opts::new(
                "mesh",
                options,
                &[
                    "file",
                    "scale",
                    "rotate",
                    "translate",
                    "material",
                    "point",
                    "axis",
                    "velocity",
                    "angular_velocity",
                ],
            )?;
            let file = o
                .string("file")?
                .or_missing("mesh", "missing `file` (an STL file, ASCII or binary)")?;
            let scale = match o.f64("scale")? {
                None => {
                    return fail(
                        "mesh",
                        "missing `scale`: STL files carry no units; give the metres per file \
                         unit (1 for a file in metres, 0.001 for millimetres)",
                    );
                }
                Some(s) if s <= 0.0 => {
                    return fail(
                        "mesh",
                        format!("`scale` = {s} must be positive (metres per file unit)"),
                    );
                }
                Some(s) => s,
            };
            let rotation = match o.map("rotate")? {
                None => DQuat::IDENTITY,
                Some(m) => {
                    let q = Opts::new("mesh", m, &["axis", "degrees"])?;
                    let axis = q
                        .vec3("axis")?
                        .or_missing("mesh", "rotate: missing `axis` [x, y, z]")?;
                    if axis.length() < 1e-12 {
                        return fail("mesh", "rotate: `axis` must not be zero");
                    }
                    let deg = q.req_f64("degrees", "°")?;
                    DQuat::from_axis_angle(axis.normalize(), deg.to_radians())
                }
            };
            let translate = o.vec3("translate")?.unwrap_or(DVec3::ZERO);
            let path = resolve(&base, &file);
            let soup = crate::io::stl::read_triangles(&path).map_err(|e| format!("mesh: {e}"))?;
            let placed: Vec<[DVec3; 3]> = soup
                .iter()
                .map(|t| t.map(|v| rotation * (scale * v) + translate))
                .collect();
            let (mesh, repairs) = TriMesh::new(&file, &placed).map_err(|e| format!("mesh: {e}"))?;
            for note in &repairs {
                eprintln!("warning ({}): mesh {file}: {note}", ctx.call_position());
            }
            let centre = 0.5 * (mesh.lo + mesh.hi);
            let point = o.vec3("point")?.unwrap_or(centre);
            let axis = o.vec3("axis")?.unwrap_or(DVec3::Z);
            if axis.length() < 1e-12 {
                return fail("mesh", "`axis` must not be zero");
            }
            let wall = Wall::of_mesh(mesh, point, axis, 0);
            let wall = with_motion(&o, "mesh", wall)?;
            add_wall(r, &o, wall)
        },
    );
}

/// `file` as given if absolute, otherwise next to the script.
fn resolve(base: &Path, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}
