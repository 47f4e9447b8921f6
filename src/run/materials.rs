//! The run's material table from its plan ([`RunSpec::materials`]): each material's contact
//! with itself, the mixing rule between two materials, the pairs given, the walls' own
//! friction; and which species are measured on their own. Reads the plan; writes nothing.

use crate::error::{Result, UnjamError};
use crate::run::material_spec::MaterialSpec;
use crate::run::plan::RunSpec;
use crate::units::fmt_number;
use crate::world::contact_part::PartKind;
use crate::world::{ContactParams, Materials};

impl RunSpec {
    /// The density of material `k`, kg/m³ (0 where it is not declared).
    pub fn density_of(&self, k: u16) -> f64 {
        self.material_spec(k).map_or(0.0, |m| m.density)
    }

    /// The materials whose spheres are measured on their own (`series.csv` columns per
    /// species): those with spheres, when more than one material has spheres; else none.
    pub fn measured_species(&self) -> Vec<u16> {
        let kinds: Vec<u16> = (0..=self.species.len() as u16)
            .filter(|&k| self.has_spheres_of(k))
            .collect();
        if kinds.len() > 1 { kinds } else { Vec::new() }
    }

    /// The names of [`measured_species`](Self::measured_species).
    pub fn measured_species_names(&self) -> Vec<String> {
        let names = self.material_names();
        self.measured_species()
            .iter()
            .map(|&k| names[k as usize].clone())
            .collect()
    }

    /// The names of the materials, by index.
    pub fn material_names(&self) -> Vec<String> {
        std::iter::once(
            self.material_name
                .clone()
                .unwrap_or_else(|| "spheres".into()),
        )
        .chain(self.species.iter().map(|s| s.name.clone()))
        .collect()
    }

    /// The index of the material called `name`.
    pub fn material_index(&self, name: &str) -> Option<u16> {
        self.material_names()
            .iter()
            .position(|n| n == name)
            .map(|k| k as u16)
    }

    /// The material of index `k`.
    fn material_spec(&self, k: u16) -> Option<MaterialSpec> {
        match k {
            0 => self.material,
            k => self.species.get(k as usize - 1).map(|s| s.material),
        }
    }

    /// Refuses spheres of material `k` and diameter `d` (m) that their own weight alone, under
    /// the run's gravity, would press into a like sphere deeper than the runaway-overlap
    /// limit: the static overlap m g/k (linear law) or (3 m g/(4 E* √R*))^{2/3} (Hertz,
    /// R* = R/2), as a fraction of R. A run with such a gravity stops at its first contact.
    pub fn check_weight(&self, k: u16, d: f64) -> Result<()> {
        let g = self.gravity.length();
        let Some(m) = self.material_spec(k).filter(|_| g > 0.0 && d > 0.0) else {
            return Ok(());
        };
        let r = 0.5 * d;
        let mass = m.density * std::f64::consts::PI * d.powi(3) / 6.0;
        // (A material whose constants fail is refused at its own line.)
        let Ok(p) = m.contact(mass) else {
            return Ok(());
        };
        let weight = mass * g;
        let overlap = match p.model.normal {
            crate::world::NormalLaw::Linear => weight / p.normal_stiffness,
            crate::world::NormalLaw::Hertz => {
                (3.0 * weight / (4.0 * p.contact_modulus * (0.5 * r).sqrt())).powf(2.0 / 3.0)
            }
        };
        let fraction = overlap / r;
        if fraction > self.max_overlap_fraction {
            return Err(UnjamError::invalid(format!(
                "gravity {} m/s² presses a sphere of {} m of material \"{}\" into a like sphere \
                 by {} of its radius under its own weight alone (m g = {} N), above the \
                 runaway-overlap limit {}: the run would stop at its first contact; check \
                 `gravity` (9.81 m/s² on Earth)",
                fmt_number(g),
                fmt_number(d),
                self.material_names()[k as usize],
                fmt_number(fraction),
                fmt_number(weight),
                fmt_number(self.max_overlap_fraction),
            )));
        }
        Ok(())
    }

    /// Whether any sphere of material `k` is planned (fills, spheres, insertions).
    pub fn has_spheres_of(&self, k: u16) -> bool {
        self.fills.iter().any(|f| f.species == k)
            || self.spheres.iter().any(|s| s.species == k)
            || self.insertions().any(|(b, _)| b.species == k)
    }

