//! `series.csv`: one row per sample, in the columns of
//! [`observe::columns`](crate::observe::columns), then six per wall (its load), a shearing
//! box's ([`observe::shear`](crate::observe::shear)), the species' columns and the
//! extensions' columns. Reads the rows the recorder took (and, before the
//! first step, samples the initial state itself); appends rows.

use crate::error::Result;
use crate::io::series::CsvLog;
use crate::observe::columns::{self, Observables, Scales};
use crate::observe::{shear, species, wall_loads};
use crate::physics::contact::WallLoad;
use crate::run::extension::Extensions;
use crate::run::plan::RunSpec;
use crate::run::stages::sample_now_with_species;
use crate::run::writers::{At, Entry, Open, Writer, open_csv, sync_csv};

/// Its line in [`WRITERS`](crate::run::writers::WRITERS).
pub const ENTRY: Entry = Entry {
    name: "series.csv",
    open,
};

/// The header of `series.csv`: the observables' columns, six per wall (its load), then the
/// species' and the extensions' columns.
pub fn series_header(plan: &RunSpec, extensions: &Extensions) -> Vec<String> {
    columns::header()
        .into_iter()
        .map(str::to_string)
        .chain(wall_loads::columns(plan.walls.len()))
        .chain(shear::columns(plan.shears()))
        .chain(species::columns(&plan.measured_species_names()))
        .chain(extensions.columns())
        .collect()
}

struct Series {
    log: CsvLog,
    scales: Scales,
    extensions: Extensions,
}

fn open(o: &Open) -> Result<Option<Box<dyn Writer>>> {
    if o.plan.sample.is_none() {
        return Ok(None);
    }
    let header = series_header(o.plan, o.extensions);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let log = open_csv(o, ENTRY.name, &header)?;
    Ok(Some(Box::new(Series {
        log,
        scales: o.scales,
        extensions: o.extensions.clone(),
    })))
}

impl Writer for Series {
    fn name(&self) -> &'static str {
        ENTRY.name
    }

    fn write(&mut self, at: &mut At) -> Result<()> {
        let (plan, d) = (at.plan, at.data);
        let names = plan.measured_species_names();
        // The initial state's row comes before any contact was evaluated: no loads.
        let first = at.initial.then(|| sample_now_with_species(at.sim, plan));
        let none = vec![WallLoad::default(); plan.walls.len()];
        let first_loads = first.as_ref().map(|_| &none);
        let first_kinds = first.as_ref().map(|f| &f.1);
        let no_species = Vec::new();
        let kinds = first_kinds
            .into_iter()
            .chain(&d.species)
            .chain(std::iter::repeat(&no_species));
        for ((sample, load), species) in first
            .iter()
            .map(|f| &f.0)
            .chain(&d.rows)
            .zip(first_loads.into_iter().chain(&d.wall_loads))
            .zip(kinds)
        {
            let o = Observables {
                sample,
                stage: at.stage,
                removed: d.removed,
                scales: &self.scales,
                walls: load,
                flow: d.flow,
                species,
                species_names: &names,
            };
            let mut row = columns::row(&o);
            row.extend(wall_loads::values(load));
            row.extend(shear::row(
                sample.shear.as_ref(),
                plan.shears(),
                &self.scales.units,
            ));
            row.extend(species::values(species));
            row.extend(self.extensions.values(at.sim.world()));
            self.log.write_row(&row)?;
        }
        Ok(())
    }

    fn sync(&mut self) -> Result<u64> {
        sync_csv(&mut self.log)
    }
}
