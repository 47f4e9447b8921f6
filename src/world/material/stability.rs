//! The explicit stability limit of one contact of a [`ContactParams`]: every mode's spring
//! and dashpot against its mass or inertia. Reads the constants; writes nothing.

use super::ContactParams;
use crate::world::contact_part::PartKind;

impl ContactParams {
    /// The explicit stability limit of the stiffest contact mode for a particle of mass `m`,
    /// radius `r` and inertia `inertia` touching `partner` (same triple) or a wall (`None`).
    ///
    /// Each mode is a damped oscillator with stiffness k, damping γ and effective inertia M:
    /// normal (M = m_eff), tangential (1/M = Σ 1/m + R²/I, the sphere's 2/7 factor), rolling
    /// (1/M = a² Σ 1/I) and twisting (1/M = R*² Σ 1/I). For the central-difference / velocity-Verlet scheme the
    /// limit is Δt < 2/ω₀ (√(1 + ζ²) − ζ), ω₀ = √(k/M), ζ = γ/(2√(kM)) (Belytschko et al.,
    /// *Nonlinear Finite Elements*, §6.3), which reduces to 2/ω₀ without damping (protocol §1).
    /// A nonlinear law (Hertz, Mindlin) enters with its tangent stiffness and its dashpot at
    /// the overlap `overlap` (m; the run passes the largest overlap its guard lets through, so
    /// that every contact short of a blow-up is stable). The linear laws ignore it.
    /// Returns the limit (s) and the name of the mode that sets it.
    pub fn stability_limit(
        &self,
        m: f64,
        r: f64,
        inertia: f64,
        partner: Option<(f64, f64, f64)>,
        overlap: f64,
    ) -> (f64, &'static str) {
        let (inv_m, inv_t, inv_i, r_eff) = match partner {
            Some((mj, rj, ij)) => (
                1.0 / m + 1.0 / mj,
                1.0 / m + r * r / inertia + 1.0 / mj + rj * rj / ij,
                1.0 / inertia + 1.0 / ij,
                r * rj / (r + rj),
            ),
            None => (1.0 / m, 1.0 / m + r * r / inertia, 1.0 / inertia, r),
        };
        let a = self.rolling_arm.arm(r_eff);
        let [kn, kt, kr, ko] = self.stiffness_at(overlap, r_eff);
        let [gn, gt, gr, go] = self.damping_at(overlap, r_eff, 1.0 / inv_m);
        // A spring without its friction coefficient exerts nothing (a twisting part of one's
        // own brings its own spring, and the built-in law is then `none`).
        let ko =
            if self.twisting_friction > 0.0 || self.model.own_kind() == Some(PartKind::Twisting) {
                ko
            } else {
                0.0
            };
        let (kc, gc) =
            self.own_cohesion_springs((r_eff * overlap.max(0.0)).sqrt(), r_eff, 1.0 / inv_m);
        let modes = [
            // A cohesion of one's own acts in parallel with the normal spring.
            ("normal", kn + kc, gn + gc, 1.0 / inv_m),
            ("tangential", kt, gt, 1.0 / inv_t),
            ("rolling", kr, gr, 1.0 / (a * a * inv_i)),
            ("twisting", ko, go, 1.0 / (r_eff * r_eff * inv_i)),
            // The linear adhesive's spring k_a acts alone in its range beyond contact.
            ("adhesive", self.adhesion_stiffness, 0.0, 1.0 / inv_m),
        ];
        let mut best = (f64::INFINITY, "none");
        for (name, k, gamma, mass) in modes {
            if k <= 0.0 {
                continue;
            }
            let w0 = (k / mass).sqrt();
            let zeta = gamma / (2.0 * (k * mass).sqrt());
            let limit = 2.0 / w0 * ((1.0 + zeta * zeta).sqrt() - zeta);
            if limit < best.0 {
                best = (limit, name);
            }
        }
        best
    }
}
