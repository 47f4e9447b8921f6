//! Big packings by tiling: a column block, periodic along x and y and settled, is laid
//! k × k times side by side over a floor k times as wide, closed by the box's four walls, and
//! settled again. Building a 10⁶-sphere column this way costs one settle of a block of
//! about 40 000 spheres and a short settle of the whole, minutes instead of the hours a fill
//! of the whole box takes to fall and come to rest. Reads a settled block's
//! [`SimulationState`]; writes the cached packing of the wide column.
//!
//! What the tiling changes, and why it is still the column: the block is periodic, so its
//! copies meet without a seam (every contact across a seam is a contact of the block,
//! springs included). Where the box's side walls cut the tiled bed, the spheres whose centres
//! lie less than a radius from a wall are taken out, and so are the highest spheres beyond N
//! (the block holds a few per cent more for that); the second settle lets the spheres by the
//! walls meet them. Its structure repeats with the block's period, k l ≥ 24 d wide blocks, a
//! correlation length far above a dense packing's few diameters. [`summary`] gives the
//! packing fraction of the interior and the coordination number, to compare with a column
//! settled whole.

use glam::DVec3;

use crate::error::{Result, UnjamError};
use crate::observe::packing_fraction::phi_volume;
use crate::observe::region::Cuboid;
use crate::physics::contact::{ContactRecord, ContactStore, WallContactStore};
use crate::simulation::Simulation;
use crate::simulation::column::Column;
use crate::simulation::packing::{PACKING_VERSION, Packing};
use crate::simulation::settle::{SettleCriterion, settle_reporting};
use crate::simulation::state::{SimulationState, StoredParticle};
use crate::world::{PeriodicBox, Wall};

/// Narrowest block, in diameters: the paper's box. A column is tiled by `⌊W / 24 d⌋` blocks
/// along each side, so each block is between 24 d and 48 d wide.
pub const MIN_BLOCK_WIDTH_D: f64 = 24.0;

/// Blocks along each side for a column `width_d` diameters wide: ⌊W / 24⌋, at least 1
/// (1: the column is settled whole).
pub fn tiles_for(width_d: f64) -> usize {
    ((width_d / MIN_BLOCK_WIDTH_D).floor() as usize).max(1)
}

/// The interior packing fraction and the coordination number of a column `width_d`
/// diameters wide: φ by volume in x, y ∈ [2 d, W − 2 d], z ∈ [2 d, 25 d] (the paper's
/// control cuboid, widened with the box), and Z = 2 × touching pairs / N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackingSummary {
    /// φ in the interior cuboid.
    pub phi: f64,
    /// Z, particle pairs only.
    pub z: f64,
    /// Spheres.
    pub particles: usize,
}

/// [`PackingSummary`] of `sim`, a column of spheres of diameter `d` (m) `width_d` diameters
/// wide.
pub fn summary(sim: &mut Simulation, d: f64, width_d: f64) -> PackingSummary {
    let w = width_d * d;
    let cuboid = Cuboid {
        lo: DVec3::new(2.0 * d, 2.0 * d, 2.0 * d),
        hi: DVec3::new(w - 2.0 * d, w - 2.0 * d, 25.0 * d),
    };
    let particles = sim.particles();
    let phi = phi_volume(particles.iter().map(|p| (p.position, p.radius)), &cuboid);
    let world = sim.world();
    let z = crate::observe::coordination::coordination(
        world.resource::<ContactStore>(),
        world.resource::<WallContactStore>(),
        particles.len(),
    )
    .particles;
    PackingSummary {
        phi,
        z,
        particles: particles.len(),
    }
}

impl Column {
    /// The block a column of `tiles` × `tiles` blocks is made of: `1/tiles` as wide, with
    /// enough spheres that N remain once the walls' strips and the excess at the top are
    /// taken out (the strips hold about 4 R / W of the bed; twice that is drawn).
    fn block(&self, tiles: usize) -> Column {
        let k2 = (tiles * tiles) as f64;
        let strip = 4.0 * 0.5 / self.width_d;
        let particles = (self.particles as f64 / (k2 * (1.0 - 2.0 * strip))).ceil() as usize;
        Column {
            particles,
            width_d: self.width_d / tiles as f64,
            ..self.clone()
        }
    }

    /// This column filled over a floor, periodic along x and y over [0, l)² instead of
    /// walled: a block to tile.
    fn filled_periodic(&self) -> Result<Simulation> {
        let l = self.width_d * self.diameter;
        let mut config = self.config()?;
        config.periodic =
            PeriodicBox::new(DVec3::ZERO, DVec3::new(l, l, 0.0), [true, true, false])?;
        let mut sim = Simulation::new(config)?;
        sim.add_wall(Wall::plane(DVec3::ZERO, DVec3::Z, 0))?;
        self.fill(sim)
    }

