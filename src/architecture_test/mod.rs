//! Checks on the layout of `src/` itself (compiled for tests only):
//! - every import points down the layer table of docs/architecture.md (the table is
//!   [`LAYERS`] here, and the page shows the same);
//! - no module imports, directly or through others, a module that imports it back;
//! - no file grows past the size a reader can hold, unless its header says it is one
//!   cohesive algorithm.
//!
//! The imports come from [`imports`], which parses use trees and follows re-exports. Reads
//! the source files; writes nothing.

mod imports;

use imports::{Module, imports, modules};
use std::collections::{BTreeMap, BTreeSet};

/// The layers, top first: a module may import from its own layer's modules and from any
/// layer below, never from one above. Modules beside each other in a layer may import each
/// other, as long as no cycle forms.
const LAYERS: &[&[&str]] = &[
    &["scenario"],
    &["report"],
    &["run"],
    &["simulation", "schedule", "bench"],
    &["protocol", "observe"],
    &["physics"],
    &["world", "io", "trigger", "units", "error", "ranks"],
];

/// The layer of a module: its rank in [`LAYERS`] (0 at the top), by its first segment.
fn layer(m: &Module) -> Option<usize> {
    let top = m.first()?;
    LAYERS.iter().position(|l| l.contains(&top.as_str()))
}

#[test]
fn every_import_points_down_the_layers() {
    let mods = modules();
    let edges = imports(&mods);
    let mut unplaced = Vec::new();
    let mut up = Vec::new();
    for (m, to) in &edges {
        if m.is_empty() {
            continue; // the crate root declares the layers and re-exports
        }
        let Some(lm) = layer(m) else {
            unplaced.push(m.join("::"));
            continue;
        };
        for t in to {
            if t.is_empty() {
                up.push(format!("{} → the crate root", m.join("::")));
            } else if layer(t).is_some_and(|lt| lt < lm) {
                up.push(format!("{} → {}", m.join("::"), t.join("::")));
            }
        }
    }
    assert!(
        unplaced.is_empty(),
        "modules in no layer of LAYERS: {unplaced:?}"
    );
    assert!(
        up.is_empty(),
        "imports that point up the layers:\n{}",
        up.join("\n")
    );
}

/// A cycle through `start`, if there is one (depth-first search).
fn cycle_through(
    start: &Module,
    edges: &BTreeMap<Module, BTreeSet<Module>>,
) -> Option<Vec<Module>> {
    let mut stack = vec![(start.clone(), vec![start.clone()])];
    let mut seen = BTreeSet::new();
    while let Some((m, path)) = stack.pop() {
        for t in edges.get(&m).into_iter().flatten() {
            if t == start {
                return Some(path.clone());
            }
            if seen.insert(t.clone()) {
                let mut p = path.clone();
                p.push(t.clone());
                stack.push((t.clone(), p));
            }
        }
    }
    None
}

/// The graph among the children of `parent`, each standing for itself and everything under
/// it: an edge A → B when any module under A imports any module under B. The parent's own
/// file is left out: a `mod.rs` may use its children, and they what it defines.
fn sibling_graph(
    parent: &Module,
    edges: &BTreeMap<Module, BTreeSet<Module>>,
) -> BTreeMap<Module, BTreeSet<Module>> {
    let child_of = |m: &Module| -> Option<Module> {
        (m.len() > parent.len() && m.starts_with(parent)).then(|| m[..parent.len() + 1].to_vec())
    };
    let mut g: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (a, to) in edges {
        let Some(ca) = child_of(a) else { continue };
        for b in to {
            if let Some(cb) = child_of(b).filter(|cb| *cb != ca) {
                g.entry(ca.clone()).or_default().insert(cb);
            }
        }
    }
    g
}

#[test]
fn no_import_cycles() {
    let mods = modules();
    assert!(mods.len() > 40, "found the source files ({})", mods.len());
    let edges = imports(&mods);
    let has = |a: &str, b: &str| {
        let k = |s: &str| s.split("::").map(str::to_string).collect::<Vec<_>>();
        edges[&k(a)].contains(&k(b))
    };
    for (a, b) in HAS {
        assert!(has(a, b), "the checker misses {a} → {b}");
    }
    let mut cycles = Vec::new();
    for parent in mods.keys() {
        let g = sibling_graph(parent, &edges);
        for m in g.keys() {
            if let Some(c) = cycle_through(m, &g) {
                let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
                cycles.push(format!("{} → {}", names.join(" → "), names[0]));
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn files_stay_readable() {
    // About 600 lines; a longer file says in its header that it is one cohesive algorithm.
    let mut long = Vec::new();
    for path in modules().values() {
        let text = std::fs::read_to_string(path).expect("readable");
        let lines = text.lines().count();
        let head: String = text.lines().take(12).collect::<Vec<_>>().join(" ");
        if lines > 650 && !head.contains("one cohesive algorithm") {
            long.push(format!("{} ({lines} lines)", path.display()));
        }
    }
    assert!(long.is_empty(), "files over 650 lines: {long:?}");
}

/// Edges the checker must see (a checker that misses them would pass anything).
const HAS: &[(&str, &str)] = &[
    ("run::stages", "run::plan"),
    ("report::load", "run::manifest"),
];
