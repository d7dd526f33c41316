//! `relay fmt`: every example and stdlib file is formatted; formatting is idempotent and
//! keeps the program's meaning (the check result is the same before and after), for
//! random and mutated scripts; `--check` and stdin work as documented.

use proptest::prelude::*;
use relay::lang::format::format;
use std::process::{Command, Stdio};

const SEEDS: &[&str] = &[
    include_str!("../examples/coupled.relay"),
    include_str!("../examples/base_case.relay"),
    include_str!("../examples/spacing_dv.relay"),
    include_str!("../examples/optimize_base_case.relay"),
    include_str!("../examples/leo_inclined_j2.relay"),
];

/// What checking a text gives, without positions: the scenario and reports, or the
/// problems' codes and messages.
fn meaning(text: &str) -> String {
    match relay::lang::check::check_text("f.relay", text, None) {
        Ok((prog, notes)) => format!(
            "ok {:?} {:?} {} {:?}",
            prog.scenario,
            prog.reports,
            prog.simulate,
            notes
                .iter()
                .map(|p| (p.code, p.message.clone()))
                .collect::<Vec<_>>()
        ),
        Err(problems) => {
            // The order of some problems follows hash maps: compare them as a set.
            // A syntax error's list of what could follow comes from the parser's attempts,
            // which blank space before a comment can change; its fault may not change.
            let mut all: Vec<String> = problems
                .iter()
                .map(|p| {
                    let m = match p.code {
                        relay::lang::code::Code::Syntax => {
                            p.message.split(": expected").next().unwrap_or("")
                        }
                        _ => p.message.as_str(),
                    };
                    format!("{:?} {m}", p.code)
                })
                .collect();
            all.sort();
            format!("err {all:?}")
        }
    }
}

fn same_meaning(text: &str) {
    let f = format(text);
    assert_eq!(format(&f), f, "not idempotent on:\n{text}");
    assert_eq!(
        meaning(text),
        meaning(&f),
        "meaning changed:\n{text}\n--- formatted\n{f}"
    );
}

#[test]
fn regress_examples_and_stdlib_are_formatted() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for dir in ["examples", "stdlib"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "relay") {
                let text = std::fs::read_to_string(&p).unwrap();
                assert_eq!(
                    format(&text),
                    text,
                    "{} is not formatted (run relay fmt)",
                    p.display()
                );
                same_meaning(&text);
            }
        }
    }
}

