//! The explicit stability of whole spheres. A sphere's contacts act in parallel on its three
//! translations and three rotations, so a time step that each contact mode passes alone can
//! still be too long for a sphere with several stiff contacts. Reads the touching pairs and
//! wall contacts, positions, radii, masses, inertias, materials and walls; writes nothing.
//!
//! For velocity Verlet (the central-difference scheme) on M q̈ + C q̇ + K q = 0 the step is
//! stable when every eigenvalue λ of
//!
//! ```text
//! A = M^-1/2 (Δt² K + 2 Δt C) M^-1/2
//! ```
//!
//! stays below 4 (for one damped oscillator this is Δt < (2/ω₀)(√(1 + ζ²) − ζ); Belytschko,
//! Liu and Moran, *Nonlinear Finite Elements for Continua and Structures*, §6.3). Here the
//! matrices are a sphere's own 6 × 6 block, q = (u, θ), M = diag(m, m, m, I, I, I), summed
//! over its sticking contacts with the partners held fixed. Each contact adds
//! k_n J_nᵀJ_n + k_t J_tᵀJ_t + k_r J_rᵀJ_r to K (and the same with γ to C), with n the unit
//! normal towards the partner, a = R − δ/2 the contact arm, a_r the rolling arm and
//! \[n\]× the cross-product matrix:
//!
//! ```text
//! J_n = [nᵀ, 0]        J_t = [I − n nᵀ, −a [n]×]        J_r = [0, −a_r [n]×]
//! ```
//!
//! the normal, sliding and rolling displacements of the contact point (the kinematics of
//! [`evaluate`](crate::physics::contact::evaluate)). A sliding mode counts only where its
//! friction coefficient is non-zero (the law exerts no force otherwise). With MercuryDPM's
//! ratios every γ/k equals β = γ_n/k, C = β K, and the limit has the closed form
//! Δt < √(β² + 4/λ_K) − β with λ_K = λ_max(M^-1/2 K M^-1/2) ([`closed_form_limit`]).
//!
//! Holding partners fixed is the sphere's local view: for two equal free spheres the relative
//! mode is twice as stiff. The single-mode check of
//! [`ContactParams::stability_limit`](crate::world::ContactParams::stability_limit) covers
//! that case, so the two checks are complementary.
//!
//! This file holds the block and its eigenvalue; `check.rs` the check over a packing;
//! the worst cases of a run before its packing exists are [`worst_cases`].

// 6 × 6 matrix code reads best as index loops.
#![allow(clippy::needless_range_loop)]

mod check;
#[cfg(test)]
mod tests;

pub use check::{
    Particles, Site, SphereInput, StabilityCheck, WorstSphere, check, check_world, sphere_inputs,
};

use glam::DVec3;

use crate::world::ContactParams;

/// The eigenvalue bound of a stable step.
pub const LIMIT: f64 = 4.0;

type Mat6 = [[f64; 6]; 6];

/// A sphere's 6 × 6 contact stiffness K and damping C over (u, θ), partners held fixed. Units:
/// N/m in the translation block, N in the coupling blocks, N m in the rotation block (and
/// N s/m, N s, N m s for C).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SphereBlock {
    k: Mat6,
    c: Mat6,
    /// Contacts added.
    pub contacts: usize,
}

/// Adds one contact's k_n J_nᵀJ_n + k_t J_tᵀJ_t + k_r J_rᵀJ_r to `m` (or the same with the
/// dampings), in closed form: with P = I − n nᵀ and S = \[n\]×,
/// J_nᵀJ_n = [[n nᵀ, 0], [0, 0]], J_tᵀJ_t = [[P, −a S], [a S, a² P]] and
/// J_rᵀJ_r = [[0, 0], [0, a_r² P]] (S P = P S = S, Sᵀ = −S, SᵀS = P).
/// `twist` is k_o R*², the twist spring's stiffness about n (N m/rad).
#[allow(clippy::too_many_arguments)]
fn add_modes(
    m: &mut Mat6,
    n: [f64; 3],
    arm: f64,
    rolling_arm: f64,
    kn: f64,
    kt: f64,
    kr: f64,
    twist: f64,
) {
    let skew = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]];
    let rot = kt * arm * arm + kr * rolling_arm * rolling_arm;
    for r in 0..3 {
        for c in 0..3 {
            let nn = n[r] * n[c];
            let p = if r == c { 1.0 } else { 0.0 } - nn;
            m[r][c] += kn * nn + kt * p;
            m[r][c + 3] -= kt * arm * skew[r][c];
            m[r + 3][c] += kt * arm * skew[r][c];
            m[r + 3][c + 3] += rot * p + twist * nn;
        }
    }
}

