//! The one table of the time series: every observable of a [`Sample`] with its `series.csv`
//! column, its unit, its reduced-unit form and the name a script criterion reads it by.
//! Reads a sample and the run's scales; writes nothing. The CSV header
//! ([`header`]), a row ([`row`]) and the criterion values ([`criterion_values`]) all come from
//! [`TABLE`], so they cannot drift apart; `report/` reads the columns through the constants
//! in [`name`].
//!
//! *Adding an observable:* compute it in [`Sample`] (its own file under `observe/`), then add
//! one [`Entry`] here (and, if it is new, one constant in [`name`]).

use crate::observe::sample::Sample;
use crate::observe::stability::StabilityCheck;
use crate::units::ReducedUnits;

/// The column names of `series.csv`, as constants for the readers of the file (`report/`).
pub mod name {
    /// Time t, s.
    pub const TIME_S: &str = "time_s";
    /// t* = t / √(d/g).
    pub const TIME_STAR: &str = "time_star";
    /// Step.
    pub const STEP: &str = "step";
    /// Stage index (0, 1, …).
    pub const STAGE: &str = "stage";
    /// N.
    pub const PARTICLES: &str = "particles";
    /// Particles removed so far.
    pub const REMOVED: &str = "removed";
    /// Kinetic energy, J.
    pub const KINETIC_ENERGY_J: &str = "kinetic_energy_J";
    /// Kinetic energy per particle in m g d.
    pub const KINETIC_ENERGY_PER_PARTICLE_MGD: &str = "kinetic_energy_per_particle_mgd";
    /// N_K.
    pub const N_K: &str = "n_k";
    /// Peak N_K since the previous row.
    pub const N_K_PEAK: &str = "n_k_peak";
    /// N_K with the rotational kinetic energy included.
    pub const N_K_ROTATION: &str = "n_k_rotation";
    /// Its peak per row.
    pub const N_K_ROTATION_PEAK: &str = "n_k_rotation_peak";
    /// z_cm, m.
    pub const Z_CM_M: &str = "z_cm_m";
    /// z_cm / d.
    pub const Z_CM_D: &str = "z_cm_d";
    /// Column top, m.
    pub const TOP_M: &str = "top_m";
    /// Column top / d.
    pub const TOP_D: &str = "top_d";
    /// Z.
    pub const COORDINATION: &str = "coordination";
    /// Z with wall contacts.
    pub const COORDINATION_WALLS: &str = "coordination_walls";
    /// Touching particle pairs.
    pub const CONTACTS: &str = "contacts";
    /// f̄_n, N.
    pub const MEAN_NORMAL_FORCE_N: &str = "mean_normal_force_N";
    /// f̄_n / (ρ d³ g).
    pub const MEAN_NORMAL_FORCE_STAR: &str = "mean_normal_force_star";
    /// φ by centre count.
    pub const PHI_CENTRES: &str = "phi_centres";
    /// φ by intersection volume.
    pub const PHI_VOLUME: &str = "phi_volume";
    /// Z without rattlers.
    pub const COORDINATION_NO_RATTLERS: &str = "coordination_no_rattlers";
    /// Rattlers.
    pub const RATTLERS: &str = "rattlers";
    /// ⟨ζ⟩.
    pub const ZETA_MEAN: &str = "zeta_mean";
    /// G^ζ.
    pub const ZETA_GINI: &str = "zeta_gini";
    /// Contacts with ζ > 1.
    pub const ZETA_VIOLATIONS: &str = "zeta_violations";
    /// Force chains.
    pub const CHAINS: &str = "chains";
    /// Mean chain length, particles.
    pub const CHAIN_MEAN_LENGTH: &str = "chain_mean_length";
    /// ⟨F⟩, N.
    pub const CHAIN_MEAN_INTENSITY_N: &str = "chain_mean_intensity_N";
    /// ⟨F⟩ / (ρ d³ g).
    pub const CHAIN_MEAN_INTENSITY_STAR: &str = "chain_mean_intensity_star";
    /// G^F.
    pub const CHAIN_GINI: &str = "chain_gini";
    /// Largest speed, m/s.
    pub const MAX_SPEED_M_S: &str = "max_speed_m_s";
    /// Largest speed / √(g d).
    pub const MAX_SPEED_STAR: &str = "max_speed_star";
    /// f̄_n / (m g).
    pub const MEAN_NORMAL_FORCE_MG: &str = "mean_normal_force_mg";
    /// ⟨ζ⟩ over the strong network.
    pub const ZETA_MEAN_STRONG: &str = "zeta_mean_strong";
    /// Spheres deleted by outflow boundaries so far.
    pub const OUTFLOW: &str = "outflow";
    /// Their mass, kg.
    pub const OUTFLOW_MASS_KG: &str = "outflow_mass_kg";
    /// Spheres inserted so far.
    pub const INSERTED: &str = "inserted";
    /// Spheres an insertion batch found no room for so far.
    pub const NOT_INSERTED: &str = "not_inserted";
    /// Spheres without a wall contact that fail the whole-sphere stability check.
    pub const STABILITY_FAILING_BULK: &str = "stability_failing_bulk";
    /// Failing spheres with one wall contact.
    pub const STABILITY_FAILING_WALL: &str = "stability_failing_wall";
    /// Failing spheres with two or more wall contacts (edges and corners).
    pub const STABILITY_FAILING_EDGE: &str = "stability_failing_edge";
    /// All failing spheres / N.
    pub const STABILITY_FAILING_FRACTION: &str = "stability_failing_fraction";
    /// The largest λ of a sphere's block (stable below 4).
    pub const STABILITY_LAMBDA_MAX: &str = "stability_lambda_max";
    /// Height of that sphere's centre / d.
    pub const STABILITY_WORST_Z_D: &str = "stability_worst_z_d";
}

