//! Twisting law `sds`: reads the relative spin about the contact normal and the normal force,
//! updates the contact's twist spring (history, one number per contact), returns the
//! twisting torque.

use glam::DVec3;

use super::tangential_spring::SlipReset;

/// The constants of the twist spring of one contact at its current overlap: k_o (N/m),
/// γ_o (N s/m) and μ_o (–). They act on the twist displacement ξ_o = R* θ, so k_o and γ_o
/// are per length of arc, like the sliding and rolling springs'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwistingParams {
    /// k_o, N/m.
    pub stiffness: f64,
    /// γ_o, N s/m.
    pub damping: f64,
    /// μ_o.
    pub friction: f64,
}

/// Twisting resistance as a spring–dashpot–slider on the relative twist about the normal
/// (LAMMPS `pair granular … twisting sds`; MercuryDPM's torsion spring in
/// `FrictionInteraction`, after Luding, *Granular Matter* 10, 235 (2008)):
///
/// v_o = R* (ω_i − ω_j)·n,  ξ_o ← ξ_o + v_o Δt,  F_o = −k_o ξ_o − γ_o v_o,
/// if |F_o| > μ_o |f_n|: F_o ← μ_o |f_n| sgn F_o, ξ_o ← −(F_o + γ_o v_o)/k_o (see `reset`),
/// torque on i: M_o = R* F_o n, on j: −M_o.
///
/// - R* (`effective_radius`, m) is the arm, so the largest twisting torque is μ_o R* |f_n|;
///   LAMMPS's constants are k_twist = k_o R*², γ_twist = γ_o R*², μ_twist = μ_o R*;
/// - ξ_o (`spring`, m), k_o, γ_o, μ_o (`p`), |f_n| (`normal_force_abs`, N), Δt (`dt`, s).
///
/// The twist is a scalar about n, so it needs no rotation as the normal turns. Power
/// M_o·(ω_i − ω_j) = F_o v_o: the spring stores ½ k_o ξ_o² and the dashpot dissipates. With
/// μ_o = 0 there is no torque and the spring stays at zero. `reset` is what the cap resets ξ_o
/// to ([`SlipReset`]: never along the twist where k_o follows the overlap, under Hertz).
/// Returns M_o (torque on i), N m.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn twisting_torque(
    spring: &mut f64,
    n: DVec3,
    relative_angular_velocity: DVec3,
    effective_radius: f64,
    p: &TwistingParams,
    normal_force_abs: f64,
    dt: f64,
    reset: SlipReset,
) -> DVec3 {
    if p.friction == 0.0 || p.stiffness <= 0.0 {
        *spring = 0.0;
        return DVec3::ZERO;
    }
    let v = effective_radius * relative_angular_velocity.dot(n);
    let mut xi = *spring + v * dt;
    let mut f = -p.stiffness * xi - p.damping * v;
    let cap = p.friction * normal_force_abs;
    if f.abs() > cap {
        f = cap.copysign(f);
        let held = f + p.damping * v;
        xi = match reset {
            SlipReset::NeverAlongTheSlip if held * f < 0.0 => 0.0,
            _ => -held / p.stiffness,
        };
    }
    *spring = xi;
    effective_radius * f * n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(stiffness: f64, damping: f64, friction: f64) -> TwistingParams {
        TwistingParams {
            stiffness,
            damping,
            friction,
        }
    }

    #[test]
    fn a_sticking_twist_is_a_spring_plus_dashpot_about_the_normal() {
        // R* = 1 mm spinning at 10 rad/s for one step of 1e-5 s: ξ = 1e-7 m; the force is
        // −100 × 1e-7 − 0.01 × 1e-2 N and the torque R* F along n.
        let mut xi = 0.0;
        let m = twisting_torque(
            &mut xi,
            DVec3::Z,
            DVec3::new(3.0, -2.0, 10.0),
            1e-3,
            &params(100.0, 0.01, 0.5),
            1.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert!((xi - 1e-7).abs() < 1e-20, "{xi}");
        let f = -100.0 * 1e-7 - 0.01 * 1e-2;
        assert!((m - DVec3::Z * 1e-3 * f).length() < 1e-18, "{m:?}");
    }

    #[test]
    fn under_a_varying_stiffness_the_cap_never_leaves_the_twist_spring_pushing_along() {
        // R* = 1 mm twisting at 1000 rad/s: v_o = 1 m/s, the dashpot alone 2 N against a cap
        // of 1 N. With the dashpot's share the spring would hold −(−1 + 2)/100 m (its force
        // +1 N, along the twist); never along it, 0. The torque is the capped one either way.
        let p = params(100.0, 2.0, 0.5);
        let w = DVec3::Z * 1000.0;
        let (mut a, mut b) = (0.0, 0.0);
        let ma = twisting_torque(
            &mut a,
            DVec3::Z,
            w,
            1e-3,
            &p,
            2.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        let mb = twisting_torque(
            &mut b,
            DVec3::Z,
            w,
            1e-3,
            &p,
            2.0,
            1e-5,
            SlipReset::NeverAlongTheSlip,
        );
        assert_eq!(ma, mb);
        assert!((ma.z + 1e-3).abs() < 1e-15, "{ma:?}");
        assert!((a + 0.01).abs() < 1e-12 && b == 0.0, "{a}, {b}");
    }

    #[test]
    fn the_cap_holds_the_torque_at_mu_r_fn_and_resets_the_spring() {
        // A wound-up spring (trial force 100 N) against a cap of 0.5 × 2 N = 1 N.
        let mut xi = 1.0;
        let m = twisting_torque(
            &mut xi,
            -DVec3::Y,
            DVec3::ZERO,
            2e-3,
            &params(100.0, 0.0, 0.5),
            2.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert!(
            (m.length() - 2e-3 * 1.0).abs() < 1e-15,
            "|M| = μ_o R* |f_n|"
        );
        assert!((xi - 0.01).abs() < 1e-12, "ξ = −F/k: {xi}");
        // A spin in the tangent plane does not twist.
        let mut xi = 0.0;
        let m = twisting_torque(
            &mut xi,
            DVec3::Z,
            DVec3::new(5.0, 5.0, 0.0),
            1e-3,
            &params(100.0, 0.01, 0.5),
            1.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert_eq!((xi, m), (0.0, DVec3::ZERO));
    }

    #[test]
    fn without_friction_there_is_no_torque_and_no_spring() {
        let mut xi = 3e-6;
        let m = twisting_torque(
            &mut xi,
            DVec3::Z,
            DVec3::Z * 4.0,
            1e-3,
            &params(100.0, 0.01, 0.0),
            1.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert_eq!((xi, m), (0.0, DVec3::ZERO));
    }
}
