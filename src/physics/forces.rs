//! Force stages: [`accumulate_contact_forces`] (contact detection and the contact law for every
//! listed particle–particle and particle–wall pair, then a per-particle sum in a fixed order)
//! and [`apply_gravity`].
//!
//! Reads positions, velocities, angular velocities, radii, materials, walls and the contact
//! lists; writes Force and Torque (overwritten each step: the contact stage is also the
//! clear-forces stage), contact history and per-contact forces, and [`StepDiagnostics`].

use bevy_ecs::prelude::*;
use glam::DVec3;
use rayon::prelude::*;

use crate::error::{ErrorKind, UnjamError};
use crate::physics::broadphase::{ROW_CHUNK, single_chunk};
use crate::physics::contact::{ContactGeometry, ContactStore, PAIR_CHUNK, WallContactStore, evaluate};
use crate::world::{
    AngularVelocity, Fault, Force, Gravity, Mass, MaterialId, Materials, Particle, Position,
    Radius, SimClock, StepDiagnostics, Threads, Torque, Velocity, Wall, WallIndex,
};

/// (overlap fraction, pair index) of the deepest contact; ties go to the lower index so the
/// reduction is deterministic.
type Deepest = (f64, usize);

fn deeper(a: Deepest, b: Deepest) -> Deepest {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a }
}

/// Splits `data` into consecutive pieces at `ends` (each the end index of one piece).
fn split_at_ends<'a, T>(mut data: &'a mut [T], ends: impl Iterator<Item = usize>) -> Vec<&'a mut [T]> {
    let mut out = Vec::new();
    let mut start = 0;
    for end in ends {
        let (head, tail) = std::mem::take(&mut data).split_at_mut(end - start);
        out.push(head);
        data = tail;
        start = end;
    }
    out
}

