//! Setting a run up: the [`Simulation`] of a plan (materials, walls, fills, hand-placed
//! spheres), its derived constants and the time-step check, and the run layer's systems in
//! their slots. Reads the plan; writes a new world.

use glam::DVec3;

use crate::error::{ErrorKind, Result, UnjamError};
use crate::observe::sample::{SampleBuffer, record_samples};
use bevy_ecs::prelude::*;

use crate::observe::stability;
use crate::protocol::extract::{Extraction, extract_particles};
use crate::protocol::flow::{Flow, delete_outflow};
use crate::protocol::place::Placed;
use crate::run::manifest::{Collision, Derived, WorstCase};
use crate::run::plan::RunSpec;
use crate::schedule::StepSystems;
use crate::simulation::{Simulation, SimulationConfig};
use crate::world::{AngularVelocity, Guards, ParticleId, Wall};

/// Builds the simulation of `spec` (walls, fills, spheres) on `threads` threads, with the
/// run layer's systems installed; `with_particles` false builds one sphere of each size far
/// away instead (enough for the stability check of a run restored from a checkpoint).
pub fn build(
    spec: &RunSpec,
    threads: usize,
    with_particles: bool,
) -> Result<(Simulation, Derived, f64)> {
    let (_, _, mass) = spec.contact()?;
    // Each `fill` checks its own count at its line; several fills together are checked here.
    if with_particles {
        let total = spec.fills.iter().map(|f| f.count).sum::<usize>() + spec.spheres.len();
        check_memory(total)?;
    }
    let dmin = spec.min_diameter().unwrap_or(1e-3);
    // Walls that name no material are the first material's, or the walls' own when the
    // first material gives the walls a friction of their own.
    let (materials, wall_material) = spec.materials()?;
    let contact = *materials.spheres();
    let table = (materials.len() > 1).then(|| materials.clone());
    let config = SimulationConfig {
        dt: spec.dt,
        gravity: spec.gravity,
        skin: spec.skin.unwrap_or(0.1 * dmin),
        threads,
        materials,
        guards: Guards {
            max_overlap_fraction: spec.max_overlap_fraction,
        },
        periodic: spec.periodic.unwrap_or_default(),
    };
    spec.check_periodic_cells()?;
    spec.check_fields()?;
    spec.check_field_stages()?;
    let mut sim = Simulation::new(config)?;
    record_forces(spec, &mut sim);
    for w in &spec.walls {
        sim.add_wall(Wall {
            material: if w.material == 0 {
                wall_material
            } else {
                w.material
            },
            ..*w
        })?;
    }
    let density = |k: u16| spec.density_of(k);
    if with_particles {
        // Walls, then the hand-placed spheres, then the fills in order, each among all
        // that came before: the script checked each at its line in its own order, and that
        // gives the same positions (see `protocol::place`).
        let mut placed = Placed::new();
        for w in &spec.walls {
            placed.add_wall(*w)?;
        }
        for s in &spec.spheres {
            placed.add_sphere(s.position, 0.5 * s.diameter)?;
        }
        let mut fills = Vec::with_capacity(spec.fills.len());
        for f in &spec.fills {
            let radii: Vec<f64> = f.diameters()?.into_iter().map(|d| 0.5 * d).collect();
            let x = placed.add_fill(f.lo, f.hi, &radii, f.seed)?;
            fills.push((x, radii, f.species, f.fixed));
        }
        for (x, radii, species, fixed) in fills {
            let ids = sim.spawn_sized_spheres(
                species,
                density(species),
                x.into_iter().zip(radii).map(|(x, r)| (x, DVec3::ZERO, r)),
            )?;
            if fixed {
                sim.fix_particles(&ids);
            }
        }
        let mut spins = Vec::new();
        for s in &spec.spheres {
            let id = sim.add_sphere(
                s.species,
                s.position,
                0.5 * s.diameter,
                density(s.species),
                s.velocity,
            )?;
            if s.fixed {
                sim.fix_particles(&[id]);
            }
            spins.push((id, s.angular_velocity));
        }
        let w = sim.world_mut();
        let mut q = w.query::<(&ParticleId, &mut AngularVelocity)>();
        for (id, mut ang) in q.iter_mut(w) {
            if let Some((_, s)) = spins.iter().find(|(i, _)| i == id) {
                ang.0 = *s;
            }
        }
    } else {
        // One sphere of each size, far apart: enough for the stability check.
        // The smallest and largest of each fill (the stiffest modes are at the extremes).
        let mut sizes: Vec<(f64, u16)> = spec
            .fills
            .iter()
            .chain(spec.insertions().map(|(b, _)| b))
            .flat_map(|f| [(f.size_range().0, f.species), (f.size_range().1, f.species)])
            .collect();
        sizes.extend(spec.spheres.iter().map(|s| (s.diameter, s.species)));
        for (k, (d, species)) in sizes.into_iter().enumerate() {
            let x = DVec3::new(1e3 + k as f64, 1e3, 1e3);
            sim.add_sphere(species, x, 0.5 * d, density(species), DVec3::ZERO)?;
        }
    }
    let stability = sim.stability();
    let worst_cases = worst_cases(&mut sim, spec.dt);
    let d0 = spec.mean_diameter().unwrap_or(dmin);
    let speed = (2.0 * 9.81 * d0).sqrt();
    let collision = |m_eff: f64, r_eff: f64| {
        contact
            .collision_at(m_eff, r_eff, speed)
            .map(|c| Collision {
                effective_mass: c.effective_mass,
                collision_time: c.collision_time,
                restitution: c.restitution,
                impact_speed: (contact.model.normal == crate::world::NormalLaw::Hertz)
                    .then_some(speed),
            })
    };
    let laws = describe_laws(sim.materials(), sim.contact_kernel());
    let derived = Derived {
        contact,
        particle_mass: mass,
        pair: collision(0.5 * mass, 0.25 * d0),
        wall: collision(mass, 0.5 * d0),
        stability_limit: stability.limit,
        stiffest: stability.stiffest,
        worst_cases,
        rayleigh_time_step: spec.rayleigh_time_step(),
        laws,
        materials: table,
    };
    if spec.dt >= derived.stability_limit {
        return Err(UnjamError::new(
            ErrorKind::TimeStepTooLarge,
            format!(
                "time step dt = {:e} s is above the stability limit {:.4e} s of the stiffest \
                 contact ({}); use dt < {:.4e} s",
                spec.dt, derived.stability_limit, derived.stiffest, derived.stability_limit
            ),
        ));
    }
    install(&mut sim)?;
    sim.world_mut().resource_mut::<Flow>().outflows = spec.outflows.clone();
    Ok((sim, derived, mass))
}

