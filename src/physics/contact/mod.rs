//! Contact stage: geometry of a touching pair, the contact law (normal + tangential + rolling
//! + twisting + cohesion parts, one file per law, chosen per pair by [`ContactModel`](crate::world::ContactModel)), and the pair-keyed [`ContactStore`] that keeps each contact's history.
//!
//! Reads positions, velocities and angular velocities; writes per-contact forces and history.
//! A wall is a partner of infinite mass and infinite radius, so particle–particle and
//! particle–wall contacts go through the same [`evaluate`].

pub mod batch;
pub mod branches;
pub mod cohesion_jkr;
pub mod cohesion_linear_adhesive;
pub mod cohesion_sjkr;
pub mod hertz;
pub mod kernel;
pub mod linear_spring_dashpot;
pub mod mesh_wall;
pub mod mindlin;
pub mod own_part;
pub mod rolling_resistance;
pub mod store;
pub mod tangential_spring;
pub mod twisting_sds;

pub use hertz::HertzParams;
pub use linear_spring_dashpot::NormalParams;
pub use mindlin::MindlinParams;
pub use rolling_resistance::RollingParams;
use tangential_spring::SlipReset;
pub use tangential_spring::TangentialParams;
pub use twisting_sds::TwistingParams;

use glam::DVec3;

use crate::world::contact_part::PartKind;
use crate::world::{
    CohesionLaw, ContactParams, NormalLaw, RollingLaw, TangentialLaw, TwistingLaw, Wall,
};

pub use batch::{ContactKernel, Isa};
pub use store::{
    BLOCK_ROWS, ContactRecord, ContactState, ContactStore, ForceRecording, WallContactStore,
    WallLoad,
};

/// Geometry and kinematics of one touching pair (i, j), or of particle i and a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Unit normal n from i's centre towards j (into the wall for a wall contact).
    pub normal: DVec3,
    /// Overlap δ > 0, m.
    pub overlap: f64,
    /// Distance from i's centre to the contact point, m: R_i − δ/2, the middle of the overlap
    /// (MercuryDPM's contact point, against a sphere and against a wall alike).
    pub arm_i: f64,
    /// Distance from j's centre to the contact point, m: R_j − δ/2 (0 for a wall: unused).
    pub arm_j: f64,
    /// R_eff = R_i R_j/(R_i + R_j) (R_i against a wall), m.
    pub effective_radius: f64,
    /// R_i, m.
    pub radius_i: f64,
    /// R_j, m (infinite for a wall).
    pub radius_j: f64,
    /// v_i − v_j, m/s.
    pub relative_velocity: DVec3,
    /// ω_i, rad/s.
    pub angular_i: DVec3,
    /// ω_j, rad/s (zero for a wall).
    pub angular_j: DVec3,
    /// m* = m_i m_j/(m_i + m_j) (m_i against a wall), kg: read only by the laws whose
    /// damping scales with the mass (Hertz, Mindlin). NaN until set with
    /// [`with_mass`](Self::with_mass), so that a law that needs it and was not given it
    /// fails the finite-state check instead of running undamped.
    pub effective_mass: f64,
}

/// What a contact does to its two partners in one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForces {
    /// Force on i, N (j gets −force).
    pub force: DVec3,
    /// Torque on i about its centre, N m.
    pub torque_i: DVec3,
    /// Torque on j about its centre, N m.
    pub torque_j: DVec3,
    /// Signed normal force f_n, N (> 0 repulsive).
    pub normal_force: f64,
    /// |F_t|², N² (squared: the hot loop does not take the root; observables do).
    pub tangential_force_sq: f64,
}

