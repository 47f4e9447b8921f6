//! Tangential contact law `tangential_spring`: reads the relative tangential velocity and the
//! normal force, updates the tangential spring (contact history), returns the tangential force.

use glam::DVec3;

use crate::world::ContactParams;

/// The constants of this law, from the sliding part of a [`ContactParams`]: the history
/// spring k_t, its dashpot γ_t and the Coulomb cap μ_p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialParams {
    /// k_t, N/m.
    pub stiffness: f64,
    /// γ_t, N s/m.
    pub damping: f64,
    /// μ_p.
    pub friction: f64,
}

impl TangentialParams {
    /// The sliding part of `p`.
    pub fn of(p: &ContactParams) -> Self {
        Self {
            stiffness: p.tangential_stiffness,
            damping: p.tangential_damping,
            friction: p.sliding_friction,
        }
    }
}

/// Keeps a history spring in the current tangent plane (normal `n`) by removing its normal
/// part, ξ ← ξ − (ξ·n) n, as MercuryDPM does, so that a pair that rolls or turns as a whole
/// carries its spring along. The length is not restored: between two steps n turns by
/// ~ω Δt, and the spring shortens by the factor 1 − (ω Δt)²/2 (1e-8 for ω Δt = 1e-4), which
/// only matters for contacts that turn fast for many steps. (LAMMPS rescales to the old
/// length; that costs a division per spring and step.)
#[inline(always)]
pub fn rotate_into_tangent_plane(spring: DVec3, n: DVec3) -> DVec3 {
    spring - spring.dot(n) * n
}

/// What the spring is reset to when the Coulomb cap holds F_t at μ_p |f_n|.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipReset {
    /// ξ ← −(F_t + γ_t v_t)/k_t: the spring and the dashpot together give the capped force
    /// (MercuryDPM, LAMMPS `pair granular`): the paper's law, with a constant k_t.
    SpringAndDashpot,
    /// ξ ← −(F_t + γ_t v_t)/k_t as above where that spring force points against the slip
    /// (along F_t), and ξ ← 0 where the dashpot alone exceeds the cap and the spring would
    /// have to push along the slip. For a stiffness that changes with the overlap
    /// ([`mindlin`](super::mindlin)): there a spring pushing along the slip is multiplied by
    /// k_t(δ')/k_t(δ) at the next step and, early in an impact, where k_t grows fastest, it
    /// turns the force along the slip. With a constant k_t the two give the same force while
    /// the contact goes on sliding, and differ only where it sticks at the next step.
    NeverAlongTheSlip,
}