    /// What a tiled packing of this column is made by (the cache's key).
    fn tiled_description(&self, tiles: usize) -> String {
        format!(
            "{} tiled {tiles} × {tiles} from periodic blocks of {}",
            self.description(),
            self.block(tiles).particles
        )
    }

    /// Loads the tiled packing cached at `path` if it was made from this column and `tiles`;
    /// otherwise settles a periodic block with `criterion`, tiles it `tiles` × `tiles` (see
    /// the module docs), settles the whole with `criterion`, and caches it. `progress` gets
    /// a line per phase.
    pub fn tiled_cached(
        &self,
        path: &std::path::Path,
        criterion: &SettleCriterion,
        tiles: usize,
        progress: &mut dyn FnMut(&str),
    ) -> Result<Simulation> {
        if tiles < 2 {
            return Err(UnjamError::invalid(format!(
                "tiling: {tiles} block(s) per side; a tiled column needs at least 2 (a \
                 {} d wide column has room for {})",
                self.width_d,
                tiles_for(self.width_d)
            )));
        }
        let made_by = self.tiled_description(tiles);
        if let Ok(p) = Packing::load(path)
            && p.made_by == made_by
        {
            return self.restore_dropping(p);
        }
        let block = self.block(tiles);
        let l = block.width_d * block.diameter;
        let weight = self.density * std::f64::consts::PI * self.diameter.powi(3) / 6.0
            * crate::units::G
            * self.diameter;
        progress(&format!(
            "settling a periodic block of {} spheres, {:.2} d × {:.2} d",
            block.particles, block.width_d, block.width_d
        ));
        let mut sim = block.filled_periodic()?;
        let report = settle_reporting(&mut sim, criterion, weight, &mut |_, _| {})?;
        progress(&format!(
            "  block settled in {:.3} s simulated ({})",
            report.time,
            outcome(&report)
        ));
        let state = SimulationState::capture(&mut sim)?;
        drop(sim);
        let tiled = tile(&state, l, tiles, self.particles, true)?;
        progress(&format!(
            "tiled {tiles} × {tiles}: {} spheres, {} pairs carried over; settling the whole",
            tiled.particles.len(),
            tiled.pairs.len()
        ));
        let mut sim = tiled.restore(self.threads)?;
        let clock = std::time::Instant::now();
        let report = settle_reporting(&mut sim, criterion, weight, &mut |t, r| {
            progress(&format!(
                "  t = {t:.3} s: kinetic energy {r:.3e} × the threshold ({:.0} s so far)",
                clock.elapsed().as_secs_f64()
            ))
        })?;
        progress(&format!(
            "  settled in {:.3} s simulated ({})",
            report.time,
            outcome(&report)
        ));
        Packing {
            version: PACKING_VERSION,
            made_by,
            state: SimulationState::capture(&mut sim)?,
        }
        .save(path)?;
        drop(sim);
        self.restore_dropping(Packing::load(path)?)
    }
}

/// How a settle ended, in words for the progress lines.
fn outcome(report: &crate::simulation::settle::SettleReport) -> &'static str {
    if report.converged {
        "converged"
    } else {
        "stopped at the time limit"
    }
}

