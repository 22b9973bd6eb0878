//! The layering of ARCHITECTURE.md, checked on the source tree: world <
//! coverage < objective < plan < flight < export < live < ffi and the CLI,
//! with `scenario` (file formats) beside them on `world` alone, `setup` (a
//! file's planner block as plan settings) on `scenario` and `plan`, and
//! `cluster` (chapter 2: image clustering of COLMAP models) on nothing but
//! the errors (and the memory budget, which every layer may use). Inside
//! `plan` three sub-layers read upward: the search space (`plan::space`) <
//! the single-drone planners (`plan::drone`) < the fleet planners and the
//! scoring (`plan::fleet`) < the run and its settings (the files at
//! `plan/`'s top). A module may use its own layer and the layers it stands
//! on, never one above it or beside it.
//!
//! Every `use crate::X`, `crate::X::` path, `super::` path and (in the CLI)
//! `vp4d::X` in `src/` is resolved to the module it names; its layer is the
//! longest entry of [`LAYERS`] that the module path starts with. A failure
//! names the file, the line and the two layers.
//!
//! A second test finds import circles between files: file A uses a module
//! of file B and B one of A, directly or through others. A folder's
//! `mod.rs` re-exporting its children (`pub use`) is its façade, not a
//! dependency: those lines do not count.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The plan layer and its sub-layers, as the layers above it see them.
const PLAN: [&str; 4] = ["plan::space", "plan::drone", "plan::fleet", "plan"];

/// The layers and what each may use (besides itself).
fn layers() -> Vec<(&'static str, Vec<&'static str>)> {
    let below =
        |v: &[&'static str], extra: &[&'static str]| -> Vec<&'static str> { v.iter().chain(extra).copied().collect() };
    let base = ["error", "world", "coverage", "objective"];
    vec![
        ("error", vec![]),
        // The memory budget stands beside the errors, below everything else.
        ("budget", vec!["error"]),
        ("world", vec!["error"]),
        ("cluster", vec!["error"]),
        ("scenario", vec!["error", "world"]),
        ("coverage", vec!["error", "world"]),
        ("objective", vec!["error", "world", "coverage"]),
        ("plan::space", below(&base, &[])),
        ("plan::drone", below(&base, &["plan::space"])),
        ("plan::fleet", below(&base, &["plan::space", "plan::drone"])),
        ("plan", below(&base, &["plan::space", "plan::drone", "plan::fleet"])),
        ("flight", below(&base, &PLAN)),
        ("setup", below(&base, &[&PLAN[..], &["scenario"]].concat())),
        ("export", below(&base, &[&PLAN[..], &["flight"]].concat())),
        ("live", below(&base, &[&PLAN[..], &["flight", "export"]].concat())),
        ("ffi", below(&base, &[&PLAN[..], &["scenario", "flight", "export", "live", "setup", "cluster"]].concat())),
        ("cli", below(&base, &[&PLAN[..], &["scenario", "flight", "export", "live", "setup", "cluster"]].concat())),
    ]
}

/// One import of a layer a module may not use.
#[derive(Debug, PartialEq)]
struct Breach {
    line: usize,
    from: String,
    to: String,
    path: String,
}

fn allowed(from: &str, to: &str) -> bool {
    from == to
        || layers().iter().find(|(l, _)| *l == from).is_some_and(|(_, deps)| deps.contains(&to))
        // The crate root (lib.rs: VERSION) stands below everything.
        || to == "root"
        || (to == "budget" && from != "error")
}

/// The layer of a module path: the longest layer name it starts with.
fn layer_of_path(path: &[String]) -> Option<String> {
    let joined = path.join("::");
    layers()
        .iter()
        .map(|(l, _)| *l)
        .filter(|l| joined == *l || joined.starts_with(&format!("{l}::")))
        .max_by_key(|l| l.len())
        .map(str::to_string)
}