#[test]
fn regress_fmt_check_and_stdin() {
    let bin = env!("CARGO_BIN_EXE_relay");
    let d = std::env::temp_dir().join(format!("relay_fmt_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let messy =
        "station S1 {a:8946.5 km,mass:1 t}   # c\n\n\n\nstation S2 { a: 9000 km, mass: 1 t }\n";
    std::fs::write(d.join("m.relay"), messy).unwrap();
    let out = Command::new(bin)
        .args(["fmt", "--check", "m.relay"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("+station S1 { a: 8946.5 km, mass: 1 t }")
    );
    assert_eq!(
        std::fs::read_to_string(d.join("m.relay")).unwrap(),
        messy,
        "--check changes nothing"
    );
    let out = Command::new(bin)
        .args(["fmt", "m.relay"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(out.status.success());
    let done = std::fs::read_to_string(d.join("m.relay")).unwrap();
    assert_eq!(done, format(messy));
    let out = Command::new(bin)
        .args(["fmt", "--check", "m.relay"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let mut child = Command::new(bin)
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(messy.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(String::from_utf8(out.stdout).unwrap(), format(messy));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn regress_fmt_keeps_the_meaning_of_respaced_examples(
        seed in 0..SEEDS.len(),
        edits in prop::collection::vec((0usize..4000, prop::sample::select(vec!["", " ", "  ", "\n", "\t"])), 1..12),
    ) {
        // Blank space added or removed next to existing blank space only: the same program.
        let mut text = SEEDS[seed].to_string();
        for (at, ws) in edits {
            let at = at % (text.len() + 1);
            if !text.is_char_boundary(at) {
                continue;
            }
            let before = text[..at].chars().last();
            if before == Some(' ') && ws != "\n" {
                text.insert_str(at, ws);
            }
        }
        same_meaning(&text);
    }

    #[test]
    fn regress_fmt_keeps_the_meaning_of_mutated_text(
        seed in 0..SEEDS.len(),
        cuts in prop::collection::vec((0usize..4000, 0usize..30, "[a-z0-9 {}:,.\\-#\\[\\]=\n]{0,6}"), 1..5),
    ) {
        let mut text = SEEDS[seed].to_string();
        for (at, len, insert) in cuts {
            let at = at % (text.len() + 1);
            let end = (at + len).min(text.len());
            if text.is_char_boundary(at) && text.is_char_boundary(end) {
                text.replace_range(at..end, &insert);
            }
        }
        same_meaning(&text);
    }
}

/// `tests/format/NAME.relay` beside `NAME.formatted`; `RELAY_BLESS=1` rewrites them.
#[test]
fn regress_fmt_golden_files() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/format");
    let bless = std::env::var_os("RELAY_BLESS").is_some();
    let mut bad = Vec::new();
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        // An expected file whose input is gone is an error, not a test silently skipped.
        if p.extension().is_some_and(|x| x == "formatted") && !p.with_extension("relay").exists() {
            bad.push(format!("{}: an orphan, no .relay beside it", p.display()));
        }
        if p.extension().is_none_or(|x| x != "relay") {
            continue;
        }
        n += 1;
        let got = format(&std::fs::read_to_string(&p).unwrap());
        let want_path = p.with_extension("formatted");
        if bless {
            std::fs::write(&want_path, &got).unwrap();
        } else if std::fs::read_to_string(&want_path).ok().as_deref() != Some(got.as_str()) {
            bad.push(format!("{}:\n{got}", p.display()));
        }
        assert_eq!(format(&got), got, "{} not idempotent", p.display());
    }
    assert!(n >= 3);
    assert!(
        bad.is_empty(),
        "{} mismatches (RELAY_BLESS=1 to accept):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// A CRLF file stays CRLF: formatting a formatted CRLF file changes nothing, and
/// `--check` passes on it, rather than showing every line as changed.
#[test]
fn regress_fmt_keeps_crlf() {
    let bin = env!("CARGO_BIN_EXE_relay");
    let d = std::env::temp_dir().join(format!("relay_fmt_crlf_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let lf = format(include_str!("../examples/coupled.relay"));
    let crlf = lf.replace('\n', "\r\n");
    assert_eq!(format(&crlf), crlf, "a formatted CRLF file is unchanged");
    let messy = "station S1 {a:8946.5 km,mass:1 t}   # c\r\n\r\n\r\nstation S2 { a: 9000 km }\r\n";
    let done = format(messy);
    assert_eq!(done.matches('\n').count(), done.matches("\r\n").count());
    assert_eq!(
        done.replace("\r\n", "\n"),
        format(&messy.replace("\r\n", "\n"))
    );
    std::fs::write(d.join("w.relay"), &crlf).unwrap();
    let out = Command::new(bin)
        .args(["fmt", "--check", "w.relay"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    std::fs::write(d.join("m.relay"), messy).unwrap();
    let out = Command::new(bin)
        .args(["fmt", "m.relay"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(std::fs::read_to_string(d.join("m.relay")).unwrap(), done);
}

#[test]
fn regress_fmt_keeps_the_comparisons_of_expect_whole() {
    let text = "station S1 { a: 8000 km, mass: 1 kg }\nexpect vrel <= 0.7 km/s\nexpect cost energy>=1e-3 km^2/s^2\nexpect station S1 a = 8000 km within 1 m\n";
    same_meaning(text);
    let f = format(text);
    assert!(f.contains("expect vrel <= 0.7 km/s"), "{f}");
    assert!(!f.contains("< =") && !f.contains("> ="), "{f}");
}
