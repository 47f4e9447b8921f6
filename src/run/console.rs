//! The console: the progress bar of a run, its header (contact constants, collision times,
//! stability margin), a line per stage event, and the summary at the end. Reads the plan,
//! the manifest and the stage events; writes to stderr (stdout for the summary). Nothing
//! here changes a result.

use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::observe::columns::Scales;
use crate::run::manifest::{Derived, Manifest};
use crate::run::plan::RunSpec;
use crate::run::stages::StageEvent;

/// The console of one run.
pub struct Console {
    name: String,
    quiet: bool,
    bar: ProgressBar,
    wall0: Instant,
    steps0: u64,
}

impl Console {
    /// The console of `plan`, at step `steps` now; silent with `quiet`.
    pub fn new(plan: &RunSpec, quiet: bool, steps: u64) -> Self {
        let planned: u64 = plan.stages.iter().map(|s| s.max_steps()).sum();
        let bar = progress_bar(quiet, &plan.name, planned);
        bar.set_position(steps);
        Self {
            name: plan.name.clone(),
            quiet,
            bar,
            wall0: Instant::now(),
            steps0: steps,
        }
    }

    /// A line for the user (above the bar).
    pub fn say(&self, line: &str) {
        if !self.quiet {
            self.bar.suspend(|| eprintln!("[{}] {line}", self.name));
        }
    }

    /// Moves the bar after a step (every 64 steps).
    pub fn progress(&self, steps: u64, time: f64, stage: &str, particles: usize) {
        if !steps.is_multiple_of(64) {
            return;
        }
        self.bar
            .set_position(steps.min(self.bar.length().unwrap_or(steps)));
        let rate = (steps - self.steps0) as f64 / self.wall0.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!(
            "t = {time:.4} s | {stage} | N = {particles} | {rate:.0} steps/s"
        ));
    }

    /// Reports a stage event.
    pub fn stage_event(&self, event: &StageEvent, scales: &Scales) {
        let u = &scales.units;
        match event {
            StageEvent::ExtractionStarted { time, top, below } => self.say(&format!(
                "extraction starts at t = {time:.4} s: H0 = {:.2} d, candidates below z = {:.2} d",
                u.length(*top),
                u.length(*below)
            )),
            StageEvent::Ended {
                report,
                now,
                max_steps,
            } => {
                if report.converged.is_some() || *max_steps > 0 {
                    // Steps the bar planned but will not run.
                    let unused = max_steps.saturating_sub(report.steps);
                    if let Some(len) = self.bar.length() {
                        self.bar.set_length(len.saturating_sub(unused));
                    }
                }
                let how = match report.converged {
                    Some(true) => "criterion met",
                    Some(false) => "max_time reached, criterion NOT met",
                    None => "done",
                };
                self.say(&format!(
                    "{}: {how} after {:.4} s ({} steps); N = {}, top = {:.2} d, Z = {:.2}, \
                     KE/N = {:.2e} m g d",
                    report.name,
                    report.duration,
                    report.steps,
                    now.particles,
                    u.length(now.top),
                    now.coordination,
                    now.kinetic_energy / now.particles.max(1) as f64 / scales.mgd()
                ));
                // A stage of no steps (set_contact, set_wall) leaves the packing as the stage
                // before it did: its check would only repeat that warning.
                if let Some(check) = report
                    .stability
                    .filter(|c| c.failing() > 0 && report.steps > 0)
                {
                    // Edge and wall spheres that fail spin up until their rolling contacts
                    // slip: a local artefact, reported, not refused (see observe::stability).
                    self.say(&format!("warning: {}", check.describe()));
                }
            }
        }
    }

    /// Wall time of this session so far, s.
    pub fn elapsed(&self) -> f64 {
        self.wall0.elapsed().as_secs_f64()
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn progress_bar(quiet: bool, name: &str, planned: u64) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(planned), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:28}] {percent:>3}% {msg} | ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("[{name}]"));
    bar
}

