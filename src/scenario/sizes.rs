//! The `diameter` of a script's `fill`: one number, or a size distribution as a map. Reads
//! the option; returns a [`SizeDistribution`] checked at the script line.
//!
//! ```text
//! diameter: 1e-3                                              one size
//! diameter: #{ uniform: [0.8e-3, 1.2e-3] }                    uniform in [a, b] by number
//! diameter: #{ normal: [1e-3, 1e-4], cut: [0.8e-3, 1.2e-3] }  mean, sd; cut-offs (default ±3 sd)
//! diameter: #{ lognormal: [1e-3, 0.1], cut: [..] }            median, σ of ln d; cut-offs (±3σ)
//! diameter: #{ mixture: [1e-3, 2e-3], number_fractions: [0.8, 0.2] }   (or volume_fractions)
//! ```

use rhai::Map;

use crate::protocol::sizes::SizeDistribution;
use crate::scenario::options::{Opts, Required, ScriptResult, fail};

const KINDS: &[&str] = &[
    "uniform",
    "normal",
    "lognormal",
    "mixture",
    "cut",
    "number_fractions",
    "volume_fractions",
];

/// The size distribution of `fill`'s `diameter` option (a number: one size).
pub fn diameter(o: &Opts) -> ScriptResult<SizeDistribution> {
    if !o.is_map("diameter") {
        let d = o.positive("diameter", "m")?.or_missing(
            o.function(),
            "missing `diameter` (m, or a size distribution #{ … })",
        )?;
        return Ok(SizeDistribution::Mono(d));
    }
    let m: Map = o.map("diameter")?.unwrap_or_default();
    let s = Opts::new("fill.diameter", m, KINDS)?;
    let kinds: Vec<&str> = ["uniform", "normal", "lognormal", "mixture"]
        .into_iter()
        .filter(|k| s.has(k))
        .collect();
    let pair = |key: &str, what: &str| -> ScriptResult<(f64, f64)> {
        match s.numbers(key)?.as_deref() {
            Some([a, b]) => Ok((*a, *b)),
            _ => fail(o.function(), format!("`diameter.{key}` must be [{what}]")),
        }
    };
    let cut = |lo: f64, hi: f64| -> ScriptResult<(f64, f64)> {
        match s.numbers("cut")?.as_deref() {
            None => Ok((lo, hi)),
            Some([a, b]) => Ok((*a, *b)),
            Some(_) => fail(o.function(), "`diameter.cut` must be [min, max] (m)"),
        }
    };
    let dist = match kinds[..] {
        ["uniform"] => {
            let (min, max) = pair("uniform", "min, max (m)")?;
            SizeDistribution::Uniform { min, max }
        }
        ["normal"] => {
            let (mean, sd) = pair("normal", "mean, sd (m)")?;
            let (min, max) = cut((mean - 3.0 * sd).max(0.01 * mean), mean + 3.0 * sd)?;
            SizeDistribution::Normal { mean, sd, min, max }
        }
        ["lognormal"] => {
            let (median, sigma) = pair("lognormal", "median (m), σ of ln d")?;
            let (min, max) = cut(median * (-3.0 * sigma).exp(), median * (3.0 * sigma).exp())?;
            SizeDistribution::LogNormal {
                median,
                sigma,
                min,
                max,
            }
        }
        ["mixture"] => {
            let diameters = s
                .numbers("mixture")?
                .or_missing(o.function(), "`diameter.mixture` needs its diameters")?;
            match (
                s.numbers("number_fractions")?,
                s.numbers("volume_fractions")?,
            ) {
                (Some(f), None) => SizeDistribution::Mixture {
                    diameters,
                    fractions: f,
                },
                (None, Some(f)) if f.len() == diameters.len() => {
                    SizeDistribution::mixture_by_volume(diameters, &f)
                }
                (None, Some(f)) => {
                    return fail(
                        "fill",
                        format!(
                            "a mixture of {} diameters needs as many fractions, not {}",
                            diameters.len(),
                            f.len()
                        ),
                    );
                }
                _ => {
                    return fail(
                        "fill",
                        "a mixture needs `number_fractions` or `volume_fractions` (one of them)",
                    );
                }
            }
        }
        _ => {
            return fail(
                "fill",
                "`diameter` as a map names one distribution: #{ uniform: [min, max] }, \
                 #{ normal: [mean, sd] }, #{ lognormal: [median, sigma] } or \
                 #{ mixture: [d1, d2, …], number_fractions: [..] }",
            );
        }
    };
    dist.validate()
        .map_err(|e| format!("fill: `diameter`: {}", e.message))?;
    Ok(dist)
}