/// Lays the settled `block` (periodic along x and y over [0, l)², a floor at z = 0 as its
/// only wall) `k` × `k` times over [0, k l)², keeps the `n` lowest spheres whose centres lie
/// at least a radius inside the box's side walls, and closes the box with the paper's five
/// walls (its floor keeps index 0). Ids are renumbered block copy by block copy. Every pair
/// of the block is carried to each copy, its partner taken in the copy that holds its nearest
/// image; pairs whose partner falls outside the box or was taken out are dropped, and the
/// first rebuild lists the rest.
pub(crate) fn tile(
    block: &SimulationState,
    l: f64,
    k: usize,
    n: usize,
    closed: bool,
) -> Result<SimulationState> {
    let nb = block.particles.len();
    let w = k as f64 * l;
    if block.walls.len() != 1 || block.walls[0].0 != 0 {
        return Err(UnjamError::invalid(
            "tiling: the block must have its floor as its only wall",
        ));
    }
    let max_id = block.particles.iter().map(|p| p.id).max().unwrap_or(0) as usize;
    let mut index_of = vec![u32::MAX; max_id + 1];
    for (i, p) in block.particles.iter().enumerate() {
        index_of[p.id as usize] = i as u32;
    }
    // Positions wrapped into the block, along x and y.
    let wrapped: Vec<DVec3> = block
        .particles
        .iter()
        .map(|p| {
            let x = p.position;
            DVec3::new(x.x.rem_euclid(l), x.y.rem_euclid(l), x.z)
        })
        .collect();
    // Every copy's spheres, and which of them stay: those inside the walls by a radius.
    let copy_id = |t: usize, i: usize| (t * nb + i) as u32;
    // Where copy t lies: column t % k, row t / k of blocks.
    let shift = |t: usize| DVec3::new((t % k) as f64 * l, (t / k) as f64 * l, 0.0);
    let mut candidates: Vec<(usize, usize)> = Vec::with_capacity(k * k * nb);
    for t in 0..k * k {
        for (i, p) in block.particles.iter().enumerate() {
            let x = wrapped[i] + shift(t);
            let r = p.radius;
            if !closed || (x.x >= r && x.x <= w - r && x.y >= r && x.y <= w - r) {
                candidates.push((t, i));
            }
        }
    }
    if candidates.len() < n {
        return Err(UnjamError::invalid(format!(
            "tiling: {k} × {k} blocks of {nb} spheres hold {} inside the walls, fewer than \
             the {n} asked for",
            candidates.len()
        )));
    }
    // The n lowest stay (ties by copy and row: the same choice on every machine).
    candidates.sort_by(|a, b| {
        let (za, zb) = (wrapped[a.1].z, wrapped[b.1].z);
        za.total_cmp(&zb).then(a.cmp(b))
    });
    candidates.truncate(n);
    candidates.sort_unstable();
    let mut kept = vec![false; k * k * nb];
    for &(t, i) in &candidates {
        kept[t * nb + i] = true;
    }
    let particles: Vec<StoredParticle> = candidates
        .iter()
        .map(|&(t, i)| {
            let p = block.particles[i];
            StoredParticle {
                id: copy_id(t, i),
                position: wrapped[i] + shift(t),
                ..p
            }
        })
        .collect();
    let index = |id: u32| {
        index_of
            .get(id as usize)
            .copied()
            .filter(|&i| i != u32::MAX)
            .map(|i| i as usize)
    };
    let mut pairs = Vec::with_capacity(k * k * block.pairs.len());
    for &(a, b, rec) in &block.pairs {
        let (Some(ia), Some(ib)) = (index(a), index(b)) else {
            continue;
        };
        // b's image nearest a lies n_x, n_y blocks back from b's copy in a's copy.
        let d = wrapped[ib] - wrapped[ia];
        let (sx, sy) = ((d.x / l).round() as i64, (d.y / l).round() as i64);
        for t in 0..k * k {
            let (tx, ty) = ((t % k) as i64, (t / k) as i64);
            let (ux, uy) = (tx - sx, ty - sy);
            let inside = |u: i64| (0..k as i64).contains(&u);
            if closed && !(inside(ux) && inside(uy)) {
                continue;
            }
            let u = (ux.rem_euclid(k as i64) + uy.rem_euclid(k as i64) * k as i64) as usize;
            if kept[t * nb + ia] && kept[u * nb + ib] {
                let (a, b) = (copy_id(t, ia), copy_id(u, ib));
                // A pair is keyed with the smaller id first, and its tangential spring is
                // that of j relative to i: it flips with the order (the rolling and the
                // twist springs do not, see `contact::tests`).
                pairs.push(if a < b {
                    (a, b, rec)
                } else {
                    let flipped = ContactRecord {
                        tangential: -rec.tangential,
                        ..rec
                    };
                    (b, a, flipped)
                });
            }
        }
    }
    let mut wall_pairs = Vec::with_capacity(k * k * block.wall_pairs.len());
    for t in 0..k * k {
        for &(a, wall, facet, rec) in &block.wall_pairs {
            if let Some(ia) = index(a)
                && kept[t * nb + ia]
            {
                wall_pairs.push((copy_id(t, ia), wall, facet, rec));
            }
        }
    }
    let material = block.walls[0].1.material;
    let (walls, periodic) = if closed {
        let walls = Wall::open_box(w, w, material)
            .into_iter()
            .enumerate()
            .map(|(i, wall)| (i as u16, wall))
            .collect();
        (walls, PeriodicBox::default())
    } else {
        let lo = block.periodic.lo;
        let hi = DVec3::new(lo.x + w, lo.y + w, block.periodic.hi.z);
        (
            block.walls.clone(),
            PeriodicBox::new(lo, hi, [true, true, false])?,
        )
    };
    Ok(SimulationState {
        periodic,
        walls,
        particles,
        pairs,
        wall_pairs,
        next_id: (k * k * nb) as u32,
        ..block.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_at_least_the_papers_box() {
        assert_eq!(tiles_for(24.0), 1);
        assert_eq!(tiles_for(43.82), 1);
        assert_eq!(tiles_for(48.0), 2);
        assert_eq!(tiles_for(75.89), 3);
        assert_eq!(tiles_for(138.56), 5);
        for w in [48.0, 75.89, 138.56, 500.0] {
            let b = w / tiles_for(w) as f64;
            assert!((24.0..48.0).contains(&b), "{w}: block {b}");
        }
    }

    /// Tiling a small settled periodic block: the copies carry every spring across their
    /// seams (left periodic, they step as the block does), nothing is left within a radius of
    /// a side wall, N is met exactly, and the box closed by walls settles again.
    #[test]
    fn a_tiled_block_keeps_its_springs_across_the_seams_and_settles() {
        let col = Column {
            particles: 2400,
            width_d: 16.0,
            threads: 1,
            ..Default::default()
        };
        let block = col.block(2);
        let l = block.width_d * block.diameter;
        let mut sim = block.filled_periodic().unwrap();
        let weight = 2500.0 * std::f64::consts::PI * 1e-9 / 6.0 * crate::units::G * 1e-3;
        let criterion = SettleCriterion {
            max_time: 1.0,
            ..Default::default()
        };
        let first = settle_reporting(&mut sim, &criterion, weight, &mut |_, _| {}).unwrap();
        assert!(first.converged, "{first:?}");
        let state = SimulationState::capture(&mut sim).unwrap();
        let seam_pairs = state
            .pairs
            .iter()
            .filter(|(a, b, r)| {
                let pos = |id: u32| {
                    state
                        .particles
                        .iter()
                        .find(|p| p.id == id)
                        .unwrap()
                        .position
                };
                r.touching && ((pos(*a) - pos(*b)).truncate().abs().max_element() > 0.5 * l)
            })
            .count();
        assert!(seam_pairs > 0, "the block has contacts through its seam");
        let tiled = tile(&state, l, 2, col.particles, true).unwrap();
        assert_eq!(tiled.particles.len(), col.particles);
        let w = 2.0 * l;
        for p in &tiled.particles {
            let x = p.position;
            assert!(x.x >= p.radius && x.x <= w - p.radius, "{x}");
            assert!(x.y >= p.radius && x.y <= w - p.radius, "{x}");
        }
        // Touching pairs carried over: four copies of the block's, less those that lost a
        // sphere to the walls' strips or the top. A fraction f = N / (4 N_b) of the spheres
        // stays (0.75 here: this block is narrow, so its strips are wide); a pair stays when
        // both its spheres do, and the two losses are correlated (both cuts are by place), so
        // between f² and f of the pairs stay: f − 0.15 is a bound with room for the scatter.
        let touching = |s: &SimulationState| s.pairs.iter().filter(|p| p.2.touching).count();
        let (t0, t1) = (touching(&state), touching(&tiled));
        let f = col.particles as f64 / (4 * state.particles.len()) as f64;
        assert!(
            t1 as f64 > (f - 0.15) * 4.0 * t0 as f64 && t1 < 4 * t0,
            "{t1} of 4 × {t0} (f = {f})"
        );
        let at = |id: u32| tiled.particles.iter().find(|p| p.id == id).unwrap();
        for (a, b, _) in tiled.pairs.iter().filter(|p| p.2.touching) {
            let (pa, pb) = (at(*a), at(*b));
            let gap = (pa.position - pb.position).length() - pa.radius - pb.radius;
            assert!(gap < 1e-6, "pair {a}–{b} carried to spheres {gap} m apart");
        }
        // Left periodic over the whole, the copies step as the block does: the same kinetic
        // energy per sphere after 1000 steps, to the round-off of another summation order
        // (1e-6 relative: the packing is at rest, so differences grow slowly; a spring lost
        // or flipped at a seam sets a sphere moving, which is many orders more).
        let per_sphere = |s: &mut Simulation| {
            crate::simulation::settle::total_kinetic_energy(s) / s.particle_count() as f64
        };
        let mut alone = state.restore(1).unwrap();
        alone.run(1000).unwrap();
        let periodic = tile(&state, l, 2, 4 * state.particles.len(), false).unwrap();
        assert_eq!(periodic.pairs.len(), 4 * state.pairs.len());
        let mut copies = periodic.restore(1).unwrap();
        copies.run(1000).unwrap();
        let (e0, e1) = (per_sphere(&mut alone), per_sphere(&mut copies));
        assert!((e1 - e0).abs() <= 1e-6 * e0, "{e1} against {e0}");
        // Closed by walls, the spheres by the walls lost their outer neighbours with the
        // strips and slump into them: the whole settles again, which the criterion sees.
        let mut sim = tiled.restore(1).unwrap();
        let report = settle_reporting(&mut sim, &criterion, weight, &mut |_, _| {}).unwrap();
        assert!(report.converged, "{report:?} (the block: {first:?})");
        let s = summary(&mut sim, 1e-3, col.width_d);
        assert!(s.z > 3.5 && s.particles == col.particles, "{s:?}");
    }
}
