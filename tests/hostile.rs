//! Hostile input: every class of abuse gets a clear diagnostic or a correct answer, never
//! a panic, an abort, a hang, runaway memory or a destroyed file. Each test runs the real
//! binary the way a user (or an attacker) would.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_relay");

/// What a run printed and how it ended.
struct Ran {
    stdout: String,
    stderr: String,
    code: i32,
}

impl Ran {
    fn ok(&self) -> bool {
        self.code == 0
    }
}

fn relay_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> Ran {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .env_remove("RELAY_STDLIB")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start relay");
    if let Some(bytes) = stdin {
        let mut pipe = child.stdin.take().unwrap();
        let bytes = bytes.to_vec();
        std::thread::spawn(move || {
            let _ = pipe.write_all(&bytes);
        });
    }
    let out = child.wait_with_output().unwrap();
    let ran = Ran {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        code: out.status.code().unwrap_or(-1),
    };
    assert!(
        !ran.stderr.contains("panicked") && !ran.stderr.contains("overflowed its stack"),
        "relay {args:?} crashed:\n{}",
        ran.stderr
    );
    assert!(
        ran.code == 0 || ran.code == 1 || ran.code == 2,
        "relay {args:?} ended with {}:\n{}",
        ran.code,
        ran.stderr
    );
    ran
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relay_hostile_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BASE: &str = "use std/earth
station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }
station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }
payload A { mass: 10 kg, at: S1 }
eject A to S2 hohmann
simulate
report costs
";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(ok.success());
}

// 1. Outputs never replace what the user did not ask to replace.

