//! Reading the option maps that scenario functions take (`#{ count: 30000, diameter: 1e-3 }`):
//! typed getters with the function and key in every error, integers accepted where floats are
//! expected, and unknown keys rejected with the list of known ones.

use glam::DVec3;
use rhai::{Dynamic, FnPtr, Map};

/// An error that Rhai turns into a runtime error at the calling line.
pub type ScriptResult<T> = Result<T, Box<rhai::EvalAltResult>>;

/// Builds the error `function: message`.
pub fn fail<T>(function: &str, message: impl std::fmt::Display) -> ScriptResult<T> {
    Err(format!("{function}: {message}").into())
}

/// A required option: `None` becomes the error `function: what`.
pub trait Required<T> {
    /// The value, or the error `function: what` (e.g. "missing `diameter` (m)").
    fn or_missing(self, function: &str, what: &str) -> ScriptResult<T>;
}

impl<T> Required<T> for Option<T> {
    fn or_missing(self, function: &str, what: &str) -> ScriptResult<T> {
        self.map_or_else(|| fail(function, what), Ok)
    }
}

/// A float from an integer or a float.
pub fn as_f64(v: &Dynamic) -> Option<f64> {
    v.as_float()
        .ok()
        .or_else(|| v.as_int().ok().map(|i| i as f64))
}

/// An option map being read by `function`, which knows the keys `known`.
pub struct Opts {
    function: &'static str,
    map: Map,
}

impl Opts {
    /// Checks that every key of `map` is one of `known`.
    pub fn new(function: &'static str, map: Map, known: &[&str]) -> ScriptResult<Self> {
        for key in map.keys() {
            if !known.contains(&key.as_str()) {
                return fail(
                    function,
                    format!("unknown option `{key}` (known: {})", known.join(", ")),
                );
            }
        }
        Ok(Self { function, map })
    }

