//! The REPL: session logic without a terminal, piped stdin, and the real binary driven
//! through a pseudo-terminal.

use relay::astro::{MU_EARTH_THESIS_KM3_S2 as MU, hohmann_tof_s};
use relay::repl::Session;
use std::process::{Command, Stdio};

fn session() -> Session {
    Session::new(false, 100)
}

fn feed(s: &mut Session, lines: &[&str]) {
    for l in lines {
        let r = s.handle(l);
        assert!(!r.failed, "{l}: {}", r.err);
    }
}

const NET: &[&str] = &[
    "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }",
    "station S2 { a: 17913 km, u: 45 deg, mass: 990 kg }",
    "payload A { mass: 10 kg, at: S1 }",
];

#[test]
fn regress_statements_accumulate_and_errors_leave_the_session_unchanged() {
    let mut s = session();
    feed(&mut s, NET);
    let before = s.program_text();
    let r = s.handle("eject A to S9 after 10 s tof 100 s");
    assert!(
        r.failed && r.err.contains("unknown station `S9`") && r.err.contains("defined: S1, S2"),
        "{}",
        r.err
    );
    assert_eq!(s.program_text(), before);
    // Several problems in one input are all reported, and nothing of it is kept.
    let r = s.handle("station S3 { a: 5 kms, mas: 3 kg }");
    assert!(
        r.err.contains("unknown unit") && r.err.contains("unknown station field"),
        "{}",
        r.err
    );
    assert_eq!(s.program_text(), before);
    feed(&mut s, &["eject A to S2 after 2500 s tof 20000 s"]);
    assert_eq!(s.program_text().lines().count(), 4);
    assert!(s.handle(":undo").out.contains("undone"));
    assert_eq!(s.program_text(), before);
    assert!(s.handle(":reset").out.contains("cleared"));
    assert_eq!(s.program_text(), "");
    assert!(s.handle(":undo").failed);
}

#[test]
fn val_expressions_and_helpers_echo_independent_values() {
    let mut s = session();
    feed(&mut s, NET);
    assert_eq!(s.handle("5 km / 2 s").out, "=> 2.5 km/s\n");
    assert_eq!(s.handle("1 h + 30 min").out, "=> 5400 s\n");
    assert_eq!(s.handle("90 deg").out, "=> 90 deg\n");
    feed(&mut s, &["let r = 8946.5 km"]);
    assert_eq!(s.handle("2 * r").out, "=> 17893 km\n");
    assert!(s.handle("5 km + 2 s").failed);
    // Hohmann tof pi sqrt(((a1 + a2)/2)^3 / mu) and period 2 pi sqrt(a^3 / mu).
    let tof = hohmann_tof_s(8946.5, 17913.0, MU);
    let out = s.handle("hohmann S1 S2").out;
    assert!(out.contains(&format!("tof {:.2} s", tof)), "{out} vs {tof}");
    let period = std::f64::consts::TAU * (17913.0f64.powi(3) / MU).sqrt();
    assert_eq!(s.handle("period S2").out, format!("=> {:.1} s\n", period));
    assert!(s.handle("hohmann S1 S7").failed);
}

#[test]
fn regress_names_show_what_they_are() {
    let mut s = session();
    feed(&mut s, NET);
    feed(
        &mut s,
        &[
            "eject A to S2 after 2500 s tof 20000 s",
            "eject A to S1 hohmann",
        ],
    );
    let st = s.handle("S1").out;
    assert!(
        st.contains("a = 8946.5 km")
            && st.contains("payloads at t = 0: A")
            && st.contains("1000 kg with payloads"),
        "{st}"
    );
    let p = s.handle(":show A").out;
    assert!(
        p.contains("1. S1 -> S2 after 2500 s tof 20000 s")
            && p.contains("2. S2 -> S1 after hohmann tof hohmann"),
        "{p}"
    );
    assert!(s.handle(":show Z").failed);
    assert_eq!(s.names(), vec!["A", "S1", "S2"]);
}