/// Tangential spring–dashpot with a Coulomb cap (protocol §1; MercuryDPM
/// `SlidingFrictionInteraction`, Cundall & Strack 1979):
///
/// ξ ← rot(ξ) + v_t Δt,  F_t = −k_t ξ − γ_t v_t,
/// and if |F_t| > μ_p |f_n|: F_t ← μ_p |f_n| F_t/|F_t|, ξ ← −(F_t + γ_t v_t)/k_t, or ξ ← 0
/// where that spring would push along the slip and `reset` is
/// [`NeverAlongTheSlip`](SlipReset::NeverAlongTheSlip).
///
/// - ξ (`spring`, m): accumulated tangential displacement, the contact's history;
/// - v_t (`tangential_velocity`, m/s): velocity of i's contact point relative to j's, minus its
///   normal part;
/// - k_t, γ_t, μ_p (`p`: N/m, N s/m, –), |f_n| (`normal_force_abs`, N), Δt (`dt`, s);
/// - `reset`: [`SlipReset::SpringAndDashpot`] for a constant k_t (the paper's law),
///   [`SlipReset::NeverAlongTheSlip`] for one that follows the overlap.
///
/// Returns F_t, the force on i (the force on j is −F_t). With μ_p = 0 there is no tangential
/// force and the spring stays at zero.
#[inline(always)]
pub fn tangential_force(
    spring: &mut DVec3,
    n: DVec3,
    tangential_velocity: DVec3,
    p: &TangentialParams,
    normal_force_abs: f64,
    dt: f64,
    reset: SlipReset,
) -> DVec3 {
    let TangentialParams {
        stiffness,
        damping,
        friction,
    } = *p;
    if friction == 0.0 {
        *spring = DVec3::ZERO;
        return DVec3::ZERO;
    }
    let mut xi = rotate_into_tangent_plane(*spring, n) + tangential_velocity * dt;
    let mut f = -stiffness * xi - damping * tangential_velocity;
    let cap = friction * normal_force_abs;
    let f_sq = f.length_squared();
    if f_sq > cap * cap {
        f *= cap / f_sq.sqrt();
        let held = f + damping * tangential_velocity;
        xi = match reset {
            SlipReset::NeverAlongTheSlip if held.dot(f) < 0.0 => DVec3::ZERO,
            _ => held * (-1.0 / stiffness),
        };
    }
    *spring = xi;
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spring(stiffness: f64, damping: f64, friction: f64) -> TangentialParams {
        TangentialParams {
            stiffness,
            damping,
            friction,
        }
    }

    #[test]
    fn sticking_contact_is_a_spring_plus_dashpot() {
        let mut xi = DVec3::ZERO;
        let f = tangential_force(
            &mut xi,
            DVec3::Z,
            DVec3::X * 1e-3,
            &spring(100.0, 0.01, 0.5),
            1.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert_eq!(xi, DVec3::X * 1e-8);
        assert!((f.x - (-100.0 * 1e-8 - 0.01 * 1e-3)).abs() < 1e-18);
    }

    #[test]
    fn coulomb_cap_limits_force_and_resets_spring() {
        let mut xi = DVec3::X * 1.0; // a huge spring: trial force 100 N
        let f = tangential_force(
            &mut xi,
            DVec3::Z,
            DVec3::ZERO,
            &spring(100.0, 0.0, 0.5),
            2.0,
            1e-5,
            SlipReset::SpringAndDashpot,
        );
        assert!((f.length() - 1.0).abs() < 1e-12, "|F_t| = μ|f_n| = 1 N");
        assert!((xi.x - 0.01).abs() < 1e-12, "ξ = −F_t/k_t");
    }

    #[test]
    fn a_spring_never_left_pushing_along_the_slip() {
        // Sliding at 1 m/s with a dashpot of 2 N s/m (2 N) against a cap of 1 N: the capped
        // force is −1 N along x either way; with the dashpot's share the spring would hold
        // −(F + γ v)/k = −0.01 m (its force +1 N, along the slip); never along the slip, 0.
        // With a dashpot of 0.5 N s/m (0.5 N) and a spring already stretched 0.02 m the spring
        // holds −(−1 + 0.5)/100 = +0.005 m (against the slip) both ways.
        let v = DVec3::X;
        for (damping, start, with, never) in [(2.0, 0.0, -0.01, 0.0), (0.5, 0.02, 0.005, 0.005)] {
            let p = spring(100.0, damping, 0.5);
            let (mut a, mut b) = (DVec3::X * start, DVec3::X * start);
            let fa = tangential_force(
                &mut a,
                DVec3::Z,
                v,
                &p,
                2.0,
                1e-5,
                SlipReset::SpringAndDashpot,
            );
            let fb = tangential_force(
                &mut b,
                DVec3::Z,
                v,
                &p,
                2.0,
                1e-5,
                SlipReset::NeverAlongTheSlip,
            );
            assert_eq!(fa, fb);
            assert!((fa.x + 1.0).abs() < 1e-12);
            assert!(
                (a.x - with).abs() < 1e-12,
                "spring and dashpot: ξ = {}",
                a.x
            );
            assert!(
                (b.x - never).abs() < 1e-12,
                "never along the slip: ξ = {}",
                b.x
            );
        }
    }

    #[test]
    fn spring_follows_the_rotating_tangent_plane() {
        // A per-step-sized turn of the normal (1e-4 rad) removes the normal part and shortens
        // the spring only at second order.
        let xi = DVec3::new(1.0, 0.0, 1e-4);
        let r = rotate_into_tangent_plane(xi, DVec3::Z);
        assert_eq!(r.z, 0.0);
        assert!((xi.length() - r.length()) < 1e-8);
    }
}
