//! The paper's column (protocol §1–2): a 24 d × 24 d box with a floor, open top, filled with
//! spheres at random non-overlapping positions — monodisperse as in the paper, or with
//! diameters uniform in [(1 − s) d, (1 + s) d]. Builds a ready [`Simulation`].

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};
use crate::protocol::fill::{fill_height, random_positions, random_positions_among};
use crate::protocol::sizes::SizeDistribution;
use crate::simulation::{Simulation, SimulationConfig};
use crate::world::{ContactParams, Materials, Wall};

/// A box of sphere diameter `diameter`, filled at random.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Column {
    /// Number of spheres N0 (the paper: 30 000).
    pub particles: usize,
    /// Sphere diameter d, m (the paper: 1 mm).
    pub diameter: f64,
    /// Density ρ, kg/m³ (the paper: 2500).
    pub density: f64,
    /// Lateral box size in diameters (the paper: 24).
    pub width_d: f64,
    /// Packing fraction of the random fill (sets the fill height; 0.25 is loose enough for
    /// random addition and gives the ~110 d tall region of the peer inputs for N = 30 000).
    pub fill_fraction: f64,
    /// Seed of the fill.
    pub seed: u64,
    /// Contact constants of sphere–sphere and sphere–wall contacts.
    pub contact: ContactParams,
    /// Time step, s.
    pub dt: f64,
    /// Worker threads.
    pub threads: usize,
    /// Size spread s: diameters uniform in [(1 − s) d, (1 + s) d] by number (0: all d, the
    /// paper; 0.5: a size ratio of 3).
    #[serde(default)]
    pub size_spread: f64,
}

impl Default for Column {
    /// The paper: 30 000 spheres of 1 mm, ρ = 2500 kg/m³, 24 d × 24 d, its contact constants
    /// with μ_p = 0.5, Δt = 1e-5 s.
    fn default() -> Self {
        Self {
            particles: 30_000,
            diameter: 1e-3,
            density: 2500.0,
            width_d: 24.0,
            fill_fraction: 0.25,
            seed: 1,
            contact: ContactParams::default(),
            dt: 1e-5,
            threads: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            size_spread: 0.0,
        }
    }
}

impl Column {
    /// Height of the fill region, m: [`fill_height`] (N π d³/6 / (φ_fill L²), at least 2 d),
    /// the rule the scripts' `fill` uses.
    pub fn fill_height(&self) -> f64 {
        let l = self.width_d * self.diameter;
        // Spread sizes: the mean volume is (1 + s²) times d³ (E[(1 + sU)³], U uniform in
        // [−1, 1]), and the region grows with it to keep φ_fill.
        let s = self.size_spread;
        let d = self.diameter * (1.0 + s * s).cbrt();
        fill_height(self.particles, d, l, l, self.fill_fraction)
    }

    /// Builds the box, fills it, and returns the simulation (nothing stepped yet).
    pub fn build(&self) -> Result<Simulation> {
        let sim = self.build_empty()?;
        self.fill(sim)
    }

    /// Fills `sim` with this column's spheres at random over its floor, [0, l]² × [0, h]
    /// (every centre at least a radius inside, so a box periodic over [0, l)² has no overlap
    /// through its seam either).
    pub(crate) fn fill(&self, mut sim: Simulation) -> Result<Simulation> {
        let l = self.width_d * self.diameter;
        let (lo, hi) = (DVec3::ZERO, DVec3::new(l, l, self.fill_height()));
        if self.size_spread == 0.0 {
            let r = 0.5 * self.diameter;
            let x = random_positions(lo, hi, self.particles, r, self.seed)?;
            sim.spawn_spheres(
                Materials::SPHERES,
                r,
                self.density,
                x.into_iter().map(|x| (x, DVec3::ZERO)),
            )?;
            return Ok(sim);
        }
        let radii: Vec<f64> = SizeDistribution::Uniform {
            min: (1.0 - self.size_spread) * self.diameter,
            max: (1.0 + self.size_spread) * self.diameter,
        }
        .draw(self.particles, self.seed)?
        .into_iter()
        .map(|d| 0.5 * d)
        .collect();
        let x = random_positions_among(lo, hi, &radii, self.seed, &[], &[])?;
        sim.spawn_sized_spheres(
            Materials::SPHERES,
            self.density,
            x.into_iter().zip(radii).map(|(x, r)| (x, DVec3::ZERO, r)),
        )?;
        Ok(sim)
    }

    /// Builds the box with its walls and no particles.
    pub fn build_empty(&self) -> Result<Simulation> {
        let mut sim = Simulation::new(self.config()?)?;
        let l = self.width_d * self.diameter;
        for wall in Wall::open_box(l, l, 0) {
            sim.add_wall(wall)?;
        }
        Ok(sim)
    }

