//! Periodic boundaries: the box [lo, hi) and the axes along which it repeats. Data only; read
//! by the broadphase and the contact stage (pairs see each other through the nearest image),
//! by the observables (a control region sees positions wrapped into the box) and by the
//! snapshots.
//!
//! Positions are never wrapped in the state: a sphere that leaves through x = hi carries on
//! at x > hi, so its trajectory, its displacement and every output stay unwrapped, and the
//! pair separations are taken to the nearest image, d ← d − L round(d / L) on each periodic
//! axis (the minimum-image convention, Allen & Tildesley, *Computer Simulation of Liquids*,
//! §1.5). That is exact for every pair closer than L/2; the broadphase requires a box of at
//! least three neighbour cells along each periodic axis, L ≥ 3 (2 R_max + skin), so every
//! listed pair is.
//!
//! A box may also shear (Lees & Edwards, *J. Phys. C* 5, 1921, 1972): the images one period
//! up the gradient axis are displaced along the flow axis by an offset δ(t) that grows at
//! dδ/dt = γ̇ L_g, and move at U = γ̇ L_g along it ([`Shear`]). A sphere that leaves through the
//! top of the gradient axis carries on, unwrapped, into the row of images above; its stored
//! velocity is that image's, so a row-n sphere moves n U faster along the flow than its
//! image in the box. The nearest image of a pair, its relative velocity, the wrap into the
//! box and the neighbour search all take the rows' offsets and speeds into account.

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Result, UnjamError};

/// The periodic box of a run (none: every axis open).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PeriodicBox {
    /// Lower corner, m (only the periodic axes' components matter).
    pub lo: DVec3,
    /// Upper corner, m.
    pub hi: DVec3,
    /// Which of x, y, z repeat.
    pub axes: [bool; 3],
    /// Lees–Edwards sliding images (None: the images stand still).
    #[serde(default)]
    pub shear: Option<Shear>,
}

/// Lees–Edwards boundaries: the images of the box one period L_g up the `gradient` axis are
/// displaced by `offset` along the `flow` axis and slide at U = γ̇ L_g, so that a mean flow
/// u_f = γ̇ (x_g − c_g) is homogeneous simple shear with no walls (Lees & Edwards, *J.
/// Phys. C* 5, 1921, 1972; Allen & Tildesley, *Computer Simulation of Liquids*, §11.3).
/// Both axes must repeat.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shear {
    /// The axis the images slide along (0, 1, 2 for x, y, z).
    pub flow: usize,
    /// The axis whose images slide (the velocity gradient's direction).
    pub gradient: usize,
    /// The shear rate γ̇, 1/s (du_f/dx_g).
    pub rate: f64,
    /// The offset δ of the images one period up the gradient axis, m, kept in [0, L_f).
    pub offset: f64,
    /// A servo on the box's extent along the gradient axis that holds the normal stress
    /// σ_gg at a set pressure (None: the extent is fixed).
    pub servo: Option<PressureServo>,
    /// σ_gg measured at the last step, Pa, compression positive (0 before the first).
    pub normal_stress: f64,
    /// τ = −σ_fg measured at the last step, Pa: positive where the packing resists a positive
    /// rate, so μ = τ / σ_gg (0 before the first).
    pub shear_stress: f64,
}

/// The pressure control of a shearing box: after every step the extent L_g along the
/// gradient axis changes at dL_g/dt = v_max · clamp((σ_gg − P)/P, −1, 1), where σ_gg is the
/// normal stress of the step (contacts and velocity fluctuations, compression positive),
/// with every position mapped affinely, x_g ← c_g + (x_g − c_g) L'/L. It is the wall servo's
/// proportional law ([`Servo`](crate::world::wall::Servo)) applied to the cell, the
/// pressure-imposed simple shear of da Cruz et al. (*Phys. Rev. E* 72, 021309, 2005), done in
/// a Lees–Edwards cell with affine dilation as Peyneau & Roux (*Phys. Rev. E* 78, 011307,
/// 2008) do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PressureServo {
    /// The target normal stress P, Pa.
    pub pressure: f64,
    /// The largest rate of change of L_g, v_max, m/s.
    pub max_speed: f64,
    /// dL_g/dt for the next step, m/s (set from the last step's σ_gg).
    pub speed: f64,
}

