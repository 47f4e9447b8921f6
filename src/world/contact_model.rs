//! Which law each part of a contact uses: the normal, tangential, rolling, twisting and
//! cohesion parts of a
//! [`ContactModel`], chosen per pair of materials, and the registry that maps the script's names
//! to them. Data only; the laws themselves live in
//! [`physics::contact`](crate::physics::contact), one file each.
//!
//! Adding a built-in law to a part is one variant here, one line in that part's
//! `REGISTRY`, and its file under `physics/contact/`; a rolling, twisting or cohesion law of
//! one's own is one type and one registration
//! ([`contact_part`](crate::world::contact_part), [`ContactModel::own`]). A combination whose laws all have SIMD lanes runs in the
//! batched kernel; any other runs, pair by pair, in the scalar kernel
//! ([`ContactModel::has_lanes`]).

use serde::{Deserialize, Serialize};

use crate::world::contact_part::{PartId, PartKind};

/// One part's registry: its script names, each with its law and a one-line description.
pub type Registry<T> = &'static [(&'static str, T, &'static str)];

/// Looks `name` up in `registry`, or says which names are known (`part` names the part in
/// the message, e.g. `normal`).
pub fn parse_part<T: Copy>(registry: Registry<T>, part: &str, name: &str) -> Result<T, String> {
    registry
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, law, _)| *law)
        .ok_or_else(|| {
            let known: Vec<String> = registry
                .iter()
                .map(|(n, _, _)| format!("\"{n}\""))
                .collect();
            format!(
                "`{part}` = \"{name}\" is not a known {part} law (known: {})",
                known.join(", ")
            )
        })
}

fn name_of<T: PartialEq>(registry: Registry<T>, law: &T) -> &'static str {
    registry
        .iter()
        .find(|(_, l, _)| l == law)
        .map_or("?", |(n, _, _)| n)
}

/// The normal elastic and damping part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum NormalLaw {
    /// Linear spring–dashpot f_n = k δ + γ_n v_n (the paper's;
    /// [`linear_spring_dashpot`](crate::physics::contact::linear_spring_dashpot)).
    #[default]
    Linear,
    /// Hertz's elastic force 4/3 E* √R* δ^{3/2} with a damping that gives the restitution
    /// asked at every impact speed ([`hertz`](crate::physics::contact::hertz)).
    Hertz,
}

impl NormalLaw {
    /// The script names of the normal laws.
    pub const REGISTRY: Registry<Self> = &[
        (
            "linear",
            NormalLaw::Linear,
            "linear spring–dashpot, k and γ_n",
        ),
        (
            "hertz",
            NormalLaw::Hertz,
            "Hertz, E* and ν, damping from the restitution (speed-independent)",
        ),
    ];

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(Self::REGISTRY, &self)
    }
}

/// The tangential (sliding) part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TangentialLaw {
    /// History spring of constant stiffness k_t with a dashpot and the Coulomb cap
    /// ([`tangential_spring`](crate::physics::contact::tangential_spring)).
    #[default]
    Linear,
    /// Mindlin's no-slip stiffness k_t = 8 G* √(R* δ) on the same history spring, with the
    /// Coulomb cap ([`mindlin`](crate::physics::contact::mindlin)).
    Mindlin,
}

impl TangentialLaw {
    /// The script names of the tangential laws.
    pub const REGISTRY: Registry<Self> = &[
        (
            "linear",
            TangentialLaw::Linear,
            "history spring k_t, dashpot γ_t, Coulomb cap μ_p",
        ),
        (
            "mindlin",
            TangentialLaw::Mindlin,
            "Mindlin no-slip k_t = 8 G* √(R* δ), Coulomb cap μ_p",
        ),
    ];

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(Self::REGISTRY, &self)
    }
}

/// The rolling-resistance part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RollingLaw {
    /// Rolling spring–dashpot with the cap μ_r |f_n| on the rolling "force"
    /// ([`rolling_resistance`](crate::physics::contact::rolling_resistance)).
    #[default]
    Spring,
    /// No rolling resistance.
    None,
    /// LIGGGHTS's elastic–plastic spring–dashpot `epsd2` (Iwashita & Oda 1998; Ai, Chen,
    /// Rotter & Ooi 2011, model C without its dashpot): a torsion spring of stiffness
    /// 2.25 μ_r² R*² k_n with the cap μ_r R* |f_n|
    /// ([`rolling_resistance::epsd2_torque`](crate::physics::contact::rolling_resistance::epsd2_torque)).
    Epsd2,
}

