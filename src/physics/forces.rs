//! Force stages: [`accumulate_contact_forces`] (contact detection and the contact law for every
//! listed particle–particle and particle–wall pair, then a per-particle sum in a fixed order)
//! and [`apply_gravity`].
//!
//! Reads positions, velocities, angular velocities, radii, materials, walls and the contact
//! lists; writes Force and Torque (overwritten each step: the contact stage is also the
//! clear-forces stage), contact history and per-contact forces, and [`StepDiagnostics`].

use std::sync::Mutex;

use bevy_ecs::prelude::*;
use glam::DVec3;
use rayon::prelude::*;

use crate::error::{ErrorKind, UnjamError};
use crate::physics::broadphase::{ROW_CHUNK, single_chunk, split_at_ends};
use crate::physics::contact::batch::{LANES, PairBatch, evaluate_lanes};
use crate::physics::contact::{
    ContactGeometry, ContactKernel, ContactState, ContactStore, Isa, WallContactStore, evaluate,
};
use crate::world::{
    AngularVelocity, ContactParams, Fault, Force, Gravity, Mass, MaterialId, Materials, Particle,
    Position, Radius, SimClock, StepDiagnostics, Threads, Torque, Velocity, Wall, WallIndex,
};

/// (overlap fraction, pair index) of the deepest contact; ties go to the lower index so the
/// reduction is deterministic.
type Deepest = (f64, usize);

fn deeper(a: Deepest, b: Deepest) -> Deepest {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}

/// A run of contacts: their states and their touching flags (kept apart, see
/// [`ContactStore::touching`]).
#[derive(Default)]
struct StateSlice<'a> {
    state: &'a mut [ContactState],
    touching: &'a mut [bool],
}

impl<'a> StateSlice<'a> {
    /// Both arrays cut at the same `ends`.
    fn split(
        state: &'a mut [ContactState],
        touching: &'a mut [bool],
        ends: impl Iterator<Item = usize> + Clone,
    ) -> Vec<Self> {
        split_at_ends(state, ends.clone())
            .into_iter()
            .zip(split_at_ends(touching, ends))
            .map(|(state, touching)| Self { state, touching })
            .collect()
    }
}

/// Read-only inputs of the pair loop.
struct PairInputs<'a> {
    i: &'a [u32],
    j: &'a [u32],
    r_eff: &'a [f64],
    pos: &'a [Position],
    vel: &'a [Velocity],
    ang: &'a [AngularVelocity],
    rad: &'a [Radius],
    mat: &'a [MaterialId],
    table: &'a [ContactParams],
    n_mat: usize,
    dt: f64,
    kernel: ContactKernel,
}

/// Where a run of pairs adds its results: the force F on i goes to row a (and −F to row b),
/// the torques to a and b, in that order per pair (rows a ≠ b, so no other order is visible).
trait Sink {
    fn add(&mut self, a: usize, b: usize, f: DVec3, torques: (DVec3, DVec3));
}

/// Consecutive particle rows: `force[k]` and `torque[k]` are row `base + k`.
struct Rows<'a> {
    force: &'a mut [Force],
    torque: &'a mut [Torque],
    base: usize,
}

impl Sink for Rows<'_> {
    #[inline(always)]
    fn add(&mut self, a: usize, b: usize, f: DVec3, (ti, tj): (DVec3, DVec3)) {
        let (a, b) = (a - self.base, b - self.base);
        self.force[a].0 += f;
        self.torque[a].0 += ti;
        self.force[b].0 -= f;
        self.torque[b].0 += tj;
    }
}

/// Pairs whose row a lies in the first block and row b in the second.
struct Across<'s, 'a>(&'s mut Rows<'a>, &'s mut Rows<'a>);

impl Sink for Across<'_, '_> {
    #[inline(always)]
    fn add(&mut self, a: usize, b: usize, f: DVec3, (ti, tj): (DVec3, DVec3)) {
        let (a, b) = (a - self.0.base, b - self.1.base);
        self.0.force[a].0 += f;
        self.0.torque[a].0 += ti;
        self.1.force[b].0 -= f;
        self.1.torque[b].0 += tj;
    }
}

/// The pairs of one contact-stage task (see [`accumulate_contact_forces`]).
#[derive(Default)]
struct TaskWork<'a> {
    wall: StateSlice<'a>,
    inner: StateSlice<'a>,
    next: StateSlice<'a>,
    prev: StateSlice<'a>,
}

