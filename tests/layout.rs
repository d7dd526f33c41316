//! The house's plan, held: files of a few hundred lines, a `//!` opening on every module,
//! no import circles between modules, front ends that do not import each other, and an
//! ARCHITECTURE.md whose every named file exists.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn regress_no_source_file_is_over_600_lines() {
    let mut long = Vec::new();
    for dir in ["src", "tests", "benches", "python/src"] {
        for f in rust_files(&root().join(dir)) {
            let n = std::fs::read_to_string(&f).unwrap().lines().count();
            if n > 600 {
                long.push(format!("{} ({n} lines)", f.display()));
            }
        }
    }
    assert!(long.is_empty(), "split these files: {long:#?}");
}

#[test]
fn regress_every_module_opens_with_what_it_is() {
    for f in rust_files(&root().join("src")) {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            text.starts_with("//! "),
            "{} has no `//!` opening",
            f.display()
        );
    }
}

/// The module a file of `src/` is: `engine/solution.rs` is `["engine", "solution"]`.
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root().join("src")).unwrap();
    let mut parts: Vec<String> = rel
        .with_extension("")
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The paths a file's code names (`crate::a::b`, `super::c`), comments and unit tests
/// left out, resolved against `module`.
fn references(text: &str, module: &[String]) -> Vec<Vec<String>> {
    let code: String = text
        .split("#[cfg(test)]\nmod")
        .next()
        .unwrap_or("")
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(start) {
            let at = from + i;
            from = at + start.len();
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
                continue;
            }
            let path: String = code[at..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let mut parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
            let mut base: Vec<String> = if parts[0] == "crate" {
                Vec::new()
            } else {
                module[..module.len().saturating_sub(1)].to_vec()
            };
            parts.remove(0);
            while parts.first() == Some(&"super") {
                base.pop();
                parts.remove(0);
            }
            base.extend(parts.iter().map(|p| p.to_string()));
            out.push(base);
        }
    }
    out
}

/// Module-to-module imports, each lifted to the two siblings under their closest common
/// parent (a module and its own submodules may use each other).
fn sibling_edges() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files = rust_files(&root().join("src"));
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f)).collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for f in &files {
        let m = module_of(f);
        let text = std::fs::read_to_string(f).unwrap();
        for path in references(&text, &m) {
            let Some(t) = (0..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p))
            else {
                continue;
            };
            let common = m.iter().zip(&t).take_while(|(a, b)| a == b).count();
            if common == m.len() || common == t.len() {
                continue;
            }
            edges
                .entry(m[..=common].to_vec())
                .or_default()
                .insert(t[..=common].to_vec());
        }
    }
    edges
}

#[test]
fn regress_no_import_circles() {
    let edges = sibling_edges();
    // A circle exists when a module reaches itself: search from each.
    let mut circles = Vec::new();
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut todo: Vec<(Vec<String>, Vec<Vec<String>>)> = vec![(start.clone(), vec![])];
        while let Some((m, trail)) = todo.pop() {
            for next in edges.get(&m).into_iter().flatten() {
                let mut t = trail.clone();
                t.push(m.clone());
                if next == start {
                    circles.push(
                        t.iter()
                            .chain(std::iter::once(start))
                            .map(|p| p.join("::"))
                            .collect::<Vec<_>>()
                            .join(" -> "),
                    );
                } else if seen.insert(next.clone()) {
                    todo.push((next.clone(), t));
                }
            }
        }
    }
    assert!(circles.is_empty(), "import circles: {circles:#?}");
}

#[test]
fn regress_no_front_end_imports_another() {
    let edges = sibling_edges();
    let fronts = ["cli", "repl", "lsp"];
    for a in fronts {
        for b in fronts {
            let (a, b) = (vec![a.to_string()], vec![b.to_string()]);
            if a != b && a.as_slice() != ["cli"] {
                assert!(
                    !edges.get(&a).is_some_and(|t| t.contains(&b)),
                    "{a:?} imports {b:?}"
                );
            }
        }
    }
    // The REPL and the server reach the engine only through the driver and `ide`.
    for front in ["repl", "lsp"] {
        let m = vec![front.to_string()];
        for inner in [
            "engine", "astro", "export", "optimize", "json", "report", "viz",
        ] {
            assert!(
                !edges
                    .get(&m)
                    .is_some_and(|t| t.contains(&vec![inner.to_string()])),
                "{front} reaches around the driver into {inner}"
            );
        }
    }
    // The command line starts the REPL and the server; neither knows the command line.
    for f in ["repl", "lsp", "ide", "driver"] {
        let m = vec![f.to_string()];
        assert!(
            !edges
                .get(&m)
                .is_some_and(|t| t.contains(&vec!["cli".to_string()])),
            "{f} imports cli"
        );
    }
    let python = std::fs::read_to_string(root().join("python/src/lib.rs")).unwrap();
    // The Python package reaches the house through the driver and the language's
    // diagnostics and words only.
    for other in [
        "relay::cli",
        "relay::repl",
        "relay::lang::check",
        "relay::engine",
        "relay::export",
        "relay::optimize",
        "relay::json",
    ] {
        assert!(
            !python.contains(other),
            "the Python package reaches around the driver: {other}"
        );
    }
}

#[test]
fn regress_architecture_names_files_that_exist() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut missing = Vec::new();
    for quoted in text.split('`').skip(1).step_by(2) {
        let looks_like_file = (quoted.starts_with("src/")
            || quoted.starts_with("tests/")
            || quoted.starts_with("grammar/")
            || quoted.starts_with("python/"))
            && !quoted.contains(' ');
        if looks_like_file && !root().join(quoted.trim_end_matches('/')).exists() {
            missing.push(quoted.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md names missing files: {missing:?}"
    );
}
