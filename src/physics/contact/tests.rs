use super::*;

#[test]
fn a_contact_clipped_to_zero_keeps_its_springs_and_exerts_nothing() {
    // Two spheres parting fast at a tiny overlap: k δ = 2032 × 1e-7 ≈ 2e-4 N, while the
    // dashpot pulls with γ v_n = 0.0136 × 0.1 ≈ 1.4e-3 N, so f_n < 0 and clipping makes it
    // zero. MercuryDPM then leaves the springs alone; without clipping (or before this
    // rule) the zero cap would cut them to −γ v_t / k.
    let mut p = ContactParams::linear(2032.23, 0.0136).with_mercury_ratios(0.5, 0.05);
    p.clip_normal_force = true;
    let (ri, rj) = (0.5e-3, 0.5e-3);
    let g = ContactGeometry::spheres(
        DVec3::ZERO,
        DVec3::X * (1e-3 - 1e-7),
        ri,
        rj,
        effective_radius(ri, rj),
        DVec3::new(-0.05, 0.01, 0.0),
        DVec3::new(0.05, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 3.0),
        DVec3::ZERO,
    )
    .unwrap();
    let (t0, r0) = (DVec3::new(0.0, 2e-7, -1e-7), DVec3::new(0.0, -3e-8, 4e-8));
    let (mut t, mut r) = (t0, r0);
    let f = evaluate(&g, &p, &mut t, &mut r, &mut 0.0, 1e-5);
    assert_eq!(f.normal_force, 0.0);
    assert_eq!(
        (f.force, f.torque_i, f.torque_j),
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO)
    );
    assert_eq!((t, r), (t0, r0), "the springs are untouched");
    // Unclipped, the same contact attracts and its springs move.
    p.clip_normal_force = false;
    let f = evaluate(&g, &p, &mut t, &mut r, &mut 0.0, 1e-5);
    assert!(f.normal_force < 0.0 && t != t0 && r != r0);
}

#[test]
fn a_wall_contact_point_lies_in_the_middle_of_the_overlap() {
    // A sphere of R = 0.5 mm whose centre is 0.49 mm above the floor: δ = 10 µm, so the
    // contact point is R − δ/2 = 0.495 mm below the centre (MercuryDPM's), not at the
    // wall's surface 0.49 mm below it. A spinning floor's surface velocity is taken there.
    let floor = Wall::plane(DVec3::ZERO, DVec3::Z, 0);
    let x = DVec3::new(0.0, 0.0, 0.49e-3);
    let g = ContactGeometry::sphere_wall(&floor, x, 0.5e-3, DVec3::ZERO, DVec3::ZERO).unwrap();
    assert!((g.overlap - 1e-5).abs() < 1e-15, "{}", g.overlap);
    assert!((g.arm_i - 0.495e-3).abs() < 1e-15, "{}", g.arm_i);
    assert_eq!(g.normal, -DVec3::Z);
    let mut turntable = floor;
    turntable.angular_velocity = DVec3::Z * 10.0;
    let off = DVec3::new(2e-3, 0.0, 0.49e-3);
    let g =
        ContactGeometry::sphere_wall(&turntable, off, 0.5e-3, DVec3::ZERO, DVec3::ZERO).unwrap();
    // The table's surface at (2 mm, 0, ·) moves at ω × r = 20 mm/s along y.
    assert!((g.relative_velocity - DVec3::new(0.0, -0.02, 0.0)).length() < 1e-12);
}

#[test]
fn frictionless_pair_pushes_apart_along_the_normal() {
    let g = ContactGeometry::spheres(
        DVec3::ZERO,
        DVec3::X * 0.999e-3,
        0.5e-3,
        0.5e-3,
        0.25e-3,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::ZERO,
    )
    .unwrap();
    let p = ContactParams::linear(1000.0, 0.0);
    let (mut t, mut r) = (DVec3::ZERO, DVec3::ZERO);
    let f = evaluate(&g, &p, &mut t, &mut r, &mut 0.0, 1e-5);
    assert!((f.force.x + 1000.0 * 1e-6).abs() < 1e-12, "{:?}", f.force);
    assert_eq!(f.torque_i, DVec3::ZERO);
}

