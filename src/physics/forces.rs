//! Force stages: [`accumulate_contact_forces`] (contact detection and the contact law for every
//! listed particle–particle and particle–wall pair, then a per-particle sum in a fixed order)
//! and [`apply_gravity`]. The pair loops are the kernels of
//! [`contact::kernel`](crate::physics::contact::kernel); the work split is
//! [`tasks`](crate::physics::tasks).
//!
//! Reads positions, velocities, angular velocities, radii, materials, walls and the contact
//! lists; writes Force and Torque (overwritten each step: the contact stage is also the
//! clear-forces stage), contact history and per-contact forces, and [`StepDiagnostics`].

use std::sync::{Arc, Mutex};

use bevy_ecs::prelude::*;
use glam::DVec3;
use rayon::prelude::*;

use crate::error::{ErrorKind, UnjamError};
use crate::physics::broadphase::{ROW_CHUNK, single_chunk};
use crate::physics::contact::batch::LaneLaw;
use crate::physics::contact::kernel::{Deepest, PairInputs, StateSlice, deeper};
use crate::physics::contact::store::NO_FACET;
use crate::physics::contact::{
    ContactGeometry, ContactKernel, ContactState, ForceRecording, WallLoad, evaluate, mesh_wall,
};
use crate::physics::params::{Boundaries, ContactLists, StepContext};
use crate::physics::share::{block_costs, share_contact_stage, share_pairs};
use crate::physics::split_at_ends;
use crate::physics::tasks::{Across, BlockTasks, Rows, TaskWork, Waiting, task_fn};
use crate::ranks::{Ranks, cut_blocks, imbalance, rank_rows};
use crate::world::{
    AngularVelocity, ContactParams, Fixed, Force, Gravity, Mass, MaterialId, Materials, Particle,
    PeriodicBox, Position, Radius, SimClock, StepDiagnostics, Threads, Torque, TriMesh, Velocity,
    Wall,
};

/// The particle–wall candidates of a block: the walls by index, and per particle row the
/// range of its wall pairs (`row_start`) and each pair's wall.
struct WallLists<'a> {
    walls: &'a [Wall],
    /// Each wall's mesh, by index (None for the other shapes).
    meshes: &'a [Option<Arc<TriMesh>>],
    row_start: &'a [u32],
    wall: &'a [u16],
    facet: &'a [u32],
}

/// Evaluates the wall contacts of particle rows `rows` — the same contact law, with the wall
/// as an infinite-mass, infinite-radius partner — and adds their forces and torques into
/// `out` (whose first row is `rows.start`); `states` holds those rows' wall pairs. Returns
/// the deepest wall overlap (fraction of the radius, particle row).
fn accumulate_wall_contacts(
    inputs: &PairInputs,
    lists: &WallLists,
    rows: std::ops::Range<usize>,
    mut states: StateSlice,
    loads: &mut [WallLoad],
    out: &mut Rows,
) -> Deepest {
    let PairInputs {
        pos,
        vel,
        ang,
        rad,
        mass,
        mat,
        table,
        n_mat,
        dt,
        ..
    } = *inputs;
    let ws = lists.row_start;
    let (base, wbase) = (rows.start, ws[rows.start] as usize);
    let mut deepest: Deepest = (0.0, usize::MAX);
    let mut hits = Vec::new();
    for r in rows {
        let o = r - base;
        let end = ws[r + 1] as usize;
        let mut k = ws[r] as usize;
        while k < end {
            let wi = lists.wall[k] as usize;
            if let (Some(mesh), true) = (&lists.meshes[wi], lists.facet[k] != NO_FACET) {
                // The run of this sphere's pairs on this mesh.
                let mut e = k + 1;
                while e < end && lists.wall[e] as usize == wi {
                    e += 1;
                }
                let d = accumulate_mesh_run(
                    inputs,
                    lists,
                    mesh,
                    (r, o),
                    (k, e, wbase),
                    &mut states,
                    loads,
                    out,
                    &mut hits,
                );
                deepest = deeper(deepest, d);
                k = e;
                continue;
            }
            let kk = k;
            k += 1;
            let st = &mut states.state[kk - wbase];
            let touching = &mut states.touching[kk - wbase];
            let mut scratch = 0.0;
            let twist = StateSlice::twist_of(states.twist, kk - wbase, &mut scratch);
            let wall = &lists.walls[lists.wall[kk] as usize];
            let p = &table[mat[r].0 as usize * n_mat + wall.material as usize];
            let reach = if inputs.reach {
                crate::physics::contact::reach(p, rad[r].0, *touching)
            } else {
                0.0
            };
            let geometry = ContactGeometry::sphere_wall_within(
                wall, pos[r].0, rad[r].0, vel[r].0, ang[r].0, reach,
            );
            let Some(g) = geometry else {
                if *touching {
                    *st = ContactState::default();
                    *twist = 0.0;
                    *touching = false;
                }
                loads[kk - wbase] = WallLoad::default();
                continue;
            };
            let wall_contact = WallContact {
                p,
                mass: mass[r].0,
                dt,
            };
            wall_contact.act(g, st, twist, out, o, &mut loads[kk - wbase]);
            *touching = true;
            deepest = deeper(deepest, (g.overlap / rad[r].0, r));
        }
    }
    deepest
}

