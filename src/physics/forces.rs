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
use crate::physics::contact::{ContactGeometry, ContactStore, WallContactStore, evaluate};
use crate::world::{
    AngularVelocity, Fault, Force, Gravity, Mass, MaterialId, Materials, Particle, Position,
    Radius, SimClock, StepDiagnostics, Threads, Torque, Velocity, Wall, WallIndex,
};

/// Pairs per parallel work item (fixed: results do not depend on the thread count).
pub const PAIR_CHUNK: usize = 4096;

/// (overlap fraction, pair index) of the deepest contact; ties go to the lower index so the
/// reduction is deterministic.
type Deepest = (f64, usize);

fn deeper(a: Deepest, b: Deepest) -> Deepest {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a }
}

/// System: evaluates every contact and writes each particle's total contact force and torque.
///
/// Two passes, both parallel over fixed chunks: (1) per pair, geometry + [`evaluate`] into the
/// per-pair force slots of [`ContactStore`] / [`WallContactStore`] (each pair written by one
/// task: no races, no atomics); (2) per particle, the sum of its pairs' forces in pair order
/// (pairs as i, then as j, then walls). The result is bit-identical for any thread count.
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
    let (ci, cj) = (&store.i, &store.j);
    let wstore = &mut *wall_pairs;
    let (wrow, wwall) = (&wstore.row, &wstore.wall);
    let (deep_pair, deep_wall) = threads.0.install(|| {
        let deep_pair = (
            store.tangential.par_chunks_mut(PAIR_CHUNK),
            store.rolling.par_chunks_mut(PAIR_CHUNK),
            store.force.par_chunks_mut(PAIR_CHUNK),
            store.torque_i.par_chunks_mut(PAIR_CHUNK),
            store.torque_j.par_chunks_mut(PAIR_CHUNK),
            store.normal_force.par_chunks_mut(PAIR_CHUNK),
            store.touching.par_chunks_mut(PAIR_CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (t, rl, f, ti, tj, fnorm, touch))| {
                let base = c * PAIR_CHUNK;
                let mut deepest: Deepest = (0.0, usize::MAX);
                for o in 0..t.len() {
                    let k = base + o;
                    let (a, b) = (ci[k] as usize, cj[k] as usize);
                    let (ra, rb) = (rad[a].0, rad[b].0);
                    let geometry = ContactGeometry::spheres(
                        pos[a].0, pos[b].0, ra, rb, vel[a].0, vel[b].0, ang[a].0, ang[b].0,
                    );
                    let Some(g) = geometry else {
                        t[o] = DVec3::ZERO;
                        rl[o] = DVec3::ZERO;
                        f[o] = DVec3::ZERO;
                        ti[o] = DVec3::ZERO;
                        tj[o] = DVec3::ZERO;
                        fnorm[o] = 0.0;
                        touch[o] = false;
                        continue;
                    };
                    let p = &table[mat[a].0 as usize * n_mat + mat[b].0 as usize];
                    let out = evaluate(&g, p, &mut t[o], &mut rl[o], dt);
                    f[o] = out.force;
                    ti[o] = out.torque_i;
                    tj[o] = out.torque_j;
                    fnorm[o] = out.normal_force;
                    touch[o] = true;
                    deepest = deeper(deepest, (g.overlap / ra.min(rb), k));
                }
                deepest
            })
            .reduce(|| (0.0, usize::MAX), deeper);
        let deep_wall = (
            wstore.tangential.par_chunks_mut(PAIR_CHUNK),
            wstore.rolling.par_chunks_mut(PAIR_CHUNK),
            wstore.force.par_chunks_mut(PAIR_CHUNK),
            wstore.torque.par_chunks_mut(PAIR_CHUNK),
            wstore.normal_force.par_chunks_mut(PAIR_CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (t, rl, f, tq, fnorm))| {
                let base = c * PAIR_CHUNK;
                let mut deepest: Deepest = (0.0, usize::MAX);
                for o in 0..t.len() {
                    let k = base + o;
                    let a = wrow[k] as usize;
                    let wall = &walls[wwall[k] as usize];
                    let geometry =
                        ContactGeometry::sphere_wall(wall, pos[a].0, rad[a].0, vel[a].0, ang[a].0);
                    let Some(g) = geometry else {
                        t[o] = DVec3::ZERO;
                        rl[o] = DVec3::ZERO;
                        f[o] = DVec3::ZERO;
                        tq[o] = DVec3::ZERO;
                        fnorm[o] = 0.0;
                        continue;
                    };
                    let p = &table[mat[a].0 as usize * n_mat + wall.material as usize];
                    let out = evaluate(&g, p, &mut t[o], &mut rl[o], dt);
                    f[o] = out.force;
                    tq[o] = out.torque_i;
                    fnorm[o] = out.normal_force;
                    deepest = deeper(deepest, (g.overlap / rad[a].0, k));
                }
                deepest
            })
            .reduce(|| (0.0, usize::MAX), deeper);

        // Per-particle sums in a fixed order.
        let (rs, ps, pp) = (&store.row_start, &store.partner_start, &store.partner_pairs);
        let (pf, pti, ptj) = (&store.force, &store.torque_i, &store.torque_j);
        let (ws, wf, wt) = (&wstore.row_start, &wstore.force, &wstore.torque);
        force
            .par_chunks_mut(ROW_CHUNK)
            .zip(torque.par_chunks_mut(ROW_CHUNK))
            .enumerate()
            .for_each(|(c, (fc, tc))| {
                for o in 0..fc.len() {
                    let r = c * ROW_CHUNK + o;
                    let mut f = DVec3::ZERO;
                    let mut t = DVec3::ZERO;
                    for k in rs[r] as usize..rs[r + 1] as usize {
                        f += pf[k];
                        t += pti[k];
                    }
                    for &k in &pp[ps[r] as usize..ps[r + 1] as usize] {
                        f -= pf[k as usize];
                        t += ptj[k as usize];
                    }
                    for k in ws[r] as usize..ws[r + 1] as usize {
                        f += wf[k];
                        t += wt[k];
                    }
                    fc[o] = Force(f);
                    tc[o] = Torque(t);
                }
            });
        (deep_pair, deep_wall)
    });
    *diagnostics = StepDiagnostics::default();
    if deep_pair.1 != usize::MAX {
        diagnostics.max_overlap_fraction = deep_pair.0;
        diagnostics.max_overlap_pair = store.key(deep_pair.1);
    }
    if deep_wall.1 != usize::MAX && deep_wall.0 > diagnostics.max_overlap_fraction {
        diagnostics.max_overlap_fraction = deep_wall.0;
        diagnostics.max_overlap_pair = (store.ids[wrow[deep_wall.1] as usize], u32::MAX);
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
