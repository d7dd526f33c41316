//! The user's book (`docs/`) is true: every script in it checks and runs, every command
//! of its console blocks runs as it shows (its shown lines in the output), its REPL
//! transcripts print what they show, and its language reference is the lexicon's
//! (`RELAY_BLESS=1` rewrites the reference). Python blocks are run by the Python tests.

use crate::builder::Relay;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fenced block of a page: its info string (`relay`, `console`, ...), the line it
/// starts on and its lines.
struct Block {
    page: String,
    line: usize,
    info: String,
    body: Vec<String>,
}

/// Every page of the book, in path order.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root().join("docs/src"), &mut out);
    out
}

/// The fenced blocks of every page.
fn blocks() -> Vec<Block> {
    let mut out = Vec::new();
    for path in pages() {
        let text = std::fs::read_to_string(&path).unwrap();
        let page = path.strip_prefix(root()).unwrap().display().to_string();
        let mut open: Option<Block> = None;
        for (n, line) in text.lines().enumerate() {
            match (line.strip_prefix("```"), open.take()) {
                (Some(_), Some(b)) => out.push(b),
                (Some(info), None) => {
                    open = Some(Block {
                        page: page.clone(),
                        line: n + 1,
                        info: info.trim().to_string(),
                        body: Vec::new(),
                    })
                }
                (None, Some(mut b)) => {
                    b.body.push(line.to_string());
                    open = Some(b);
                }
                (None, None) => {}
            }
        }
        assert!(open.is_none(), "{page}: a block is not closed");
    }
    out
}

/// A copy of the examples (and the legacy inputs) in a fresh folder, where commands may
/// write: one a page. `mission.relay`, the file the how-to pages name, is the base case.
fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "relay_book_{}_{}",
        name.replace(['/', '.'], "_"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    for folder in ["examples", "tests/legacy"] {
        std::fs::create_dir_all(d.join(folder)).unwrap();
        for e in std::fs::read_dir(root().join(folder)).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, d.join(folder).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    std::fs::copy(
        root().join("examples/base_case.relay"),
        d.join("mission.relay"),
    )
    .unwrap();
    d
}

fn relay(dir: &Path, args: &[String], stdin: Option<&str>) -> (String, String, i32) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    // No Rerun viewer on PATH: the commands that need one give their documented error.
    let mut r = Relay::new()
        .current_dir(dir)
        .env("PATH", "/nonexistent")
        .args(&args);
    if let Some(text) = stdin {
        r = r.stdin(text.as_bytes());
    }
    let r = r.run();
    (r.stdout, r.stderr, r.code)
}

