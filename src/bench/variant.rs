//! The schedule variants `unjam bench --variants` times side by side: the executor, the
//! skin, the contact kernel, the rebuild policy, the law, the step and the walls. Reads and
//! writes nothing: a parsed description that the bench applies to its packing.

use crate::error::{Result, UnjamError};
use crate::physics::broadphase::CellOrder;
use crate::physics::contact::ContactKernel;
use crate::schedule::Executor;

/// One schedule variant: the executor, the Verlet skin and the contact kernel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// The bevy executor of the step schedule.
    pub executor: Executor,
    /// Verlet skin in diameters (the default 0.1).
    pub skin_d: f64,
    /// How the contact stage evaluates pairs (default: batched on the widest SIMD).
    pub kernel: ContactKernel,
    /// Rebuild the neighbour list at every step instead of when the Verlet skin requires it
    /// (`rebuild=every`: times the rebuild itself, as in a flowing packing).
    pub rebuild_every_step: bool,
    /// Hertz–Mindlin instead of the paper's law (`law=hertz`): a packing settled with it, its
    /// constants matched to the linear packing (see [`hertz_matched`](crate::bench::hertz_matched)), at
    /// [`HERTZ_DT`](crate::bench::HERTZ_DT).
    pub hertz: bool,
    /// A time step of its own, s (`dt=S`; default the packing's).
    pub dt: Option<f64>,
    /// The paper's linear law without its rolling spring (`rolling=none`, LAMMPS's
    /// `gran/hooke/history`): a packing settled with it (Hertz–Mindlin has none already).
    pub no_rolling: bool,
    /// The box's five planes replaced by one open-box mesh of 10 triangles (`walls=mesh`),
    /// to time a mesh wall against the planes on the same packing.
    pub mesh_walls: bool,
    /// The cell grid's storage order (`cells=auto`, the default: the fewest cells fastest;
    /// `cells=xyz`: x fastest and z slowest, the order before 2026-12-25).
    pub cell_order: CellOrder,
}

impl Default for Variant {
    fn default() -> Self {
        Self {
            executor: Executor::SingleThreaded,
            skin_d: 0.1,
            kernel: ContactKernel::default(),
            rebuild_every_step: false,
            hertz: false,
            dt: None,
            no_rolling: false,
            mesh_walls: false,
            cell_order: CellOrder::default(),
        }
    }
}

impl Variant {
    /// Parses `single`, `multi`, `skin=0.2`, `kernel=scalar` (or `batched`,
    /// `batched-baseline`, `batched-avx2`, `batched-avx512`), `rebuild=every|verlet`,
    /// `law=linear|hertz`, `rolling=none|spring`, `dt=S`, `walls=planes|mesh`, `cells=auto|xyz`
    /// or combinations
    /// joined by `+`
    /// (`multi+skin=0.05`); unnamed settings keep their defaults.
    pub fn parse(text: &str) -> Result<Self> {
        let mut v = Variant::default();
        for part in text.split('+').map(str::trim) {
            match part {
                "single" => v.executor = Executor::SingleThreaded,
                "multi" => v.executor = Executor::MultiThreaded,
                p if p.starts_with("skin=") => {
                    let s: f64 = p[5..].parse().map_err(|_| {
                        UnjamError::invalid(format!(
                            "--variants: `{p}`: the skin is a number of diameters"
                        ))
                    })?;
                    if !(s > 0.0 && s.is_finite() && s <= 2.0) {
                        return Err(UnjamError::invalid(format!(
                            "--variants: `{p}`: the skin must lie in (0, 2] diameters"
                        )));
                    }
                    v.skin_d = s;
                }
                "rebuild=every" => v.rebuild_every_step = true,
                "law=hertz" => v.hertz = true,
                "law=linear" => v.hertz = false,
                "rolling=none" => v.no_rolling = true,
                "rolling=spring" => v.no_rolling = false,
                "walls=mesh" => v.mesh_walls = true,
                "walls=planes" => v.mesh_walls = false,
                "cells=auto" => v.cell_order = CellOrder::FewestFastest,
                "cells=xyz" => v.cell_order = CellOrder::XyzAlways,
                p if p.starts_with("dt=") => {
                    let dt: f64 = p[3..].parse().map_err(|_| {
                        UnjamError::invalid(format!(
                            "--variants: `{p}`: the step is a number of seconds"
                        ))
                    })?;
                    if !(dt > 0.0 && dt.is_finite() && dt <= 1e-3) {
                        return Err(UnjamError::invalid(format!(
                            "--variants: `{p}`: the step must lie in (0, 1e-3] s"
                        )));
                    }
                    v.dt = Some(dt);
                }
                "rebuild=verlet" => v.rebuild_every_step = false,
                p if p.starts_with("kernel=") => {
                    v.kernel = ContactKernel::parse(&p[7..])
                        .map_err(|e| UnjamError::invalid(format!("--variants: `{p}`: {e}")))?;
                }
                other => {
                    return Err(UnjamError::invalid(format!(
                        "--variants: unknown variant `{other}` (use single, multi, skin=D, \
                         kernel=K, rebuild=every|verlet, law=linear|hertz, rolling=none|spring, dt=S, \
                         walls=planes|mesh, cells=auto|xyz, joined by +)"
                    )));
                }
            }
        }
        Ok(v)
    }

