//! A pair's part of one's own in the stability limit: its springs and dashpots as the modes
//! of [`ContactParams`] read them. Reads the constants and the registry; writes nothing.

use super::ContactParams;
use crate::world::contact_part::{ContactPart, PartKind};

impl ContactParams {
    /// The pair's part of one's own with its law, and the values of its parameters (as many
    /// as it has, in its order): what every caller hands the part. `None` without one, or for
    /// a part this program has not registered (which `validate` refuses before a run).
    #[inline]
    pub fn own_law(&self) -> Option<(&'static dyn ContactPart, &[f64])> {
        let part = self.model.own?.part()?;
        Some((part, &self.own_values[..part.parameters().len()]))
    }

    /// A rolling or twisting part of one's own, its angular spring or dashpot `of` (N m/rad
    /// or N m s/rad) as the linear one that the rolling mode (on the run's rolling arm) or the
    /// twisting mode (on R*) of the stability limit reads: [rolling, twisting], one of them 0.
    pub(super) fn own_angular(
        &self,
        r_eff: f64,
        of: impl Fn(&dyn ContactPart, &[f64]) -> f64,
    ) -> [f64; 2] {
        let Some((part, values)) = self.own_law() else {
            return [0.0; 2];
        };
        match part.kind() {
            PartKind::Rolling => {
                let arm = self.rolling_arm.arm(r_eff);
                [of(part, values) / (arm * arm), 0.0]
            }
            PartKind::Twisting => [0.0, of(part, values) / (r_eff * r_eff)],
            PartKind::Cohesion => [0.0; 2],
        }
    }

    /// A cohesion part of one's own: its spring (N/m) and dashpot (N s/m) along the normal
    /// at a contact of radius `a` (m), for the stability limit; (0, 0) without one.
    pub fn own_cohesion_springs(&self, a: f64, r_eff: f64, m_eff: f64) -> (f64, f64) {
        let Some((part, values)) = self
            .own_law()
            .filter(|(p, _)| p.kind() == PartKind::Cohesion)
        else {
            return (0.0, 0.0);
        };
        let [kn, ..] = self.stiffness_of_radius(a, r_eff);
        let [gn, ..] = self.damping_of_radius(a, r_eff, m_eff);
        (
            part.stiffness(values, kn, r_eff),
            part.damping(values, kn, gn, r_eff),
        )
    }
}
