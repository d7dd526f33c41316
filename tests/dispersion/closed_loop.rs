//! The closed loop from a user's side: the 99 % example against its Monte Carlo, a catch
//! the linear model does not reproduce flagged, and the samples' table refused where it
//! would overwrite an input.

use crate::builder::Relay;

/// `relay run mission.relay --json` on `script` with `extra` arguments, its JSON.
fn json_of(script: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["run", "mission.relay", "--json"];
    args.extend_from_slice(extra);
    let out = Relay::new().script(script).args(&args).run();
    serde_json::from_str(&out.stdout).unwrap()
}

#[test]
fn val_lead_times_and_a_body_s_own_navigation_are_flown() {
    // `before: 300 s` burns 300 s before each catch, beside the shares of `at`; a catcher
    // that knows its state exactly (its own `navigation`) leaves its catches' misses to
    // the payloads' knowledge alone.
    let base = std::fs::read_to_string("examples/base_case_dispersion.relay").unwrap();
    let lead = base.replace("at: [50 %, 95 %]", "at: 50 %, before: 300 s");
    let j = json_of(&lead, &[]);
    assert_eq!(j["dispersion"]["correct"]["before_s"][0], 300.0);
    for t in j["dispersion"]["throws"].as_array().unwrap() {
        let times = t["correction"]["times_s"].as_array().unwrap();
        let (t0, tof) = (t["time_s"].as_f64().unwrap(), t["tof_s"].as_f64().unwrap());
        assert!(
            (times[0].as_f64().unwrap() - (t0 + 0.5 * tof)).abs() < 1e-6,
            "{t}"
        );
        assert!(
            (times[1].as_f64().unwrap() - (t0 + tof - 300.0)).abs() < 1e-6,
            "{t}"
        );
    }
    // A payload's own block is echoed by name (one with no flight of its own).
    let payload = base.replace(
        "traffic staggered {",
        "payload X { mass: 1 kg, at: S3, navigation: { position: 2 m } }\ntraffic staggered {",
    );
    let x = json_of(&payload, &[]);
    assert_eq!(x["dispersion"]["own_navigation"]["X"]["position_m"], 2.0);
    assert_eq!(x["dispersion"]["own_navigation"]["X"]["velocity_m_s"], 0.0);
    let all = json_of(&base, &[]);
    let lin = |j: &serde_json::Value, k: usize| -> f64 {
        j["dispersion"]["throws"][k]["correction"]["miss_sigma_m"][2]
            .as_f64()
            .unwrap()
    };
    // S2 knowing its state exactly shrinks what its catch of U1 1 is missed by across
    // the plane, from both bodies' 0.5 m to the payload's alone.
    let s2 = base.replace(
        "station S2 { a: dv2, u: u_inner, mass: 1000 kg }",
        "station S2 { a: dv2, u: u_inner, mass: 1000 kg, navigation: { position: 0 m, velocity: 0 mm/s } }",
    );
    let s2 = json_of(&s2, &[]);
    assert!(s2["dispersion"]["own_navigation"]["S2"]["position_m"] == 0.0);
    let (before, after) = (lin(&all, 0), lin(&s2, 0));
    assert!(
        after < 0.8 * before,
        "U1 1 W sigma: {before} m, S2 exact: {after} m"
    );
    // A catch at another station barely moves.
    let (before, after) = (lin(&all, 2), lin(&s2, 2));
    assert!(
        (after - before).abs() < 0.05 * before,
        "U1 3: {before} vs {after}"
    );
}

