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
            || quoted.starts_with("python/")
            || quoted.starts_with("docs/"))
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

/// The functions of a rustfmt-formatted `text` with a body: name, first line (from 1) and
/// length in lines (a body closes on the first line that is its opening's indentation
/// and `}`).
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let after_vis = ["pub(crate) ", "pub(super) ", "pub "]
            .iter()
            .find_map(|v| trimmed.strip_prefix(v))
            .unwrap_or(trimmed);
        let after_kw = ["const ", "unsafe "]
            .iter()
            .find_map(|v| after_vis.strip_prefix(v))
            .unwrap_or(after_vis);
        let Some(rest) = after_kw.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // The signature ends at the line that opens the body (or ends a declaration).
        let Some(open) = (i..lines.len()).find(|&k| {
            let l = lines[k].trim_end();
            l.ends_with('{') || l.ends_with(';') || l.ends_with('}')
        }) else {
            continue;
        };
        if !lines[open].trim_end().ends_with('{') {
            continue;
        }
        let close = format!("{indent}}}");
        if let Some(end) = (open + 1..lines.len()).find(|&k| lines[k] == close) {
            out.push((name, i + 1, end - i + 1));
        }
    }
    out
}

#[test]
fn regress_functions_measure_as_written() {
    let text = "fn a() {\n    let x = 1;\n}\n\nimpl X {\n    pub(crate) fn b(\n        y: u8,\n    ) -> u8 {\n        y\n    }\n}\n";
    assert_eq!(
        functions(text),
        [("a".to_string(), 1, 3), ("b".to_string(), 6, 5)]
    );
}

#[test]
fn regress_no_engine_or_driver_function_is_over_120_lines() {
    let mut long = Vec::new();
    for dir in ["src/engine", "src/driver"] {
        for f in rust_files(&root().join(dir)) {
            let text = std::fs::read_to_string(&f).unwrap();
            for (name, line, n) in functions(&text) {
                if n > 120 {
                    long.push(format!("{}:{line} {name} ({n} lines)", f.display()));
                }
            }
        }
    }
    assert!(long.is_empty(), "split these functions: {long:#?}");
}

#[test]
fn regress_event_kinds_are_matched_only_where_they_must_be() {
    // The engine's walks (the solver, the linear analysis, the Monte Carlo) go through
    // `walk::Step`: an event's kind is matched where the graph is built, where a step is
    // made of an event, and where a solved event's record or a report reads it.
    let allowed = [
        "plan.rs",
        "walk.rs",
        "solve/mod.rs",
        "solve/records.rs",
        "drift.rs",
        "vrel.rs",
    ];
    let mut found = Vec::new();
    for f in rust_files(&root().join("src/engine")) {
        let text = std::fs::read_to_string(&f).unwrap();
        let rel = f.strip_prefix(root().join("src/engine")).unwrap();
        let name = rel.to_string_lossy().into_owned();
        if (text.contains("EventKind::Ejection") || text.contains("EventKind::Attachment"))
            && !allowed.contains(&name.as_str())
        {
            found.push(name.clone());
        }
        // The momentum of a throw or a catch is exchanged in one place.
        if name != "exchange.rs"
            && text.lines().any(|l| {
                let l = l.trim_start();
                !l.starts_with("//") && l.contains("mass_after_kg") && l.contains('/')
            })
        {
            found.push(format!("{name} (divides by a station's mass after)"));
        }
    }
    assert!(
        found.is_empty(),
        "match kinds through walk::Step, exchange through exchange::Exchange: {found:#?}"
    );
}

#[test]
fn regress_every_public_module_says_what_it_is() {
    let mut bare = Vec::new();
    for f in rust_files(&root().join("src")) {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let public = l.starts_with("pub mod ") || l.starts_with("pub(crate) mod ");
            // Its doc line, above any attributes.
            let above = lines[..i]
                .iter()
                .rev()
                .find(|p| !p.starts_with("#["))
                .copied()
                .unwrap_or("");
            if public && l.ends_with(';') && !above.starts_with("///") {
                bare.push(format!("{}: {l}", f.display()));
            }
        }
    }
    assert!(bare.is_empty(), "give these a `///` line: {bare:#?}");
}