#[test]
fn hostile_outputs_write_through_symlinks_and_into_devices() {
    let d = scratch("links");
    write(&d, "x.relay", BASE);
    write(&d, "target.txt", "old");
    std::os::unix::fs::symlink("target.txt", d.join("link")).unwrap();
    // A dangling link is written through too: its target is created.
    std::os::unix::fs::symlink("made.txt", d.join("dangling")).unwrap();
    for (args, target) in [
        (vec!["run", "x.relay", "--out", "link"], "target.txt"),
        (vec!["run", "x.relay", "--out", "dangling"], "made.txt"),
    ] {
        let r = relay_in(&d, &args, None);
        assert!(r.ok(), "{}", r.stderr);
        let meta = std::fs::symlink_metadata(d.join(args[3])).unwrap();
        assert!(meta.file_type().is_symlink(), "{args:?} replaced the link");
        let text = std::fs::read_to_string(d.join(target)).unwrap();
        assert!(text.starts_with("# The plan relay solved"), "{text}");
    }
    // /dev/null stays a device.
    let r = relay_in(&d, &["run", "x.relay", "--out", "/dev/null"], None);
    assert!(r.ok(), "{}", r.stderr);
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null became a regular file");
    // A FIFO is written into, not replaced.
    let fifo = d.join("pipe");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut s = String::new();
            std::fs::File::open(fifo)
                .unwrap()
                .read_to_string(&mut s)
                .unwrap();
            s
        })
    };
    let r = relay_in(&d, &["run", "x.relay", "--out", "pipe"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(reader.join().unwrap().contains("eject A to S2"));
    let meta = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(
        std::os::unix::fs::FileTypeExt::is_fifo(&meta.file_type()),
        "the FIFO was replaced"
    );
    // A directory is refused, before any work, for every writer.
    std::fs::create_dir(d.join("folder")).unwrap();
    for args in [
        vec!["run", "x.relay", "--out", "folder"],
        vec!["run", "x.relay", "--rrd", "folder"],
        vec![
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--csv", "folder",
        ],
        vec![
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--svg", "folder",
        ],
    ] {
        let r = relay_in(&d, &args, None);
        assert_eq!(r.code, 1, "{args:?}");
        assert!(r.stderr.contains("directory"), "{args:?}: {}", r.stderr);
    }
    // plot --out must be a folder, not a file.
    let r = relay_in(&d, &["plot", "x.relay", "--out", "target.txt"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("not a folder"), "{}", r.stderr);
    assert!(std::fs::read_to_string(d.join("target.txt")).unwrap().len() > 10);
}

#[test]
fn hostile_sweep_merge_and_save_write_through_symlinks() {
    let d = scratch("writers");
    write(&d, "x.relay", BASE);
    write(&d, "real.csv", "");
    std::os::unix::fs::symlink("real.csv", d.join("out.csv")).unwrap();
    let r = relay_in(
        &d,
        &[
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--step", "0.25", "--csv", "out.csv",
        ],
        None,
    );
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("out.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("real.csv"))
            .unwrap()
            .contains("index,value")
    );
    write(&d, "merged_real.csv", "");
    std::os::unix::fs::symlink("merged_real.csv", d.join("merged.csv")).unwrap();
    let r = relay_in(&d, &["merge", "out.csv", "--out", "merged.csv"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("merged.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("merged_real.csv"))
            .unwrap()
            .contains("index,value")
    );
    // The REPL's :save.
    write(&d, "saved_real.relay", "");
    std::os::unix::fs::symlink("saved_real.relay", d.join("saved.relay")).unwrap();
    let r = relay_in(&d, &[], Some(b"let r = 8946.5 km\n:save saved.relay\n"));
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("saved.relay"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("saved_real.relay"))
            .unwrap()
            .contains("let r")
    );
}

// 2. An output path that is an input of the run is refused before any work.

#[test]
fn hostile_an_input_is_never_an_output() {
    let d = scratch("inputs");
    write(
        &d,
        "net.relay",
        "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n",
    );
    let script = "# my comments\nuse \"net.relay\"\nstation S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\nsimulate\n";
    write(&d, "x.relay", script);
    std::os::unix::fs::symlink("x.relay", d.join("alias.relay")).unwrap();
    for args in [
        vec!["run", "x.relay", "--out", "x.relay"],
        vec!["run", "x.relay", "--out", "./x.relay"],
        vec!["run", "x.relay", "--out", "alias.relay"],
        vec!["run", "x.relay", "--out", "net.relay"],
        vec!["run", "x.relay", "--rrd", "x.relay"],
        vec!["run", "x.relay", "--rrd", "net.relay"],
        vec![
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--csv", "x.relay",
        ],
        vec![
            "sweep",
            "x.relay",
            "--op",
            "A",
            "--vary",
            "tof",
            "--svg",
            "net.relay",
        ],
    ] {
        let r = relay_in(&d, &args, None);
        assert_eq!(r.code, 1, "{args:?}");
        assert!(
            r.stderr.contains("input of this run"),
            "{args:?}: {}",
            r.stderr
        );
    }
    // The REPL's recordings and figures do not overwrite what it loaded.
    let r = relay_in(
        &d,
        &[],
        Some(b":load x.relay\n:rerun x.relay\n:rerun net.relay\n"),
    );
    assert_eq!(r.code, 1);
    assert_eq!(
        r.stderr.matches("input of this run").count(),
        2,
        "{}",
        r.stderr
    );
    assert_eq!(std::fs::read_to_string(d.join("x.relay")).unwrap(), script);
    // merge refuses to write over a shard.
    relay_in(
        &d,
        &[
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--step", "0.5", "--csv", "a.csv",
        ],
        None,
    );
    let shard = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let r = relay_in(&d, &["merge", "a.csv", "--out", "a.csv"], None);
    assert_eq!(r.code, 1);
    assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), shard);
    // An unwritable output is found before a long optimization, not after.
    let opt = format!("{script}optimize energy {{ evaluations: 100000 }}\n");
    write(&d, "opt.relay", &opt);
    let r = relay_in(
        &d,
        &["run", "opt.relay", "--out", "no/such/folder/o.relay"],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("does not exist"), "{}", r.stderr);
}

// 3. A closed pipe is a quiet exit.

fn closed_pipe(dir: &Path, args: &[&str]) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut first = [0u8; 16];
    let _ = out.read(&mut first);
    drop(out);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(
        matches!(status.code(), Some(0 | 1)),
        "{args:?}: {status:?} {err}"
    );
}

