//! The README and the book say what relay does: the language tour runs, the REPL
//! transcript prints what it shows, the commands run as they say (a viewer-less machine
//! gives the documented clear error for the two commands that need a Rerun viewer), and
//! the tables and numbers quoted are what relay prints. (`book.rs` runs every script
//! and command of the book; these are the claims beyond running.)

use crate::builder::Relay;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The README and every page of the book, one after the other.
fn readme() -> String {
    let mut text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut stack = vec![root().join("docs/src")];
    let mut pages = Vec::new();
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                pages.push(p);
            }
        }
    }
    pages.sort();
    for p in pages {
        text.push('\n');
        text.push_str(&std::fs::read_to_string(p).unwrap());
    }
    text
}

/// The block that starts with the line `first`: an indented block of the README (without
/// its indent), or the rest of a fenced block of the book (a console line without its
/// `$ `).
fn block(text: &str, first: &str) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| {
            l.strip_prefix("    ") == Some(first)
                || l.strip_prefix("$ ") == Some(first)
                || *l == first
        })
        .unwrap_or_else(|| {
            panic!("neither the README nor the book has a block starting `{first}`")
        });
    let indented = lines[start].starts_with("    ");
    lines[start..]
        .iter()
        .take_while(|l| {
            if indented {
                l.starts_with("    ") || l.is_empty()
            } else {
                !l.starts_with("```")
            }
        })
        .map(|l| {
            let l = if indented {
                l.strip_prefix("    ").unwrap_or("")
            } else {
                l
            };
            l.strip_prefix("$ ").unwrap_or(l).to_string()
        })
        .collect()
}

/// A copy of the examples in a fresh folder, where commands may write.
fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relay_readme_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("examples")).unwrap();
    for e in std::fs::read_dir(root().join("examples")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "relay") {
            std::fs::copy(&p, d.join("examples").join(p.file_name().unwrap())).unwrap();
        }
    }
    d
}

fn relay(dir: &Path, args: &[&str], stdin: Option<&str>) -> (String, String, i32) {
    // No Rerun viewer on PATH: the commands that need one give their documented error.
    let mut r = Relay::new()
        .current_dir(dir)
        .env("PATH", "/nonexistent")
        .args(args);
    if let Some(text) = stdin {
        r = r.stdin(text.as_bytes());
    }
    let r = r.run();
    (r.stdout, r.stderr, r.code)
}