/// The constants of a new run: the contact law, t_col and e, the stability margin.
pub fn print_header(spec: &RunSpec, d: &Derived, n: usize) {
    let c = &d.contact;
    let law = match c.model.normal {
        crate::world::NormalLaw::Linear => format!(
            "k = {} N/m, γ_n = {} N s/m, k_t = {:.6} N/m, γ_t = {:.6e} N s/m, μ_p = {}, \
             k_r = {:.6} N/m, γ_r = {:.6e} N s/m, μ_r = {} (arm {:?})",
            c.normal_stiffness,
            c.normal_damping,
            c.tangential_stiffness,
            c.tangential_damping,
            c.sliding_friction,
            c.rolling_stiffness,
            c.rolling_damping,
            c.rolling_friction,
            c.rolling_arm
        ),
        crate::world::NormalLaw::Hertz => format!(
            "{}: E* = {:.6e} Pa, G* = {:.6e} Pa, e = {}, damping coefficient {:.6}, μ_p = {}",
            c.model.describe(),
            c.contact_modulus,
            c.contact_shear_modulus,
            c.restitution,
            c.hertz_damping,
            c.sliding_friction
        ),
    };
    let law = match c.model.cohesion {
        crate::world::CohesionLaw::None => law,
        crate::world::CohesionLaw::Sjkr => format!(
            "{law}; cohesion sjkr, k_c = {} J/m³",
            c.cohesion_energy_density
        ),
        crate::world::CohesionLaw::Jkr => {
            format!("{law}; cohesion jkr, w = {} J/m²", c.surface_energy)
        }
        crate::world::CohesionLaw::LinearAdhesive => format!(
            "{law}; cohesion linear_adhesive, f_a = {} N, k_a = {} N/m",
            c.adhesion_force, c.adhesion_stiffness
        ),
    };
    let law = match c.model.rolling {
        crate::world::RollingLaw::Epsd2 => {
            format!("{law}; rolling epsd2, μ_r = {}", c.rolling_friction)
        }
        _ => law,
    };
    let law = match c.model.twisting {
        crate::world::TwistingLaw::None => law,
        crate::world::TwistingLaw::Sds => format!(
            "{law}; twisting sds, κ_k = {}, κ_γ = {}, μ_o = {}",
            c.twisting_stiffness_ratio, c.twisting_damping_ratio, c.twisting_friction
        ),
    };
    let law = match c.own_law() {
        None => law,
        Some((part, values)) => {
            let values: Vec<String> = part
                .parameters()
                .iter()
                .zip(values)
                .map(|(q, v)| format!("{} = {v}{}", q.name, crate::units::unit_suffix(q.unit)))
                .collect();
            format!(
                "{law}; {} {} (own part: {}), {}",
                part.kind().option(),
                part.name(),
                part.description(),
                values.join(", ")
            )
        }
    };
    eprintln!(
        "[{}] {n} particles, {} walls, dt = {:e} s; contact: {law}",
        spec.name,
        spec.walls.len(),
        spec.dt,
    );
    for line in &d.laws {
        eprintln!("[{}]   laws {line}", spec.name);
    }
    for (what, col) in [("particle–particle", d.pair), ("particle–wall", d.wall)] {
        match col {
            Some(c) => eprintln!(
                "[{}]   {what}: t_col = {:.4e} s ({:.1} steps){}, e = {:.3}",
                spec.name,
                c.collision_time,
                c.collision_time / spec.dt,
                c.impact_speed
                    .map(|v| format!(" at an impact of {v:.3} m/s"))
                    .unwrap_or_default(),
                c.restitution
            ),
            None => eprintln!("[{}]   {what}: overdamped (no rebound)", spec.name),
        }
    }
    eprintln!(
        "[{}]   stability limit {:.4e} s ({}); dt is {:.2} of it",
        spec.name,
        d.stability_limit,
        d.stiffest,
        spec.dt / d.stability_limit
    );
    if let Some(t) = d.rayleigh_time_step {
        eprintln!(
            "[{}]   Rayleigh time step {t:.4e} s (dt is {:.3} of it)",
            spec.name,
            spec.dt / t
        );
    }
    for w in &d.worst_cases {
        let verdict = if w.lambda < crate::observe::stability::LIMIT {
            "passes"
        } else {
            "FAILS (a warning: a packing's own spheres are checked when it has settled)"
        };
        eprintln!(
            "[{}]   whole-sphere check, {}: λ = {:.2} at dt (stable below 4, for dt < {:.3e} s): \
             {verdict}",
            spec.name, w.case, w.lambda, w.limit
        );
    }
}

/// The summary of a finished run: rate, stages, files, and the profile if asked for.
pub fn print_summary(m: &Manifest, dir: &Path, steps: u64, wall: f64, profile: bool) {
    let rate = steps as f64 * m.particles.max(1) as f64 / wall.max(1e-9);
    println!("── run {} finished ──", m.name);
    println!(
        "  {} steps to t = {:.4} s in {:.1} s wall ({:.2} M particle-steps/s at the final N = {}), {} neighbour rebuilds",
        steps,
        m.time,
        wall,
        rate / 1e6,
        m.particles,
        m.rebuilds
    );
    for s in &m.stages {
        let extra = match (s.converged, s.extraction) {
            (Some(false), _) => " (criterion not met)".to_string(),
            (_, Some((h0, z, n))) => {
                format!(" (H0 = {h0:.4e} m, candidates z < {z:.4e} m, {n} removed)")
            }
            _ => String::new(),
        };
        println!(
            "  stage {:<14} {:>9.4} s {:>8} steps, N = {}{extra}",
            s.name, s.duration, s.steps, s.particles
        );
    }
    println!("  wrote {}: {}", dir.display(), m.files.join(", "));
    if profile {
        let total: f64 = m.profile.iter().map(|p| p.1).sum();
        println!("  profile (wall time per schedule stage):");
        for (name, t) in &m.profile {
            println!(
                "    {name:<20} {:>9.3} s {:>6.1} %",
                t,
                100.0 * t / total.max(1e-12)
            );
        }
    }
}
