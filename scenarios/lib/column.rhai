// The paper's protocol (protocol §1–2) for one (μ_p, seed), shared by paper.rhai, quick.rhai
// and the sensitivity scenarios: fill a 24d × 24d box (or p.width_d), pour with the
// preparation friction, switch to the study's friction and settle to rest, then extract
// p.extract_count particles every 0.02 s from the bottom half for p.extract_time seconds.

// Declares every entry of `defaults` as a parameter (so `--set NAME=VALUE` overrides it)
// and returns the map with the values in force.
fn parameters(defaults) {
    let p = #{};
    for key in defaults.keys() {
        p[key] = param(key, defaults[key]);
    }
    p
}

// The settle criterion (protocol §2): total kinetic energy below p.energy_fraction · N m g d
// at a check, and lower than at the previous check (still falling, so not a momentary
// minimum of a creeping column).
fn at_rest(o, fraction) {
    o.previous != () && o.kinetic_energy < fraction * o.particles * o.mgd
        && o.kinetic_energy < o.previous.kinetic_energy
}

// Builds the run of one (μ_p, seed) without executing it (the Rust fixture
// `simulation::column::Column` builds the same initial state: tests/scenarios/protocol_once.rs).
fn build_column(p, mu, seed) {
    let d = p.diameter;
    let w = p.width_d * d;
    let name = if "run_name" in p { p.run_name } else { `mu${mu}-seed${seed}` };
    let r = new_run(name, #{ dt: p.dt, seed: seed });

    // Contact constants. The paper states t_col = 5e-4 s and e = 0.5 and that these give
    // k = 2032.23 N/m, γ = 0.0136 N s/m; they do not (MercuryDPM's rule gives k = 27.1 N/m
    // for t_col = 5e-4 s). The stated k and γ follow from t_col = 5e-5 s with m = ρπd³/8,
    // so they are what the paper most likely ran with (protocol §1). For the real mass they mean
    // t_col = 5.74e-5 s, e = 0.551 (pair) and 8.04e-5 s, e = 0.658 (wall): printed at start.
    // Set p.collision_time > 0 to use (t_col, e) instead (sensitivity-tcol.rhai).
    let material = #{
        density: p.density,
        // MercuryDPM driver convention (protocol §1): k_t = 2/7 k, γ_t = 2/7 γ_n,
        // k_r = 2/5 k, γ_r = 2/5 γ_n; rolling arm 2 R_eff. Parameters, for the sensitivity
        // runs (scenarios/sensitivity.rhai).
        tangential_stiffness_ratio: p.tangential_stiffness_ratio,
        tangential_damping_ratio: p.tangential_damping_ratio,
        rolling_stiffness_ratio: p.rolling_stiffness_ratio,
        rolling_damping_ratio: p.rolling_damping_ratio,
        rolling_arm: p.rolling_arm,
        // Preparation friction first; the study's values are set after the pour.
        friction: pour_friction(p, mu),
        rolling_friction: p.prep_rolling_friction,
    };
    // The walls are the spheres' material (μ_p and μ_r follow the switch after the pour)
    // unless p.wall_friction / p.wall_rolling_friction are ≥ 0: then they keep those values.
    if p.wall_friction >= 0.0 {
        material.wall_friction = p.wall_friction;
    }
    if p.wall_rolling_friction >= 0.0 {
        material.wall_rolling_friction = p.wall_rolling_friction;
    }
    if p.collision_time > 0.0 {
        material.collision_time = p.collision_time;
        material.restitution = p.restitution;
    } else {
        material.stiffness = p.stiffness;
        material.damping = p.damping;
    }
    r.material(material);
    r.open_box(#{ width: w, depth: w });
    r.fill(#{ count: p.particles, diameter: d, seed: seed, fill_fraction: p.fill_fraction });

    // Outputs: every cheap observable each p.sample_every (N_K peaks every 0.1 ms, protocol §4),
    // φ in the paper's cuboid 2d from the walls and the floor, up to 25 d. The costlier ones
    // (φ by volume, Z without rattlers, G^ζ, force chains) every 0.01 s: that includes the
    // instant just before each extraction, as extraction starts on a criterion check.
    r.sample(#{
        every: p.sample_every,
        peak_every: 1e-4,
        detail_every: 0.01,
        phi_region: #{ lo: [2.0 * d, 2.0 * d, 2.0 * d], hi: [w - 2.0 * d, w - 2.0 * d, p.phi_top_d * d] },
    });
    r.snapshots(#{ every: p.snapshot_every, contacts: true });
    r.checkpoints(#{ every: p.checkpoint_every });
    // Optionally the coarse-grained fields down the column (p.fields_every > 0: its sample
    // interval, s): a profile along z from below the floor to above the settled column, Lucy's
    // kernel of width R, cells of d/4 (w/2), averaged over windows of 50 samples. fields.csv then
    // holds σ_zz, σ_xx, φ and the velocity at each height (`unjam plot RUN --fields column`).
    if p.fields_every > 0.0 {
        let top = 1.2 * p.particles * 0.5236 * d * d * d / (0.55 * w * w) + 4.0 * d;
        let cells = ((top + 2.0 * d) / (0.25 * d)).round().to_int();
        r.fields(#{ name: "column", width: 0.5 * d, lo: [0.0, 0.0, -2.0 * d], hi: [w, w, top],
                    cells: [1, 1, cells], every: p.fields_every, window: 50.0 * p.fields_every });
    }

    // Preparation (protocol §2: an explicit, scripted choice): pour with p.prep_friction and
    // p.prep_rolling_friction until at rest; then the study's μ_p and μ_r, and rest again.
    // A frictionless column never comes fully to rest (it keeps rearranging at
    // KE ≈ 1e-4 N m g d), so the pour has its own, looser threshold; the strict one
    // (protocol §2) applies once the study's friction is on.
    let pour_fraction = p.pour_energy_fraction;
    let fraction = p.energy_fraction;
    r.run_until(#{ name: "pour", criterion: |o| at_rest(o, pour_fraction), check_every: 0.01,
                   max_time: p.pour_max_time });
    r.set_contact(#{ name: "friction", friction: mu, rolling_friction: p.rolling_friction });
    r.run_until(#{ name: "settle", criterion: |o| at_rest(o, fraction), check_every: 0.01,
                   max_time: p.settle_max_time });
    // Optionally rest longer before extracting (a column still creeping would compact
    // during the rest: the settle-duration check of protocol §2).
    if p.rest_time > 0.0 {
        r.run_for(#{ name: "rest", time: p.rest_time });
    }

    // Extraction (protocol §2 step 3): every 0.02 s, p.extract_count particles chosen at random
    // among those with centres below H0/2 (H0 measured now), for p.extract_time seconds.
    // p.extract_of_height = "current" reads "bottom half" as half the column's height at each
    // event instead.
    // extract_time = 0: a preparation only (calibrate-pour.rhai).
    if p.extract_time > 0.0 {
        r.extract(#{ every: 0.02, count: p.extract_count,
                     below_fraction: p.extract_below_fraction,
                     of_height: p.extract_of_height, duration: p.extract_time });
    }
    r
}

// The pour friction of (p, μ_p): p.prep_friction where it is ≥ 0 (0: the frictionless pour);
// otherwise (the default, −1) the one that gives the paper's φ0 at μ_p, φ_c/(1 − α t_c) of its
// fits (0.648 at 0.2 down to 0.626 at 0.9), interpolated in the calibration table
// p.calibration that calibrate-pour.rhai writes: columns prep_friction and phi0 (φ by centre
// count in the cuboid at the end of the settle), φ0 falling as the friction rises.
fn pour_friction(p, mu) {
    if p.prep_friction >= 0.0 {
        return p.prep_friction;
    }
    let target = 0.0;
    try {
        target = paper_value("phi0", mu);
    } catch (e) {
        throw `${e}; set prep_friction (≥ 0) to pour off the paper's sweep`;
    }
    let t = #{};
    try {
        t = read_csv(p.calibration);
    } catch (e) {
        throw `${e}; make the table with calibrate-pour.rhai, or set prep_friction (≥ 0)`;
    }
    if !("prep_friction" in t) || !("phi0" in t) {
        throw `${p.calibration} has no prep_friction or no phi0 column: it is not a table `
            + `that calibrate-pour.rhai wrote (its columns: ${t.keys()})`;
    }
    let f = t.prep_friction;
    let phi = t.phi0;
    for i in 1..f.len() {
        if f[i] <= f[i - 1] || phi[i] >= phi[i - 1] {
            throw `${p.calibration}: row ${i + 1} (prep_friction ${f[i]}, phi0 ${phi[i]}) does `
                + `not continue a rising friction and a falling φ0; rerun calibrate-pour.rhai `
                + `with more spheres or wider-spaced pour_frictions`;
        }
    }
    for i in 1..f.len() {
        if phi[i] <= target && target <= phi[i - 1] {
            let s = (phi[i - 1] - target) / (phi[i - 1] - phi[i]);
            let chosen = f[i - 1] + s * (f[i] - f[i - 1]);
            print(`μ_p = ${mu}: pour friction ${chosen} for the paper's φ0 = ${target} (from ${p.calibration}, relative to the scenario's folder)`);
            return chosen;
        }
    }
    throw `the paper's φ0 = ${target} at μ_p = ${mu} lies outside ${p.calibration}'s `
        + `φ0 ${phi[phi.len() - 1]}..${phi[0]}; extend its pour_frictions or set prep_friction`;
}

// Builds and executes one run; returns its summary map.
fn run_column(p, mu, seed) {
    let r = build_column(p, mu, seed);
    r.execute()
}

// The paper's values; paper.rhai and quick.rhai change the scale only.
fn paper_defaults() {
    #{
        particles: 30000,
        width_d: 24.0,
        diameter: 1e-3,
        density: 2500.0,
        dt: 1e-5,
        stiffness: 2032.23,
        damping: 0.0136,
        collision_time: 0.0,
        restitution: 0.5,
        rolling_friction: 0.05,
        rolling_arm: "mercury",
        tangential_stiffness_ratio: 2.0 / 7.0,
        tangential_damping_ratio: 2.0 / 7.0,
        rolling_stiffness_ratio: 0.4,
        rolling_damping_ratio: 0.4,
        prep_friction: -1.0, // < 0: calibrated to the paper's φ0 (pour_friction below)
        prep_rolling_friction: 0.0,
        // The table, relative to the script's folder (scenarios/).
        calibration: "../results/paper/pour-calibration/pour-calibration.csv",
        fill_fraction: 0.25,
        energy_fraction: 1e-5,
        pour_energy_fraction: 2e-4,
        pour_max_time: 1.0,
        settle_max_time: 1.0,
        rest_time: 0.0,
        wall_friction: -1.0, // < 0: the spheres' μ_p
        wall_rolling_friction: -1.0, // < 0: the spheres' μ_r
        extract_count: 30,
        extract_below_fraction: 0.5,
        extract_of_height: "initial",
        extract_time: 4.0,
        sample_every: 1e-3,
        fields_every: 0.0,
        phi_top_d: 25.0,
        snapshot_every: 0.5,
        checkpoint_every: 0.1,
        mu: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
        seed: [1],
    }
}

// Runs every (μ_p, seed) of p, one run folder each.
fn sweep(p) {
    let results = [];
    for seed in p.seed {
        for mu in p.mu {
            results.push(run_column(p, mu, seed));
        }
    }
    results
}
