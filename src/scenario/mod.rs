//! Scenarios: Rhai scripts that build runs (system, set-up, outputs, stages) and execute them,
//! so that nothing is recompiled to change the box, the filling, the friction sweep or the
//! stopping criteria. The API is documented in `scenarios/README.md`.
//!
//! - [`options`] reads the option maps scripts pass;
//! - [`api`] registers the script functions, which build a [`RunSpec`](crate::run::plan::RunSpec)
//!   and hand it to [`run::execute`](crate::run::execute);
//! - [`results`] runs a plan (`run.execute()`) and reads what it left;
//! - [`criteria`] gives `run_until` closures the observables.
//!
//! A [`Session`] is one invocation of `unjam SCRIPT`: the output root, the `--set`
//! overrides, the parameters the script declared, and the run names already used.

pub mod api;
pub mod boundaries;
pub mod checks;
pub mod criteria;
pub mod launch;
pub mod mesh;
pub mod options;
pub mod own_parts;
pub mod paper;
pub mod results;
pub mod shear;
pub mod sizes;
pub mod species;

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use rhai::{Dynamic, Engine, EvalAltResult, Position};

pub use crate::run::RunEnv;

use crate::error::{ErrorKind, UnjamError};
use crate::io::atomic::write_atomic;

/// A script error with its place: `file:line:column: message`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptError {
    /// Script file.
    pub file: String,
    /// Line, if known.
    pub line: Option<usize>,
    /// Column, if known.
    pub column: Option<usize>,
    /// What and why.
    pub message: String,
    /// What kind of failure (a script's own errors are bad input).
    pub kind: ErrorKind,
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "{}:{l}:{c}: {}", self.file, self.message),
            (Some(l), None) => write!(f, "{}:{l}: {}", self.file, self.message),
            _ => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for ScriptError {}

pub use crate::run::manifest::SessionRecord;

/// Script operations allowed by default before a script is stopped as runaway (an endless
/// `loop {}` at top level or in a criterion): about 10–60 s of pure script work; a whole
/// paper sweep takes well under a million.
pub const DEFAULT_MAX_OPERATIONS: u64 = 200_000_000;

/// One invocation of a script.
pub struct Session {
    env: RunEnv,
    max_operations: u64,
    overrides: BTreeMap<String, Dynamic>,
    declared: Mutex<BTreeMap<String, String>>,
    names: Mutex<Vec<String>>,
    /// Every run the script built, with the file and line of its `new_run`: one never
    /// executed is an error at that line when the script ends.
    built: Mutex<Vec<Built>>,
}

/// A run the script built, and where.
struct Built {
    name: String,
    usage: Arc<std::sync::atomic::AtomicU8>,
    source: Option<String>,
    position: Position,
}

impl Session {
    /// A session with run environment `env`; `env.overrides` are `name=value` strings whose
    /// values are Rhai expressions (`0.5`, `[0.2, 0.9]`, `"quick"`) or bare words (strings).
    pub fn new(env: RunEnv) -> Result<Self, String> {
        let engine = Engine::new();
        let mut overrides = BTreeMap::new();
        for o in &env.overrides {
            let Some((k, v)) = o.split_once('=') else {
                return Err(format!("--set {o}: expected NAME=VALUE"));
            };
            let k = k.trim();
            if k.is_empty() {
                return Err(format!("--set {o}: empty name"));
            }
            if overrides.contains_key(k) {
                let first = env
                    .overrides
                    .iter()
                    .find(|x| x.split_once('=').is_some_and(|(a, _)| a.trim() == k))
                    .cloned()
                    .unwrap_or_default();
                return Err(format!(
                    "`{k}` is set twice ({first} and {o}; `--seed N` sets `seed` too): give \
                     each parameter once"
                ));
            }
            let v = v.trim();
            let value = match engine.eval_expression::<Dynamic>(v) {
                Ok(value) => value,
                // A bare word (`quick`, `paper-2`) is a string; anything else that does not
                // parse (`[1,`, `0.5.`, `"a`) is a typo, named with Rhai's reason.
                Err(_) if is_bare_word(v) => Dynamic::from(v.to_string()),
                Err(e) => {
                    let why = e.to_string();
                    let why = why.split(" (line").next().unwrap_or(&why);
                    return Err(format!(
                        "--set {k}={v}: `{v}` is not a value ({why}); give a number (0.5), an \
                         array ([0.2, 0.9]), a quoted string (\"a b\") or a bare word"
                    ));
                }
            };
            overrides.insert(k.to_string(), value);
        }
        Ok(Self {
            env,
            max_operations: DEFAULT_MAX_OPERATIONS,
            overrides,
            declared: Mutex::new(BTreeMap::new()),
            names: Mutex::new(Vec::new()),
            built: Mutex::new(Vec::new()),
        })
    }

