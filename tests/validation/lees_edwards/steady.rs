//! The steady simple shear that the claims of this folder share (run once, on first use):
//! 800 frictional spheres (μ_p = 0.5, d uniform in 0.9–1.1 mm) in a box periodic along x, y
//! and z, sheared along x up z at γ̇ = 20 /s under a pressure servo at P = 100 Pa (I ≈ 0.1,
//! stiffness k/(P d) ≈ 2 × 10⁴, the rigid regime). 0.1 s compresses the loose gas, 0.2 s
//! (strain 4) reaches the steady state with the servo on, and 0.1 s more is measured with
//! the servo still on; then the extent is fixed and 0.05 s more is measured. Every 10 steps
//! of the servo stage the box's σ_gg; every 50 steps of the fixed stage a z profile of the
//! coarse-grained fields and the box's stress.

use std::sync::OnceLock;

use glam::DVec3;
use unjam::observe::fields::{FieldPoint, FieldsSpec, Shape, Window};
use unjam::physics::contact::ContactStore;
use unjam::physics::lees_edwards::{BoxStress, box_stress};
use unjam::world::{Mass, Particle, PeriodicBox, Position, PressureServo, Threads, Velocity};

use crate::common::{Lcg, gas, random_spheres};

pub const RATE: f64 = 20.0;
pub const PRESSURE: f64 = 100.0;

pub struct Steady {
    /// σ_gg at every 10th step of the servo's measured stage, Pa.
    pub normal: Vec<f64>,
    /// The z profile averaged over the fixed stage, with its points' heights.
    pub profile: Vec<(f64, FieldPoint)>,
    /// The box's extent along z in the fixed stage, m.
    pub extent: f64,
    /// Per sample of the fixed stage: the box's stress, and the profile's mean over the box
    /// of σᶜ_zz and σᶜ_xz (compression positive).
    pub stresses: Vec<(BoxStress, f64, f64)>,
}

fn profile_spec(p: &PeriodicBox) -> FieldsSpec {
    FieldsSpec {
        name: "z".into(),
        kernel: Shape::Lucy,
        width: 0.6e-3,
        lo: p.lo,
        hi: p.hi,
        cells: [1, 1, 24],
        every_steps: 1,
        window_steps: 1,
        stages: Vec::new(),
    }
}

fn stress_now(s: &mut unjam::Simulation) -> BoxStress {
    let p = *s.world().resource::<PeriodicBox>();
    let threads = s.world().resource::<Threads>().0.clone();
    let world = s.world_mut();
    let mut q =
        world.query_filtered::<(&Position, &Velocity, &Mass), bevy_ecs::query::With<Particle>>();
    let rows: Vec<(Position, Velocity, Mass)> =
        q.iter(world).map(|(x, v, m)| (*x, *v, *m)).collect();
    let (x, v, m): (Vec<_>, Vec<_>, Vec<_>) = (
        rows.iter().map(|r| r.0).collect(),
        rows.iter().map(|r| r.1).collect(),
        rows.iter().map(|r| r.2).collect(),
    );
    box_stress(&p, world.resource::<ContactStore>(), (&x, &v, &m), &threads).unwrap()
}

fn simulate() -> Steady {
    let n = 800;
    let l = (n as f64 * std::f64::consts::PI / 6.0 * 1e-9 / 0.3).cbrt();
    let mut periodic = PeriodicBox::new(DVec3::ZERO, DVec3::splat(l), [true; 3])
        .unwrap()
        .sheared(0, 2, RATE)
        .unwrap();
    periodic.shear.as_mut().unwrap().servo = Some(PressureServo {
        pressure: PRESSURE,
        max_speed: 0.05,
        speed: 0.0,
    });
    let mut s = gas(periodic, 1e-5, 2);
    let placed = random_spheres(
        &periodic,
        DVec3::splat(l),
        n,
        &mut Lcg(41),
        |u| (0.9 + 0.2 * u) * 0.5e-3,
        1.0,
    );
    s.spawn_sized_spheres(0, 2500.0, placed.iter().map(|&(x, r)| (x, DVec3::ZERO, r)))
        .unwrap();
    s.run(30_000).unwrap();
    let mut normal = Vec::new();
    for _ in 0..1000 {
        s.run(10).unwrap();
        normal.push(s.shear().unwrap().normal_stress);
    }
    s.set_shear(RATE, None).unwrap();
    let p = *s.world().resource::<PeriodicBox>();
    let spec = profile_spec(&p);
    let mut window = Window::default();
    let mut stresses = Vec::new();
    for _ in 0..100 {
        s.run(50).unwrap();
        let frame = unjam::run::writers::fields::sample_world(s.world_mut(), &spec).unwrap();
        let mut one = Window::default();
        one.add(&frame);
        let points = one.fields();
        let mean =
            |m: usize| points.iter().map(|f| f.contact[m]).sum::<f64>() / points.len() as f64;
        stresses.push((stress_now(&mut s), mean(8), mean(2)));
        window.add(&frame);
    }
    let profile = window
        .fields()
        .into_iter()
        .enumerate()
        .map(|(k, f)| (spec.point(k).z, f))
        .collect();
    Steady {
        normal,
        profile,
        extent: p.length().z,
        stresses,
    }
}

/// The shared run.
pub fn steady() -> &'static Steady {
    static RUN: OnceLock<Steady> = OnceLock::new();
    RUN.get_or_init(simulate)
}
