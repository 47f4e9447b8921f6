use super::*;

/// A small deterministic generator (the tests need no statistics, only scattered points).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vec(&mut self, lo: DVec3, hi: DVec3) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next()) * (hi - lo) + lo
    }
}

fn spec(kernel: Shape, width: f64, lo: DVec3, hi: DVec3, cells: [usize; 3]) -> FieldsSpec {
    FieldsSpec {
        name: "t".into(),
        kernel,
        width,
        lo,
        hi,
        cells,
        every_steps: 1,
        window_steps: 1,
        stages: Vec::new(),
    }
}

struct Cloud {
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    mass: Vec<f64>,
    volume: Vec<f64>,
    branches: Vec<Branch>,
}

impl Cloud {
    /// 200 particles and 300 branches of length up to 2 mm in [lo, hi].
    fn new(lo: DVec3, hi: DVec3, seed: u64) -> Self {
        let mut g = Lcg(seed);
        let n = 200;
        let pos: Vec<DVec3> = (0..n).map(|_| g.vec(lo, hi)).collect();
        let vel = (0..n)
            .map(|_| g.vec(DVec3::splat(-1.0), DVec3::splat(1.0)))
            .collect();
        let mass = (0..n).map(|_| 1e-6 * (1.0 + g.next())).collect();
        let volume = (0..n).map(|_| 4e-10 * (1.0 + g.next())).collect();
        let branches = (0..300)
            .map(|_| Branch {
                start: g.vec(lo, hi),
                vector: g.vec(DVec3::splat(-1e-3), DVec3::splat(1e-3)),
                force: g.vec(DVec3::splat(-1.0), DVec3::splat(1.0)),
            })
            .collect();
        Self {
            pos,
            vel,
            mass,
            volume,
            branches,
        }
    }

    fn sources(&self) -> Sources<'_> {
        Sources {
            pos: &self.pos,
            vel: &self.vel,
            mass: &self.mass,
            volume: &self.volume,
            branches: &self.branches,
        }
    }

    /// Σ m and −Σ f ⊗ b.
    fn totals(&self) -> (f64, [f64; 9]) {
        let mut t = [0.0; 9];
        for b in &self.branches {
            for a in 0..3 {
                for c in 0..3 {
                    t[3 * a + c] -= b.force[a] * b.vector[c];
                }
            }
        }
        (self.mass.iter().sum(), t)
    }
}

/// The grid integral of component `m` (Σ over points × cell volume).
fn integral(s: &FieldsSpec, frame: &[f64], m: usize) -> f64 {
    let h = s.spacing();
    let vol = h.x * h.y * h.z;
    frame.chunks_exact(COMPONENTS).map(|c| c[m]).sum::<f64>() * vol
}

#[test]
fn mass_and_the_contact_virial_integrate_over_a_grid_that_holds_the_kernels() {
    // Sources in [0, 10 mm]³; the grid reaches 3 mm beyond on every side (more than any
    // kernel here reaches: w = 0.7 mm, Gaussian cut-off ≈ 2.2 mm, Lucy's ≈ 2.4 mm), with
    // cells of w/4. The integrals then hold to the midpoint rule's error: O(h⁴) for Lucy's
    // kernel, whose third derivative jumps at 0 and at c (measured ~2e-6, so 2e-5), ~1e-3
    // for the Gaussian's jump of 1 % of its peak at the cut-off (so 2e-3).
    let (lo, hi) = (DVec3::ZERO, DVec3::splat(1e-2));
    let cloud = Cloud::new(lo, hi, 7);
    let (mass, virial) = cloud.totals();
    let w: f64 = 0.7e-3;
    let (glo, ghi) = (lo - DVec3::splat(3e-3), hi + DVec3::splat(3e-3));
    let n = (16e-3 / (w / 4.0)).round() as usize;
    for shape in [Shape::Lucy, Shape::Gaussian] {
        let tol = if shape == Shape::Lucy { 2e-5 } else { 2e-3 };
        for cells in [[1, 1, n], [1, n, 1], [n, n, 1], [n / 2, n / 2, n / 2]] {
            let s = spec(shape, w, glo, ghi, cells);
            s.check(None, Some(0.5e-3)).unwrap();
            let frame = sample(&s, None, &cloud.sources());
            let tol = if cells[0] == n / 2 { 4.0 * tol } else { tol };
            let m = integral(&s, &frame, MASS);
            assert!(
                (m / mass - 1.0).abs() < tol,
                "{shape:?} {cells:?}: mass {m} vs {mass}"
            );
            for k in 0..9 {
                let v = integral(&s, &frame, CONTACT + k);
                let scale = virial.iter().map(|x| x.abs()).fold(0.0, f64::max);
                assert!(
                    (v - virial[k]).abs() < tol * scale,
                    "{shape:?} {cells:?} σ[{k}]: {v} vs {}",
                    virial[k]
                );
            }
        }
    }
}

