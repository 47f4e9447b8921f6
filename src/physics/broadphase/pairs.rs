//! The pair lists of a rebuild: the half-stencil candidate scan over the cell grid, the pairs
//! sorted by row and grouped by block for the contact stage, and the carry-over of every
//! surviving pair's history (particle–particle and particle–wall) by particle id. Reads the
//! grid, positions, radii, ids and walls; writes [`ContactStore`] and [`WallContactStore`].

use glam::DVec3;
use rayon::prelude::*;

use super::{NeighborList, ROW_CHUNK};
use crate::physics::contact::store::NO_FACET;
use crate::physics::contact::{ContactState, ContactStore, WallContactStore};
use crate::physics::split_at_ends;
use crate::world::{ParticleId, Position, Radius, Threads, TriMesh, Wall};

/// Builds the candidate pairs from the current cell list and carries history over from the
/// old lists by particle id. `twisting`: the run's laws twist, so the twist springs are kept
/// (and carried over) too.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rebuild(
    list: &mut NeighborList,
    pairs: &mut ContactStore,
    wall_pairs: &mut WallContactStore,
    pos: &[Position],
    rad: &[Radius],
    ids: &[ParticleId],
    walls: &[(u16, Wall)],
    threads: &Threads,
    twisting: bool,
) {
    let n = pos.len();
    // Pairs are listed within R_i + R_j + reach + skin.
    let skin = list.skin + list.reach;
    threads.0.install(|| {
        if n == 0 {
            // No particles: an empty grid, which cannot fail.
            let _ = list.build_cells(pos, rad, None);
        }
        let old = std::mem::take(pairs);
        let old_walls = std::mem::take(wall_pairs);
        // Rows of the old lists by particle id (ids are dense: assigned in spawn order).
        let max_id = old
            .ids
            .iter()
            .chain(ids.iter().map(|i| &i.0))
            .copied()
            .max()
            .unwrap_or(0);
        let mut old_row = vec![u32::MAX; max_id as usize + 1];
        for (r, &id) in old.ids.iter().enumerate() {
            old_row[id as usize] = r as u32;
        }
        let lookup = |id: u32| -> Option<usize> {
            old_row
                .get(id as usize)
                .filter(|&&r| r != u32::MAX)
                .map(|&r| r as usize)
        };

        // Candidate pairs, per fixed chunk of rows, from the half stencil: each pair is met
        // once, from the row whose cell (or slot within the cell) comes first, and oriented so
        // that i has the smaller id. Branch-free compaction: every candidate is written at `h`,
        // and `h` advances only when it lies within the cut-off.
        let cells = &*list;
        let mut slot = vec![0u32; n];
        for (p, &r) in cells.cell_rows.iter().enumerate() {
            slot[r as usize] = p as u32;
        }
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|c| {
                let rows = c * ROW_CHUNK..((c + 1) * ROW_CHUNK).min(n);
                let mut rs = Vec::with_capacity(rows.len() * 4);
                let mut ts = vec![0u32; rows.len() * 4];
                let mut h = 0;
                let periodic = cells.grid.periodic;
                for r in rows {
                    let (xr, rr) = (pos[r].0, rad[r].0);
                    let sep = |x: DVec3| match &periodic {
                        None => x - xr,
                        Some(p) => p.minimum_image(x - xr),
                    };
                    cells.for_each_forward_run(slot[r] as usize, xr, |run| {
                        if ts.len() < h + run.len() {
                            ts.resize((h + run.len()).max(2 * ts.len()), 0);
                        }
                        for &t in run {
                            let cut = rr + rad[t as usize].0 + skin;
                            ts[h] = t;
                            h += (sep(pos[t as usize].0).length_squared() < cut * cut) as usize;
                        }
                    });
                    rs.resize(h, r as u32);
                }
                ts.truncate(h);
                for (r, t) in rs.iter_mut().zip(ts.iter_mut()) {
                    if ids[*t as usize].0 < ids[*r as usize].0 {
                        std::mem::swap(r, t);
                    }
                }
                (rs, ts)
            })
            .collect();
        // Sorted by row i (a stable counting sort: within a row, in the order found).
        let mut owner_start = vec![0u32; n + 1];
        for (is, _) in &chunks {
            for &i in is {
                owner_start[i as usize + 1] += 1;
            }
        }
        for r in 0..n {
            owner_start[r + 1] += owner_start[r];
        }
        let total = owner_start[n] as usize;
        let mut pi = vec![0u32; total];
        let mut pj = vec![0u32; total];
        let mut fill = owner_start.clone();
        for (is, js) in &chunks {
            for (&i, &j) in is.iter().zip(js) {
                let f = &mut fill[i as usize];
                pi[*f as usize] = i;
                pj[*f as usize] = j;
                *f += 1;
            }
        }
        drop(chunks);

        // Blocks of rows, and each block's pairs ordered inner, to previous, to next, far.
        let rows_per_block = cells.block_rows();
        // The blocks are cut at multiples of `rows_per_block` counted from the system's row
        // of row 0 (0 but in a window of a larger system, whose blocks are that system's);
        // an empty block goes first where the first block's index is odd, so that every
        // block keeps the parity, and so the place in the contact stage's order of tasks,
        // it has in the system.
        let first_row = cells.window.map_or(0, |w| w.first_row);
        let first_block = first_row / rows_per_block;
        let pad = first_block % 2;
        let last_block = (first_row + n.max(1) - 1) / rows_per_block;
        let blocks: Vec<u32> = std::iter::repeat_n(0, pad)
            .chain(
                (first_block..=last_block)
                    .map(|b| (b * rows_per_block).saturating_sub(first_row).min(n) as u32),
            )
            .chain(std::iter::once(n as u32))
            .collect();
        let first = first_block - pad;
        let block_of = |r: u32| (first_row + r as usize) / rows_per_block - first;
        let mut new = ContactStore {
            i: Vec::with_capacity(total),
            j: Vec::with_capacity(total),
            ids: ids.iter().map(|i| i.0).collect(),
            ..Default::default()
        };
        // Per block (in parallel: a block's pairs keep their range of the list), a stable
        // counting sort of its pairs by group: count, then place. `pi` ascends, so each
        // block's pairs are one run of it.
        new.i.resize(total, 0);
        new.j.resize(total, 0);
        let nb = blocks.len() - 1;
        let ends: Vec<usize> = (1..=nb)
            .map(|b| pi.partition_point(|&r| (r as usize) < blocks[b] as usize))
            .collect();
        let out_i = split_at_ends(&mut new.i, ends.iter().copied());
        let out_j = split_at_ends(&mut new.j, ends.iter().copied());
        new.block_pairs = out_i
            .into_par_iter()
            .zip(out_j)
            .enumerate()
            .map(|(b, (oi, oj))| {
                let start = if b == 0 { 0 } else { ends[b - 1] };
                let (bi, bj) = (&pi[start..ends[b]], &pj[start..ends[b]]);
                let group = |s: u32| {
                    let bs = block_of(s);
                    if bs == b {
                        0
                    } else if bs + 1 == b {
                        1
                    } else if bs == b + 1 {
                        2
                    } else {
                        3
                    }
                };
                let mut count = [0u32; 4];
                for &s in bj {
                    count[group(s)] += 1;
                }
                let mut offsets = [start as u32; 5];
                for g in 0..4 {
                    offsets[g + 1] = offsets[g] + count[g];
                }
                let mut fill = offsets.map(|o| o as usize - start);
                for (&r, &s) in bi.iter().zip(bj) {
                    let g = group(s);
                    oi[fill[g]] = r;
                    oj[fill[g]] = s;
                    fill[g] += 1;
                }
                offsets
            })
            .collect();
        new.blocks = blocks;
        list.block_rows = rows_per_block;
        // What the carry-over does not read goes before the new history is allocated: the
        // rebuild's peak is the old history and lists beside the new ones.
        drop((pi, pj));
        let ContactStore {
            j: old_j,
            state: old_state,
            touching: old_touching_flags,
            twist: old_twist,
            owner_start: old_owner_start,
            owner_pairs: old_owner_pairs,
            i: old_i,
            effective_radius: old_radius,
            ids: old_ids,
            blocks: old_blocks,
            block_pairs: old_block_pairs,
            force: old_force,
        } = old;
        drop((
            old_i,
            old_radius,
            old_ids,
            old_blocks,
            old_block_pairs,
            old_force,
        ));
        let old_was_empty = old_j.is_empty();
        let mut fill = owner_start.clone();
        let mut owner_pairs = vec![0u32; total];
        for (k, &i) in new.i.iter().enumerate() {
            owner_pairs[fill[i as usize] as usize] = k as u32;
            fill[i as usize] += 1;
        }
        new.owner_start = owner_start;
        new.owner_pairs = owner_pairs;

        // History transfer by (id_i, id_j): each new row's old row, then per new pair a scan
        // of its row i's old pairs for the old row of j.
        let from_old: Vec<u32> = ids
            .par_iter()
            .map(|id| lookup(id.0).map_or(u32::MAX, |r| r as u32))
            .collect();
        // The old index of new pair k, if it was a candidate there and touched (a pair that
        // did not touch holds the default state, its history cleared when it opened).
        let old_touching = |k: usize| -> Option<usize> {
            let oi = from_old[new.i[k] as usize];
            let oj = from_old[new.j[k] as usize];
            if oi == u32::MAX || oj == u32::MAX {
                return None;
            }
            let oi = oi as usize;
            let range = old_owner_start[oi] as usize..old_owner_start[oi + 1] as usize;
            old_owner_pairs[range]
                .iter()
                .map(|&ok| ok as usize)
                .find(|&ok| old_j[ok] == oj)
                .filter(|&ok| old_touching_flags[ok])
        };
        let mut state = vec![ContactState::default(); total];
        let mut touching = vec![false; total];
        if !old_was_empty {
            state
                .par_chunks_mut(ROW_CHUNK * 8)
                .zip(touching.par_chunks_mut(ROW_CHUNK * 8))
                .enumerate()
                .for_each(|(c, (st, tc))| {
                    let base = c * ROW_CHUNK * 8;
                    for (o, (st, tc)) in st.iter_mut().zip(tc.iter_mut()).enumerate() {
                        if let Some(ok) = old_touching(base + o) {
                            (*st, *tc) = (old_state[ok], true);
                        }
                    }
                });
        }
        // The twist springs, in a run whose laws twist (a second pass: such runs are rare,
        // and the paper's rebuild keeps its one pass).
        let twist: Vec<f64> = if !twisting {
            Vec::new()
        } else if old_twist.is_empty() {
            vec![0.0; total]
        } else {
            (0..total)
                .into_par_iter()
                .map(|k| old_touching(k).map_or(0.0, |ok| old_twist[ok]))
                .collect()
        };
        drop((old_state, old_twist, old_j, old_touching_flags));
        drop((old_owner_start, old_owner_pairs));
        new.state = state;
        new.touching = touching;
        new.twist = twist;
        new.effective_radius = new
            .i
            .par_iter()
            .zip(&new.j)
            .map(|(&a, &b)| {
                crate::physics::contact::effective_radius(rad[a as usize].0, rad[b as usize].0)
            })
            .collect();
        *pairs = new;

        // Wall candidates, per row in wall-index order, with history by (id, wall). Serial: a
        // parallel version measured no faster (1.0 ms on 2 threads against 0.7 ms on one).
        let mut w = WallContactStore {
            row_start: Vec::with_capacity(n + 1),
            ..Default::default()
        };
        w.row_start.push(0);
        // A mesh wall lists one pair per triangle within reach, in ascending triangle order.
        let meshes: Vec<Option<std::sync::Arc<TriMesh>>> =
            walls.iter().map(|(_, wall)| wall.mesh()).collect();
        let mut near: Vec<u32> = Vec::new();
        let mut scratch: Vec<u32> = Vec::new();
        for r in 0..n {
            let x = pos[r].0;
            let cut = rad[r].0 + skin;
            let or = from_old[r];
            let old_range = if or != u32::MAX {
                old_walls.row_start[or as usize] as usize
                    ..old_walls.row_start[or as usize + 1] as usize
            } else {
                0..0
            };
            for ((index, wall), mesh) in walls.iter().zip(&meshes) {
                if !wall.active {
                    continue;
                }
                near.clear();
                match mesh {
                    Some(m) => {
                        let xb = wall.to_body(x);
                        let c = DVec3::splat(cut);
                        if xb.cmpge(m.lo - c).all() && xb.cmple(m.hi + c).all() {
                            m.for_each_within(xb, cut, &mut scratch, |t| near.push(t as u32));
                        }
                        // In a periodic box, a centre within reach of the period's end also
                        // lists the triangles at the other end, which it meets once it has
                        // crossed the box's face before the next rebuild.
                        // (Every combination of the axes it is near: a corner too.)
                        let (lo, len) = wall.wrap();
                        let shift = |k: usize| {
                            if len[k] == 0.0 {
                                0.0
                            } else if xb[k] - lo[k] < cut {
                                len[k]
                            } else if lo[k] + len[k] - xb[k] < cut {
                                -len[k]
                            } else {
                                0.0
                            }
                        };
                        let s = DVec3::new(shift(0), shift(1), shift(2));
                        for combo in 1..8usize {
                            let pick = |k: usize| if combo >> k & 1 == 1 { s[k] } else { 0.0 };
                            let d = DVec3::new(pick(0), pick(1), pick(2));
                            if (0..3).any(|k| combo >> k & 1 == 1 && s[k] == 0.0) {
                                continue;
                            }
                            m.for_each_within(xb + d, cut, &mut scratch, |t| near.push(t as u32));
                        }
                        // Images add their triangles after the centre's own: back in
                        // ascending order, once each.
                        if s != DVec3::ZERO {
                            near.sort_unstable();
                            near.dedup();
                        }
                    }
                    None if wall.distance(x) < cut => near.push(NO_FACET),
                    None => {}
                }
                for &facet in &near {
                    let mut history = (ContactState::default(), false, 0.0);
                    if let Some(ok) = old_range
                        .clone()
                        .find(|&k| old_walls.wall[k] == *index && old_walls.facet(k) == facet)
                    {
                        let twist = old_walls.twist.get(ok).copied().unwrap_or(0.0);
                        history = (old_walls.state[ok], old_walls.touching[ok], twist);
                    }
                    w.row.push(r as u32);
                    w.wall.push(*index);
                    w.facet.push(facet);
                    w.state.push(history.0);
                    w.touching.push(history.1);
                    if twisting {
                        w.twist.push(history.2);
                    }
                }
            }
            w.row_start.push(w.wall.len() as u32);
        }
        *wall_pairs = w;
    });
    list.reference.clear();
    list.reference.extend(pos.iter().map(|p| p.0));
    list.wall_reference = walls.iter().map(|(_, w)| *w).collect();
    list.rows = n;
    list.rebuilds += 1;
    list.force_rebuild = false;
    // The old lists were freed: below glibc's mmap threshold (which rises up to 32 MiB as
    // large blocks are freed) they would stay resident for reuse, about 0.3 KB a sphere at
    // 10⁶ spheres between rebuilds.
    crate::io::memory::return_freed_memory();
}