    /// The mass of the mean sphere of material `k` (its own spheres, or the run's mean
    /// diameter for a material without spheres), kg.
    fn species_mass(&self, k: u16, m: &MaterialSpec) -> Result<f64> {
        let d = self
            .mean_diameter_of(Some(k))
            .or(self.mean_diameter())
            .ok_or_else(|| UnjamError::invalid("no spheres: call run.fill or run.sphere"))?;
        Ok(m.density * std::f64::consts::PI * d.powi(3) / 6.0)
    }

    /// The material table of the run: each material's constants with itself (a collision
    /// form with the mass of its own mean sphere), the mixing rule between two materials
    /// ([`ContactParams::mix`]), the pairs given by `pair`, and the walls' own friction as
    /// a material `"walls"` after all others. Returns the table and the material of the
    /// walls that name none.
    pub fn materials(&self) -> Result<(Materials, u16)> {
        let first = self
            .material
            .ok_or_else(|| UnjamError::invalid("no material: call run.material(#{ … }) first"))?;
        let names = self.material_names();
        let mut own = Vec::with_capacity(names.len());
        let mut mass = Vec::with_capacity(names.len());
        for k in 0..names.len() as u16 {
            let m = self.material_spec(k).expect("index in range");
            let mk = self.species_mass(k, &m)?;
            let p = m.contact(mk).map_err(|e| {
                UnjamError::invalid(format!("material \"{}\": {}", names[k as usize], e.message))
            })?;
            if p.rolling_arm != first.rolling_arm || p.clip_normal_force != first.clip_normal_force
            {
                return Err(UnjamError::invalid(format!(
                    "material \"{}\": `rolling_arm` and `clip_normal_force` must be the same \
                     for every material of a run",
                    names[k as usize]
                )));
            }
            own.push(p);
            // A material without spheres is a wall's: infinitely heavy in a pair.
            mass.push(if self.has_spheres_of(k) {
                mk
            } else {
                f64::INFINITY
            });
        }
        let mix = |j: usize, k: usize| {
            let (a, mut b) = (&own[j], own[k]);
            let pair = self
                .pairs
                .iter()
                .find(|q| (q.a as usize, q.b as usize) == (j, k));
            // Two wall materials never touch: any constants do.
            let apart = !(self.has_spheres_of(j as u16) || self.has_spheres_of(k as u16));
            let unlike = |x: bool| x && !apart;
            if a.model.normal != b.model.normal || a.model.tangential != b.model.tangential {
                // Unlike laws have no mixed model: the pair gives its own normal law.
                if unlike(pair.is_none_or(|q| q.normal.is_none())) {
                    return Err(UnjamError::invalid(format!(
                        "materials \"{0}\" ({2}) and \"{1}\" ({3}) touch, and unlike laws have \
                         no mixed model: give the pair its own law, r.pair(#{{ materials: \
                         [\"{0}\", \"{1}\"], normal: \"hertz\", young_modulus, poisson_ratio, \
                         restitution }}), or the linear law's `stiffness` and `damping` (or \
                         `collision_time` and `restitution`)",
                        names[j],
                        names[k],
                        a.model.describe(),
                        b.model.describe()
                    )));
                }
                // For the mixing only: the pair's law then replaces what b takes.
                b.take_normal_and_tangential_of(a);
            }
            // The other parts mix as usual where they agree; where they differ, the pair
            // gives its own.
            // Parts of one's own likewise: alike on both sides, or settled by the pair (its
            // own part, or a built-in law of the kind of the part it drops).
            let gives = |k: PartKind| pair.is_some_and(|q| q.gives(k));
            let own_kind = a.model.own_kind().or(b.model.own_kind());
            let parts = [
                (
                    "rolling",
                    a.model.rolling != b.model.rolling,
                    gives(PartKind::Rolling),
                ),
                (
                    "twisting",
                    a.model.twisting != b.model.twisting,
                    gives(PartKind::Twisting),
                ),
                (
                    "cohesion",
                    a.model.cohesion != b.model.cohesion,
                    gives(PartKind::Cohesion),
                ),
                (
                    own_kind.map_or("own", PartKind::option),
                    a.model.own != b.model.own,
                    pair.is_some_and(|q| q.own.is_some()) || own_kind.is_some_and(gives),
                ),
            ];
            for (part, differ, given) in parts {
                if unlike(differ && !given) {
                    return Err(UnjamError::invalid(format!(
                        "materials \"{}\" ({}) and \"{}\" ({}) touch, and their {part} laws \
                         differ: unlike parts have no mixed model, so give the pair its own \
                         `{part}` with r.pair",
                        names[j],
                        a.model.describe(),
                        names[k],
                        own[k].model.describe()
                    )));
                }
            }
            b.model.rolling = a.model.rolling;
            b.model.twisting = a.model.twisting;
            b.model.cohesion = a.model.cohesion;
            if b.model.own != a.model.own {
                // For the mixing only: the pair's own part (or its built-in law) replaces it.
                b.model.own = a.model.own;
                b.own_values = a.own_values;
            }
            ContactParams::mix(a, &b).map_err(|e| {
                UnjamError::invalid(format!(
                    "materials \"{}\" and \"{}\": {}",
                    names[j], names[k], e.message
                ))
            })
        };
        let mut table = Materials::uniform(&names[0], own[0]);
        for k in 1..names.len() {
            table.add(&names[k], own[k]);
            for j in 0..k {
                table.set_pair(j as u16, k as u16, mix(j, k)?)?;
            }
        }
        for pair in &self.pairs {
            let (ma, mb) = (mass[pair.a as usize], mass[pair.b as usize]);
            let m_eff = match (ma.is_finite(), mb.is_finite()) {
                (true, true) => ma * mb / (ma + mb),
                (true, false) => ma,
                (false, true) => mb,
                (false, false) => {
                    return Err(UnjamError::invalid(format!(
                        "pair {} – {}: neither material has spheres, so the pair never touches",
                        names[pair.a as usize], names[pair.b as usize]
                    )));
                }
            };
            let p = pair.apply(table.pair(pair.a, pair.b), m_eff).map_err(|e| {
                UnjamError::invalid(format!(
                    "pair {} – {}: {}",
                    names[pair.a as usize], names[pair.b as usize], e.message
                ))
            })?;
            table.set_pair(pair.a, pair.b, p)?;
        }
        let m0 = self.species_mass(0, &first)?;
        let walls = match first.wall_contact(m0)? {
            Some(w) => {
                let k = table.add("walls", w);
                // The walls' friction with the later species: mixed with theirs.
                for j in 1..k {
                    table.set_pair(j, k, ContactParams::mix(&own[j as usize], &w)?)?;
                }
                k
            }
            None => 0,
        };
        Ok((table, walls))
    }