#[test]
fn a_box_average_is_the_virial_over_the_volume_and_clips_what_lies_outside() {
    // cells [1, 1, 1]: the mean over the box. Branches leaving the box count for the part
    // inside: here every segment is built to cross x = 5 mm halfway, and the box ends there.
    // (The segments start in [0, 10 mm]³ and reach at most 1.8 mm out: a box from −2 to
    // 12 mm holds them whole.)
    let cloud = Cloud::new(DVec3::ZERO, DVec3::splat(1e-2), 3);
    let (mass, virial) = cloud.totals();
    let s = spec(
        Shape::Lucy,
        1e-3,
        DVec3::splat(-2e-3),
        DVec3::splat(1.2e-2),
        [1, 1, 1],
    );
    let frame = sample(&s, None, &cloud.sources());
    let v = 1.4e-2f64.powi(3);
    assert!((frame[MASS] * v / mass - 1.0).abs() < 1e-12);
    for k in 0..9 {
        assert!((frame[CONTACT + k] * v - virial[k]).abs() < 1e-12 * virial[k].abs().max(1e-3));
    }
    let half = spec(
        Shape::Lucy,
        1e-3,
        DVec3::ZERO,
        DVec3::new(5e-3, 1e-2, 1e-2),
        [1, 1, 1],
    );
    let crossing = [Branch {
        start: DVec3::new(4e-3, 5e-3, 5e-3),
        vector: DVec3::new(2e-3, 1e-3, 0.0),
        force: DVec3::new(1.0, 0.0, 0.0),
    }];
    let src = Sources {
        branches: &crossing,
        ..cloud.sources()
    };
    let f = sample(&half, None, &src);
    // Half the segment lies in the box of volume 5e-7 m³: σ_xx = −(1 · 2e-3) / 2 / 5e-7.
    assert!((f[CONTACT] - (-2e-3 / 2.0 / 5e-7)).abs() < 1e-9 * 2e3);
}

#[test]
fn a_profile_smears_the_masses_by_the_kernels_variance() {
    // Along z the density profile is the mass distribution convolved with the kernel: its
    // mean is the masses' mean height and its variance theirs plus w² (both kernels are
    // given their per-axis variance w²). The grid is fine (w/10) and wide, so the midpoint
    // rule's error is below the 1e-4 used (Gaussian: ~1e-5 here).
    let (lo, hi) = (DVec3::ZERO, DVec3::new(1e-2, 1e-2, 2e-2));
    let cloud = Cloud::new(lo, hi, 11);
    let m: f64 = cloud.mass.iter().sum();
    let mean = cloud
        .pos
        .iter()
        .zip(&cloud.mass)
        .map(|(x, m)| m * x.z)
        .sum::<f64>()
        / m;
    let var = cloud
        .pos
        .iter()
        .zip(&cloud.mass)
        .map(|(x, m)| m * (x.z - mean).powi(2))
        .sum::<f64>()
        / m;
    for shape in [Shape::Gaussian, Shape::Lucy] {
        for w in [0.5e-3f64, 1.5e-3] {
            let n = (3e-2 / (w / 10.0)).round() as usize;
            let s = spec(
                shape,
                w,
                DVec3::new(0.0, 0.0, -5e-3),
                DVec3::new(1e-2, 1e-2, 2.5e-2),
                [1, 1, n],
            );
            let f = sample(&s, None, &cloud.sources());
            let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
            for p in 0..n {
                let z = s.point(p).z;
                let rho = f[p * COMPONENTS + MASS];
                m0 += rho;
                m1 += rho * z;
                m2 += rho * z * z;
            }
            let mu = m1 / m0;
            let v = m2 / m0 - mu * mu;
            assert!(
                (mu - mean).abs() < 1e-4 * w,
                "{shape:?} w={w}: mean {mu} vs {mean}"
            );
            assert!(
                ((v - var) / (w * w) - 1.0).abs() < 1e-3,
                "{shape:?} w={w}: {} vs w² = {}",
                v - var,
                w * w
            );
        }
    }
}

