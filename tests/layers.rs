//! The layering of ARCHITECTURE.md, checked on the source tree: world <
//! coverage < objective < plan < setup < ffi and the CLI, with `scenario`
//! (file formats) beside them on `world` alone, and `cluster` (chapter 2:
//! image clustering of COLMAP models) on nothing but the errors (and the
//! memory budget, which every layer may use). A module may use its own
//! layer and the layers it stands on, never one above it or beside it.
//!
//! Every `use crate::X`, `crate::X::` path and `super::super::` escape to
//! the crate root in `src/` (and every `vp4d::X` in the CLI) is resolved to
//! the top-level module it names; a failure names the file, the line and
//! the two layers.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The layers and what each may use (besides itself).
const LAYERS: &[(&str, &[&str])] = &[
    ("error", &[]),
    // The memory budget stands beside the errors, below everything else.
    ("budget", &["error"]),
    ("world", &["error"]),
    ("cluster", &["error"]),
    ("scenario", &["error", "world"]),
    ("coverage", &["error", "world"]),
    ("objective", &["error", "world", "coverage"]),
    ("plan", &["error", "world", "coverage", "objective"]),
    ("setup", &["error", "world", "scenario", "coverage", "objective", "plan"]),
    ("ffi", &["error", "world", "scenario", "coverage", "objective", "plan", "setup", "cluster"]),
    ("cli", &["error", "world", "scenario", "coverage", "objective", "plan", "setup", "cluster"]),
];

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
        || LAYERS.iter().find(|(l, _)| *l == from).is_some_and(|(_, deps)| deps.contains(&to))
        // The crate root (lib.rs: VERSION) stands below everything.
        || to == "root"
        || (to == "budget" && from != "error")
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

/// Where a file's module sits: its layer and its module path below the root.
fn module_of(rel: &Path) -> Option<(String, Vec<String>)> {
    let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.first().map(String::as_str) == Some("bin") {
        return Some(("cli".into(), Vec::new()));
    }
    let mut path: Vec<String> = parts.iter().map(|p| p.trim_end_matches(".rs").to_string()).collect();
    if path.last().is_some_and(|p| p == "mod" || p == "lib") {
        path.pop();
    }
    let layer = path.first()?.clone();
    Some((layer, path))
}

/// The breaches of one file. `module` is the file's module path (empty for
/// the root), `layer` its layer; `crate_name` is how the file names the
/// library (`crate`, or `vp4d` in the CLI).
fn check(src: &str, layer: &str, module: &[String], crate_name: &str, roots: &BTreeMap<String, String>) -> Vec<Breach> {
    let t = tokens(&strip(src));
    let mut out = Vec::new();
    // Inline `mod x { ... }` blocks deepen `super`: (name, brace depth inside).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let layer_of = |name: &str| -> Option<String> {
        if LAYERS.iter().any(|(l, _)| *l == name) {
            Some(name.to_string())
        } else {
            roots.get(name).cloned().or_else(|| name.chars().next().filter(|c| c.is_uppercase()).map(|_| "root".into()))
        }
    };
    let report = |line: usize, name: &str, path: String, out: &mut Vec<Breach>| match layer_of(name) {
        Some(to) if !allowed(layer, &to) => out.push(Breach { line, from: layer.to_string(), to, path }),
        _ => {}
    };
    let mut i = 0;
    while i < t.len() {
        let (line, tok) = (&t[i].0, t[i].1.as_str());
        match tok {
            "{" => depth += 1,
            "}" => {
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
            }
            "mod" if t.get(i + 2).is_some_and(|x| x.1 == "{") => {
                inline.push((t[i + 1].1.clone(), depth + 1));
            }
            _ => {}
        }
        let root_path = if (tok == crate_name || (crate_name == "crate" && tok == "$crate"))
            && t.get(i + 1).is_some_and(|x| x.1 == "::")
            && (i == 0 || t[i - 1].1 != "::")
        {
            Some(i + 2)
        } else if tok == "super" && (i == 0 || t[i - 1].1 != "::") {
            // super::super::...: resolve against the module path.
            let mut k = i;
            let mut ups = 0;
            while t.get(k).is_some_and(|x| x.1 == "super") && t.get(k + 1).is_some_and(|x| x.1 == "::") {
                ups += 1;
                k += 2;
            }
            let here = module.len() + inline.len();
            if ups > 0 && ups == here { Some(k) } else { None }
        } else {
            None
        };
        if let Some(k) = root_path {
            let line = *line;
            match t.get(k).map(|x| x.1.as_str()) {
                Some("{") => {
                    // use crate::{a::b, c, d::{e, f}}: the first name of each top-level item.
                    let mut d = 0;
                    let mut expect = true;
                    let mut k = k + 1;
                    while k < t.len() {
                        match t[k].1.as_str() {
                            "{" => d += 1,
                            "}" if d == 0 => break,
                            "}" => d -= 1,
                            "," if d == 0 => expect = true,
                            name if expect && d == 0 => {
                                expect = false;
                                report(t[k].0, name, format!("{crate_name}::{{{name}..}}"), &mut out);
                            }
                            _ => {}
                        }
                        k += 1;
                    }
                }
                Some(name) => report(line, name, format!("{}::{name}", t[i].1), &mut out),
                None => {}
            }
        }
        i += 1;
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

#[test]
fn no_module_imports_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let roots = root_reexports(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    assert_eq!(roots.get("Scenario").map(String::as_str), Some("scenario"), "lib.rs re-exports: {roots:?}");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut failures = Vec::new();
    let mut seen = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let Some((layer, module)) = module_of(rel) else { continue };
        if rel == Path::new("lib.rs") {
            continue; // the root declares and re-exports every layer
        }
        assert!(LAYERS.iter().any(|(l, _)| *l == layer), "src/{}: not in any layer; add it to LAYERS", rel.display());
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
    for (l, _) in LAYERS {
        assert!(seen.iter().any(|s| s == l), "no source file of layer {l}: is the list stale?");
    }
    assert!(failures.is_empty(), "layering breaches:\n{}", failures.join("\n"));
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