#[test]
fn regress_readme_tour_checks_and_runs() {
    let text = readme();
    let tour = block(
        &text,
        "# every form of the language (relay check accepts this file as it stands)",
    );
    let d = workdir("tour");
    std::fs::write(d.join("tour.relay"), tour.join("\n")).unwrap();
    let (out, err, code) = relay(&d, &["check", "tour.relay"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("ok:"), "{out}");
    let (out, err, code) = relay(&d, &["run", "tour.relay"], None);
    assert_eq!(code, 0, "{err}");
    for title in [
        "== impact",
        "== stations",
        "== costs",
        "== convergence",
        "== events",
    ] {
        assert!(out.contains(title), "{title} missing:\n{out}");
    }
}

#[test]
fn regress_readme_repl_transcript_prints_what_it_shows() {
    let text = readme();
    let lines = block(
        &text,
        "relay> station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }",
    );
    let mut input = String::new();
    let mut shown = Vec::new();
    for l in &lines {
        if let Some(cmd) = l.strip_prefix("relay> ") {
            // The transcript's `# ...` notes are comments for the reader.
            let cmd = match cmd.find("  #") {
                Some(k) => cmd[..k].trim_end(),
                None => cmd,
            };
            input.push_str(cmd);
            input.push('\n');
        } else if l.starts_with("=> ") {
            shown.push(l.clone());
        }
    }
    assert!(shown.len() >= 2, "{lines:?}");
    let d = workdir("repl");
    let (out, err, code) = relay(&d, &[], Some(&input));
    assert_eq!(code, 0, "{err}");
    for s in &shown {
        assert!(
            out.lines().any(|l| l == s),
            "the README shows `{s}`, the REPL printed:\n{out}"
        );
    }
    assert!(
        out.contains("station S1") && out.contains("== costs"),
        "{out}"
    );
    assert!(d.join("mission.relay").exists());
}

#[test]
fn regress_readme_commands_run_as_documented() {
    let text = readme();
    // The concrete commands, as written (`cargo run --release --` is the binary).
    let two = block(
        &text,
        "cargo run --release -- run examples/coupled.relay     # run an example (thesis section 5.3)",
    );
    assert!(two[0].starts_with("cargo run --release -- run examples/coupled.relay"));
    let d = workdir("commands");
    let ok = |args: &[&str]| {
        let (out, err, code) = relay(&d, args, None);
        assert_eq!(code, 0, "relay {args:?}: {err}");
        out
    };
    assert!(ok(&["run", "examples/coupled.relay"]).contains("== convergence"));
    assert!(text.contains("$ relay plot examples/base_case.relay --out plots\n"));
    assert!(ok(&["plot", "examples/base_case.relay", "--out", "plots"]).contains("trajectory.svg"));
    for f in ["trajectory.svg", "vrel.svg", "station_S1.svg"] {
        assert!(d.join("plots").join(f).exists(), "{f}");
    }
    if cfg!(feature = "rerun") {
        assert!(text.contains("relay run examples/coupled.relay --rrd coupled.rrd"));
        ok(&["run", "examples/coupled.relay", "--rrd", "coupled.rrd"]);
        assert!(std::fs::metadata(d.join("coupled.rrd")).unwrap().len() > 1000);
        // Without a viewer (none on PATH here, none listening), both live sinks fail
        // clearly with exit 1 rather than hang.
        let (_, err, code) = relay(&d, &["run", "examples/coupled.relay", "--spawn"], None);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("rerun"), "{err}");
    }
    // The sweep line with each `--vary`, then sharded and merged.
    assert!(text.contains("relay sweep examples/estimator.relay --op P:1 --vary arc|tof|both --from 0.5 --to 1.5 --step 0.05 [--csv F.csv] [--shard K/N]"));
    for vary in ["arc", "tof", "both"] {
        let out = ok(&[
            "sweep",
            "examples/estimator.relay",
            "--op",
            "P:1",
            "--vary",
            vary,
            "--from",
            "0.5",
            "--to",
            "1.5",
            "--step",
            "0.05",
        ]);
        assert_eq!(out.lines().count(), 2 + 21, "{out}");
    }
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let csv = format!("shard{k}.csv");
        ok(&[
            "sweep",
            "examples/estimator.relay",
            "--op",
            "P:1",
            "--vary",
            "arc",
            "--csv",
            &csv,
            "--shard",
            &shard,
        ]);
    }
    ok(&[
        "sweep",
        "examples/estimator.relay",
        "--op",
        "P:1",
        "--vary",
        "arc",
        "--csv",
        "whole.csv",
    ]);
    ok(&["merge", "shard1.csv", "shard2.csv", "--out", "all.csv"]);
    assert_eq!(
        std::fs::read_to_string(d.join("all.csv")).unwrap(),
        std::fs::read_to_string(d.join("whole.csv")).unwrap()
    );
    // The synopsis, one instance of each line.
    let synopsis = block(
        &text,
        "relay [repl]                     the interactive session",
    );
    assert!(
        synopsis
            .iter()
            .any(|l| l.starts_with("relay import STATIONS.txt"))
    );
    std::fs::copy(
        root().join("examples/base_case.relay"),
        d.join("base.relay"),
    )
    .unwrap();
    ok(&["run", "base.relay", "--json"]);
    assert!(ok(&["check", "base.relay"]).starts_with("ok:"));
    ok(&["run", "base.relay", "--out", "opt.relay"]);
    assert!(ok(&["check", "opt.relay"]).starts_with("ok:"));
    let legacy = root().join("tests/legacy");
    let script = ok(&[
        "import",
        legacy.join("RelayStationsInput.txt").to_str().unwrap(),
        legacy.join("MissionInputFile.txt").to_str().unwrap(),
    ]);
    std::fs::write(d.join("imported.relay"), script).unwrap();
    ok(&["run", "imported.relay"]);
    assert!(ok(&["--version"]).starts_with("relay "));
    assert!(ok(&["--help"]).contains("Usage"));
    let (_, _, code) = relay(&d, &["run"], None);
    assert_eq!(code, 2, "usage errors exit 2");
    let (_, _, code) = relay(&d, &["check", "no_such.relay"], None);
    assert_eq!(code, 1, "a failed run exits 1");
}

