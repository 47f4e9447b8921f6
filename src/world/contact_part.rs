//! Contact parts of one's own: a rolling, twisting or cohesion law written as one Rust type
//! that implements [`ContactPart`], registered with one line ([`register`]), and then chosen
//! in a script by its name, like the built-in laws (`cohesion: "glue"`, with its own
//! parameters `glue_strength: …`).
//!
//! The part owns what the built-in laws spread over several files: its parameters with their
//! units, defaults and ranges ([`Parameter`]), its further checks, its mixing rule for unlike
//! materials, its history (the slot of its kind: the rolling spring's three numbers, the
//! twist spring's one, none for cohesion), its term of the stability limit, its description,
//! and its law. A pair whose laws include such a part runs in the scalar kernel (it has no
//! SIMD lanes), and the manifest and the console name it.
//!
//! Reads and writes the process-wide registry of parts (a fixed table of slots, each set
//! once, so the contact loop reads it without a lock). Data and interfaces only; the contact
//! law calls the parts from [`physics::contact`](crate::physics::contact).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

use glam::DVec3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The most parameters a part may have.
pub const MAX_PARAMETERS: usize = 4;

/// The values of a part's parameters, in the order of [`ContactPart::parameters`] (the
/// unused tail is 0).
pub type PartValues = [f64; MAX_PARAMETERS];

/// Which built-in part a part of one's own stands in for: it replaces that part's law (the
/// built-in law of the kind must then be `"none"`) and takes its history slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// A rolling resistance: the rolling spring's slot, three numbers per contact.
    Rolling,
    /// A twisting resistance: the twist spring's slot, one number per contact.
    Twisting,
    /// A cohesion: no history of its own (the contact's touching flag is the kernel's).
    Cohesion,
}

impl PartKind {
    /// Every kind, in the order of their options.
    pub const ALL: [PartKind; 3] = [PartKind::Rolling, PartKind::Twisting, PartKind::Cohesion];

    /// The script option that names a law of this kind (`rolling`, `twisting`, `cohesion`).
    pub fn option(self) -> &'static str {
        match self {
            PartKind::Rolling => "rolling",
            PartKind::Twisting => "twisting",
            PartKind::Cohesion => "cohesion",
        }
    }

    /// How many numbers of history a contact keeps for a law of this kind.
    pub fn history_slot(self) -> usize {
        match self {
            PartKind::Rolling => 3,
            PartKind::Twisting => 1,
            PartKind::Cohesion => 0,
        }
    }
}

/// One parameter of a part, as a script gives it: `name` is the script's option (it must
/// begin with the part's name and `_`, so that it cannot clash with a built-in option), in
/// `unit`, with a default (`None`: the script must give it), and the closed range
/// [`min`, `max`] that a finite value must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// The script's option.
    pub name: &'static str,
    /// Its unit, SI ("" for a pure number).
    pub unit: &'static str,
    /// The value when the script leaves it out; `None`: required.
    pub default: Option<f64>,
    /// The smallest value allowed.
    pub min: f64,
    /// The largest value allowed.
    pub max: f64,
}

/// What a part's law reads at one contact and one step: the geometry and kinematics of the
/// pair (i, j), the normal law's force and its tangent spring and dashpot there, and Δt.
/// A wall is the partner j of infinite radius and mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartContext {
    /// Unit normal n from i's centre towards j.
    pub normal: DVec3,
    /// Overlap δ > 0, m.
    pub overlap: f64,
    /// R_i, m.
    pub radius_i: f64,
    /// R_j, m (infinite for a wall).
    pub radius_j: f64,
    /// R* = R_i R_j/(R_i + R_j) (R_i against a wall), m.
    pub effective_radius: f64,
    /// m* (m_i against a wall), kg.
    pub effective_mass: f64,
    /// Velocity of i's contact point relative to j's, m/s (its normal part is v_n, > 0 when
    /// approaching).
    pub contact_velocity: DVec3,
    /// ω_i, rad/s.
    pub angular_i: DVec3,
    /// ω_j, rad/s (the wall's spin for a wall).
    pub angular_j: DVec3,
    /// The normal law's force f_n, N (> 0 repulsive), before any cohesion.
    pub normal_force: f64,
    /// The normal law's tangent stiffness k_n(δ), N/m.
    pub normal_stiffness: f64,
    /// The normal law's dashpot γ_n(δ), N s/m.
    pub normal_damping: f64,
    /// Δt, s.
    pub dt: f64,
}