    /// The simulation settings of this column: its step, threads, skin d/10 and one material.
    pub(crate) fn config(&self) -> Result<SimulationConfig> {
        if !(self.fill_fraction > 0.0 && self.fill_fraction < 0.4) {
            return Err(UnjamError::invalid(format!(
                "fill_fraction {} must lie in (0, 0.4): random addition jams near 0.38",
                self.fill_fraction
            )));
        }
        Ok(SimulationConfig {
            dt: self.dt,
            threads: self.threads,
            skin: 0.1 * self.diameter,
            materials: Materials::uniform("glass", self.contact),
            ..Default::default()
        })
    }
}

impl Column {
    /// What a cached packing of this column is made by: its parameters as text, less the
    /// thread count (it changes no bit). A monodisperse column is named as it was before
    /// sizes could spread, so that its cached packings stay valid.
    pub(crate) fn description(&self) -> String {
        format!(
            "{:?}",
            Column {
                threads: 1,
                ..self.clone()
            }
        )
        .replace(", size_spread: 0.0", "")
    }

    /// The simulation cached in `packing`, on this column's thread count: the particles, the
    /// walls and the contact history as the settle left them, so that a benchmark starts
    /// from loaded springs (it steps to the same bits as the settled simulation would have).
    pub fn restore(&self, packing: &crate::simulation::packing::Packing) -> Result<Simulation> {
        packing.state.restore(self.threads)
    }

    /// Loads the settled packing cached at `path` if it was made with this column's geometry,
    /// contact constants and seed; otherwise fills, settles with `criterion`, and caches it.
    pub fn settled_cached(
        &self,
        path: &std::path::Path,
        criterion: &crate::simulation::settle::SettleCriterion,
    ) -> Result<Simulation> {
        self.settled_cached_reporting(path, criterion, &mut |_, _| {})
    }

    /// [`settled_cached`](Self::settled_cached), with the settle's `progress` (see
    /// [`settle_reporting`](crate::simulation::settle::settle_reporting)) while it builds.
    pub fn settled_cached_reporting(
        &self,
        path: &std::path::Path,
        criterion: &crate::simulation::settle::SettleCriterion,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<Simulation> {
        use crate::simulation::packing::{PACKING_VERSION, Packing};
        let made_by = self.description();
        if let Ok(p) = Packing::load(path)
            && p.made_by == made_by
        {
            return self.restore_dropping(p);
        }
        let mut sim = self.build()?;
        let m = self.density * std::f64::consts::PI * self.diameter.powi(3) / 6.0;
        crate::simulation::settle::settle_reporting(
            &mut sim,
            criterion,
            m * crate::units::G * self.diameter,
            progress,
        )?;
        Packing {
            version: PACKING_VERSION,
            made_by,
            state: crate::simulation::state::SimulationState::capture(&mut sim)?,
        }
        .save(path)?;
        drop(sim);
        self.restore_dropping(Packing::load(path)?)
    }

    /// [`restore`](Self::restore), then drops the packing and hands the memory its load
    /// freed back to the system ([`return_freed_memory`](crate::io::memory::return_freed_memory)).
    pub(crate) fn restore_dropping(
        &self,
        packing: crate::simulation::packing::Packing,
    ) -> Result<Simulation> {
        let sim = self.restore(&packing);
        drop(packing);
        crate::io::memory::return_freed_memory();
        sim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::contact::ContactStore;
    use crate::simulation::settle::SettleCriterion;

    #[test]
    fn a_cached_packing_comes_back_with_its_springs_loaded() {
        // A small settled column, cached and restored: before any step its contacts are
        // touching and their tangential springs hold the settle's load (a fresh start from
        // positions alone would have none), and the state is the one the settle left.
        let col = Column {
            particles: 150,
            width_d: 5.0,
            threads: 1,
            ..Column::default()
        };
        let dir = std::env::temp_dir().join(format!("unjam-packing-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.bin");
        let criterion = SettleCriterion {
            max_time: 0.5,
            ..Default::default()
        };
        let mut first = col.settled_cached(&path, &criterion).unwrap();
        let mut again = col.settled_cached(&path, &criterion).unwrap();
        assert_eq!(first.state_hash(), again.state_hash());
        let store = again.world().resource::<ContactStore>();
        assert!(store.touching_count() > 150, "{}", store.touching_count());
        let loaded = (0..store.len())
            .filter(|&k| store.is_touching(k) && store.state(k).tangential != glam::DVec3::ZERO)
            .count();
        assert!(
            loaded > store.touching_count() / 2,
            "{loaded} springs loaded"
        );
        // And it steps on.
        again.run(10).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