/// Where a contact stands, for the laws whose stiffness depends on it (Hertz, Mindlin): its
/// overlap δ (m), effective radius R* (m) and effective mass m* (kg). The linear laws ignore
/// it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct At {
    /// δ, m.
    pub overlap: f64,
    /// R*, m.
    pub effective_radius: f64,
    /// m*, kg.
    pub effective_mass: f64,
}

impl At {
    /// A contact whose stiffness does not depend on where it stands (the linear laws).
    pub const LINEAR: Self = Self {
        overlap: 0.0,
        effective_radius: 0.0,
        effective_mass: 0.0,
    };
}

impl SphereBlock {
    /// Adds one sticking contact with unit normal `n` (towards the partner), contact arm
    /// `arm` = R − δ/2 (m), rolling arm `rolling_arm` (m) and constants `p`, with the tangent
    /// stiffnesses and dashpots of the contact standing `at`
    /// ([`ContactParams::stiffness_at`], [`ContactParams::damping_at`]).
    pub fn add(&mut self, n: DVec3, arm: f64, rolling_arm: f64, p: &ContactParams, at: At) {
        // A sliding or rolling spring exerts nothing without its friction coefficient.
        let on = |mu: f64, x: f64| if mu > 0.0 { x } else { 0.0 };
        let (mt, mr, mo) = (p.sliding_friction, p.rolling_friction, p.twisting_friction);
        let n = n.to_array();
        let [kn, kt, kr, ko] = p.stiffness_at(at.overlap, at.effective_radius);
        let [gn, gt, gr, go] = p.damping_at(at.overlap, at.effective_radius, at.effective_mass);
        // The twist acts on the arm R* (given by `at`, or by the rolling arm's convention
        // for the linear laws, whose `at` is empty).
        let r_star = if at.effective_radius > 0.0 {
            at.effective_radius
        } else {
            rolling_arm / p.rolling_arm.arm(1.0)
        };
        let springs = (kn, kt, kr, ko * r_star * r_star);
        let dashpots = (gn, gt, gr, go * r_star * r_star);
        for (m, (normal, sliding, rolling, twist)) in
            [(&mut self.k, springs), (&mut self.c, dashpots)]
        {
            let (sliding, rolling, twist) = (on(mt, sliding), on(mr, rolling), on(mo, twist));
            add_modes(m, n, arm, rolling_arm, normal, sliding, rolling, twist);
        }
        self.contacts += 1;
    }