/// What a part adds to a contact in one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartOutput {
    /// A pull along the normal, N: > 0 draws the spheres together (subtracted from f_n after
    /// the Coulomb caps, which keep the normal law's |f_n|, as the built-in cohesions do).
    pub pull: f64,
    /// A torque on i, N m; j gets −torque.
    pub torque: DVec3,
}

/// A contact law of one's own: one type, one file, registered with [`register`].
///
/// `values` is always the part's parameters in the order of [`parameters`](Self::parameters),
/// already checked finite, in range and by [`check`](Self::check).
pub trait ContactPart: Send + Sync + 'static {
    /// The script name (lower-case letters, digits and `_`), unique among the parts and
    /// unlike any built-in law's.
    fn name(&self) -> &'static str;
    /// The built-in part it stands in for.
    fn kind(&self) -> PartKind;
    /// One line for the console and the docs: the equation in words, and its source.
    fn description(&self) -> &'static str;
    /// Its parameters (at most [`MAX_PARAMETERS`]).
    fn parameters(&self) -> &'static [Parameter];
    /// Checks beyond each parameter's range (one against another); the message names the
    /// value at fault.
    fn check(&self, _values: &[f64]) -> Result<(), String> {
        Ok(())
    }
    /// The parameters of a pair of two materials that both use this part: by default the
    /// harmonic mean 2ab/(a + b) of each (0 where either is 0), MercuryDPM's rule for mixed
    /// species, as the built-in constants mix.
    fn mix(&self, a: &[f64], b: &[f64]) -> PartValues {
        let mut out = [0.0; MAX_PARAMETERS];
        for (k, o) in out.iter_mut().enumerate().take(a.len().min(b.len())) {
            *o = harmonic_mean(a[k], b[k]);
        }
        out
    }
    /// How many numbers of history the law keeps per contact (at most its kind's slot,
    /// [`PartKind::history_slot`]); they start at 0 when a contact forms.
    fn history_len(&self) -> usize {
        0
    }
    /// Its spring for the stability limit (the pre-run check and the whole-sphere check),
    /// given the normal law's tangent stiffness k_n(δ) (N/m) and R* (m): for a rolling or
    /// twisting part the angular spring on the relative rotation, N m/rad; for a cohesion the
    /// linear spring along the normal, N/m. 0 when it has none.
    fn stiffness(&self, _values: &[f64], _k_n: f64, _r_eff: f64) -> f64 {
        0.0
    }
    /// Its dashpot for the stability limit, likewise (N m s/rad, or N s/m for a cohesion),
    /// given also the normal law's dashpot γ_n(δ) (N s/m). 0 when it has none.
    fn damping(&self, _values: &[f64], _k_n: f64, _gamma_n: f64, _r_eff: f64) -> f64 {
        0.0
    }
    /// The law: what the part adds to the contact this step, from `c`, its `history` (as
    /// long as [`history_len`](Self::history_len)), which it updates.
    fn evaluate(&self, values: &[f64], c: &PartContext, history: &mut [f64]) -> PartOutput;
}

/// 2ab/(a + b), or 0 where either is 0 (a where both are equal).
pub fn harmonic_mean(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else if a == b {
        a
    } else {
        2.0 / (1.0 / a + 1.0 / b)
    }
}