/// System: evaluates every contact and writes each particle's total contact force and torque.
///
/// Two passes, both parallel over fixed chunks: (1) per chunk of particle pairs, geometry +
/// [`evaluate`], the forces added into that chunk's own row-window buffer (see
/// [`ContactStore`]); (2) per chunk of particles, the sum of the window buffers covering each
/// particle in chunk order, plus its wall contacts (evaluated here, the particle owning its
/// wall-contact history). Nothing is shared between tasks, so the result is bit-identical for
/// any thread count.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn accumulate_contact_forces(
    mut pairs: ResMut<ContactStore>,
    mut wall_pairs: ResMut<WallContactStore>,
    mut particles: Query<
        (&Position, &Velocity, &AngularVelocity, &Radius, &MaterialId, &mut Force, &mut Torque),
        With<Particle>,
    >,
    walls: Query<(&Wall, &WallIndex)>,
    materials: Res<Materials>,
    clock: Res<SimClock>,
    threads: Res<Threads>,
    mut diagnostics: ResMut<StepDiagnostics>,
    mut wall_cache: Local<Vec<Wall>>,
    mut fault: ResMut<Fault>,
) {
    let chunk = match particles.contiguous_iter_mut() {
        Ok(it) => single_chunk(it, |c| c.0.len()),
        Err(e) => Err(UnjamError::new(ErrorKind::Layout, e.to_string())),
    };
    let (pos, vel, ang, rad, mat, mut force, mut torque) = match chunk {
        Ok(Some(c)) => c,
        Ok(None) => return,
        Err(e) => {
            fault.0 = Some(e);
            return;
        }
    };
    let force = force.bypass_change_detection();
    let torque = torque.bypass_change_detection();
    let n = pos.len();
    if pairs.row_start.len() != n + 1 || wall_pairs.row_start.len() != n + 1 {
        fault.0 = Some(UnjamError::new(
            ErrorKind::Layout,
            format!(
                "contact lists were built for {} particles but {n} exist: the broadphase must \
                 run before the contact stage",
                pairs.row_start.len().saturating_sub(1)
            ),
        ));
        return;
    }
    wall_cache.clear();
    for (w, i) in &walls {
        let i = i.0 as usize;
        if wall_cache.len() <= i {
            wall_cache.resize(i + 1, *w);
        }
        wall_cache[i] = *w;
    }
    let walls: &[Wall] = &wall_cache;
    let table = materials.table();
    let n_mat = materials.len();
    let dt = clock.history_dt;

    let store = &mut *pairs;
    let (ci, cj, windows, reff) = (&store.i, &store.j, &store.windows, &store.effective_radius);
    let wstore = &mut *wall_pairs;
    let (deep_pair, deep_wall) = threads.0.install(|| {
        // Pass 1: particle pairs, one task per chunk, forces into the chunk's window buffer.
        let deep_pair = (
            store.tangential.par_chunks_mut(PAIR_CHUNK),
            store.rolling.par_chunks_mut(PAIR_CHUNK),
            store.normal_force.par_chunks_mut(PAIR_CHUNK),
            store.tangential_force_sq.par_chunks_mut(PAIR_CHUNK),
            store.touching.par_chunks_mut(PAIR_CHUNK),
            store.scratch.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (t, rl, fnorm, ftan, touch, buf))| {
                let base = c * PAIR_CHUNK;
                let lo = windows[c].0 as usize;
                buf.clear();
                buf.resize(windows[c].1 as usize + 1 - lo, (DVec3::ZERO, DVec3::ZERO));
                let mut deepest: Deepest = (0.0, usize::MAX);
                for o in 0..t.len() {
                    let k = base + o;
                    let (a, b) = (ci[k] as usize, cj[k] as usize);
                    let (ra, rb) = (rad[a].0, rad[b].0);
                    let geometry = ContactGeometry::spheres(
                        pos[a].0, pos[b].0, ra, rb, reff[k], vel[a].0, vel[b].0, ang[a].0, ang[b].0,
                    );
                    let Some(g) = geometry else {
                        if touch[o] {
                            t[o] = DVec3::ZERO;
                            rl[o] = DVec3::ZERO;
                            fnorm[o] = 0.0;
                            ftan[o] = 0.0;
                            touch[o] = false;
                        }
                        continue;
                    };
                    let p = &table[mat[a].0 as usize * n_mat + mat[b].0 as usize];
                    let out = evaluate(&g, p, &mut t[o], &mut rl[o], dt);
                    let (sa, sb) = (&mut buf[a - lo], (b - lo));
                    sa.0 += out.force;
                    sa.1 += out.torque_i;
                    let sb = &mut buf[sb];
                    sb.0 -= out.force;
                    sb.1 += out.torque_j;
                    fnorm[o] = out.normal_force;
                    ftan[o] = out.tangential_force_sq;
                    touch[o] = true;
                    deepest = deeper(deepest, (g.overlap / ra.min(rb), k));
                }
                deepest
            })
            .reduce(|| (0.0, usize::MAX), deeper);

        // Pass 2: per particle, the window buffers that cover it (in chunk order), then its
        // wall contacts.
        let (sources, source_start, scratch) = (&store.sources, &store.source_start, &store.scratch);
        let ws = &wstore.row_start;
        let wall_ends = || (1..=n.div_ceil(ROW_CHUNK)).map(|c| ws[(c * ROW_CHUNK).min(n)] as usize);
        let wt = split_at_ends(&mut wstore.tangential, wall_ends());
        let wr = split_at_ends(&mut wstore.rolling, wall_ends());
        let wn = split_at_ends(&mut wstore.normal_force, wall_ends());
        let wf = split_at_ends(&mut wstore.tangential_force_sq, wall_ends());
        let wtouch = split_at_ends(&mut wstore.touching, wall_ends());
        let wwall = &wstore.wall;
        let deep_wall = (force.par_chunks_mut(ROW_CHUNK), torque.par_chunks_mut(ROW_CHUNK), wt, wr, wn, wf, wtouch)
            .into_par_iter()
            .enumerate()
            .map(|(rc, (fc, tc, wt, wr, wn, wf, wtouch))| {
                let chunk_sources = &sources[source_start[rc] as usize..source_start[rc + 1] as usize];
                let wbase = ws[rc * ROW_CHUNK] as usize;
                let mut deepest: Deepest = (0.0, usize::MAX);
                for o in 0..fc.len() {
                    let r = rc * ROW_CHUNK + o;
                    let mut f = DVec3::ZERO;
                    let mut t = DVec3::ZERO;
                    for &c in chunk_sources {
                        let (lo, hi) = windows[c as usize];
                        if (lo as usize..=hi as usize).contains(&r) {
                            let (bf, bt) = scratch[c as usize][r - lo as usize];
                            f += bf;
                            t += bt;
                        }
                    }
                    for k in ws[r] as usize..ws[r + 1] as usize {
                        let q = k - wbase;
                        let wall = &walls[wwall[k] as usize];
                        let geometry = ContactGeometry::sphere_wall(wall, pos[r].0, rad[r].0, vel[r].0, ang[r].0);
                        let Some(g) = geometry else {
                            if wtouch[q] {
                                wt[q] = DVec3::ZERO;
                                wr[q] = DVec3::ZERO;
                                wn[q] = 0.0;
                                wf[q] = 0.0;
                                wtouch[q] = false;
                            }
                            continue;
                        };
                        let p = &table[mat[r].0 as usize * n_mat + wall.material as usize];
                        let out = evaluate(&g, p, &mut wt[q], &mut wr[q], dt);
                        f += out.force;
                        t += out.torque_i;
                        wn[q] = out.normal_force;
                        wf[q] = out.tangential_force_sq;
                        wtouch[q] = true;
                        deepest = deeper(deepest, (g.overlap / rad[r].0, r));
                    }
                    fc[o] = Force(f);
                    tc[o] = Torque(t);
                }
                deepest
            })
            .reduce(|| (0.0, usize::MAX), deeper);
        (deep_pair, deep_wall)
    });
    *diagnostics = StepDiagnostics::default();
    if deep_pair.1 != usize::MAX {
        diagnostics.max_overlap_fraction = deep_pair.0;
        diagnostics.max_overlap_pair = store.key(deep_pair.1);
    }
    if deep_wall.1 != usize::MAX && deep_wall.0 > diagnostics.max_overlap_fraction {
        diagnostics.max_overlap_fraction = deep_wall.0;
        diagnostics.max_overlap_pair = (store.ids[deep_wall.1], u32::MAX);
    }
}

/// System: adds the weight m g to every particle's force (SPEC §1: g = 9.81 m/s² along −z).
pub fn apply_gravity(
    mut particles: Query<(&Mass, &mut Force), With<Particle>>,
    gravity: Res<Gravity>,
    threads: Res<Threads>,
) {
    let g = gravity.0;
    let Ok(iter) = particles.contiguous_iter_mut() else { return };
    for (mass, mut force) in iter {
        let force = force.bypass_change_detection();
        threads.0.install(|| {
            force
                .par_chunks_mut(ROW_CHUNK * 4)
                .zip(mass.par_chunks(ROW_CHUNK * 4))
                .for_each(|(f, m)| {
                    for (f, m) in f.iter_mut().zip(m) {
                        f.0 += m.0 * g;
                    }
                });
        });
    }
}
