//! What the ranks of a decomposed run hand each other after the contact stage (see
//! [`ranks`](crate::ranks)): each rank ran the tasks of its own run of blocks
//! ([`own_blocks`], by [`block_costs`]); every rank then gets every rank's rows of force and torque, their wall
//! contacts (history, flags, loads) and the deepest overlap at once ([`share_contact_stage`]),
//! and the pair history of the other ranks' blocks when something reads it
//! ([`share_pairs`]: a rebuild of the lists, an observable, a checkpoint).
//!
//! Reads and writes Force, Torque, the contact stores and [`Ranks`]; nothing in a run of one
//! process.

use std::ops::Range;

use crate::physics::contact::kernel::{Deepest, deeper};
use crate::physics::contact::{ContactState, ContactStore, WallContactStore, WallLoad};
use crate::ranks::{Ranks, Transport, cut_blocks};
use crate::world::{Force, Torque};

/// The run of blocks of each rank (`cuts[k]..cuts[k + 1]`), cut by the work of each block:
/// its pairs, its rows and its rows' wall pairs. A function of the lists alone, which every
/// rank holds alike.
pub(crate) fn own_blocks(
    store: &ContactStore,
    walls: &WallContactStore,
    size: usize,
) -> Vec<usize> {
    cut_blocks(&block_costs(store, walls), size)
}

/// The work of each block of the lists: its pairs, its rows and its rows' wall pairs.
pub(crate) fn block_costs(store: &ContactStore, walls: &WallContactStore) -> Vec<u64> {
    let b = &store.blocks;
    let ws = &walls.row_start;
    store
        .block_pairs
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (r0, r1) = (b[k] as usize, b[k + 1] as usize);
            let wall = ws.get(r1).zip(ws.get(r0)).map_or(0, |(e, s)| e - s);
            u64::from(p[4] - p[0]) + (r1 - r0) as u64 + u64::from(wall)
        })
        .collect()
}

/// Every rank's part `parts[k]` of `data` (consecutive parts), `W` numbers an item, into
/// every rank's `data`.
fn share_f64<T, const W: usize>(
    t: &dyn Transport,
    data: &mut [T],
    parts: &[Range<usize>],
    get: impl Fn(&T) -> [f64; W],
    set: impl Fn(&mut T, &[f64]),
) {
    let mine: Vec<f64> = data[parts[t.rank()].clone()]
        .iter()
        .flat_map(&get)
        .collect();
    let counts: Vec<usize> = parts.iter().map(|p| p.len() * W).collect();
    let mut all = vec![0.0; counts.iter().sum()];
    t.all_gather_f64(&mine, &counts, &mut all);
    let whole = parts[0].start..parts[parts.len() - 1].end;
    for (d, x) in data[whole].iter_mut().zip(all.chunks_exact(W)) {
        set(d, x);
    }
}

/// [`share_f64`] for flags.
fn share_flags(t: &dyn Transport, data: &mut [bool], parts: &[Range<usize>]) {
    let mine: Vec<u8> = data[parts[t.rank()].clone()]
        .iter()
        .map(|&b| b as u8)
        .collect();
    let counts: Vec<usize> = parts.iter().map(Range::len).collect();
    let mut all = vec![0u8; counts.iter().sum()];
    t.all_gather_u8(&mine, &counts, &mut all);
    let whole = parts[0].start..parts[parts.len() - 1].end;
    for (d, x) in data[whole].iter_mut().zip(all) {
        *d = x != 0;
    }
}

fn state_of(s: &ContactState) -> [f64; 8] {
    let (t, r) = (s.tangential, s.rolling);
    [
        t.x,
        t.y,
        t.z,
        r.x,
        r.y,
        r.z,
        s.normal_force,
        s.tangential_force_sq,
    ]
}

fn set_state(s: &mut ContactState, x: &[f64]) {
    s.tangential = glam::DVec3::new(x[0], x[1], x[2]);
    s.rolling = glam::DVec3::new(x[3], x[4], x[5]);
    s.normal_force = x[6];
    s.tangential_force_sq = x[7];
}