/// A registered part: its index in the registry. Written in manifests and checkpoints as
/// its name; read back by name (a name this program has not registered reads as a part
/// without a law, which a report can name and a run refuses).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PartId(u16);

/// The most parts one program may register.
const CAPACITY: usize = 64;

struct Entry {
    name: &'static str,
    part: OnceLock<&'static dyn ContactPart>,
}

static SLOTS: [OnceLock<Entry>; CAPACITY] = [const { OnceLock::new() }; CAPACITY];
static COUNT: AtomicUsize = AtomicUsize::new(0);
static REGISTERING: Mutex<()> = Mutex::new(());

/// The names a part may not take: every built-in law's (held to the registries of
/// [`contact_model`](crate::world::contact_model) by its test, since that module uses this
/// one), and the first words of the built-in options (a part's parameters begin with its
/// name).
const RESERVED: [&str; 22] = [
    "clip",
    "collision",
    "none",
    "spring",
    "linear",
    "hertz",
    "mindlin",
    "epsd2",
    "sds",
    "sjkr",
    "jkr",
    "linear_adhesive",
    "rolling",
    "twisting",
    "cohesion",
    "tangential",
    "normal",
    "adhesion",
    "surface",
    "wall",
    "young",
    "poisson",
];

/// Whether `name` is a built-in law's or the first word of a built-in option, so that no
/// part may take it.
pub fn is_reserved(name: &str) -> bool {
    RESERVED.contains(&name)
}

impl PartId {
    /// The part's script name.
    pub fn name(self) -> &'static str {
        SLOTS[self.0 as usize].get().map_or("?", |e| e.name)
    }

    /// The part's law, or `None` for a name read from a file that this program has not
    /// registered.
    #[inline]
    pub fn part(self) -> Option<&'static dyn ContactPart> {
        SLOTS[self.0 as usize].get()?.part.get().copied()
    }

    /// The part's law, or an error that names it (for a run that is about to use it).
    pub fn law(self) -> Result<&'static dyn ContactPart, String> {
        self.part().ok_or_else(|| {
            format!(
                "the contact part \"{}\" is not registered in this program: a run that uses \
                 it must be made by the program that registers it",
                self.name()
            )
        })
    }

    /// The part's kind (`None` without its law).
    pub fn kind(self) -> Option<PartKind> {
        self.part().map(|p| p.kind())
    }
}

impl std::fmt::Debug for PartId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PartId(\"{}\")", self.name())
    }
}

/// The registered part called `name`, of any kind (also a name only read from a file).
pub fn find(name: &str) -> Option<PartId> {
    (0..COUNT.load(Ordering::Acquire))
        .find(|&k| SLOTS[k].get().is_some_and(|e| e.name == name))
        .map(|k| PartId(k as u16))
}

/// The registered part of kind `kind` called `name`, with its law.
pub fn find_of_kind(kind: PartKind, name: &str) -> Option<PartId> {
    find(name).filter(|id| id.kind() == Some(kind))
}

/// The names of the registered parts of kind `kind`.
pub fn names_of_kind(kind: PartKind) -> Vec<&'static str> {
    (0..COUNT.load(Ordering::Acquire))
        .map(|k| PartId(k as u16))
        .filter(|id| id.kind() == Some(kind))
        .map(|id| id.name())
        .collect()
}

/// A new slot for `name` (the caller holds `REGISTERING`).
fn push(name: &'static str) -> Result<PartId, String> {
    let k = COUNT.load(Ordering::Acquire);
    if k >= CAPACITY {
        return Err(format!(
            "at most {CAPACITY} contact parts can be registered"
        ));
    }
    let _ = SLOTS[k].set(Entry {
        name,
        part: OnceLock::new(),
    });
    COUNT.store(k + 1, Ordering::Release);
    Ok(PartId(k as u16))
}

