//! A pair's part of one's own ([`contact_part`](crate::world::contact_part)) at one contact:
//! reads the contact's geometry, the pair's constants and the normal law's force; writes the
//! part's history in the slot of its kind and returns what it adds.

use glam::DVec3;

use super::ContactGeometry;
use crate::world::ContactParams;
use crate::world::contact_part::{PartContext, PartKind, PartOutput};

/// The pair's part of one's own ([`ContactParams::own_law`]) at this contact: its context
/// (the normal law's f_n, and its k_n and γ_n at the contact radius `a`, m), its history in
/// the slot of its kind (the rolling spring's three numbers, the twist spring, or none), and
/// its output. A part without its law is refused before a run starts
/// ([`ContactParams::validate`]).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    g: &ContactGeometry,
    p: &ContactParams,
    v_contact: DVec3,
    f_n: f64,
    a: f64,
    rolling: &mut DVec3,
    twist: &mut f64,
    dt: f64,
) -> PartOutput {
    let Some((part, values)) = p.own_law() else {
        return PartOutput::default();
    };
    let [k_n, ..] = p.stiffness_of_radius(a, g.effective_radius);
    let [gamma_n, ..] = p.damping_of_radius(a, g.effective_radius, g.effective_mass);
    let c = PartContext {
        normal: g.normal,
        overlap: g.overlap,
        radius_i: g.radius_i,
        radius_j: g.radius_j,
        effective_radius: g.effective_radius,
        effective_mass: g.effective_mass,
        contact_velocity: v_contact,
        angular_i: g.angular_i,
        angular_j: g.angular_j,
        normal_force: f_n,
        normal_stiffness: k_n,
        normal_damping: gamma_n,
        dt,
    };
    let len = part.history_len();
    match part.kind() {
        PartKind::Rolling => {
            let mut h = rolling.to_array();
            let out = part.evaluate(values, &c, &mut h[..len]);
            *rolling = DVec3::from_array(h);
            out
        }
        PartKind::Twisting => part.evaluate(values, &c, &mut std::slice::from_mut(twist)[..len]),
        PartKind::Cohesion => part.evaluate(values, &c, &mut []),
    }
}