impl RollingLaw {
    /// The script names of the rolling laws.
    pub const REGISTRY: Registry<Self> = &[
        (
            "spring",
            RollingLaw::Spring,
            "rolling spring k_r, dashpot γ_r, cap μ_r |f_n|",
        ),
        ("none", RollingLaw::None, "no rolling resistance"),
        (
            "epsd2",
            RollingLaw::Epsd2,
            "elastic–plastic torsion spring 2.25 μ_r² R*² k_n, cap μ_r R* |f_n| (LIGGGHTS)",
        ),
    ];

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(Self::REGISTRY, &self)
    }
}

/// The twisting part: a torque about the contact normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TwistingLaw {
    /// No twisting resistance: a sphere may spin freely about its contact normal.
    #[default]
    None,
    /// Spring–dashpot on the relative twist with a Coulomb cap μ_o R* |f_n| (LAMMPS
    /// `twisting sds`, MercuryDPM's torsion spring;
    /// [`twisting_sds`](crate::physics::contact::twisting_sds)).
    Sds,
}

impl TwistingLaw {
    /// The script names of the twisting laws.
    pub const REGISTRY: Registry<Self> = &[
        ("none", TwistingLaw::None, "no twisting resistance"),
        (
            "sds",
            TwistingLaw::Sds,
            "twist spring κ_k k_n, dashpot κ_γ γ_n, cap μ_o R* |f_n| (LAMMPS twisting sds)",
        ),
    ];

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(Self::REGISTRY, &self)
    }
}

/// The cohesion part: an attraction along the normal, while the spheres touch (`sjkr`) or
/// also beyond contact (`jkr`, `linear_adhesive`: the neighbour search then reaches that far).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum CohesionLaw {
    /// No cohesion.
    #[default]
    None,
    /// LIGGGHTS's simplified JKR, F = k_c A with A the contact area
    /// ([`cohesion_sjkr`](crate::physics::contact::cohesion_sjkr)).
    Sjkr,
    /// Johnson–Kendall–Roberts: the JKR force of the contact radius in place of Hertz's, a
    /// pull-off of 3/2 π w R*, the contact breaking at the overlap δ_c < 0 of JKR theory
    /// ([`cohesion_jkr`](crate::physics::contact::cohesion_jkr)); with `normal: "hertz"`.
    Jkr,
    /// MercuryDPM's linear reversible adhesive: a pull f_a in contact, falling linearly to
    /// zero over f_a/k_a beyond it
    /// ([`cohesion_linear_adhesive`](crate::physics::contact::cohesion_linear_adhesive)).
    LinearAdhesive,
}

impl CohesionLaw {
    /// The script names of the cohesion laws.
    pub const REGISTRY: Registry<Self> = &[
        ("none", CohesionLaw::None, "no cohesion"),
        (
            "sjkr",
            CohesionLaw::Sjkr,
            "simplified JKR, F = k_c A while touching (LIGGGHTS cohesion sjkr)",
        ),
        (
            "jkr",
            CohesionLaw::Jkr,
            "JKR, pull-off 3/2 π w R*, breaks at δ_c = −3/4 (π² w² R*/E*²)^{1/3} (with Hertz)",
        ),
        (
            "linear_adhesive",
            CohesionLaw::LinearAdhesive,
            "reversible pull f_a in contact, f_a + k_a δ over f_a/k_a beyond (MercuryDPM)",
        ),
    ];

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(Self::REGISTRY, &self)
    }
}

