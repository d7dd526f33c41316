//! Hostile plans at relay's limits: a mission summed past its length, release sigmas as
//! long as the flights, pickups no plan meets, and campaigns that burn their stations
//! down or fail late. Each gets a diagnostic that says so; none runs silently wrong.

use super::{relay_in, scratch, write};

const CAMPAIGN: &str = "use std/earth
use std/thesis
set thruster { isp: 3 s, thrust: 0.5 N }
station S1 { a: dv1, u: u_inner, mass: 1000 kg }
station S2 { a: dv2, u: u_inner, mass: 1000 kg }
station S3 { a: dv3, u: u_inner, mass: 1000 kg }
station S4 { a: dv4, u: u_inner, mass: 1000 kg }
station S5 { a: dv5, u: u_outer, mass: 1000 kg }
traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5, every: 4 day, cycles: CYCLES }
maintain { when: every_cycle }
simulate
";

/// The text of `examples/NAME.relay`.
fn example(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{name}.relay"));
    std::fs::read_to_string(path).unwrap()
}

/// The example's script without its expectations and pickup limit (for variations that
/// would break them).
fn without_expectations(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with("expect") && !l.starts_with("limit"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Diagnostics flattened to one line of words (miette wraps and frames them).
fn flat(text: &str) -> String {
    text.replace(['│', '×', '⚠'], " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn hostile_a_sum_of_waits_cannot_carry_a_mission_past_its_limit() {
    // 2000 waits of 1e10 s, each within the limit of a wait, reached the year 635775.
    let d = scratch("sum_of_waits");
    let mut s = String::from(
        "use std/earth\nstation S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\nstation S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\n",
    );
    for k in 0..2000 {
        let to = if k % 2 == 0 { "S2" } else { "S1" };
        s.push_str(&format!("eject A to {to} after 4e9 s tof 20000 s\n"));
    }
    s.push_str("simulate\n");
    write(&d, "long.relay", &s);
    let r = relay_in(&d, &["run", "long.relay", "--json"], None);
    assert_eq!(r.code, 1);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let diag = &j["diagnostics"][0];
    assert!(
        diag["message"]
            .as_str()
            .unwrap()
            .contains("relay's limit of 1e10 s"),
        "{diag}"
    );
    // The third operation is where the sum passes it.
    assert_eq!(diag["line"], 7, "{diag}");
}

#[test]
fn hostile_a_release_sigma_as_long_as_the_flight_is_warned_of() {
    let d = scratch("release_sigma");
    let base = example("base_case_dispersion");
    write(&d, "ok.relay", &base);
    let r = relay_in(&d, &["run", "ok.relay"], None);
    assert!(!r.stderr.contains("release sigma"), "{}", r.stderr);
    write(
        &d,
        "wide.relay",
        &base.replace("release: 1 ms", "release: 1 h"),
    );
    let r = relay_in(&d, &["run", "wide.relay"], None);
    let text = flat(&r.stderr);
    assert!(
        text.contains("a release sigma of 3600 s is not small against"),
        "{text}"
    );
}

#[test]
fn hostile_a_pickup_no_plan_meets_is_named_in_the_optimizer_s_help() {
    let d = scratch("pickup_limit");
    let base = example("base_case_dispersion");
    let kept: String = base
        .lines()
        .filter(|l| {
            !l.starts_with("expect") && !l.starts_with("correct") && !l.starts_with("limit")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    write(
        &d,
        "opt.relay",
        &format!("{kept}limit pickup 99.9 %\noptimize energy {{ evaluations: 100, seed: 1 }}\n"),
    );
    let r = relay_in(&d, &["run", "opt.relay"], None);
    assert_eq!(r.code, 1);
    let text = flat(&r.stderr);
    assert!(
        text.contains("`limit pickup 99.9 %` no plan meets"),
        "{text}"
    );
    assert!(text.contains("corrections"), "{text}");
}

#[test]
fn hostile_a_campaign_that_burns_its_stations_down_says_so() {
    let d = scratch("burn_down");
    // Four cycles solve, with a warning for each station that burned most of itself.
    write(&d, "four.relay", &CAMPAIGN.replace("CYCLES", "4"));
    let r = relay_in(&d, &["run", "four.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    let text = flat(&r.stderr);
    assert!(
        text.contains("station S3 burns 999.9 kg of propellant restoring its orbit"),
        "{text}"
    );
    // Ten do not: the failure of cycle 5 reports the four that worked, and why it failed.
    write(&d, "ten.relay", &CAMPAIGN.replace("CYCLES", "10"));
    let r = relay_in(&d, &["run", "ten.relay"], None);
    assert_eq!(r.code, 1);
    let text = flat(&r.stderr);
    assert!(text.contains("campaign cycle 5"), "{text}");
    assert!(
        text.contains("cycles 1 to 4 were solved: 8 payloads delivered"),
        "{text}"
    );
    assert!(text.contains("S3 999.9 of 1000 kg"), "{text}");
    assert!(text.contains("likely why this cycle failed"), "{text}");
}

#[test]
fn hostile_expectations_that_cannot_fail_or_cannot_hold_are_named() {
    let d = scratch("vacuous");
    let base = example("base_case_dispersion_plan");
    write(
        &d,
        "v.relay",
        &format!("{base}expect pickup <= 100 %\nexpect miss >= 0 km\nexpect pickup > -5 %\n"),
    );
    let r = relay_in(&d, &["check", "v.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert_eq!(
        flat(&r.stderr).matches("holds for every run").count(),
        3,
        "{}",
        r.stderr
    );
    write(&d, "i.relay", &format!("{base}expect pickup > 200 %\n"));
    let r = relay_in(&d, &["check", "i.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        flat(&r.stderr).contains("no run can meet this expectation"),
        "{}",
        r.stderr
    );
    // A failed pickup speaks in per cent.
    write(&d, "f.relay", &format!("{base}expect pickup > 99.5 %\n"));
    let r = relay_in(&d, &["test", "f.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stdout.contains("expect pickup > 99.5 %: got"),
        "{}",
        r.stdout
    );
}

#[test]
fn hostile_dispersion_text_shows_what_was_written() {
    let d = scratch("dispersion_text");
    let base = example("base_case_dispersion");
    let kept = without_expectations(&base);
    write(
        &d,
        "t.relay",
        &kept.replace(
            "throw: 1 mm/s, release: 1 ms",
            "throw: 1e-9 mm/s, release: 2 s",
        ),
    );
    let r = relay_in(&d, &["run", "t.relay", "--samples", "20"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        r.stdout
            .contains("throw 1.0000e-9 1.0000e-9 1.0000e-9 mm/s"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("release 2 s;"), "{}", r.stdout);
    // The corrected table has its speed columns; intervals sit inside their per cent.
    let corrected = r.stdout.split("corrections at").nth(1).unwrap();
    assert!(
        corrected.contains("speed 1-sigma R S W [mm/s]"),
        "{}",
        r.stdout
    );
    let success = r
        .stdout
        .lines()
        .find(|l| l.starts_with("mission success"))
        .unwrap();
    assert!(success.ends_with("] %"), "{success}");
    assert_eq!(success.matches('%').count(), 1, "{success}");
}

#[test]
fn hostile_a_catch_radius_below_the_tolerance_is_warned_of() {
    let d = scratch("radius_tolerance");
    let base = example("base_case_dispersion");
    write(
        &d,
        "r.relay",
        &base.replace("radius: 10 m", "radius: 0.5 mm"),
    );
    let r = relay_in(&d, &["check", "r.relay"], None);
    assert!(
        flat(&r.stderr).contains("below the coupling tolerance of 0.001 m"),
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_command_lines_that_cannot_work_are_usage_errors() {
    let d = scratch("usage");
    let base = example("base_case_dispersion");
    write(&d, "b.relay", &base);
    let r = relay_in(
        &d,
        &["run", "b.relay", "--samples", "2", "--shard", "3/3"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    // Over the sampled catches kept: named, exit 2, before a sample is flown.
    let mut many = base.replace("simulate", "");
    many = many.replace(
        "traffic staggered { raise: 1, descend: 1,",
        "traffic staggered { raise: 8, descend: 8,",
    );
    write(&d, "many.relay", &format!("{many}simulate\n"));
    let r = relay_in(&d, &["run", "many.relay", "--samples", "1000000"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("over relay's limit of 50000000"),
        "{}",
        r.stderr
    );
    // A merge of a Monte Carlo shard with a sweep's.
    let r = relay_in(
        &d,
        &[
            "run",
            "b.relay",
            "--json",
            "--samples",
            "4",
            "--shard",
            "1/2",
        ],
        None,
    );
    write(&d, "m.json", &r.stdout);
    relay_in(
        &d,
        &[
            "sweep", "b.relay", "--op", "U1", "--vary", "tof", "--step", "0.5", "--csv", "s.csv",
        ],
        None,
    );
    let r = relay_in(&d, &["merge", "m.json", "s.csv"], None);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("`s.csv` is not a shard of the kind of `m.json`"),
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_relay_test_runs_a_script_once_and_names_an_empty_filter() {
    let d = scratch("test_paths");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let coupled = example("coupled");
    write(&d.join("sub"), "c.relay", &coupled);
    std::os::unix::fs::symlink("sub", d.join("link")).unwrap();
    let r = relay_in(&d, &["test", "sub", "link", "sub/c.relay"], None);
    assert!(r.ok(), "{}", r.stdout);
    assert!(r.stdout.contains("1 passed, 0 failed"), "{}", r.stdout);
    let r = relay_in(&d, &["test", "sub", "--filter", "zzz"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("no script's path contains `zzz`"),
        "{}",
        r.stderr
    );
}

#[test]
fn hostile_the_solved_script_keeps_the_dispersion_and_the_expectations() {
    // `relay run --out` wrote the plan without its dispersion, grapples, corrections,
    // limit, expectations, golden tolerances and reports: its run analysed nothing.
    let d = scratch("out_dispersion");
    let base = example("base_case_dispersion");
    let text = base.replace(
        "station S1 { a: dv1, u: u_inner, mass: 990 kg }",
        "station S1 { a: dv1, u: u_inner, mass: 990 kg, catch: { radius: 5 m, speed: 0.2 m/s }, dispersion: { release: 2 ms } }",
    ) + "set snapshot { rtol: 1e-6, atol: 1e-9 }\n";
    assert!(text.contains("catch: { radius: 5 m"), "the example changed");
    write(&d, "a.relay", &text);
    let r = relay_in(&d, &["run", "a.relay", "--out", "b.relay", "--json"], None);
    let a: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let written = std::fs::read_to_string(d.join("b.relay")).unwrap();
    for kept in [
        "dispersion {",
        "set catch {",
        "correct {",
        "limit pickup 99 %",
        "navigation {",
        "aim: station",
        "catch: {",
        "dispersion: {",
        "expect pickup >= 99 %",
        "expect pickup worst >= 99 %",
        "expect correction < 25 mm/s",
        "set snapshot",
        "report costs, stations, dispersion",
    ] {
        assert!(written.contains(kept), "{kept}: {written}");
    }
    let r = relay_in(&d, &["run", "b.relay", "--json"], None);
    let b: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(a["dispersion"], b["dispersion"]);
    // The same expectations, measuring the same (at other lines of the new file).
    let measured = |j: &serde_json::Value| -> Vec<(String, f64, bool)> {
        j["expectations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["quantity"].as_str().unwrap().to_string(),
                    e["got"].as_f64().unwrap(),
                    e["passed"].as_bool().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(measured(&a).len(), 5);
    assert_eq!(measured(&a), measured(&b));
}
