//! Claim: a head-on collision under the linear spring–dashpot lasts t_col = π/ω and rebounds
//! with e = exp(−η t_col) (η = γ/2m_eff, ω² = k/m_eff − η²), for a particle pair (m_eff = m/2)
//! and a particle against a wall (m_eff = m): protocol §1's table; and for spheres of two
//! sizes, with their reduced mass m_1 m_2 / (m_1 + m_2).

use glam::DVec3;
use unjam::world::{ContactParams, Wall};

use super::common::*;

/// Returns (measured t_col, measured e) of a collision at approach speed `v0`.
fn collide(params: ContactParams, dt: f64, wall: bool) -> (f64, f64) {
    collide_from(params, dt, wall, 1e-6)
}

/// As [`collide`], the gap closing from `gap0` (m): a pair's spheres each stand `gap0` from
/// the contact point, a sphere stands `gap0` above the wall. With the approach speed of
/// 0.1 m/s, the gap sets the phase within a step at which the contact starts.
fn collide_from(params: ContactParams, dt: f64, wall: bool, gap0: f64) -> (f64, f64) {
    let v0 = 0.1;
    let mut s = sim(params, dt, DVec3::ZERO, 1);
    if wall {
        s.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0)).unwrap();
        s.add_sphere(
            0,
            DVec3::new(0.0, 0.0, RADIUS + gap0),
            RADIUS,
            DENSITY,
            DVec3::new(0.0, 0.0, -v0),
        )
        .unwrap();
    } else {
        s.add_sphere(
            0,
            DVec3::new(-RADIUS - gap0, 0.0, 0.0),
            RADIUS,
            DENSITY,
            DVec3::X * 0.5 * v0,
        )
        .unwrap();
        s.add_sphere(
            0,
            DVec3::new(RADIUS + gap0, 0.0, 0.0),
            RADIUS,
            DENSITY,
            -DVec3::X * 0.5 * v0,
        )
        .unwrap();
    }
    // Contact start and end are the zero crossings of the gap, interpolated linearly between
    // steps, so t_col is resolved well below one step.
    let (mut prev_gap, mut prev_t) = (f64::INFINITY, 0.0);
    let mut start = None;
    loop {
        s.step().unwrap();
        let p = s.particles();
        let (gap, rel) = if wall {
            (p[0].position.z - RADIUS, -p[0].velocity.z)
        } else {
            (
                p[1].position.x - p[0].position.x - 2.0 * RADIUS,
                p[0].velocity.x - p[1].velocity.x,
            )
        };
        let t = s.time();
        let crossing = || prev_t + (t - prev_t) * prev_gap / (prev_gap - gap);
        if gap < 0.0 && prev_gap >= 0.0 {
            start = Some(crossing());
        } else if gap >= 0.0 && prev_gap < 0.0 {
            return (crossing() - start.unwrap(), -rel / v0);
        }
        (prev_gap, prev_t) = (gap, t);
        assert!(t < 0.01, "no rebound within 10 ms");
    }
}

fn analytic(params: &ContactParams, wall: bool) -> (f64, f64) {
    let m_eff = if wall { mass() } else { 0.5 * mass() };
    let c = params.collision(m_eff).unwrap();
    (c.collision_time, c.restitution)
}

#[test]
fn pair_and_wall_collisions_match_the_linear_model_at_a_fine_step() {
    let params = ContactParams::linear(2032.23, 0.0136);
    for wall in [false, true] {
        let (t_exact, e_exact) = analytic(&params, wall);
        let dt = t_exact / 2000.0;
        let (t, e) = collide(params, dt, wall);
        // Velocity Verlet is second order: at Δt/t_col = 5e-4 both t_col (interpolated
        // crossings) and e are exact to ~1e-6; 1e-3 relative is ample and still 50× tighter
        // than the gap between the pair (0.551) and wall (0.658) values.
        assert!(
            (t - t_exact).abs() < 1e-3 * t_exact,
            "wall={wall}: t_col {t} vs {t_exact}"
        );
        assert!(
            (e - e_exact).abs() < 1e-3 * e_exact,
            "wall={wall}: e {e} vs {e_exact}"
        );
    }
    // And the analytic values are protocol §1's table.
    let (tp, ep) = analytic(&params, false);
    let (tw, ew) = analytic(&params, true);
    assert!((tp - 5.74e-5).abs() < 5e-8 && (ep - 0.551).abs() < 5e-4);
    assert!((tw - 8.04e-5).abs() < 5e-8 && (ew - 0.658).abs() < 5e-4);
}