    /// A label for tables.
    pub fn label(&self) -> String {
        let e = match self.executor {
            Executor::SingleThreaded => "single",
            Executor::MultiThreaded => "multi",
        };
        let rebuild = if self.rebuild_every_step {
            "+rebuild=every"
        } else {
            ""
        };
        let law = match (self.hertz, self.no_rolling) {
            (true, _) => "+law=hertz",
            (false, true) => "+rolling=none",
            (false, false) => "",
        };
        let dt = self.dt.map(|d| format!("+dt={d:e}")).unwrap_or_default();
        let walls = if self.mesh_walls { "+walls=mesh" } else { "" };
        let cells = match self.cell_order {
            CellOrder::FewestFastest => "",
            CellOrder::XyzAlways => "+cells=xyz",
        };
        format!(
            "{e}+skin={}+{}{rebuild}{law}{dt}{walls}{cells}",
            self.skin_d,
            self.kernel.name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_parse_and_refuse_nonsense() {
        assert_eq!(Variant::parse("single").unwrap(), Variant::default());
        let v = Variant::parse("multi+skin=0.05").unwrap();
        assert_eq!((v.executor, v.skin_d), (Executor::MultiThreaded, 0.05));
        assert!(
            Variant::parse("skin=-1")
                .unwrap_err()
                .to_string()
                .contains("(0, 2]")
        );
        let v = Variant::parse("single+kernel=scalar").unwrap();
        assert_eq!(v.kernel, ContactKernel::Scalar);
        assert!(v.label().ends_with("+scalar"), "{}", v.label());
        let v = Variant::parse("rebuild=every+skin=0.05").unwrap();
        assert!(v.rebuild_every_step && v.skin_d == 0.05);
        assert!(v.label().ends_with("+rebuild=every"), "{}", v.label());
        assert!(!Variant::parse("single").unwrap().rebuild_every_step);
        let v = Variant::parse("single+cells=xyz").unwrap();
        assert_eq!(v.cell_order, CellOrder::XyzAlways);
        assert!(v.label().ends_with("+cells=xyz"), "{}", v.label());
        assert_eq!(
            Variant::parse("cells=xyz+cells=auto").unwrap().cell_order,
            CellOrder::FewestFastest
        );
        assert!(
            Variant::parse("cells=zyx")
                .unwrap_err()
                .to_string()
                .contains("cells=auto|xyz")
        );
        let v = Variant::parse("rolling=none+kernel=scalar").unwrap();
        assert!(v.no_rolling && !v.hertz);
        assert!(v.label().ends_with("+scalar+rolling=none"), "{}", v.label());
        assert!(
            !Variant::parse("rolling=none+rolling=spring")
                .unwrap()
                .no_rolling
        );
        assert!(
            Variant::parse("rolling=epsd2")
                .unwrap_err()
                .to_string()
                .contains("`rolling=epsd2`")
        );
        assert!(
            Variant::parse("kernel=warp")
                .unwrap_err()
                .to_string()
                .contains("unknown contact kernel `warp`")
        );
        let v = Variant::parse("walls=mesh").unwrap();
        assert!(
            v.mesh_walls && v.label().ends_with("+walls=mesh"),
            "{}",
            v.label()
        );
        assert!(
            Variant::parse("fast")
                .unwrap_err()
                .to_string()
                .contains("`fast`")
        );
    }
}