#[test]
fn swapping_partners_negates_force_and_swaps_torques() {
    let (xi, xj) = (
        DVec3::new(0.1, 0.2, 0.3),
        DVec3::new(0.1 + 0.9e-3, 0.2 + 1e-4, 0.3),
    );
    let (vi, vj) = (DVec3::new(0.01, -0.02, 0.0), DVec3::new(-0.01, 0.0, 0.03));
    let (wi, wj) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(-3.0, 0.5, 1.0));
    let p = ContactParams::default();
    let gij = ContactGeometry::spheres(xi, xj, 5e-4, 5e-4, 2.5e-4, vi, vj, wi, wj).unwrap();
    let gji = ContactGeometry::spheres(xj, xi, 5e-4, 5e-4, 2.5e-4, vj, vi, wj, wi).unwrap();
    let (mut t1, mut r1, mut t2, mut r2) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    let a = evaluate(&gij, &p, &mut t1, &mut r1, &mut 0.0, 1e-5);
    let b = evaluate(&gji, &p, &mut t2, &mut r2, &mut 0.0, 1e-5);
    assert!((a.force + b.force).length() < 1e-12 * a.force.length());
    assert!((a.torque_i - b.torque_j).length() < 1e-12 * a.torque_i.length());
    // Tangential history flips with the pair's orientation; rolling history does not.
    assert!((t1 + t2).length() < 1e-15);
    assert!((r1 - r2).length() < 1e-15);
}

#[test]
fn a_jkr_neck_resists_rolling_and_twisting_with_the_springs_of_its_radius() {
    // Two spheres of R = 0.5 mm in a JKR neck (δ = δ_c / 2 < 0, where Hertz's √(R* δ)
    // would give springs of no stiffness), rolling on each other about y without slip
    // (ω_y = ±w) and twisting about the normal x (ω_x = w on one), undamped (e = 1).
    // One step from rest loads each spring by its stiffness at the contact radius a,
    // k = κ 2 E* a: the rolling torque is k_r (2 R*)² (2w) Δt (the arm 2 R*), the
    // twisting torque k_o R*² w Δt.
    use crate::physics::contact::cohesion_jkr::{break_overlap, contact_radius};
    use crate::world::{RollingLaw, TwistingLaw};
    let mut p = ContactParams::hertz_mindlin((1e7, 0.25), None, 1.0, 0.5).unwrap();
    p.model.cohesion = CohesionLaw::Jkr;
    p.surface_energy = 0.05;
    p.model.rolling = RollingLaw::Spring;
    p.rolling_friction = 10.0; // far above the torque of one step: no slip
    p.rolling_stiffness_ratio = 0.4;
    p.model.twisting = TwistingLaw::Sds;
    p.twisting_friction = 10.0;
    p.twisting_stiffness_ratio = 0.4;
    let (r, r_eff) = (5e-4, 2.5e-4);
    let overlap = 0.5 * break_overlap(r_eff, p.contact_modulus, p.surface_energy);
    assert!(overlap < 0.0);
    let a = contact_radius(overlap, r_eff, p.contact_modulus, p.surface_energy).unwrap();
    let (w, dt) = (2.0, 1e-6);
    let g = ContactGeometry::separated_within(
        DVec3::X * (2.0 * r - overlap),
        r,
        r,
        r_eff,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::new(w, w, 0.0),
        DVec3::new(0.0, -w, 0.0),
        -overlap * 1.01,
    )
    .unwrap();
    let g = ContactGeometry {
        effective_mass: 0.5 * 1.3e-6,
        ..g
    };
    let (mut t, mut roll, mut twist) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    let f = evaluate(&g, &p, &mut t, &mut roll, &mut twist, dt);
    let kn = 2.0 * p.contact_modulus * a;
    let arm = p.rolling_arm.arm(r_eff);
    let rolling = 0.4 * kn * arm * arm * 2.0 * w * dt;
    let twisting = 0.4 * kn * r_eff * r_eff * w * dt;
    // Nothing slides (the contact point's velocity is zero), so the torque on i is the
    // rolling and twisting torques alone.
    assert_eq!(f.tangential_force_sq, 0.0);
    let m = f.torque_i;
    assert!(
        (m.y.abs() / rolling - 1.0).abs() < 1e-9,
        "{m} against {rolling}"
    );
    assert!(
        (m.x.abs() / twisting - 1.0).abs() < 1e-9,
        "{m} against {twisting}"
    );
    assert!(rolling > 0.0 && twisting > 0.0);
}
