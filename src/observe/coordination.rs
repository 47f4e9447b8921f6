//! Coordination number Z (protocol §4): reads the contact lists' per-pair normal forces.

use crate::physics::contact::{ContactStore, WallContactStore};

/// Mean coordination number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordination {
    /// Z = 2 × (touching particle pairs) / N — the default of protocol §4.
    pub particles: f64,
    /// Z including particle–wall contacts (each counted once, for the particle).
    pub with_walls: f64,
}

/// Z from the contact lists for `n` particles (0 for none).
pub fn coordination(pairs: &ContactStore, walls: &WallContactStore, n: usize) -> Coordination {
    if n == 0 {
        return Coordination {
            particles: 0.0,
            with_walls: 0.0,
        };
    }
    let pp = pairs.touching_count() as f64;
    let pw = walls.touching_count() as f64;
    Coordination {
        particles: 2.0 * pp / n as f64,
        with_walls: (2.0 * pp + pw) / n as f64,
    }
}

/// Contacts per particle row: (touching particle pairs, touching wall contacts) of each row
/// whose particle id `ids` lists; None when the lists were not built for these rows (before the first force
/// pass, or right after particles were added or removed).
pub fn per_particle(
    pairs: &ContactStore,
    walls: &WallContactStore,
    ids: &[u32],
) -> Option<(Vec<i32>, Vec<i32>)> {
    if pairs.row_ids() != ids {
        return None;
    }
    let n = ids.len();
    let (mut z, mut zw) = (vec![0i32; n], vec![0i32; n]);
    for (i, j, _) in pairs.touching_pairs() {
        z[i as usize] += 1;
        z[j as usize] += 1;
    }
    for (k, _) in walls.touching_states() {
        zw[walls.row(k) as usize] += 1;
    }
    Some((z, zw))
}