    /// Allows `n` script operations (0: no limit) instead of [`DEFAULT_MAX_OPERATIONS`].
    pub fn with_max_operations(mut self, n: u64) -> Self {
        self.max_operations = n;
        self
    }

    /// The run environment.
    pub fn env(&self) -> &RunEnv {
        &self.env
    }

    /// `param(name, default)`: the `--set` value of `name` if given (converted to the
    /// default's type: an integer becomes a float, a single value becomes a one-element array
    /// for an array default), else `default`.
    pub fn param(&self, name: &str, default: Dynamic) -> options::ScriptResult<Dynamic> {
        let value = match self.overrides.get(name) {
            None => default.clone(),
            Some(v) => coerce(name, v.clone(), &default)?,
        };
        self.declared
            .lock()
            .map_err(|_| "poisoned".to_string())?
            .insert(name.to_string(), value.to_string());
        Ok(value)
    }

    /// Parameters declared so far, with their values.
    pub fn declared(&self) -> BTreeMap<String, String> {
        self.declared.lock().map(|d| d.clone()).unwrap_or_default()
    }

    /// Errors if a `--set` names a parameter the script has not declared (so far).
    pub fn check_overrides_declared(&self) -> Result<(), String> {
        let d = self.declared();
        for k in self.overrides.keys() {
            if !d.contains_key(k) {
                let known: Vec<&str> = d.keys().map(|s| s.as_str()).collect();
                return Err(format!(
                    "--set {k}: the script declares no parameter `{k}` with param(\"{k}\", …) \
                     (declared: {})",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ));
            }
        }
        Ok(())
    }

    /// Notes a run `name` built by `new_run` at `position` of `source` (None: the script
    /// itself), with the usage its verbs note.
    fn note_built(
        &self,
        name: &str,
        usage: Arc<std::sync::atomic::AtomicU8>,
        source: Option<String>,
        position: Position,
    ) {
        if let Ok(mut b) = self.built.lock() {
            b.push(Built {
                name: name.to_string(),
                usage,
                source,
                position,
            });
        }
    }

    /// The first run given stages and never executed (nor its initial state hashed): its
    /// name, source (None: the script) and place. A run with no stage is a plan being
    /// looked at, not a run forgotten.
    fn unexecuted(&self) -> Option<(String, Option<String>, Position)> {
        let built = self.built.lock().ok()?;
        built
            .iter()
            .find(|b| b.usage.load(std::sync::atomic::Ordering::Relaxed) == api::PLANNED)
            .map(|b| (b.name.clone(), b.source.clone(), b.position))
    }

    fn claim_name(&self, name: &str) -> options::ScriptResult<()> {
        let mut names = self.names.lock().map_err(|_| "poisoned".to_string())?;
        if names.iter().any(|n| n == name) {
            return options::fail(
                "new_run",
                format!(
                    "a run named `{name}` exists already in this script: each run needs its own name (its folder)"
                ),
            );
        }
        names.push(name.to_string());
        Ok(())
    }
}

/// What a value is, in a user's words.
fn kind(v: &Dynamic) -> &'static str {
    if v.is_int() {
        "an integer"
    } else if v.is_float() {
        "a number"
    } else if v.is_string() {
        "a string"
    } else if v.is_array() {
        "an array"
    } else if v.is_bool() {
        "true or false"
    } else if v.is_map() {
        "a map"
    } else {
        "a value of another type"
    }
}

/// A word that `--set` takes as a string without quotes: letters, digits, `_`, `-`, `.` and
/// `/`, starting with a letter, `_`, `.` or `/` (so `0.5.` or `-x` are not words).
fn is_bare_word(v: &str) -> bool {
    v.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || "_./".contains(c))
        && v.chars().all(|c| c.is_alphanumeric() || "_-./".contains(c))
}

