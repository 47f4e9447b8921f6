//! `unjam`: runs a scenario script (`unjam scenarios/paper.rhai`), or continues one
//! (`unjam --resume runs/paper`); `unjam report RUN_DIR...` writes the paper's analysis from
//! run folders. See `scenarios/README.md` for the script API and the outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use unjam::scenario::{
    RunEnv, Session, choose_out_root, open_out_root, run_script, start_out_root,
};

/// Discrete-element simulations of frictional spheres, driven by Rhai scenario scripts.
#[derive(Parser, Debug)]
#[command(name = "unjam", version, about, long_about = None)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// The scenario script (e.g. scenarios/paper.rhai).
    #[arg(required_unless_present = "resume", conflicts_with = "resume")]
    script: Option<PathBuf>,
    /// Override a parameter the script declares with param("NAME", default); VALUE is a
    /// Rhai expression (0.5, [0.2, 0.9], "quick") or a bare word. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Output folder (one sub-folder per run). Default: runs/<script name>, or the first
    /// free runs/<script name>-2, -3, ….
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Shorthand for --set seed=N.
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Continue the runs in DIR (an output folder, or one run's folder): finished runs are
    /// skipped, the others continue from their last checkpoint.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// No progress bar and no summaries (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
    /// Print the wall time per schedule stage at the end of each run.
    #[arg(long)]
    profile: bool,
    /// Script operations allowed before the script is stopped as runaway (an endless loop at
    /// top level or in a criterion); 0: no limit.
    #[arg(long, value_name = "N", default_value_t = unjam::scenario::DEFAULT_MAX_OPERATIONS)]
    max_operations: u64,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The paper's analysis of finished (or running) runs: fits, every figure panel as PNG
    /// and SVG, report.md and report.csv with every number of docs/protocol.md §5 beside the paper's.
    Report {
        /// Run folders, output folders of runs (runs/paper), or folders of those (a job
        /// array's outputs); runs at the same μ_p are averaged over seeds.
        #[arg(required = true, value_name = "RUN_DIR")]
        runs: Vec<PathBuf>,
        /// Where to write (default: <first RUN_DIR>/report).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// The five shipped studies (scenarios/studies/: silo, janssen, repose, mu_i, incline):
    /// Beverloo, Janssen, angle-of-repose, μ(I) and inclined-flow fits from their output
    /// folders under ROOT, written to ROOT/fits.csv, one PNG and SVG per figure, and the
    /// generated blocks of the studies page.
    Studies {
        /// The folder that holds the studies' output folders silo/, janssen/, repose/, mu_i/ and
        /// incline/.
        #[arg(default_value = "results/studies", value_name = "ROOT")]
        root: PathBuf,
        /// The page whose `<!-- studies:NAME -->` blocks are rewritten.
        #[arg(long, default_value = "docs/studies.md", value_name = "FILE")]
        doc: PathBuf,
        /// Where the figures go (inside the page's folder).
        #[arg(long, default_value = "docs/figures/studies", value_name = "DIR")]
        figures: PathBuf,
    },
    /// Pictures of the packing from a run's snapshots: shaded spheres seen from the side,
    /// coloured by contact force (log scale), activity (K > K_c), extraction eligibility or
    /// height; one PNG, or with --frames one per snapshot for a movie.
    Render {
        /// The run folder (it holds particles.pvd).
        #[arg(value_name = "RUN_DIR")]
        run: PathBuf,
        /// Physical time of the snapshot, s (the nearest snapshot is drawn; default: the last).
        #[arg(long, value_name = "T", allow_negative_numbers = true)]
        time: Option<f64>,
        /// force, active, extraction or height.
        #[arg(long, default_value = "force")]
        colour: unjam::report::render::Colouring,
        /// Leave out the front half of the column to show its inside.
        #[arg(long)]
        cut: bool,
        /// Image width, pixels.
        #[arg(long, default_value_t = 600)]
        width: u32,
        /// Output PNG (default: RUN_DIR/render_<colour>_<time>.png).
        #[arg(long, value_name = "FILE.png")]
        out: Option<PathBuf>,
        /// Write every snapshot as DIR/frame_NNNN.png instead of one picture.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["time", "out"])]
        frames: Option<PathBuf>,
    },
    /// Any columns of the runs' series.csv against another, as one PNG and one SVG: one curve
    /// per run and column (a discharge: `--x time_s --y outflow_mass_kg`).
    Plot {
        /// Run folders, or folders of them (as for `report`).
        #[arg(required = true, value_name = "RUN_DIR")]
        runs: Vec<PathBuf>,
        /// The x column (a series.csv header; with --fields, a fields.csv header, by default
        /// the grid's coordinate).
        #[arg(long, value_name = "COLUMN", required_unless_present = "fields")]
        x: Option<String>,
        /// Plot the profiles of this `fields` output (fields.csv), one curve per window.
        #[arg(long, value_name = "NAME")]
        fields: Option<String>,
        /// The y column(s); repeat or separate by commas for several.
        #[arg(long, value_name = "COLUMN", required = true, value_delimiter = ',')]
        y: Vec<String>,
        /// Logarithmic y axis (rows with y ≤ 0 are left out).
        #[arg(long)]
        log: bool,
        /// Logarithmic x axis.
        #[arg(long)]
        log_x: bool,
        /// Points instead of lines.
        #[arg(long)]
        points: bool,
        /// Output file stem, .png and .svg are written (default:
        /// <first RUN_DIR>/plot_<y>_vs_<x>).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Time S steps on a settled packing of N spheres with the paper's parameters (built
    /// once and cached), for one or several schedule variants side by side: particle-steps/s,
    /// ns per particle-step and the wall time per schedule stage.
    Bench {
        /// Spheres in the box (the paper's 24 d × 24 d unless --width).
        #[arg(long, default_value_t = 30_000)]
        particles: usize,
        /// Timed steps (after 200 warm-up steps).
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// μ_p of the packing and the timed steps.
        #[arg(long, default_value_t = 0.5)]
        mu: f64,
        /// Schedule variants to compare, comma-separated: `single` / `multi` (bevy
        /// executor), `skin=D` (Verlet skin in diameters), `kernel=K` (contact kernel:
        /// `scalar`, `batched` = AVX-512 on AMD processors that have it, AVX2 on others,
        /// `batched-widest`, `batched-baseline`,
        /// `batched-avx2`, `batched-avx512`), `rebuild=every` (rebuild the neighbour list at
        /// every step, to time the rebuild as a flowing packing needs it; `rebuild=verlet` is
        /// the default), `law=hertz` (Hertz–Mindlin matched to the packing's mean overlap),
        /// `rolling=none` (the linear law without its rolling spring), `dt=S` (a time step
        /// of its own, s), `walls=mesh` (the box as one mesh of 10 triangles instead of its
        /// five planes), `cells=xyz` (the cell grid stored x fastest and z slowest, instead
        /// of the axis with the fewest cells fastest), joined by `+`
        /// (`single,multi,skin=0.05,multi+skin=0.2,kernel=scalar,law=hertz+dt=5e-6`).
        #[arg(long, default_value = "single", value_delimiter = ',')]
        variants: Vec<String>,
        /// Timed repetitions per variant (the fastest and the median are reported), taken in
        /// rounds: every variant once, then every variant again, so that a drift of the
        /// machine's speed falls on all of them alike.
        #[arg(long, default_value_t = 1)]
        repeat: usize,
        /// Size spread s: diameters uniform in [(1 − s) d, (1 + s) d] (0: the paper's one
        /// size; 0.2: the polydisperse bench, [0.8, 1.2] d).
        #[arg(long, default_value_t = 0.0)]
        size_spread: f64,
        /// Lateral box size in diameters (the paper: 24). 24 √(N / 30 000) keeps the
        /// paper's column height at other N (76 for 300 000); a new width builds its own
        /// packing.
        #[arg(long, default_value_t = 24.0, value_name = "D")]
        width: f64,
        /// Build a wide packing from K × K periodic blocks, each settled once and laid side
        /// by side, then settled whole (minutes for 10⁶ spheres). Default ⌊width / 24⌋; 1
        /// settles the whole box from its fill.
        #[arg(long, value_name = "K")]
        tiles: Option<usize>,
        /// Folder of the cached settled packings (default: $UNJAM_CACHE, else
        /// $XDG_CACHE_HOME/unjam, else ~/.cache/unjam).
        #[arg(long, value_name = "DIR")]
        cache: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    // `-V` names the commit the binary was built from, as run manifests do.
    let version: &'static str = Box::leak(
        unjam::run::manifest::code_version()
            .trim_start_matches("unjam ")
            .to_string()
            .into_boxed_str(),
    );
    if let Some(why) = spaced_or_doubled(&std::env::args().skip(1).collect::<Vec<_>>()) {
        eprintln!("error: {why}");
        return ExitCode::from(2);
    }
    let cli = match Cli::command()
        .version(version)
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Some(Command::Report { runs, out }) => report(&runs, out),
        Some(Command::Studies { root, doc, figures }) => studies(root, doc, figures),
        Some(Command::Plot {
            runs,
            x,
            fields,
            y,
            log,
            log_x,
            points,
            out,
        }) => {
            let what = unjam::report::series_plot::SeriesPlot {
                x: x.unwrap_or_default(),
                y,
                log_y: log,
                log_x,
                points,
            };
            plot(&runs, &what, fields.as_deref(), out)
        }
        Some(Command::Render {
            run,
            time,
            colour,
            cut,
            width,
            out,
            frames,
        }) => render(&run, time, colour, cut, width, out, frames),
        Some(Command::Bench {
            particles,
            steps,
            threads,
            mu,
            variants,
            repeat,
            cache,
            size_spread,
            width,
            tiles,
        }) => bench(
            particles,
            steps,
            threads,
            mu,
            &variants,
            (repeat, size_spread, width, tiles),
            cache,
        ),
        None => run(cli),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// A failed command: the message, and the exit code of its kind (`ErrorKind::exit_code`, the
/// table in docs/architecture.md).
struct Failure {
    message: String,
    code: u8,
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Self { message, code: 1 }
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Self {
        message.to_string().into()
    }
}

impl From<unjam::UnjamError> for Failure {
    fn from(e: unjam::UnjamError) -> Self {
        Self {
            code: e.kind.exit_code(),
            message: e.message,
        }
    }
}

impl From<unjam::scenario::ScriptError> for Failure {
    fn from(e: unjam::scenario::ScriptError) -> Self {
        Self {
            code: e.kind.exit_code(),
            message: e.to_string(),
        }
    }
}

/// Two command-line slips that clap would name as something else: `--set NAME = VALUE` with
/// spaces (clap takes `=` for a subcommand), a negative number after `--seed` or
/// `--max-operations` (clap takes it for a flag), and two scripts.
fn spaced_or_doubled(args: &[String]) -> Option<String> {
    for w in args.windows(3) {
        if w[0] == "--set" && !w[1].contains('=') && (w[2] == "=" || w[2].starts_with('=')) {
            return Some(format!(
                "--set {} {}: write NAME=VALUE without spaces (--set {}=…)",
                w[1], w[2], w[1]
            ));
        }
    }
    for w in args.windows(2) {
        let negative = w[1].starts_with('-') && w[1][1..].parse::<f64>().is_ok();
        if (w[0] == "--seed" || w[0] == "--max-operations") && negative {
            return Some(format!("{} {}: give a whole number ≥ 0", w[0], w[1]));
        }
    }
    // Scripts are the arguments that end in .rhai and are not the value of an option.
    let scripts: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(k, a)| a.ends_with(".rhai") && (*k == 0 || !args[k - 1].starts_with("--")))
        .map(|(_, a)| a)
        .collect();
    if scripts.len() > 1 {
        return Some(format!(
            "{} and {}: one script per command (run them one after the other)",
            scripts[0], scripts[1]
        ));
    }
    None
}

/// Refuses an output folder given as `flag` that is an existing file.
fn not_a_file(flag: &str, dir: &std::path::Path) -> Result<(), Failure> {
    if dir.is_file() {
        return Err(format!("{flag} {}: is a file, not a folder", dir.display()).into());
    }
    Ok(())
}

fn report(runs: &[PathBuf], out: Option<PathBuf>) -> Result<(), Failure> {
    if let Some(o) = &out {
        not_a_file("--out", o)?;
    }
    let out = match out {
        Some(o) => o,
        None => {
            let o = runs[0].join("report");
            // A run of the folder may itself be named "report": do not write into it.
            if o.join("manifest.ron").exists() {
                return Err(format!(
                    "{}: a run's folder (a run named \"report\"), where the report would go by \
                     default: give --out DIR",
                    o.display()
                )
                .into());
            }
            o
        }
    };
    let r = unjam::report::report(runs, &out)?;
    eprintln!(
        "unjam report: {} runs → {} ({} files; open report.md)",
        r.runs,
        r.out.display(),
        r.files.len()
    );
    Ok(())
}

fn studies(root: PathBuf, doc: PathBuf, figures: PathBuf) -> Result<(), Failure> {
    if !root.is_dir() {
        return Err(format!(
            "{}: no such folder of study runs (run from the project's folder, where \
             results/studies is, or give ROOT)",
            root.display()
        )
        .into());
    }
    let opts = unjam::report::studies::Options { root, doc, figures };
    let w = unjam::report::studies::studies(&opts)?;
    for why in &w.skipped {
        eprintln!("unjam studies: left out (not finished): {why}");
    }
    let runs: Vec<String> = w.runs.iter().map(|(s, n)| format!("{s} {n}")).collect();
    eprintln!(
        "unjam studies: runs read: {}; {} files written ({})",
        runs.join(", "),
        w.files.len(),
        opts.doc.display()
    );
    Ok(())
}

fn plot(
    runs: &[PathBuf],
    what: &unjam::report::series_plot::SeriesPlot,
    fields: Option<&str>,
    out: Option<PathBuf>,
) -> Result<(), Failure> {
    use unjam::report::{field_plot, series_plot};
    let stem = out
        .map(|o| o.with_extension(""))
        .unwrap_or_else(|| match fields {
            Some(name) => field_plot::default_stem(runs, name, what),
            None => series_plot::default_stem(runs, what),
        });
    // The figures' folder is made, as a run makes its own.
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("--out: cannot make the folder {}: {e}", parent.display()))?;
    }
    let files = match fields {
        Some(name) => field_plot::plot_fields(runs, name, what, &stem)?,
        None => series_plot::plot_series(runs, what, &stem)?,
    };
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    eprintln!("unjam plot: {}", names.join(", "));
    Ok(())
}

