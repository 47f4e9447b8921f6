//! Claim: a contact through the sliding images of a shearing box is the contact of the two
//! spheres in open space with the upper image moving at U = γ̇ L_g faster along the flow
//! (Galilean invariance of the contact law, which is the whole content of the Lees–Edwards
//! construction): the same forces, torques and history, so the same trajectories, to
//! round-off. Checked through first contact, sticking and sliding of a frictional pair (the
//! relative tangential velocity U is far above what the spring holds), with the kernel's
//! lanes and with the scalar loop.

use glam::DVec3;
use unjam::physics::contact::ContactKernel;
use unjam::world::PeriodicBox;

const L: f64 = 6e-3;
const RATE: f64 = 60.0;

fn world(periodic: PeriodicBox, kernel: ContactKernel) -> unjam::Simulation {
    let mut s = crate::common::gas(periodic, 5e-6, 1);
    s.world_mut().insert_resource(kernel);
    s
}

fn check(kernel: ContactKernel) {
    let sheared = PeriodicBox::new(DVec3::ZERO, DVec3::splat(L), [true; 3])
        .unwrap()
        .sheared(0, 2, RATE)
        .unwrap();
    let u = RATE * L;
    // Sphere a near the top; b at the bottom, so that its image one row up (z + L, x + δ,
    // δ = 0 at the start) lies 1.005 mm from a, just behind it, and slides over it at U =
    // 0.36 m/s while the two close at 0.05 m/s along z.
    let (xa, xb) = (
        DVec3::new(3e-3, 3e-3, 5.0e-3),
        DVec3::new(2.9e-3, 3e-3, 0.0),
    );
    let image = xb + DVec3::new(0.0, 0.0, L);
    let (va, vb) = (DVec3::new(0.0, 0.0, 0.025), DVec3::new(0.0, 0.0, -0.025));
    let mut a = world(sheared, kernel);
    a.add_sphere(0, xa, 0.5e-3, 2500.0, va).unwrap();
    a.add_sphere(0, xb, 0.5e-3, 2500.0, vb).unwrap();
    let mut open = world(PeriodicBox::default(), kernel);
    open.add_sphere(0, xa, 0.5e-3, 2500.0, va).unwrap();
    open.add_sphere(0, image, 0.5e-3, 2500.0, vb + DVec3::new(u, 0.0, 0.0))
        .unwrap();
    let mut touched = 0;
    let mut peak = 0.0f64;
    for _ in 0..400 {
        a.step().unwrap();
        open.step().unwrap();
        let (p, q) = (a.particles(), open.particles());
        let t = a.time();
        let delta = a.shear().unwrap().offset;
        assert!(
            (delta - u * t).abs() < 1e-15 + 1e-12 * u * t,
            "δ = {delta}, U t = {}",
            u * t
        );
        // Sphere a alike; sphere b as its image: z + L, x + δ, v + U.
        let tol = 1e-9;
        let close = |x: DVec3, y: DVec3, scale: f64| (x - y).length() <= tol * scale;
        assert!(close(p[0].position, q[0].position, L), "a at {t} s");
        assert!(close(p[0].velocity, q[0].velocity, 1.0), "v_a at {t} s");
        assert!(
            close(p[0].angular_velocity, q[0].angular_velocity, 1e3),
            "ω_a at {t} s"
        );
        let b_image = p[1].position + DVec3::new(delta, 0.0, L);
        assert!(close(b_image, q[1].position, L), "b at {t} s");
        assert!(
            close(p[1].velocity + DVec3::new(u, 0.0, 0.0), q[1].velocity, 1.0),
            "v_b at {t} s"
        );
        assert!(
            close(p[1].angular_velocity, q[1].angular_velocity, 1e3),
            "ω_b at {t} s"
        );
        let gap = (q[1].position - q[0].position).length() - 1e-3;
        if gap < 0.0 {
            touched += 1;
        }
        peak = peak.max(q[0].angular_velocity.length());
    }
    // The pair did touch, and friction spun it up (the check is not of two spheres apart).
    assert!(touched >= 5, "in contact for {touched} steps only");
    assert!(
        peak > 1.0,
        "the contact never spun the spheres (ω ≤ {peak} rad/s)"
    );
}

#[test]
fn a_contact_through_the_sliding_images_is_the_open_space_contact_in_lanes() {
    check(ContactKernel::default());
}

#[test]
fn a_contact_through_the_sliding_images_is_the_open_space_contact_in_the_scalar_loop() {
    check(ContactKernel::Scalar);
}