    /// The Rayleigh time step π R √(ρ/G)/(0.1631 ν + 0.8766) (G = E/(2(1 + ν))) of the
    /// smallest sphere of each Hertz material with spheres, the least of them (s), as Yade
    /// and LIGGGHTS users quote it; None without a Hertz material.
    pub fn rayleigh_time_step(&self) -> Option<f64> {
        let r = 0.5 * self.min_diameter()?;
        (0..=self.species.len() as u16)
            .filter(|&k| self.has_spheres_of(k))
            .filter_map(|k| match self.material_spec(k)?.normal {
                crate::run::material_spec::NormalSpec::Hertz {
                    young_modulus,
                    poisson_ratio,
                    ..
                } => {
                    let g = young_modulus / (2.0 * (1.0 + poisson_ratio));
                    let rho = self.density_of(k);
                    Some(
                        std::f64::consts::PI * r * (rho / g).sqrt()
                            / (0.1631 * poisson_ratio + 0.8766),
                    )
                }
                _ => None,
            })
            .reduce(f64::min)
    }

    /// The material and the reference mass of its spheres, or an error saying what is
    /// missing.
    pub fn contact(&self) -> Result<(MaterialSpec, ContactParams, f64)> {
        let m = self
            .material
            .ok_or_else(|| UnjamError::invalid("no material: call run.material(#{ … }) first"))?;
        let d = self
            .mean_diameter()
            .ok_or_else(|| UnjamError::invalid("no spheres: call run.fill or run.sphere"))?;
        let mass = m.density * std::f64::consts::PI * d.powi(3) / 6.0;
        Ok((m, m.contact(mass)?, mass))
    }
}
