//! A shearing box of a [`Simulation`] between steps: changing its rate (a `set_shear`
//! stage) and reading it back. Reads and writes the periodic box and the particles'
//! velocities.

use bevy_ecs::prelude::*;
use glam::DVec3;

use crate::error::{Result, UnjamError};
use crate::simulation::Simulation;
use crate::world::{Particle, PeriodicBox, Position, PressureServo, Velocity};

impl Simulation {
    /// The run's Lees–Edwards box, if its box shears.
    pub fn shear(&self) -> Option<crate::world::Shear> {
        self.world
            .get_resource::<PeriodicBox>()
            .and_then(|p| p.shear)
    }

    /// Sets the shear rate γ̇ (1/s) between steps, and the pressure control: `servo`
    /// `Some((P, v_max))` holds σ_gg at P (Pa) by moving L_g at up to v_max (m/s), `None`
    /// keeps the extent fixed. Each sphere n rows up the gradient axis gains n (γ̇' − γ̇) L_g
    /// along the flow, so that it keeps its image's velocity plus n U' and nothing in the
    /// box jumps. Refused unless the box shears, or for a rate, pressure or speed that is
    /// not a finite number (or not positive, for P and v_max).
    pub fn set_shear(&mut self, rate: f64, servo: Option<(f64, f64)>) -> Result<()> {
        let Some(mut p) = self.world.get_resource::<PeriodicBox>().copied() else {
            return Err(not_sheared());
        };
        let Some(mut s) = p.shear else {
            return Err(not_sheared());
        };
        let old_rate = s.rate;
        s.rate = rate;
        s.servo = servo.map(|(pressure, max_speed)| PressureServo {
            pressure,
            max_speed,
            speed: s.servo.map_or(0.0, |o| o.speed),
        });
        // The same checks as a box built by hand (rate, pressure, speed).
        PeriodicBox {
            shear: Some(s),
            ..p
        }
        .check_shear()?;
        let kick = DVec3::AXES[s.flow] * ((rate - old_rate) * p.length()[s.gradient]);
        let before = p;
        if kick != DVec3::ZERO {
            let mut q = self
                .world
                .query_filtered::<(&Position, &mut Velocity), With<Particle>>();
            for (x, mut v) in q.iter_mut(&mut self.world) {
                let n = before.shear_row(x.0);
                if n != 0.0 {
                    v.0 += n * kick;
                }
            }
        }
        p.shear = Some(s);
        self.world.insert_resource(p);
        Ok(())
    }
}

fn not_sheared() -> UnjamError {
    UnjamError::invalid(
        "set_shear: the run's box does not shear (declare it with `shear` after `periodic`)",
    )
}
