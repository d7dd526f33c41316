//! Network design: the designed network beats the thesis's spacings on the base case's
//! traffic, stays within its range, and the script written for it reproduces its cost.

use std::path::Path;
use std::process::Command;

fn relay(args: &[&str]) -> (String, String, i32) {
    let out = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code().unwrap_or(-1),
    )
}

fn energy_of(stdout: &str, label: &str) -> f64 {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(label))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no `{label}` in {stdout}"))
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
    let (again, err, code) = relay(&["run", script.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let reproduced = energy_of(&again, "energy [km2/s2]");
    assert!(
        (reproduced / designed - 1.0).abs() < 1e-5,
        "{reproduced} vs {designed}"
    );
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
        let text = std::fs::read_to_string(root.join("examples").join(from)).unwrap();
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