/// Blanks comments, string and char literals (keeping line breaks), so that
/// paths in docs and messages do not count.
fn strip(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || (next == Some('#') && !ident_char(b.get(i.wrapping_sub(1))))) {
            // Raw string r"..." / r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            out.extend(std::iter::repeat_n(' ', j + 1 - i));
            i = j + 1;
            while i < b.len() {
                if b[i] == '"' && (0..hashes).all(|h| b.get(i + 1 + h) == Some(&'#')) {
                    out.extend(std::iter::repeat_n(' ', 1 + hashes));
                    i += 1 + hashes;
                    break;
                }
                out.push(blank(b[i]));
                i += 1;
            }
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' && next.is_some() && b.get(i + 2) == Some(&'\'') && next != Some('\\') {
            out.push_str("   ");
            i += 3;
        } else if c == '\'' && next == Some('\\') {
            // '\n', '\'', '\u{..}'
            let mut j = i + 2;
            while j < b.len() && b[j] != '\'' {
                j += 1;
            }
            if j == i + 2 {
                j += 1;
                while j < b.len() && b[j] != '\'' {
                    j += 1;
                }
            }
            out.extend(std::iter::repeat_n(' ', j + 1 - i));
            i = j + 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_char(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// Tokens of stripped source: identifiers, `::`, and single punctuation.
fn tokens(src: &str) -> Vec<(usize, String)> {
    let b: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < b.len() {
        let c = b[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_alphanumeric() || c == '_' || (c == '$' && ident_char(b.get(i + 1))) {
            let s = i;
            i += 1;
            while ident_char(b.get(i)) {
                i += 1;
            }
            out.push((line, b[s..i].iter().collect()));
        } else if c == ':' && b.get(i + 1) == Some(&':') {
            out.push((line, "::".into()));
            i += 2;
        } else {
            out.push((line, c.to_string()));
            i += 1;
        }
    }
    out
}

/// The top-level items `lib.rs` re-exports (`pub use scenario::Scenario`):
/// name -> module.
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let t = tokens(&strip(lib));
    let mut map = BTreeMap::new();
    for w in 0..t.len() {
        if t[w].1 == "pub" && t.get(w + 1).is_some_and(|x| x.1 == "use") {
            let module = &t[w + 2].1;
            let mut k = w + 3;
            while k < t.len() && t[k].1 != ";" {
                let x = &t[k].1;
                if x.chars().next().is_some_and(|c| c.is_alphabetic()) && t[k - 1].1 != "as" {
                    map.insert(x.clone(), module.clone());
                }
                k += 1;
            }
        }
    }
    map
}

/// Where a file's module sits: its layer and its module path below the
/// root (the CLI's below `bin`, its own crate).
fn module_of(rel: &Path) -> Option<(String, Vec<String>)> {
    let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let mut path: Vec<String> = parts.iter().map(|p| p.trim_end_matches(".rs").to_string()).collect();
    if path.last().is_some_and(|p| p == "mod" || p == "lib" || p == "main") {
        path.pop();
    }
    if parts.first().map(String::as_str) == Some("bin") {
        return Some(("cli".into(), path));
    }
    let layer = layer_of_path(&path)?;
    Some((layer, path))
}

/// One path a file names: the line, the module path it resolves to (from
/// the library's root, or the CLI's own root for the CLI's `crate::`),
/// whether it is in the CLI's own crate, and whether it is a `pub use`
/// line (a re-export).
#[derive(Debug, Clone)]
struct Reference {
    line: usize,
    path: Vec<String>,
    cli_own: bool,
    reexport: bool,
    shown: String,
}

/// The paths of one file. `module` is the file's module path (empty for the
/// root); `crate_name` is how it names the library (`crate`, or `vp4d` in
/// the CLI, where `crate` is the CLI's own root, `module[..2]`).
fn references(src: &str, module: &[String], crate_name: &str, roots: &BTreeMap<String, String>) -> Vec<Reference> {
    let t = tokens(&strip(src));
    let cli = crate_name == "vp4d";
    let mut out = Vec::new();
    // Inline `mod x { ... }` blocks deepen `super`: (name, brace depth inside).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut in_pub_use = false;
    // Child modules declared here (`mod x;`): a bare `x::..` names them.
    let children: BTreeSet<&str> = (0..t.len().saturating_sub(2))
        .filter(|&i| t[i].1 == "mod" && t[i + 2].1 == ";")
        .map(|i| t[i + 1].1.as_str())
        .collect();
    // The module segments of the path at `k` (lower-case identifiers joined
    // by `::`), and each item of a `{..}` group, appended to `base`.
    fn walk(t: &[(usize, String)], mut k: usize, base: Vec<String>, found: &mut Vec<(usize, Vec<String>)>) {
        let mut path = base;
        loop {
            match t.get(k).map(|x| x.1.as_str()) {
                Some("{") => {
                    let mut d = 0;
                    let mut item_start = true;
                    let mut j = k + 1;
                    while j < t.len() {
                        match t[j].1.as_str() {
                            "{" => d += 1,
                            "}" if d == 0 => break,
                            "}" => d -= 1,
                            "," if d == 0 => item_start = true,
                            _ if item_start && d == 0 => {
                                item_start = false;
                                walk(t, j, path.clone(), found);
                            }
                            _ => {}
                        }
                        j += 1;
                    }
                    return;
                }
                Some(name)
                    if name.chars().next().is_some_and(|c| c.is_lowercase() || c == '_')
                        && name != "self"
                        && t.get(k + 1).is_some_and(|x| x.1 == "::") =>
                {
                    path.push(name.to_string());
                    k += 2;
                }
                Some(name) if name.chars().next().is_some_and(char::is_alphabetic) && name != "self" => {
                    // The last segment: a module (`use a::b;`) or an item.
                    path.push(name.to_string());
                    found.push((t[k].0, path));
                    return;
                }
                _ => {
                    found.push((t.get(k).map_or(0, |x| x.0), path));
                    return;
                }
            }
        }
    }
    let mut i = 0;
    while i < t.len() {
        let (line, tok) = (t[i].0, t[i].1.as_str());
        match tok {
            "{" => depth += 1,
            "}" => {
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
            }
            ";" => in_pub_use = false,
            "use" if i > 0 && t[i - 1].1 == "pub" => in_pub_use = true,
            "mod" if t.get(i + 2).is_some_and(|x| x.1 == "{") => {
                inline.push((t[i + 1].1.clone(), depth + 1));
            }
            _ => {}
        }
        let first = i == 0 || t[i - 1].1 != "::";
        let mut start: Option<(usize, Vec<String>, bool)> = None;
        if first && t.get(i + 1).is_some_and(|x| x.1 == "::") {
            if tok == crate_name || (!cli && tok == "$crate") {
                start = Some((i + 2, Vec::new(), false));
            } else if cli && tok == "crate" {
                start = Some((i + 2, module[..2.min(module.len())].to_vec(), true));
            } else if children.contains(tok) && inline.is_empty() {
                let mut here: Vec<String> = module.to_vec();
                here.push(tok.to_string());
                start = Some((i + 2, here, cli && module.len() >= 2));
            } else if tok == "super" || tok == "self" {
                let mut k = i;
                let mut here: Vec<String> = module.to_vec();
                here.extend(inline.iter().map(|(n, _)| n.clone()));
                if tok == "self" {
                    k += 2;
                } else {
                    while t.get(k).is_some_and(|x| x.1 == "super") && t.get(k + 1).is_some_and(|x| x.1 == "::") {
                        here.pop();
                        k += 2;
                    }
                }
                let own = cli && here.len() >= 2;
                start = Some((k, here, own));
            }
        }
        if let Some((k, base, cli_own)) = start {
            let mut found = Vec::new();
            walk(&t, k, base, &mut found);
            for (l, mut path) in found {
                // A root re-export (`crate::Scenario`) stands for its module.
                if !cli_own && path.len() == 1 {
                    if let Some(m) = roots.get(&path[0]) {
                        path = vec![m.clone(), path[0].clone()];
                    }
                }
                let shown = format!("{}::{}", tok, path.join("::"));
                out.push(Reference { line: if l == 0 { line } else { l }, path, cli_own, reexport: in_pub_use, shown });
            }
        }
        i += 1;
    }
    out
}

/// The breaches of one file, by [`references`].
fn check(src: &str, layer: &str, module: &[String], crate_name: &str, roots: &BTreeMap<String, String>) -> Vec<Breach> {
    let mut out = Vec::new();
    for r in references(src, module, crate_name, roots) {
        if r.cli_own {
            continue;
        }
        let to = match layer_of_path(&r.path) {
            Some(l) => l,
            None if r.path.first().is_some_and(|p| p.chars().next().is_some_and(char::is_uppercase)) => "root".into(),
            None => continue,
        };
        if !allowed(layer, &to) {
            out.push(Breach { line: r.line, from: layer.to_string(), to, path: r.shown });
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn source_files() -> (PathBuf, Vec<PathBuf>, BTreeMap<String, String>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let roots = root_reexports(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    (src, files, roots)
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let (src, files, roots) = source_files();
    assert_eq!(roots.get("Scenario").map(String::as_str), Some("scenario"), "lib.rs re-exports: {roots:?}");
    let mut failures = Vec::new();
    let mut seen = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        if rel == Path::new("lib.rs") {
            continue; // the root declares and re-exports every layer
        }
        let (layer, module) =
            module_of(rel).unwrap_or_else(|| panic!("src/{}: not in any layer; add it to layers()", rel.display()));
        seen.push(layer.clone());
        let crate_name = if layer == "cli" { "vp4d" } else { "crate" };
        let text = std::fs::read_to_string(f).unwrap();
        for b in check(&text, &layer, &module, crate_name, &roots) {
            failures.push(format!(
                "src/{}:{}: `{}` imports `{}` ({}), a layer it may not use",
                rel.display(),
                b.line,
                b.from,
                b.to,
                b.path
            ));
        }
    }
    for (l, _) in layers() {
        assert!(seen.iter().any(|s| s == l), "no source file of layer {l}: is the list stale?");
    }
    assert!(failures.is_empty(), "layering breaches:\n{}", failures.join("\n"));
}

/// The file a module path lives in: the longest prefix that is a file.
fn file_of(path: &[String], files: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (1..=path.len()).rev().map(|n| path[..n].to_vec()).find(|p| files.contains(p))
}

/// Every circle in the graph, each as its files in order, from its
/// smallest file name.
fn circles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // From each file, the shortest way back to it (breadth first): every
    // circle is found from each of its files, and kept once.
    let nodes: Vec<&String> = edges.keys().collect();
    let mut found = BTreeSet::new();
    for start in &nodes {
        // Shortest path from start's successors back to start (BFS).
        let mut prev: BTreeMap<String, String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::new();
        for n in &edges[*start] {
            if !prev.contains_key(n) {
                prev.insert(n.clone(), (*start).clone());
                queue.push_back(n.clone());
            }
        }
        while let Some(n) = queue.pop_front() {
            if &n == *start {
                let mut c = vec![n.clone()];
                let mut at = prev[&n].clone();
                while &at != *start {
                    c.push(at.clone());
                    at = prev[&at].clone();
                }
                c.reverse();
                let min = c.iter().enumerate().min_by_key(|(_, x)| (*x).clone()).map(|(i, _)| i).unwrap();
                c.rotate_left(min);
                found.insert(c);
                break;
            }
            for m in edges.get(&n).into_iter().flatten() {
                if !prev.contains_key(m) {
                    prev.insert(m.clone(), n.clone());
                    queue.push_back(m.clone());
                }
            }
        }
    }
    found.into_iter().collect()
}

/// The file graph of `src/`: an edge from each file to every other file
/// whose module it names, re-exports left out.
fn file_graph() -> BTreeMap<String, BTreeSet<String>> {
    let (src, files, roots) = source_files();
    let mut modules: BTreeMap<Vec<String>, String> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let (_, module) = module_of(rel).unwrap_or(("root".into(), Vec::new()));
        modules.insert(module, rel.to_string_lossy().into_owned());
    }
    let known: BTreeSet<Vec<String>> = modules.keys().cloned().collect();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let name = rel.to_string_lossy().into_owned();
        let (layer, module) = module_of(rel).unwrap_or(("root".into(), Vec::new()));
        let crate_name = if layer == "cli" { "vp4d" } else { "crate" };
        let text = std::fs::read_to_string(f).unwrap();
        let entry = edges.entry(name.clone()).or_default();
        for r in references(&text, &module, crate_name, &roots) {
            if r.reexport {
                continue;
            }
            if let Some(target) = file_of(&r.path, &known).and_then(|p| modules.get(&p))
                && *target != name
            {
                entry.insert(target.clone());
            }
        }
    }
    edges
}

#[test]
fn no_two_files_import_each_other() {
    let found = circles(&file_graph());
    let shown: Vec<String> = found.iter().map(|c| format!("src/{} -> (back)", c.join(" -> src/"))).collect();
    assert!(found.is_empty(), "import circles between files:\n{}", shown.join("\n"));
}

#[test]
fn the_circle_finder_finds_a_circle_through_three_files() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut edge = |a: &str, b: &str| {
        g.entry(a.into()).or_default().insert(b.into());
        g.entry(b.into()).or_default();
    };
    edge("a.rs", "b.rs");
    edge("b.rs", "c.rs");
    edge("c.rs", "a.rs");
    edge("c.rs", "d.rs");
    assert_eq!(circles(&g), [vec!["a.rs".to_string(), "b.rs".into(), "c.rs".into()]]);
    g.get_mut("c.rs").unwrap().remove("a.rs");
    assert!(circles(&g).is_empty());
}

fn breaches(src: &str, layer: &str, module: &[&str]) -> Vec<(usize, String, String)> {
    let mut roots = BTreeMap::new();
    roots.insert("Scenario".to_string(), "scenario".to_string());
    let module: Vec<String> = module.iter().map(|s| s.to_string()).collect();
    let name = if layer == "cli" { "vp4d" } else { "crate" };
    check(src, layer, &module, name, &roots).into_iter().map(|b| (b.line, b.from, b.to)).collect()
}

#[test]
fn the_checker_finds_every_kind_of_import_above() {
    let up = |l: usize, a: &str, b: &str| (l, a.to_string(), b.to_string());
    // The breach this test was written for, and its fix.
    assert_eq!(
        breaches("use crate::coverage::CoverageImage;\nuse crate::plan::Action;\n", "objective", &["objective"]),
        [up(2, "objective", "plan")]
    );
    assert!(
        breaches("use crate::coverage::CoverageImage;\nuse crate::world::World;\n", "objective", &["objective"])
            .is_empty()
    );
    // A path in code, a grouped import over lines, a root re-export, a macro path.
    assert_eq!(
        breaches("fn f() {\n    let s = crate::scenario::load(p);\n}\n", "plan", &["plan", "x"]),
        [up(2, "plan", "scenario")]
    );
    assert_eq!(
        breaches("use crate::{\n    world::World,\n    plan::Plan,\n};\n", "coverage", &["coverage"]),
        [up(3, "coverage", "plan")]
    );
    assert_eq!(
        breaches("let s = crate::Scenario::load(p);", "plan", &["plan", "lattice"]),
        [up(1, "plan", "scenario")]
    );
    assert_eq!(breaches("$crate::setup::plan_settings(s)", "world", &["world"]), [up(1, "world", "setup")]);
    // super::super:: escapes to the root, also from an inline test module.
    assert_eq!(
        breaches("use super::super::scenario::Scenario;", "plan", &["plan", "single"]),
        [up(1, "plan", "scenario")]
    );
    assert!(breaches("use super::cache::ViewCache;", "plan", &["plan", "single"]).is_empty());
    assert_eq!(
        breaches("mod tests {\n    use super::super::ffi;\n}\n", "objective", &["objective"]),
        [up(2, "objective", "ffi")]
    );
    assert_eq!(breaches("use super::plan::Plan;", "objective", &["objective"]), [up(1, "objective", "plan")]);
    // Beside, not below: scenario may not use coverage; plan may not use scenario.
    assert_eq!(
        breaches("use crate::coverage::View;", "scenario", &["scenario", "gp"]),
        [up(1, "scenario", "coverage")]
    );
    // Inside plan the sub-layers read upward: the search space may not use
    // a planner, a single-drone planner not the fleet, the fleet not the
    // run on top; the run may use them all.
    assert_eq!(
        breaches("use crate::plan::drone::LowLevel;", "plan::space", &["plan", "space", "cache"]),
        [up(1, "plan::space", "plan::drone")]
    );
    assert_eq!(
        breaches("use super::super::fleet::evaluate::Trajectory;", "plan::drone", &["plan", "drone", "value"]),
        [up(1, "plan::drone", "plan::fleet")]
    );
    assert_eq!(
        breaches("use crate::plan::PlanSettings;", "plan::fleet", &["plan", "fleet", "sequential"]),
        [up(1, "plan::fleet", "plan")]
    );
    assert!(
        breaches(
            "use crate::plan::space::lattice::State;\nuse super::context::Context;",
            "plan::drone",
            &["plan", "drone", "value"]
        )
        .is_empty()
    );
    assert!(breaches("use crate::plan::fleet::sequential;", "plan", &["plan", "run"]).is_empty());
    // Live use stands on flight and the formats, never the other way.
    assert_eq!(breaches("use crate::live::Replanner;", "flight", &["flight", "smooth"]), [up(1, "flight", "live")]);
    assert_eq!(
        breaches("use crate::export::plan_json::TrajectoryJson;", "flight", &["flight", "smooth"]),
        [up(1, "flight", "export")]
    );
    assert!(breaches("use crate::export::plan_json::TrajectoryJson;", "live", &["live", "simulate"]).is_empty());
    // A bare path into a child module declared in the file resolves below it.
    assert_eq!(
        breaches("mod inner;\nfn f() { inner::g(); crate::ffi::x(); }", "plan", &["plan"]),
        [up(2, "plan", "ffi")]
    );
    // The CLI names the library vp4d and may not reach into the C ABI.
    assert_eq!(breaches("use vp4d::ffi::vp4d_world;\nuse vp4d::plan::Plan;", "cli", &[]), [up(1, "cli", "ffi")]);
    // Comments and strings do not count; a nested path (`x::crate`) is not a root path.
    assert!(
        breaches(
            "// use crate::plan::Action;\n/// crate::ffi::x\nlet m = \"crate::plan::\";",
            "objective",
            &["objective"]
        )
        .is_empty()
    );
    assert!(breaches("let c = 'c'; let r = r#\"crate::plan\"#;", "world", &["world"]).is_empty());
}

#[test]
fn a_breach_message_names_file_line_and_layers() {
    // The message format of the tree test, on a synthetic breach.
    let b = &breaches("\n\nuse crate::plan::Action;", "objective", &["objective"])[0];
    let msg = format!("src/objective/mod.rs:{}: `{}` imports `{}`", b.0, b.1, b.2);
    assert_eq!(msg, "src/objective/mod.rs:3: `objective` imports `plan`");
}