/// The laws of one pair of materials, part by part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ContactModel {
    /// Normal elastic and damping part.
    pub normal: NormalLaw,
    /// Tangential part.
    pub tangential: TangentialLaw,
    /// Rolling part.
    pub rolling: RollingLaw,
    /// Cohesion part.
    #[serde(default)]
    pub cohesion: CohesionLaw,
    /// Twisting part (its history, one twist per contact, is kept only in runs that use it).
    #[serde(default)]
    pub twisting: TwistingLaw,
    /// A part of one's own ([`contact_part`](crate::world::contact_part)), standing in for
    /// the built-in rolling, twisting or cohesion law of its kind (which is then `None`).
    /// (Always written: the checkpoint's encoding is not self-describing.)
    #[serde(default)]
    pub own: Option<PartId>,
}

impl ContactModel {
    /// The paper's model: linear normal, linear tangential, rolling spring.
    pub const LINEAR: Self = Self {
        normal: NormalLaw::Linear,
        tangential: TangentialLaw::Linear,
        rolling: RollingLaw::Spring,
        cohesion: CohesionLaw::None,
        twisting: TwistingLaw::None,
        own: None,
    };

    /// The linear normal and tangential laws without rolling resistance (LAMMPS's
    /// `gran/hooke/history`, LIGGGHTS's `hooke` with `tangential history` and no rolling
    /// model).
    pub const LINEAR_SLIDING: Self = Self {
        normal: NormalLaw::Linear,
        tangential: TangentialLaw::Linear,
        rolling: RollingLaw::None,
        cohesion: CohesionLaw::None,
        twisting: TwistingLaw::None,
        own: None,
    };

    /// Hertz–Mindlin without rolling resistance (LIGGGHTS's `hertz` with `tangential history`
    /// and no rolling model).
    pub const HERTZ_MINDLIN: Self = Self {
        normal: NormalLaw::Hertz,
        tangential: TangentialLaw::Mindlin,
        rolling: RollingLaw::None,
        cohesion: CohesionLaw::None,
        twisting: TwistingLaw::None,
        own: None,
    };

    /// Whether the batched SIMD kernel has lanes for this combination (the paper's law, the
    /// linear law and Hertz–Mindlin without rolling resistance); every other combination runs
    /// in the scalar law, pair by pair.
    pub fn has_lanes(&self) -> bool {
        *self == Self::LINEAR || *self == Self::LINEAR_SLIDING || *self == Self::HERTZ_MINDLIN
    }

    /// Whether the cohesion acts beyond contact (JKR's neck, the linear adhesive's range):
    /// then the neighbour search reaches that far and the pairs run in the scalar loop.
    pub fn reaches(&self) -> bool {
        matches!(
            self.cohesion,
            CohesionLaw::Jkr | CohesionLaw::LinearAdhesive
        )
    }

    /// Whether a law of this combination reads the pair's effective mass m* (Hertz's and
    /// Mindlin's dashpots).
    pub fn needs_mass(&self) -> bool {
        self.normal == NormalLaw::Hertz
            || self.tangential == TangentialLaw::Mindlin
            || self.own.is_some()
    }

    /// The kind of this combination's part of one's own, if it has one with its law.
    #[inline]
    pub fn own_kind(&self) -> Option<PartKind> {
        self.own.and_then(PartId::kind)
    }

    /// `normal/tangential/rolling`, e.g. `hertz/mindlin/none`, then `+twisting-<law>` and
    /// `+cohesion` where there are such parts (`linear/linear/spring+twisting-sds+sjkr`),
    /// and `+own-<part>` for a part of one's own (`linear/linear/none+own-glue`).
    pub fn describe(&self) -> String {
        let twisting = match self.twisting {
            TwistingLaw::None => String::new(),
            t => format!("+twisting-{}", t.name()),
        };
        let cohesion = match self.cohesion {
            CohesionLaw::None => String::new(),
            c => format!("+{}", c.name()),
        };
        let own = self
            .own
            .map_or(String::new(), |id| format!("+own-{}", id.name()));
        format!(
            "{}/{}/{}{twisting}{cohesion}{own}",
            self.normal.name(),
            self.tangential.name(),
            self.rolling.name()
        )
    }
}

