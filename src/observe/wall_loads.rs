//! The load on each wall: the total force and torque that the spheres touching it put on it,
//! summed over its contacts in list order (so the same on any thread count). Reads the wall
//! contacts' per-contact loads and the particles' positions; writes nothing.

use glam::DVec3;

use crate::physics::contact::{WallContactStore, WallLoad};
use crate::world::{Position, Wall};

/// The force (N) and torque (N m, about the wall's `point`) that the spheres put on each of
/// `walls` (by wall index), from the contacts of `store` whose particles sit at `pos` (rows):
///
/// F_w = −Σ_c f_c,  τ_w = −Σ_c [τ_c + (x_c − p_w) × f_c],
///
/// with f_c and τ_c the force and torque that contact c put on its sphere (centre x_c, the
/// torque about that centre, rolling couple included) this step. By Newton's third law the
/// wall takes −f_c at the contact point and the opposite couple; moving the sphere's torque
/// from its centre to p_w adds (x_c − p_w) × f_c. A sphere resting on a floor thus loads it
/// with its weight, and a column at rest loads its walls with its weight in total.
pub fn wall_loads(store: &WallContactStore, pos: &[Position], walls: &[Wall]) -> Vec<WallLoad> {
    let mut out = vec![WallLoad::default(); walls.len()];
    for k in 0..store.len() {
        if !store.is_touching(k) {
            continue;
        }
        let (w, r) = (store.wall(k) as usize, store.row(k) as usize);
        let (Some(wall), Some(x)) = (walls.get(w), pos.get(r)) else {
            continue;
        };
        let c = store.load(k);
        out[w].force -= c.force;
        out[w].torque -= c.torque + (x.0 - wall.point).cross(c.force);
    }
    out
}

/// The `series.csv` columns of `n` walls' loads, six per wall (1-based, as messages count
/// walls): `wall1_fx_N`, `wall1_fy_N`, `wall1_fz_N`, `wall1_tx_Nm`, `wall1_ty_Nm`,
/// `wall1_tz_Nm`, then wall 2, ….
pub fn columns(n: usize) -> Vec<String> {
    (1..=n)
        .flat_map(|k| {
            ["fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"].map(|c| format!("wall{k}_{c}"))
        })
        .collect()
}

/// The values of [`columns`] for `loads`.
pub fn values(loads: &[WallLoad]) -> Vec<f64> {
    loads
        .iter()
        .flat_map(|l| {
            let (f, t): (DVec3, DVec3) = (l.force, l.torque);
            [f.x, f.y, f.z, t.x, t.y, t.z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_and_values_line_up_six_per_wall() {
        let c = columns(2);
        assert_eq!(c.len(), 12);
        assert_eq!(
            (c[2].as_str(), c[11].as_str()),
            ("wall1_fz_N", "wall2_tz_Nm")
        );
        let l = WallLoad {
            force: DVec3::new(1.0, 2.0, 3.0),
            torque: DVec3::new(4.0, 5.0, 6.0),
        };
        assert_eq!(values(&[l]), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }
}