/// Registers `part` so that scripts may name it: the one line a part of one's own adds
/// (`unjam::world::contact_part::register(&MyPart)?`, before the script is run). Registering
/// the same part again returns its id; another part of the same name is refused, as is a
/// name, a parameter or a history that breaks the rules of [`ContactPart`].
pub fn register(part: &'static dyn ContactPart) -> Result<PartId, String> {
    let name = part.name();
    let refuse = |why: String| Err(format!("contact part \"{name}\": {why}"));
    if name.is_empty()
        || name.len() > 40
        || !name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    {
        return refuse("a name is 1 to 40 lower-case letters, digits or '_'".into());
    }
    if is_reserved(name) {
        return refuse("the name is a built-in law's or option's".into());
    }
    let params = part.parameters();
    if params.len() > MAX_PARAMETERS {
        return refuse(format!(
            "{} parameters, at most {MAX_PARAMETERS}",
            params.len()
        ));
    }
    for (k, p) in params.iter().enumerate() {
        if !p.name.starts_with(&format!("{name}_")) {
            return refuse(format!(
                "the parameter `{}` must begin with `{name}_`",
                p.name
            ));
        }
        if params[..k].iter().any(|q| q.name == p.name) {
            return refuse(format!("the parameter `{}` is listed twice", p.name));
        }
        if p.min.is_nan() || p.max.is_nan() || p.min > p.max {
            return refuse(format!("the parameter `{}` has no range", p.name));
        }
        if let Some(d) = p.default
            && !(d.is_finite() && d >= p.min && d <= p.max)
        {
            return refuse(format!(
                "the default of `{}` ({d}) lies outside its range",
                p.name
            ));
        }
    }
    let slot = part.kind().history_slot();
    if part.history_len() > slot {
        return refuse(format!(
            "a history of {} numbers; a {} part keeps at most {slot}",
            part.history_len(),
            part.kind().option()
        ));
    }
    let _held = REGISTERING.lock().unwrap_or_else(|e| e.into_inner());
    let id = match find(name) {
        Some(id) => match id.part() {
            Some(p) if std::ptr::addr_eq(p, part) => return Ok(id),
            Some(_) => return refuse("another part of this name is registered".into()),
            None => id,
        },
        None => push(name)?,
    };
    let entry = SLOTS[id.0 as usize].get().expect("slot set");
    let _ = entry.part.set(part);
    Ok(id)
}

/// Checks `values` for `part`: each finite and in its parameter's range, then the part's own
/// [`check`](ContactPart::check). The message names the parameter and its value.
pub fn check_values(part: &dyn ContactPart, values: &[f64]) -> Result<(), String> {
    for (p, &v) in part.parameters().iter().zip(values) {
        if !(v.is_finite() && v >= p.min && v <= p.max) {
            return Err(format!(
                "`{}` = {v}{} must be finite and lie in [{}, {}] (contact part \"{}\")",
                p.name,
                crate::units::unit_suffix(p.unit),
                p.min,
                p.max,
                part.name()
            ));
        }
    }
    part.check(values)
        .map_err(|e| format!("contact part \"{}\": {e}", part.name()))
}