#[test]
fn hostile_closed_pipes_end_quietly() {
    let d = scratch("pipes");
    let mut big = BASE.replace("simulate\nreport costs\n", "");
    for k in 0..2000 {
        let to = if k % 2 == 0 { "S1" } else { "S2" };
        big.push_str(&format!("eject A to {to} hohmann\n"));
    }
    big.push_str("simulate\nreport impact, events\n");
    write(&d, "big.relay", &big);
    write(&d, "x.relay", BASE);
    closed_pipe(&d, &["run", "big.relay"]);
    closed_pipe(&d, &["run", "big.relay", "--json"]);
    closed_pipe(
        &d,
        &[
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--step", "0.0005",
        ],
    );
}

// 4. No stack overflow anywhere.

#[test]
fn hostile_deep_and_long_inputs_are_bounded() {
    let d = scratch("deep");
    let deep = format!("let x = {}1 km{}\n", "(".repeat(4000), ")".repeat(4000));
    write(&d, "deep.relay", &deep);
    let r = relay_in(&d, &["check", "deep.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("nested more than 32 deep"),
        "{}",
        r.stderr
    );
    let flat = format!("let x = {}\n", vec!["1 km"; 20_000].join(" + "));
    write(&d, "flat.relay", &flat);
    let r = relay_in(&d, &["check", "flat.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("relay's limit is 128"), "{}", r.stderr);
    // Within the limits, a long chain evaluates.
    let fine = format!("let x = {}\n", vec!["1 km"; 128].join(" + "));
    write(&d, "fine.relay", &fine);
    assert!(relay_in(&d, &["check", "fine.relay"], None).ok());
    // One deep line in the piped REPL: reported, and the session goes on.
    let session = format!("{deep}let y = 2 km\ny\n");
    let r = relay_in(&d, &[], Some(session.as_bytes()));
    assert_eq!(r.code, 1);
    assert!(r.stdout.contains("2 km"), "{}", r.stdout);
}

#[test]
fn hostile_missions_of_many_events_solve_without_recursion() {
    let d = scratch("events");
    let mut s = String::from(
        "station S1 { a: 8946.5 km, u: 0 deg, mass: 1e6 kg }\nstation S2 { a: 12239 km, u: 0 deg, mass: 1e6 kg }\npayload A { mass: 1 kg, at: S1 }\n",
    );
    for k in 0..120_000 {
        let to = if k % 2 == 0 { "S2" } else { "S1" };
        s.push_str(&format!("eject A to {to} after 100 s tof 20000 s\n"));
    }
    s.push_str("simulate\n");
    write(&d, "many.relay", &s);
    let r = relay_in(&d, &["run", "many.relay"], None);
    assert!(r.ok(), "{}", &r.stderr[..r.stderr.len().min(2000)]);
    assert!(r.stdout.contains("energy"), "{}", r.stdout);
    // Traffic of 60,000 each way runs to a clear answer (here: the network is wrecked,
    // which is reported at the traffic statement).
    let t = "use std/earth\nnetwork S { spacing: radius, first: 8946.5 km, last: 49653 km, count: 5, u: 45 deg, mass: 1000 kg }\ntraffic staggered { raise: 60000, descend: 60000, mass: 10 kg, from: S1, to: S5 }\nsimulate\n";
    write(&d, "traffic.relay", t);
    let r = relay_in(&d, &["run", "traffic.relay"], None);
    assert!(r.code == 0 || r.stderr.contains("relay::"), "{}", r.stderr);
}

// 5. Bounded reading.

#[test]
fn hostile_reading_is_bounded() {
    let d = scratch("reading");
    write(&d, "zero.relay", "use \"/dev/zero\"\n");
    let r = relay_in(&d, &["check", "zero.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("not a regular file"), "{}", r.stderr);
    let r = relay_in(&d, &["check", "/dev/zero"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("not a regular file"), "{}", r.stderr);
    let r = relay_in(&d, &["check", "."], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("directory"), "{}", r.stderr);
    // Standard input works, and is bounded too.
    let r = relay_in(&d, &["run", "-"], Some(BASE.as_bytes()));
    assert!(r.ok(), "{}", r.stderr);
    let huge = vec![b'#'; 65 * 1024 * 1024];
    let r = relay_in(&d, &["check", "-"], Some(&huge));
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("limit of 64 MiB"), "{}", r.stderr);
    // A byte-order mark is accepted.
    let bom = format!("\u{feff}{BASE}");
    write(&d, "bom.relay", &bom);
    assert!(relay_in(&d, &["check", "bom.relay"], None).ok());
    // Invalid UTF-8 names its line.
    std::fs::write(
        d.join("latin1.relay"),
        b"let a = 1 km\nlet b = 2 km\nlet c\xe9 = 3 km\n",
    )
    .unwrap();
    let r = relay_in(&d, &["check", "latin1.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("line 3"), "{}", r.stderr);
}

// 6. Bounded memory and output at scale.

#[test]
fn hostile_output_stays_small_at_scale() {
    let d = scratch("scale");
    // 40,000 errors: the first 50 are shown, the rest counted.
    let errs: String = (0..40_000).map(|k| format!("let x{k} = 1 kmm\n")).collect();
    write(&d, "errs.relay", &errs);
    let r = relay_in(&d, &["check", "errs.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.len() < 100_000, "{} bytes", r.stderr.len());
    assert!(
        r.stderr.contains("39950 more errors not shown"),
        "{}",
        &r.stderr[r.stderr.len() - 300..]
    );
    // --json lists them all.
    let r = relay_in(&d, &["run", "errs.relay", "--json"], None);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["diagnostics"].as_array().unwrap().len(), 40_000);
    // A megabyte line is quoted around the span only.
    let pads: String = (0..70_000).map(|k| format!("let p{k} = 1 km ")).collect();
    let line = format!("{pads}let a = 1 kmm\n");
    write(&d, "longline.relay", &line);
    let r = relay_in(&d, &["check", "longline.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("unknown unit `kmm`"), "{}", r.stderr);
    assert!(r.stderr.len() < 20_000, "{} bytes", r.stderr.len());
    // A traffic of 10^6 each way is refused with the limit named, before any memory is used.
    let t = "use std/earth\nnetwork S { spacing: radius, first: 8946.5 km, last: 49653 km, count: 5, u: 45 deg, mass: 1000 kg }\ntraffic staggered { raise: 1000000, descend: 1000000, mass: 10 kg, from: S1, to: S5 }\nsimulate\n";
    write(&d, "traffic.relay", t);
    let r = relay_in(&d, &["check", "traffic.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("limit of 1000000"), "{}", r.stderr);
    // sweep --csv writes the rows there, not also to stdout.
    write(&d, "x.relay", BASE);
    let r = relay_in(
        &d,
        &[
            "sweep", "x.relay", "--op", "A", "--vary", "tof", "--step", "0.01", "--csv", "s.csv",
        ],
        None,
    );
    assert!(r.ok(), "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 1, "{}", r.stdout);
    // plot of a network of 100 stations caps the per-station figures.
    let net = "use std/earth\nnetwork V { spacing: radius, first: 7000 km, last: 40000 km, count: 100, u: 0 deg, mass: 1000 kg }\nsimulate\n";
    write(&d, "net.relay", net);
    let r = relay_in(&d, &["plot", "net.relay", "--out", "figs"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert_eq!(std::fs::read_dir(d.join("figs")).unwrap().count(), 64 + 2);
    assert!(
        r.stdout.contains("first 64 of 100 stations"),
        "{}",
        r.stdout
    );
}

// 7. Piped REPL and invalid UTF-8.

#[test]
fn hostile_piped_repl_reports_invalid_utf8() {
    let d = scratch("repl_utf8");
    let r = relay_in(
        &d,
        &[],
        Some(b"let a = 1 km\nlet b = 2 km\nlet c\xe9 = 3 km\nlet d = 4 km\n"),
    );
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("line 3"), "{}", r.stderr);
    // A `{` open for 100,000 lines is read in one pass.
    let mut s = String::from("station S1 {\n");
    for _ in 0..100_000 {
        s.push_str("  # still inside\n");
    }
    s.push_str("a: 8946.5 km, mass: 1000 kg }\nS1\n");
    let r = relay_in(&d, &[], Some(s.as_bytes()));
    assert!(r.ok(), "{}", r.stderr);
    assert!(r.stdout.contains("station S1"), "{}", r.stdout);
    let r = relay_in(&d, &[], Some(b":help nonsense\n"));
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("no help topic `nonsense`"),
        "{}",
        r.stderr
    );
}

// 8. A module used twice is loaded once.

#[test]
fn hostile_diamond_imports_load_once() {
    let d = scratch("diamond");
    write(&d, "a.relay", "use std/earth\nlet ra = 8946.5 km\n");
    write(
        &d,
        "b.relay",
        "use std/earth\nuse \"a.relay\"\nlet rb = 12239 km\n",
    );
    write(
        &d,
        "main.relay",
        "use \"a.relay\"\nuse \"b.relay\"\nstation S1 { a: ra, mass: 1 t }\nstation S2 { a: rb, mass: 1 t }\n",
    );
    let r = relay_in(&d, &["check", "main.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    // A real redefinition through two imports points at both `use` lines.
    write(&d, "c.relay", "let r = 1 km\n");
    write(&d, "e.relay", "let r = 2 km\n");
    write(&d, "two.relay", "use \"c.relay\"\nuse \"e.relay\"\n");
    let r = relay_in(&d, &["check", "two.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("two imports define it"), "{}", r.stderr);
    assert!(r.stderr.contains("two.relay:2:1"), "{}", r.stderr);
    assert!(
        r.stderr.contains("imports the first definition"),
        "{}",
        r.stderr
    );
}

// 9. merge validates what it joins.

#[test]
fn hostile_merge_checks_headers_identity_and_completeness() {
    let d = scratch("merge");
    write(&d, "x.relay", BASE);
    let sweep = |extra: &[&str], csv: &str| {
        let mut a = vec![
            "sweep", "x.relay", "--op", "A", "--step", "0.1", "--csv", csv,
        ];
        a.extend_from_slice(extra);
        let r = relay_in(&d, &a, None);
        assert!(r.ok(), "{}", r.stderr);
    };
    sweep(&["--vary", "tof", "--shard", "1/2"], "t1.csv");
    sweep(&["--vary", "tof", "--shard", "2/2"], "t2.csv");
    sweep(&["--vary", "arc", "--shard", "2/2"], "a2.csv");
    assert!(relay_in(&d, &["merge", "t1.csv", "t2.csv"], None).ok());
    // Shards of different sweeps.
    let r = relay_in(&d, &["merge", "t1.csv", "a2.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("another sweep"), "{}", r.stderr);
    // A missing shard.
    let r = relay_in(&d, &["merge", "t1.csv"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("incomplete") && r.stderr.contains("2/2"),
        "{}",
        r.stderr
    );
    // A truncated row.
    let text = std::fs::read_to_string(d.join("t2.csv")).unwrap();
    let cut = text.lines().take(3).collect::<Vec<_>>().join("\n");
    let cut = format!(
        "{}\n",
        &cut[..cut.len() - 40]
            .split(',')
            .take(3)
            .collect::<Vec<_>>()
            .join(",")
    );
    let lines: Vec<&str> = text.lines().collect();
    write(&d, "cut.csv", &format!("{}\n{}\n{cut}", lines[0], lines[1]));
    let r = relay_in(&d, &["merge", "t1.csv", "cut.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("fields, not 14"), "{}", r.stderr);
    // Not a sweep file at all.
    write(&d, "junk.csv", "hello\n");
    let r = relay_in(&d, &["merge", "junk.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("not a relay sweep CSV"), "{}", r.stderr);
}

// 10. import validates every value.

#[test]
fn hostile_import_validates_with_lines() {
    let d = scratch("import");
    let legacy = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/legacy");
    let stations = std::fs::read_to_string(legacy.join("RelayStationsInput.txt")).unwrap();
    let mission = std::fs::read_to_string(legacy.join("MissionInputFile.txt")).unwrap();
    let replace_nth = |text: &str, old: &str, new: &str, nth: usize| -> String {
        let mut seen = 0;
        text.lines()
            .map(|l| {
                if l.trim() == old {
                    seen += 1;
                    if seen == nth + 1 {
                        return new.to_string();
                    }
                }
                l.to_string()
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let bad = replace_nth(&replace_nth(&stations, "8946.5", "NaN", 0), "1000", "-5", 1);
    write(&d, "st.txt", &bad);
    write(&d, "good_st.txt", &stations);
    write(
        &d,
        "mi.txt",
        &replace_nth(&replace_nth(&mission, "1", "-3", 0), "2", "1.5", 0),
    );
    write(&d, "mi2.txt", &replace_nth(&mission, "2", "1.5", 0));
    let r = relay_in(&d, &["import", "st.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("st.txt:") && r.stderr.contains("NaN"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("is -5"), "{}", r.stderr);
    assert!(r.stdout.is_empty());
    let r = relay_in(&d, &["import", "good_st.txt", "mi.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("mi.txt:3") && r.stderr.contains("is -3"),
        "{}",
        r.stderr
    );
    let r = relay_in(&d, &["import", "good_st.txt", "mi2.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("mi2.txt:") && r.stderr.contains("1.5"),
        "{}",
        r.stderr
    );
    assert!(
        !r.stderr.contains("good_st.txt"),
        "blames the wrong file: {}",
        r.stderr
    );
}

// 11. Physically invalid results are never silent.

#[test]
fn hostile_invalid_physics_is_reported() {
    let d = scratch("physics");
    let check = |name: &str, text: &str| -> Ran {
        write(&d, name, text);
        relay_in(&d, &["run", name], None)
    };
    // A heavy payload throws its light station onto an orbit through the Earth.
    let r = check(
        "low.relay",
        "station S1 { a: 6700 km, u: 0 deg, mass: 100 kg }\nstation S2 { a: 40000 km, u: 180 deg, mass: 1000 kg }\npayload A { mass: 20 kg, at: S1 }\neject A to S2 after 0 s tof 30000 s\nsimulate\n",
    );
    assert!(
        r.stderr.contains("relay::station_below_surface"),
        "{}",
        r.stderr
    );
    let r = check(
        "escape.relay",
        "station S1 { a: 7000 km, u: 0 deg, mass: 100 kg }\nstation S2 { a: 7100 km, u: 90 deg, mass: 1000 kg }\npayload A { mass: 99 kg, at: S1 }\neject A to S2 after 0 s tof 600 s\nsimulate\n",
    );
    assert!(r.stderr.contains("relay::station_escape"), "{}", r.stderr);
    let r = check("big.relay", "let x = 1e308 km * 10\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("overflows"), "{}", r.stderr);
    let r = check("days.relay", "let x = 1e308 day\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("overflows"), "{}", r.stderr);
    let r = check("mu.relay", "set mu 1e300 km^3/s^2\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("over relay's limit"), "{}", r.stderr);
    let r = check("a.relay", "station S1 { a: 1e308 km, mass: 1 t }\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("beyond relay's limit"), "{}", r.stderr);
    assert!(!r.stderr.contains("NaN"), "{}", r.stderr);
}

// 12. Limits are named.

#[test]
fn hostile_limits_are_named() {
    let d = scratch("limits");
    write(&d, "x.relay", BASE);
    for (text, what) in [
        (
            "network V { spacing: dv, first: 7000 km, dv: 0.1 km/s, count: 2000000, u: 0 deg, mass: 1 t }\n",
            "count",
        ),
        ("set max_iterations 1e7\n", "max_iterations"),
        (
            &format!("{BASE}optimize energy {{ evaluations: 1e9 }}\n"),
            "evaluations",
        ),
    ] {
        write(&d, "l.relay", text);
        let r = relay_in(&d, &["check", "l.relay"], None);
        assert_eq!(r.code, 1, "{text}");
        assert!(
            r.stderr.contains(&format!("{what} is")) && r.stderr.contains("limit of 1000000"),
            "{}",
            r.stderr
        );
    }
    // A seed may be large.
    write(
        &d,
        "seed.relay",
        &format!("{BASE}optimize energy {{ seed: 123456789012, evaluations: 10 }}\n"),
    );
    assert!(relay_in(&d, &["check", "seed.relay"], None).ok());
    let r = relay_in(
        &d,
        &[
            "sweep",
            "x.relay",
            "--vary",
            "tof",
            "--op",
            "A:99999999999999999999",
        ],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(!r.stderr.contains("counts from 1"), "{}", r.stderr);
    for bad in [
        ["--step", "0"],
        ["--step", "nan"],
        ["--shard", "3/2"],
        ["--shard", "a/b"],
    ] {
        let r = relay_in(
            &d,
            &[
                "sweep", "x.relay", "--vary", "tof", "--op", "A", bad[0], bad[1],
            ],
            None,
        );
        assert_eq!(r.code, 2, "{bad:?}: usage errors exit 2");
    }
}

// 13. Syntax positions and unit suggestions.

#[test]
fn hostile_syntax_errors_point_at_the_fault() {
    let d = scratch("syntax");
    let check = |text: &str| -> Ran {
        write(&d, "s.relay", text);
        relay_in(&d, &["check", "s.relay"], None)
    };
    let r = check("let x 1 km\n");
    assert!(
        r.stderr.contains("s.relay:1:7") && r.stderr.contains("expected `=`"),
        "{}",
        r.stderr
    );
    let r = check("let café = 1 km\n");
    assert!(
        r.stderr.contains("s.relay:1:8") && r.stderr.contains("ASCII"),
        "{}",
        r.stderr
    );
    let r = check("limit vrel 0.7 km / s\n");
    assert!(r.stderr.contains("`0.7 km/s`"), "{}", r.stderr);
    let r = check("let s = 2 s\nlimit vrel 0.7 km / s\n");
    assert!(r.ok());
    assert!(r.stderr.contains("relay::spaced_unit"), "{}", r.stderr);
    let r = check("station S1 { a: 8946.5 kms, mass: 1 t }\n");
    assert!(r.stderr.contains("did you mean `km`?"), "{}", r.stderr);
    assert!(!r.stderr.contains("km/s"), "{}", r.stderr);
    let r = check(&format!(
        "{}eject A to S2 after 20268 s speed 0.52 km/s\n",
        BASE.replace("eject A to S2 hohmann\n", "")
    ));
    assert!(
        r.stderr.contains("unexpected `speed`") && !r.stderr.contains("kw_"),
        "{}",
        r.stderr
    );
    // `vrel` is a clause of its own (a prescribed v_rel), not a unit.
    let r = check(&format!(
        "{}eject A to S2 after 20268 s vrel 0.52 km/s\n",
        BASE.replace("eject A to S2 hohmann\n", "")
    ));
    assert!(r.ok(), "{}", r.stderr);
}

// 14. Traffic plans that make no sense are reported.

#[test]
fn hostile_traffic_mistakes_are_reported() {
    let d = scratch("traffic");
    let net = "use std/earth\nnetwork V { spacing: radius, first: 8946.5 km, last: 49653 km, count: 4, u: 45 deg, mass: 1000 kg }\n";
    let check = |line: &str| -> Ran {
        write(&d, "t.relay", &format!("{net}{line}\n"));
        relay_in(&d, &["check", "t.relay"], None)
    };
    let r = check(
        "traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: V1, to: V4, via: [V2, V2] }",
    );
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("lists V2 twice"), "{}", r.stderr);
    let r = check("traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: V4, to: V1 }");
    assert!(
        r.stderr.contains("the `raise` payloads descend"),
        "{}",
        r.stderr
    );
    let r = check("traffic staggered { raise: 1, descend: 1, mass: 2000 kg, from: V1, to: V4 }");
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("not lighter than station"),
        "{}",
        r.stderr
    );
    write(
        &d,
        "p.relay",
        "station S1 { a: 8946.5 km, mass: 10 kg }\npayload A { mass: 20 kg, at: S1 }\n",
    );
    let r = relay_in(&d, &["check", "p.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("not lighter than its station"),
        "{}",
        r.stderr
    );
}

// 15. Smaller things.

#[test]
fn hostile_json_and_environment() {
    let d = scratch("json");
    write(&d, "bad.relay", "station S1 { a: 10 km, mass: 1 t }\n");
    let r = relay_in(&d, &["run", "bad.relay", "--json"], None);
    assert_eq!(r.code, 1);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on failure");
    assert_eq!(j["status"], "error");
    assert_eq!(j["diagnostics"][0]["code"], "relay::range");
    assert_eq!(j["diagnostics"][0]["line"], 1);
    // Warnings are in the JSON of a solved mission.
    write(
        &d,
        "warn.relay",
        &BASE.replace("simulate", "limit vrel 0.1 km/s\nsimulate"),
    );
    let r = relay_in(&d, &["run", "warn.relay", "--json"], None);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "ok");
    assert_eq!(j["diagnostics"][0]["code"], "relay::vrel_limit");
    // Without `simulate`, --json says so like the text output does.
    write(
        &d,
        "nosim.relay",
        "station S1 { a: 8946.5 km, mass: 1 t }\n",
    );
    let r = relay_in(&d, &["run", "nosim.relay", "--json"], None);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "checked");
    let text = relay_in(&d, &["run", "nosim.relay"], None);
    assert!(text.stdout.starts_with("nothing to do"));
    // A wrong RELAY_STDLIB is an error, not silently ignored.
    write(&d, "std.relay", "use std/earth\n");
    let out = Command::new(BIN)
        .args(["check", "std.relay"])
        .current_dir(&d)
        .env("RELAY_STDLIB", d.join("no_such_folder"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("RELAY_STDLIB"));
    // Times in messages are rounded.
    write(
        &d,
        "revs.relay",
        &BASE.replace(
            "eject A to S2 hohmann",
            "eject A to S2 after 10.123456789 s tof 100 s revs 4",
        ),
    );
    let r = relay_in(&d, &["run", "revs.relay"], None);
    assert!(r.stderr.contains("t = 10.123 s"), "{}", r.stderr);
}

#[cfg(feature = "rerun")]
#[test]
fn hostile_recordings_write_through_symlinks() {
    let d = scratch("rrd");
    write(&d, "x.relay", BASE);
    write(&d, "real.rrd", "");
    std::os::unix::fs::symlink("real.rrd", d.join("rec.rrd")).unwrap();
    let r = relay_in(&d, &["run", "x.relay", "--rrd", "rec.rrd"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("rec.rrd"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(std::fs::metadata(d.join("real.rrd")).unwrap().len() > 1000);
    // No scratch file is left behind.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn hostile_thousands_of_alike_warnings_are_grouped_in_the_text_and_whole_in_json() {
    // The delta-v network with 1024 payloads each way wrecks its stations: thousands of
    // v_rel and below-surface warnings.
    let d = scratch("grouped");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/spacing_dv.relay"))
        .unwrap()
        .replace("raise: 1, descend: 1", "raise: 1024, descend: 1024");
    write(&d, "big.relay", &text);
    let r = relay_in(&d, &["run", "big.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    let shown = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("  \u{26a0}"))
        .count();
    assert!(shown <= 10, "{shown} warnings shown");
    assert!(
        r.stderr
            .contains("more warnings like the ones above, by transfer")
    );
    let j = relay_in(&d, &["run", "big.relay", "--json"], None);
    let v: serde_json::Value = serde_json::from_str(&j.stdout).unwrap();
    let all = v["diagnostics"].as_array().unwrap().len();
    assert!(all > 1000, "--json lists every warning: {all}");
}

/// The hardening of the features added with J2, epochs, campaigns, Pareto and exports.
#[path = "hostile/hardening.rs"]
mod hardening;

/// What users meet first: cascades, columns, counts.
#[path = "hostile/polish.rs"]
mod polish;
