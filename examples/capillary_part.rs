//! A contact law of your own, registered in one line and chosen in a script by its name:
//! a capillary bridge between touching spheres, F = 4π R* γ cos θ (the contact limit of a
//! small pendular bridge in the Derjaguin approximation: Israelachvili, *Intermolecular and
//! Surface Forces*, 3rd ed., 2011, §17.7; Willett et al., *Langmuir* 16, 9396 (2000)), with
//! γ the liquid's surface tension and θ its contact angle. It acts while the spheres touch
//! (a part of one's own does not reach beyond contact, so the bridge breaks at contact).
//!
//! The example pours the same 600 spheres of 1 mm into a box twice, dry and wet (water on
//! glass, γ = 0.072 N/m, θ = 0), and prints each bed's height and mean solid fraction: the
//! bridges, about nine times a sphere's weight, hold a looser bed (on this machine, a bed
//! 11 % taller: 11.5 mm against 10.3 mm).
//!
//!   cargo run --release --example capillary_part -- OUT_DIR

use std::path::PathBuf;

use glam::DVec3;
use unjam::scenario::{RunEnv, Session, run_script};
use unjam::world::contact_part::{self, ContactPart, Parameter, PartContext, PartKind, PartOutput};

/// The capillary bridge: a cohesion part with two parameters.
struct Capillary;

impl ContactPart for Capillary {
    fn name(&self) -> &'static str {
        "capillary"
    }
    fn kind(&self) -> PartKind {
        PartKind::Cohesion
    }
    fn description(&self) -> &'static str {
        "capillary bridge at contact, F = 4π R* γ cos θ (Israelachvili 2011, §17.7)"
    }
    fn parameters(&self) -> &'static [Parameter] {
        &[
            Parameter {
                name: "capillary_surface_tension",
                unit: "N/m",
                default: Some(0.072),
                min: 0.0,
                max: 1.0,
            },
            Parameter {
                name: "capillary_contact_angle",
                unit: "rad",
                default: Some(0.0),
                min: 0.0,
                max: std::f64::consts::FRAC_PI_2,
            },
        ]
    }
    fn evaluate(&self, values: &[f64], c: &PartContext, _history: &mut [f64]) -> PartOutput {
        let (gamma, theta) = (values[0], values[1]);
        PartOutput {
            pull: 4.0 * std::f64::consts::PI * c.effective_radius * gamma * theta.cos(),
            torque: DVec3::ZERO,
        }
    }
}

static CAPILLARY: Capillary = Capillary;

const SCRIPT: &str = r#"
let wet = param("wet", false);
let r = new_run(if wet { "wet" } else { "dry" }, #{ dt: 1e-5, seed: 1 });
let m = #{ density: 2500.0, stiffness: 2032.23, damping: 0.0136, friction: 0.5,
           rolling_friction: 0.05 };
if wet { m.cohesion = "capillary"; m.capillary_surface_tension = 0.072; }
r.material(m);
r.open_box(#{ width: 0.008 });
r.fill(#{ count: 600, diameter: 0.001, seed: 1 });
r.run_for(#{ name: "pour", time: 0.4 });
let top = r.execute().stages[0].top;
// The mean solid fraction below the bed's top (its rough surface included).
#{ top: top, solid_fraction: 600.0 * PI() * 1e-9 / 6.0 / (0.008 * 0.008 * top) }
"#;

fn main() -> Result<(), String> {
    // The one line: the part is now a cohesion law that scripts can name.
    contact_part::register(&CAPILLARY)?;
    let out: PathBuf = std::env::args()
        .nth(1)
        .ok_or("usage: capillary_part OUT_DIR")?
        .into();
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let path = out.join("capillary.rhai");
    std::fs::write(&path, SCRIPT).map_err(|e| format!("{}: {e}", path.display()))?;
    for wet in [false, true] {
        let env = RunEnv {
            overrides: vec![format!("wet={wet}")],
            ..RunEnv::new(&out, "capillary")
        };
        let result = run_script(&path, SCRIPT, Session::new(env)?).map_err(|e| e.to_string())?;
        println!(
            "{}: {result} (the bed's top, m, and its mean solid fraction)",
            if wet { "wet" } else { "dry" }
        );
    }
    Ok(())
}