#[test]
fn papers_time_step_resolves_a_collision_coarsely_but_boundedly() {
    // Δt = 1e-5 s resolves the pair collision in only 5.7 steps (protocol §1). Measured with this
    // code, for a contact that starts at a step (the phase the next test varies): pair
    // e = 0.6065 vs 0.5509 analytic (+10 %), t_col = 5.38e-5 s vs 5.74e-5 s (−6 %);
    // wall e = 0.7211 vs 0.6585 (+10 %), t_col = 7.78e-5 s vs 8.04e-5 s (−3 %). The damping
    // sees half-step velocities and the contact is entered and left between steps, so a coarse
    // step makes collisions shorter and more elastic. Bound: e within 15 %, t_col within 10 %
    // (a sign error or a missing half-kick changes e by far more).
    let params = ContactParams::linear(2032.23, 0.0136);
    for wall in [false, true] {
        let (t_exact, e_exact) = analytic(&params, wall);
        let (t, e) = collide(params, 1e-5, wall);
        eprintln!(
            "Δt = 1e-5 s, wall={wall}: e = {e:.4} (analytic {e_exact:.4}), t_col = {t:.2e} s (analytic {t_exact:.3e} s)"
        );
        assert!(
            (e - e_exact).abs() < 0.15 * e_exact,
            "wall={wall}: e {e} vs {e_exact}"
        );
        assert!(
            (t - t_exact).abs() < 0.10 * t_exact,
            "wall={wall}: t_col {t} vs {t_exact}"
        );
    }
}

#[test]
fn at_the_papers_time_step_the_restitution_depends_on_where_in_a_step_the_contact_starts() {
    // A contact of 5.7 steps is resolved differently as its start falls early or late in a
    // step: ten starts a tenth of a step apart (the gap 2 g₀ closes at 0.1 m/s, so g₀ =
    // v₀ Δt (1 + f)/2 starts the contact at the fraction f of the second step).
    let params = ContactParams::linear(2032.23, 0.0136);
    let dt = 1e-5;
    for wall in [false, true] {
        let (_, e_exact) = analytic(&params, wall);
        let es: Vec<f64> = (0..10)
            .map(|k| {
                let f = k as f64 / 10.0;
                // The wall's gap closes at v₀, a pair's 2 g₀ at v₀.
                let gap0 = if wall {
                    0.1 * dt * (1.0 + f)
                } else {
                    0.05 * dt * (1.0 + f)
                };
                collide_from(params, dt, wall, gap0).1
            })
            .collect();
        let (lo, hi) = es
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &e| {
                (a.min(e), b.max(e))
            });
        let mean = es.iter().sum::<f64>() / es.len() as f64;
        eprintln!(
            "Δt = 1e-5 s, wall={wall}: e over ten phases {lo:.4}–{hi:.4}, mean {mean:.4} \
             (analytic {e_exact:.4}); {es:.4?}"
        );
        // Measured: a pair's e runs 0.445–0.607 over the phases (mean 0.547, analytic
        // 0.551), a wall's 0.629–0.721 (mean 0.659, analytic 0.659): the step changes by
        // one the number of force evaluations in the contact, and e jumps there. The mean
        // over phases, what a packing's many collisions see, is within 1 % of the analytic
        // e. Bounds: every phase within 20 % of the analytic e, the mean within 2 % (ten
        // phases sample a curve with one jump), and a spread of at least 0.05, which a
        // phase-blind integrator (or a collision resolved finely) would not show.
        assert!(
            es.iter().all(|e| (e / e_exact - 1.0).abs() < 0.20),
            "wall={wall}: {es:?} against {e_exact}"
        );
        assert!(
            (mean / e_exact - 1.0).abs() < 0.02,
            "wall={wall}: mean {mean} against {e_exact}"
        );
        assert!(hi - lo > 0.05, "wall={wall}: spread {lo}–{hi}");
    }
}

