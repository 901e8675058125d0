//! The module layers of `cas-solver` and of `cas-experiment`'s runner (docs/ARCHITECTURE.md,
//! "Inside cas-solver", "Inside cas-experiment"): every `crate::`/`super::`/`self::` path in
//! their non-test sources points to a module of the same layer or one below, and the module
//! import graph has no cycle; no other crate has an import cycle between its modules either.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// cas-solver's layers, bottom to top, with the top-level modules in each.
const SOLVER_LAYERS: &[(&str, &[&str])] = &[
    ("vocabulary", &["config", "solution"]),
    ("kernel", &["kernel", "lu"]),
    ("model", &["model"]),
    ("reduction", &["reduction"]),
    ("methods", &["methods"]),
    ("solve", &["cache", "solve"]),
    ("envelope", &["envelope"]),
    ("entry", &["entry"]),
];

/// The modules of `cas-experiment`'s `run`, bottom to top; `run` itself (its `mod.rs`, the
/// orchestration) is above them all.
const RUN_LAYERS: &[(&str, &[&str])] = &[
    ("vocabulary", &["options", "timings", "seeds"]),
    ("records", &["manifest"]),
    ("judge", &["judge"]),
    ("rows", &["rows"]),
    ("trial", &["trial"]),
    ("prepare", &["prepare"]),
];

/// A module by its path below the crate root (`["methods", "interval"]`); `[]` is the root.
type Module = Vec<String>;

/// The sources of a crate: module path → code, test code and comments removed.
struct Crate {
    files: BTreeMap<Module, String>,
    /// Items the root re-exports (`pub use a::b::{X, Y}`): name → the module they come from.
    reexports: BTreeMap<String, Module>,
}

/// `code` without `//` comments, with string literals blanked, and without a trailing
/// `#[cfg(test)] mod …` (inline test modules come last in this workspace).
fn strip(code: &str) -> String {
    let mut out = String::new();
    let mut lines = code.lines().peekable();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]"
            && lines
                .peek()
                .is_some_and(|next| next.trim_start().starts_with("mod "))
        {
            break;
        }
        let mut in_str = false;
        let mut escaped = false;
        let mut prev = ' ';
        for c in line.chars() {
            if in_str {
                if escaped {
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == '"' {
                    in_str = false;
                }
                out.push(if in_str { ' ' } else { c });
                prev = c;
                continue;
            } else if c == '"' {
                in_str = true;
            } else if c == '/' && prev == '/' {
                out.pop();
                break;
            }
            out.push(c);
            prev = c;
        }
        out.push('\n');
    }
    out
}

/// The identifiers of a path tree starting at `s` (just after `crate::` and the like):
/// `a::b::{c, d::{e, self}}` gives `[a, b, c]`, `[a, b, d, e]`, `[a, b, d, self]`.
fn path_tree(s: &str) -> (Vec<Vec<String>>, usize) {
    let b = s.as_bytes();
    let mut i = 0;
    let mut prefix: Vec<String> = Vec::new();
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < b.len() && b[i] == b'{' {
            i += 1;
            let mut all = Vec::new();
            loop {
                let (subs, used) = path_tree(&s[i..]);
                i += used;
                for sub in subs {
                    let mut p = prefix.clone();
                    p.extend(sub);
                    all.push(p);
                }
                while i < b.len() && (b[i].is_ascii_whitespace() || b[i] == b',') {
                    i += 1;
                }
                if i >= b.len() || b[i] == b'}' {
                    return (all, i + 1);
                }
            }
        }
        let start = i;
        while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
            i += 1;
        }
        if start < i {
            prefix.push(s[start..i].to_string());
        }
        if s[i..].starts_with("::") {
            i += 2;
        } else {
            return (vec![prefix], i);
        }
    }
}

/// Every path in `code` that starts with `crate::`, `super::` or `self::`, with its start
/// keyword(s) as segments (`["super", "super", "x"]`).
fn paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    for kw in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(kw) {
            let at = from + k;
            from = at + kw.len();
            let word_start = at == 0 || !(b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_');
            // `super::super::x` and `a::self::` are parsed from their first keyword.
            let chained = at >= 2 && &code[at - 2..at] == "::";
            if !word_start || chained {
                continue;
            }
            let (tree, _) = path_tree(&code[from..]);
            for p in tree {
                let mut full = vec![kw.trim_end_matches(':').to_string()];
                full.extend(p);
                out.push(full);
            }
        }
    }
    out
}

