//! Users' mission tests: `expect` measured against independent truth, and `relay test`
//! over a folder (reports, totals, exit codes), its snapshots (bless, a changed mission
//! named by quantity, corrupt and missing files), JUnit XML and parallel runs.

use crate::builder::{Relay, scratch};
use std::path::Path;

const MU: f64 = 398_600.441_8;

/// The Hohmann time of flight from 8000 to 9000 km, s.
fn hohmann_tof_s() -> f64 {
    let a: f64 = (8000.0 + 9000.0) / 2.0;
    std::f64::consts::PI * (a.powi(3) / MU).sqrt()
}

/// Two stations and one Hohmann hop of payload A from S1 to S2, leaving at t = 0, with S2
/// placed so that it is opposite the departure point at arrival.
fn hop(expectations: &str) -> String {
    let n2 = (MU / 9000f64.powi(3)).sqrt();
    let u2_deg = (std::f64::consts::PI - n2 * hohmann_tof_s()).to_degrees();
    format!(
        "set mu 398600.4418 km^3/s^2\n\
         station S1 {{ a: 8000 km, mass: 1000 kg }}\n\
         station S2 {{ a: 9000 km, u: {u2_deg} deg, mass: 1000 kg }}\n\
         payload A {{ mass: 10 kg, at: S1 }}\n\
         eject A to S2 after 0 s tof hohmann\n{expectations}"
    )
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn val_expectations_measure_the_hohmann_transfer() {
    // The half ellipse between 8000 and 9000 km: tof = pi sqrt(a^3 / mu).
    let tof = hohmann_tof_s();
    // The departure burn of the Hohmann transfer is the throw's v_rel.
    let v1 = (MU / 8000.0).sqrt() * ((2.0 * 9000.0 / (8000.0 + 9000.0_f64)).sqrt() - 1.0);
    let text = hop(&format!(
        "expect event A 1 arrival = {tof} s within 1e-6 s\n\
         expect event A 1 tof = {tof} s within 1e-6 s\n\
         expect mission_time = {tof} s within 1e-6 s\n\
         expect event A 1 vrel = {v1} km/s within 1e-9 km/s\n\
         expect station S2 a initial = 9000 km within 0 km\n\
         expect delivered = 1 within 0\n\
         expect miss < 1 mm\n"
    ));
    let r = Relay::new()
        .script(&text)
        .args(&["run", "mission.relay", "--json"])
        .code(0)
        .run();
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "ok");
    let ex = j["expectations"].as_array().unwrap();
    assert_eq!(ex.len(), 7);
    assert!(ex.iter().all(|e| e["passed"] == true), "{ex:#?}");
    assert_eq!(ex[0]["unit"], "s");
    assert!((ex[0]["got"].as_f64().unwrap() - tof).abs() < 1e-6);
}

#[test]
fn regress_a_failed_expectation_fails_the_run_with_the_value_got() {
    let r = Relay::new()
        .script(&hop("expect vrel < 1 m/s\n"))
        .args(&["run", "mission.relay", "--json"])
        .code(1)
        .run();
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "failed");
    assert_eq!(j["expectations"][0]["passed"], false);
    assert_eq!(j["diagnostics"][0]["code"], "relay::expect");
    let text = Relay::new()
        .current_dir(&r.dir)
        .args(&["run", "mission.relay"])
        .code(1)
        .stderr_has("m/s, not < 1 m/s")
        .run();
    assert!(text.stderr.contains("mission.relay:6:1"), "{}", text.stderr);
}