/// The context a `relay,fragment` block is checked in: the base case's stations and
/// traffic, and payloads A on S1 and B on S2, so that a fragment may name S1 .. S5, U1,
/// D1, A and B. A station or payload the fragment declares replaces the context's of
/// that name, and a traffic of its own the context's traffic (and A and B).
fn fragment_context(fragment: &str) -> String {
    let base = std::fs::read_to_string(root().join("examples/base_case.relay")).unwrap();
    let declared = |l: &str| -> Option<(String, String)> {
        let mut w = l.split_whitespace();
        let (kind, name) = (w.next()?, w.next()?);
        Some((kind.to_string(), name.to_string()))
    };
    let own: Vec<(String, String)> = fragment.lines().filter_map(declared).collect();
    let has_own = |kind: &str, name: Option<&str>| {
        own.iter()
            .any(|(k, n)| k == kind && name.is_none_or(|name| n == name))
    };
    let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
    // A repeated traffic is the whole mission: no other payloads beside one.
    if !has_own("traffic", None) {
        lines.push("payload A { mass: 10 kg, at: S1 }".into());
        lines.push("payload B { mass: 10 kg, at: S2 }".into());
    }
    lines
        .into_iter()
        .filter(|l| match declared(l) {
            Some((kind, _)) if matches!(kind.as_str(), "simulate" | "report" | "expect") => false,
            Some((kind, _)) if kind == "traffic" => !has_own("traffic", None),
            Some((kind, name)) if matches!(kind.as_str(), "station" | "payload") => {
                !has_own(&kind, Some(&name))
            }
            _ => !l.starts_with("simulate"),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// What a script block asks: `relay` (a whole script: checked, and run when it solves),
/// `relay,fragment` (checked after the base case's declarations), `relay,fails` (a script
/// refused with a diagnostic); `relay,file=NAME` is also the file NAME its page's
/// commands run.
#[test]
fn regress_every_script_in_the_book_checks_and_runs() {
    let mut failures = Vec::new();
    let mut count = 0;
    for (k, b) in blocks()
        .into_iter()
        .filter(|b| b.info.starts_with("relay"))
        .enumerate()
    {
        count += 1;
        let d = workdir(&format!("script{k}"));
        let flags: Vec<&str> = b.info.split(',').skip(1).collect();
        let text = b.body.join("\n") + "\n";
        let (script, command) = if flags.contains(&"fragment") {
            (format!("{}\n{text}", fragment_context(&text)), "check")
        } else if text.lines().any(|l| l.starts_with("simulate")) {
            (text.clone(), "run")
        } else {
            (text.clone(), "check")
        };
        std::fs::write(d.join("block.relay"), &script).unwrap();
        let (_, err, code) = relay(&d, &[command.into(), "block.relay".into()], None);
        let want_fail = flags.contains(&"fails");
        if want_fail != (code != 0) || (want_fail && !err.contains("relay::")) {
            failures.push(format!(
                "{}:{} (```{}): relay {command} exited {code}\n{err}",
                b.page, b.line, b.info
            ));
        }
        let _ = std::fs::remove_dir_all(&d);
    }
    assert!(count >= 10, "{count} scripts");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The words of a command line: split at spaces, with '...' and "..." kept whole.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut started = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                started = true;
            }
            (None, c) if c.is_whitespace() => {
                if started || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                started = false;
            }
            (None, c) => {
                cur.push(c);
                started = true;
            }
        }
    }
    if started || !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The commands a console block may show that the Rust tests do not run, each with why:
/// installing and building (the README's own commands, run by CI itself), the Python
/// package (run by the Python tests), and the book's own build.
const NOT_RUN_HERE: &[&str] = &[
    "cargo test",
    "cargo bench",
    "cargo install",
    "cargo build",
    "pip",
    "python",
    "python3",
    "mdbook",
    "npm",
    "rerun",
    ".",
];

/// `$ relay ARGS` (or `$ cargo run --release -- ARGS`) lines run in a page's work folder,
/// in order; a trailing `# exits N` is the exit code it must give (else 0), and every
/// line shown below a command (but `...`) must be a line of what it printed.
#[test]
fn regress_every_command_in_the_book_runs_as_shown() {
    let mut failures = Vec::new();
    let mut ran = 0;
    let all = blocks();
    let mut pages: Vec<&str> = all.iter().map(|b| b.page.as_str()).collect();
    pages.dedup();
    for page in pages {
        let d = workdir(page);
        // A script block named `relay,file=NAME` is the page's file NAME.
        for b in all.iter().filter(|b| b.page == page) {
            if let Some(name) = b.info.split(',').find_map(|f| f.strip_prefix("file=")) {
                std::fs::write(d.join(name), b.body.join("\n") + "\n").unwrap();
            }
        }
        for b in all.iter().filter(|b| b.page == page && b.info == "console") {
            let mut lines = b.body.iter().enumerate().peekable();
            while let Some((n, line)) = lines.next() {
                let Some(command) = line.strip_prefix("$ ") else {
                    if !line.trim().is_empty() {
                        failures.push(format!(
                            "{page}:{}: output with no command before it: {line}",
                            b.line + n + 1
                        ));
                    }
                    continue;
                };
                let (command, note) = command.split_once(" #").unwrap_or((command, ""));
                let want_code: i32 = note
                    .trim()
                    .strip_prefix("exits ")
                    .and_then(|c| {
                        let digits: String = c.chars().take_while(char::is_ascii_digit).collect();
                        digits.parse().ok()
                    })
                    .unwrap_or(0);
                let mut shown = Vec::new();
                while let Some((_, next)) = lines.peek() {
                    if next.starts_with("$ ") {
                        break;
                    }
                    shown.push(lines.next().unwrap().1.clone());
                }
                let w = words(command);
                let args: Vec<String> = match w.first().map(String::as_str) {
                    Some("relay") => w[1..].to_vec(),
                    Some("cargo")
                        if w.get(1..4)
                            == Some(&["run".into(), "--release".into(), "--".into()]) =>
                    {
                        w[4..].to_vec()
                    }
                    _ if NOT_RUN_HERE.iter().any(|p| command.starts_with(p)) => continue,
                    _ => {
                        failures.push(format!(
                            "{page}:{}: `{command}` is neither relay nor named in NOT_RUN_HERE",
                            b.line + n + 1
                        ));
                        continue;
                    }
                };
                let mut args = expand_globs(&d, args);
                // `< FILE`: the file is the command's standard input.
                let stdin = match args.iter().position(|a| a == "<") {
                    Some(k) if k + 1 < args.len() => {
                        let file = args.remove(k + 1);
                        args.remove(k);
                        Some(std::fs::read_to_string(d.join(file)).unwrap_or_default())
                    }
                    _ => None,
                };
                ran += 1;
                let (out, err, code) = relay(&d, &args, stdin.as_deref());
                if code != want_code {
                    failures.push(format!(
                        "{page}:{}: `{command}` exited {code}, not {want_code}\n{err}",
                        b.line + n + 1
                    ));
                    continue;
                }
                let printed: Vec<&str> =
                    out.lines().chain(err.lines()).map(str::trim_end).collect();
                for s in shown
                    .iter()
                    .filter(|s| !s.trim().is_empty() && s.trim() != "...")
                {
                    if !printed.contains(&s.trim_end()) {
                        failures.push(format!(
                            "{page}:{}: `{command}` did not print `{s}`; it printed:\n{out}{err}",
                            b.line + n + 1
                        ));
                    }
                }
            }
        }
        let _ = std::fs::remove_dir_all(&d);
    }
    assert!(ran >= 10, "{ran} commands");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// `examples/*.relay` as a shell would expand it, in the work folder.
fn expand_globs(dir: &Path, args: Vec<String>) -> Vec<String> {
    let mut out = Vec::new();
    for a in args {
        match a.split_once('*') {
            Some((before, after)) if !a.contains('{') => {
                let (folder, prefix) = before.rsplit_once('/').unwrap_or((".", before));
                let mut found: Vec<String> = std::fs::read_dir(dir.join(folder))
                    .unwrap()
                    .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
                    .filter(|f| f.starts_with(prefix) && f.ends_with(after))
                    .map(|f| format!("{folder}/{f}"))
                    .collect();
                found.sort();
                out.extend(found);
            }
            _ => out.push(a),
        }
    }
    out
}

/// A ```repl block: the `relay> ` lines typed into a session, every `=> ` line among what
/// it printed.
#[test]
fn regress_the_books_repl_transcripts_print_what_they_show() {
    let mut seen = 0;
    for b in blocks().into_iter().filter(|b| b.info == "repl") {
        let mut input = String::new();
        let mut shown = Vec::new();
        for l in &b.body {
            if let Some(cmd) = l.strip_prefix("relay> ") {
                // A transcript's `# ...` notes are comments for the reader.
                let cmd = cmd.find("  #").map_or(cmd, |k| cmd[..k].trim_end());
                input.push_str(cmd);
                input.push('\n');
            } else if l.starts_with("=> ") {
                shown.push(l.clone());
            }
        }
        let d = workdir(&format!("repl{}", b.line));
        let (out, err, code) = relay(&d, &[], Some(&input));
        assert_eq!(code, 0, "{}:{}: {err}", b.page, b.line);
        for s in &shown {
            assert!(
                out.lines().any(|l| l == s),
                "{}:{}: the book shows `{s}`, the REPL printed:\n{out}",
                b.page,
                b.line
            );
        }
        seen += 1;
        let _ = std::fs::remove_dir_all(&d);
    }
    assert!(seen >= 1);
}

/// The committed language reference is what the lexicon writes.
#[test]
fn regress_the_books_language_reference_is_the_lexicons() {
    use relay::lang::keyword::Keyword;
    use relay::lang::keyword::reference::{REFERENCE_PATH, language_reference};
    let path = root().join(REFERENCE_PATH);
    let want = language_reference();
    if std::env::var_os("RELAY_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let got = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        got == want,
        "{REFERENCE_PATH} is not the lexicon's: run RELAY_BLESS=1 cargo test --release --test suite book::"
    );
    // Every statement, setting, report and unit is in it.
    for w in relay::lang::keyword::Statement::words()
        .into_iter()
        .chain(relay::lang::keyword::ReportKind::words())
    {
        assert!(want.contains(&format!("| `{w}` |")), "{w}");
    }
}

/// Every page is in the book's table of contents, and the README points into the book.
#[test]
fn regress_every_page_is_in_the_summary() {
    let summary = std::fs::read_to_string(root().join("docs/src/SUMMARY.md")).unwrap();
    for p in pages() {
        let rel = p.strip_prefix(root().join("docs/src")).unwrap();
        let rel = rel.display().to_string();
        if rel != "SUMMARY.md" {
            assert!(
                summary.contains(&format!("({rel})")),
                "{rel} is not in SUMMARY.md"
            );
        }
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.contains("docs/src/"),
        "the README links into the book"
    );
}
