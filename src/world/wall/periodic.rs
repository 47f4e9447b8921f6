//! A wall in a periodic box: whether it may stand there (it must not vary along a periodic
//! axis), and a mesh wall's wrap of the sphere centres into the period. Reads the wall, its
//! mesh and the box; writes the wall's wrap.

use glam::DVec3;

use crate::world::PeriodicBox;
use crate::world::{Wall, WallShape};

impl Wall {
    /// Why this wall cannot stand in the periodic box `p` (None: it can): its contacts must
    /// not depend on where along a periodic axis a sphere is, or its images would differ. A
    /// plane must be parallel to every periodic axis, a cylinder along the only one; a mesh
    /// must be a prism along each: every triangle parallel to the axis, its extent along it
    /// the period exactly (to 10⁻⁹ of it), and no motion along it. No wall stands in a
    /// shearing box.
    pub fn periodic_conflict(&self, p: &PeriodicBox) -> Option<String> {
        if let Some(s) = &p.shear {
            let (f, g) = s.axis_names();
            return Some(format!(
                "{} cannot stand in a shearing box (flow {f}, gradient {g}): its images would \
                 have to slide with the rows of images",
                self.describe()
            ));
        }
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            if !p.axes[k] {
                continue;
            }
            let e = DVec3::AXES[k];
            let invariant = match self.shape {
                WallShape::Plane => self.normal.dot(e).abs() < 1e-12,
                WallShape::Cylinder { .. } => self.normal.cross(e).length() < 1e-12,
                WallShape::Orifice { .. } | WallShape::Slot { .. } => false,
                WallShape::Mesh { .. } => match self.mesh_periodic_conflict(p, k) {
                    Some(why) => return Some(why),
                    None => true,
                },
            };
            if !invariant {
                return Some(format!(
                    "{} is not the same all along the periodic axis {name}: a wall of a \
                     periodic run must be a plane parallel to every periodic axis, a \
                     cylinder along the only one, or a mesh that is a prism along each",
                    self.describe()
                ));
            }
            if self.angular_velocity != DVec3::ZERO
                && !matches!(self.shape, WallShape::Cylinder { .. })
            {
                return Some(format!(
                    "{} spins, so its surface velocity changes along the periodic axis {name}",
                    self.describe()
                ));
            }
        }
        None
    }

    /// Why a mesh wall varies along the periodic axis `k` of `p` (None: it is a prism along
    /// it, spanning the period, that does not move along it).
    fn mesh_periodic_conflict(&self, p: &PeriodicBox, k: usize) -> Option<String> {
        let name = ["x", "y", "z"][k];
        let e = DVec3::AXES[k];
        let mesh = self.mesh()?;
        let n = crate::units::fmt_number;
        for t in 0..mesh.triangles.len() {
            let normal = self.to_world_direction(mesh.normals[t]);
            if normal.dot(e).abs() > 1e-9 {
                return Some(format!(
                    "{} varies along the periodic axis {name}: its triangle {t} is not parallel \
                     to the axis (normal {}); a mesh in a periodic box must be a prism along \
                     each periodic axis",
                    self.describe(),
                    crate::units::fmt_vec(normal)
                ));
            }
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in &mesh.vertices {
            let w = self.to_world(*v)[k];
            lo = lo.min(w);
            hi = hi.max(w);
        }
        let (plo, phi) = (p.lo[k], p.hi[k]);
        let tol = 1e-9 * (phi - plo);
        if (lo - plo).abs() > tol || (hi - phi).abs() > tol {
            return Some(format!(
                "{} spans {name} = {}–{} m, not the periodic box's {}–{} m: a mesh in a \
                 periodic box must span the period along each periodic axis exactly",
                self.describe(),
                n(lo),
                n(hi),
                n(plo),
                n(phi)
            ));
        }
        if self.velocity.dot(e) != 0.0 {
            return Some(format!(
                "{} moves along the periodic axis {name} (velocity {} m/s)",
                self.describe(),
                crate::units::fmt_vec(self.velocity)
            ));
        }
        None
    }

    /// A mesh wall's periodic wrap (period lower ends, lengths; lengths 0 where the box does
    /// not repeat, and for every other shape).
    pub fn wrap(&self) -> (DVec3, DVec3) {
        match self.shape {
            WallShape::Mesh {
                wrap_lo, wrap_len, ..
            } => (wrap_lo, wrap_len),
            _ => (DVec3::ZERO, DVec3::ZERO),
        }
    }

    /// The same wall, told the periodic box `p` it stands in: a mesh then meets each sphere's
    /// centre wrapped into the period along the periodic axes (other shapes are unchanged).
    pub fn in_periodic_box(self, p: &PeriodicBox) -> Self {
        let mut wall = self;
        if let WallShape::Mesh {
            wrap_lo, wrap_len, ..
        } = &mut wall.shape
        {
            for k in 0..3 {
                if p.axes[k] {
                    wrap_lo[k] = p.lo[k];
                    wrap_len[k] = p.hi[k] - p.lo[k];
                }
            }
        }
        wall
    }
}