/// The scales of a run's reduced units (d is the diameter of the run's first spheres) and its
/// reference particle mass m (for m g d and m g).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// d, ρ and g of the reduced units.
    pub units: ReducedUnits,
    /// Reference particle mass m, kg.
    pub mass: f64,
}

impl Scales {
    /// m g d, J: the energy unit of the settle criterion.
    pub fn mgd(&self) -> f64 {
        self.mass * self.units.gravity * self.units.diameter
    }
}

/// What one row is computed from: the sample, the stage it was taken in, the particles
/// removed so far, and the run's scales.
#[derive(Debug, Clone, Copy)]
pub struct Observables<'a> {
    /// The sample (SI).
    pub sample: &'a Sample,
    /// Index of the stage in force.
    pub stage: usize,
    /// Particles removed so far.
    pub removed: u64,
    /// The run's scales.
    pub scales: &'a Scales,
    /// The load on each wall, by wall index (empty where none was measured).
    pub walls: &'a [crate::physics::contact::WallLoad],
    /// The insertion and outflow counts so far.
    pub flow: FlowCounts,
    /// The observables of each species (empty with one species), named by `species_names`.
    pub species: &'a [crate::observe::species::SpeciesSample],
    /// The names of `species`.
    pub species_names: &'a [String],
}

/// The insertion and outflow counts of a run so far (kept by
/// [`Flow`](crate::protocol::flow::Flow), read by a row).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FlowCounts {
    /// Spheres deleted by outflow so far.
    pub out_count: u64,
    /// Their mass, kg.
    pub out_mass: f64,
    /// Spheres inserted so far.
    pub inserted: u64,
    /// Spheres an insertion batch could not place (no room left in its region) so far.
    pub not_inserted: u64,
}

/// One observable of the table.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Its `series.csv` column (None: for criteria only).
    pub column: Option<&'static str>,
    /// The name a criterion reads it by, `o.NAME` (None: in the CSV only).
    pub key: Option<&'static str>,
    /// Unit, for the docs ("" for a pure number).
    pub unit: &'static str,
    /// Integer-valued: criteria see an integer.
    pub count: bool,
    /// The value.
    pub value: fn(&Observables) -> f64,
}

/// A value as a criterion sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A count.
    Int(i64),
    /// A real number.
    Real(f64),
}

const fn col(
    column: &'static str,
    key: Option<&'static str>,
    unit: &'static str,
    value: fn(&Observables) -> f64,
) -> Entry {
    Entry {
        column: Some(column),
        key,
        unit,
        count: false,
        value,
    }
}

const fn count(column: &'static str, value: fn(&Observables) -> f64) -> Entry {
    Entry {
        column: Some(column),
        key: Some(column),
        unit: "",
        count: true,
        value,
    }
}

/// A column of the whole-sphere stability check (in the CSV only; a pure number unless the
/// entry sets its unit).
const fn checked(column: &'static str, value: fn(&Observables) -> f64) -> Entry {
    Entry {
        column: Some(column),
        key: None,
        unit: "",
        count: false,
        value,
    }
}