#[test]
fn regress_relay_test_reports_each_script_and_the_totals() {
    let d = scratch("mt_folder");
    write(&d, "pass.relay", &hop("expect vrel < 1 km/s\n"));
    write(
        &d,
        "fail.relay",
        &hop("expect vrel < 1 m/s\nexpect miss < 1 mm\n"),
    );
    write(
        &d,
        "broken.relay",
        "station S1 { a: 8000 qq, mass: 1 kg }\nexpect miss < 1 mm\n",
    );
    write(&d, "plain.relay", &hop(""));
    std::fs::create_dir_all(d.join("sub")).unwrap();
    write(
        &d.join("sub"),
        "deep.relay",
        &hop("expect mission_time < 1 day\n"),
    );
    let r = Relay::new().current_dir(&d).args(&["test"]).code(1).run();
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert!(
        lines[0].starts_with("FAILED  broken.relay: broken.relay:1:"),
        "{}",
        r.stdout
    );
    assert!(
        lines[1].starts_with("FAILED  fail.relay: line 6: expect vrel < 1 m/s: got 204."),
        "{}",
        r.stdout
    );
    assert_eq!(lines[2], "ok      pass.relay");
    assert_eq!(lines[3], "ok      sub/deep.relay");
    assert!(
        !r.stdout.contains("plain.relay"),
        "a script without expect or snapshot is not a test"
    );
    assert!(r.stdout.contains("unknown unit `qq`"), "{}", r.stdout);
    assert!(r.stdout.ends_with("\n2 passed, 2 failed\n"), "{}", r.stdout);
    // A filter, and a file named without anything to test: skipped.
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--filter", "pass"])
        .code(0)
        .stdout("ok      pass.relay\n\n1 passed, 0 failed\n")
        .run();
    Relay::new()
        .current_dir(&d)
        .args(&["test", "plain.relay", "pass.relay"])
        .code(0)
        .stdout_has("skipped plain.relay: nothing to test")
        .stdout_has("1 passed, 0 failed, 1 skipped")
        .run();
    // Nothing to test at all is an error, not a silent pass.
    let empty = scratch("mt_empty");
    Relay::new()
        .current_dir(&empty)
        .args(&["test"])
        .code(1)
        .stderr_has("nothing to test")
        .run();
}

#[test]
fn regress_bless_then_pass_then_a_changed_mission_names_the_quantity() {
    let d = scratch("mt_bless");
    write(&d, "m.relay", &hop(""));
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless", "m.relay"])
        .code(0)
        .stdout("ok      m.relay\nblessed m.snapshot.json (new)\n\n1 passed, 0 failed\n")
        .run();
    // Found in the folder now that it has a snapshot, and it passes; blessing again
    // changes nothing.
    Relay::new()
        .current_dir(&d)
        .args(&["test"])
        .code(0)
        .stdout("ok      m.relay\n\n1 passed, 0 failed\n")
        .run();
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless"])
        .code(0)
        .stdout("ok      m.relay\n\n1 passed, 0 failed\n")
        .run();
    // A heavier payload moves the stations: the report names the quantities.
    write(
        &d,
        "m.relay",
        &hop("").replace("mass: 10 kg", "mass: 11 kg"),
    );
    let r = Relay::new().current_dir(&d).args(&["test"]).code(1).run();
    assert!(r.stdout.contains("FAILED  m.relay: "), "{}", r.stdout);
    assert!(
        r.stdout.contains("  costs.energy_km2_s2: expected "),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("tolerance"), "{}", r.stdout);
    assert!(
        r.stdout.contains("... and "),
        "at most a few lines: {}",
        r.stdout
    );
    // A script's own tolerance decides, and the command line's too.
    write(
        &d,
        "m.relay",
        &format!(
            "set snapshot {{ rtol: 0.5, atol: 1e-9 }}\n{}",
            hop("").replace("mass: 10 kg", "mass: 11 kg")
        ),
    );
    Relay::new().current_dir(&d).args(&["test"]).code(0).run();
    // The command line's tolerance: a snapshot one part in a million off fails by default
    // and passes at --rtol 1e-5.
    write(&d, "m.relay", &hop(""));
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless"])
        .code(0)
        .run();
    let snap = d.join("m.snapshot.json");
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&snap).unwrap()).unwrap();
    j["mission_time_s"] = (j["mission_time_s"].as_f64().unwrap() * (1.0 + 1e-6)).into();
    std::fs::write(&snap, j.to_string()).unwrap();
    Relay::new()
        .current_dir(&d)
        .args(&["test"])
        .code(1)
        .stdout_has("  mission_time_s: expected ")
        .run();
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--rtol", "1e-5"])
        .code(0)
        .run();
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--rtol", "-1"])
        .code(2)
        .run();
}