    /// The script verb these options belong to (for messages).
    pub fn function(&self) -> &'static str {
        self.function
    }

    /// Whether `key` was given.
    pub fn has(&self, key: &str) -> bool {
        self.map.contains_key(key)
    }

    fn wrong<T>(&self, key: &str, expected: &str, v: &Dynamic) -> ScriptResult<T> {
        fail(
            self.function,
            format!("`{key}` must be {expected}, got {} `{v}`", v.type_name()),
        )
    }

    /// An optional number.
    pub fn f64(&self, key: &str) -> ScriptResult<Option<f64>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match as_f64(v) {
                Some(x) if x.is_finite() => Ok(Some(x)),
                Some(x) => fail(self.function, format!("`{key}` = {x} must be finite")),
                None => self.wrong(key, "a number", v),
            },
        }
    }

    /// A required number.
    pub fn req_f64(&self, key: &str, unit: &str) -> ScriptResult<f64> {
        self.f64(key)?
            .or_missing(self.function, &format!("missing `{key}` ({unit})"))
    }

    /// An optional positive number (> 0).
    pub fn positive(&self, key: &str, unit: &str) -> ScriptResult<Option<f64>> {
        match self.f64(key)? {
            Some(x) if x <= 0.0 => fail(
                self.function,
                format!("`{key}` = {x}{} must be positive", with_unit(unit)),
            ),
            x => Ok(x),
        }
    }

    /// An optional non-negative number (≥ 0).
    pub fn non_negative(&self, key: &str, unit: &str) -> ScriptResult<Option<f64>> {
        match self.f64(key)? {
            Some(x) if x < 0.0 => fail(
                self.function,
                format!("`{key}` = {x}{} must be ≥ 0", with_unit(unit)),
            ),
            x => Ok(x),
        }
    }

    /// An optional non-negative integer (an integral float is accepted).
    pub fn count(&self, key: &str) -> ScriptResult<Option<u64>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => {
                if let Ok(i) = v.as_int() {
                    if i < 0 {
                        return fail(self.function, format!("`{key}` = {i} must be ≥ 0"));
                    }
                    return Ok(Some(i as u64));
                }
                match v.as_float() {
                    Ok(x) if x >= 0.0 && x.fract() == 0.0 && x < 9e15 => Ok(Some(x as u64)),
                    _ => self.wrong(key, "a non-negative integer", v),
                }
            }
        }
    }

    /// An optional boolean.
    pub fn bool(&self, key: &str) -> ScriptResult<Option<bool>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_bool()
                .map(Some)
                .or_else(|_| self.wrong(key, "true or false", v)),
        }
    }

    /// An optional string.
    pub fn string(&self, key: &str) -> ScriptResult<Option<String>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) if v.is_string() => Ok(Some(v.to_string())),
            Some(v) => self.wrong(key, "a string", v),
        }
    }

    /// Whether `key` was given as a map `#{ … }`.
    pub fn is_map(&self, key: &str) -> bool {
        self.map.get(key).is_some_and(|v| v.is_map())
    }

    /// An optional array of numbers.
    pub fn numbers(&self, key: &str) -> ScriptResult<Option<Vec<f64>>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match v
                .clone()
                .try_cast::<rhai::Array>()
                .and_then(|a| a.iter().map(as_f64).collect::<Option<Vec<f64>>>())
            {
                Some(x) => match x.iter().position(|c| !c.is_finite()) {
                    None => Ok(Some(x)),
                    Some(k) => fail(
                        self.function,
                        format!("`{key}`[{k}] = {} must be finite", x[k]),
                    ),
                },
                None => self.wrong(key, "an array of numbers", v),
            },
        }
    }

    /// An optional array of strings.
    pub fn strings(&self, key: &str) -> ScriptResult<Option<Vec<String>>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match v.clone().try_cast::<rhai::Array>().and_then(|a| {
                a.iter()
                    .map(|x| x.is_string().then(|| x.to_string()))
                    .collect::<Option<Vec<String>>>()
            }) {
                Some(x) => Ok(Some(x)),
                None => self.wrong(key, "an array of strings", v),
            },
        }
    }

    /// Whether `key` was given as an array.
    pub fn is_array(&self, key: &str) -> bool {
        self.map.get(key).is_some_and(|v| v.is_array())
    }

    /// An optional vector `[x, y, z]`.
    pub fn vec3(&self, key: &str) -> ScriptResult<Option<DVec3>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match to_vec3(v) {
                // Every vector of the API is checked finite here: a NaN passes every
                // comparison (`hi <= lo` is false), so it would fail later, elsewhere.
                Some(x) if x.is_finite() => Ok(Some(x)),
                Some(x) => fail(
                    self.function,
                    format!("`{key}` = [{}, {}, {}] must be finite", x.x, x.y, x.z),
                ),
                None => self.wrong(key, "an array of three numbers [x, y, z]", v),
            },
        }
    }

    /// An optional function pointer or closure.
    pub fn fn_ptr(&self, key: &str) -> ScriptResult<Option<FnPtr>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match v.clone().try_cast::<FnPtr>() {
                Some(f) => Ok(Some(f)),
                None => self.wrong(key, "a function, e.g. |o| o.kinetic_energy < 1e-9", v),
            },
        }
    }

    /// A nested option map.
    pub fn map(&self, key: &str) -> ScriptResult<Option<Map>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match v.clone().try_cast::<Map>() {
                Some(m) => Ok(Some(m)),
                None => self.wrong(key, "a map #{ … }", v),
            },
        }
    }

    /// A trigger given as `every` (s, rounded to whole steps of `dt`) or `every_steps`
    /// (with the key names `time_key` and `steps_key`).
    pub fn steps(&self, time_key: &str, steps_key: &str, dt: f64) -> ScriptResult<Option<u64>> {
        match (self.positive(time_key, "s")?, self.count(steps_key)?) {
            (Some(_), Some(_)) => fail(
                self.function,
                format!("give `{time_key}` (s) or `{steps_key}`, not both"),
            ),
            (Some(t), None) => {
                let n = (t / dt).round();
                if n < 1.0 {
                    return fail(
                        self.function,
                        format!("`{time_key}` = {t} s is shorter than one time step Δt = {dt} s"),
                    );
                }
                Ok(Some(n as u64))
            }
            (None, Some(0)) => fail(self.function, format!("`{steps_key}` must be ≥ 1")),
            (None, n) => Ok(n),
        }
    }
}

use crate::units::unit_suffix as with_unit;

/// `[x, y, z]` of numbers.
pub fn to_vec3(v: &Dynamic) -> Option<DVec3> {
    let a = v.clone().try_cast::<rhai::Array>()?;
    if a.len() != 3 {
        return None;
    }
    Some(DVec3::new(as_f64(&a[0])?, as_f64(&a[1])?, as_f64(&a[2])?))
}

/// `[x, y, z]` for a script.
pub fn from_vec3(v: DVec3) -> Dynamic {
    Dynamic::from_array(vec![v.x.into(), v.y.into(), v.z.into()])
}