/// `f` of the row's whole-sphere check, NaN on a row without one.
fn check_value(o: &Observables, f: fn(&StabilityCheck) -> f64) -> f64 {
    o.sample.stability.as_ref().map_or(f64::NAN, f)
}

fn per_particle(s: &Sample) -> f64 {
    s.kinetic_energy / s.particles.max(1) as f64
}

/// Every observable, in `series.csv` column order (criterion-only entries last).
pub const TABLE: &[Entry] = {
    use name::*;
    &[
        col(TIME_S, Some("time"), "s", |o| o.sample.time),
        col(TIME_STAR, Some(TIME_STAR), "", |o| {
            o.scales.units.time(o.sample.time)
        }),
        count(STEP, |o| o.sample.step as f64),
        count(STAGE, |o| o.stage as f64),
        count(PARTICLES, |o| o.sample.particles as f64),
        count(REMOVED, |o| o.removed as f64),
        col(KINETIC_ENERGY_J, Some("kinetic_energy"), "J", |o| {
            o.sample.kinetic_energy
        }),
        col(
            KINETIC_ENERGY_PER_PARTICLE_MGD,
            Some(KINETIC_ENERGY_PER_PARTICLE_MGD),
            "m g d",
            |o| per_particle(o.sample) / o.scales.mgd(),
        ),
        count(N_K, |o| o.sample.n_k as f64),
        count(N_K_PEAK, |o| o.sample.n_k_peak as f64),
        col(Z_CM_M, Some("z_cm"), "m", |o| o.sample.z_cm),
        col(Z_CM_D, Some(Z_CM_D), "d", |o| {
            o.scales.units.length(o.sample.z_cm)
        }),
        col(TOP_M, Some("top"), "m", |o| o.sample.top),
        col(TOP_D, Some(TOP_D), "d", |o| {
            o.scales.units.length(o.sample.top)
        }),
        col(COORDINATION, Some(COORDINATION), "", |o| {
            o.sample.coordination
        }),
        col(COORDINATION_WALLS, Some(COORDINATION_WALLS), "", |o| {
            o.sample.coordination_walls
        }),
        count(CONTACTS, |o| o.sample.contacts as f64),
        col(MEAN_NORMAL_FORCE_N, Some("mean_normal_force"), "N", |o| {
            o.sample.mean_normal_force
        }),
        col(
            MEAN_NORMAL_FORCE_STAR,
            Some(MEAN_NORMAL_FORCE_STAR),
            "ρ d³ g",
            |o| o.scales.units.force(o.sample.mean_normal_force),
        ),
        col(PHI_CENTRES, Some(PHI_CENTRES), "", |o| o.sample.phi_centres),
        col(PHI_VOLUME, Some(PHI_VOLUME), "", |o| o.sample.phi_volume),
        col(
            COORDINATION_NO_RATTLERS,
            Some(COORDINATION_NO_RATTLERS),
            "",
            |o| o.sample.coordination_no_rattlers,
        ),
        // Counts of the costly observables: NaN on rows that did not measure them.
        count(RATTLERS, |o| detail(o, o.sample.rattlers)),
        col(ZETA_MEAN, Some(ZETA_MEAN), "", |o| o.sample.zeta_mean),
        col(ZETA_GINI, Some(ZETA_GINI), "", |o| o.sample.zeta_gini),
        count(ZETA_VIOLATIONS, |o| o.sample.zeta_violations as f64),
        count(CHAINS, |o| detail(o, o.sample.chains)),
        col(
            CHAIN_MEAN_LENGTH,
            Some(CHAIN_MEAN_LENGTH),
            "particles",
            |o| o.sample.chain_mean_length,
        ),
        col(
            CHAIN_MEAN_INTENSITY_N,
            Some("chain_mean_intensity"),
            "N",
            |o| o.sample.chain_mean_intensity,
        ),
        col(
            CHAIN_MEAN_INTENSITY_STAR,
            Some(CHAIN_MEAN_INTENSITY_STAR),
            "ρ d³ g",
            |o| o.scales.units.force(o.sample.chain_mean_intensity),
        ),
        col(CHAIN_GINI, Some(CHAIN_GINI), "", |o| o.sample.chain_gini),
        col(MAX_SPEED_M_S, Some("max_speed"), "m/s", |o| {
            o.sample.max_speed
        }),
        col(MAX_SPEED_STAR, Some(MAX_SPEED_STAR), "√(g d)", |o| {
            let u = &o.scales.units;
            o.sample.max_speed / (u.gravity * u.diameter).sqrt()
        }),
        col(
            MEAN_NORMAL_FORCE_MG,
            Some(MEAN_NORMAL_FORCE_MG),
            "m g",
            |o| o.sample.mean_normal_force / (o.scales.mass * o.scales.units.gravity),
        ),
        col(ZETA_MEAN_STRONG, Some(ZETA_MEAN_STRONG), "", |o| {
            o.sample.zeta_mean_strong
        }),
        count(OUTFLOW, |o| o.flow.out_count as f64),
        col(OUTFLOW_MASS_KG, Some("outflow_mass"), "kg", |o| {
            o.flow.out_mass
        }),
        count(INSERTED, |o| o.flow.inserted as f64),
        count(NOT_INSERTED, |o| o.flow.not_inserted as f64),
        count(N_K_ROTATION, |o| o.sample.n_k_rotation as f64),
        count(N_K_ROTATION_PEAK, |o| o.sample.n_k_rotation_peak as f64),
        // The whole-sphere stability check, on the rows that measure the costlier observables
        // (NaN on the others; in the CSV only).
        checked(STABILITY_FAILING_BULK, |o| {
            check_value(o, |c| c.failing_bulk as f64)
        }),
        checked(STABILITY_FAILING_WALL, |o| {
            check_value(o, |c| c.failing_wall as f64)
        }),
        checked(STABILITY_FAILING_EDGE, |o| {
            check_value(o, |c| c.failing_edge as f64)
        }),
        checked(STABILITY_FAILING_FRACTION, |o| {
            check_value(o, StabilityCheck::failing_fraction)
        }),
        checked(STABILITY_LAMBDA_MAX, |o| {
            check_value(o, |c| c.worst.map_or(f64::NAN, |w| w.lambda))
        }),
        Entry {
            unit: "d",
            ..checked(STABILITY_WORST_Z_D, |o| {
                let z = check_value(o, |c| c.worst.map_or(f64::NAN, |w| w.position.z));
                o.scales.units.length(z)
            })
        },
        // For criteria only: the energy per particle in J and the energy unit m g d.
        Entry {
            column: None,
            key: Some("kinetic_energy_per_particle"),
            unit: "J",
            count: false,
            value: |o| per_particle(o.sample),
        },
        Entry {
            column: None,
            key: Some("mgd"),
            unit: "J",
            count: false,
            value: |o| o.scales.mgd(),
        },
    ]
};

