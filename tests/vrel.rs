//! Throws by a prescribed v_rel: the v_rel asked for is reproduced at ejection to 1e-9
//! km/s under both gravity models, the shortest tof is the first one that gives it, and
//! an unreachable v_rel is a diagnostic with the reachable range.

use crate::builder::Relay;

fn run(script: &str, args: &[&str]) -> (serde_json::Value, String, i32) {
    let r = Relay::new()
        .script(script)
        .args(&["run", "mission.relay"])
        .args(args)
        .run();
    let json = serde_json::from_str(&r.stdout).unwrap_or(serde_json::Value::Null);
    (json, r.stderr, r.code)
}

const NETWORK: &str = "use std/earth\nuse std/thesis\n\
    station S1 { a: dv1, u: u_inner, mass: 990 kg }\n\
    station S2 { a: dv2, u: u_inner, mass: 1000 kg }\n\
    station S3 { a: dv3, u: u_inner, mass: 1000 kg }\n\
    payload P { mass: 10 kg, at: S1 }\npayload Q { mass: 10 kg, at: S3 }\n";

const PLAN: &str = "eject P to S2 after 20268 s vrel 0.52 km/s\n\
    eject P to S3 after 3000 s vrel 0.6 km/s vrel_tof longest\n\
    eject Q to S2 after hohmann vrel 0.55 km/s\nsimulate\n";