impl Crate {
    fn from_sources(sources: BTreeMap<Module, String>) -> Crate {
        let mut reexports = BTreeMap::new();
        let root = sources.get(&Vec::new()).cloned().unwrap_or_default();
        for stmt in root.split(';') {
            let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
                continue;
            };
            for p in path_tree(rest).0 {
                if let Some((name, module)) = p.split_last() {
                    reexports.insert(name.clone(), module.to_vec());
                }
            }
        }
        Crate {
            files: sources,
            reexports,
        }
    }

    fn read(src: &Path) -> Crate {
        let mut sources = BTreeMap::new();
        let mut stack = vec![src.to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                if path.extension().is_none_or(|e| e != "rs")
                    || path.file_name().is_some_and(|n| n == "tests.rs")
                {
                    continue;
                }
                let rel = path.strip_prefix(src).unwrap().with_extension("");
                let module: Module = rel
                    .iter()
                    .map(|c| c.to_string_lossy().into_owned())
                    .filter(|c| c != "lib" && c != "mod")
                    .collect();
                sources.insert(module, strip(&fs::read_to_string(&path).unwrap()));
            }
        }
        Crate::from_sources(sources)
    }

    /// The module a path from `from` names: the deepest module file along it, or for an item
    /// of the root, the module it is re-exported from. `None` if it resolves to nothing.
    fn resolve(&self, from: &Module, path: &[String]) -> Option<Module> {
        let mut base: Module = Vec::new();
        let mut rest = path;
        match path.first().map(String::as_str) {
            Some("crate") => rest = &path[1..],
            Some("self") => {
                base = from.clone();
                rest = &path[1..];
            }
            Some("super") => {
                base = from.clone();
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop();
                    rest = &rest[1..];
                }
            }
            _ => return None,
        }
        for seg in rest {
            let mut next = base.clone();
            next.push(seg.clone());
            if self.files.contains_key(&next) {
                base = next;
            } else {
                break;
            }
        }
        if base.is_empty() {
            let name = rest.first()?;
            return self
                .reexports
                .get(name)
                .map(|m| self.resolve(&Vec::new(), &[&["crate".to_string()], &m[..]].concat()))?;
        }
        Some(base)
    }

    /// The import edges between distinct modules, and the paths that resolve to nothing.
    fn edges(&self) -> (BTreeSet<(Module, Module)>, Vec<String>) {
        let mut edges = BTreeSet::new();
        let mut unresolved = Vec::new();
        for (module, code) in &self.files {
            if module.is_empty() {
                continue;
            }
            for p in paths(code) {
                match self.resolve(module, &p) {
                    Some(to) if &to != module && !to.is_empty() => {
                        edges.insert((module.clone(), to));
                    }
                    Some(_) => {}
                    None => unresolved.push(format!("{}: {}", module.join("::"), p.join("::"))),
                }
            }
        }
        (edges, unresolved)
    }
}

/// Every violation of `layers` in `krate`: modules in no layer, paths that resolve to nothing,
/// imports that point up a layer, and import cycles.
fn violations(krate: &Crate, layers: &[(&str, &[&str])]) -> Vec<String> {
    violations_below(krate, &[], layers)
}

/// [`violations`] among the modules below `prefix` (`[]`: the whole crate), layered by their
/// first component after it; `prefix` itself, if it is a module, is above every layer.
fn violations_below(krate: &Crate, prefix: &[&str], layers: &[(&str, &[&str])]) -> Vec<String> {
    let inside = |m: &Module| m.len() >= prefix.len() && m.iter().zip(prefix).all(|(a, b)| a == b);
    let layer_of = |m: &Module| {
        if m.len() == prefix.len() {
            return Some(layers.len());
        }
        layers
            .iter()
            .position(|(_, mods)| mods.contains(&m[prefix.len()].as_str()))
    };
    let mut out = Vec::new();
    for m in krate
        .files
        .keys()
        .filter(|m| m.len() > prefix.len() && inside(m))
    {
        if layer_of(m).is_none() {
            out.push(format!("module `{}` is in no layer", m.join("::")));
        }
    }
    let (edges, unresolved) = krate.edges();
    let prefix_path = prefix.join("::");
    out.extend(
        unresolved
            .into_iter()
            .filter(|u| prefix.is_empty() || u.starts_with(&format!("{prefix_path}::")))
            .map(|u| format!("unresolved path {u}")),
    );
    let edges: BTreeSet<(Module, Module)> = edges
        .into_iter()
        .filter(|(a, b)| inside(a) && inside(b))
        .collect();
    for (from, to) in &edges {
        if let (Some(a), Some(b)) = (layer_of(from), layer_of(to))
            && b > a
        {
            out.push(format!(
                "`{}` ({}) imports `{}` ({}), a layer above",
                from.join("::"),
                layers[a].0,
                to.join("::"),
                layers[b].0
            ));
        }
    }
    out.extend(cycles(edges));
    out
}

