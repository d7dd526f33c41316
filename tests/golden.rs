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

fn json_of(example: &str) -> serde_json::Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (stdout, stderr, code) = run(root, &["run", example, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn val_examples_reproduce_the_thesis() {
    // Thesis section 6.4 (within the rounding of its tables: a 0.3 km, costs 5 %).
    let j = json_of("examples/base_case.relay");
    let final_a = [8946.37, 12238.94, 17718.43, 27829.61, 49657.04];
    for (s, want) in final_a.iter().enumerate() {
        let got = j["stations"][s]["final"]["a_km"].as_f64().unwrap();
        assert!((got - want).abs() < 0.3, "S{}: {got} vs {want}", s + 1);
    }
    let e = j["costs"]["energy_km2_s2"].as_f64().unwrap();
    assert!((e - 7.2202e-4).abs() < 0.05 * 7.2202e-4, "{e}");
    assert_eq!(j["events"].as_array().unwrap().len(), 16);
    // Appendix, figure .3.
    let j = json_of("examples/appendix.relay");
    for (k, want) in [27011.75, 35576.56, 35460.77, 44818.40].iter().enumerate() {
        let got = j["events"][k]["a_plus_km"].as_f64().unwrap();
        assert!((got - want).abs() < 0.3, "event {}: {got} vs {want}", k + 1);
    }
    // Section 5.3, figure 5.11.
    let j = json_of("examples/coupled.relay");
    assert!((j["events"][0]["a_plus_km"].as_f64().unwrap() - 17883.58).abs() < 0.3);
    // Spacing: Tables 4 and 6 (the thesis rounds to whole km).
    for (ex, radii) in [
        (
            "examples/spacing_energy.relay",
            [8946.5, 11184.0, 14914.0, 22376.0, 44783.0],
        ),
        (
            "examples/spacing_dv.relay",
            [8946.5, 12239.0, 17719.0, 27828.0, 49653.0],
        ),
    ] {
        let j = json_of(ex);
        for (s, want) in radii.iter().enumerate() {
            let got = j["stations"][s]["initial"]["a_km"].as_f64().unwrap();
            assert!((got - want).abs() < 1.0, "{ex} S{}: {got} vs {want}", s + 1);
        }
    }
    // Estimator 3 -> 5: Hohmann tofs of Table 2 (27618 s, 40263 s).
    let j = json_of("examples/estimator.relay");
    let t: Vec<f64> = j["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["time_s"].as_f64().unwrap())
        .collect();
    assert!(
        (t[1] - t[0] - 27618.0).abs() < 1.0 && (t[3] - t[2] - 40263.0).abs() < 1.0,
        "{t:?}"
    );
    // Four payloads: mission times 94.2 h and 69.2 h.
    for (ex, hours) in [
        ("examples/four_payload_staggered.relay", 94.2),
        ("examples/four_payload_simultaneous.relay", 69.2),
    ] {
        let t = json_of(ex)["mission_time_s"].as_f64().unwrap() / 3600.0;
        assert!((t - hours).abs() < 0.1, "{ex}: {t} h");
    }
}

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
