//! Network design: the designed network beats the thesis's spacings on the base case's
//! traffic, stays within its range, and the script written for it reproduces its cost.

use crate::builder::Relay;
use std::path::Path;

fn relay(args: &[&str]) -> (String, String, i32) {
    let r = Relay::new().args(args).run();
    (r.stdout, r.stderr, r.code)
}

fn energy_of(stdout: &str, label: &str) -> f64 {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(label))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no `{label}` in {stdout}"))
}

/// The script `--out` wrote solves to the energy cost the design reported.
fn assert_reproduces(script: &Path, designed: f64) {
    let (again, err, code) = relay(&["run", script.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let reproduced = energy_of(&again, "energy [km2/s2]");
    assert!(
        (reproduced / designed - 1.0).abs() < 1e-5,
        "{reproduced} vs {designed}"
    );
}

#[test]
fn val_designed_network_beats_both_thesis_spacings_and_reproduces() {
    let (out, err, code) = relay(&["run", "examples/network_design.relay", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let designed = j["costs"]["energy_km2_s2"].as_f64().unwrap();
    let before = j["optimization"]["cost_before"].as_f64().unwrap();
    // The thesis's equal-delta-v network is the script's own (its estimate is `before`);
    // the equal-energy network between the same ends, with the same traffic:
    let dir = std::env::temp_dir().join(format!("relay_net_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ee = dir.join("ee.relay");
    std::fs::write(
        &ee,
        "use std/earth\nuse std/thesis\n\
         network S { spacing: energy, first: 8946.5 km, last: 49653 km, count: 5,\n\
         u: [45 deg, 45 deg, 45 deg, 45 deg, 60 deg], mass: [990 kg, 1000 kg, 1000 kg, 1000 kg, 990 kg] }\n\
         traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5 }\n\
         simulate\nreport costs\n",
    )
    .unwrap();
    let (out_ee, err, code) = relay(&["run", ee.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let equal_energy = energy_of(&out_ee, "energy [km2/s2]");
    eprintln!("equal dv {before:.4e}, equal energy {equal_energy:.4e}, designed {designed:.4e}");
    assert!(designed < 0.5 * before.min(equal_energy), "{designed}");
    // The designed radii stay within 30 % of the script's, the ends do not move.
    let (text, _, _) = relay(&["run", "examples/network_design.relay"]);
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip_while(|l| !l.starts_with("== designed network"))
        .skip(2)
        .take(5)
        .map(|l| {
            let f: Vec<f64> = l
                .split_whitespace()
                .skip(1)
                .take(2)
                .map(|x| x.parse().unwrap())
                .collect();
            (f[0], f[1])
        })
        .collect();
    assert_eq!(rows.len(), 5);
    for (k, (a0, a)) in rows.iter().enumerate() {
        assert!(
            (a / a0 - 1.0).abs() <= 0.3 + 1e-12,
            "S{}: {a} vs {a0}",
            k + 1
        );
        if k == 0 || k == 4 {
            assert_eq!(a0, a);
        }
    }
    // The written script solves to the reported cost.
    let script = dir.join("designed.relay");
    let (_, err, code) = relay(&[
        "run",
        "examples/network_design.relay",
        "--out",
        script.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_reproduces(&script, designed);
}

/// The `== designed network` rows: scripted and designed a, then (with masses) the
/// scripted and designed mass.
fn designed_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip_while(|l| !l.starts_with("== designed network"))
        .skip(2)
        .take_while(|l| !l.is_empty())
        .map(|l| {
            l.split_whitespace()
                .skip(1)
                .filter(|x| *x != "%")
                .filter_map(|x| x.parse().ok())
                .collect()
        })
        .collect()
}

#[test]
fn val_network_design_of_masses_stays_in_range_beats_the_heaviest_corner_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("relay_net_m_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = crate::builder::without_expectations(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/network_design.relay"),
        )
        .unwrap(),
    );
    let with = |optimize: &str, masses: Option<(&str, &str)>| {
        let mut text = base.replace(
            "optimize network { vary: [S2, S3, S4], range: 30 %, seed: 1 }",
            optimize,
        );
        if let Some((m990, m1000)) = masses {
            text = text
                .replace("mass: 990 kg", &format!("mass: {m990}"))
                .replace("mass: 1000 kg", &format!("mass: {m1000}"));
        }
        text
    };
    // Masses alone, every station within 30 %.
    let f = dir.join("masses.relay");
    std::fs::write(
        &f,
        with(
            "optimize network { masses: [S1, S2, S3, S4, S5], mass_range: 30 %, seed: 1 }",
            None,
        ),
    )
    .unwrap();
    let out_path = dir.join("designed.relay");
    let (out, err, code) = relay(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let designed = energy_of(&out, "after");
    let rows = designed_rows(&out);
    assert_eq!(rows.len(), 5, "{out}");
    for (k, r) in rows.iter().enumerate() {
        // a unchanged; mass within 30 % of the script's.
        assert_eq!(r[0], r[1], "S{}: {r:?}", k + 1);
        assert!(
            (r[4] / r[3] - 1.0).abs() <= 0.3 + 1e-12,
            "S{}: {r:?}",
            k + 1
        );
    }
    // The corner where every station is 30 % heavier, solved on its own: the search,
    // which can reach it, must do at least as well.
    let heavy = dir.join("heavy.relay");
    std::fs::write(&heavy, with("report costs", Some(("1287 kg", "1300 kg")))).unwrap();
    let (out_heavy, err, code) = relay(&["run", heavy.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let corner = energy_of(&out_heavy, "energy [km2/s2]");
    eprintln!("masses designed {designed:.5e}, heaviest corner {corner:.5e}");
    assert!(designed <= corner, "{designed} vs {corner}");
    // The written script has the designed masses and solves to the reported cost.
    let written = std::fs::read_to_string(&out_path).unwrap();
    for (k, r) in rows.iter().enumerate() {
        let line = written
            .lines()
            .find(|l| l.starts_with(&format!("station S{} ", k + 1)))
            .unwrap();
        let m: f64 = line
            .split("mass: ")
            .nth(1)
            .and_then(|v| v.split(" kg").next())
            .and_then(|v| v.parse().ok())
            .unwrap();
        assert!((m - r[4]).abs() < 1e-3, "S{}: {m} vs {}", k + 1, r[4]);
    }
    assert_reproduces(&out_path, designed);
}

#[test]
fn regress_network_design_diagnostics() {
    let dir = std::env::temp_dir().join(format!("relay_net_err_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.relay");
    std::fs::write(
        &f,
        "use std/earth\nnetwork S { spacing: dv, first: 8946.5 km, dv: 0.5 km/s, count: 3, mass: 1000 kg }\n\
         traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S3 }\n\
         optimize network { range: 95 % }\n",
    )
    .unwrap();
    let (_, err, code) = relay(&["check", f.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("needs the stations to vary"), "{err}");
    std::fs::write(
        &f,
        "use std/earth\nnetwork S { spacing: dv, first: 8946.5 km, dv: 0.5 km/s, count: 3, mass: 1000 kg }\n\
         traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S3 }\n\
         optimize energy { vary: [S2] }\n",
    )
    .unwrap();
    let (_, err, code) = relay(&["check", f.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("`vary` is for `optimize network`"), "{err}");
}

/// `optimize propellant` (and network design for it) minimizes what `report restore`
/// totals: the reported optimum is the restore propellant of the plan it returns.
#[test]
fn val_propellant_objective_is_the_restore_total_and_goes_down() {
    let dir = std::env::temp_dir().join(format!("relay_prop_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, from, to) in [
        (
            "plan",
            "optimize_base_case.relay",
            (
                "optimize energy { method: de",
                "optimize propellant { method: de",
            ),
        ),
        (
            "network",
            "network_design.relay",
            (
                "optimize network {",
                "optimize network { objective: propellant,",
            ),
        ),
    ] {
        let text = crate::builder::without_expectations(
            &std::fs::read_to_string(root.join("examples").join(from)).unwrap(),
        );
        assert!(text.contains(to.0), "{from}");
        // The examples `use` only the standard library, so they run from anywhere.
        let path = dir.join(format!("{name}.relay"));
        std::fs::write(&path, text.replace(to.0, to.1)).unwrap();
        let (out, err, code) = relay(&["run", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{name}: {err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        let o = &j["optimization"];
        assert_eq!(o["objective"], "propellant");
        let (before, after) = (
            o["cost_before"].as_f64().unwrap(),
            o["cost_after"].as_f64().unwrap(),
        );
        assert!(after < before, "{name}: {before} -> {after}");
        let restored = j["restore"]["propellant_kg"].as_f64().unwrap();
        assert!(
            (restored - after).abs() <= 1e-12 * after,
            "{name}: {restored} vs {after}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