/// The edges of `edges` that lie on or between import cycles, one message each.
fn cycles(edges: BTreeSet<(Module, Module)>) -> Vec<String> {
    // Repeatedly drop edges out of modules nothing imports and into modules that import
    // nothing; what is left connects cycles.
    let mut left = edges;
    loop {
        let importers: BTreeSet<&Module> = left.iter().map(|e| &e.0).collect();
        let imported: BTreeSet<&Module> = left.iter().map(|e| &e.1).collect();
        let keep: BTreeSet<(Module, Module)> = left
            .iter()
            .filter(|e| importers.contains(&e.1) && imported.contains(&e.0))
            .cloned()
            .collect();
        if keep.len() == left.len() {
            break;
        }
        left = keep;
    }
    left.iter()
        .map(|(from, to)| {
            format!(
                "import cycle through `{}` -> `{}`",
                from.join("::"),
                to.join("::")
            )
        })
        .collect()
}

#[test]
fn modules_follow_the_declared_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/cas-solver/src");
    let krate = Crate::read(&src);
    assert!(
        krate.files.len() > 10,
        "read only {} files from {}",
        krate.files.len(),
        src.display()
    );
    let (edges, _) = krate.edges();
    assert!(edges.len() > 20, "found only {} import edges", edges.len());
    let found = violations(&krate, SOLVER_LAYERS);
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_runner_modules_follow_the_declared_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/cas-experiment/src");
    let krate = Crate::read(&src);
    let run: Vec<&Module> = krate
        .files
        .keys()
        .filter(|m| m.first().is_some_and(|s| s == "run"))
        .collect();
    assert!(run.len() > 7, "read only {} modules of run", run.len());
    let (edges, _) = krate.edges();
    let inner = edges
        .iter()
        .filter(|(a, b)| a.len() > 1 && b.len() > 1 && a[0] == "run" && b[0] == "run")
        .count();
    assert!(inner > 6, "found only {inner} import edges inside run");
    let found = violations_below(&krate, &["run"], RUN_LAYERS);
    assert!(found.is_empty(), "{found:#?}");
}

/// Every crate of the workspace: no import cycle between its modules (the paths the layer
/// checks read: `crate::`, `super::` and `self::`, outside test code).
#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates");
    let mut read = 0;
    let mut found = Vec::new();
    for entry in fs::read_dir(&crates).unwrap() {
        let dir = entry.unwrap().path();
        let src = dir.join("src");
        if !src.is_dir() {
            continue;
        }
        read += 1;
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let (edges, _) = Crate::read(&src).edges();
        found.extend(cycles(edges).into_iter().map(|c| format!("{name}: {c}")));
    }
    assert!(read > 10, "read only {read} crates in {}", crates.display());
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_layer_check_finds_upward_imports_cycles_and_strays() {
    let file = |path: &str, code: &str| {
        let module: Module = path
            .split('/')
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        (module, strip(code))
    };
    let sources: BTreeMap<Module, String> = [
        file("", "mod a;\nmod b;\npub use b::Thing;\n"),
        file(
            "a",
            "use crate::Thing; // b, a layer above\nuse crate::a::x::{self, Y};\n",
        ),
        file("a/x", "use super::y::Z;\n"),
        file("a/y", "pub(crate) fn f() { super::x::g() }\n"),
        file(
            "b",
            "pub struct Thing;\n#[cfg(test)]\nmod tests {\n    use crate::c;\n}\n",
        ),
        file(
            "c",
            "// use crate::nothing;\nconst S: &str = \"crate::c://\";\n",
        ),
    ]
    .into_iter()
    .collect();
    let krate = Crate::from_sources(sources);
    let found = violations(&krate, &[("low", &["a"]), ("high", &["b"])]);
    assert_eq!(
        found,
        vec![
            "module `c` is in no layer".to_string(),
            "`a` (low) imports `b` (high), a layer above".to_string(),
            "import cycle through `a::x` -> `a::y`".to_string(),
            "import cycle through `a::y` -> `a::x`".to_string(),
        ]
    );
    // Below a prefix: only its modules, layered by their name under it.
    let found = violations_below(&krate, &["a"], &[("low", &["y"]), ("high", &["x"])]);
    assert_eq!(
        found,
        vec![
            "`a::y` (low) imports `a::x` (high), a layer above".to_string(),
            "import cycle through `a::x` -> `a::y`".to_string(),
            "import cycle through `a::y` -> `a::x`".to_string(),
        ]
    );
}