/// States, flags and twist springs of the pairs `parts[k]` of each rank.
fn share_states(
    t: &dyn Transport,
    (state, touching, twist): (&mut [ContactState], &mut [bool], &mut [f64]),
    parts: &[Range<usize>],
) {
    share_f64(t, state, parts, state_of, set_state);
    share_flags(t, touching, parts);
    if !twist.is_empty() {
        share_f64(t, twist, parts, |&x| [x], |d, x| *d = x[0]);
    }
}

/// After the contact stage of a decomposed run: every rank's rows of force and torque (rank
/// k's rows are `rows[k]`), their wall contacts, and the deepest overlap of all, into every
/// rank. Returns the deepest (pair, wall) overlap over every rank, as one process finds it.
pub(crate) fn share_contact_stage(
    ranks: &Ranks,
    rows: &[Range<usize>],
    (force, torque): (&mut [Force], &mut [Torque]),
    walls: &mut WallContactStore,
    deepest: (Deepest, Deepest),
) -> (Deepest, Deepest) {
    let t = &*ranks.transport;
    let v3 = |v: &glam::DVec3| v.to_array();
    share_f64(
        t,
        force,
        rows,
        |f| v3(&f.0),
        |f, x| f.0 = glam::DVec3::from_slice(x),
    );
    share_f64(
        t,
        torque,
        rows,
        |f| v3(&f.0),
        |f, x| f.0 = glam::DVec3::from_slice(x),
    );
    let ws = &walls.row_start;
    let wall_parts: Vec<Range<usize>> = rows
        .iter()
        .map(|r| ws[r.start] as usize..ws[r.end] as usize)
        .collect();
    share_states(
        t,
        (&mut walls.state, &mut walls.touching, &mut walls.twist),
        &wall_parts,
    );
    share_f64(
        t,
        &mut walls.load,
        &wall_parts,
        |l: &WallLoad| {
            let (f, m) = (l.force, l.torque);
            [f.x, f.y, f.z, m.x, m.y, m.z]
        },
        |l, x| {
            l.force = glam::DVec3::from_slice(&x[..3]);
            l.torque = glam::DVec3::from_slice(&x[3..]);
        },
    );
    // The deepest overlaps: (fraction, row or pair index; −1 for none), folded in rank order
    // with the same tie-break as one process's fold.
    let idx = |d: Deepest| if d.1 == usize::MAX { -1.0 } else { d.1 as f64 };
    let mine = [deepest.0.0, idx(deepest.0), deepest.1.0, idx(deepest.1)];
    let mut all = vec![0.0; 4 * t.size()];
    t.all_gather_f64(&mine, &vec![4; t.size()], &mut all);
    let back = |v: f64, i: f64| -> Deepest { (v, if i < 0.0 { usize::MAX } else { i as usize }) };
    all.chunks_exact(4)
        .fold(((0.0, usize::MAX), (0.0, usize::MAX)), |(p, w), x| {
            (deeper(p, back(x[0], x[1])), deeper(w, back(x[2], x[3])))
        })
}

/// The pairs of each rank's run of blocks, `cuts` as [`own_blocks`] gives them.
fn pair_parts(store: &ContactStore, cuts: &[usize]) -> Vec<Range<usize>> {
    let bp = &store.block_pairs;
    let start = |b: usize| bp.get(b).map_or(store.i.len(), |p| p[0] as usize);
    cuts.windows(2).map(|c| start(c[0])..start(c[1])).collect()
}

/// Brings every rank's pair history, flags, twist springs and (where recorded) pair forces
/// up to date from the ranks that ran them; a no-op where they are already (or in one
/// process). Collective: every rank calls it at the same point.
pub fn share_pairs(ranks: &mut Ranks, store: &mut ContactStore, walls: &WallContactStore) {
    if !ranks.pairs_stale {
        return;
    }
    ranks.pairs_stale = false;
    if store.block_pairs.is_empty() {
        return;
    }
    let t = &*ranks.transport;
    let parts = pair_parts(store, &own_blocks(store, walls, t.size()));
    share_states(
        t,
        (&mut store.state, &mut store.touching, &mut store.twist),
        &parts,
    );
    if !store.force.is_empty() {
        share_f64(
            t,
            &mut store.force,
            &parts,
            |v| v.to_array(),
            |v, x| *v = glam::DVec3::from_slice(x),
        );
    }
}