impl ContactGeometry {
    /// Geometry of spheres i and j, or `None` if they do not overlap. `r_eff` is
    /// R_i R_j/(R_i + R_j) (see [`effective_radius`]; the neighbour list stores it per pair so
    /// that the hot loop does not divide).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn spheres(
        xi: DVec3,
        xj: DVec3,
        ri: f64,
        rj: f64,
        r_eff: f64,
        vi: DVec3,
        vj: DVec3,
        wi: DVec3,
        wj: DVec3,
    ) -> Option<Self> {
        Self::separated(xj - xi, ri, rj, r_eff, vi, vj, wi, wj)
    }

    /// As [`spheres`](Self::spheres), from the separation d = x_j − x_i (m) itself (in a
    /// periodic box, the nearest image's).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn separated(
        d: DVec3,
        ri: f64,
        rj: f64,
        r_eff: f64,
        vi: DVec3,
        vj: DVec3,
        wi: DVec3,
        wj: DVec3,
    ) -> Option<Self> {
        Self::separated_within(d, ri, rj, r_eff, vi, vj, wi, wj, 0.0)
    }

    /// As [`separated`](Self::separated), for a pair that still interacts up to `reach` (m,
    /// ≥ 0) beyond contact: the overlap δ may then be negative, down to −reach.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn separated_within(
        d: DVec3,
        ri: f64,
        rj: f64,
        r_eff: f64,
        vi: DVec3,
        vj: DVec3,
        wi: DVec3,
        wj: DVec3,
        reach: f64,
    ) -> Option<Self> {
        let dist_sq = d.length_squared();
        let sum = ri + rj;
        let limit = sum + reach;
        if dist_sq >= limit * limit {
            return None;
        }
        let dist = dist_sq.sqrt();
        let normal = d * (1.0 / dist);
        let overlap = sum - dist;
        Some(Self {
            normal,
            overlap,
            arm_i: ri - 0.5 * overlap,
            arm_j: rj - 0.5 * overlap,
            effective_radius: r_eff,
            radius_i: ri,
            radius_j: rj,
            relative_velocity: vi - vj,
            angular_i: wi,
            angular_j: wj,
            effective_mass: f64::NAN,
        })
    }

    /// The same geometry with the pair's effective mass m* (kg).
    #[inline(always)]
    pub fn with_mass(mut self, effective_mass: f64) -> Self {
        self.effective_mass = effective_mass;
        self
    }

    /// Geometry of sphere i (centre `x`, radius `r`) against `wall`, or `None` if apart. The
    /// wall is the partner j with infinite radius and mass, along the normal through the point
    /// of its surface nearest the centre ([`Wall::nearest`]). The contact point q lies in the
    /// middle of the overlap, R − δ/2 from the centre, where MercuryDPM puts it for a wall as
    /// for a pair. A moving wall enters through its surface velocity at q (v_i − v_w(q) is the relative
    /// velocity) and its spin ω_w (the rolling spring sees ω_i − ω_w).
    #[inline(always)]
    pub fn sphere_wall(wall: &Wall, x: DVec3, r: f64, v: DVec3, w: DVec3) -> Option<Self> {
        Self::sphere_wall_within(wall, x, r, v, w, 0.0)
    }

    /// As [`sphere_wall`](Self::sphere_wall), for a contact that still acts up to `reach` (m,
    /// ≥ 0) beyond the surface (δ down to −reach).
    #[inline(always)]
    pub fn sphere_wall_within(
        wall: &Wall,
        x: DVec3,
        r: f64,
        v: DVec3,
        w: DVec3,
        reach: f64,
    ) -> Option<Self> {
        let (dist, outward) = wall.nearest(x);
        Self::sphere_surface(wall, dist, outward, x, r, v, w, reach)
    }

    /// As [`sphere_wall_within`](Self::sphere_wall_within), with the gap `dist` (m) and the
    /// unit vector `outward` from the wall's nearest surface point towards the centre given
    /// (a mesh wall's triangle supplies them).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn sphere_surface(
        wall: &Wall,
        dist: f64,
        outward: DVec3,
        x: DVec3,
        r: f64,
        v: DVec3,
        w: DVec3,
        reach: f64,
    ) -> Option<Self> {
        if dist >= r + reach {
            return None;
        }
        let overlap = r - dist;
        let arm = r - 0.5 * overlap;
        let relative_velocity = if wall.moves() {
            v - wall.surface_velocity(x - arm * outward)
        } else {
            v
        };
        Some(Self {
            normal: -outward,
            overlap,
            arm_i: arm,
            arm_j: 0.0,
            effective_radius: r,
            radius_i: r,
            radius_j: f64::INFINITY,
            relative_velocity,
            angular_i: w,
            angular_j: wall.angular_velocity,
            effective_mass: f64::NAN,
        })
    }
}

