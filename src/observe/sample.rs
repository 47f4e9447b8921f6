//! The time-series sample: every cheap observable of protocol §4 at one instant, computed from
//! plain slices (positions, velocities, masses, radii, the contact lists). Reads the particle
//! table, the contact stores, the walls and the materials; the recording system
//! [`record_samples`] pushes rows into [`SampleBuffer`] on its trigger, for the writers to
//! drain.

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::observe::center_of_mass::center_of_mass;
use crate::observe::contact_forces::{
    Friction, coordination_without_rattlers, force_stats, plasticity,
};
use crate::observe::coordination::coordination;
use crate::observe::distributions::{Distributions, distributions};
use crate::observe::force_chains::{
    chain_stats, find_chains_above, find_chains_in, particle_mean_normal_force,
};
use crate::observe::force_chains_peters::{PETERS_ANGLE, find_chains_peters_in};
use crate::observe::kinetic_energy::{count_fast, count_fast_rotating, kinetic_energy};
use crate::observe::packing_fraction::{phi_centres, phi_volume};
use crate::observe::region::Cuboid;
use crate::observe::species::{SpeciesSample, species_samples};
use crate::observe::stability::{self, StabilityCheck};
use crate::physics::contact::WallLoad;
use crate::physics::contact::{ContactStore, WallContactStore};
use crate::physics::params::{Boundaries, ContactView};
use crate::trigger::Periodic;
use crate::world::{
    AngularVelocity, Gravity, Inertia, Mass, MaterialId, Materials, Particle, ParticleId,
    PeriodicBox, Position, Radius, SimClock, Velocity,
};

/// One row of the time series, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Physical time t, s.
    pub time: f64,
    /// Steps since the start of the run.
    pub step: u64,
    /// Number of particles N.
    pub particles: usize,
    /// Total kinetic energy Σ ½ m v² + ½ I ω², J.
    pub kinetic_energy: f64,
    /// N_K: particles with translational K = ½ m v² > K_c = m g d / 5 (each particle its own
    /// m and d), now.
    pub n_k: usize,
    /// Largest N_K seen at the peak checks since the previous row (protocol §4: N_K is a
    /// transient shorter than an extraction interval; see `peak_every_steps`).
    pub n_k_peak: usize,
    /// N_K counted with the whole kinetic energy, K = ½ m v² + ½ I ω² > K_c, now (the paper
    /// says only "kinetic energy"; absent in rows written before it was recorded).
    #[serde(default)]
    pub n_k_rotation: usize,
    /// Largest [`Sample::n_k_rotation`] at the peak checks since the previous row.
    #[serde(default)]
    pub n_k_rotation_peak: usize,
    /// Height of the centre of mass, m.
    pub z_cm: f64,
    /// Height of the highest sphere top max(z + R), m.
    pub top: f64,
    /// Z: 2 × touching particle pairs / N.
    pub coordination: f64,
    /// Z with particle–wall contacts.
    pub coordination_walls: f64,
    /// Touching particle pairs.
    pub contacts: usize,
    /// Mean normal force f̄_n over touching particle pairs with f_n > 0, N (NaN with none).
    pub mean_normal_force: f64,
    /// Packing fraction in the control cuboid by centre count: Σ V_i of the spheres whose
    /// centres lie inside / V (the paper's definition); NaN without a cuboid.
    pub phi_centres: f64,
    /// Packing fraction in the control cuboid by exact sphere–cuboid intersection volume.
    pub phi_volume: f64,
    /// Z without rattlers (fewer than 2 contacts, peeled iteratively).
    pub coordination_no_rattlers: f64,
    /// Number of rattlers.
    pub rattlers: usize,
    /// ⟨ζ⟩, ζ = |f_t|/(μ_p f_n) over touching pairs with f_n > 0.
    pub zeta_mean: f64,
    /// ⟨ζ⟩ over the strong network (f_n > f̄_n).
    pub zeta_mean_strong: f64,
    /// Gini coefficient G^ζ.
    pub zeta_gini: f64,
    /// Contacts with ζ > 1 (must stay 0: the Coulomb cap).
    pub zeta_violations: usize,
    /// Force chains by the paper's criterion (30°, above the mean normal force).
    pub chains: usize,
    /// Whether the costly observables were measured for this sample (see [`measure`]):
    /// without them the counts `rattlers` and `chains` are 0 but mean "not measured".
    pub detail: bool,
    /// Mean chain length, particles.
    pub chain_mean_length: f64,
    /// ⟨F⟩: mean chain intensity, N.
    pub chain_mean_intensity: f64,
    /// G^F over chains.
    pub chain_gini: f64,
    /// Largest particle speed |v|, m/s.
    pub max_speed: f64,
    /// The whole-sphere stability check of the contacts touching now (see
    /// [`observe::stability`](crate::observe::stability)): on the rows that measure the
    /// costlier observables; None on the others and in rows written before it was recorded.
    #[serde(default)]
    pub stability: Option<StabilityCheck>,
    /// A shearing box's rate, extent and stress (None in a box that does not shear).
    #[serde(default)]
    pub shear: Option<crate::observe::shear::ShearSample>,
}