#[test]
fn val_the_closed_loop_example_is_caught_99_percent_and_its_linear_analysis_holds() {
    // Navigation errors, two corrections aimed at the tracked catcher: every catch and
    // the mission at least 99 %, linear and sampled; the sampled delta-v of each flight's
    // corrections that of the linear analysis; no catch flagged.
    let out = Relay::new()
        .args(&[
            "run",
            "examples/base_case_dispersion.relay",
            "--json",
            "--samples",
            "4000",
            "--seed",
            "3",
        ])
        .run();
    let j: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let d = &j["dispersion"];
    assert_eq!(d["correct"]["aim"], "station");
    assert_eq!(d["navigation"]["position_m"], 0.5);
    assert!(d["pickup_corrected"].as_f64().unwrap() >= 0.99);
    let mc = &d["monte_carlo"];
    assert!(mc["pickup"].as_f64().unwrap() >= 0.99, "{mc}");
    for (lin, s) in d["throws"]
        .as_array()
        .unwrap()
        .iter()
        .zip(mc["throws"].as_array().unwrap())
    {
        let c = &lin["correction"];
        assert!(c["pickup"].as_f64().unwrap() >= 0.99, "{lin}");
        assert!(s["pickup"].as_f64().unwrap() >= 0.99, "{s}");
        assert!(s.get("linear_disagrees").is_none(), "{s}");
        let (lin_dv, mc_dv) = (
            c["dv_mean_m_s"].as_f64().unwrap(),
            s["correction_dv_m_s"][0].as_f64().unwrap(),
        );
        assert!(
            (lin_dv - mc_dv).abs() <= 0.03 * lin_dv,
            "{lin_dv} vs {mc_dv}"
        );
        assert_eq!(c["burns_dv_mean_m_s"].as_array().unwrap().len(), 2);
    }
}

