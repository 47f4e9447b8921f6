//! Force chains by the paper's criterion (protocol §4, after Peters et al. 2005 as the paper
//! applies it): contacts carrying more than the mean normal force f̄_n are *strong*; a triad
//! (i, j, k) of two strong contacts i–j and j–k whose branch vectors i→j and j→k turn by at
//! most 30° links the two contacts; linked contacts form chains. Reads particle centres and
//! the touching particle pairs with their normal forces.
//!
//! Branches: at each end of a contact only the straightest continuation counts, and two
//! contacts are linked only if each is the other's straightest continuation at their shared
//! particle. Every contact then has at most one link per end, so chains are unbranched paths
//! (a side branch is not followed; the chain goes on straight). Ties go to the lower contact
//! index, so the result depends on the state only. For equal spheres the rule seldom has to
//! choose: two spheres touching a third sit at least 60° apart seen from its centre (less
//! only by their overlaps), so at most one of them lies within 30° of the incoming branch
//! vector unless both lie at 30° to within the overlaps (the paper's "excludes branches").
//!
//! Peters et al. (2005) define chains from particle stress tensors instead (the most
//! compressive principal stress above the mean, its direction within an angle of the branch
//! vector, ≥ 3 particles): [`crate::observe::force_chains_peters`], selected with
//! `sample(#{ chains: "peters" })`.

use glam::DVec3;

use crate::observe::gini::gini;
use crate::world::PeriodicBox;

/// One chain: its particles in order along it and its intensity.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Particle indices (as given to [`find_chains`]) from one end to the other (≥ 3).
    pub particles: Vec<u32>,
    /// F: the mean normal force over the chain's contacts, N.
    pub intensity: f64,
}

/// Chains among `contacts` = (particle a, particle b, f_n) over particle centres `x`, with
/// branch vectors turning by at most `max_angle` (radians; the paper: 30°). The threshold is
/// the mean f_n over the contacts with f_n > 0.
pub fn find_chains(x: &[DVec3], contacts: &[(u32, u32, f64)], max_angle: f64) -> Vec<Chain> {
    find_chains_in(x, contacts, max_angle, None)
}

/// [`find_chains`] in a periodic box: branch vectors to the nearest image.
pub fn find_chains_in(
    x: &[DVec3],
    contacts: &[(u32, u32, f64)],
    max_angle: f64,
    periodic: Option<&PeriodicBox>,
) -> Vec<Chain> {
    let mean = contact_mean_normal_force(contacts);
    find_chains_above(x, contacts, max_angle, mean, periodic)
}

