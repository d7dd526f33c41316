//! Hostile use of J2, prescribed v_rel, epochs, campaigns, Pareto fronts, exports, the
//! REPL and the file rules: every class found wrong with exit 0, a file destroyed or a
//! hang has its test here.

use super::{BASE, relay_in, scratch, write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PARETO: &str = "use std/earth
use std/thesis
station S1 { a: dv1, u: u_inner, mass: 990 kg }
station S2 { a: dv2, u: u_inner, mass: 1000 kg }
station S3 { a: dv3, u: u_inner, mass: 1000 kg }
station S4 { a: dv4, u: u_inner, mass: 1000 kg }
station S5 { a: dv5, u: u_outer, mass: 990 kg }
traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5 }
optimize energy, time { seed: 1, evaluations: 200 }
";

/// Runs relay with a deadline: a hang is a failure, not a stuck test.
fn relay_timed(dir: &Path, args: &[&str], stdin: &[u8], limit: Duration) -> (String, String, i32) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut pipe = child.stdin.take().unwrap();
        let _ = pipe.write_all(stdin);
        // Closed: a session that reads its own input as a file deadlocks on the lock it
        // holds, not on the end of the stream.
        drop(pipe);
    }
    let t = Instant::now();
    loop {
        if let Some(_status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            return (
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
                out.status.code().unwrap_or(-1),
            );
        }
        if t.elapsed() > limit {
            let _ = child.kill();
            panic!("relay {args:?} hung for {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn hostile_std_streams_as_outputs_are_written_through_their_descriptor() {
    let d = scratch("stdstreams");
    write(&d, "x.relay", BASE);
    // stdout appended to a log: the log keeps what it had, and gains the file.
    let log = d.join("log.txt");
    std::fs::write(&log, "earlier lines\n").unwrap();
    let f = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(["run", "x.relay", "--out", "/dev/stdout"])
        .current_dir(&d)
        .stdout(f)
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.starts_with("earlier lines\n"), "{text}");
    assert!(text.contains("eject A to S2"), "{text}");
    assert!(text.contains("== costs"), "{text}");
    // stdout a pipe, and /proc/self/fd/1: written into it.
    for path in ["/dev/stdout", "/proc/self/fd/1", "/dev/fd/1"] {
        let r = relay_in(&d, &["run", "x.relay", "--czml", path], None);
        assert!(r.ok(), "{path}: {}", r.stderr);
        assert!(r.stdout.contains("\"document\""), "{path}: {}", r.stdout);
    }
    let r = relay_in(&d, &["run", "x.relay", "--out", "/dev/stderr"], None);
    assert!(r.ok() && r.stderr.contains("eject A to S2"), "{}", r.stderr);
}

#[test]
fn hostile_a_fifo_without_a_reader_is_an_error_not_a_wait() {
    let d = scratch("fifo_reader");
    write(&d, "x.relay", BASE);
    super::mkfifo(&d.join("pipe"));
    let (_, err, code) = relay_timed(
        &d,
        &["run", "x.relay", "--out", "pipe"],
        b"",
        Duration::from_secs(30),
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no process is reading"), "{err}");
}

#[test]
fn hostile_standard_input_is_no_file_inside_a_session() {
    let d = scratch("stdin_session");
    for line in [
        ":load -",
        ":load /dev/stdin",
        "use \"-\"",
        "use \"/dev/stdin\"",
        "use \"/proc/self/fd/0\"",
    ] {
        let input = format!("{line}\n");
        let (out, err, _) = relay_timed(&d, &["repl"], input.as_bytes(), Duration::from_secs(20));
        assert!(err.contains("standard input"), "{line}: {out}{err}");
    }
    // In a script too.
    write(&d, "u.relay", "use \"/dev/stdin\"\n");
    let (_, err, code) = relay_timed(&d, &["check", "u.relay"], b"", Duration::from_secs(20));
    assert_eq!(code, 1);
    assert!(err.contains("standard input cannot be imported"), "{err}");
}

#[test]
fn hostile_waits_and_tofs_are_bounded() {
    let d = scratch("bounds");
    for (clause, what) in [
        ("after 1e300 s tof 8 h", "wait"),
        ("after 1 h tof 1e15 s", "time of flight"),
    ] {
        let s = BASE.replace("eject A to S2 hohmann", &format!("eject A to S2 {clause}"));
        write(&d, "x.relay", &s);
        let r = relay_in(&d, &["run", "x.relay"], None);
        assert_eq!(r.code, 1, "{clause}: {}", r.stdout);
        assert!(
            r.stderr.contains(&format!("a {what} of")) && r.stderr.contains("1e10 s"),
            "{}",
            r.stderr
        );
        assert!(r.stderr.len() < 4000, "{}", r.stderr);
    }
}

#[test]
fn hostile_long_names_and_numbers_are_clipped_in_messages() {
    let d = scratch("long_names");
    let name = "N".repeat(200_000);
    write(
        &d,
        "x.relay",
        &format!("{BASE}eject {name} to S2 hohmann\nstation S9 {{ a: 1e300 km, mass: 1 kg }}\n"),
    );
    let r = relay_in(&d, &["check", "x.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("(200000 characters)"),
        "{}",
        &r.stderr[..r.stderr.len().min(2000)]
    );
    assert!(r.stderr.len() < 20_000, "{} bytes", r.stderr.len());
    assert!(
        r.stderr.contains("1e300"),
        "{}",
        &r.stderr[..r.stderr.len().min(3000)]
    );
}

#[test]
fn hostile_pareto_out_never_overwrites_inputs_and_keeps_one_front() {
    let d = scratch("pareto_out");
    let front = d.join("front");
    std::fs::create_dir(&front).unwrap();
    // A script that `use`s a file with a point's name in the folder.
    write(&front, "point_02.relay", "let keep = 1 km\n");
    write(
        &d,
        "p.relay",
        &format!("use \"front/point_02.relay\"\n{PARETO}"),
    );
    let r = relay_in(&d, &["run", "p.relay", "--out", "front"], None);
    assert_eq!(r.code, 1, "{}", r.stdout);
    assert!(r.stderr.contains("input of this run"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(front.join("point_02.relay")).unwrap(),
        "let keep = 1 km\n"
    );
    // A folder with anything else is refused.
    write(&d, "p.relay", PARETO);
    write(&front, "notes.txt", "mine");
    let r = relay_in(&d, &["run", "p.relay", "--out", "front"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("notes.txt"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(front.join("notes.txt")).unwrap(),
        "mine"
    );
    // An earlier front's stale points are removed.
    std::fs::remove_file(front.join("notes.txt")).unwrap();
    write(&front, "point_99.relay", "# stale\n");
    let r = relay_in(&d, &["run", "p.relay", "--out", "front"], None);
    assert!(r.ok(), "{}", r.stderr);
    let names: Vec<String> = std::fs::read_dir(&front)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.contains(&"point_99.relay".to_string()), "{names:?}");
    assert!(names.iter().all(|n| n.starts_with("point_")), "{names:?}");
}

#[test]
fn hostile_output_folders_are_made_only_when_written_and_not_as_trees() {
    let d = scratch("out_dirs");
    write(&d, "x.relay", BASE);
    for args in [
        vec!["run", "x.relay", "--oem", "a/b/c"],
        vec!["plot", "x.relay", "--out", "a/b/c"],
    ] {
        let r = relay_in(&d, &args, None);
        assert_eq!(r.code, 1, "{args:?}");
        assert!(r.stderr.contains("does not exist"), "{}", r.stderr);
        assert!(!d.join("a").exists(), "{args:?} made folders");
    }
    let r = relay_in(&d, &["run", "x.relay", "--oem", "oem"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(d.join("oem").is_dir());
}

#[test]
fn hostile_usage_mistakes_and_exit_codes() {
    let d = scratch("usage");
    write(&d, "x.relay", BASE);
    let r = relay_in(&d, &["run", "x.relay", "--sample-step", "10"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("--oem") || r.stderr.contains("--czml"),
        "{}",
        r.stderr
    );
    let r = relay_in(&d, &["fmt", "--check", "missing.relay"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    // `:save` with two words is refused, not saved under a name with a space.
    let r = relay_in(
        &d,
        &["repl"],
        Some(b"station S1 { a: 8946.5 km, mass: 1 kg }\n:save a.relay b.relay\n"),
    );
    assert!(r.stderr.contains("takes one path"), "{}", r.stderr);
    assert!(!d.join("a.relay b.relay").exists());
}

#[test]
fn hostile_checker_refuses_what_it_used_to_accept() {
    let d = scratch("refusals");
    let cases = [
        (
            "maintain { when: every_cycle, stations: [S1, S1] }",
            "lists S1 twice",
        ),
        (
            "traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S2, every: 4 day, cycles: 2.5 }",
            ">= 1",
        ),
        (
            "optimize energy { seed: 9007199254740993 }",
            "over relay's limit",
        ),
        ("optimize time, energy { seed: 1 }", "second objective"),
    ];
    for (line, want) in cases {
        let s = format!(
            "use std/earth\nstation S1 {{ a: 8946.5 km, u: 45 deg, mass: 990 kg }}\nstation S2 {{ a: 12239 km, u: 45 deg, mass: 1000 kg }}\ntraffic staggered {{ raise: 1, descend: 1, mass: 10 kg, from: S1, to: S2, every: 4 day, cycles: 2 }}\n{line}\n"
        );
        let s = if line.starts_with("traffic") {
            s.replacen("traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S2, every: 4 day, cycles: 2 }\n", "", 1)
        } else {
            s
        };
        write(&d, "x.relay", &s);
        let r = relay_in(&d, &["check", "x.relay"], None);
        assert_eq!(r.code, 1, "{line}: {}", r.stdout);
        assert!(r.stderr.contains(want), "{line}: {}", r.stderr);
    }
    // The names listed after an unknown one are in a fixed order.
    write(
        &d,
        "x.relay",
        "station Zed { a: 8946.5 km, mass: 1 kg }\nstation Alpha { a: 9946.5 km, mass: 1 kg }\nstation Mid { a: 10946.5 km, mass: 1 kg }\npayload P { mass: 1 kg, at: Qqqqq }\n",
    );
    let r = relay_in(&d, &["check", "x.relay"], None);
    assert!(
        r.stderr.contains("defined: Alpha, Mid, Zed"),
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_a_refused_declaration_is_one_diagnostic() {
    let d = scratch("one_mistake");
    write(
        &d,
        "x.relay",
        "station S1 { a: 5000 km, mass: 990 kg }\nstation S2 { a: 12239 km, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\neject A to S1 hohmann\n",
    );
    let r = relay_in(&d, &["check", "x.relay"], None);
    assert_eq!(r.code, 1);
    assert_eq!(r.stderr.matches("relay::").count(), 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("below the Earth's radius"),
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_settings_that_do_nothing_are_warned_about() {
    let d = scratch("ignored");
    write(
        &d,
        "x.relay",
        &format!("set j2 1e-3\nset body_radius 6378 km\n{BASE}"),
    );
    let r = relay_in(&d, &["run", "x.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert_eq!(
        r.stderr.matches("relay::ignored").count(),
        2,
        "{}",
        r.stderr
    );
    write(
        &d,
        "x.relay",
        &format!("set gravity j2\nset j2 1e-3\n{BASE}"),
    );
    let r = relay_in(&d, &["check", "x.relay"], None);
    assert!(!r.stderr.contains("relay::ignored"), "{}", r.stderr);
    write(
        &d,
        "p.relay",
        &PARETO.replace("{ seed: 1,", "{ seed: 1, method: de, refine: 10 %,"),
    );
    let r = relay_in(&d, &["check", "p.relay"], None);
    assert_eq!(
        r.stderr.matches("relay::ignored").count(),
        2,
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_a_sweep_of_a_vrel_throw_centres_on_the_throw_as_planned() {
    let d = scratch("sweep_vrel");
    write(
        &d,
        "s.relay",
        "use std/earth\nstation S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\nstation S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 after 20500 s vrel 0.6 km/s\nsimulate\n",
    );
    let r = relay_in(
        &d,
        &[
            "sweep", "s.relay", "--op", "A", "--vary", "tof", "--from", "1", "--to", "1", "--step",
            "0.1",
        ],
        None,
    );
    assert!(r.ok(), "{}", r.stderr);
    let row = r
        .stdout
        .lines()
        .find(|l| l.starts_with("1.000"))
        .unwrap_or_else(|| panic!("{}", r.stdout));
    let cols: Vec<&str> = row.split_whitespace().collect();
    // The solved tof of the 0.6 km/s throw (3706.2 s), not the Hohmann tof (5425 s).
    assert_eq!(cols[2], "3706.2", "{row}");
    assert_eq!(cols[10], "0.6000", "{row}");
}

#[test]
fn hostile_a_mission_without_events_writes_no_empty_ephemeris() {
    let d = scratch("no_events");
    write(
        &d,
        "n.relay",
        "use std/earth\nstation S1 { a: 8946.5 km, mass: 990 kg }\nsimulate\n",
    );
    let r = relay_in(&d, &["run", "n.relay", "--oem", "oem"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("no events"), "{}", r.stderr);
    assert!(!d.join("oem").exists());
    // The CZML too, at its default sampling by each body's orbit as at a written step.
    for extra in [&[][..], &["--sample-step", "60"][..]] {
        let mut args = vec!["run", "n.relay", "--czml", "n.czml"];
        args.extend(extra);
        let r = relay_in(&d, &args, None);
        assert_eq!(r.code, 1, "{args:?}");
        assert!(r.stderr.contains("no events"), "{}", r.stderr);
        assert!(!d.join("n.czml").exists(), "{args:?}");
    }
}

#[test]
fn hostile_no_ephemeris_sample_before_the_mission_starts() {
    let d = scratch("oem_start");
    write(
        &d,
        "l.relay",
        &BASE.replace(
            "use std/earth\n",
            "use std/earth\nset epoch 2016-12-31T23:59:59.9999995 UTC\n",
        ),
    );
    let r = relay_in(&d, &["run", "l.relay", "--oem", "oem"], None);
    assert!(r.ok(), "{}", r.stderr);
    let text = std::fs::read_to_string(d.join("oem/S1.oem")).unwrap();
    assert!(
        text.contains("START_TIME = 2016-12-31T23:59:60.000000"),
        "{text}"
    );
}

#[test]
fn hostile_a_closed_pipe_behind_dev_stdout_ends_quietly() {
    use std::io::Read;
    let d = scratch("closed_stdout");
    write(&d, "x.relay", BASE);
    let mut child = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args([
            "run",
            "x.relay",
            "--czml",
            "/dev/stdout",
            "--sample-step",
            "1",
        ])
        .current_dir(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The reader is gone: the rest of the document goes nowhere, quietly.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("Broken pipe"), "{err}");
}

#[test]
fn hostile_a_replaced_file_keeps_its_owner_and_mode() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let d = scratch("owner");
    write(&d, "x.relay", BASE);
    let out = write(&d, "out.relay", "old\n");
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    // Another owner, where this process may give one (as root).
    let other = std::os::unix::fs::chown(&out, Some(4242), Some(4242)).is_ok();
    let r = relay_in(&d, &["run", "x.relay", "--out", "out.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    let m = std::fs::metadata(&out).unwrap();
    assert_eq!(m.permissions().mode() & 0o777, 0o640);
    if other {
        assert_eq!((m.uid(), m.gid()), (4242, 4242));
    }
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .contains("eject A to S2")
    );
}