/// The head-on collision of the damped Hertz law in its own units: returns the restitution e
/// and the contact duration T (in units of δ₀/v₀) for damping coefficient `c`.
///
/// With f_n = K δ^{3/2} + c √(m* k_n(δ)) v_n, K = 4/3 E* √R* and k_n = dF/dδ = 3/2 K δ^{1/2},
/// the lengths δ₀ = (m* v₀²/K)^{2/5} and times δ₀/v₀ turn m* δ̈ = −f_n into
/// x″ = −x^{3/2} − α x^{1/4} x′ with α = c √(3/2) and x(0) = 0, x′(0) = 1, whatever the impact
/// speed v₀, the masses and the moduli: so e depends on c alone (Tsuji, Tanaka & Ishida,
/// *Powder Technol.* 71, 239 (1992)). `clip`: the force is max(f_n, 0) (no attraction at the
/// end of the contact, as in Thornton, Cummins & Cleary, *Powder Technol.* 233, 30 (2013)).
/// Integrated with classical Runge–Kutta at step 2e-4 (x′ at the end is good to ~1e-9); the
/// contact ends where x returns to 0 (linearly interpolated within the last step).
pub fn hertz_collision(c: f64, clip: bool) -> Option<(f64, f64)> {
    let alpha = c * 1.5f64.sqrt();
    let acc = |x: f64, v: f64| {
        let x = x.max(0.0);
        let f = x * x.sqrt() + alpha * x.sqrt().sqrt() * v;
        -(if clip { f.max(0.0) } else { f })
    };
    let h = 2e-4;
    let (mut x, mut v, mut t) = (0.0f64, 1.0f64, 0.0f64);
    // An overdamped contact creeps back to x = 0 ever more slowly; past this it counts as
    // never ending (e → 0).
    for _ in 0..2_000_000 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let nx = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let nv = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if nx <= 0.0 && t > 0.0 {
            let s = x / (x - nx);
            return Some((-(v + s * (nv - v)), t + s * h));
        }
        (x, v, t) = (nx, nv, t + h);
    }
    None
}

/// The smallest restitution [`hertz_damping_for`] calibrates (below it the contact creeps
/// apart for longer than the calibration integrates).
pub const MIN_HERTZ_RESTITUTION: f64 = 0.01;