#[test]
fn a_periodic_axis_wraps_the_kernel_and_the_segments() {
    // Every source lies within 1 mm of the periodic faces z = 0 and z = 10 mm, with
    // unwrapped positions one and two periods away; the profile spans the period, so the
    // mass and the virial are whole (Lucy, cells of w/8: the midpoint rule's O(h⁴) error,
    // measured ~4e-6 of the largest component, so 2e-5 as above).
    let b = PeriodicBox::new(DVec3::ZERO, DVec3::splat(1e-2), [false, false, true]).unwrap();
    let mut cloud = Cloud::new(DVec3::new(0.0, 0.0, -1e-3), DVec3::new(1e-2, 1e-2, 1e-3), 5);
    for (k, x) in cloud.pos.iter_mut().enumerate() {
        x.z += [0.0, 1e-2, -2e-2][k % 3];
    }
    for (k, br) in cloud.branches.iter_mut().enumerate() {
        br.start.z += [0.0, 2e-2, -1e-2][k % 3];
    }
    let (mass, virial) = cloud.totals();
    let w = 1e-3;
    let s = spec(Shape::Lucy, w, DVec3::ZERO, DVec3::splat(1e-2), [1, 1, 80]);
    s.check(Some(&b), None).unwrap();
    let f = sample(&s, Some(&b), &cloud.sources());
    let m = integral(&s, &f, MASS) / mass;
    assert!((m - 1.0).abs() < 2e-5, "mass {m}");
    // x, y are averaged without a periodic axis: the virial of the segments that stay in
    // [0, 10 mm]² is what the grid holds, so compare with a box average of the same.
    let avg = spec(Shape::Lucy, w, DVec3::ZERO, DVec3::splat(1e-2), [1, 1, 1]);
    let fa = sample(&avg, Some(&b), &cloud.sources());
    for k in 0..9 {
        let v = integral(&s, &f, CONTACT + k);
        let want = fa[CONTACT + k] * 1e-6;
        let scale = virial.iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!((v - want).abs() < 2e-5 * scale, "σ[{k}]: {v} vs {want}");
    }
}

#[test]
fn the_fields_are_the_same_bits_on_any_number_of_threads() {
    let cloud = Cloud::new(DVec3::ZERO, DVec3::splat(1e-2), 9);
    let s = spec(
        Shape::Gaussian,
        1e-3,
        DVec3::ZERO,
        DVec3::splat(1e-2),
        [12, 10, 8],
    );
    let on = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| sample(&s, None, &cloud.sources()))
    };
    let one: Vec<u64> = on(1).iter().map(|x| x.to_bits()).collect();
    let four: Vec<u64> = on(4).iter().map(|x| x.to_bits()).collect();
    assert_eq!(one, four);
}

#[test]
fn the_kinetic_stress_is_the_fluctuation_about_the_mean_flow() {
    // Two equal masses at one point moving at ±u along x over a mean flow U along y: ρ V =
    // (0, 2 m U, 0), σᵏ_xx = 2 m u² φ, σᵏ_yy = 0 (no fluctuation along y).
    let (m, u, big_u) = (1e-6, 0.3, 2.0);
    let pos = [DVec3::splat(5e-3); 2];
    let vel = [DVec3::new(u, big_u, 0.0), DVec3::new(-u, big_u, 0.0)];
    let s = spec(
        Shape::Lucy,
        1e-3,
        DVec3::ZERO,
        DVec3::splat(1e-2),
        [1, 1, 1],
    );
    let src = Sources {
        pos: &pos,
        vel: &vel,
        mass: &[m, m],
        volume: &[0.0, 0.0],
        branches: &[],
    };
    let mut w = Window::default();
    w.add(&sample(&s, None, &src));
    let p = w.fields()[0];
    let phi = 1e6;
    assert!((p.velocity - DVec3::new(0.0, big_u, 0.0)).length() < 1e-12);
    assert!((p.kinetic[0] / (2.0 * m * u * u * phi) - 1.0).abs() < 1e-12);
    assert!(p.kinetic[1].abs() < 1e-9 * p.kinetic[0]);
}

#[test]
fn bad_grids_are_refused_naming_the_value() {
    let ok = spec(
        Shape::Lucy,
        1e-3,
        DVec3::ZERO,
        DVec3::splat(1e-2),
        [1, 1, 10],
    );
    assert!(ok.check(None, Some(5e-4)).is_ok());
    let err = |s: FieldsSpec, p: Option<&PeriodicBox>| s.check(p, Some(5e-4)).unwrap_err();
    assert!(
        err(
            FieldsSpec {
                cells: [1, 0, 10],
                ..ok.clone()
            },
            None
        )
        .contains("no cell along y")
    );
    assert!(
        err(
            FieldsSpec {
                width: 2e-4,
                ..ok.clone()
            },
            None
        )
        .contains("below the largest sphere radius")
    );
    assert!(
        err(
            FieldsSpec {
                width: 5e-3,
                ..ok.clone()
            },
            None
        )
        .contains("beyond the grid")
    );
    assert!(
        err(
            FieldsSpec {
                hi: DVec3::new(1e-2, 0.0, 1e-2),
                ..ok.clone()
            },
            None
        )
        .contains("empty")
    );
    assert!(
        err(
            FieldsSpec {
                every_steps: 3,
                window_steps: 10,
                ..ok.clone()
            },
            None
        )
        .contains("whole number")
    );
    let b = PeriodicBox::new(
        DVec3::ZERO,
        DVec3::new(1e-2, 1e-2, 5e-3),
        [false, false, true],
    )
    .unwrap();
    assert!(err(ok.clone(), Some(&b)).contains("out of the periodic box"));
}
