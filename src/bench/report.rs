//! The report of `unjam bench`: the timing lines, the per-stage table and where the memory
//! is ([`MemoryBudget`]: each component's heap bytes against the process's resident set).
//! Reads the simulation's stores and `/proc/self/status`; writes text.

use super::{BenchOptions, BenchResult};
use crate::simulation::Simulation;
use crate::simulation::column::Column;

/// Heap bytes held per component of a simulation (capacities, not lengths), and the
/// process's resident set at the same moment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MemoryBudget {
    /// The particle columns: position, velocity, angular velocity, force, torque (24 B each),
    /// radius, mass, inertia (8 B), id (4 B), material (2 B), and the entity (8 B).
    pub particles: usize,
    /// The particle pairs' history and forces (the 64-byte state, the twist springs).
    pub history: usize,
    /// The particle pairs' lists: rows i and j, touching flags, R_eff, row ids, blocks and
    /// the owner index of the history carry-over.
    pub pair_lists: usize,
    /// Particle–wall pairs, history and loads included.
    pub wall_pairs: usize,
    /// The Verlet reference positions and the cell grid.
    pub neighbour_grid: usize,
    /// Resident set (Linux `VmRSS`), bytes.
    pub resident: Option<u64>,
    /// Peak resident set since [`reset_peak`] was last called (Linux `VmHWM`), bytes: the
    /// bench resets it once the packing is loaded, so this is the peak while stepping, the
    /// neighbour-list rebuilds included.
    pub peak: Option<u64>,
}

impl MemoryBudget {
    /// The budget of `sim` now.
    pub fn of(sim: &mut Simulation) -> Self {
        use crate::physics::broadphase::NeighborList;
        use crate::physics::contact::{ContactStore, WallContactStore};
        let per_particle = 5 * 24 + 3 * 8 + 4 + 2 + std::mem::size_of::<bevy_ecs::entity::Entity>();
        let n = sim.particle_count();
        let world = sim.world();
        let (history, pair_lists) = world.resource::<ContactStore>().heap_bytes();
        Self {
            particles: n * per_particle,
            history,
            pair_lists,
            wall_pairs: world.resource::<WallContactStore>().heap_bytes(),
            neighbour_grid: world.resource::<NeighborList>().heap_bytes(),
            resident: resident(),
            peak: peak_rss(),
        }
    }

    /// (component, bytes), in the order of the fields.
    pub fn parts(&self) -> [(&'static str, usize); 5] {
        [
            ("particles (10 columns and the entity)", self.particles),
            ("pair history and forces", self.history),
            ("pair lists", self.pair_lists),
            ("particle–wall pairs", self.wall_pairs),
            ("neighbour grid and Verlet reference", self.neighbour_grid),
        ]
    }

    /// Bytes the components hold together.
    pub fn accounted(&self) -> usize {
        self.parts().iter().map(|p| p.1).sum()
    }
}

/// A line of `/proc/self/status`, in bytes.
fn status_kb(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak resident set size ([`peak_rss`]) to the resident set now (Linux ≥ 4.0:
/// `5` written to `/proc/self/clear_refs`); false where that is not possible.
pub fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Resident set size of this process now, bytes (Linux `VmRSS`; None elsewhere).
pub fn resident() -> Option<u64> {
    status_kb("VmRSS:")
}

/// Peak resident set size of this process, bytes (Linux `VmHWM`; None elsewhere).
pub fn peak_rss() -> Option<u64> {
    status_kb("VmHWM:")
}

/// The report of [`bench()`](super::bench()) as text: one summary line per variant, then the per-stage table
/// with one column per variant.
pub fn format_results(opts: &BenchOptions, results: &[BenchResult]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "unjam bench: {} spheres{}{}, μ_p = {}, {} steps × {} repetition(s), {}{} thread(s)",
        opts.particles,
        if opts.width_d != Column::default().width_d {
            format!(" in a {0} d × {0} d box", opts.width_d)
        } else {
            String::new()
        },
        if opts.size_spread > 0.0 {
            format!(
                " (diameters uniform in [{}, {}] d)",
                1.0 - opts.size_spread,
                1.0 + opts.size_spread
            )
        } else {
            String::new()
        },
        opts.mu,
        opts.steps,
        opts.repeat,
        opts.ranks
            .as_ref()
            .map_or_else(String::new, |r| format!("{} ranks × ", r.size())),
        opts.threads
    );
    for r in results {
        let _ = writeln!(
            s,
            "  {:<22} {:>8.3} ms/step (median {:.3}), {:>6.2} M particle-steps/s, {:>6.1} ns/particle-step, {} rebuilds, {} pairs ({} touching)",
            r.variant.label(),
            r.best() * 1e3,
            r.median() * 1e3,
            r.particle_steps_per_s() / 1e6,
            1e9 / r.particle_steps_per_s(),
            r.rebuilds,
            r.pairs.0,
            r.pairs.1
        );
        if let Some((b, bytes)) = r.ranks {
            let _ = writeln!(
                s,
                "  {:<22} the busiest rank has {b:.3} × the mean contact-stage work; rank 0 \
                 receives {:.2} MB a step ({:.1} B a sphere)",
                "",
                bytes / 1e6,
                bytes / r.particles.max(1) as f64
            );
        }
    }
    let _ = write!(s, "\n  {:<20}", "stage (ms/step)");
    for r in results {
        let _ = write!(s, " {:>22}", r.variant.label());
    }
    let _ = writeln!(s);
    for (k, (name, _)) in results[0].stages.iter().enumerate() {
        let _ = write!(s, "  {name:<20}");
        for r in results {
            let total: f64 = r.stages.iter().map(|x| x.1).sum();
            let v = r.stages[k].1;
            let _ = write!(s, " {:>13.3} ({:>5.1} %)", v, 100.0 * v / total.max(1e-300));
        }
        let _ = writeln!(s);
    }
    let m = &results[results.len() - 1].memory;
    let n = results[results.len() - 1].particles.max(1) as f64;
    let _ = writeln!(
        s,
        "\n  memory at the end of the last variant, bytes per sphere (heap held, capacity):"
    );
    for (name, bytes) in m.parts() {
        let _ = writeln!(s, "    {name:<44} {:>8.1}", bytes as f64 / n);
    }
    if let Some(rss) = m.resident {
        let _ = writeln!(
            s,
            "    {:<44} {:>8.1}\n    {:<44} {:>8.1}  ({:.1} MB)",
            "the rest (allocator, ECS, code, I/O buffers)",
            rss.saturating_sub(m.accounted() as u64) as f64 / n,
            "resident now (VmRSS)",
            rss as f64 / n,
            rss as f64 / 1e6
        );
    }
    if let Some(rss) = m.peak {
        let _ = writeln!(
            s,
            "    {:<44} {:>8.1}  ({:.1} MB)",
            "peak resident while stepping (VmHWM)",
            rss as f64 / n,
            rss as f64 / 1e6
        );
    }

    s
}