fn coerce(name: &str, v: Dynamic, default: &Dynamic) -> options::ScriptResult<Dynamic> {
    let bad = |v: &Dynamic| -> options::ScriptResult<Dynamic> {
        options::fail(
            "param",
            format!(
                "--set {name}={v}: expected {} like the default `{default}`, got {}",
                kind(default),
                kind(v)
            ),
        )
    };
    if default.is_float() {
        return options::as_f64(&v)
            .map(Dynamic::from)
            .map_or_else(|| bad(&v), Ok);
    }
    if default.is_int() {
        // 1e3 is an integer too (a float with no fraction, in range).
        return match v.as_float() {
            Ok(f) if f.fract() == 0.0 && f.abs() < 9.0e15 => Ok(Dynamic::from(f as i64)),
            _ if v.is_int() => Ok(v),
            _ => bad(&v),
        };
    }
    if default.is_array() {
        let arr = if v.is_array() {
            v.cast::<rhai::Array>()
        } else {
            vec![v]
        };
        let first = default.clone().cast::<rhai::Array>().into_iter().next();
        return Ok(match first {
            Some(f) => arr
                .into_iter()
                .map(|x| coerce(name, x, &f))
                .collect::<Result<rhai::Array, _>>()?
                .into(),
            None => arr.into(),
        });
    }
    if default.is_string() {
        return Ok(v.to_string().into());
    }
    if default.is_bool() {
        return if v.is_bool() { Ok(v) } else { bad(&v) };
    }
    Ok(v)
}

/// Runs the script `path` (source `text`) in `session`; returns the script's value.
pub fn run_script(path: &Path, text: &str, session: Session) -> Result<Dynamic, ScriptError> {
    let session = Arc::new(session);
    let file = path.display().to_string();
    // A byte-order mark (editors on some systems save one) is not part of the script.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut engine = Engine::new();
    engine.set_max_expr_depths(256, 256);
    engine.set_max_operations(session.max_operations);
    engine.set_max_call_levels(64);
    let limit = session.max_operations;
    // `import "lib/column" as column;` and `read_csv("table.csv")` resolve next to the
    // script.
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    engine.set_module_resolver(rhai::module_resolvers::FileModuleResolver::new_with_path(
        base,
    ));
    let prefix = file.clone();
    // The script's own output is printed even with --quiet (by rank 0 alone over MPI).
    let speak = !launch::follower();
    engine.on_print(move |s| {
        if speak {
            println!("{s}")
        }
    });
    engine.on_debug(move |s, _, pos| {
        if speak {
            eprintln!("{prefix}:{pos}: {s}")
        }
    });
    api::register(&mut engine, session.clone());
    results::register(&mut engine, session.clone());
    boundaries::register(&mut engine);
    shear::register(&mut engine);
    species::register(&mut engine);
    criteria::register(&mut engine);
    paper::register(&mut engine);
    results::register_read(&mut engine, base.to_path_buf());
    mesh::register_mesh(&mut engine, base.to_path_buf());
    let ast = engine.compile(text).map_err(|e| {
        let (line, column) = place(e.1);
        ScriptError {
            file: file.clone(),
            line,
            column,
            message: e.0.to_string(),
            kind: ErrorKind::InvalidParameter,
        }
    })?;
    // An empty file, or one of line comments only.
    let blank = text
        .lines()
        .map(str::trim)
        .all(|l| l.is_empty() || l.starts_with("//"));
    if blank {
        return Err(ScriptError {
            file: file.clone(),
            line: None,
            column: None,
            message: "the script is empty: it builds and runs nothing (see scenarios/quick.rhai \
                      for a run)"
                .into(),
            kind: ErrorKind::InvalidParameter,
        });
    }
    let value = engine
        .eval_ast::<Dynamic>(&ast)
        .map_err(|e| describe(&file, &e, limit))?;
    if let Some((name, source, position)) = session.unexecuted() {
        let (line, column) = place(position);
        return Err(ScriptError {
            file: match source.as_deref() {
                None | Some("") => file.clone(),
                Some(s) if s.ends_with(".rhai") => s.to_string(),
                Some(s) => format!("{s}.rhai"),
            },
            line,
            column,
            message: format!(
                "new_run: run \"{name}\" is built here and given stages but never executed: \
                 end its set-up with `r.execute()`"
            ),
            kind: ErrorKind::InvalidParameter,
        });
    }
    session
        .check_overrides_declared()
        .map_err(|message| ScriptError {
            file: file.clone(),
            line: None,
            column: None,
            message,
            kind: ErrorKind::InvalidParameter,
        })?;
    Ok(value)
}

fn place(p: Position) -> (Option<usize>, Option<usize>) {
    (p.line(), p.position())
}

