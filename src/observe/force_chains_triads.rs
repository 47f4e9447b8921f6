//! Force chains as clusters of aligned triads: the paper's three conditions (protocol §4:
//! neighbours i, j, k; both contacts i–j and j–k above the mean normal force f̄_n; the branch
//! vectors i→j and j→k turning by at most 30°) with *every* qualifying triad linking its two
//! contacts, so that linked contacts form connected clusters that may branch. Reads particle
//! centres and the touching pairs with their normal forces; writes [`Chain`]s whose particle
//! list is the cluster's particles in ascending order, not a path.
//!
//! This is the other reading of "triads sharing contacts join into chains" beside
//! [`crate::observe::force_chains::find_chains`], which keeps only mutual straightest
//! continuations and so gives unbranched paths. The paper's remark that the 30° cut "excludes
//! branches" does not settle which it used; `examples/chain_criteria.rs` compares both.

use glam::DVec3;

use crate::observe::force_chains::Chain;

/// Clusters of strong contacts among `contacts` = (particle a, particle b, f_n) over centres
/// `x`, two contacts sharing a particle joined when their branch vectors turn by at most
/// `max_angle` (radians). The threshold is the mean f_n over the contacts with f_n > 0, as in
/// [`crate::observe::force_chains::find_chains`]. A cluster of two or more contacts is one
/// chain; its intensity is the mean f_n over its contacts (N).
pub fn find_triad_clusters(
    x: &[DVec3],
    contacts: &[(u32, u32, f64)],
    max_angle: f64,
) -> Vec<Chain> {
    let positive: Vec<f64> = contacts.iter().map(|c| c.2).filter(|&f| f > 0.0).collect();
    if positive.is_empty() {
        return Vec::new();
    }
    let mean = positive.iter().sum::<f64>() / positive.len() as f64;
    let strong: Vec<(u32, u32, f64)> = contacts.iter().copied().filter(|c| c.2 > mean).collect();
    // Strong contacts per particle.
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); x.len()];
    for (k, c) in strong.iter().enumerate() {
        at[c.0 as usize].push(k as u32);
        at[c.1 as usize].push(k as u32);
    }
    let other = |k: usize, p: u32| {
        if strong[k].0 == p {
            strong[k].1
        } else {
            strong[k].0
        }
    };
    let mut parent: Vec<usize> = (0..strong.len()).collect();
    fn root(parent: &mut [usize], mut k: usize) -> usize {
        while parent[k] != k {
            parent[k] = parent[parent[k]];
            k = parent[k];
        }
        k
    }
    let mut linked = vec![false; strong.len()];
    let cos_max = max_angle.cos();
    for (p, here) in at.iter().enumerate() {
        let p = p as u32;
        for (a, &ka) in here.iter().enumerate() {
            // The triad (i, p, k): i→p along contact ka, p→k along contact kb.
            let i = other(ka as usize, p);
            let into = (x[p as usize] - x[i as usize]).normalize_or_zero();
            for &kb in &here[a + 1..] {
                let k = other(kb as usize, p);
                let out = (x[k as usize] - x[p as usize]).normalize_or_zero();
                if into.dot(out) >= cos_max {
                    let (ra, rb) = (
                        root(&mut parent, ka as usize),
                        root(&mut parent, kb as usize),
                    );
                    parent[ra.max(rb)] = ra.min(rb);
                    linked[ka as usize] = true;
                    linked[kb as usize] = true;
                }
            }
        }
    }
    // Gather each cluster's contacts, in the order of its smallest contact index.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); strong.len()];
    for k in 0..strong.len() {
        if linked[k] {
            let r = root(&mut parent, k);
            members[r].push(k);
        }
    }
    members
        .into_iter()
        .filter(|m| m.len() >= 2)
        .map(|m| {
            let mut particles: Vec<u32> =
                m.iter().flat_map(|&k| [strong[k].0, strong[k].1]).collect();
            particles.sort_unstable();
            particles.dedup();
            Chain {
                intensity: m.iter().map(|&k| strong[k].2).sum::<f64>() / m.len() as f64,
                particles,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::force_chains::find_chains;

    const DEG30: f64 = std::f64::consts::PI / 6.0;

    /// A vertical column of unit spheres 0..n at z = k carrying 2 N, a side contact at sphere 2
    /// turning by `side_deg` from the column and carrying 3 N, and a far weak pair (0.1 N) that
    /// keeps the mean below the column's forces.
    fn column_with_side(n: usize, side_deg: f64) -> (Vec<DVec3>, Vec<(u32, u32, f64)>) {
        let mut x: Vec<DVec3> = (0..n).map(|k| DVec3::new(0.0, 0.0, k as f64)).collect();
        let mut c: Vec<(u32, u32, f64)> = (0..n as u32 - 1).map(|k| (k, k + 1, 2.0)).collect();
        let t = side_deg.to_radians();
        x.push(x[2] + DVec3::new(t.sin(), 0.0, t.cos()));
        c.push((2, n as u32, 3.0));
        x.push(DVec3::new(50.0, 0.0, 0.0));
        x.push(DVec3::new(51.0, 0.0, 0.0));
        c.push((n as u32 + 1, n as u32 + 2, 0.1));
        (x, c)
    }

    #[test]
    fn an_aligned_branch_joins_the_cluster() {
        // f̄ = (4 × 2 + 3 + 0.1)/6 = 1.85: the column and the side contact are strong. The side
        // contact turns 20° from 1→2, so it joins: one cluster of all six column spheres and
        // the side sphere, where the path reading leaves the side sphere out.
        let (x, c) = column_with_side(5, 20.0);
        let clusters = find_triad_clusters(&x, &c, DEG30);
        assert_eq!(clusters.len(), 1, "{clusters:?}");
        assert_eq!(clusters[0].particles, [0, 1, 2, 3, 4, 5]);
        assert!((clusters[0].intensity - (4.0 * 2.0 + 3.0) / 5.0).abs() < 1e-12);
        let paths = find_chains(&x, &c, DEG30);
        assert_eq!(paths.len(), 1);
        assert!(!paths[0].particles.contains(&5));
    }

    #[test]
    fn a_branch_beyond_30_degrees_stays_out() {
        let (x, c) = column_with_side(5, 40.0);
        let clusters = find_triad_clusters(&x, &c, DEG30);
        assert_eq!(clusters.len(), 1);
        assert_eq!(clusters[0].particles, [0, 1, 2, 3, 4]);
        assert_eq!(clusters[0].intensity, 2.0);
    }

    #[test]
    fn a_weak_contact_splits_the_cluster() {
        // 2–3 at 0.5 N falls below f̄ = (2 + 2 + 0.5 + 2 + 0.1)/5 = 1.32: 0–1–2 is a cluster,
        // 3–4 a lone contact.
        let (x, mut c) = column_with_side(5, 40.0);
        c.remove(4);
        c[2].2 = 0.5;
        let clusters = find_triad_clusters(&x, &c, DEG30);
        assert_eq!(clusters.len(), 1);
        assert_eq!(clusters[0].particles, [0, 1, 2]);
    }
}
