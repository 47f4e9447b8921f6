//! Rolling contact law `rolling_resistance`: reads the relative angular velocity and the
//! normal force, updates the rolling spring (contact history), returns the rolling torque.

use glam::DVec3;

use super::tangential_spring::{SlipReset, TangentialParams, tangential_force};
use crate::world::{ContactParams, RollingArm};

/// The constants of this law, from the rolling part of a [`ContactParams`]: the rolling
/// spring k_r, its dashpot γ_r, the cap μ_r and the lever-arm convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingParams {
    /// k_r, N/m.
    pub stiffness: f64,
    /// γ_r, N s/m.
    pub damping: f64,
    /// μ_r.
    pub friction: f64,
    /// Lever arm a as a function of R_eff.
    pub arm: RollingArm,
}

impl RollingParams {
    /// The rolling part of `p`.
    pub fn of(p: &ContactParams) -> Self {
        Self {
            stiffness: p.rolling_stiffness,
            damping: p.rolling_damping,
            friction: p.rolling_friction,
            arm: p.rolling_arm,
        }
    }

    /// The capped spring–dashpot of the rolling displacement, which has the sliding spring's
    /// form.
    pub fn spring(&self) -> TangentialParams {
        TangentialParams {
            stiffness: self.stiffness,
            damping: self.damping,
            friction: self.friction,
        }
    }
}

/// Rolling resistance as a spring–dashpot on the relative rolling displacement with a Coulomb
/// -type cap (protocol §1; MercuryDPM `FrictionInteraction`, after Luding 2008):
///
/// v_r = a (ω_i − ω_j) × n,  ξ_r ← rot(ξ_r) + v_r Δt,  F_r = −k_r ξ_r − γ_r v_r,
/// if |F_r| > μ_r |f_n|: F_r ← μ_r |f_n| F_r/|F_r|, ξ_r ← −(F_r + γ_r v_r)/k_r (see `reset`),
/// torque on i: M_r = a n × F_r, on j: −M_r.
///
/// - a (m): the lever arm `p.arm` of R_eff (`effective_radius`, m): 2 R_eff with MercuryDPM's convention (the default) or R_eff
///   with LAMMPS's `rolling sds`; see [`RollingArm`]. The largest
///   torque is μ_r a |f_n| — the paper's "μ_r R_eff |f_n|" with the MercuryDPM arm is
///   μ_r · 2R_eff · |f_n|;
/// - ξ_r (`spring`, m), k_r, γ_r, μ_r (`p`: N/m, N s/m, –), |f_n| (N), Δt (s).
///
/// The same arm enters v_r and M_r so that the spring stores energy ½ k_r ξ_r² and the
/// dashpot only dissipates (power M_r·(ω_i − ω_j) = F_r·v_r). `reset` is what the cap resets
/// ξ_r to ([`SlipReset`]: never along the rolling where k_r follows the overlap, under
/// Hertz). Returns M_r (torque on i).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rolling_torque(
    spring: &mut DVec3,
    n: DVec3,
    relative_angular_velocity: DVec3,
    effective_radius: f64,
    p: &RollingParams,
    normal_force_abs: f64,
    dt: f64,
    reset: SlipReset,
) -> DVec3 {
    let arm = p.arm.arm(effective_radius);
    // The same capped spring–dashpot as the sliding spring, on the rolling displacement.
    let v_r = arm * relative_angular_velocity.cross(n);
    let f = tangential_force(spring, n, v_r, &p.spring(), normal_force_abs, dt, reset);
    arm * n.cross(f)
}