impl PressureServo {
    /// dL_g/dt for a measured normal stress `sigma` (Pa): the box grows while σ > P.
    pub fn speed_for(&self, sigma: f64) -> f64 {
        self.max_speed * ((sigma - self.pressure) / self.pressure).clamp(-1.0, 1.0)
    }
}

impl Shear {
    /// The names of the flow and gradient axes, e.g. ("x", "z").
    pub fn axis_names(&self) -> (&'static str, &'static str) {
        (AXIS_NAMES[self.flow], AXIS_NAMES[self.gradient])
    }
}

/// Axis names by index.
const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

impl PeriodicBox {
    /// A box repeating along `axes` between `lo` and `hi`; refused unless hi > lo on each
    /// periodic axis and all values are finite.
    pub fn new(lo: DVec3, hi: DVec3, axes: [bool; 3]) -> Result<Self> {
        for (k, &on) in axes.iter().enumerate() {
            if on && !(lo[k].is_finite() && hi[k].is_finite() && hi[k] > lo[k]) {
                return Err(UnjamError::invalid(format!(
                    "periodic box along {}: from {} to {} m is empty (need hi > lo)",
                    ["x", "y", "z"][k],
                    lo[k],
                    hi[k]
                )));
            }
        }
        Ok(Self {
            lo,
            hi,
            axes,
            shear: None,
        })
    }

    /// The same box with Lees–Edwards images sliding along `flow` at shear rate `rate`
    /// (1/s) up the `gradient` axis, offset 0; refused unless both axes repeat, they differ
    /// and the rate is finite.
    pub fn sheared(self, flow: usize, gradient: usize, rate: f64) -> Result<Self> {
        let name = |k: usize| AXIS_NAMES.get(k).copied().unwrap_or("?");
        if flow > 2 || gradient > 2 || flow == gradient {
            return Err(UnjamError::invalid(format!(
                "shear: the flow axis ({}) and the gradient axis ({}) must be two different \
                 axes of x, y, z",
                name(flow),
                name(gradient)
            )));
        }
        for (k, role) in [(flow, "flow"), (gradient, "gradient")] {
            if !self.axes[k] {
                return Err(UnjamError::invalid(format!(
                    "shear: the {role} axis {} is not periodic (the box repeats along {}): \
                     Lees–Edwards images slide along and across periodic axes only",
                    name(k),
                    if self.is_periodic() {
                        self.describe()
                    } else {
                        "none".into()
                    }
                )));
            }
        }
        if !rate.is_finite() {
            return Err(UnjamError::invalid(format!(
                "shear: rate = {rate} 1/s is not a finite number"
            )));
        }
        Ok(Self {
            shear: Some(Shear {
                flow,
                gradient,
                rate,
                offset: 0.0,
                servo: None,
                normal_stress: 0.0,
                shear_stress: 0.0,
            }),
            ..self
        })
    }