/// An odd task's blocks as the even tasks hand them back, and its pairs.
struct Waiting<'a> {
    low: Option<Rows<'a>>,
    high: Option<Rows<'a>>,
    work: Option<TaskWork<'a>>,
}

/// (deepest pair contact, deepest wall contact).
type Deepest2 = (Deepest, Deepest);

/// Pins a task closure's signature to one lifetime of rows and pairs.
fn task_fn<'a, F>(f: F) -> F
where
    F: Fn(
        usize,
        Rows<'a>,
        Option<Rows<'a>>,
        TaskWork<'a>,
    ) -> (Deepest2, Rows<'a>, Option<Rows<'a>>),
{
    f
}

/// The contact stage's tasks over `nb` blocks: even tasks start at once; each odd task is
/// spawned by whichever of its two even neighbours finishes last.
struct Schedule<'r, 'a, R> {
    run: &'r R,
    waiting: Vec<Mutex<Waiting<'a>>>,
    deepest: Mutex<Deepest2>,
    nb: usize,
}

impl<'r, 'a, R> Schedule<'r, 'a, R>
where
    R: Fn(
            usize,
            Rows<'a>,
            Option<Rows<'a>>,
            TaskWork<'a>,
        ) -> (Deepest2, Rows<'a>, Option<Rows<'a>>)
        + Sync,
{
    fn merge(&self, d: Deepest2) {
        let mut g = self.deepest.lock().expect("no task panicked");
        *g = (deeper(g.0, d.0), deeper(g.1, d.1));
    }

    /// Even task c, then its blocks c and c + 1 go to odd tasks c − 1 and c + 1.
    fn even<'s>(
        &'s self,
        s: &rayon::Scope<'s>,
        c: usize,
        low: Rows<'a>,
        high: Option<Rows<'a>>,
        w: TaskWork<'a>,
    ) where
        'a: 's,
    {
        let (d, low, high) = (self.run)(c, low, high, w);
        self.merge(d);
        if c > 0 {
            self.hand(s, c - 1, |slot| slot.high = Some(low));
        }
        if let Some(high) = high {
            self.hand(s, c + 1, |slot| slot.low = Some(high));
        }
    }

    /// Gives odd task b one of its blocks; spawns it once it has all it needs.
    fn hand<'s>(&'s self, s: &rayon::Scope<'s>, b: usize, give: impl FnOnce(&mut Waiting<'a>))
    where
        'a: 's,
    {
        let ready = {
            let mut slot = self.waiting[b].lock().expect("no task panicked");
            give(&mut slot);
            if slot.low.is_some() && (slot.high.is_some() || b + 1 == self.nb) {
                Some((slot.low.take(), slot.high.take(), slot.work.take()))
            } else {
                None
            }
        };
        if let Some((Some(low), high, Some(w))) = ready {
            s.spawn(move |_| {
                let (d, _, _) = (self.run)(b, low, high, w);
                self.merge(d);
            });
        }
    }
}

/// `run_batched` compiled for one SIMD instruction set: `$name` with `$feature` enabled.
macro_rules! run_batched_on {
    ($name:ident, $feature:literal, $doc:literal) => {
        #[doc = $doc]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        fn $name<S: Sink>(
            inputs: &PairInputs,
            first: usize,
            states: StateSlice,
            sink: &mut S,
        ) -> Deepest {
            run_batched(inputs, first, states, sink)
        }
    };
}

run_batched_on!(run_avx2, "avx2", "[`run_batched`] compiled for AVX2.");
run_batched_on!(
    run_avx512,
    "avx512f",
    "[`run_batched`] compiled for AVX-512F."
);

