//! Unit tests of `material`.
use super::*;

const PAPER_MASS: f64 = 2500.0 * std::f64::consts::PI * 1e-9 / 6.0;

#[test]
fn mercury_rule_reproduces_the_papers_constants_from_five_times_shorter_t_col() {
    // protocol §1: the stated k, γ come from t_c = 5e-5 s and m = ρπd³/8 (5 digits).
    let m = 2500.0 * std::f64::consts::PI * 1e-9 / 8.0;
    // from_collision_time takes the particle mass m and uses m_eff = m/2, which is docs/protocol.md's
    // k = ½ m (π² + ln² e)/t_c², γ = −m ln e / t_c.
    let p = ContactParams::from_collision_time(5e-5, 0.5, m).unwrap();
    assert!(
        (p.normal_stiffness - 2032.229).abs() < 1e-2,
        "{}",
        p.normal_stiffness
    );
    assert!(
        (p.normal_damping - 0.013610).abs() < 1e-6,
        "{}",
        p.normal_damping
    );
}

#[test]
fn text_t_col_gives_spec_constants() {
    // protocol §1: t_c = 5e-4 s, e = 0.5, m = 1.309e-6 kg → k = 27.10 N/m, γ = 1.815e-3 N s/m.
    let p = ContactParams::from_collision_time(5e-4, 0.5, PAPER_MASS).unwrap();
    assert!((p.normal_stiffness - 27.10).abs() < 5e-3);
    assert!((p.normal_damping - 1.815e-3).abs() < 5e-7);
}

#[test]
fn paper_constants_mean_spec_table_collisions() {
    let p = ContactParams::default();
    let pp = p.collision(PAPER_MASS / 2.0).unwrap();
    let pw = p.collision(PAPER_MASS).unwrap();
    // protocol §1 table (3 significant digits).
    assert!((pp.collision_time - 5.74e-5).abs() < 5e-8);
    assert!((pp.restitution - 0.551).abs() < 5e-4);
    assert!((pw.collision_time - 8.04e-5).abs() < 5e-8);
    assert!((pw.restitution - 0.658).abs() < 5e-4);
}

#[test]
fn undamped_pair_limit_is_two_over_omega0() {
    let mut p = ContactParams::linear(2032.23, 0.0);
    p.rolling_arm = RollingArm::MercuryDpm;
    let i = 0.4 * PAPER_MASS * 0.25e-6;
    let (limit, mode) = p.stability_limit(PAPER_MASS, 5e-4, i, Some((PAPER_MASS, 5e-4, i)), 0.0);
    // protocol §1: 2/ω₀ = 3.6e-5 s for the pair.
    assert_eq!(mode, "normal");
    assert!((limit - 3.59e-5).abs() < 1e-7, "{limit}");
}

#[test]
fn wall_rolling_mode_is_the_stiffest_with_mercury_ratios() {
    // Against a wall the rolling mode has ω² = 4k/m (arm 2R, I = 2/5 m R², k_r = 2/5 k),
    // stiffer than the pair's normal mode (ω² = 2k/m).
    let p = ContactParams::default();
    let i = 0.4 * PAPER_MASS * 0.25e-6;
    let (limit, mode) = p.stability_limit(PAPER_MASS, 5e-4, i, None, 0.0);
    assert_eq!(mode, "rolling");
    let w0 = (4.0 * p.normal_stiffness / PAPER_MASS).sqrt();
    assert!(limit < 2.0 / w0 && limit > 0.7 * 2.0 / w0);
}

#[test]
fn bad_parameters_are_refused_with_their_value() {
    let p = ContactParams {
        sliding_friction: -0.1,
        ..Default::default()
    };
    let e = p.validate().unwrap_err();
    assert!(e.message.contains("-0.1"), "{}", e.message);
    assert!(ContactParams::from_collision_time(5e-5, 1.5, 1e-6).is_err());
    assert!(ContactParams::from_collision_time(-1.0, 0.5, 1e-6).is_err());
}

#[test]
fn mixed_pair_is_the_harmonic_mean_and_a_pair_keeps_its_own_when_equal() {
    let a = ContactParams::default();
    let mut b = ContactParams::linear(4.0 * a.normal_stiffness, a.normal_damping)
        .with_mercury_ratios(0.25, 0.0);
    b.rolling_arm = a.rolling_arm;
    let m = ContactParams::mix(&a, &b).unwrap();
    // 2 k (4k) / (5k) = 1.6 k; equal damping stays bit for bit; μ: 2·0.5·0.25/0.75 = 1/3;
    // a zero rolling friction on one side gives zero.
    assert!((m.normal_stiffness / a.normal_stiffness - 1.6).abs() < 1e-12);
    assert_eq!(m.normal_damping, a.normal_damping);
    assert!((m.sliding_friction - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(m.rolling_friction, 0.0);
    assert_eq!(ContactParams::mix(&a, &a).unwrap(), a);
}

#[test]
fn collision_with_reduced_mass_reproduces_its_time_and_restitution() {
    let (ma, mb) = (PAPER_MASS, 8.0 * PAPER_MASS);
    let m_eff = ma * mb / (ma + mb);
    let p = ContactParams::from_collision(5e-5, 0.4, m_eff).unwrap();
    let c = p.collision(m_eff).unwrap();
    assert!((c.collision_time / 5e-5 - 1.0).abs() < 1e-12);
    assert!((c.restitution - 0.4).abs() < 1e-12);
}
