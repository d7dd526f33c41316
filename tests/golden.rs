//! Golden tests: every `tests/missions/NAME.relay` is run with the real binary and its
//! stdout, stderr and exit code compared with `NAME.expected`. `RELAY_BLESS=1 cargo test`
//! rewrites the expected files. Also runs every example and stdlib file.

use crate::builder::Relay;
use std::path::Path;

fn run(dir: &Path, args: &[&str]) -> (String, String, i32) {
    let r = Relay::new().current_dir(dir).args(args).run();
    (r.stdout, r.stderr, r.code)
}

#[test]
fn regress_golden_missions() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/missions");
    let bless = std::env::var_os("RELAY_BLESS").is_some();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".relay"))
        .collect();
    names.sort();
    // An expected file whose mission is gone is an error, not a test silently skipped.
    let mut mismatches: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|n| Some(n.strip_suffix(".expected")?.to_string()))
        .filter(|stem| !names.contains(&format!("{stem}.relay")))
        .map(|stem| format!("{stem}.expected: an orphan, no {stem}.relay beside it (delete it or restore the mission)"))
        .collect();
    let mut failing = 0;
    let mut diagnostics = 0;
    for name in &names {
        let (stdout, stderr, code) = run(&dir, &["run", name]);
        assert!(!stderr.contains("panicked"), "{name} panicked:\n{stderr}");
        if code != 0 {
            failing += 1;
        }
        // Every diagnostic carries a help line.
        let heads = stderr
            .lines()
            .filter(|l| l.starts_with("  \u{d7}") || l.starts_with("  \u{26a0}"))
            .count();
        let helps = stderr.lines().filter(|l| l.starts_with("  help:")).count();
        assert_eq!(heads, helps, "{name}: a diagnostic without help:\n{stderr}");
        diagnostics += heads;
        // Wall time is the one thing that differs from run to run.
        let stdout: String = stdout
            .lines()
            .map(|l| {
                if l.starts_with("elapsed ") {
                    "elapsed      [wall time]\n".to_string()
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        let got = format!("{stdout}--- stderr\n{stderr}--- exit {code}\n");
        let expected_path = dir.join(name.replace(".relay", ".expected"));
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        match std::fs::read_to_string(&expected_path) {
            Ok(want) if want == got => {}
            Ok(want) => mismatches.push(format!("{name}:\n--- expected\n{want}--- got\n{got}")),
            Err(_) => mismatches.push(format!(
                "{name}: no {} (run with RELAY_BLESS=1)",
                expected_path.display()
            )),
        }
    }
    assert!(names.len() >= 30, "only {} golden missions", names.len());
    assert!(failing >= 25, "only {failing} failing scripts");
    assert!(
        diagnostics >= failing,
        "only {diagnostics} diagnostics seen"
    );
    assert!(
        mismatches.is_empty(),
        "{} mismatches:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}

#[test]
fn regress_every_example_and_stdlib_file_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for folder in ["examples", "stdlib"] {
        for entry in std::fs::read_dir(root.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "relay") {
                let (_, stderr, code) = run(root, &["run", path.to_str().unwrap()]);
                assert_eq!(code, 0, "{}: {stderr}", path.display());
                assert!(!stderr.contains("Error"), "{}: {stderr}", path.display());
            }
        }
    }
}

// The thesis's values for the examples (its tables and figures, within the tolerances of
// its rounding) are the examples' own `expect` lines, which
// `mission_tests::val_every_example_meets_the_thesis_and_the_readme` checks.

#[test]
fn regress_command_line_usage() {
    Relay::new()
        .args(&["--version"])
        .code(0)
        .stdout_has("relay ")
        .run();
    let help = Relay::new().args(&["--help"]).code(0).run();
    for cmd in ["run", "check", "import", "sweep", "fmt", "lsp"] {
        assert!(help.stdout.contains(cmd), "{}", help.stdout);
    }
    // Usage errors exit with 2, diagnostics and unreadable files with 1.
    Relay::new().args(&["frobnicate"]).code(2).run();
    Relay::new().args(&["run"]).code(2).run();
    Relay::new()
        .args(&["run", "no/such/file.relay"])
        .code(1)
        .stderr_has("cannot read")
        .run();
    Relay::new()
        .args(&["check", "examples/coupled.relay"])
        .code(0)
        .stdout("ok: 5 stations, 2 payloads, 5 operations\n")
        .run();
    // A script and the file it uses, in a folder of their own.
    let r = Relay::new()
        .script("use \"net.relay\"\npayload P { mass: 10 kg, at: S1 }\neject P to S2 hohmann\n")
        .file(
            "net.relay",
            "station S1 { a: 8000 km, mass: 1000 kg }\nstation S2 { a: 9000 km, mass: 1000 kg }\n",
        )
        .args(&["check", "mission.relay"])
        .code(0)
        .stdout("ok: 2 stations, 1 payload, 1 operation\n")
        .run();
    assert!(r.dir.join("net.relay").exists());
}

#[test]
fn regress_import_legacy_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let legacy = root.join("tests/legacy");
    let (script, stderr, code) = run(
        &legacy,
        &[
            "import",
            "TestStationsMission00.txt",
            "TestInputMission00.txt",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        script.contains("station S3 { a: 26869.5 km, u: 45 deg, mass: 990 kg }"),
        "{script}"
    );
    let tmp = std::env::temp_dir().join("relay_import_test.relay");
    std::fs::write(&tmp, &script).unwrap();
    let (stdout, stderr, code) = run(root, &["run", tmp.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // The imported file is the appendix mission: figure .3 again.
    assert!((j["events"][0]["a_plus_km"].as_f64().unwrap() - 27011.75).abs() < 0.3);
}