/// The law of one sphere's wall contacts: the pair's constants, the sphere's mass and the
/// history step.
struct WallContact<'a> {
    p: &'a ContactParams,
    mass: f64,
    dt: f64,
}

impl WallContact<'_> {
    /// Evaluates the touching contact `g` (the wall infinitely heavy: m* = m), adds its force
    /// and torque to block row `o` of `out`, and records its load and this step's forces.
    #[inline(always)]
    fn act(
        &self,
        g: ContactGeometry,
        st: &mut ContactState,
        twist: &mut f64,
        out: &mut Rows,
        o: usize,
        load: &mut WallLoad,
    ) {
        let g = if !self.p.model.needs_mass() {
            g
        } else {
            g.with_mass(self.mass)
        };
        let f = evaluate(
            &g,
            self.p,
            &mut st.tangential,
            &mut st.rolling,
            twist,
            self.dt,
        );
        out.force[o].0 += f.force;
        out.torque[o].0 += f.torque_i;
        *load = WallLoad {
            force: f.force,
            torque: f.torque_i,
        };
        st.normal_force = f.normal_force;
        st.tangential_force_sq = f.tangential_force_sq;
    }
}

/// The pairs `k0..k1` of row `r` (block row `o`) on one mesh wall: the triangles that act
/// ([`mesh_wall::select`]), the history handed from triangle to triangle
/// ([`mesh_wall::history_moves`]), then each acting triangle through the contact law as a
/// wall contact. Returns the deepest overlap.
#[allow(clippy::too_many_arguments)]
fn accumulate_mesh_run(
    inputs: &PairInputs,
    lists: &WallLists,
    mesh: &TriMesh,
    (r, o): (usize, usize),
    (k0, k1, wbase): (usize, usize, usize),
    states: &mut StateSlice,
    loads: &mut [WallLoad],
    out: &mut Rows,
    hits: &mut Vec<mesh_wall::MeshHit>,
) -> Deepest {
    let PairInputs {
        pos,
        vel,
        ang,
        rad,
        mass,
        mat,
        table,
        n_mat,
        dt,
        ..
    } = *inputs;
    let wall = &lists.walls[lists.wall[k0] as usize];
    let p = &table[mat[r].0 as usize * n_mat + wall.material as usize];
    let (x, radius) = (pos[r].0, rad[r].0);
    let (l0, l1) = (k0 - wbase, k1 - wbase);
    let reach = |k: usize| {
        if inputs.reach {
            crate::physics::contact::reach(p, radius, states.touching[l0 + k])
        } else {
            0.0
        }
    };
    let facets = &lists.facet[k0..k1];
    mesh_wall::select(wall, mesh, x, radius, facets, reach, hits);
    let period = wall.wrap().1;
    for (from, to) in mesh_wall::history_moves(mesh, facets, &states.touching[l0..l1], hits, period)
    {
        let (from, to) = (l0 + from, l0 + to);
        states.state[to] = states.state[from];
        states.state[from] = ContactState::default();
        states.touching[to] = true;
        states.touching[from] = false;
        if !states.twist.is_empty() {
            states.twist[to] = states.twist[from];
            states.twist[from] = 0.0;
        }
    }
    let mut deepest: Deepest = (0.0, usize::MAX);
    for (h, l) in hits.iter().zip(l0..l1) {
        if !h.acts {
            if states.touching[l] {
                states.state[l] = ContactState::default();
                if !states.twist.is_empty() {
                    states.twist[l] = 0.0;
                }
                states.touching[l] = false;
            }
            loads[l] = WallLoad::default();
            continue;
        }
        let mut scratch = 0.0;
        let twist = StateSlice::twist_of(states.twist, l, &mut scratch);
        let st = &mut states.state[l];
        let Some(g) = ContactGeometry::sphere_surface(
            wall,
            h.gap,
            h.outward,
            x,
            radius,
            vel[r].0,
            ang[r].0,
            f64::INFINITY,
        ) else {
            continue;
        };
        let wall_contact = WallContact {
            p,
            mass: mass[r].0,
            dt,
        };
        wall_contact.act(g, st, twist, out, o, &mut loads[l]);
        states.touching[l] = true;
        deepest = deeper(deepest, (g.overlap / radius, r));
    }
    deepest
}