fn render(
    run: &std::path::Path,
    time: Option<f64>,
    colour: unjam::report::render::Colouring,
    cut: bool,
    width: u32,
    out: Option<PathBuf>,
    frames: Option<PathBuf>,
) -> Result<(), Failure> {
    if !(16..=8192).contains(&width) {
        return Err(format!("--width {width}: use 16 … 8192 pixels").into());
    }
    if let Some(t) = time
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(format!("--time {t}: give the time of a snapshot, s (≥ 0)").into());
    }
    // An output folder of several runs, given for one run's folder: name its runs.
    if !run.join("particles.pvd").exists()
        && let Ok(entries) = std::fs::read_dir(run)
    {
        let mut runs: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter(|e| e.path().join("particles.pvd").exists())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        runs.sort();
        if !runs.is_empty() {
            return Err(format!(
                "{}: an output folder; render draws one run: give one of its run folders ({})",
                run.display(),
                runs.iter()
                    .map(|r| run.join(r).display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
            .into());
        }
    }
    let opts = unjam::report::render::RenderOptions { colour, cut, width };
    let t0 = std::time::Instant::now();
    if let Some(dir) = frames {
        not_a_file("--frames", &dir)?;
        let files = unjam::report::render::render_frames(run, &opts, &dir)?;
        eprintln!(
            "unjam render: {} frames → {} in {:.1} s",
            files.len(),
            dir.display(),
            t0.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let (t, _) = unjam::report::render::pick_snapshot(run, time)?;
    let name = format!("render_{colour:?}_{t:.3}s.png").to_lowercase();
    let out = out.unwrap_or_else(|| run.join(name));
    unjam::report::render::render_run(run, Some(t), &opts, &out)?;
    eprintln!(
        "unjam render: t = {t} s → {} in {:.2} s",
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn thread_count(threads: Option<usize>) -> Result<usize, String> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    match threads {
        Some(0) => Err("--threads 0: need at least one thread".into()),
        // More threads than cores only wait on each other (the results do not change).
        Some(n) if n > 4 * cores => Err(format!(
            "--threads {n}: this machine has {cores} cores; use at most {} threads",
            4 * cores
        )),
        Some(n) => Ok(n),
        None => Ok(cores),
    }
}

#[allow(clippy::too_many_arguments)]
fn bench(
    particles: usize,
    steps: u64,
    threads: Option<usize>,
    mu: f64,
    variants: &[String],
    (repeat, size_spread, width_d, tiles): (usize, f64, f64, Option<usize>),
    cache: Option<PathBuf>,
) -> Result<(), Failure> {
    let cache = cache.unwrap_or_else(unjam::bench::default_cache);
    let ranks = unjam::scenario::launch::start_ranks()?;
    let lead = ranks.as_ref().is_none_or(|r| r.rank() == 0);
    let opts = unjam::bench::BenchOptions {
        particles,
        steps,
        threads: thread_count(threads)?,
        mu,
        variants: variants
            .iter()
            .map(|v| unjam::bench::Variant::parse(v))
            .collect::<Result<_, _>>()?,
        cache,
        repeat,
        size_spread,
        width_d,
        tiles: tiles.unwrap_or_else(|| unjam::simulation::tile::tiles_for(width_d)),
        ranks: ranks.clone(),
    };
    // Over ranks, rank 0 speaks for all.
    let results = unjam::bench::bench(&opts, &mut |line| {
        if lead {
            eprintln!("unjam bench: {line}")
        }
    });
    match results {
        Ok(results) if lead => print!("{}", unjam::bench::format_results(&opts, &results)),
        Ok(_) => {}
        Err(e) if ranks.is_some() => {
            let f = Failure::from(e);
            unjam::scenario::launch::end_ranks(&f.message, f.code);
            return Err(f);
        }
        Err(e) => return Err(e.into()),
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    let threads = thread_count(cli.threads)?;
    let ranks = unjam::scenario::launch::start_ranks()?;
    let follower = ranks.as_ref().is_some_and(|r| r.rank() > 0);
    let abort_at_step = std::env::var("UNJAM_ABORT_AT_STEP")
        .ok()
        .and_then(|s| s.parse().ok());
    let (root, script, text, overrides, resume) = if let Some(dir) = &cli.resume {
        if !cli.set.is_empty() || cli.seed.is_some() || cli.out.is_some() {
            return Err("--resume continues a run with the script and --set values it was started with; it takes no --set, --seed or --out".into());
        }
        let (root, rec, copy) = open_out_root(dir)?;
        // Run the original script when it is still there (its imports resolve next to it);
        // a changed script is caught by the checkpoints, which compare the plan they hold.
        let original = PathBuf::from(&rec.script);
        let (script, text) = match std::fs::read_to_string(&original) {
            Ok(t) => {
                if t != copy && !cli.quiet {
                    eprintln!(
                        "warning: {} changed since the run started (the copy is {})",
                        original.display(),
                        root.join("scenario.rhai").display()
                    );
                }
                (original, t)
            }
            Err(_) => (root.join("scenario.rhai"), copy),
        };
        (root, script, text, rec.overrides, true)
    } else {
        let script = cli
            .script
            .clone()
            .expect("clap requires a script without --resume");
        let text =
            std::fs::read_to_string(&script).map_err(|e| format!("{}: {e}", script.display()))?;
        let mut overrides = cli.set.clone();
        if let Some(seed) = cli.seed {
            overrides.push(format!("seed={seed}"));
        }
        // Rank 0 makes the output folder; the others make theirs below.
        let root = if follower {
            PathBuf::new()
        } else {
            let root = choose_out_root(&script, cli.out.as_deref())?;
            start_out_root(&root, &script, &text, &overrides)?;
            root
        };
        (root, script, text, overrides, false)
    };
    let root = match &ranks {
        Some(r) => unjam::scenario::launch::rank_root(r, &root, resume, |p| {
            start_out_root(p, &script, &text, &overrides)
        })?,
        None => root,
    };
    let quiet = cli.quiet || follower;
    if !quiet {
        eprintln!("unjam: {} → {}", script.display(), root.display());
    }
    let env = RunEnv {
        out_root: root,
        threads,
        quiet,
        profile: cli.profile,
        resume,
        abort_at_step,
        script: script.display().to_string(),
        overrides: overrides.clone(),
        extensions: unjam::run::extension::Extensions(
            ranks
                .clone()
                .map(|r| {
                    std::sync::Arc::new(r) as std::sync::Arc<dyn unjam::run::extension::Extension>
                })
                .into_iter()
                .collect(),
        ),
    };
    let out_root = env.out_root.clone();
    let result = Session::new(env)
        .map_err(Failure::from)
        .and_then(|session| {
            let session = session.with_max_operations(cli.max_operations);
            run_script(&script, &text, session)
                .map(|_| ())
                .map_err(Failure::from)
        });
    if follower {
        let _ = std::fs::remove_dir_all(&out_root);
    } else if result.is_err() && !resume {
        remove_if_no_runs(&out_root);
    }
    if let (Err(f), Some(_)) = (&result, &ranks) {
        // While this rank still holds MPI (its last handle finalises it).
        unjam::scenario::launch::end_ranks(&f.message, f.code);
    }
    result
}

/// A fresh output folder that holds no run yet (the script failed before its first run) is
/// removed again, so that a typo leaves nothing behind.
fn remove_if_no_runs(root: &std::path::Path) {
    let Ok(entries) = std::fs::read_dir(root) else {
        return;
    };
    let only_session = entries.filter_map(|e| e.ok()).all(|e| {
        let n = e.file_name();
        n == "session.ron" || n == "scenario.rhai"
    });
    if only_session {
        let _ = std::fs::remove_dir_all(root);
    }
}