#[test]
fn regress_simulate_report_graph_json_save_load() {
    let dir = std::env::temp_dir().join(format!("relay_repl_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = session();
    feed(&mut s, NET);
    feed(
        &mut s,
        &[
            "payload B { mass: 100 kg, at: S2 }",
            "eject A to S2 after 100 s tof 20000 s",
            "eject B to S1 after 1000 s tof 20000 s",
        ],
    );
    let r = s.handle("simulate");
    assert!(r.out.contains("solved: 4 events"), "{}", r.out);
    assert!(s.handle("report costs").out.starts_with("== costs"));
    assert!(s.handle("report nonsense").failed);
    let g = s.handle(":graph").out;
    assert!(g.contains("1 cyclic") && g.contains("cycle: events"), "{g}");
    let j: serde_json::Value = serde_json::from_str(&s.handle(":json").out).unwrap();
    assert_eq!(j["events"].as_array().unwrap().len(), 4);
    // simulate and report are not part of the program, but `:save` writes them after it,
    // so the file reproduces the session.
    assert_eq!(s.program_text().lines().count(), 6);
    let file = dir.join("saved.relay");
    assert!(
        s.handle(&format!(":save {}", file.display()))
            .out
            .contains("saved 9 lines")
    );
    let saved = std::fs::read_to_string(&file).unwrap();
    assert_eq!(
        saved,
        format!("{}\nsimulate\nreport costs\n", s.program_text())
    );
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(["run", &file.display().to_string()])
        .output()
        .unwrap();
    let shown = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success() && shown.contains("== costs"),
        "{shown}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut t = session();
    assert!(
        t.handle(&format!(":load {}", file.display()))
            .out
            .contains("loaded")
    );
    assert_eq!(t.program_text(), saved);
    // A session that loaded a file running its own reports adds none of them again.
    assert!(!t.handle("report costs").failed);
    assert_eq!(t.saved_text(), saved);
    // Loading it twice clashes with itself: rejected, session unchanged.
    assert!(
        t.handle(&format!(":load {}", file.display()))
            .err
            .contains("already defined")
    );
    assert_eq!(t.program_text(), saved);
    assert!(t.handle(":load /no/such/file.relay").failed);
    assert!(t.handle(":frob").err.contains("unknown command"));
    assert!(t.handle(":quit").quit);
}

#[test]
fn regress_piped_stdin_runs_without_prompts() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_relay"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let script = "station S1 { a: 8946.5 km, u: 45 deg,\n  mass: 990 kg }\nstation S2 { a: 17913 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\nreport events\n";
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("== events"), "{stdout}");
    assert!(
        !stdout.contains("relay>") && !stdout.contains('\u{1b}'),
        "{stdout}"
    );
}

/// Types one input and waits for what it should print and for the next prompt (rustyline
/// re-enables bracketed paste, ESC [?2004h, when it starts reading a line; input typed
/// before that is dropped, so each step waits for it).
fn step(p: &mut rexpect::session::PtySession, text: &str, expect: Option<&str>) {
    p.send_line(text).unwrap();
    if let Some(e) = expect {
        p.exp_string(e)
            .unwrap_or_else(|err| panic!("after `{text}`: {err}"));
    }
    p.exp_string("\u{1b}[?2004h")
        .unwrap_or_else(|err| panic!("no prompt after `{text}`: {err}"));
}

#[test]
fn regress_terminal_session_end_to_end() {
    let dir = std::env::temp_dir().join(format!("relay_pty_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_relay"));
    cmd.env("XDG_STATE_HOME", &dir)
        .env("NO_COLOR", "1")
        .env("TERM", "xterm")
        .current_dir(&dir);
    let mut p = rexpect::session::spawn_command(cmd, Some(10_000)).unwrap();
    p.exp_string("\u{1b}[?2004h").unwrap();
    // A block left open continues on the next line.
    p.send_line("station S1 { a: 8946.5 km, u: 45 deg,")
        .unwrap();
    step(&mut p, "  mass: 990 kg }", None);
    step(&mut p, ":show S1", Some("period = 8421.53 s"));
    step(
        &mut p,
        "station S2 { a: 17913 km, u: 45 deg, mass: 1000 kg }",
        None,
    );
    step(&mut p, "payload A { mass: 10 kg, at: S1 }", None);
    // The mistake: a unit that does not exist.
    step(
        &mut p,
        "eject A to S2 after 1000 sec tof 20000 s",
        Some("unknown unit `sec`"),
    );
    step(&mut p, "eject A to S2 after 1000 s tof 20000 s", None);
    step(&mut p, "eject A to S1 after 10 s tof 9000 s", None);
    step(&mut p, ":show A", Some("2. S2 -> S1"));
    step(&mut p, ":undo", Some("undone"));
    step(&mut p, "simulate", Some("solved: 2 events"));
    // Tab completes in context, as the editor does: after `report `, the report names in
    // their order, so `co` becomes `costs` (not `convergence`, first alphabetically).
    p.send("report co\t").unwrap();
    step(&mut p, "", Some("energy [km2/s2]"));
    // Ctrl-C clears a half-typed line; nothing of it reaches the program.
    p.send("station S9 { a: 1").unwrap();
    p.send_control('c').unwrap();
    p.exp_string("\u{1b}[?2004h").unwrap();
    step(&mut p, ":save mission.relay", Some("saved 8 lines"));
    p.send_line(":quit").unwrap();
    p.exp_eof().unwrap();
    let saved = std::fs::read_to_string(dir.join("mission.relay")).unwrap();
    assert_eq!(saved.lines().count(), 8, "{saved}");
    assert!(saved.ends_with("\nsimulate\nreport costs\n"), "{saved}");
    assert!(
        saved.contains("eject A to S2 after 1000 s tof 20000 s") && !saved.contains("tof 9000 s"),
        "{saved}"
    );
    assert!(!saved.contains("S9"), "{saved}");
    // The saved script runs as it stands.
    let out = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(["run", "mission.relay"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // History persisted in the state directory.
    let hist = std::fs::read_to_string(dir.join("relay/history")).unwrap();
    assert!(hist.contains("report costs"), "{hist}");
}

#[test]
fn regress_rerun_and_plot_from_the_session() {
    let dir = std::env::temp_dir().join(format!("relay_repl_viz_{}", std::process::id()));
    // An output folder is made, but in a folder that exists.
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = session();
    feed(&mut s, NET);
    feed(&mut s, &["eject A to S2 hohmann"]);
    let plots = dir.join("plots");
    let r = s.handle(&format!(":plot {}", plots.display()));
    assert!(r.out.contains("wrote 4 figures"), "{} {}", r.out, r.err);
    assert!(plots.join("trajectory.svg").exists());
    let rrd = dir.join("session.rrd");
    let r = s.handle(&format!(":rerun {}", rrd.display()));
    if cfg!(feature = "rerun") {
        assert!(
            r.out.contains("recorded") && rrd.exists(),
            "{} {}",
            r.out,
            r.err
        );
        assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
    } else {
        assert!(
            r.failed && r.err.contains("without the `rerun` feature"),
            "{}",
            r.err
        );
    }
    assert!(s.handle(":rerun").failed);
}

#[test]
fn hostile_a_long_j2_solve_shows_that_it_is_working() {
    // 150 revolutions under J2 take seconds: on a terminal a spinner says what is solved.
    let dir = std::env::temp_dir().join(format!("relay_pty_j2_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("long.relay"),
        "use std/earth\nset gravity j2\nstation S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\nstation S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 after 2500 s tof 2000000 s revs 150\nsimulate\nreport costs\n",
    )
    .unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_relay"));
    cmd.args(["run", "long.relay"])
        .env("NO_COLOR", "1")
        .env("TERM", "xterm")
        .current_dir(&dir);
    let mut p = rexpect::session::spawn_command(cmd, Some(60_000)).unwrap();
    p.exp_string("solving 1 throw under J2").unwrap();
    p.exp_eof().unwrap();
}

/// A session of two stations and one Hohmann throw.
fn one_throw_session() -> relay::repl::Session {
    let mut s = relay::repl::Session::new(false, 100);
    for line in [
        "use std/earth",
        "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }",
        "station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }",
        "payload A { mass: 10 kg, at: S1 }",
        "eject A to S2 hohmann",
    ] {
        assert!(!s.handle(line).failed, "{line}");
    }
    s
}

#[test]
fn hostile_the_repl_refuses_an_optimize_it_would_ignore() {
    // It was accepted, and `simulate`, `report` and `:json` then solved the plan as
    // written without a word.
    let mut s = one_throw_session();
    let r = s.handle("optimize energy { evaluations: 100 }");
    assert!(r.failed);
    assert!(r.err.contains("relay run"), "{}", r.err);
    assert!(!s.program_text().contains("optimize"));
    assert!(!s.handle("simulate").failed);
}

#[test]
fn regress_repl_test_checks_the_sessions_expectations() {
    let mut s = one_throw_session();
    let none = s.handle(":test");
    assert!(none.failed && none.err.contains("no `expect`"), "{none:?}");
    assert!(!s.handle("expect vrel <= 0.7 km/s").failed);
    assert!(!s.handle("expect mission_time < 1 h").failed);
    let r = s.handle(":test");
    assert!(r.failed, "one does not hold: {r:?}");
    assert!(
        r.out
            .contains("ok      expect vrel <= 0.7 km/s: got 0.4999"),
        "{}",
        r.out
    );
    assert!(
        r.out
            .contains("FAILED  expect mission_time < 1 h: got 7.137"),
        "{}",
        r.out
    );
    assert!(r.out.ends_with("1 held, 1 failed\n"), "{}", r.out);
    // A bad expectation is refused like any statement, and the session keeps its own.
    assert!(s.handle("expect vrel <= 0.7 km").failed);
    assert!(s.handle(":test").out.contains("1 held, 1 failed"));
}

#[test]
fn regress_save_after_use_does_not_run_the_used_files_reports_twice() {
    let dir = crate::builder::scratch("repl_save_use");
    std::fs::write(
        dir.join("net.relay"),
        "use std/earth\nstation S1 { a: 8946.5 km, mass: 990 kg }\nstation S2 { a: 17913 km, u: 180 deg, mass: 990 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\nsimulate\nreport costs\n",
    )
    .unwrap();
    let mut s = session();
    let used = format!("use \"{}\"", dir.join("net.relay").display());
    assert!(!s.handle(&used).failed);
    assert!(s.handle("report costs").out.starts_with("== costs"));
    assert!(s.handle("report stations").out.contains("== stations"));
    let file = dir.join("saved.relay");
    assert!(!s.handle(&format!(":save {}", file.display())).failed);
    let saved = std::fs::read_to_string(&file).unwrap();
    // The used file simulates and reports its costs: only the new report is written.
    assert_eq!(saved, format!("{used}\n\nreport stations\n"));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(["run", &file.display().to_string()])
        .output()
        .unwrap();
    let shown = String::from_utf8_lossy(&run.stdout);
    assert_eq!(shown.matches("== costs").count(), 1, "{shown}");
    assert_eq!(shown.matches("== stations").count(), 1, "{shown}");
}

/// A station a `use`d file declares cannot be declared again in the session; the help
/// gives the way that works (`:undo` the `use`, edit the file, `use` it again), and it
/// does: the file is read again.
#[test]
fn regress_a_used_station_is_changed_the_way_the_help_says() {
    let dir = std::env::temp_dir().join(format!("relay_repl_use_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("net.relay");
    std::fs::write(&file, NET.join("\n")).unwrap();
    let mut s = session();
    let use_it = format!("use \"{}\"", file.display());
    feed(&mut s, &[&use_it]);
    let r = s.handle("station S2 { a: 20000 km, mass: 990 kg }");
    assert!(r.failed, "{}", r.out);
    assert!(
        r.err.contains("which a `use` brings in") && r.err.contains(":undo"),
        "{}",
        r.err
    );
    feed(&mut s, &[":undo"]);
    std::fs::write(&file, NET.join("\n").replace("a: 17913 km", "a: 20000 km")).unwrap();
    feed(&mut s, &[&use_it]);
    let r = s.handle(":show S2");
    assert!(r.out.contains("a = 20000 km"), "{}", r.out);
    let _ = std::fs::remove_dir_all(&dir);
}