/// The batched pair loop: tests every pair for contact, gathers the touching ones into a
/// [`PairBatch`], evaluates full batches with [`evaluate_lanes`] and adds the results into
/// the particles lane by lane — in pair order, as the scalar loop does, so the sums and the
/// bits are the same.
#[inline(always)]
fn run_batched<S: Sink>(
    inputs: &PairInputs,
    first: usize,
    StateSlice {
        state: states,
        touching: flags,
    }: StateSlice,
    sink: &mut S,
) -> Deepest {
    let mut deepest: Deepest = (0.0, usize::MAX);
    let mut lanes = Lanes {
        inputs,
        first,
        batch: PairBatch::default(),
        slot: [0; LANES],
        rows: [(0, 0); LANES],
        loaded: [usize::MAX; LANES],
    };
    let mut m = 0;
    // Pass 1 over a run of pairs: the contact test alone, compacting the touching pairs'
    // offsets into `hits` (branch-free: every offset is written, the count advances only on
    // contact). Pass 2 gathers just those into lanes. Non-touching pairs — about 40 % of the
    // list — cost only their positions and radii.
    const RUN: usize = 256;
    let mut hits = [0u32; RUN];
    let mut resets = [0u32; RUN];
    for start in (0..states.len()).step_by(RUN) {
        let end = (start + RUN).min(states.len());
        let (mut h, mut r) = (0, 0);
        for o in start..end {
            let k = first + o;
            let (a, b) = (inputs.i[k] as usize, inputs.j[k] as usize);
            let dist_sq = (inputs.pos[b].0 - inputs.pos[a].0).length_squared();
            let sum = inputs.rad[a].0 + inputs.rad[b].0;
            // As in `ContactGeometry::spheres` (a NaN distance counts as touching, so that
            // it reaches the finite-state check).
            let limit = sum * sum;
            let touching = (dist_sq < limit) | dist_sq.is_nan() | limit.is_nan();
            hits[h] = o as u32;
            h += touching as usize;
            // A contact that opened this step loses its history: noted here, branch-free,
            // and cleared after the run (rare). The flag array keeps the 64-byte states of
            // non-touching pairs out of the cache.
            resets[r] = o as u32;
            r += (!touching & flags[o]) as usize;
            flags[o] = touching;
            // Pass 2 reads the state lines of the touching pairs: ask for them now, a run
            // ahead (a non-touching pair asks for the run's first line again, no branch).
            prefetch(&states[if touching { o } else { start }]);
        }
        for &o in &resets[..r] {
            states[o as usize] = ContactState::default();
        }
        for &o in &hits[..h] {
            let o = o as usize;
            let k = first + o;
            let (a, b) = (inputs.i[k] as usize, inputs.j[k] as usize);
            let d = inputs.pos[b].0 - inputs.pos[a].0;
            let st = &states[o];
            let batch = &mut lanes.batch;
            let v = inputs.vel[a].0 - inputs.vel[b].0;
            let (wa, wb) = (inputs.ang[a].0, inputs.ang[b].0);
            for c in 0..3 {
                batch.d[c][m] = d[c];
                batch.v[c][m] = v[c];
                batch.wi[c][m] = wa[c];
                batch.wj[c][m] = wb[c];
                batch.tangential[c][m] = st.tangential[c];
                batch.rolling[c][m] = st.rolling[c];
            }
            batch.dist_sq[m] = d.length_squared();
            batch.ri[m] = inputs.rad[a].0;
            batch.rj[m] = inputs.rad[b].0;
            batch.r_eff[m] = inputs.r_eff[k];
            let entry = inputs.mat[a].0 as usize * inputs.n_mat + inputs.mat[b].0 as usize;
            if lanes.loaded[m] != entry {
                batch.set_params(m, &inputs.table[entry]);
                lanes.loaded[m] = entry;
            }
            lanes.slot[m] = o;
            lanes.rows[m] = (a, b);
            m += 1;
            if m == LANES {
                flush(&mut lanes, LANES, states, sink, &mut deepest);
                m = 0;
            }
        }
    }
    if m > 0 {
        flush(&mut lanes, m, states, sink, &mut deepest);
    }
    deepest
}

/// Asks the CPU to bring the cache line of `x` into L1 (a hint: no effect on results; a
/// no-op off x86-64).
#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and reads nothing into the program; `x` is a valid
    // reference anyway.
    #[allow(unsafe_code)]
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>((x as *const T).cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// A batch being filled: the lanes, and per lane the pair's offset in the states, its two
/// rows and the material-table entry whose constants the lane holds (constants are rewritten
/// only when that changes).
struct Lanes<'a> {
    inputs: &'a PairInputs<'a>,
    first: usize,
    batch: PairBatch,
    slot: [usize; LANES],
    rows: [(usize, usize); LANES],
    loaded: [usize; LANES],
}

