//! Parts of one's own in the script verbs `material` and `pair`: which one a map names under
//! `rolling`, `twisting` or `cohesion`, its options, and its values read and checked at the
//! script's line ([`contact_part`]). Reads the option maps and
//! the registry; writes nothing.

use rhai::{ImmutableString, Map};

use crate::scenario::options::{Opts, ScriptResult, fail};
use crate::world::contact_part::{
    self, MAX_PARAMETERS, PartId, PartKind, PartValues, check_values,
};

/// The part of one's own that `map` (the options of `verb`) names under its kind's option,
/// if any (no part has a built-in law's name: [`contact_part::register`] refuses it). A map
/// may name at most one.
pub fn named_in(map: &Map, verb: &str) -> ScriptResult<Option<PartId>> {
    let mut found: Option<PartId> = None;
    for kind in PartKind::ALL {
        let Some(name) = map
            .get(kind.option())
            .and_then(|v| v.clone().try_cast::<ImmutableString>())
        else {
            continue;
        };
        if let Some(id) = contact_part::find_of_kind(kind, &name) {
            if let Some(first) = found {
                return fail(
                    verb,
                    format!(
                        "`{}: \"{}\"` and `{}: \"{name}\"`: a material or pair takes at most \
                         one part of one's own",
                        first.kind().map_or("?", PartKind::option),
                        first.name(),
                        kind.option()
                    ),
                );
            }
            found = Some(id);
        }
    }
    Ok(found)
}

/// The script options of `part`'s parameters (nothing for `None`).
pub fn options_of(part: Option<PartId>) -> Vec<&'static str> {
    part.and_then(PartId::part)
        .map(|p| p.parameters().iter().map(|q| q.name).collect())
        .unwrap_or_default()
}

/// The registered parts of `kind`, for an error that lists the known names (empty where
/// the program registered none).
pub fn also_known(kind: PartKind) -> String {
    let names = contact_part::names_of_kind(kind);
    if names.is_empty() {
        String::new()
    } else {
        let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
        format!("; parts of this program's own: {}", quoted.join(", "))
    }
}

/// The values of `id`'s parameters from `o`: each given one a number, each left out its
/// default, a required one missing refused, then all checked (finite, in range, the part's
/// own check), the message naming the value at fault.
pub fn values_of(o: &Opts, id: PartId) -> ScriptResult<PartValues> {
    let verb = o.function();
    let part = id.law().map_err(|e| format!("{verb}: {e}"))?;
    let mut values = [0.0; MAX_PARAMETERS];
    for (k, p) in part.parameters().iter().enumerate() {
        values[k] = match (o.f64(p.name)?, p.default) {
            (Some(v), _) => v,
            (None, Some(d)) => d,
            (None, None) => {
                return fail(
                    verb,
                    format!(
                        "`{}: \"{}\"` needs `{}` (in [{}, {}]{})",
                        part.kind().option(),
                        id.name(),
                        p.name,
                        p.min,
                        p.max,
                        crate::units::unit_suffix(p.unit)
                    ),
                );
            }
        };
    }
    check_values(part, &values[..part.parameters().len()]).map_err(|e| format!("{verb}: {e}"))?;
    Ok(values)
}