impl Serialize for PartId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for PartId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        if let Some(id) = find(&name) {
            return Ok(id);
        }
        let _held = REGISTERING.lock().unwrap_or_else(|e| e.into_inner());
        match find(&name) {
            Some(id) => Ok(id),
            // A part this program does not have: kept by name (one small allocation per name
            // and process), so that a report can read the file and a run can refuse it.
            None => push(Box::leak(name.into_boxed_str())).map_err(serde::de::Error::custom),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Probe;
    impl ContactPart for Probe {
        fn name(&self) -> &'static str {
            "probe_registry"
        }
        fn kind(&self) -> PartKind {
            PartKind::Twisting
        }
        fn description(&self) -> &'static str {
            "a twist torque −c ω_n (test)"
        }
        fn parameters(&self) -> &'static [Parameter] {
            &[Parameter {
                name: "probe_registry_c",
                unit: "N m s",
                default: Some(1.0),
                min: 0.0,
                max: 10.0,
            }]
        }
        fn evaluate(&self, v: &[f64], c: &PartContext, _h: &mut [f64]) -> PartOutput {
            let w_n = (c.angular_i - c.angular_j).dot(c.normal);
            PartOutput {
                pull: 0.0,
                torque: -v[0] * w_n * c.normal,
            }
        }
    }

    struct BadName;
    impl ContactPart for BadName {
        fn name(&self) -> &'static str {
            "bad_name"
        }
        fn kind(&self) -> PartKind {
            PartKind::Cohesion
        }
        fn description(&self) -> &'static str {
            ""
        }
        fn parameters(&self) -> &'static [Parameter] {
            &[Parameter {
                name: "strength",
                unit: "N",
                default: None,
                min: 0.0,
                max: 1.0,
            }]
        }
        fn history_len(&self) -> usize {
            1
        }
        fn evaluate(&self, _: &[f64], _: &PartContext, _: &mut [f64]) -> PartOutput {
            PartOutput::default()
        }
    }

    #[test]
    fn a_part_registers_once_round_trips_by_name_and_is_checked() {
        static P: Probe = Probe;
        let id = register(&P).unwrap();
        assert_eq!(register(&P), Ok(id), "registering again is idempotent");
        assert_eq!(find_of_kind(PartKind::Twisting, "probe_registry"), Some(id));
        assert_eq!(find_of_kind(PartKind::Rolling, "probe_registry"), None);
        assert!(names_of_kind(PartKind::Twisting).contains(&"probe_registry"));
        let text = ron::to_string(&id).unwrap();
        assert_eq!(text, "\"probe_registry\"");
        assert_eq!(ron::from_str::<PartId>(&text).unwrap(), id);
        assert!(check_values(&P, &[2.0]).is_ok());
        let e = check_values(&P, &[f64::NAN]).unwrap_err();
        assert!(e.contains("`probe_registry_c` = NaN N m s"), "{e}");
        assert!(check_values(&P, &[11.0]).unwrap_err().contains("[0, 10]"));
        // A parameter without the part's prefix is refused, naming it.
        static B: BadName = BadName;
        let e = register(&B).unwrap_err();
        assert!(e.contains("`strength` must begin with `bad_name_`"), "{e}");
    }

    struct Named(&'static str);
    impl ContactPart for Named {
        fn name(&self) -> &'static str {
            self.0
        }
        fn kind(&self) -> PartKind {
            PartKind::Cohesion
        }
        fn description(&self) -> &'static str {
            ""
        }
        fn parameters(&self) -> &'static [Parameter] {
            &[]
        }
        fn evaluate(&self, _: &[f64], _: &PartContext, _: &mut [f64]) -> PartOutput {
            PartOutput::default()
        }
    }

    #[test]
    fn a_name_that_a_built_in_law_or_option_begins_with_is_refused() {
        // `clip` would own `clip_normal_force`, `spring` is a rolling law, and a name is
        // lower-case letters, digits and '_'.
        static CLIP: Named = Named("clip");
        static SPRING: Named = Named("spring");
        static BAD: Named = Named("Bad-Name");
        for (part, why) in [
            (&CLIP, "built-in"),
            (&SPRING, "built-in"),
            (&BAD, "lower-case letters"),
        ] {
            let e = register(part).unwrap_err();
            assert!(e.contains(why), "{}: {e}", part.0);
        }
    }

    #[test]
    fn a_name_this_program_lacks_reads_back_without_a_law() {
        let id: PartId = ron::from_str("\"made_elsewhere\"").unwrap();
        assert_eq!(id.name(), "made_elsewhere");
        assert!(id.part().is_none());
        assert!(
            id.law()
                .is_err_and(|e| e.contains("not registered in this program"))
        );
        assert_eq!(ron::from_str::<PartId>("\"made_elsewhere\"").unwrap(), id);
    }
}