fn ejection_vrels(j: &serde_json::Value) -> Vec<(String, f64, f64)> {
    j["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "ejection")
        .map(|e| {
            (
                e["payload"].as_str().unwrap().to_string(),
                e["time_s"].as_f64().unwrap(),
                e["v_rel_km_s"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn val_prescribed_vrel_is_reproduced_to_1e9_under_both_models() {
    for gravity in ["", "set gravity j2\n"] {
        let script = format!("{NETWORK}{gravity}{PLAN}");
        let (j, err, code) = run(&script, &["--json"]);
        assert_eq!(code, 0, "{err}");
        let got = ejection_vrels(&j);
        let want = [("P", 0.52), ("Q", 0.55), ("P", 0.6)];
        assert_eq!(got.len(), 3);
        for ((p, _, v), (wp, wv)) in got.iter().zip(want) {
            assert_eq!(p, wp);
            assert!((v - wv).abs() < 1e-9, "{gravity}{p}: {v} vs {wv}");
        }
        // Every catch still meets its station.
        let max_miss = j["convergence"]["max_miss_km"].as_f64().unwrap();
        assert!(max_miss <= 1e-6, "{max_miss}");
    }
}

#[test]
fn val_shortest_tof_is_the_first_that_gives_the_vrel() {
    // The same throw with the tof the solver found, and with given tofs just shorter:
    // every shorter tof throws faster (the v_rel falls as the tof grows up to the root).
    let script = format!("{NETWORK}eject P to S2 after 20268 s vrel 0.52 km/s\nsimulate\n");
    let (j, err, code) = run(&script, &["--json"]);
    assert_eq!(code, 0, "{err}");
    let ev = &j["events"][1];
    let tof = ev["time_s"].as_f64().unwrap() - 20268.0;
    for k in 1..=20 {
        let shorter = tof * (1.0 - 0.04 * k as f64);
        let s = format!("{NETWORK}eject P to S2 after 20268 s tof {shorter} s\nsimulate\n");
        let (j, err, code) = run(&s, &["--json"]);
        assert_eq!(code, 0, "{err}");
        let v = ejection_vrels(&j)[0].2;
        assert!(v > 0.52, "tof {shorter}: v_rel {v} is not above 0.52");
    }
    // The longest branch lies further out.
    let s =
        format!("{NETWORK}eject P to S2 after 20268 s vrel 0.52 km/s vrel_tof longest\nsimulate\n");
    let (j2, _, code) = run(&s, &["--json"]);
    assert_eq!(code, 0);
    let tof_long = j2["events"][1]["time_s"].as_f64().unwrap() - 20268.0;
    assert!(tof_long > tof, "{tof_long} vs {tof}");
    assert!((ejection_vrels(&j2)[0].2 - 0.52).abs() < 1e-9);
}

#[test]
fn regress_unreachable_vrel_is_a_diagnostic_with_the_range() {
    let script = format!("{NETWORK}eject Q to S2 after 1000 s vrel 0.3 km/s\nsimulate\n");
    let (_, err, code) = run(&script, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("no transfer gives v_rel = 0.3 km/s"), "{err}");
    assert!(err.contains("its v_rel ranges from"), "{err}");
    assert!(err.contains("help:"), "{err}");
    let both = format!("{NETWORK}eject P to S2 after 100 s tof 5000 s vrel 0.5 km/s\nsimulate\n");
    let (_, err, code) = run(&both, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("give either `tof` or `vrel`"), "{err}");
}

/// `optimize` with prescribed-v_rel throws searches only their ejection times: the
/// optimized plan still throws at the v_rel asked for, costs no more than the plan it
/// started from, and is the same for the same seed.
#[test]
fn val_optimize_keeps_prescribed_vrels_and_lowers_the_cost() {
    let plan = "eject P to S2 after 20268 s vrel 0.52 km/s\n\
        eject P to S3 after 3000 s tof hohmann\n\
        eject Q to S2 after hohmann vrel 0.55 km/s\n\
        optimize energy { method: de, seed: 4, evaluations: 300, margin: 5 % }\nsimulate\n";
    let script = format!("{NETWORK}{plan}");
    let (j, err, code) = run(&script, &["--json"]);
    assert_eq!(code, 0, "{err}");
    let o = &j["optimization"];
    let (before, after) = (
        o["cost_before"].as_f64().unwrap(),
        o["cost_after"].as_f64().unwrap(),
    );
    assert!(after <= before, "{before} -> {after}");
    assert!((j["costs"]["energy_km2_s2"].as_f64().unwrap() - after).abs() <= 1e-12 * after);
    let got = ejection_vrels(&j);
    for (p, v) in [("P", 0.52), ("Q", 0.55)] {
        let e = got.iter().find(|(q, _, _)| q == p).unwrap();
        assert!((e.2 - v).abs() < 1e-9, "{p}: {} vs {v}", e.2);
    }
    let (again, _, _) = run(&script, &["--json"]);
    assert_eq!(again["costs"], j["costs"]);
    // Designing a network around such throws is refused, at the statement.
    let design = format!(
        "{NETWORK}eject P to S2 after 20268 s vrel 0.52 km/s\noptimize network {{ vary: [S2] }}\nsimulate\n"
    );
    let (_, err, code) = run(&design, &[]);
    assert_eq!(code, 1);
    assert!(
        err.contains("cannot design around prescribed-v_rel throws"),
        "{err}"
    );
}

const TRAFFIC: &str = "use std/earth\nuse std/thesis\n\
    station S1 { a: dv1, u: u_inner, mass: 990 kg }\n\
    station S2 { a: dv2, u: u_inner, mass: 1000 kg }\n\
    station S3 { a: dv3, u: u_inner, mass: 1000 kg }\n\
    station S4 { a: dv4, u: u_inner, mass: 1000 kg }\n\
    station S5 { a: dv5, u: u_outer, mass: 990 kg }\n";

/// `traffic ... { vrel: ... }`: every throw of the generated plan leaves at that v_rel,
/// under both models, in a single mission and cycle by cycle in a campaign; a v_rel below
/// the Hohmann delta-v is a diagnostic naming the least that reaches.
#[test]
fn val_traffic_at_a_fixed_launcher_vrel() {
    for gravity in ["", "set gravity j2\n"] {
        for repeat in ["", ", every: 3 day, cycles: 3"] {
            let script = format!(
                "{TRAFFIC}{gravity}traffic staggered {{ raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5, vrel: 0.6 km/s{repeat} }}\nsimulate\n"
            );
            let (j, err, code) = run(&script, &["--json"]);
            assert_eq!(code, 0, "{gravity}{repeat}: {err}");
            let got = ejection_vrels(&j);
            assert_eq!(got.len(), if repeat.is_empty() { 8 } else { 24 });
            for (p, t, v) in &got {
                assert!((v - 0.6).abs() < 1e-9, "{gravity}{repeat}{p} at {t}: {v}");
            }
            let miss = j["convergence"]["max_miss_km"].as_f64().unwrap();
            assert!(miss <= 1e-6, "{gravity}{repeat}: {miss}");
        }
    }
    let script = format!(
        "{TRAFFIC}traffic staggered {{ raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5, vrel: 0.3 km/s }}\nsimulate\n"
    );
    let (_, err, code) = run(&script, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("needs at least 0.5000 km/s"), "{err}");
    assert!(err.contains("give `vrel` at least 0.5000 km/s"), "{err}");
}

/// A hop whose v_rel has its minimum near 0.512 km/s (two-body) and 0.518 km/s (J2).
const NEAR_MINIMUM: &str = "use std/earth\n\
    station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n\
    station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\n\
    payload A { mass: 10 kg, at: S1 }\n";

#[test]
fn hostile_vrel_near_the_minimum_is_hit_or_refused_never_replaced() {
    for (gravity, reachable, unreachable) in [
        ("", [0.5124, 0.513, 0.52], 0.5122),
        ("set gravity j2\n", [0.5184, 0.519, 0.52], 0.518),
    ] {
        for v in reachable {
            let s = format!(
                "{gravity}{NEAR_MINIMUM}eject A to S2 after 20500 s vrel {v} km/s\nsimulate\n"
            );
            let (j, err, code) = run(&s, &["--json"]);
            assert_eq!(code, 0, "{gravity}{v}: {err}");
            let got = ejection_vrels(&j);
            assert!(
                (got[0].2 - v).abs() < 1e-9,
                "{gravity}{v}: thrown at {}",
                got[0].2
            );
        }
        let s = format!(
            "{gravity}{NEAR_MINIMUM}eject A to S2 after 20500 s vrel {unreachable} km/s\nsimulate\n"
        );
        let (_, err, code) = run(&s, &[]);
        assert_eq!(code, 1, "{gravity}{unreachable} was accepted");
        assert!(err.contains("its v_rel ranges from 0.51"), "{err}");
        assert!(
            !err.contains("shooting") && !err.contains("Lambert"),
            "{err}"
        );
    }
}

#[test]
fn hostile_an_absolute_throw_after_a_vrel_throw_stays_at_its_epoch() {
    let plan = "set epoch 2031-03-20T10:00:00 UTC\n".to_string()
        + NEAR_MINIMUM
        + "eject A to S2 after 20500 s vrel 0.6 km/s\n\
           eject A to S1 at 2031-03-21T12:00:00 UTC tof 4 h\nsimulate\n";
    let (j, err, code) = run(&plan, &["--json"]);
    assert_eq!(code, 0, "{err}");
    let second = j["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "ejection")
        .nth(1)
        .unwrap()
        .clone();
    // 2031-03-21T12:00:00 UTC is 93600 s after the epoch.
    assert!(
        (second["time_s"].as_f64().unwrap() - 93_600.0).abs() < 1e-6,
        "{second}"
    );
    assert!(
        second["epoch"]
            .as_str()
            .unwrap()
            .starts_with("2031-03-21T12:00:00.000"),
        "{second}"
    );
    // The solved throw arrives at t = 24206 s, before the Hohmann guess (25925 s): an `at`
    // between the two is flown; one before the solved arrival is refused.
    let between = plan.replace("2031-03-21T12:00:00", "2031-03-20T16:55:00");
    let (_, err, code) = run(&between, &[]);
    assert_eq!(code, 0, "{err}");
    let before = plan.replace("2031-03-21T12:00:00", "2031-03-20T16:00:00");
    let (_, err, code) = run(&before, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("comes before the"), "{err}");
}