/// LIGGGHTS's `rolling_friction epsd2` (Iwashita & Oda, *J. Eng. Mech.* 124, 285 (1998);
/// Ai, Chen, Rotter & Ooi, *Powder Technol.* 206, 269 (2011), their model C without the
/// viscous part; Wensrich & Katterfeld 2012):
///
/// M_r ← M_r − k_R Δθ_r,  k_R = 2.25 μ_r² R*² k_n,  |M_r| ≤ μ_r R* |f_n|,
///
/// with Δθ_r = (ω_i − ω_j)_⊥ Δt the relative rolling rotation of the step (its part in the
/// tangent plane) and k_n the normal law's stiffness f_el/δ (k for the linear law,
/// 4/3 E* √(R* δ) for Hertz, as LIGGGHTS takes it). It is the capped spring of
/// [`rolling_torque`] with the arm a = R* (a displacement ξ_r = R* θ_r and a "force"
/// k_r ξ_r with k_r = 2.25 μ_r² k_n, capped at μ_r |f_n|, torque a n × F_r) and no dashpot.
/// The spring holds the accumulated rotation (not LIGGGHTS's accumulated torque), so as
/// k_n changes with δ the torque follows the current stiffness, as Mindlin's force does.
///
/// - `spring` (m): ξ_r, the contact's history; `normal_stiffness` (N/m): k_n;
/// - `friction`: μ_r; `effective_radius` (m): R*; |f_n| (N), Δt (s).
///
/// A sphere held by it on an incline stays at rest below tan θ = μ_r (the torque
/// m g R sin θ of the friction force then stays under the cap μ_r R m g cos θ). Returns the
/// torque on i.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn epsd2_torque(
    spring: &mut DVec3,
    n: DVec3,
    relative_angular_velocity: DVec3,
    effective_radius: f64,
    friction: f64,
    normal_stiffness: f64,
    normal_force_abs: f64,
    dt: f64,
) -> DVec3 {
    let p = RollingParams {
        stiffness: 2.25 * friction * friction * normal_stiffness,
        damping: 0.0,
        friction,
        arm: RollingArm::Lammps,
    };
    rolling_torque(
        spring,
        n,
        relative_angular_velocity,
        effective_radius,
        &p,
        normal_force_abs,
        dt,
        SlipReset::SpringAndDashpot,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The LAMMPS arm a = R_eff, so the tests' R_eff is the arm.
    fn law(stiffness: f64, damping: f64, friction: f64) -> RollingParams {
        RollingParams {
            stiffness,
            damping,
            friction,
            arm: RollingArm::Lammps,
        }
    }

    #[test]
    fn resists_relative_rolling() {
        let mut xi = DVec3::ZERO;
        let w = DVec3::new(0.0, 10.0, 0.0);
        let m = rolling_torque(
            &mut xi,
            DVec3::Z,
            w,
            1e-3,
            &law(100.0, 1e-3, 0.05),
            1.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert!(m.dot(w) < 0.0, "torque opposes the relative rotation");
        assert!(m.z.abs() < 1e-20, "no twisting torque");
    }

    #[test]
    fn epsd2_is_a_torsion_spring_of_its_stiffness_capped_at_mu_r_r_fn() {
        // A small relative rotation: M = k_R θ with k_R = 2.25 μ_r² R*² k_n.
        let (mu, r, kn) = (0.2, 1e-3, 1000.0);
        let mut xi = DVec3::ZERO;
        let w = DVec3::new(0.0, 1.0, 0.0);
        let dt = 1e-6;
        let m = epsd2_torque(&mut xi, DVec3::Z, w, r, mu, kn, 1.0, dt);
        let k_r = 2.25 * mu * mu * r * r * kn;
        assert!((m.length() - k_r * dt).abs() < 1e-9 * k_r * dt, "{m}");
        assert!(m.dot(w) < 0.0);
        // A large one (k_R θ = 9e-4 N m against the cap 2e-4): capped at μ_r R* |f_n|.
        let mut xi = DVec3::ZERO;
        let m = epsd2_torque(&mut xi, DVec3::Z, w * 1e7, r, mu, kn, 1.0, dt);
        assert!((m.length() - mu * r * 1.0).abs() < 1e-15, "{m}");
    }

    #[test]
    fn torque_is_capped_at_mu_r_arm_fn() {
        let mut xi = DVec3::new(1.0, 0.0, 0.0);
        let m = rolling_torque(
            &mut xi,
            DVec3::Z,
            DVec3::ZERO,
            1e-3,
            &law(100.0, 0.0, 0.05),
            2.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert!((m.length() - 0.05 * 1e-3 * 2.0).abs() < 1e-15);
    }
}
