//! Lees–Edwards boundaries over a step: the images' slide and the box's dilation after the
//! drift ([`slide_images`]), and after the force pass the stress the box measures and the
//! pressure servo's next speed ([`measure_shear_stress`]). Reads the periodic box, the
//! positions, velocities and masses, and the pair forces of the step; writes the box's
//! offset, extent and measured stresses, and (under a pressure servo) positions and
//! velocities.
//!
//! The box's stress is the virial of the contacts plus the velocity fluctuations, compression
//! positive (Allen & Tildesley, *Computer Simulation of Liquids*, §2.4; the same split as the
//! coarse-grained fields of `observe::fields`):
//!
//! σ_αβ = (1/V) [Σ_pairs f_α (x_i − x_j)_β + Σ_i m_i v'_α v'_β],
//!
//! with f the force on i and x_i − x_j the pair's nearest-image branch, and v' the velocity of
//! a sphere's image in the box less the streaming flow, v'_f = v_f − γ̇ (x_g − c_g). The shear
//! stress kept is τ = −σ_fg, positive where the packing resists a positive rate, so the
//! macroscopic friction is μ = τ / σ_gg for γ̇ > 0.

use bevy_ecs::prelude::*;
use glam::DVec3;
use rayon::prelude::*;

use crate::physics::broadphase::ROW_CHUNK;
use crate::physics::contact::ContactStore;
use crate::world::{Mass, Particle, PeriodicBox, Position, SimClock, Threads, Velocity};

const CHUNK: usize = ROW_CHUNK * 4;

/// System (after the drift): advances a shearing box's offset, δ += γ̇ L_g Δt, and, under a
/// pressure servo, changes its extent by ΔL = (dL_g/dt) Δt about the centre c_g, mapping every
/// position affinely, x_g ← c_g + (x_g − c_g) (L + ΔL)/L. A sphere n rows up the gradient
/// axis stays n rows up, and its velocity gains n γ̇ ΔL along the flow, so that it keeps
/// moving at its image's velocity plus n U as U = γ̇ L_g changes. A box that does not shear is
/// left alone.
pub fn slide_images(
    periodic: Option<ResMut<PeriodicBox>>,
    mut particles: Query<(&mut Position, &mut Velocity), With<Particle>>,
    clock: Res<SimClock>,
    threads: Res<Threads>,
) {
    let Some(mut periodic) = periodic else { return };
    let Some(shear) = periodic.shear else { return };
    periodic.advance_offset(clock.dt);
    let speed = shear.servo.map_or(0.0, |s| s.speed);
    if speed == 0.0 {
        return;
    }
    let g = shear.gradient;
    let (lo, hi) = (periodic.lo[g], periodic.hi[g]);
    let (l, c) = (hi - lo, 0.5 * (lo + hi));
    let dl = speed * clock.dt;
    let scale = (l + dl) / l;
    let kick = DVec3::AXES[shear.flow] * (shear.rate * dl);
    let box_before = *periodic;
    if let Ok(iter) = particles.contiguous_iter_mut() {
        for (mut x, mut v) in iter {
            let (x, v) = (x.bypass_change_detection(), v.bypass_change_detection());
            threads.0.install(|| {
                x.par_chunks_mut(CHUNK)
                    .zip(v.par_chunks_mut(CHUNK))
                    .for_each(|(x, v)| {
                        for (x, v) in x.iter_mut().zip(v) {
                            let n = box_before.shear_row(x.0);
                            x.0[g] = c + (x.0[g] - c) * scale;
                            v.0 += n * kick;
                        }
                    });
            });
        }
    }
    periodic.lo[g] = c - 0.5 * (l + dl);
    periodic.hi[g] = c + 0.5 * (l + dl);
}

/// The stress of a shearing box, Pa: its contact and kinetic parts of σ_gg and of
/// τ = −σ_fg (compression positive; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BoxStress {
    /// The contacts' σ_gg.
    pub contact_normal: f64,
    /// The contacts' τ.
    pub contact_shear: f64,
    /// The velocity fluctuations' σ_gg.
    pub kinetic_normal: f64,
    /// The velocity fluctuations' τ.
    pub kinetic_shear: f64,
}

impl BoxStress {
    /// σ_gg, contacts and fluctuations.
    pub fn normal(&self) -> f64 {
        self.contact_normal + self.kinetic_normal
    }

    /// τ, contacts and fluctuations.
    pub fn shear(&self) -> f64 {
        self.contact_shear + self.kinetic_shear
    }
}