/// Evaluates the first `m` lanes and adds their forces and torques into the particles, lane by
/// lane (pair order); stores each pair's new history and forces.
#[inline(always)]
fn flush<S: Sink>(
    lanes: &mut Lanes,
    m: usize,
    states: &mut [ContactState],
    sink: &mut S,
    deepest: &mut Deepest,
) {
    let batch = &mut lanes.batch;
    evaluate_lanes(batch, lanes.inputs.dt);
    let at = |a: &[[f64; LANES]; 3], l: usize| DVec3::new(a[0][l], a[1][l], a[2][l]);
    for l in 0..m {
        let (a, b) = lanes.rows[l];
        let torques = (at(&batch.torque_i, l), at(&batch.torque_j, l));
        sink.add(a, b, at(&batch.force, l), torques);
        let o = lanes.slot[l];
        let st = &mut states[o];
        st.tangential = at(&batch.tangential, l);
        st.rolling = at(&batch.rolling, l);
        st.normal_force = batch.normal_force[l];
        st.tangential_force_sq = batch.tangential_force_sq[l];
        *deepest = deeper(*deepest, (batch.overlap_fraction[l], lanes.first + o));
    }
}

impl PairInputs<'_> {
    /// Evaluates pairs `first..first + states.len()` and adds their forces and torques into
    /// the particles through `sink`. Returns the deepest overlap.
    #[inline]
    #[allow(unsafe_code)]
    fn run<S: Sink>(&self, first: usize, states: StateSlice, sink: &mut S) -> Deepest {
        match self.kernel {
            ContactKernel::Scalar => self.run_scalar(first, states, sink),
            #[cfg(target_arch = "x86_64")]
            ContactKernel::Batched(Isa::Avx512)
                if std::arch::is_x86_feature_detected!("avx512f") =>
            {
                // SAFETY: the CPU has just reported AVX-512F.
                unsafe { run_avx512(self, first, states, sink) }
            }
            #[cfg(target_arch = "x86_64")]
            ContactKernel::Batched(Isa::Avx2) if std::arch::is_x86_feature_detected!("avx2") => {
                // SAFETY: the CPU has just reported AVX2.
                unsafe { run_avx2(self, first, states, sink) }
            }
            ContactKernel::Batched(_) => run_batched(self, first, states, sink),
        }
    }

    /// The scalar pair loop (the reference [`ContactKernel::Scalar`]).
    #[inline]
    fn run_scalar<S: Sink>(&self, first: usize, states: StateSlice, sink: &mut S) -> Deepest {
        let mut deepest: Deepest = (0.0, usize::MAX);
        let pieces = states.state.iter_mut().zip(states.touching.iter_mut());
        for (o, (st, touching)) in pieces.enumerate() {
            let k = first + o;
            let (a, b) = (self.i[k] as usize, self.j[k] as usize);
            let (ra, rb) = (self.rad[a].0, self.rad[b].0);
            let geometry = ContactGeometry::spheres(
                self.pos[a].0,
                self.pos[b].0,
                ra,
                rb,
                self.r_eff[k],
                self.vel[a].0,
                self.vel[b].0,
                self.ang[a].0,
                self.ang[b].0,
            );
            let Some(g) = geometry else {
                if *touching {
                    *st = ContactState::default();
                    *touching = false;
                }
                continue;
            };
            let p = &self.table[self.mat[a].0 as usize * self.n_mat + self.mat[b].0 as usize];
            let out = evaluate(&g, p, &mut st.tangential, &mut st.rolling, self.dt);
            sink.add(a, b, out.force, (out.torque_i, out.torque_j));
            st.normal_force = out.normal_force;
            st.tangential_force_sq = out.tangential_force_sq;
            *touching = true;
            deepest = deeper(deepest, (g.overlap / ra.min(rb), k));
        }
        deepest
    }
}