/// The paper's threshold f̄ as [`find_chains`] takes it: the mean f_n over the contacts with
/// f_n > 0, N; NaN without loaded contacts (then no contact is strong).
pub fn contact_mean_normal_force(contacts: &[(u32, u32, f64)]) -> f64 {
    let (sum, n) = contacts
        .iter()
        .filter(|c| c.2 > 0.0)
        .fold((0.0, 0usize), |(s, n), c| (s + c.2, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// The mean normal force "for all the particles" read per particle: each particle with a
/// loaded contact (f_n > 0) takes the mean f_n of its contacts, and f̄ is the mean of those over
/// the particles, N. It weights a contact by 1/Z of each of its two particles, where the
/// contact mean of [`find_chains`] weights every contact alike; NaN without loaded contacts.
pub fn particle_mean_normal_force(particles: usize, contacts: &[(u32, u32, f64)]) -> f64 {
    let mut sum = vec![0.0; particles];
    let mut count = vec![0u32; particles];
    for &(a, b, f) in contacts.iter().filter(|c| c.2 > 0.0) {
        for p in [a as usize, b as usize] {
            sum[p] += f;
            count[p] += 1;
        }
    }
    let (total, loaded) = sum
        .iter()
        .zip(&count)
        .filter(|(_, z)| **z > 0)
        .fold((0.0, 0usize), |(t, n), (s, &z)| {
            (t + s / f64::from(z), n + 1)
        });
    if loaded == 0 {
        f64::NAN
    } else {
        total / loaded as f64
    }
}

/// The paper's chains with the strong contacts taken as those with f_n > `threshold` (N)
/// instead of the contact mean: [`find_chains_in`] passes the mean, and other readings of
/// the paper's f̄ (such as [`particle_mean_normal_force`]) pass theirs.
pub fn find_chains_above(
    x: &[DVec3],
    contacts: &[(u32, u32, f64)],
    max_angle: f64,
    threshold: f64,
    periodic: Option<&PeriodicBox>,
) -> Vec<Chain> {
    let branch = |from: u32, to: u32| {
        let d = x[to as usize] - x[from as usize];
        periodic.map_or(d, |p| p.minimum_image(d))
    };
    let strong: Vec<(u32, u32, f64)> = contacts
        .iter()
        .copied()
        .filter(|c| c.2 > 0.0 && c.2 > threshold)
        .collect();
    let n = x.len();
    // CSR: strong contacts per particle.
    let mut start = vec![0usize; n + 1];
    for c in &strong {
        start[c.0 as usize + 1] += 1;
        start[c.1 as usize + 1] += 1;
    }
    for p in 0..n {
        start[p + 1] += start[p];
    }
    let mut fill = start.clone();
    let mut at = vec![0u32; 2 * strong.len()];
    for (k, c) in strong.iter().enumerate() {
        for p in [c.0, c.1] {
            at[fill[p as usize]] = k as u32;
            fill[p as usize] += 1;
        }
    }
    let other = |k: usize, p: u32| {
        if strong[k].0 == p {
            strong[k].1
        } else {
            strong[k].0
        }
    };
    let cos_max = max_angle.cos();
    // best[k][e]: the straightest continuation of contact k at its end e (0: .0, 1: .1).
    let best: Vec<[Option<u32>; 2]> = (0..strong.len())
        .map(|k| {
            let mut out = [None, None];
            for (e, &p) in [strong[k].0, strong[k].1].iter().enumerate() {
                let from = other(k, p);
                let dir = branch(from, p).normalize_or_zero();
                let mut top: Option<(f64, u32)> = None;
                for &c in &at[start[p as usize]..start[p as usize + 1]] {
                    if c as usize == k {
                        continue;
                    }
                    let to = other(c as usize, p);
                    let next = branch(p, to).normalize_or_zero();
                    let cos = dir.dot(next);
                    if cos >= cos_max && top.is_none_or(|(b, _)| cos > b) {
                        top = Some((cos, c));
                    }
                }
                out[e] = top.map(|t| t.1);
            }
            out
        })
        .collect();
    let end_of = |k: usize, p: u32| usize::from(strong[k].0 != p);
    // Mutual best continuations are links.
    let link = |k: usize, e: usize| -> Option<usize> {
        let c = best[k][e]? as usize;
        let p = if e == 0 { strong[k].0 } else { strong[k].1 };
        (best[c][end_of(c, p)] == Some(k as u32)).then_some(c)
    };
    let links: Vec<[Option<usize>; 2]> = (0..strong.len())
        .map(|k| [link(k, 0), link(k, 1)])
        .collect();
    let mut seen = vec![false; strong.len()];
    let mut chains = Vec::new();
    let mut walk = |k0: usize, seen: &mut Vec<bool>| {
        // From contact k0, leaving through its end whose link is free or missing.
        let e0 = if links[k0][0].is_none() { 0 } else { 1 };
        let mut p = if e0 == 0 { strong[k0].0 } else { strong[k0].1 };
        let mut particles = vec![p];
        let mut forces = Vec::new();
        let mut k = k0;
        loop {
            seen[k] = true;
            forces.push(strong[k].2);
            let q = other(k, p);
            particles.push(q);
            match links[k][end_of(k, q)] {
                Some(c) if !seen[c] => {
                    k = c;
                    p = q;
                }
                _ => break,
            }
        }
        if particles.len() >= 3 {
            chains.push(Chain {
                intensity: forces.iter().sum::<f64>() / forces.len() as f64,
                particles,
            });
        }
    };
    // Open chains from their ends, then closed loops (if any).
    for k in 0..strong.len() {
        if !seen[k] && (links[k][0].is_none() || links[k][1].is_none()) {
            walk(k, &mut seen);
        }
    }
    for k in 0..strong.len() {
        if !seen[k] {
            walk(k, &mut seen);
        }
    }
    chains
}

/// Summary of the chains at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChainStats {
    /// Number of chains.
    pub count: usize,
    /// Mean length, particles.
    pub mean_length: f64,
    /// ⟨F⟩ over chains, N.
    pub mean_intensity: f64,
    /// G^F over chains.
    pub intensity_gini: f64,
}

/// Count, mean length, ⟨F⟩ and G^F of `chains` (NaN means for none).
pub fn chain_stats(chains: &[Chain]) -> ChainStats {
    let f: Vec<f64> = chains.iter().map(|c| c.intensity).collect();
    let n = chains.len().max(1) as f64;
    ChainStats {
        count: chains.len(),
        mean_length: if chains.is_empty() {
            f64::NAN
        } else {
            chains.iter().map(|c| c.particles.len() as f64).sum::<f64>() / n
        },
        mean_intensity: if chains.is_empty() {
            f64::NAN
        } else {
            f.iter().sum::<f64>() / n
        },
        intensity_gini: gini(&f),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG30: f64 = std::f64::consts::PI / 6.0;

    /// A vertical column of unit spheres 0..n at z = k, plus two far, weakly loaded spheres
    /// (so that the mean force lies below the column's).
    fn column(n: usize) -> (Vec<DVec3>, Vec<(u32, u32, f64)>) {
        let mut x: Vec<DVec3> = (0..n).map(|k| DVec3::new(0.0, 0.0, k as f64)).collect();
        let mut c: Vec<(u32, u32, f64)> = (0..n as u32 - 1).map(|k| (k, k + 1, 2.0)).collect();
        x.push(DVec3::new(50.0, 0.0, 0.0));
        x.push(DVec3::new(51.0, 0.0, 0.0));
        c.push((n as u32, n as u32 + 1, 0.1));
        (x, c)
    }

    #[test]
    fn the_per_particle_mean_weights_each_contact_by_its_particles_coordination() {
        // 0–1 (1 N), 1–2 (3 N), 2–3 (3 N): the particles' means are 1, 2, 3 and 3 N, whose
        // mean is 2.25 N; the contact mean is 7/3 N.
        let c = [(0, 1, 1.0), (1, 2, 3.0), (2, 3, 3.0)];
        assert_eq!(particle_mean_normal_force(5, &c), 2.25);
        assert!(particle_mean_normal_force(2, &[(0, 1, 0.0)]).is_nan());
    }

    #[test]
    fn a_lower_threshold_admits_a_contact_the_mean_excludes() {
        // The column carries 2 N; one more contact 3–4 at 1.5 N lies below the mean (with the
        // far weak pair) and ends the chain at 3 unless the threshold is below 1.5 N.
        let (x, mut c) = column(5);
        c[3].2 = 1.5;
        let len = |chains: Vec<Chain>| chains.iter().map(|c| c.particles.len()).max();
        assert_eq!(len(find_chains(&x, &c, DEG30)), Some(4));
        assert_eq!(len(find_chains_above(&x, &c, DEG30, 1.0, None)), Some(5));
        assert_eq!(
            find_chains(&x, &c, DEG30),
            find_chains_above(&x, &c, DEG30, (3.0 * 2.0 + 1.5 + 0.1) / 5.0, None)
        );
    }

    #[test]
    fn a_straight_loaded_column_is_one_chain() {
        let (x, c) = column(5);
        let chains = find_chains(&x, &c, DEG30);
        assert_eq!(chains.len(), 1);
        let mut p = chains[0].particles.clone();
        if p[0] != 0 {
            p.reverse();
        }
        assert_eq!(p, [0, 1, 2, 3, 4]);
        assert_eq!(chains[0].intensity, 2.0);
    }

    #[test]
    fn a_45_degree_kink_splits_the_chain() {
        // 0–1–2 straight up, then 2–3–4 straight along 45°.
        let (mut x, c) = column(5);
        let d = DVec3::new(1.0, 0.0, 1.0).normalize();
        x[3] = x[2] + d;
        x[4] = x[3] + d;
        let mut lengths: Vec<usize> = find_chains(&x, &c, DEG30)
            .iter()
            .map(|c| c.particles.len())
            .collect();
        lengths.sort();
        assert_eq!(lengths, [3, 3]);
    }

    #[test]
    fn a_branch_is_not_followed() {
        // A side contact 2–5 turning 20° from the column is aligned too, but 2–3 is straighter:
        // the chain goes on straight and the branch stays out.
        let (mut x, mut c) = column(5);
        let side = x[2] + DVec3::new(20f64.to_radians().sin(), 0.0, 20f64.to_radians().cos());
        x.push(side);
        c.push((2, x.len() as u32 - 1, 2.0));
        let chains = find_chains(&x, &c, DEG30);
        assert_eq!(chains.len(), 1, "{chains:?}");
        assert_eq!(chains[0].particles.len(), 5);
        assert!(!chains[0].particles.contains(&(x.len() as u32 - 1)));
    }

    #[test]
    fn a_contact_below_the_mean_breaks_the_chain() {
        // 2–3 carries 0.5 < f̄ = (2 + 2 + 0.5 + 2 + 0.1)/5 = 1.32: left 0–1–2 (a chain of 3)
        // and 3–4 (one contact, no triad, no chain).
        let (x, mut c) = column(5);
        c[2].2 = 0.5;
        let chains = find_chains(&x, &c, DEG30);
        assert_eq!(chains.len(), 1);
        assert_eq!(chains[0].particles.len(), 3);
        let s = chain_stats(&chains);
        assert_eq!((s.count, s.mean_length, s.mean_intensity), (1, 3.0, 2.0));
    }
}