#[test]
fn clipping_the_normal_force_removes_attraction_and_raises_restitution() {
    let mut params = ContactParams::linear(2032.23, 0.0136);
    let (_, e_free) = collide(params, 1e-7, false);
    params.clip_normal_force = true;
    let (_, e_clip) = collide(params, 1e-7, false);
    // Without the attractive tail the rebound loses less momentum; the difference for
    // e ≈ 0.55 is a few percent, far above the 1e-3 resolution of the fine step.
    assert!(
        e_clip > e_free * 1.01,
        "clipped e {e_clip} vs unclipped {e_free}"
    );
}

#[test]
fn an_unequal_pair_collides_with_its_reduced_mass() {
    // Spheres of 0.8 d and 1.2 d (masses 0.512 m and 1.728 m, m that of a 1 d sphere):
    // m_eff = m_1 m_2 / (m_1 + m_2) = 0.395 m, against m/2 for an equal pair. The linear
    // model's t_col and e follow from m_eff alone (the radii enter only the geometry).
    let params = ContactParams::linear(2032.23, 0.0136);
    let (r1, r2) = (0.8 * RADIUS, 1.2 * RADIUS);
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * DENSITY;
    let (m1, m2) = (ball(r1), ball(r2));
    let m_eff = m1 * m2 / (m1 + m2);
    let c = params.collision(m_eff).unwrap();
    let dt = c.collision_time / 2000.0;
    let mut s = sim(params, dt, DVec3::ZERO, 1);
    // Centre-of-mass frame: momenta ±p, approach speed 0.1 m/s.
    let v0 = 0.1;
    let (v1, v2) = (v0 * m2 / (m1 + m2), -v0 * m1 / (m1 + m2));
    s.add_sphere(
        0,
        DVec3::new(-r1 - 1e-6, 0.0, 0.0),
        r1,
        DENSITY,
        DVec3::X * v1,
    )
    .unwrap();
    s.add_sphere(
        0,
        DVec3::new(r2 + 1e-6, 0.0, 0.0),
        r2,
        DENSITY,
        DVec3::X * v2,
    )
    .unwrap();
    let (mut prev_gap, mut prev_t, mut start) = (f64::INFINITY, 0.0, None);
    let (t, e) = loop {
        s.step().unwrap();
        let p = s.particles();
        let gap = p[1].position.x - p[0].position.x - (r1 + r2);
        let rel = p[0].velocity.x - p[1].velocity.x;
        let now = s.time();
        let crossing = prev_t + (now - prev_t) * prev_gap / (prev_gap - gap);
        if gap < 0.0 && prev_gap >= 0.0 {
            start = Some(crossing);
        } else if gap >= 0.0 && prev_gap < 0.0 {
            break (crossing - start.unwrap(), -rel / v0);
        }
        (prev_gap, prev_t) = (gap, now);
        assert!(now < 0.01, "no rebound within 10 ms");
    };
    // As for the equal pair at Δt = t_col / 2000: 1e-3 relative, far tighter than the
    // difference from the equal pair's m/2 (t_col 11 % shorter, e 7 % lower here).
    assert!(
        (t - c.collision_time).abs() < 1e-3 * c.collision_time,
        "t_col {t} vs {}",
        c.collision_time
    );
    assert!(
        (e - c.restitution).abs() < 1e-3 * c.restitution,
        "e {e} vs {}",
        c.restitution
    );
    let equal = params.collision(0.5 * mass()).unwrap();
    assert!((c.collision_time / equal.collision_time - 1.0).abs() > 0.05);
}