#[test]
fn regress_a_corrupt_or_missing_snapshot_is_a_failure_with_its_cause() {
    let d = scratch("mt_corrupt");
    write(&d, "m.relay", &hop("expect miss < 1 mm\n"));
    write(&d, "m.snapshot.json", "{ \"status\": ");
    Relay::new()
        .current_dir(&d)
        .args(&["test"])
        .code(1)
        .stdout_has("the snapshot m.snapshot.json is not JSON")
        .run();
    // Blessing mends it.
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless"])
        .code(0)
        .stdout_has("blessed m.snapshot.json (changed)")
        .run();
    // A snapshot that is a FIFO is refused, never waited on.
    std::fs::remove_file(d.join("m.snapshot.json")).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(d.join("m.snapshot.json"))
        .status()
        .unwrap();
    assert!(made.success());
    Relay::new()
        .current_dir(&d)
        .args(&["test"])
        .code(1)
        .stdout_has("the snapshot cannot be read")
        .run();
    // A snapshot that is a folder cannot be read or written over.
    std::fs::remove_file(d.join("m.snapshot.json")).unwrap();
    std::fs::create_dir(d.join("m.snapshot.json")).unwrap();
    let r = Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless"])
        .code(1)
        .run();
    assert!(r.stdout.contains("FAILED  m.relay"), "{}", r.stdout);
}

#[test]
fn regress_parallel_runs_print_what_one_worker_prints_and_junit_lists_every_script() {
    let d = scratch("mt_parallel");
    for k in 0..8 {
        let expect = if k % 3 == 0 {
            "expect vrel < 1 m/s\n"
        } else {
            "expect vrel < 1 km/s\n"
        };
        write(&d, &format!("m{k}.relay"), &hop(expect));
    }
    let one = Relay::new()
        .current_dir(&d)
        .args(&["test", "-j", "1"])
        .code(1)
        .run();
    let four = Relay::new()
        .current_dir(&d)
        .args(&["test", "-j", "4", "--junit", "out.xml"])
        .code(1)
        .run();
    assert_eq!(one.stdout, four.stdout);
    assert!(
        one.stdout.ends_with("5 passed, 3 failed\n"),
        "{}",
        one.stdout
    );
    let xml = std::fs::read_to_string(d.join("out.xml")).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), 8);
    assert_eq!(xml.matches("<failure ").count(), 3);
    assert!(xml.contains("&lt; 1 m/s"), "escaped: {xml}");
    // The JUnit file is an output: it may not be one of the scripts.
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--junit", "m1.relay"])
        .code(1)
        .stderr_has("m1.relay")
        .run();
}

#[test]
fn val_every_example_meets_the_thesis_and_the_readme() {
    let r = Relay::new().args(&["test", "examples"]).run();
    assert_eq!(r.code, 0, "{}", r.stdout);
    let examples = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "relay"))
        })
        .count();
    assert!(
        r.stdout.contains(&format!("{examples} passed, 0 failed")),
        "every example carries expectations: {}",
        r.stdout
    );
}

