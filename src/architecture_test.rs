//! Checks on the layout of `src/` itself (compiled for tests only): no module imports,
//! directly or through others, a module that imports it back, and no file grows past the
//! size a reader can hold, unless its header says it is one cohesive algorithm. Reads the
//! source files; writes nothing.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`["physics", "contact", "kernel"]`; `[]` for the crate root) → file.
fn modules() -> BTreeMap<Vec<String>, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).expect("src/ is readable").flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    let mut mods = BTreeMap::new();
    for p in files {
        let rel = p
            .strip_prefix(&root)
            .expect("under src/")
            .with_extension("");
        let mut segs: Vec<String> = rel
            .iter()
            .map(|s| s.to_string_lossy().into_owned())
            .collect();
        match segs.last().map(String::as_str) {
            Some("main") if segs.len() == 1 => continue, // the binary: not part of the library
            Some("lib") if segs.len() == 1 => segs.clear(),
            Some("mod") => {
                segs.pop();
            }
            _ => {}
        }
        mods.insert(segs, p);
    }
    mods
}

/// The code of a file without its comments and its `#[cfg(test)]` part (tests may reach
/// anywhere).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("a source file is readable");
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules each module refers to by `crate::…`, `super::…`, `self::…` paths or (in a
/// `mod.rs`) by `use child::…`; a path counts for the longest module it names.
fn imports(mods: &BTreeMap<Vec<String>, PathBuf>) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let resolve = |segs: &[String]| -> Option<Vec<String>> {
        (1..=segs.len())
            .rev()
            .map(|k| segs[..k].to_vec())
            .find(|m| mods.contains_key(m))
    };
    let mut edges = BTreeMap::new();
    for (m, path) in mods {
        let dir_module = path.ends_with("mod.rs") || path.ends_with("lib.rs");
        // The module `self::` and `super::` start from.
        let here: Vec<String> = if dir_module {
            m.clone()
        } else {
            m[..m.len() - 1].to_vec()
        };
        let text = code(path);
        let mut to = BTreeSet::new();
        for (base, start) in [("crate::", 0usize), ("super::", 1), ("self::", 2)] {
            let mut from = 0;
            while let Some(k) = text[from..].find(base) {
                let at = from + k;
                from = at + base.len();
                let before = text[..at].chars().next_back();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let path: Vec<String> = text[from..]
                    .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .next()
                    .unwrap_or("")
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect();
                let mut segs = match start {
                    0 => Vec::new(),
                    1 => here[..here.len().saturating_sub(1)].to_vec(),
                    _ => here.clone(),
                };
                segs.extend(path);
                if let Some(t) = resolve(&segs) {
                    to.insert(t);
                }
            }
        }
        if dir_module {
            for line in text.lines() {
                let l = line.trim_start().trim_start_matches("pub ").trim_start();
                if let Some(rest) = l.strip_prefix("use ") {
                    let first = rest.split("::").next().unwrap_or("");
                    let mut child = m.clone();
                    child.push(first.to_string());
                    if mods.contains_key(&child) {
                        to.insert(child);
                    }
                }
            }
        }
        to.remove(m);
        to.retain(|t| !t.is_empty());
        edges.insert(m.clone(), to);
    }
    edges
}

/// A cycle through `start`, if there is one (depth-first search).
fn cycle_through(
    start: &Vec<String>,
    edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
) -> Option<Vec<Vec<String>>> {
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

#[test]
fn no_import_cycles() {
    let mods = modules();
    assert!(mods.len() > 40, "found the source files ({})", mods.len());
    let edges = imports(&mods);
    // The checker sees real imports: the run layer uses the plan, the report the manifest.
    let has = |a: &str, b: &str| {
        let k = |s: &str| s.split("::").map(str::to_string).collect::<Vec<_>>();
        edges[&k(a)].contains(&k(b))
    };
    assert!(has("run::stages", "run::plan") && has("report::load", "run::manifest"));
    let cycles: Vec<String> = mods
        .keys()
        .filter_map(|m| cycle_through(m, &edges))
        .map(|c| {
            c.iter()
                .map(|m| m.join("::"))
                .collect::<Vec<_>>()
                .join(" → ")
        })
        .collect();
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