/// System: evaluates every contact and writes each particle's total contact force and torque.
///
/// Forces go straight into the particles, over the blocks of [`ContactStore`](crate::physics::contact::ContactStore), one task per
/// block: task b owns the rows of blocks b and b + 1 and evaluates b's wall contacts (the
/// particle owns their history), b's inner pairs and the pairs between b and b + 1. Even tasks
/// start at once; odd task b starts as soon as even tasks b − 1 and b + 1 have handed back its
/// two blocks (no barrier between the even and the odd tasks, so a thread that finishes early
/// picks up odd tasks while the other still runs even ones). Then the few pairs between
/// blocks farther apart, serially. Every row thus sums its even task's pairs, then its odd
/// task's, then the far ones, each in list order, so the result is bit-identical for any
/// thread count and any interleaving.
#[allow(clippy::type_complexity)]
pub fn accumulate_contact_forces(
    contacts: ContactLists,
    mut particles: Query<
        (
            &Position,
            &Velocity,
            &AngularVelocity,
            &Radius,
            &Mass,
            &MaterialId,
            &mut Force,
            &mut Torque,
            &Fixed,
        ),
        With<Particle>,
    >,
    bounds: Boundaries,
    (materials, kernel, recording): (
        Res<Materials>,
        Res<ContactKernel>,
        Option<Res<ForceRecording>>,
    ),
    (clock, mut diagnostics, mut ranks): (
        Res<SimClock>,
        ResMut<StepDiagnostics>,
        Option<ResMut<Ranks>>,
    ),
    (mut wall_cache, mut mesh_cache): (Local<Vec<Wall>>, Local<Vec<Option<Arc<TriMesh>>>>),
    step: StepContext,
) {
    let ContactLists {
        mut pairs,
        walls: mut wall_pairs,
    } = contacts;
    let Boundaries { walls, periodic } = bounds;
    let StepContext { threads, mut fault } = step;
    let periodic = periodic.map(|p| *p).filter(PeriodicBox::is_periodic);
    let chunk = match particles.contiguous_iter_mut() {
        Ok(it) => single_chunk(it, |c| c.0.len()),
        Err(e) => Err(UnjamError::new(ErrorKind::Layout, e.to_string())),
    };
    let (pos, vel, ang, rad, mass, mat, mut force, mut torque, fixed) = match chunk {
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
    if !pairs.is_built_for(n) || wall_pairs.row_start.len() != n + 1 {
        fault.0 = Some(UnjamError::new(
            ErrorKind::Layout,
            format!(
                "contact lists were built for {} particles but {n} exist: the broadphase must \
                 run before the contact stage",
                pairs.ids.len()
            ),
        ));
        return;
    }
    crate::world::walls_by_index(&mut wall_cache, walls);
    let walls: &[Wall] = &wall_cache;
    let table = materials.table();
    let n_mat = materials.len();
    let dt = clock.history_dt;

    let store = &mut *pairs;
    // The pair forces are kept at a step an observable asks for (the clock counts this step
    // once it ends), and dropped at the next.
    // A shearing box measures its stress from them at every step.
    let shears = periodic.is_some_and(|p| p.shear.is_some());
    if shears || recording.is_some_and(|r| r.0.fires(clock.step + 1)) {
        store.force.clear();
        store.force.resize(store.i.len(), DVec3::ZERO);
    } else if !store.force.is_empty() {
        store.force = Vec::new();
    }
    // A decomposed run: this rank's run of blocks (`ranks`), and every rank's cut.
    let split = ranks.as_deref_mut().filter(|r| r.size() > 1).map(|r| {
        let costs = block_costs(store, &wall_pairs);
        let cuts = cut_blocks(&costs, r.size());
        r.balance.record(imbalance(&costs, &cuts));
        let mine = cuts[r.rank()]..cuts[r.rank() + 1];
        (cuts, mine)
    });
    // Whether task b runs (its pairs between b and b + 1) and whether its wall contacts
    // and inner pairs do: on a rank, only what reaches its own blocks' rows.
    let runs = |b: usize| match &split {
        None => (true, true),
        Some((_, m)) => (
            !m.is_empty() && b + 1 >= m.start && b < m.end,
            m.contains(&b),
        ),
    };
    let blocks = &store.blocks;
    let bp = &store.block_pairs;
    let nb = bp.len();
    let inputs = PairInputs {
        i: &store.i,
        j: &store.j,
        r_eff: &store.effective_radius,
        pos,
        vel,
        ang,
        rad,
        mass,
        fixed,
        mat,
        table,
        lane_law: LaneLaw::of_table(table),
        n_mat,
        dt,
        kernel: *kernel,
        periodic,
        reach: table.iter().any(|p| p.model.reaches()),
    };
    let wstore = &mut *wall_pairs;
    let n_wall_pairs = wstore.wall.len();
    wstore.load.resize(n_wall_pairs, WallLoad::default());
    // Each wall's mesh (None for the other shapes), into memory kept from step to step.
    mesh_cache.clear();
    mesh_cache.extend(walls.iter().map(Wall::mesh));
    let meshes: &[Option<Arc<TriMesh>>] = &mesh_cache;
    if wstore.facet.len() != n_wall_pairs {
        wstore.facet.resize(n_wall_pairs, NO_FACET);
    }
    let wall_lists = WallLists {
        walls,
        meshes,
        row_start: &wstore.row_start,
        wall: &wstore.wall,
        facet: &wstore.facet,
    };
    let ws = wall_lists.row_start;
    let (deep_pair, deep_wall) = threads.0.install(|| {
        // The pair states of every block, cut into [inner, to previous, to next, far].
        let cuts = bp.iter().flat_map(|o| o[1..].iter().map(|&x| x as usize));
        let mut pieces: Vec<Option<StateSlice>> = StateSlice::split(
            &mut store.state,
            &mut store.touching,
            (&mut store.twist, &mut store.force),
            cuts,
        )
        .into_iter()
        .map(Some)
        .collect();
        let mut take = |b: usize, g: usize| pieces[4 * b + g].take().unwrap_or_default();
        let wall_ends = blocks[1..].iter().map(|&e| ws[e as usize] as usize);
        let mut wall_pieces = StateSlice::split(
            &mut wstore.state,
            &mut wstore.touching,
            (&mut wstore.twist, &mut []),
            wall_ends.clone(),
        )
        .into_iter();
        let mut load_pieces = split_at_ends(&mut wstore.load[..], wall_ends).into_iter();
        let lo = |b: usize| blocks[b.min(nb)] as usize;
        // Task b's pairs: b's wall contacts, b's inner pairs, the pairs from b into b + 1 and
        // those from b + 1 back into b.
        let mut work: Vec<Option<TaskWork>> = (0..nb)
            .map(|b| {
                let wall = wall_pieces.next().unwrap_or_default();
                let wall_load = load_pieces.next().unwrap_or_default();
                let inner = take(b, 0);
                let (next, prev) = if b + 1 < nb {
                    (take(b, 2), take(b + 1, 1))
                } else {
                    Default::default()
                };
                Some(TaskWork {
                    wall,
                    wall_load,
                    inner,
                    next,
                    prev,
                })
            })
            .collect();
        let far: Vec<StateSlice> = (0..nb).map(|b| take(b, 3)).collect();

        // Task b owns the rows of blocks b and b + 1. An even task clears them first (the
        // even tasks cover every row once). Odd task b runs once even tasks b − 1 and b + 1
        // have handed back blocks b and b + 1, so every row sums its contacts in the same
        // order (its even task's pairs, then its odd task's) whatever the threads do.
        let run_task = task_fn(|b, mut low, mut high, w| {
            let TaskWork {
                wall: wstate,
                wall_load,
                inner,
                next,
                prev,
            } = w;
            if b % 2 == 0 {
                // This stage also clears the previous step's forces.
                for rows in std::iter::once(&mut low).chain(high.as_mut()) {
                    rows.force.iter_mut().for_each(|x| x.0 = DVec3::ZERO);
                    rows.torque.iter_mut().for_each(|x| x.0 = DVec3::ZERO);
                }
            }
            let (cross, own) = runs(b);
            let none = (0.0, usize::MAX);
            let (deep_wall, mut d) = if own {
                let deep_wall = accumulate_wall_contacts(
                    &inputs,
                    &wall_lists,
                    low.base..lo(b + 1),
                    wstate,
                    wall_load,
                    &mut low,
                );
                (deep_wall, inputs.run(bp[b][0] as usize, inner, &mut low))
            } else {
                (none, none)
            };
            if let (true, Some(high)) = (cross, high.as_mut()) {
                let (to_next, from_next) = (bp[b][2] as usize, bp[b + 1][1] as usize);
                d = deeper(d, inputs.run(to_next, next, &mut Across(&mut low, high)));
                d = deeper(d, inputs.run(from_next, prev, &mut Across(high, &mut low)));
            }
            ((d, deep_wall), low, high)
        });

        // The rows of each block, handed from task to task.
        let ends = (1..=nb).map(lo);
        let mut rows: Vec<Option<Rows>> = split_at_ends(&mut force[..], ends.clone())
            .into_iter()
            .zip(split_at_ends(&mut torque[..], ends))
            .enumerate()
            .map(|(b, (force, torque))| {
                Some(Rows {
                    force,
                    torque,
                    base: lo(b),
                })
            })
            .collect();
        let schedule = BlockTasks {
            run: &run_task,
            waiting: (0..nb)
                .map(|b| {
                    Mutex::new(Waiting {
                        low: None,
                        high: None,
                        work: if b % 2 == 1 { work[b].take() } else { None },
                    })
                })
                .collect(),
            deepest: Mutex::new(((0.0, usize::MAX), (0.0, usize::MAX))),
            nb,
        };
        rayon::scope(|s| {
            for c in (0..nb).step_by(2) {
                let low = rows[c].take().expect("block rows");
                let high = rows.get_mut(c + 1).and_then(Option::take);
                let w = work[c].take().expect("even task's pairs");
                let schedule = &schedule;
                s.spawn(move |s| schedule.even(s, c, low, high, w));
            }
        });
        let (mut deep_pair, deep_wall) = schedule.deepest.into_inner().expect("no task panicked");

        // Pairs between blocks that are not neighbours (rare), serially.
        let mut all = Rows {
            force: &mut *force,
            torque: &mut *torque,
            base: 0,
        };
        for (b, states) in far.into_iter().enumerate() {
            deep_pair = deeper(deep_pair, inputs.run(bp[b][3] as usize, states, &mut all));
        }
        (deep_pair, deep_wall)
    });
    // Every rank's rows and wall contacts, to every rank.
    let (deep_pair, deep_wall) = match (&split, ranks.as_deref_mut()) {
        (Some((cuts, _)), Some(r)) => {
            r.pairs_stale = true;
            let rows = rank_rows(&store.blocks, cuts);
            let deepest = (deep_pair, deep_wall);
            let d = share_contact_stage(r, &rows, (force, torque), wstore, deepest);
            if shears {
                share_pairs(r, store, wstore);
            }
            d
        }
        _ => (deep_pair, deep_wall),
    };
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

/// System: adds the weight m g to every particle's force (protocol §1: g = 9.81 m/s² along −z).
pub fn apply_gravity(
    mut particles: Query<(&Mass, &mut Force), With<Particle>>,
    gravity: Res<Gravity>,
    threads: Res<Threads>,
) {
    let g = gravity.0;
    let Ok(iter) = particles.contiguous_iter_mut() else {
        return;
    };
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
