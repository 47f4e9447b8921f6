//! `paper_value(name, mu)`: the paper's reported values (Salinas et al., Table 1 and the fits
//! of Figs. 3c, 3d and 5c; [`report::paper`](crate::report::paper)) for a script that aims a
//! run at them, as `paper.rhai` aims its pour at the paper's φ0. Reads nothing; writes nothing.

use rhai::Engine;

use crate::report::paper;
use crate::scenario::options::{ScriptResult, fail};

/// The names `paper_value` knows, with what each is.
const NAMES: [(&str, &str); 4] = [
    ("t_c", "Table 1's t_c (t* units), on the sweep's μ_p only"),
    ("phi_c", "the φ_c(μ_p) fit of Fig. 3d"),
    ("zeta_c", "the ζ_c(μ_p) fit of Fig. 5c"),
    (
        "phi0",
        "the initial φ the fits imply, φ_c/(1 − α t_c), on the sweep's μ_p only",
    ),
];

/// The paper's `name` at friction `mu`, or why there is none.
pub fn value(name: &str, mu: f64) -> Result<f64, String> {
    let off_sweep = || {
        format!(
            "μ_p = {mu} is not one of the paper's {:?}, so it has no `{name}` there",
            paper::FRICTIONS
        )
    };
    match name {
        "t_c" => paper::t_c(mu).ok_or_else(off_sweep),
        "phi_c" => Ok(paper::phi_c(mu)),
        "zeta_c" => Ok(paper::zeta_c(mu)),
        "phi0" => paper::phi0(mu).ok_or_else(off_sweep),
        _ => Err(format!(
            "no value `{name}`; the paper's values are: {}",
            NAMES
                .iter()
                .map(|(n, what)| format!("{n} ({what})"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// Registers `paper_value` on `engine`.
pub fn register(engine: &mut Engine) {
    engine.register_fn("paper_value", |name: &str, mu: f64| -> ScriptResult<f64> {
        value(name, mu).or_else(|m| fail("paper_value", m))
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_match_the_report_and_off_sweep_points_are_refused() {
        assert_eq!(value("phi0", 0.5), Ok(paper::phi0(0.5).unwrap()));
        assert_eq!(value("t_c", 0.9), Ok(150.5));
        let e = value("t_c", 0.35).unwrap_err();
        assert!(e.contains("0.35") && e.contains("t_c"), "{e}");
        let e = value("phi_0", 0.5).unwrap_err();
        assert!(e.contains("phi_0") && e.contains("phi0 ("), "{e}");
    }
}