#[test]
fn regress_old_spellings_are_read_and_named() {
    let d = scratch("mt_renamed");
    // A snapshot of an older relay, `NAME.golden.json`, is read and blessed where it is.
    write(&d, "m.relay", &hop("set golden { rtol: 1e-6 }\n"));
    Relay::new()
        .current_dir(&d)
        .args(&["test", "--bless", "m.relay"])
        .code(0)
        .run();
    let new = d.join("m.snapshot.json");
    let old = d.join("m.golden.json");
    std::fs::rename(&new, &old).unwrap();
    Relay::new()
        .current_dir(&d)
        .args(&["test", "m.relay"])
        .code(0)
        .stdout_has("1 passed, 0 failed")
        .run();
    assert!(
        !new.exists(),
        "the old snapshot serves: nothing new is written"
    );
    // `set golden` and `kind: tether` still read, each with the warning that names the
    // new word.
    let r = Relay::new()
        .current_dir(&d)
        .args(&["check", "m.relay"])
        .code(0)
        .run();
    assert!(
        r.stderr.contains("`golden` is now written `snapshot`"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("relay::renamed"), "{}", r.stderr);
    write(
        &d,
        "t.relay",
        &hop("set thruster { kind: tether, power: 10 kW, efficiency: 33.5 uN/W }\n"),
    );
    let r = Relay::new()
        .current_dir(&d)
        .args(&["check", "t.relay"])
        .code(0)
        .run();
    assert!(
        r.stderr
            .contains("`tether` is now written `electrodynamic`"),
        "{}",
        r.stderr
    );
}

#[test]
fn regress_junit_tells_errors_from_failures_with_times_and_files() {
    let d = scratch("mt_junit");
    write(&d, "pass.relay", &hop("expect vrel < 1 km/s\n"));
    write(&d, "fail.relay", &hop("expect vrel < 1 m/s\n"));
    // A script that no longer checks: an error of the run, not a failed expectation.
    write(
        &d,
        "broken.relay",
        &hop("expect vrel < 1 m/s\nstation S1 { a: 1 km }\n"),
    );
    Relay::new()
        .current_dir(&d)
        .args(&[
            "test",
            "--junit",
            "out.xml",
            "pass.relay",
            "fail.relay",
            "broken.relay",
        ])
        .code(1)
        .run();
    let xml = std::fs::read_to_string(d.join("out.xml")).unwrap();
    assert!(
        xml.contains("tests=\"3\" failures=\"1\" errors=\"1\" skipped=\"0\""),
        "{xml}"
    );
    assert_eq!(
        xml.matches("<error message=\"broken.relay: ").count(),
        1,
        "{xml}"
    );
    assert_eq!(
        xml.matches("<failure message=\"fail.relay: ").count(),
        1,
        "{xml}"
    );
    assert_eq!(
        xml.matches(" time=\"").count(),
        5,
        "every case and both suites: {xml}"
    );
    assert!(xml.contains("file=\"pass.relay\""), "{xml}");
    // Each text starts with its file.
    assert!(xml.contains("\">fail.relay\nline "), "{xml}");
}

#[test]
fn regress_expectations_speak_in_the_units_they_were_written_in() {
    let d = scratch("mt_units");
    write(
        &d,
        "m.relay",
        &hop("expect miss = 18 m within 2 m\nexpect station S1 e > 50 %\n"),
    );
    let r = Relay::new()
        .current_dir(&d)
        .args(&["run", "m.relay"])
        .code(1)
        .run();
    assert!(
        r.stderr.contains("m, not = 18 m within 2 m"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("%, not > 50 %"), "{}", r.stderr);
    assert!(!r.stderr.contains("0.018000000000000002"), "{}", r.stderr);
    let t = Relay::new()
        .current_dir(&d)
        .args(&["test", "m.relay"])
        .code(1)
        .run();
    assert!(
        t.stdout.contains("expect miss = 18 m within 2 m: got "),
        "{}",
        t.stdout
    );
}

#[test]
fn regress_relay_test_checks_the_expectations_of_a_used_file() {
    let d = scratch("mt_used");
    // The network and its expectation in one file, a script that only uses it.
    write(&d, "net.relay", &hop("expect vrel < 1 m/s\n"));
    write(&d, "m.relay", "use \"net.relay\"\n");
    let r = Relay::new()
        .current_dir(&d)
        .args(&["test", "m.relay"])
        .code(1)
        .run();
    assert!(
        r.stdout
            .contains("FAILED  m.relay: line 6: expect vrel < 1 m/s"),
        "{}",
        r.stdout
    );
    // The folder: both are tests now, as `relay run` would check both.
    let r = Relay::new().current_dir(&d).args(&["test"]).code(1).run();
    assert!(r.stdout.ends_with("0 passed, 2 failed\n"), "{}", r.stdout);
    let run = Relay::new()
        .current_dir(&d)
        .args(&["run", "m.relay"])
        .code(1)
        .run();
    assert!(run.stderr.contains("expectation failed"), "{}", run.stderr);
}