/// The innermost error and its place (a runtime error inside a script function reports the
/// line inside it, and names the function; inside a function of an imported module, the file
/// is the module's).
fn describe(file: &str, e: &EvalAltResult, limit: u64) -> ScriptError {
    match e {
        EvalAltResult::ErrorInFunctionCall(name, source, inner, pos) => {
            // A module's source is its import path (`lib/column`): name its file.
            let module = match source.as_str() {
                "" => file.to_string(),
                s if s.ends_with(".rhai") => s.to_string(),
                s => format!("{s}.rhai"),
            };
            let mut d = describe(&module, inner, limit);
            if d.line.is_none() {
                (d.line, d.column) = place(*pos);
            }
            if !name.starts_with("anon$") {
                d.message = format!("{} (in function `{name}`)", d.message);
            }
            d
        }
        EvalAltResult::ErrorRuntime(v, pos) => {
            let (line, column) = place(*pos);
            // A run's own error keeps its kind (see `api::carry`).
            let (message, kind) = match v.clone().try_cast::<UnjamError>() {
                Some(u) => (u.message, u.kind),
                None => (v.to_string(), ErrorKind::InvalidParameter),
            };
            ScriptError {
                file: file.to_string(),
                line,
                column,
                message,
                kind,
            }
        }
        other => {
            let (line, column) = place(other.position());
            let mut message = other.to_string();
            if let Some(k) = message.rfind(" (line ") {
                message.truncate(k);
            }
            if matches!(other, EvalAltResult::ErrorTooManyOperations(_)) {
                message = format!(
                    "the script ran more than {limit} operations and was stopped (an endless \
                     loop?); allow more with --max-operations N"
                );
            }
            if matches!(other, EvalAltResult::ErrorStackOverflow(_)) {
                message = "functions call each other more than 64 deep (endless recursion?)".into();
            }
            ScriptError {
                file: file.to_string(),
                line,
                column,
                message,
                kind: ErrorKind::InvalidParameter,
            }
        }
    }
}

/// Picks the output root for a fresh session: `out` if given (it must not hold runs yet),
/// else `runs/<script stem>`, or the first free `runs/<stem>-2`, `-3`, ….
pub fn choose_out_root(script: &Path, out: Option<&Path>) -> Result<PathBuf, String> {
    let busy = |p: &Path| {
        p.exists()
            && std::fs::read_dir(p)
                .map(|mut d| d.next().is_some())
                .unwrap_or(true)
    };
    if let Some(o) = out {
        if o.exists() && !o.is_dir() {
            return Err(format!(
                "--out {}: that is a file, not a folder; give a folder for the run folders",
                o.display()
            ));
        }
        if busy(o) {
            return Err(format!(
                "{}: the output folder exists and is not empty; use --resume {} to continue it, or another --out",
                o.display(),
                o.display()
            ));
        }
        return Ok(o.to_path_buf());
    }
    let stem = script
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    let base = PathBuf::from("runs").join(&stem);
    if !busy(&base) {
        return Ok(base);
    }
    for k in 2.. {
        let p = PathBuf::from("runs").join(format!("{stem}-{k}"));
        if !busy(&p) {
            return Ok(p);
        }
    }
    unreachable!()
}

/// Creates the output root and records the session in it (`session.ron`, and the script as
/// `scenario.rhai`, which `--resume` runs).
pub fn start_out_root(
    root: &Path,
    script: &Path,
    text: &str,
    overrides: &[String],
) -> Result<(), String> {
    std::fs::create_dir_all(root)
        .map_err(|e| format!("{}: cannot create the output folder: {e}", root.display()))?;
    let rec = SessionRecord {
        script: script.display().to_string(),
        overrides: overrides.to_vec(),
        started: crate::run::manifest::now(),
    };
    let ron = ron::ser::to_string_pretty(&rec, ron::ser::PrettyConfig::default())
        .map_err(|e| e.to_string())?;
    write_atomic(&root.join("session.ron"), ron.as_bytes()).map_err(|e| e.message)?;
    write_atomic(&root.join("scenario.rhai"), text.as_bytes()).map_err(|e| e.message)?;
    Ok(())
}

/// For `--resume DIR`: the output root (DIR, or its parent if DIR is one run's folder), the
/// recorded session and the script text to run.
pub fn open_out_root(dir: &Path) -> Result<(PathBuf, SessionRecord, String), String> {
    let root = if dir.join("manifest.ron").exists() && !dir.join("session.ron").exists() {
        dir.parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    } else {
        dir.to_path_buf()
    };
    let p = root.join("session.ron");
    let text = std::fs::read_to_string(&p).map_err(|e| {
        format!(
            "{}: {e} (is {} an unjam output folder?)",
            p.display(),
            dir.display()
        )
    })?;
    let rec: SessionRecord = ron::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
    let s = root.join("scenario.rhai");
    let script = std::fs::read_to_string(&s).map_err(|e| format!("{}: {e}", s.display()))?;
    Ok((root, rec, script))
}
