//! Hostile input: every class of abuse gets a clear diagnostic or a correct answer, never
//! a panic, an abort, a hang, runaway memory or a destroyed file. Each test runs the real
//! binary the way a user (or an attacker) would.

use crate::builder::{Ran, Relay};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_relay");

fn relay_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> Ran {
    let r = Relay::new().current_dir(dir).args(args);
    match stdin {
        Some(bytes) => r.stdin(bytes).run(),
        None => r.run(),
    }
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    crate::builder::scratch(&format!("hostile_{name}"))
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

/// Inputs: invalid UTF-8, imports, merge, import, physics, limits, syntax, traffic, JSON.
#[path = "hostile/inputs.rs"]
mod inputs;

/// The hardening of the features added with J2, epochs, campaigns, Pareto and exports.
#[path = "hostile/hardening.rs"]
mod hardening;

/// What users meet first: cascades, columns, counts.
#[path = "hostile/polish.rs"]
mod polish;

/// The force models, the dispersion analyses, merges, mission tests and the front ends.
#[path = "hostile/models.rs"]
pub(crate) mod models;

/// Plans at relay's limits: long missions, wide releases, unmeetable pickups, campaigns.
#[path = "hostile/limits.rs"]
mod limits;