#[test]
fn regress_readme_drift_table_is_what_relay_prints() {
    let text = readme();
    let shown = block(
        &text,
        "payload  op  transfer  departure [s]   tof [s]  drift [km]",
    );
    let shown: Vec<&str> = shown
        .iter()
        .map(String::as_str)
        .filter(|l| !l.is_empty())
        .collect();
    let d = workdir("drift");
    let base = std::fs::read_to_string(d.join("examples/base_case.relay")).unwrap();
    let script = base.replace("report impact, stations, costs", "report drift");
    std::fs::write(d.join("examples/drift.relay"), script).unwrap();
    let (out, err, code) = relay(&d, &["run", "examples/drift.relay"], None);
    assert_eq!(code, 0, "{err}");
    let printed: Vec<&str> = out.lines().skip(1).filter(|l| !l.is_empty()).collect();
    assert_eq!(printed, shown);
    let (out, err, code) = relay(&d, &["run", "examples/base_case_j2.relay"], None);
    assert_eq!(code, 0, "{err}");
    // Every catch within the 1 mm coupling tolerance.
    let miss_km: f64 = out
        .split("max miss: ")
        .nth(1)
        .and_then(|rest| rest.split(" km").next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no max miss in {out}"));
    assert!(miss_km <= 1e-6, "{out}");
    assert!(out.contains("energy [km2/s2]   7.09066e-4"), "{out}");
}

#[test]
fn regress_readme_campaign_numbers_are_what_relay_prints() {
    let text = readme();
    let d = workdir("campaign");
    let (out, err, code) = relay(&d, &["run", "examples/campaign.relay"], None);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("908 maintenance burns: 3596.647 m/s, 121.0296 kg of propellant"),
        "{out}"
    );
    assert!(out.contains("payloads, own engines   702.2452      300         4937.465"));
    assert!(out.contains("40.8 times the network's propellant"), "{out}");
    let energy: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("energy [km2/s2]"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap();
    assert!(energy < 1e-13, "restored to rounding: {energy}");
    for shown in [
        "908, 3.597 km/s in total",
        "121.0 kg",
        "4937.5 kg",
        "1/40.8",
    ] {
        assert!(text.contains(shown), "README: {shown}");
    }
    let never = crate::builder::without_expectations(
        &std::fs::read_to_string(d.join("examples/campaign.relay")).unwrap(),
    )
    .replace(
        "maintain { when: deviation, threshold: 5 km }",
        "maintain { when: never }",
    );
    std::fs::write(d.join("never.relay"), never).unwrap();
    let (out, _, code) = relay(&d, &["run", "never.relay"], None);
    assert_eq!(code, 0);
    assert!(out.contains("energy [km2/s2]    7.71923e-2"), "{out}");
    assert!(text.contains("7.72e-2 km^2/s^2"));
    // The long per-payload ledger is clipped, and whole with --full.
    assert!(out.contains("rows left out (`relay run --full` shows them all"));
    let (full, _, _) = relay(&d, &["run", "never.relay", "--full"], None);
    assert!(!full.contains("rows left out"));
    assert!(full.contains("D1_c50"));
}

/// The README's first mission runs and prints the tables it shows.
#[test]
fn regress_readme_first_mission_prints_what_it_shows() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let script = block(&text, "use std/earth");
    assert!(
        script.iter().any(|l| l.starts_with("eject P to S2")),
        "{script:?}"
    );
    let shown = block(&text, "== events");
    let d = workdir("first");
    std::fs::write(d.join("first.relay"), script.join("\n")).unwrap();
    let (out, err, code) = relay(&d, &["run", "first.relay"], None);
    assert_eq!(code, 0, "{err}");
    let printed: Vec<&str> = out.lines().collect();
    for s in shown.iter().filter(|s| !s.is_empty()) {
        assert!(
            printed.contains(&s.as_str()),
            "the README shows `{s}`:\n{out}"
        );
    }
    assert!(shown.len() > 10);
}

#[test]
fn regress_readme_tether_network_holds_and_prints_what_it_says() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let script = block(
        &text,
        "# Two spinning tethers, one payload thrown tip to tip (tethers.relay)",
    );
    let d = workdir("tethers");
    std::fs::write(d.join("tethers.relay"), script.join("\n")).unwrap();
    let (out, err, code) = relay(&d, &["test", "tethers.relay"], None);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        text.contains("S1's arm\ntossing P at 493 m/s"),
        "the README's claim moved"
    );
    let (out, err, code) = relay(&d, &["run", "tethers.relay"], None);
    assert_eq!(code, 0, "{err}");
    let row = |what: &str| {
        out.lines()
            .find(|l| l.contains(what))
            .unwrap_or_else(|| panic!("no `{what}` in {out}"))
            .to_string()
    };
    let toss = row("toss P");
    assert!(toss.contains("493.0 ->"), "{toss}");
    // Near the top of S1's swing, the catch near the bottom of S2's, both under 3 g.
    let phase = |r: &str| {
        r.split_whitespace()
            .nth(14)
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let catch = row("catch P");
    assert!(
        (phase(&toss) - 360.0).abs() < 1.0 || phase(&toss) < 1.0,
        "{toss}"
    );
    assert!((phase(&catch) - 180.0).abs() < 2.0, "{catch}");
}