#[test]
fn val_a_catch_the_linear_model_does_not_reproduce_is_flagged() {
    // Throws 50 m/s off, open loop, over flights of up to ten hours: the misses are
    // hundreds of kilometres and no longer linear in the errors.
    let base = std::fs::read_to_string("examples/base_case_dispersion_plan.relay").unwrap();
    let script: String = base
        .replace("throw: 1 mm/s", "throw: 50 m/s")
        .replace(
            "radius: 10 m, speed: 0.5 m/s",
            "radius: 500 km, speed: 5 km/s",
        )
        .lines()
        .filter(|l| {
            !l.starts_with("correct") && !l.starts_with("expect") && !l.starts_with("limit")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let out = Relay::new()
        .script(&script)
        .args(&[
            "run",
            "mission.relay",
            "--json",
            "--samples",
            "2000",
            "--seed",
            "1",
        ])
        .stderr_has("the linear analysis does not hold at")
        .run();
    let j: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let flagged: Vec<&str> = j["dispersion"]["monte_carlo"]["throws"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["linear_disagrees"].as_str())
        .collect();
    assert!(flagged.len() >= 3, "{flagged:?}");
    assert!(flagged.iter().all(|f| f.contains("sampled")), "{flagged:?}");
    // The same mission at 1 mm/s is linear: nothing flagged.
    let small = script.replace("throw: 50 m/s", "throw: 1 mm/s");
    let out = Relay::new()
        .script(&small)
        .args(&[
            "run",
            "mission.relay",
            "--json",
            "--samples",
            "2000",
            "--seed",
            "1",
        ])
        .run();
    assert!(!out.stderr.contains("does not hold"), "{}", out.stderr);
    // Nor is a linear mission flagged for a few samples' noise (ten samples' sigmas are
    // some 20 % off by chance).
    let closed = std::fs::read_to_string("examples/base_case_dispersion.relay").unwrap();
    let out = Relay::new()
        .script(&closed)
        .args(&[
            "run",
            "mission.relay",
            "--json",
            "--samples",
            "10",
            "--seed",
            "1",
        ])
        .run();
    assert!(!out.stderr.contains("does not hold"), "{}", out.stderr);
}

#[test]
fn hostile_a_samples_table_is_never_written_over_an_input_nor_in_an_unknown_format() {
    let script = std::fs::read_to_string("examples/base_case_dispersion.relay").unwrap();
    Relay::new()
        .script(&script)
        .args(&[
            "run",
            "mission.relay",
            "--samples",
            "10",
            "--samples-out",
            "mission.relay",
        ])
        .code(1)
        .stderr_has("mission.relay")
        .run();
    let kept = Relay::new()
        .script(&script)
        .args(&[
            "run",
            "mission.relay",
            "--samples",
            "10",
            "--samples-out",
            "s.txt",
        ])
        .code(1)
        .stderr_has("a .parquet or a .csv file")
        .run();
    // Refused before the mission is flown: no report, and the script is untouched.
    assert!(!kept.stdout.contains("== dispersion"), "{}", kept.stdout);
    Relay::new()
        .script(&script)
        .args(&["run", "mission.relay", "--samples-out", "s.csv"])
        .code(2)
        .stderr_has("--samples")
        .run();
}

#[test]
fn val_optimize_corrections_meets_the_goal_for_less_than_the_written_schedule() {
    // The 99 % example with `optimize corrections`: each flight's times chosen on the
    // grid, the goal still met, for less delta-v than the written 50 % and 95 %; and the
    // Monte Carlo of the chosen schedule catches it as often.
    let base = std::fs::read_to_string("examples/base_case_dispersion.relay").unwrap();
    let script = base.replace(
        "limit pickup 99 %",
        "limit pickup 99 %\noptimize corrections { pickup: 99 %, burns: 3 }",
    );
    let out = Relay::new()
        .script(&script)
        .args(&[
            "run",
            "mission.relay",
            "--json",
            "--samples",
            "4000",
            "--seed",
            "2",
        ])
        .run();
    let j: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let d = &j["dispersion"];
    let s = &d["correction_search"];
    assert_eq!(s["met"], true, "{s}");
    let (found, written) = (
        s["dv_mean_km_s"].as_f64().unwrap(),
        s["start"][1].as_f64().unwrap(),
    );
    assert!(found < 0.95 * written, "{found} vs {written}");
    assert!(s["pickup"].as_f64().unwrap() >= 0.99);
    // The dispersion is the chosen schedule's: its burns where the search put them.
    for (f, t) in s["flights"]
        .as_array()
        .unwrap()
        .iter()
        .zip(d["throws"].as_array().unwrap())
    {
        let at = f["at"].as_array().unwrap();
        assert!((1..=3).contains(&at.len()), "{f}");
        assert_eq!(
            t["correction"]["times_s"].as_array().unwrap().len(),
            at.len()
        );
        let (t0, tof) = (t["time_s"].as_f64().unwrap(), t["tof_s"].as_f64().unwrap());
        for (share, time) in at
            .iter()
            .zip(t["correction"]["times_s"].as_array().unwrap())
        {
            let want = t0 + share.as_f64().unwrap() * tof;
            assert!((time.as_f64().unwrap() - want).abs() < 1e-6, "{f} {t}");
        }
    }
    let mc = &d["monte_carlo"];
    assert!(mc["pickup"].as_f64().unwrap() >= 0.99, "{mc}");
    let text = Relay::new()
        .script(&script)
        .args(&["run", "mission.relay"])
        .stdout_has("optimize corrections: pickup goal 99.00 %")
        .stdout_has("each flight's own times")
        .run();
    assert!(text.stdout.contains("met"), "{}", text.stdout);
}

#[test]
fn val_gates_execution_errors_sampled_are_the_linear_analysis_s() {
    // The closed loop with Gates's execution errors large enough to matter (5 % of each
    // burn along it, 50 mrad across it): the Monte Carlo draws them burn by burn from the
    // burn it computed, the linear analysis carries their covariance from the burns'
    // second moments; every catch's sigmas agree within the sampling noise, and are wider
    // than without them.
    let base = std::fs::read_to_string("examples/base_case_dispersion.relay").unwrap();
    let gates = base.replace(
        "error: 0.1 mm/s }",
        "error: { magnitude: 5 %, fixed: 0.05 mm/s, pointing: 50 mrad } }",
    );
    assert_ne!(gates, base, "the example changed");
    let run = |script: &str| -> serde_json::Value {
        let out = Relay::new()
            .script(script)
            .args(&[
                "run",
                "mission.relay",
                "--json",
                "--samples",
                "10000",
                "--seed",
                "8",
            ])
            .run();
        serde_json::from_str(&out.stdout).unwrap()
    };
    let (j, plain) = (run(&gates), run(&base));
    let d = &j["dispersion"];
    assert_eq!(d["correct"]["magnitude"], 0.05);
    let mut wider = 0;
    for ((lin, s), p) in d["throws"]
        .as_array()
        .unwrap()
        .iter()
        .zip(d["monte_carlo"]["throws"].as_array().unwrap())
        .zip(plain["dispersion"]["throws"].as_array().unwrap())
    {
        for k in 0..3 {
            let (a, b) = (
                lin["correction"]["speed_sigma_m_s"][k].as_f64().unwrap(),
                s["speed_sigma_m_s"][k].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() <= 0.04 * a,
                "{}: speed axis {k}: {a} vs {b}",
                lin["payload"]
            );
            let (a, b) = (
                lin["correction"]["miss_sigma_m"][k].as_f64().unwrap(),
                s["miss_sigma_m"][k].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() <= 0.04 * a,
                "{}: miss axis {k}: {a} vs {b}",
                lin["payload"]
            );
            wider += usize::from(a > 1.02 * p["correction"]["miss_sigma_m"][k].as_f64().unwrap());
        }
    }
    assert!(wider >= 12, "{wider} of 24 axes wider with Gates's errors");
}

#[test]
fn val_a_campaign_s_cycles_are_dispersed_and_sampled_alike() {
    // Three cycles of the base case, open loop: a later cycle's catches carry what the
    // earlier catches did to the stations, and the samples see the same; each cycle's
    // pickup is the product of its catches', and the samples count it alike.
    let text = std::fs::read_to_string("tests/missions/dispersion_campaign.relay").unwrap();
    let open = text
        .replace("navigation { position: 0.5 m, velocity: 0.5 mm/s }\n", "")
        .replace(
            "correct { at: [50 %, 95 %], aim: station, error: 0.1 mm/s }\n",
            "",
        );
    let n = 3000;
    let j = json_of(&open, &["--samples", &n.to_string(), "--seed", "5"]);
    let d = &j["dispersion"];
    let linear = d["throws"].as_array().unwrap();
    let sampled = d["monte_carlo"]["throws"].as_array().unwrap();
    assert_eq!(linear.len(), 24);
    let within = 4.5 / (2.0 * (n as f64 - 1.0)).sqrt();
    for (k, (l, s)) in linear.iter().zip(sampled).enumerate() {
        for a in 0..2 {
            let (lm, sm) = (
                l["miss_sigma_m"][a].as_f64().unwrap(),
                s["miss_sigma_m"][a].as_f64().unwrap(),
            );
            assert!(
                (sm - lm).abs() <= within * lm,
                "catch {k} axis {a}: sampled {sm} against linear {lm}"
            );
        }
    }
    // The third cycle's catches missed by more than the first's: the drift carried.
    let s_sigma = |k: usize| linear[k]["miss_sigma_m"][1].as_f64().unwrap();
    assert!(
        s_sigma(16) > 1.5 * s_sigma(0),
        "{} {}",
        s_sigma(16),
        s_sigma(0)
    );
    let cycles = d["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), 3);
    for c in cycles {
        let k = c["cycle"].as_u64().unwrap() as usize;
        let product: f64 = linear[8 * k..8 * k + 8]
            .iter()
            .map(|t| t["pickup"].as_f64().unwrap())
            .product();
        assert!((c["pickup"].as_f64().unwrap() - product).abs() <= 1e-12 * product.max(1e-300));
    }
    assert_eq!(d["monte_carlo"]["cycles"].as_array().unwrap().len(), 3);
}