/// The stress a shearing box measures, from the recorded pair forces of the step (the
/// contact part is zero where they were not recorded), the positions, velocities and masses
/// (rows in the order the contact lists index), and the box (see the module docs); None
/// unless the box shears. Sums in fixed chunks, added in chunk order, so the bits are the
/// same on any thread count.
pub fn box_stress(
    p: &PeriodicBox,
    pairs: &ContactStore,
    (pos, vel, mass): (&[Position], &[Velocity], &[Mass]),
    threads: &rayon::ThreadPool,
) -> Option<BoxStress> {
    let shear = p.shear?;
    let (g, f) = (shear.gradient, shear.flow);
    let volume = p.length().x * p.length().y * p.length().z;
    let recorded = pairs.force.len() == pairs.len() && pairs.is_built_for(pos.len());
    let c = 0.5 * (p.lo[g] + p.hi[g]);
    let lg = p.length()[g];
    let inv_lg = 1.0 / lg;
    let row_u = shear.rate * lg;
    let (contact, kinetic) = threads.install(|| {
        let contact: Vec<(f64, f64)> = if recorded {
            (0..pairs.len().div_ceil(CHUNK))
                .into_par_iter()
                .map(|k| {
                    let mut s = (0.0, 0.0);
                    for k in k * CHUNK..((k + 1) * CHUNK).min(pairs.len()) {
                        if !pairs.touching[k] {
                            continue;
                        }
                        let (i, j) = (pairs.i[k] as usize, pairs.j[k] as usize);
                        // The branch's gradient component, (x_i − x_j)_g at the nearest image
                        // (the flow's offset does not enter it).
                        let d = pos[i].0[g] - pos[j].0[g];
                        let bg = d - lg * (d * inv_lg).round();
                        let force = pairs.force[k];
                        s.0 += force[g] * bg;
                        s.1 += force[f] * bg;
                    }
                    s
                })
                .collect()
        } else {
            Vec::new()
        };
        // Σ m, Σ m v_g, Σ m v_g², Σ m v'_f v_g, Σ m v'_f: the means are taken out after.
        let kinetic: Vec<[f64; 5]> = pos
            .par_chunks(CHUNK)
            .zip(vel.par_chunks(CHUNK))
            .zip(mass.par_chunks(CHUNK))
            .map(|((x, v), m)| {
                let mut s = [0.0; 5];
                for ((x, v), m) in x.iter().zip(v).zip(m) {
                    // The row n of the sphere, its image's height and velocity along the
                    // flow (as `wrap` and `wrap_velocity`, without the other axes' wraps).
                    let n = ((x.0[g] - p.lo[g]) * inv_lg).floor();
                    let wg = x.0[g] - n * lg;
                    let u = v.0;
                    let vf = u[f] - n * row_u - shear.rate * (wg - c);
                    s[0] += m.0;
                    s[1] += m.0 * u[g];
                    s[2] += m.0 * u[g] * u[g];
                    s[3] += m.0 * vf * u[g];
                    s[4] += m.0 * vf;
                }
                s
            })
            .collect();
        (contact, kinetic)
    });
    let (mut sg, mut sf) = (0.0, 0.0);
    for (a, b) in contact {
        sg += a;
        sf += b;
    }
    let mut k = [0.0; 5];
    for s in kinetic {
        for (a, b) in k.iter_mut().zip(s) {
            *a += b;
        }
    }
    let mean_g = if k[0] > 0.0 { k[1] / k[0] } else { 0.0 };
    let kin_gg = k[2] - k[0] * mean_g * mean_g;
    // Σ m v'_f (v_g − mean) = Σ m v'_f v_g − mean Σ m v'_f.
    let kin_fg = k[3] - mean_g * k[4];
    Some(BoxStress {
        contact_normal: sg / volume,
        contact_shear: -sf / volume,
        kinetic_normal: kin_gg / volume,
        kinetic_shear: -kin_fg / volume,
    })
}

/// System (after the second half-kick): measures a shearing box's stress ([`box_stress`])
/// into [`Shear`](crate::world::Shear), and sets a pressure servo's next speed from it. The
/// contact stage records the pair forces at every step of a shearing box.
pub fn measure_shear_stress(
    periodic: Option<ResMut<PeriodicBox>>,
    pairs: Res<ContactStore>,
    particles: Query<(&Position, &Velocity, &Mass), With<Particle>>,
    threads: Res<Threads>,
) {
    let Some(mut periodic) = periodic else { return };
    if periodic.shear.is_none() {
        return;
    }
    let Ok(mut chunks) = particles.contiguous_iter() else {
        return;
    };
    let Some((x, v, m)) = chunks.next() else {
        return;
    };
    let Some(stress) = box_stress(&periodic, &pairs, (x, v, m), &threads.0) else {
        return;
    };
    let (normal, shear) = (stress.normal(), stress.shear());
    let Some(s) = periodic.shear.as_mut() else {
        return;
    };
    s.normal_stress = normal;
    s.shear_stress = shear;
    if let Some(servo) = s.servo.as_mut() {
        servo.speed = servo.speed_for(normal);
    }
}