    /// A = M^-1/2 (Δt² K + 2 Δt C) M^-1/2 for mass `mass` (kg), moment of inertia `inertia`
    /// (kg m²) and step `dt` (s); dimensionless.
    fn scaled(&self, mass: f64, inertia: f64, dt: f64) -> Mat6 {
        let s = |a: usize| if a < 3 { mass } else { inertia }.sqrt().recip();
        let mut a = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in 0..6 {
                a[r][c] = s(r) * (dt * dt * self.k[r][c] + 2.0 * dt * self.c[r][c]) * s(c);
            }
        }
        a
    }

    /// The largest eigenvalue of A (see the module docs): the step is stable below
    /// [`LIMIT`].
    pub fn lambda(&self, mass: f64, inertia: f64, dt: f64) -> f64 {
        largest_eigenvalue(self.scaled(mass, inertia, dt))
    }

    /// Whether the step `dt` passes, without the eigenvalue when Gershgorin's bound already
    /// does.
    pub fn passes(&self, mass: f64, inertia: f64, dt: f64) -> bool {
        let a = self.scaled(mass, inertia, dt);
        gershgorin(&a) < LIMIT || largest_eigenvalue(a) < LIMIT
    }

    /// The longest stable step for this sphere, s (bisection on λ(Δt) = 4, which rises
    /// monotonically with Δt); infinite without contacts.
    pub fn limit(&self, mass: f64, inertia: f64) -> f64 {
        if self.contacts == 0 {
            return f64::INFINITY;
        }
        let (mut lo, mut hi) = (0.0, 1e-9);
        while self.lambda(mass, inertia, hi) < LIMIT {
            lo = hi;
            hi *= 2.0;
            if hi > 1e3 {
                return f64::INFINITY;
            }
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.lambda(mass, inertia, mid) < LIMIT {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// The largest eigenvalue of a symmetric 6 × 6 matrix (cyclic Jacobi rotations until the
/// off-diagonal part is below 1e-15 of the whole).
fn largest_eigenvalue(mut a: Mat6) -> f64 {
    let norm: f64 = a.iter().flatten().map(|x| x * x).sum();
    if norm == 0.0 {
        return 0.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..6)
            .flat_map(|p| (0..6).filter(move |&q| q != p).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        if off <= 1e-30 * norm {
            break;
        }
        for p in 0..5 {
            for q in p + 1..6 {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = (t * t + 1.0).sqrt().recip();
                let s = t * c;
                for k in 0..6 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..6 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..6).map(|i| a[i][i]).fold(f64::NEG_INFINITY, f64::max)
}

/// The closed-form limit when C = β K (MercuryDPM's ratios): Δt < √(β² + 4/λ_K) − β, with
/// `beta` = γ_n/k (s) and `lambda_k` = λ_max(M^-1/2 K M^-1/2) (s⁻²).
pub fn closed_form_limit(beta: f64, lambda_k: f64) -> f64 {
    (beta * beta + LIMIT / lambda_k).sqrt() - beta
}

/// Gershgorin's bound on the eigenvalues of a symmetric matrix: the largest absolute row sum
/// (never below λ_max).
fn gershgorin(a: &Mat6) -> f64 {
    a.iter()
        .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The fixed configurations a run is checked on before a packing exists: a sphere in a
/// three-wall corner (floor and two side walls) with two neighbours, and a bulk sphere with
/// the twelve neighbours of close packing. `sphere` and `wall` are the sphere–sphere and
/// sphere–wall constants, `radius` (m) the sphere's, contacts at zero overlap. Every spring
/// with a stiffness counts, whatever its friction coefficient now: a later stage may switch
/// friction on (the paper pours without it).
pub fn worst_cases(
    sphere: &ContactParams,
    wall: &ContactParams,
    radius: f64,
    mass: f64,
    overlap_fraction: f64,
) -> [(&'static str, SphereBlock); 2] {
    let sticking = |p: &ContactParams| ContactParams {
        sliding_friction: if p.tangential_stiffness > 0.0 {
            1.0
        } else {
            0.0
        },
        // A rolling spring sticks at μ_r = 1; epsd2's stiffness is set by its own μ_r.
        rolling_friction: match p.model.rolling {
            crate::world::RollingLaw::Epsd2 => p.rolling_friction,
            _ if p.rolling_stiffness > 0.0 => 1.0,
            _ => 0.0,
        },
        ..*p
    };
    let (sphere, wall) = (&sticking(sphere), &sticking(wall));
    let sphere_arm = sphere.rolling_arm.arm(0.5 * radius);
    let wall_arm = wall.rolling_arm.arm(radius);
    // Nonlinear laws at the deepest overlap the guard lets through.
    let against_wall = At {
        overlap: overlap_fraction * radius,
        effective_radius: radius,
        effective_mass: mass,
    };
    let against_sphere = At {
        overlap: overlap_fraction * radius,
        effective_radius: 0.5 * radius,
        effective_mass: 0.5 * mass,
    };
    let mut corner = SphereBlock::default();
    for n in [DVec3::NEG_Z, DVec3::NEG_X, DVec3::NEG_Y] {
        corner.add(n, radius, wall_arm, wall, against_wall);
    }
    for n in [DVec3::X, DVec3::Y] {
        corner.add(n, radius, sphere_arm, sphere, against_sphere);
    }
    let mut bulk = SphereBlock::default();
    for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        for n in [
            DVec3::new(a, b, 0.0),
            DVec3::new(a, 0.0, b),
            DVec3::new(0.0, a, b),
        ] {
            bulk.add(n.normalize(), radius, sphere_arm, sphere, against_sphere);
        }
    }
    [
        ("a corner sphere with two neighbours", corner),
        ("a bulk sphere with twelve neighbours", bulk),
    ]
}