/// The Hertz damping coefficient c that gives the restitution `e` at every impact speed (see
/// [`hertz_collision`]): the root of e(c) = e by bisection, 0 for e = 1. LIGGGHTS's
/// `model hertz` writes the same damping as 2 √(5/6) β √(S_n m*) with β = ln e/√(ln² e + π²);
/// with an attractive end of contact that gives e itself to about 1e-6, but with the force
/// clipped at zero (`clip_normal_force`) it gives a larger e (0.6 asked gives about 0.66),
/// which Thornton et al. (2013) correct with a fitted polynomial. Solving for c gives e
/// either way.
pub fn hertz_damping_for(e: f64, clip: bool) -> Result<f64, String> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(format!("restitution e = {e} must lie in (0, 1]"));
    }
    if e < MIN_HERTZ_RESTITUTION {
        return Err(format!(
            "restitution e = {e} is below {MIN_HERTZ_RESTITUTION}, the smallest the Hertz \
             damping is calibrated for"
        ));
    }
    if e == 1.0 {
        return Ok(0.0);
    }
    let restitution = |c: f64| hertz_collision(c, clip).map_or(0.0, |(e, _)| e);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while restitution(hi) > e {
        lo = hi;
        hi *= 2.0;
        if hi > 1e4 {
            return Err(format!("restitution e = {e}: no Hertz damping found"));
        }
    }
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if restitution(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_part_of_ones_own_can_take_a_built_in_laws_name() {
        let names = NormalLaw::REGISTRY
            .iter()
            .map(|e| e.0)
            .chain(TangentialLaw::REGISTRY.iter().map(|e| e.0))
            .chain(RollingLaw::REGISTRY.iter().map(|e| e.0))
            .chain(TwistingLaw::REGISTRY.iter().map(|e| e.0))
            .chain(CohesionLaw::REGISTRY.iter().map(|e| e.0));
        for name in names {
            assert!(
                crate::world::contact_part::is_reserved(name),
                "\"{name}\" is a built-in law: add it to contact_part's RESERVED"
            );
        }
    }

    #[test]
    fn every_registered_name_parses_back_to_its_law() {
        for (name, law, _) in NormalLaw::REGISTRY {
            assert_eq!(parse_part(NormalLaw::REGISTRY, "normal", name), Ok(*law));
            assert_eq!(law.name(), *name);
        }
        for (name, law, _) in TangentialLaw::REGISTRY {
            assert_eq!(
                parse_part(TangentialLaw::REGISTRY, "tangential", name),
                Ok(*law)
            );
            assert_eq!(law.name(), *name);
        }
        for (name, law, _) in RollingLaw::REGISTRY {
            assert_eq!(parse_part(RollingLaw::REGISTRY, "rolling", name), Ok(*law));
            assert_eq!(law.name(), *name);
        }
        for (name, law, _) in CohesionLaw::REGISTRY {
            assert_eq!(
                parse_part(CohesionLaw::REGISTRY, "cohesion", name),
                Ok(*law)
            );
            assert_eq!(law.name(), *name);
        }
    }

    #[test]
    fn an_unknown_name_is_refused_with_the_known_ones() {
        let e = parse_part(NormalLaw::REGISTRY, "normal", "hooke").unwrap_err();
        assert!(
            e.contains("\"hooke\"") && e.contains("\"linear\", \"hertz\""),
            "{e}"
        );
    }

    #[test]
    fn undamped_hertz_collision_lasts_the_analytic_time() {
        // Elastic Hertz impact: T = 2 ∫₀¹ dx/√(1 − (4/5) x^{5/2}) in δ₀/v₀ units with
        // δ_max = (5/4)^{2/5} δ₀, i.e. t_c = 3.2145 δ₀/v₀ (Johnson, *Contact Mechanics*,
        // §11.1: 2.94 δ_max/v₀ = 2.94 × 1.0934). e = 1 to the integrator's accuracy.
        let (e, t) = hertz_collision(0.0, false).unwrap();
        assert!((e - 1.0).abs() < 1e-7, "{e}");
        assert!((t - 2.94 * 1.25f64.powf(0.4)).abs() < 5e-3, "{t}");
    }

    #[test]
    fn the_damping_found_gives_back_the_restitution_asked() {
        for clip in [false, true] {
            for e in [0.05, 0.2, 0.5, 0.8, 0.98] {
                let c = hertz_damping_for(e, clip).unwrap();
                let (got, _) = hertz_collision(c, clip).unwrap();
                assert!((got - e).abs() < 1e-9, "e {e} clip {clip}: {got}");
            }
        }
        // Tsuji's β form (LIGGGHTS): c = 2 √(5/6) β, β = −ln e/√(ln² e + π²). Unclipped it
        // gives e itself to ~1e-6; clipped (no attraction) a larger e, which is why the
        // coefficient is solved for rather than taken from β (as Thornton et al. 2013 fit it).
        let beta = -(0.6f64.ln()) / (0.6f64.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
        let c = 2.0 * (5.0f64 / 6.0).sqrt() * beta;
        let (e, _) = hertz_collision(c, false).unwrap();
        assert!((e - 0.6).abs() < 1e-5, "{e}");
        let (e, _) = hertz_collision(c, true).unwrap();
        assert!((e - 0.632).abs() < 1e-3, "{e}");
        assert!(hertz_damping_for(0.0, false).is_err());
        assert!(hertz_damping_for(1.2, false).is_err());
        assert!(hertz_damping_for(f64::NAN, false).is_err());
    }

    #[test]
    fn the_papers_combination_the_linear_law_without_rolling_and_hertz_mindlin_have_lanes() {
        assert!(ContactModel::LINEAR.has_lanes());
        assert!(ContactModel::default().has_lanes());
        assert!(ContactModel::HERTZ_MINDLIN.has_lanes());
        assert!(ContactModel::LINEAR_SLIDING.has_lanes());
        assert_eq!(
            ContactModel::LINEAR_SLIDING.describe(),
            "linear/linear/none"
        );
        let mut rolling = ContactModel::LINEAR;
        rolling.rolling = RollingLaw::Epsd2;
        assert!(!rolling.has_lanes());
        assert!(ContactModel::HERTZ_MINDLIN.needs_mass() && !ContactModel::LINEAR.needs_mass());
        assert_eq!(ContactModel::HERTZ_MINDLIN.describe(), "hertz/mindlin/none");
    }
}