/// The force-chain criterion of the chain observables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ChainCriterion {
    /// The paper's (protocol §4): contacts above the mean normal force, branch vectors within
    /// 30° ([`crate::observe::force_chains`]).
    #[default]
    Paper,
    /// The paper's rule with its "mean value for all the particles" read per particle: the
    /// threshold is the mean over the particles of each one's mean contact force
    /// ([`crate::observe::force_chains::particle_mean_normal_force`]), 4–8 % below the contact
    /// mean in the paper's packings.
    PaperParticleMean,
    /// Peters et al. (2005): particles above the mean most compressive principal stress,
    /// principal directions within 45° of the branch vector
    /// ([`crate::observe::force_chains_peters`]).
    Peters,
}

/// Largest turn between branch vectors along a force chain (protocol §4: 30°).
pub const CHAIN_ANGLE: f64 = std::f64::consts::PI / 6.0;

/// Everything of a [`Sample`] but the time stamp and the peak, from plain data; `friction` is
/// μ_p of the particle pairs (for ζ). Without `detail` the costlier observables (φ by volume,
/// Z without rattlers, G^ζ, force chains: ≈ 20 ms for 30 000 spheres, see
/// `examples/observe_cost.rs`) are NaN (rattlers and chains 0, with `Sample::detail` false;
/// `series.csv` writes those two as NaN); with `detail` the
/// distributions of the instant come with the sample.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    x: &[Position],
    v: &[Velocity],
    w: &[AngularVelocity],
    m: &[Mass],
    inertia: &[Inertia],
    r: &[Radius],
    pairs: &ContactStore,
    walls: &WallContactStore,
    g: f64,
    friction: Friction,
    cuboid: Option<&Cuboid>,
    detail: bool,
    criterion: ChainCriterion,
    periodic: Option<&PeriodicBox>,
) -> (Sample, Option<Distributions>) {
    let n = x.len();
    let ke = kinetic_energy((0..n).map(|k| (v[k].0, w[k].0, m[k].0, inertia[k].0)));
    let z_cm = center_of_mass(x.iter().zip(m).map(|(x, m)| (x.0, m.0))).map_or(f64::NAN, |c| c.z);
    let top = x
        .iter()
        .zip(r)
        .map(|(x, r)| x.0.z + r.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let vmax_sq = v
        .iter()
        .map(|v| v.0.length_squared())
        .fold(0.0f64, f64::max);
    let z = coordination(pairs, walls, n);
    let forces = force_stats(pairs, friction);
    let (z_nr, rattlers) = if detail {
        coordination_without_rattlers(pairs, walls, n, 2)
    } else {
        (f64::NAN, 0)
    };
    // A control region sees the positions wrapped into a periodic box.
    let spheres = || {
        x.iter()
            .zip(r)
            .map(|(x, r)| (periodic.map_or(x.0, |p| p.wrap(x.0)), r.0))
    };
    let found = if detail && pairs.is_built_for(n) {
        let centres: Vec<DVec3> = x.iter().map(|p| p.0).collect();
        let touching: Vec<(u32, u32, f64)> = pairs
            .touching_pairs()
            .map(|(i, j, s)| (i, j, s.normal_force))
            .collect();
        match criterion {
            ChainCriterion::Paper => find_chains_in(&centres, &touching, CHAIN_ANGLE, periodic),
            ChainCriterion::PaperParticleMean => {
                let threshold = particle_mean_normal_force(n, &touching);
                find_chains_above(&centres, &touching, CHAIN_ANGLE, threshold, periodic)
            }
            ChainCriterion::Peters => {
                let radii: Vec<f64> = r.iter().map(|r| r.0).collect();
                find_chains_peters_in(&centres, &radii, &touching, PETERS_ANGLE, periodic)
            }
        }
    } else {
        Vec::new()
    };
    let chains = chain_stats(&found);
    let dist = detail.then(|| {
        let normal: Vec<f64> = pairs
            .touching_states()
            .map(|(_, s)| s.normal_force)
            .filter(|&f| f > 0.0)
            .collect();
        distributions(&normal, &plasticity(pairs, friction), &found)
    });
    let sample = Sample {
        time: 0.0,
        step: 0,
        particles: n,
        kinetic_energy: ke,
        n_k: count_fast(v, m, r, g),
        n_k_peak: 0,
        n_k_rotation: count_fast_rotating(v, w, m, inertia, r, g),
        n_k_rotation_peak: 0,
        z_cm,
        top: if n > 0 { top } else { 0.0 },
        coordination: z.particles,
        coordination_walls: z.with_walls,
        contacts: pairs.touching_count(),
        mean_normal_force: forces.mean_normal_force,
        phi_centres: cuboid.map_or(f64::NAN, |c| phi_centres(spheres(), c)),
        phi_volume: match cuboid {
            Some(c) if detail => phi_volume(spheres(), c),
            _ => f64::NAN,
        },
        coordination_no_rattlers: z_nr,
        rattlers,
        zeta_mean: forces.zeta_mean,
        zeta_mean_strong: forces.zeta_mean_strong,
        zeta_gini: if detail { forces.zeta_gini } else { f64::NAN },
        zeta_violations: forces.zeta_violations,
        chains: chains.count,
        detail,
        chain_mean_length: chains.mean_length,
        chain_mean_intensity: chains.mean_intensity,
        chain_gini: chains.intensity_gini,
        max_speed: vmax_sq.sqrt(),
        stability: None,
        shear: crate::observe::shear::ShearSample::of(periodic, r),
    };
    (sample, dist)
}

/// A [`Sample`] of `world` now with every observable but the whole-sphere stability check
/// (time and step from its clock; no peak), reading the particle table as contiguous slices:
/// for use between steps.
pub fn sample_world(world: &mut World, g: f64, cuboid: Option<&Cuboid>) -> Sample {
    sample_world_with_species(world, g, cuboid, &[]).0
}

/// [`sample_world`] and the observables of the species `kinds` (material indices).
pub fn sample_world_with_species(
    world: &mut World,
    g: f64,
    cuboid: Option<&Cuboid>,
    kinds: &[u16],
) -> (Sample, Vec<SpeciesSample>) {
    let clock = *world.resource::<SimClock>();
    let mu = PairFriction::of(world.resource::<Materials>());
    let periodic = periodic_of(world.get_resource::<PeriodicBox>());
    let criterion = world
        .get_resource::<SampleBuffer>()
        .map_or(ChainCriterion::Paper, |b| b.chains);
    let mut q = world.query_filtered::<ParticleSlices, With<Particle>>();
    let pairs = world.resource::<ContactStore>();
    let walls = world.resource::<WallContactStore>();
    let chunk = q
        .contiguous_iter(world)
        .ok()
        .and_then(|mut it| it.find(|c| !c.0.is_empty()));
    let (x, v, w, m, i, r, mat, _) = chunk.unwrap_or((&[], &[], &[], &[], &[], &[], &[], &[]));
    let (mut s, _) = measure(
        x,
        v,
        w,
        m,
        i,
        r,
        pairs,
        walls,
        g,
        mu.friction(mat),
        cuboid,
        true,
        criterion,
        periodic.as_ref(),
    );
    s.time = clock.time;
    s.step = clock.step;
    let species = if kinds.is_empty() {
        Vec::new()
    } else {
        species_samples(
            kinds,
            (x, v, w),
            m,
            i,
            r,
            mat,
            pairs,
            cuboid,
            periodic.as_ref(),
        )
    };
    (s, species)
}

/// The periodic box, where it repeats along some axis.
fn periodic_of(p: Option<&PeriodicBox>) -> Option<PeriodicBox> {
    p.copied().filter(PeriodicBox::is_periodic)
}

/// μ_p by material pair, gathered once per row: one value when every pair has the same.
struct PairFriction {
    mu: Vec<f64>,
    n: usize,
}

impl PairFriction {
    fn of(materials: &Materials) -> Self {
        Self {
            mu: materials
                .table()
                .iter()
                .map(|p| p.sliding_friction)
                .collect(),
            n: materials.len(),
        }
    }

    /// The [`Friction`] of rows of materials `mat` (uniform when all pairs agree, which
    /// keeps the one-material arithmetic).
    fn friction<'a>(&'a self, mat: &'a [MaterialId]) -> Friction<'a> {
        if self.mu.windows(2).all(|w| w[0] == w[1]) {
            Friction::Uniform(self.mu.first().copied().unwrap_or(0.0))
        } else {
            Friction::PerPair {
                mu: &self.mu,
                n: self.n,
                mat,
            }
        }
    }
}

/// The components a sample reads.
type ParticleSlices = (
    &'static Position,
    &'static Velocity,
    &'static AngularVelocity,
    &'static Mass,
    &'static Inertia,
    &'static Radius,
    &'static MaterialId,
    &'static ParticleId,
);

/// The recorder's settings and its output rows.
#[derive(Resource, Debug, Clone, Default, Serialize, Deserialize)]
pub struct SampleBuffer {
    /// When a row is recorded (never: recording off).
    pub rows_at: Periodic,
    /// When N_K is checked for its peak between rows (never: no peak tracking).
    pub peaks_at: Periodic,
    /// Which rows also measure the costlier observables (a row whose step it fires at).
    pub details_at: Periodic,
    /// Control cuboid for φ.
    pub cuboid: Option<Cuboid>,
    /// Force-chain criterion.
    pub chains: ChainCriterion,
    /// Largest N_K since the last row.
    pub peak: usize,
    /// Largest N_K with rotation since the last row.
    #[serde(default)]
    pub peak_rotation: usize,
    /// Rows not yet written.
    pub rows: Vec<Sample>,
    /// Distributions of the detail rows, not yet written.
    #[serde(default)]
    pub distributions: Vec<Distributions>,
    /// The walls' loads at each row not yet written (by wall index; see
    /// [`wall_loads`](crate::observe::wall_loads::wall_loads)).
    #[serde(default)]
    pub wall_loads: Vec<Vec<WallLoad>>,
    /// The species measured on their own (material indices; empty with one species).
    #[serde(default)]
    pub species_kinds: Vec<u16>,
    /// Their observables at each row not yet written.
    #[serde(default)]
    pub species: Vec<Vec<SpeciesSample>>,
}

/// System (`Observe` slot): when `rows_at` fires, pushes a [`Sample`] of the state after the
/// step (with the costlier observables and the whole-sphere stability check when `details_at`
/// fires too); when `peaks_at` fires, tracks the peak of N_K.
#[allow(clippy::type_complexity)]
pub fn record_samples(
    clock: Res<SimClock>,
    gravity: Res<Gravity>,
    contacts: ContactView,
    mut buffer: ResMut<SampleBuffer>,
    materials: Res<Materials>,
    q: Query<ParticleSlices, With<Particle>>,
    bounds: Boundaries,
) {
    let ContactView { pairs, walls } = contacts;
    let Boundaries {
        walls: wall_query,
        periodic,
    } = bounds;
    let row = buffer.rows_at.fires(clock.step);
    let peak = buffer.peaks_at.fires(clock.step);
    if !row && !peak {
        return;
    }
    let g = gravity.0.length();
    let mu = PairFriction::of(&materials);
    let periodic = periodic_of(periodic.as_deref());
    let detail = buffer.details_at.fires(clock.step);
    let Ok(mut it) = q.contiguous_iter() else {
        return;
    };
    let chunk = it.find(|c| !c.0.is_empty());
    if peak && let Some((_, v, w, m, i, r, _, _)) = chunk {
        let nk = count_fast(v, m, r, g);
        buffer.peak = buffer.peak.max(nk);
        let nk = count_fast_rotating(v, w, m, i, r, g);
        buffer.peak_rotation = buffer.peak_rotation.max(nk);
    }
    if row {
        let (x, v, w, m, i, r, mat, id) = chunk.unwrap_or((&[], &[], &[], &[], &[], &[], &[], &[]));
        let cuboid = buffer.cuboid;
        let mut walls_now = Vec::new();
        crate::world::walls_by_index(&mut walls_now, wall_query);
        let (mut s, dist) = measure(
            x,
            v,
            w,
            m,
            i,
            r,
            &pairs,
            &walls,
            g,
            mu.friction(mat),
            cuboid.as_ref(),
            detail,
            buffer.chains,
            periodic.as_ref(),
        );
        s.time = clock.time;
        s.step = clock.step;
        s.n_k_peak = buffer.peak.max(s.n_k);
        buffer.peak = 0;
        s.n_k_rotation_peak = buffer.peak_rotation.max(s.n_k_rotation);
        buffer.peak_rotation = 0;
        if detail {
            let p = stability::Particles {
                position: x,
                radius: r,
                mass: m,
                inertia: i,
                id,
                material: mat,
            };
            let inputs = stability::sphere_inputs(
                p,
                &pairs,
                &walls,
                &walls_now,
                &materials,
                periodic.as_ref(),
            );
            s.stability = Some(stability::check(&inputs, clock.dt));
        }
        buffer.rows.push(s);
        buffer
            .wall_loads
            .push(crate::observe::wall_loads::wall_loads(
                &walls, x, &walls_now,
            ));
        if !buffer.species_kinds.is_empty() {
            let s = species_samples(
                &buffer.species_kinds,
                (x, v, w),
                m,
                i,
                r,
                mat,
                &pairs,
                cuboid.as_ref(),
                periodic.as_ref(),
            );
            buffer.species.push(s);
        }
        if let Some(mut d) = dist {
            d.time = clock.time;
            buffer.distributions.push(d);
        }
    }
}

/// System (`Observe` slot, before the recorder): the pair history from every rank at a step
/// whose row the recorder takes.
pub fn share_pairs_for_samples(
    ranks: Option<ResMut<crate::ranks::Ranks>>,
    mut pairs: ResMut<crate::physics::contact::ContactStore>,
    walls: Res<crate::physics::contact::WallContactStore>,
    clock: Res<crate::world::SimClock>,
    buffer: Option<Res<SampleBuffer>>,
) {
    if let (Some(mut ranks), Some(buffer)) = (ranks, buffer)
        && buffer.rows_at.fires(clock.step)
    {
        crate::physics::share::share_pairs(&mut ranks, pairs.bypass_change_detection(), &walls);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_counts_centres_inside_only() {
        // Two unit-density spheres of R = 0.1, one inside a unit cube, one outside:
        // φ = (4/3 π 0.1³) / 1.
        let x = [Position(DVec3::splat(0.5)), Position(DVec3::splat(1.5))];
        let v = [Velocity(DVec3::ZERO), Velocity(DVec3::X)];
        let w = [AngularVelocity(DVec3::ZERO); 2];
        let m = [Mass(1.0), Mass(3.0)];
        let i = [Inertia(1.0); 2];
        let r = [Radius(0.1); 2];
        let c = Cuboid {
            lo: DVec3::ZERO,
            hi: DVec3::ONE,
        };
        let (s, _) = measure(
            &x,
            &v,
            &w,
            &m,
            &i,
            &r,
            &ContactStore::default(),
            &WallContactStore::default(),
            9.81,
            0.5.into(),
            Some(&c),
            true,
            ChainCriterion::Paper,
            None,
        );
        assert!((s.phi_centres - 4.0 / 3.0 * std::f64::consts::PI * 1e-3).abs() < 1e-15);
        // The first sphere is wholly inside, the second wholly outside.
        assert!((s.phi_volume - s.phi_centres).abs() < 1e-15);
        // z_cm = (1·0.5 + 3·1.5)/4.
        assert_eq!(s.z_cm, 1.25);
        assert_eq!(s.kinetic_energy, 1.5);
        assert_eq!(s.max_speed, 1.0);
        assert_eq!(s.top, 1.6);
    }

    #[test]
    fn n_k_uses_each_particles_fall_energy() {
        // K_c = m g d / 5 ↔ v_c = √(2 g d / 5) = √(2·9.81·1e-3/5) = 0.0626 m/s (protocol §4: 6.3 cm/s).
        let v = [Velocity(DVec3::X * 0.060), Velocity(DVec3::X * 0.065)];
        let m = [Mass(1.0); 2];
        let r = [Radius(5e-4); 2];
        assert_eq!(count_fast(&v, &m, &r, 9.81), 1);
    }
}
