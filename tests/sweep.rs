//! Sensitivity sweeps: the Hohmann point against thesis Table 3, the arc and tof each
//! set as asked, and shards that merge back into the whole sweep.

use super::common;
use common::*;
use relay::engine::*;
use relay::optimize::sweep::{self, Vary};
use std::process::Command;

fn estimator() -> Scenario {
    let mut scn = appendix();
    scn.payloads[0].ops = vec![
        Operation::new(3, Timing::Hohmann, Timing::Hohmann),
        Operation::new(4, Timing::Hohmann, Timing::Hohmann),
    ];
    estimate(&scn).unwrap()
}

#[test]
fn val_hohmann_point_matches_thesis_table_3() {
    // Thesis 4.1.4, Table 3, operation 3 -> 4: origin da -38 km (-0.14 %), de 0.0013804,
    // ejection dv 0.26593 km/s; target da -53 km (-0.15 %), de 0.0014684, attachment dv
    // 0.24498 km/s (a rounded to whole km in the thesis).
    let rows = sweep::sweep(&estimator(), 0, 0, Vary::Both, &[(0, 1.0)]).unwrap();
    let r = &rows[0];
    assert!(
        (r.origin_da_km + 38.0).abs() < 1.0 && (r.target_da_km + 53.0).abs() < 1.0,
        "{r:?}"
    );
    assert!((r.origin_de - 0.0013804).abs() < 3e-4 && (r.target_de - 0.0014684).abs() < 3e-4);
    assert!(
        (r.ejection_dv_km_s - 0.26593).abs() < 3e-3
            && (r.attachment_v_rel_km_s - 0.24498).abs() < 3e-3
    );
    assert!((r.arc_deg - 180.0).abs() < 1e-6);
}

#[test]
fn val_arc_and_tof_are_set_as_asked() {
    let scn = estimator();
    let tof0 = scn.payloads[0].ops[0].tof.seconds().unwrap();
    let vals = sweep::values(0.6, 1.4, 0.1, (1, 1)).unwrap();
    assert_eq!(vals.len(), 9);
    // The first hop meets an unperturbed station: the arc is exactly the fraction of 180 deg.
    for r in sweep::sweep(&scn, 0, 0, Vary::Arc, &vals).unwrap() {
        assert!((r.arc_deg - 180.0 * r.value).abs() < 1e-6, "{r:?}");
        assert_eq!(r.tof_s, tof0);
    }
    for r in sweep::sweep(&scn, 0, 0, Vary::Tof, &vals).unwrap() {
        assert!((r.tof_s - r.value * tof0).abs() < 1e-9 * tof0);
    }
    for r in sweep::sweep(&scn, 0, 0, Vary::Both, &vals).unwrap() {
        assert!(
            (r.arc_deg - 180.0 * r.value).abs() < 1e-6
                && (r.tof_s - r.value * tof0).abs() < 1e-9 * tof0
        );
    }
    // Degradation is smallest at the Hohmann point (thesis 4.1.5's conclusion).
    let rows = sweep::sweep(&scn, 0, 0, Vary::Both, &vals).unwrap();
    let best = rows
        .iter()
        .min_by(|a, b| a.ejection_dv_km_s.total_cmp(&b.ejection_dv_km_s))
        .unwrap();
    assert!((best.value - 1.0).abs() < 1e-9);
}