/// How far beyond contact (m, ≥ 0) a pair of constants `p` and effective radius `r_eff` (m)
/// still interacts: the JKR neck's −δ_c once the contact has formed (`formed`: it touched at
/// the last step), the adhesive's range f_a/k_a always; 0 for the other laws.
#[inline]
pub fn reach(p: &ContactParams, r_eff: f64, formed: bool) -> f64 {
    match p.model.cohesion {
        CohesionLaw::Jkr if formed => {
            -cohesion_jkr::break_overlap(r_eff, p.contact_modulus, p.surface_energy)
        }
        CohesionLaw::LinearAdhesive => {
            cohesion_linear_adhesive::range(p.adhesion_force, p.adhesion_stiffness)
        }
        _ => 0.0,
    }
}

/// R_eff = R_i R_j/(R_i + R_j), m.
#[inline]
pub fn effective_radius(ri: f64, rj: f64) -> f64 {
    ri * rj / (ri + rj)
}

/// The contact law of the pair, one step, part by part as `p.model` says. The paper's
/// (protocol §1, MercuryDPM conventions):
/// [`normal_force`](linear_spring_dashpot::normal_force) f_n = kδ + γ_n v_n along −n on i;
/// [`tangential_force`](tangential_spring::tangential_force) from the history spring ξ_t with
/// |F_t| ≤ μ_p |f_n| at the contact point; [`rolling_torque`](rolling_resistance::rolling_torque)
/// from the rolling spring ξ_r with |F_r| ≤ μ_r |f_n|. Hertz
/// ([`hertz::normal_force`]) and Mindlin ([`mindlin::spring_at`], on the same history spring)
/// replace the normal and tangential parts; rolling `none` exerts no torque and keeps ξ_r = 0;
/// rolling `epsd2` is [`rolling_resistance::epsd2_torque`]; twisting `sds` adds
/// [`twisting_sds::twisting_torque`] (k_o = κ_k k_n(δ), γ_o = κ_γ γ_n(δ)); cohesion `sjkr` subtracts
/// [`cohesion_sjkr::cohesive_force`] from the normal force after the caps; a part of one's
/// own ([`own_part::evaluate`]) adds its torque and subtracts its pull after them too.
///
/// The contact point moves with velocity v_ij = v_i − v_j + (a_i ω_i + a_j ω_j) × n relative to
/// j; v_n = v_ij·n, v_t = v_ij − v_n n. Torques: a_i n × F_t on i, a_j n × F_t on j, plus ±M_r.
/// `tangential`, `rolling` and `twist` are the contact's history springs, m (`twist` is
/// untouched, and may be a scratch value, unless the twisting part is `sds`); `dt` is Δt, s.
#[inline(always)]
pub fn evaluate(
    g: &ContactGeometry,
    p: &ContactParams,
    tangential: &mut DVec3,
    rolling: &mut DVec3,
    twist: &mut f64,
    dt: f64,
) -> ContactForces {
    let n = g.normal;
    let v_contact = g.relative_velocity + (g.arm_i * g.angular_i + g.arm_j * g.angular_j).cross(n);
    let v_n = v_contact.dot(n);
    if p.model.cohesion == CohesionLaw::LinearAdhesive && g.overlap <= 0.0 {
        // Within the adhesive's range but not touching: only the pull (the springs open).
        return adhesive_only(g, p, tangential, rolling, twist);
    }
    // JKR: the contact radius of the stable branch (the kernel keeps the contact only down
    // to δ_c, where it exists), its force, and the Coulomb limits on |f_n + 2 F_c|.
    let jkr = if p.model.cohesion == CohesionLaw::Jkr {
        let (r, e, w) = (g.effective_radius, p.contact_modulus, p.surface_energy);
        let Some(a) = cohesion_jkr::contact_radius(g.overlap, r, e, w) else {
            return adhesive_only(g, p, tangential, rolling, twist);
        };
        Some((a, cohesion_jkr::pull_off_force(r, w)))
    } else {
        None
    };
    let f_n = match (p.model.normal, jkr) {
        (_, Some((a, _))) => {
            let (r, e, w) = (g.effective_radius, p.contact_modulus, p.surface_energy);
            let elastic = cohesion_jkr::normal_force(a, r, e, w);
            elastic + p.hertz_damping * (g.effective_mass * 2.0 * e * a).sqrt() * v_n
        }
        _ => match p.model.normal {
            NormalLaw::Linear => {
                linear_spring_dashpot::normal_force(&NormalParams::of(p), g.overlap, v_n)
            }
            NormalLaw::Hertz => hertz::normal_force(
                &HertzParams::of(p),
                g.overlap,
                g.effective_radius,
                g.effective_mass,
                v_n,
            ),
        },
    };
    if p.clip_normal_force && f_n == 0.0 {
        // Clipped to zero (the dashpot pulls harder than the spring pushes): no force at all,
        // and the history springs are left as they were, as MercuryDPM does, rather than
        // being cut back to a zero cap.
        return ContactForces {
            force: DVec3::ZERO,
            torque_i: DVec3::ZERO,
            torque_j: DVec3::ZERO,
            normal_force: 0.0,
            tangential_force_sq: 0.0,
        };
    }
    // The Coulomb limits: |f_n|, or |f_n + 2 F_c| with JKR (Thornton & Yin, *Powder
    // Technol.* 65, 153 (1991); LAMMPS's `Fncrit`), so that a neck resists sliding at zero
    // load.
    let f_abs = match jkr {
        None => f_n.abs(),
        Some((_, f_c)) => (f_n + 2.0 * f_c).abs(),
    };
    let v_t = v_contact - v_n * n;
    let spring = match (p.model.tangential, jkr) {
        (TangentialLaw::Linear, _) => TangentialParams::of(p),
        (TangentialLaw::Mindlin, Some((a, _))) => {
            mindlin::spring_of_radius(&MindlinParams::of(p), a, g.effective_mass)
        }
        (TangentialLaw::Mindlin, None) => mindlin::spring_at(
            &MindlinParams::of(p),
            g.overlap,
            g.effective_radius,
            g.effective_mass,
        ),
    };
    // A stiffness that follows the overlap (Mindlin) never keeps a spring that pushes along
    // the slip (see `SlipReset`); the constant spring, the paper's, keeps the dashpot's share.
    let reset = match p.model.tangential {
        TangentialLaw::Linear => SlipReset::SpringAndDashpot,
        TangentialLaw::Mindlin => SlipReset::NeverAlongTheSlip,
    };
    let f_t = tangential_spring::tangential_force(tangential, n, v_t, &spring, f_abs, dt, reset);
    // The contact's radius: Hertz's √(R* δ), or JKR's own (finite in the neck, δ < 0), for
    // the springs that follow k_n under Hertz.
    let a = match jkr {
        Some((a, _)) => a,
        None => (g.effective_radius * g.overlap.max(0.0)).sqrt(),
    };
    // The rolling and twist springs follow k_n(δ) under Hertz: their caps, like Mindlin's,
    // never leave them pushing along the motion (see `SlipReset`).
    let varying = match p.model.normal {
        NormalLaw::Linear => SlipReset::SpringAndDashpot,
        NormalLaw::Hertz => SlipReset::NeverAlongTheSlip,
    };
    let m_r = match p.model.rolling {
        RollingLaw::Spring => {
            // The linear law's spring is constant; under Hertz it is κ_r k_n(a), κ_γr γ_n(a).
            let spring = match p.model.normal {
                NormalLaw::Linear => RollingParams::of(p),
                NormalLaw::Hertz => RollingParams {
                    stiffness: p.stiffness_of_radius(a, g.effective_radius)[2],
                    damping: p.damping_of_radius(a, g.effective_radius, g.effective_mass)[2],
                    ..RollingParams::of(p)
                },
            };
            rolling_resistance::rolling_torque(
                rolling,
                n,
                g.angular_i - g.angular_j,
                g.effective_radius,
                &spring,
                f_abs,
                dt,
                varying,
            )
        }
        RollingLaw::None => {
            // (A rolling part of one's own keeps its history in this slot.)
            if p.model.own_kind() != Some(PartKind::Rolling) {
                *rolling = DVec3::ZERO;
            }
            DVec3::ZERO
        }
        RollingLaw::Epsd2 => rolling_resistance::epsd2_torque(
            rolling,
            n,
            g.angular_i - g.angular_j,
            g.effective_radius,
            p.rolling_friction,
            p.secant_of_radius(a),
            f_abs,
            dt,
        ),
    };
    let m_r = match p.model.twisting {
        TwistingLaw::None => m_r,
        TwistingLaw::Sds => {
            let [.., ko] = p.stiffness_of_radius(a, g.effective_radius);
            let [.., go] = p.damping_of_radius(a, g.effective_radius, g.effective_mass);
            let twisting = TwistingParams {
                stiffness: ko,
                damping: go,
                friction: p.twisting_friction,
            };
            m_r + twisting_sds::twisting_torque(
                twist,
                n,
                g.angular_i - g.angular_j,
                g.effective_radius,
                &twisting,
                f_abs,
                dt,
                varying,
            )
        }
    };
    // A part of one's own: a torque, a pull, or both.
    let (m_r, own_pull) = match p.model.own {
        None => (m_r, None),
        Some(_) => {
            let out = own_part::evaluate(g, p, v_contact, f_n, a, rolling, twist, dt);
            (m_r + out.torque, Some(out.pull))
        }
    };
    let n_cross_ft = n.cross(f_t);
    // Cohesion pulls along the normal; the caps above used the normal law's |f_n|.
    let f_n = match p.model.cohesion {
        // JKR's pull is in its force already.
        CohesionLaw::None | CohesionLaw::Jkr => f_n,
        CohesionLaw::Sjkr => {
            let area = cohesion_sjkr::contact_area(g.radius_i, g.radius_j, g.overlap);
            f_n - cohesion_sjkr::cohesive_force(p.cohesion_energy_density, area)
        }
        CohesionLaw::LinearAdhesive => {
            f_n - cohesion_linear_adhesive::adhesive_force(
                g.overlap,
                p.adhesion_force,
                p.adhesion_stiffness,
            )
        }
    };
    let f_n = match own_pull {
        None => f_n,
        Some(pull) => f_n - pull,
    };
    ContactForces {
        force: f_t - f_n * n,
        torque_i: g.arm_i * n_cross_ft + m_r,
        torque_j: g.arm_j * n_cross_ft - m_r,
        normal_force: f_n,
        tangential_force_sq: f_t.length_squared(),
    }
}

/// A pair within reach of its cohesion but not in contact (a linear adhesive's range, or a
/// JKR neck that has just broken): the adhesive pull alone along the normal, and the history
/// springs opened.
#[inline(never)]
fn adhesive_only(
    g: &ContactGeometry,
    p: &ContactParams,
    tangential: &mut DVec3,
    rolling: &mut DVec3,
    twist: &mut f64,
) -> ContactForces {
    *tangential = DVec3::ZERO;
    *rolling = DVec3::ZERO;
    *twist = 0.0;
    let pull = match p.model.cohesion {
        CohesionLaw::LinearAdhesive => cohesion_linear_adhesive::adhesive_force(
            g.overlap,
            p.adhesion_force,
            p.adhesion_stiffness,
        ),
        _ => 0.0,
    };
    ContactForces {
        force: pull * g.normal,
        torque_i: DVec3::ZERO,
        torque_j: DVec3::ZERO,
        normal_force: -pull,
        tangential_force_sq: 0.0,
    }
}

#[cfg(test)]
mod tests;