fn detail(o: &Observables, n: usize) -> f64 {
    if o.sample.detail { n as f64 } else { f64::NAN }
}

/// The `series.csv` header.
pub fn header() -> Vec<&'static str> {
    TABLE.iter().filter_map(|e| e.column).collect()
}

/// One `series.csv` row, in [`header`] order.
pub fn row(o: &Observables) -> Vec<f64> {
    TABLE
        .iter()
        .filter(|e| e.column.is_some())
        .map(|e| (e.value)(o))
        .collect()
}

/// The values a criterion reads, by name.
pub fn criterion_values(o: &Observables) -> Vec<(&'static str, Value)> {
    TABLE
        .iter()
        .filter_map(|e| {
            let key = e.key?;
            let v = (e.value)(o);
            Some((
                key,
                if e.count && v.is_finite() {
                    Value::Int(v as i64)
                } else {
                    Value::Real(v)
                },
            ))
        })
        .collect()
}

/// The names a criterion can read, in table order.
pub fn criterion_keys() -> Vec<&'static str> {
    TABLE.iter().filter_map(|e| e.key).collect()
}

/// Whether `series.csv` has a column `name`.
pub fn is_column(name: &str) -> bool {
    TABLE.iter().any(|e| e.column == Some(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scales() -> Scales {
        Scales {
            units: ReducedUnits::PAPER,
            mass: 1.309e-6,
        }
    }

    /// The observables of `s` in stage `stage` with `removed` spheres removed, no walls, one
    /// species and no flow.
    fn view<'a>(s: &'a Sample, sc: &'a Scales, stage: usize, removed: u64) -> Observables<'a> {
        Observables {
            sample: s,
            stage,
            removed,
            scales: sc,
            walls: &[],
            species: &[],
            species_names: &[],
            flow: FlowCounts::default(),
        }
    }

    fn sample() -> Sample {
        Sample {
            time: 0.25,
            step: 25_000,
            particles: 1000,
            kinetic_energy: 2e-6,
            n_k: 7,
            n_k_peak: 9,
            z_cm: 0.01,
            top: 0.02,
            coordination: 4.5,
            rattlers: 11,
            chains: 3,
            detail: true,
            mean_normal_force: 3e-5,
            max_speed: 0.1,
            ..Default::default()
        }
    }

    #[test]
    fn header_row_and_criterion_values_agree() {
        let (s, sc) = (sample(), scales());
        let o = view(&s, &sc, 2, 30);
        let (h, r) = (header(), row(&o));
        assert_eq!(h.len(), r.len());
        let mut names = h.clone();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), h.len(), "column names are unique");
        let values = criterion_values(&o);
        let mut keys: Vec<_> = values.iter().map(|v| v.0).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), values.len(), "criterion names are unique");
        // Every entry with both names gives the criterion the CSV's value.
        for e in TABLE {
            let (Some(c), Some(k)) = (e.column, e.key) else {
                continue;
            };
            let csv = r[h.iter().position(|x| *x == c).unwrap()];
            let v = values.iter().find(|v| v.0 == k).unwrap().1;
            match v {
                Value::Int(i) => assert_eq!(i as f64, csv, "{c}"),
                Value::Real(x) => assert!(x == csv || x.is_nan() && csv.is_nan(), "{c}"),
            }
        }
        // Spot checks of the getters against the sample.
        let at = |name: &str| r[h.iter().position(|x| *x == name).unwrap()];
        assert_eq!(at(name::STAGE), 2.0);
        assert_eq!(at(name::REMOVED), 30.0);
        assert_eq!(at(name::RATTLERS), 11.0);
        assert_eq!(at(name::Z_CM_D), 10.0);
        assert!((at(name::TIME_STAR) - 0.25 / ReducedUnits::PAPER.time_unit()).abs() < 1e-12);
    }

    #[test]
    fn counts_not_measured_are_nan() {
        let s = Sample {
            detail: false,
            ..sample()
        };
        let sc = scales();
        let o = view(&s, &sc, 0, 0);
        let (h, r) = (header(), row(&o));
        for c in [
            name::RATTLERS,
            name::CHAINS,
            name::STABILITY_FAILING_BULK,
            name::STABILITY_FAILING_FRACTION,
            name::STABILITY_LAMBDA_MAX,
            name::STABILITY_WORST_Z_D,
        ] {
            assert!(r[h.iter().position(|x| *x == c).unwrap()].is_nan(), "{c}");
        }
    }

    #[test]
    fn the_stability_columns_come_from_the_rows_check() {
        use crate::observe::stability::{Site, WorstSphere};
        let check = StabilityCheck {
            dt: 1e-5,
            spheres: 1000,
            bulk: 900,
            failing_bulk: 3,
            failing_wall: 5,
            failing_edge: 2,
            worst: Some(WorstSphere {
                id: 17,
                lambda: 5.4,
                position: glam::DVec3::new(0.0, 0.0, 0.004),
                site: Site::Edge,
                sphere_contacts: 2,
                wall_contacts: 2,
                limit: 8.1e-6,
            }),
        };
        let s = Sample {
            stability: Some(check),
            ..sample()
        };
        let sc = scales();
        let o = view(&s, &sc, 1, 0);
        let (h, r) = (header(), row(&o));
        let at = |name: &str| r[h.iter().position(|x| *x == name).unwrap()];
        assert_eq!(at(name::STABILITY_FAILING_BULK), 3.0);
        assert_eq!(at(name::STABILITY_FAILING_WALL), 5.0);
        assert_eq!(at(name::STABILITY_FAILING_EDGE), 2.0);
        assert_eq!(at(name::STABILITY_FAILING_FRACTION), 0.01);
        assert_eq!(at(name::STABILITY_LAMBDA_MAX), 5.4);
        // 4 mm over the paper's d = 1 mm.
        assert!((at(name::STABILITY_WORST_Z_D) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn the_historical_columns_are_kept_in_order() {
        // `series.csv` files already written are read by the report: the first columns keep
        // their places.
        assert_eq!(
            &header()[..6],
            &[
                "time_s",
                "time_star",
                "step",
                "stage",
                "particles",
                "removed"
            ]
        );
        // New columns are appended: the 41 of the runs before the stability columns keep
        // their places.
        assert_eq!(header().len(), 47);
        assert_eq!(header()[40], name::N_K_ROTATION_PEAK);
        assert_eq!(header().last(), Some(&name::STABILITY_WORST_Z_D));
        assert!(is_column("zeta_mean_strong") && !is_column("mgd"));
    }
}