    /// Refuses a shear that [`sheared`](Self::sheared) and a pressure control would refuse
    /// (for a box built by hand): the axes periodic and different, the rate, offset and
    /// stresses finite, a pressure and a largest speed that are positive numbers.
    pub fn check_shear(&self) -> Result<()> {
        let Some(s) = self.shear else {
            return Ok(());
        };
        Self {
            shear: None,
            ..*self
        }
        .sheared(s.flow, s.gradient, s.rate)?;
        let l = self.length();
        if !(s.offset.is_finite() && s.offset >= 0.0 && s.offset < l[s.flow]) {
            return Err(UnjamError::invalid(format!(
                "shear: offset {} m must lie in [0, {}) m, the box's length along the flow",
                s.offset, l[s.flow]
            )));
        }
        if let Some(servo) = s.servo {
            for (name, v, unit) in [
                ("pressure", servo.pressure, "Pa"),
                ("max_speed", servo.max_speed, "m/s"),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(UnjamError::invalid(format!(
                        "shear: `{name}` = {v} {unit} must be a positive number"
                    )));
                }
            }
            if !servo.speed.is_finite() {
                return Err(UnjamError::invalid(format!(
                    "shear: servo speed {} m/s is not finite",
                    servo.speed
                )));
            }
        }
        Ok(())
    }

    /// The velocity of the images one period up the gradient axis relative to the box,
    /// U = γ̇ L_g along the flow axis, m/s (zero without shear).
    #[inline]
    pub fn row_velocity(&self) -> DVec3 {
        match &self.shear {
            None => DVec3::ZERO,
            Some(s) => DVec3::AXES[s.flow] * (s.rate * self.length()[s.gradient]),
        }
    }

    /// Whether any axis repeats.
    #[inline]
    pub fn is_periodic(&self) -> bool {
        self.axes.iter().any(|&a| a)
    }

    /// The box's edge lengths L, m.
    #[inline]
    pub fn length(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// The separation `d` taken to its nearest image: d − L round(d / L) on each periodic
    /// axis, unchanged on the others. In a shearing box the gradient axis goes first, and its
    /// m = round(d_g / L_g) rows down also move the flow component by −m δ.
    #[inline]
    pub fn minimum_image(&self, d: DVec3) -> DVec3 {
        self.nearest_image(d).0
    }

    /// The nearest image of the separation `d` = x_b − x_a ([`minimum_image`](Self::minimum_image)),
    /// and what to add to b's velocity to get that image's: −m U along the flow axis for an
    /// image m rows down a shearing box ([`row_velocity`](Self::row_velocity)), zero
    /// otherwise.
    #[inline]
    pub fn nearest_image(&self, d: DVec3) -> (DVec3, DVec3) {
        let mut d = d;
        let l = self.length();
        let mut dv = DVec3::ZERO;
        if let Some(s) = &self.shear {
            let m = (d[s.gradient] / l[s.gradient]).round();
            d[s.gradient] -= m * l[s.gradient];
            d[s.flow] -= m * s.offset;
            dv[s.flow] = -m * s.rate * l[s.gradient];
        }
        for k in 0..3 {
            if self.axes[k] {
                d[k] -= l[k] * (d[k] / l[k]).round();
            }
        }
        (d, dv)
    }

    /// The image index of position `x` along each axis: ⌊(x − lo) / L⌋ (0 on open axes), so
    /// that x = wrap(x) + Σ image_k L_k e_k, plus image_g δ along the flow in a shearing box.
    #[inline]
    pub fn image(&self, x: DVec3) -> [i64; 3] {
        let l = self.length();
        let mut out = [0; 3];
        let mut x = x;
        if let Some(s) = &self.shear {
            let n = ((x[s.gradient] - self.lo[s.gradient]) / l[s.gradient]).floor();
            x[s.flow] -= n * s.offset;
        }
        for k in 0..3 {
            if self.axes[k] {
                out[k] = ((x[k] - self.lo[k]) / l[k]).floor() as i64;
            }
        }
        out
    }

    /// The row of images along a shearing box's gradient axis that `x` lies in (0: the box;
    /// 0 in a box that does not shear).
    #[inline]
    pub fn shear_row(&self, x: DVec3) -> f64 {
        match &self.shear {
            None => 0.0,
            Some(s) => {
                let g = s.gradient;
                ((x[g] - self.lo[g]) / (self.hi[g] - self.lo[g])).floor()
            }
        }
    }

    /// The velocity `v` of a sphere at `x` as its image in the box moves: v − n U for a
    /// sphere n rows up a shearing box (unchanged otherwise).
    #[inline]
    pub fn wrap_velocity(&self, x: DVec3, v: DVec3) -> DVec3 {
        v - self.shear_row(x) * self.row_velocity()
    }

    /// `x` wrapped into the box, lo ≤ x < hi on each periodic axis (in a shearing box, a
    /// sphere n rows up the gradient axis also moves −n δ along the flow first).
    #[inline]
    pub fn wrap(&self, x: DVec3) -> DVec3 {
        let mut x = x;
        let l = self.length();
        if let Some(s) = &self.shear {
            let n = self.shear_row(x);
            x[s.flow] -= n * s.offset;
        }
        for k in 0..3 {
            if self.axes[k] {
                x[k] = self.lo[k] + (x[k] - self.lo[k]).rem_euclid(l[k]);
                // rem_euclid can round up to L itself for a value just below a multiple.
                if x[k] >= self.hi[k] {
                    x[k] = self.lo[k];
                }
            }
        }
        x
    }

    /// The names of the periodic axes, e.g. "x, y".
    pub fn describe(&self) -> String {
        let names: Vec<&str> = AXIS_NAMES
            .iter()
            .zip(self.axes)
            .filter(|(_, on)| *on)
            .map(|(n, _)| *n)
            .collect();
        names.join(", ")
    }

    /// Advances a shearing box by `dt` (s): δ += γ̇ L_g dt, kept in [0, L_f). Returns the
    /// distance δ travelled (0 without shear).
    pub fn advance_offset(&mut self, dt: f64) -> f64 {
        let l = self.length();
        let Some(s) = &mut self.shear else {
            return 0.0;
        };
        let step = s.rate * l[s.gradient] * dt;
        s.offset = (s.offset + step).rem_euclid(l[s.flow]);
        if s.offset >= l[s.flow] {
            s.offset = 0.0;
        }
        step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_image_wrap_and_image_index() {
        let b =
            PeriodicBox::new(DVec3::ZERO, DVec3::new(1.0, 2.0, 5.0), [true, true, false]).unwrap();
        // 0.9 apart in x is 0.1 through the boundary; z is open.
        let d = b.minimum_image(DVec3::new(0.9, -1.9, 4.0));
        assert!((d - DVec3::new(-0.1, 0.1, 4.0)).length() < 1e-15);
        // An unwrapped position two boxes on, and one below.
        let x = DVec3::new(2.25, -0.5, 7.0);
        assert_eq!(b.image(x), [2, -1, 0]);
        assert!((b.wrap(x) - DVec3::new(0.25, 1.5, 7.0)).length() < 1e-15);
        assert!(PeriodicBox::new(DVec3::ZERO, DVec3::ZERO, [true, false, false]).is_err());
    }

    #[test]
    fn a_shearing_box_displaces_and_speeds_up_its_rows() {
        let mut b = PeriodicBox::new(DVec3::ZERO, DVec3::new(1.0, 2.0, 4.0), [true; 3])
            .unwrap()
            .sheared(0, 2, 0.5)
            .unwrap();
        // U = γ̇ L_z = 2; after 0.1 s the offset is 0.2.
        assert!((b.advance_offset(0.1) - 0.2).abs() < 1e-15);
        let delta = b.shear.unwrap().offset;
        assert!((delta - 0.2).abs() < 1e-15);
        // A point one row up, at x: its image in the box is at x − δ, and it moves U slower.
        let x = DVec3::new(0.5, 1.0, 5.0);
        let w = b.wrap(x);
        assert!((w - DVec3::new(0.3, 1.0, 1.0)).length() < 1e-12, "{w}");
        assert_eq!(b.shear_row(x), 1.0);
        let v = b.wrap_velocity(x, DVec3::new(3.0, 0.0, 0.0));
        assert!((v - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-15);
        assert_eq!(b.image(x), [0, 0, 1]);
        // From a sphere at the top to one at the bottom: the nearest image is one row up,
        // shifted by +δ, moving +U.
        let (d, dv) = b.nearest_image(DVec3::new(0.1, 0.0, -3.9));
        assert!(
            (d - DVec3::new(0.1 + 0.2, 0.0, 0.1)).length() < 1e-12,
            "{d}"
        );
        assert!((dv - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-15);
        // The offset stays in [0, L_f).
        b.advance_offset(0.5);
        assert!((b.shear.unwrap().offset - 0.2).abs() < 1e-12);
        assert!(b.check_shear().is_ok());
        let bad = PeriodicBox {
            shear: Some(Shear {
                servo: Some(PressureServo {
                    pressure: -1.0,
                    max_speed: 1.0,
                    speed: 0.0,
                }),
                ..b.shear.unwrap()
            }),
            ..b
        };
        assert!(bad.check_shear().is_err());
    }
}