/// System: evaluates every contact and writes each particle's total contact force and torque.
///
/// Forces go straight into the particles, over the blocks of [`ContactStore`], one task per
/// block: task b owns the rows of blocks b and b + 1 and evaluates b's wall contacts (the
/// particle owns their history), b's inner pairs and the pairs between b and b + 1. Even tasks
/// start at once; odd task b starts as soon as even tasks b − 1 and b + 1 have handed back its
/// two blocks (no barrier between the even and the odd tasks, so a thread that finishes early
/// picks up odd tasks while the other still runs even ones). Then the few pairs between
/// blocks farther apart, serially. Every row thus sums its even task's pairs, then its odd
/// task's, then the far ones, each in list order, so the result is bit-identical for any
/// thread count and any interleaving.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn accumulate_contact_forces(
    mut pairs: ResMut<ContactStore>,
    mut wall_pairs: ResMut<WallContactStore>,
    mut particles: Query<
        (
            &Position,
            &Velocity,
            &AngularVelocity,
            &Radius,
            &MaterialId,
            &mut Force,
            &mut Torque,
        ),
        With<Particle>,
    >,
    walls: Query<(&Wall, &WallIndex)>,
    materials: Res<Materials>,
    clock: Res<SimClock>,
    threads: Res<Threads>,
    mut diagnostics: ResMut<StepDiagnostics>,
    mut wall_cache: Local<Vec<Wall>>,
    mut fault: ResMut<Fault>,
    kernel: Res<ContactKernel>,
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
    if pairs.ids.len() != n || wall_pairs.row_start.len() != n + 1 {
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
        mat,
        table,
        n_mat,
        dt,
        kernel: *kernel,
    };
    let wstore = &mut *wall_pairs;
    let (ws, wwall) = (&wstore.row_start, &wstore.wall);
    let (deep_pair, deep_wall) = threads.0.install(|| {
        // The pair states of every block, cut into [inner, to previous, to next, far].
        let cuts = bp.iter().flat_map(|o| o[1..].iter().map(|&x| x as usize));
        let mut pieces: Vec<Option<StateSlice>> =
            StateSlice::split(&mut store.state, &mut store.touching, cuts)
                .into_iter()
                .map(Some)
                .collect();
        let mut take = |b: usize, g: usize| pieces[4 * b + g].take().unwrap_or_default();
        let mut wall_pieces = StateSlice::split(
            &mut wstore.state,
            &mut wstore.touching,
            blocks[1..].iter().map(|&e| ws[e as usize] as usize),
        )
        .into_iter();
        let lo = |b: usize| blocks[b.min(nb)] as usize;
        // Task b's pairs: b's wall contacts, b's inner pairs, the pairs from b into b + 1 and
        // those from b + 1 back into b.
        let mut work: Vec<Option<TaskWork>> = (0..nb)
            .map(|b| {
                let wall = wall_pieces.next().unwrap_or_default();
                let inner = take(b, 0);
                let (next, prev) = if b + 1 < nb {
                    (take(b, 2), take(b + 1, 1))
                } else {
                    Default::default()
                };
                Some(TaskWork {
                    wall,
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
            let base = low.base;
            let mut deep_wall: Deepest = (0.0, usize::MAX);
            let wbase = ws[base] as usize;
            for r in base..lo(b + 1) {
                let o = r - base;
                for k in ws[r] as usize..ws[r + 1] as usize {
                    let st = &mut wstate.state[k - wbase];
                    let touching = &mut wstate.touching[k - wbase];
                    let wall = &walls[wwall[k] as usize];
                    let geometry =
                        ContactGeometry::sphere_wall(wall, pos[r].0, rad[r].0, vel[r].0, ang[r].0);
                    let Some(g) = geometry else {
                        if *touching {
                            *st = ContactState::default();
                            *touching = false;
                        }
                        continue;
                    };
                    let p = &table[mat[r].0 as usize * n_mat + wall.material as usize];
                    let out = evaluate(&g, p, &mut st.tangential, &mut st.rolling, dt);
                    low.force[o].0 += out.force;
                    low.torque[o].0 += out.torque_i;
                    st.normal_force = out.normal_force;
                    st.tangential_force_sq = out.tangential_force_sq;
                    *touching = true;
                    deep_wall = deeper(deep_wall, (g.overlap / rad[r].0, r));
                }
            }
            let mut d = inputs.run(bp[b][0] as usize, inner, &mut low);
            if let Some(high) = high.as_mut() {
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
        let schedule = Schedule {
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
            force,
            torque,
            base: 0,
        };
        for (b, states) in far.into_iter().enumerate() {
            deep_pair = deeper(deep_pair, inputs.run(bp[b][3] as usize, states, &mut all));
        }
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