/// One line per pair of materials: its laws, and the kernel that evaluates its
/// particle–particle contacts (the batched one where the laws have lanes, else the scalar
/// law); particle–wall contacts always go through the scalar law.
fn describe_laws(
    materials: &crate::world::Materials,
    kernel: crate::physics::contact::ContactKernel,
) -> Vec<String> {
    let n = materials.len() as u16;
    let lanes = crate::physics::contact::batch::LaneLaw::of_table(materials.table());
    // A cohesion that reaches beyond contact sends every pair to the scalar loop.
    let reaches = materials.table().iter().any(|p| p.model.reaches());
    let mut out = Vec::new();
    for a in 0..n {
        for b in a..n {
            let p = materials.pair(a, b);
            let k = if lanes.covers(p) && !reaches {
                kernel.name()
            } else {
                "scalar".into()
            };
            out.push(format!(
                "{}–{}: {}, {k} kernel (walls: scalar)",
                materials.name(a),
                materials.name(b),
                p.model.describe()
            ));
        }
    }
    out
}

/// The whole-sphere check of [`stability::worst_cases`] for the smallest sphere present
/// (the stiffest: the springs do not scale with size, the mass does), against the first
/// wall's material (the spheres' own without walls), at step `dt`.
fn worst_cases(sim: &mut Simulation, dt: f64) -> Vec<WorstCase> {
    use crate::world::{Inertia, Mass, MaterialId, Radius};
    let world = sim.world_mut();
    let mut q = world.query::<(&Radius, &Mass, &Inertia, &MaterialId)>();
    let Some((r, m, i, mat)) = q
        .iter(world)
        .map(|(r, m, i, mat)| (r.0, m.0, i.0, mat.0))
        .min_by(|a, b| a.0.total_cmp(&b.0))
    else {
        return Vec::new();
    };
    let mut wq = world.query::<&Wall>();
    let wall_material = wq.iter(world).next().map_or(mat, |w| w.material);
    let fraction = world
        .resource::<crate::world::Guards>()
        .max_overlap_fraction;
    let materials = sim.materials();
    let (sphere, wall) = (
        *materials.pair(mat, mat),
        *materials.pair(mat, wall_material),
    );
    stability::worst_cases(&sphere, &wall, r, m, fraction)
        .into_iter()
        .map(|(case, block)| WorstCase {
            case: case.to_string(),
            lambda: block.lambda(m, i, dt),
            limit: block.limit(m, i),
        })
        .collect()
}

/// Installs the run layer's systems: outflow and extraction in `Protocol`, the recorder in
/// `Observe`.
pub fn install(sim: &mut Simulation) -> Result<()> {
    sim.world_mut().insert_resource(Extraction::default());
    sim.world_mut().insert_resource(Flow::default());
    sim.world_mut().insert_resource(SampleBuffer::default());
    sim.add_systems(
        StepSystems::Protocol,
        (delete_outflow, extract_particles).chain(),
    )?;
    sim.add_systems(
        StepSystems::Observe,
        (
            crate::observe::sample::share_pairs_for_samples,
            record_samples,
        )
            .chain(),
    )
}

/// Memory a particle costs at most, bytes: its components, its share of the contact lists
/// and neighbour grid, and the random fill's cell grid (up to 64 cells per sphere).
pub const BYTES_PER_PARTICLE: u64 = 4096;

/// The memory this machine has available now, bytes (`MemAvailable` of `/proc/meminfo`);
/// None where that cannot be read.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuses `particles` spheres when they would need more memory than is available, before
/// anything is allocated (a huge count would otherwise abort the process).
pub fn check_memory(particles: usize) -> Result<()> {
    let need = (particles as u64).saturating_mul(BYTES_PER_PARTICLE);
    if let Some(have) = available_memory()
        && need > have
    {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        return Err(UnjamError::invalid(format!(
            "{particles} spheres need about {:.1} GiB of memory ({} KiB each), more than the \
             {:.1} GiB available on this machine",
            gib(need),
            BYTES_PER_PARTICLE / 1024,
            gib(have)
        )));
    }
    Ok(())
}

/// Asks the contact stage for each pair's force vector at the steps the plan's fields
/// sample (their contact stress needs it); a plan without fields records none.
pub fn record_forces(spec: &RunSpec, sim: &mut Simulation) {
    let every = spec
        .fields
        .iter()
        .map(|f| f.every_steps)
        .reduce(gcd)
        .unwrap_or(0);
    if every > 0 {
        sim.world_mut()
            .insert_resource(crate::physics::contact::ForceRecording(
                crate::trigger::Periodic::every(every),
            ));
    }
}

/// The greatest common divisor (the steps at which every one of several triggers fires lie
/// on its grid).
fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}