#[test]
fn regress_shards_merge_into_the_whole_sweep() {
    let dir = std::env::temp_dir().join(format!("relay_sweep_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = env!("CARGO_BIN_EXE_relay");
    let run = |extra: &[&str], csv: &str| {
        let out = Command::new(bin)
            .args([
                "sweep",
                "examples/estimator.relay",
                "--op",
                "P:2",
                "--vary",
                "tof",
                "--from",
                "0.7",
                "--to",
                "1.3",
                "--step",
                "0.05",
            ])
            .args(["--csv", dir.join(csv).to_str().unwrap()])
            .args(extra)
            .current_dir(root)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    // With --csv the rows go to the file only; stdout says where.
    let said = run(&[], "all.csv");
    assert_eq!(
        said.trim(),
        format!("wrote 13 rows to {}", dir.join("all.csv").display())
    );
    for k in 1..=3 {
        run(&["--shard", &format!("{k}/3")], &format!("s{k}.csv"));
    }
    let merged = Command::new(bin)
        .arg("merge")
        .args((1..=3).rev().map(|k| dir.join(format!("s{k}.csv"))))
        .output()
        .unwrap();
    assert!(merged.status.success());
    let whole = std::fs::read_to_string(dir.join("all.csv")).unwrap();
    assert_eq!(String::from_utf8(merged.stdout).unwrap(), whole);
    // Bad input is refused with a message and exit code 1.
    let bad = Command::new(bin)
        .args(["merge", dir.join("nope.csv").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    for (args, code) in [
        (&["--shard", "4/3"][..], 2),
        (&["--shard", "0/3"][..], 2),
        (&["--shard", "x"][..], 2),
        (&["--op", "Q"][..], 1),
        (&["--op", "P:9"][..], 1),
        (&["--op", "P:99999999999999999999"][..], 1),
        (&["--step", "0"][..], 2),
        (&["--step", "-1"][..], 2),
    ] {
        let out = Command::new(bin)
            .args(["sweep", "examples/estimator.relay", "--vary", "arc"])
            .args(if args[0] == "--op" {
                &[][..]
            } else {
                &["--op", "P"][..]
            })
            .args(args)
            .current_dir(root)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).starts_with("error: "),
            "{args:?}"
        );
    }
}

#[test]
fn val_a_tip_to_tip_hop_swept_by_its_tof_throws_slowest_at_hohmann() {
    // The README's two tethers, one payload thrown tip to tip: each swept tof flown with
    // its wait, phases and both spins solved around it. The Hohmann tof is the cheapest
    // transfer between the two circular orbits, so it needs the slowest tips.
    let text = "use std/earth\n\
        station S1 { a: 8946.5 km, u: 45 deg, mass: 880 kg, tether: { length: 10.602 km, mass: 100 kg, centroid: 5.301 km, grapple: 10 kg, spin: auto, g_limit: 3 g } }\n\
        station S2 { a: 12239 km, u: 45 deg, mass: 890 kg, tether: { length: 11.263 km, mass: 100 kg, centroid: 5.6315 km, grapple: 10 kg, spin: auto, g_limit: 3 g } }\n\
        payload P { mass: 10 kg, at: S1 }\n\
        eject P to S2\n";
    let (prog, _) = relay::lang::check::check_text("t.relay", text, None).unwrap();
    let plan = estimate(&prog.scenario).unwrap();
    let values: Vec<(usize, f64)> = [0.9, 0.95, 1.0, 1.05, 1.1]
        .into_iter()
        .enumerate()
        .collect();
    let rows = sweep::sweep(&plan, 0, 0, Vary::Tof, &values).unwrap();
    for r in &rows {
        assert_eq!(r.status, "ok", "{r:?}");
    }
    // Hohmann's tof: half the transfer ellipse's period.
    let a: f64 = 0.5 * (8946.5 + 12239.0);
    let hohmann_s = std::f64::consts::PI * (a * a * a / 398600.4418).sqrt();
    assert!((rows[2].tof_s - hohmann_s).abs() < 1.0, "{}", rows[2].tof_s);
    let slowest = rows
        .iter()
        .min_by(|x, y| x.ejection_dv_km_s.total_cmp(&y.ejection_dv_km_s))
        .unwrap();
    assert_eq!(slowest.value, 1.0, "{rows:?}");
    // A hop's arc is its phases' to solve: refused.
    assert!(sweep::sweep(&plan, 0, 0, Vary::Arc, &values).is_err());
}
