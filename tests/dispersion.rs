//! Throw dispersion against independent truth: the linear miss against sampled exact
//! propagation, the corrections against exact Lambert re-solves, the linear analysis of a
//! whole mission against its Monte Carlo, and the Monte Carlo's reproducibility.

use crate::builder::Relay;
use crate::common::{appendix, base_network};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use relay::astro::gravity::Gravity;
use relay::astro::stm::rsw_rotation;
use relay::astro::{ArcDirection, Branch, LambertProblem, State, propagate, solve_lambert};
use relay::engine::dispersion::{
    Correction, DispersionSpec, Envelope, SampleOptions, ThrowErrors, analyse, monte_carlo,
};
use relay::engine::{EventKind, Solution, TrafficMode, simulate};

fn spec(throw_mm_s: f64, release_ms: f64, correction: Option<Correction>) -> DispersionSpec {
    DispersionSpec {
        errors: ThrowErrors {
            velocity_km_s: [throw_mm_s * 1e-6; 3],
            release_s: release_ms * 1e-3,
            ..Default::default()
        },
        station_errors: vec![],
        envelope: Envelope::default(),
        station_envelopes: vec![],
        correction,
        pickup_limit: None,
        ..Default::default()
    }
}

fn normal3(rng: &mut rand_chacha::ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| StandardNormal.sample(rng))
}

/// The first throw of a solution and its catch.
fn first_throw(sol: &Solution) -> (&relay::engine::EventRecord, &relay::engine::EventRecord) {
    let t = sol
        .events
        .iter()
        .find(|e| e.event.kind == EventKind::Ejection)
        .unwrap();
    let c = sol
        .events
        .iter()
        .find(|e| {
            e.event.kind == EventKind::Attachment
                && e.event.payload == t.event.payload
                && e.event.op == t.event.op
        })
        .unwrap();
    (t, c)
}

/// Sample standard deviations per axis.
fn sigmas(xs: &[Vector3<f64>]) -> [f64; 3] {
    let n = xs.len() as f64;
    let mean = xs.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
    let var = xs.iter().fold(Vector3::zeros(), |a, x| {
        a + (x - mean).component_mul(&(x - mean))
    }) / (n - 1.0);
    [var.x.sqrt(), var.y.sqrt(), var.z.sqrt()]
}

#[test]
fn val_linear_miss_matches_exact_propagation_of_sampled_throws() {
    // The definitions flown directly: velocity errors on the thrower's RSW axes, the release
    // dt later from the station's state then with the same relative velocity, the arrival
    // time as planned; the miss against the catcher's planned state, in its RSW axes.
    let scn = appendix();
    let sol = simulate(&scn).unwrap();
    let mu = sol.mu_km3_s2;
    let (t, c) = first_throw(&sol);
    let rel = t.payload_v_after_km_s - t.station_before.v_km_s;
    let rot_c = rsw_rotation(&c.station_before);
    // Each error alone, then both.
    for (throw_mm_s, release_ms) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
        let report = analyse(&scn, &sol, &spec(throw_mm_s, release_ms, None)).unwrap();
        let row = &report.throws[0];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
        let misses: Vec<Vector3<f64>> = (0..100_000)
            .map(|_| {
                let g: f64 = StandardNormal.sample(&mut rng);
                let dt = release_ms * 1e-3 * g;
                let z = normal3(&mut rng) * (throw_mm_s * 1e-6);
                let station = propagate(&t.station_before, dt, mu).unwrap();
                let err = rsw_rotation(&station).transpose() * z;
                let start = State {
                    r_km: station.r_km,
                    v_km_s: station.v_km_s + rel + err,
                };
                let end = propagate(&start, c.event.time_s - t.event.time_s - dt, mu).unwrap();
                rot_c * (end.r_km - c.station_before.r_km)
            })
            .collect();
        let sampled = sigmas(&misses);
        for (k, (&lin, &mc)) in row.miss_sigma_km.iter().zip(&sampled).enumerate() {
            // 1e5 samples: a sigma's relative noise is 0.22 %.
            assert!(
                (lin - mc).abs() <= 0.012 * mc + 1e-9,
                "{throw_mm_s} mm/s, {release_ms} ms, axis {k}: linear {lin} km, sampled {mc} km"
            );
        }
        // Along track: 1 mm/s over this flight is metres to tens of metres, 1 ms about
        // a metre (the throw's relative speed times the delay).
        let s_m = row.miss_sigma_km[1] * 1e3;
        if throw_mm_s == 0.0 {
            assert!((0.2..5.0).contains(&s_m), "{s_m} m");
        } else {
            assert!((1.0..200.0).contains(&s_m), "{s_m} m");
        }
    }
}

#[test]
fn val_correction_matches_exact_lambert_re_solves() {
    // At half the flight the payload, off its plan by the throw's errors, re-solves
    // Lambert exactly to its planned catch point: the burn's mean and 99th percentile
    // against the linear analysis'.
    let scn = appendix();
    let sol = simulate(&scn).unwrap();
    let mu = sol.mu_km3_s2;
    let correction = Correction::at(vec![0.5], 0.0);
    let report = analyse(&scn, &sol, &spec(1.0, 0.0, Some(correction))).unwrap();
    let (t, c) = first_throw(&sol);
    let burn = &report.throws[0].correction.as_ref().unwrap().burns[0];
    let half = 0.5 * (c.event.time_s - t.event.time_s);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut dv: Vec<f64> = (0..20_000)
        .map(|_| {
            let err = rsw_rotation(&t.station_before).transpose() * (normal3(&mut rng) * 1e-6);
            let start = State {
                r_km: t.station_before.r_km,
                v_km_s: t.payload_v_after_km_s + err,
            };
            let mid = propagate(&start, half, mu).unwrap();
            let h = mid.r_km.cross(&mid.v_km_s);
            let l = solve_lambert(&LambertProblem {
                r1_km: mid.r_km,
                r2_km: c.station_before.r_km,
                tof_s: half,
                mu_km3_s2: mu,
                direction: ArcDirection::Prograde(h),
                revs: 0,
                branch: Branch::Left,
            })
            .unwrap();
            (l.v1_km_s - mid.v_km_s).norm()
        })
        .collect();
    let mean = dv.iter().sum::<f64>() / dv.len() as f64;
    dv.sort_by(f64::total_cmp);
    let p99 = dv[(0.99 * dv.len() as f64) as usize];
    assert!(
        (burn.dv_mean_km_s - mean).abs() < 0.02 * mean,
        "mean {} vs {mean}",
        burn.dv_mean_km_s
    );
    assert!(
        (burn.dv_p99_km_s - p99).abs() < 0.04 * p99,
        "p99 {} vs {p99}",
        burn.dv_p99_km_s
    );
}

#[test]
fn val_a_reaim_is_the_lambert_solution_from_the_perturbed_state() {
    let scn = appendix();
    let sol = simulate(&scn).unwrap();
    let (t, c) = first_throw(&sol);
    let grav = sol.gravity;
    let tof = c.event.time_s - t.event.time_s;
    let start = State {
        r_km: t.station_before.r_km + Vector3::new(0.02, -0.01, 0.005),
        v_km_s: t.payload_v_after_km_s + Vector3::new(1e-5, 2e-5, -1e-5),
    };
    let v = grav
        .reaim(&start, t.event.time_s, &c.station_before.r_km, tof)
        .unwrap();
    let l = solve_lambert(&LambertProblem {
        r1_km: start.r_km,
        r2_km: c.station_before.r_km,
        tof_s: tof,
        mu_km3_s2: sol.mu_km3_s2,
        direction: ArcDirection::Prograde(start.r_km.cross(&start.v_km_s)),
        revs: 0,
        branch: Branch::Left,
    })
    .unwrap();
    assert!(
        (v - l.v1_km_s).norm() < 1e-11,
        "{:e}",
        (v - l.v1_km_s).norm()
    );
    // Under J2 the re-aim hits the point under J2.
    let j2 = relay::engine::Settings {
        gravity: relay::engine::scenario::GravityModel::J2,
        ..Default::default()
    }
    .dynamics();
    let v = j2
        .reaim(&start, t.event.time_s, &c.station_before.r_km, tof)
        .unwrap();
    let end = j2
        .propagate(
            &State {
                r_km: start.r_km,
                v_km_s: v,
            },
            t.event.time_s,
            tof,
        )
        .unwrap();
    assert!((end.r_km - c.station_before.r_km).norm() < 1e-7);
    assert!(matches!(j2, Gravity::J2(_)));
}

#[test]
fn val_the_monte_carlo_of_a_whole_mission_agrees_with_its_linear_analysis() {
    // The base case, corrected: every catch's miss sigma and pickup, sampled with the
    // coupled physics (momentum exchanged, later throws re-aimed), against the linear
    // analysis of the same mission.
    let scn = base_network(1, TrafficMode::Staggered, 10.0);
    let sol = simulate(&scn).unwrap();
    let correction = Correction::at(vec![0.5], 0.1e-6);
    let d = spec(1.0, 1.0, Some(correction));
    let lin = analyse(&scn, &sol, &d).unwrap();
    let n = 20_000;
    let opts = SampleOptions {
        samples: n,
        seed: 11,
        shard: None,
    };
    let mc = monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap();
    assert_eq!(mc.throws.len(), lin.throws.len());
    for (s, l) in mc.throws.iter().zip(&lin.throws) {
        let c = l.correction.as_ref().unwrap();
        let p = c.pickup;
        let noise = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (s.pickup - p).abs() <= 4.5 * noise + 2e-3,
            "{} {}: sampled {} vs linear {p}",
            s.throw.payload,
            s.throw.op,
            s.pickup
        );
        for k in 0..3 {
            let (a, b) = (s.miss_sigma_km[k], c.miss_sigma_km[k]);
            assert!((a - b).abs() <= 0.04 * b + 1e-6, "axis {k}: {a} vs {b}");
        }
        let open = s.open_loop.as_ref().unwrap();
        for k in 0..2 {
            let (a, b) = (open.miss_sigma_km[k], l.miss_sigma_km[k]);
            assert!((a - b).abs() <= 0.04 * b, "open loop axis {k}: {a} vs {b}");
        }
    }
    // The mission's energy cost barely moves: the momentum is conserved at every event.
    assert!((mc.energy.mean - sol.costs.energy_km2_s2).abs() < 1e-3 * sol.costs.energy_km2_s2);
}

#[test]
fn regress_the_monte_carlo_is_the_same_on_one_and_two_threads_and_in_shards() {
    let script = "examples/base_case_dispersion.relay";
    let json = |threads: &str, extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["run", script, "--json", "--samples", "600", "--seed", "9"];
        args.extend_from_slice(extra);
        let out = Relay::new()
            .args(&args)
            .env("RAYON_NUM_THREADS", threads)
            .run();
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        v["dispersion"]["monte_carlo"].clone()
    };
    let one = json("1", &[]);
    let two = json("2", &[]);
    assert_eq!(one, two);
    assert_eq!(one["samples"], 600);
    // A shard flies its share of the same samples.
    let shard = json("2", &["--shard", "2/3"]);
    assert_eq!(shard["samples"], 200);
    let other_seed = {
        let out = Relay::new()
            .args(&["run", script, "--json", "--samples", "600", "--seed", "10"])
            .run();
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        v["dispersion"]["monte_carlo"].clone()
    };
    assert_ne!(one["throws"], other_seed["throws"]);
}

#[test]
fn regress_samples_without_a_dispersion_is_an_error() {
    Relay::new()
        .args(&["run", "examples/base_case.relay", "--samples", "10"])
        .code(1)
        .stderr_has("--samples")
        .stderr_has("dispersion {")
        .run();
    Relay::new()
        .args(&["run", "examples/base_case.relay", "--seed", "3"])
        .code(2)
        .run();
}

#[test]
fn regress_merged_shards_are_the_whole_monte_carlo() {
    let script = "examples/base_case_dispersion.relay";
    let dir = crate::builder::scratch("mc_shards");
    let mut files = Vec::new();
    for k in 1..=3 {
        let out = Relay::new()
            .args(&[
                "run",
                script,
                "--json",
                "--samples",
                "300",
                "--seed",
                "4",
                "--shard",
                &format!("{k}/3"),
            ])
            .run();
        let path = dir.join(format!("shard{k}.json"));
        std::fs::write(&path, &out.stdout).unwrap();
        files.push(path.display().to_string());
    }
    let mut args = vec!["merge"];
    args.extend(files.iter().map(String::as_str));
    let merged: serde_json::Value =
        serde_json::from_str(&Relay::new().args(&args).run().stdout).unwrap();
    let whole = Relay::new()
        .args(&["run", script, "--json", "--samples", "300", "--seed", "4"])
        .run();
    let whole: serde_json::Value = serde_json::from_str(&whole.stdout).unwrap();
    let whole = &whole["dispersion"]["monte_carlo"];
    assert_eq!(merged["samples"], 300);
    assert_eq!(merged["pickup"], whole["pickup"]);
    for (m, w) in merged["throws"]
        .as_array()
        .unwrap()
        .iter()
        .zip(whole["throws"].as_array().unwrap())
    {
        assert_eq!(m["pickup"], w["pickup"]);
        for k in 0..3 {
            let (a, b) = (
                m["miss_sigma_m"][k].as_f64().unwrap(),
                w["miss_sigma_m"][k].as_f64().unwrap(),
            );
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-9), "{a} vs {b}");
        }
    }
    // A shard missing or given twice is an error, not a smaller Monte Carlo.
    Relay::new()
        .args(&["merge", &files[0], &files[1]])
        .code(1)
        .stderr_has("shard 3/3 is missing")
        .run();
    Relay::new()
        .args(&["merge", &files[0], &files[0], &files[2]])
        .code(1)
        .stderr_has("given twice")
        .run();
}

#[test]
fn regress_limit_pickup_constrains_an_optimization() {
    let base = std::fs::read_to_string("examples/optimize_base_case.relay").unwrap();
    let script: String = base
        .lines()
        .filter(|l| !l.starts_with("expect") && !l.starts_with("optimize"))
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        + "dispersion { throw: 1 mm/s, release: 1 ms }\ncorrect { at: 50 %, error: 0.1 mm/s }\nlimit pickup 45 %\noptimize energy { method: de, seed: 1, margin: 2 %, tof_range: 20 %, evaluations: 600 }\n";
    let out = Relay::new()
        .script(&script)
        .args(&["run", "mission.relay", "--json"])
        .run();
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let p = v["dispersion"]["pickup_corrected"].as_f64().unwrap();
    // The plan as estimated is caught 44.65 % of the time: the search keeps to plans at 45 %.
    assert!(p >= 0.45, "{p}");
    let o = &v["optimization"];
    assert!(o["cost_after"].as_f64().unwrap() < 0.6 * o["cost_before"].as_f64().unwrap());
    // Out of reach: a diagnostic, not a plan under its limit.
    let strict = script.replace("limit pickup 45 %", "limit pickup 99 %");
    Relay::new()
        .script(&strict)
        .args(&["run", "mission.relay"])
        .code(1)
        .stderr_has("no plan within the bounds meets the constraints")
        .run();
}

#[test]
fn val_outputs_of_a_dispersion_carry_its_numbers() {
    let dir = crate::builder::scratch("dispersion_outputs");
    let d = dir.display().to_string();
    let script = "examples/base_case_dispersion.relay";
    let out = Relay::new().args(&["run", script, "--json"]).run();
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    // The ledger's correction propellant is the rocket equation at the payload Isp on the
    // burns' mean delta-v, carried on top of the payload's mass (as its own engine's is).
    let l = &v["ledger"];
    let isp = l["payload_isp_s"].as_f64().unwrap();
    for p in l["payloads"].as_array().unwrap() {
        let name = p["payload"].as_str().unwrap();
        let dv_m_s: f64 = v["dispersion"]["throws"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["payload"] == name)
            .map(|t| t["correction"]["dv_mean_m_s"].as_f64().unwrap())
            .sum();
        assert!((p["correction_dv_km_s"].as_f64().unwrap() * 1e3 - dv_m_s).abs() < 1e-12);
        let m = p["mass_kg"].as_f64().unwrap();
        let want = m * ((dv_m_s / (9.80665 * isp)).exp() - 1.0);
        let got = p["correction_propellant_kg"].as_f64().unwrap();
        assert!(
            (got - want).abs() < 1e-12 * want.max(1e-9),
            "{got} vs {want}"
        );
    }
    // The OEM's covariance just after a throw: the throw's 1 mm/s on each axis is 1e-12
    // km^2/s^2 on each velocity axis whatever the frame, and the 1 ms release moves the
    // payload along its velocity relative to the station, v_rel 1 ms.
    Relay::new()
        .args(&["run", script, "--oem", &format!("{d}/oem")])
        .run();
    let text = std::fs::read_to_string(dir.join("oem/U1.oem")).unwrap();
    assert_eq!(text.matches("COVARIANCE_START").count(), 4);
    let block = &text[text.find("COVARIANCE_START").unwrap()..];
    let rows: Vec<Vec<f64>> = block
        .lines()
        .skip(3)
        .take(6)
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for (i, row) in rows.iter().enumerate().skip(3) {
        assert!((row[i] - 1e-12).abs() < 1e-24, "{row:?}");
    }
    let vrel = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "ejection" && e["payload"] == "U1")
        .unwrap()["v_rel_km_s"]
        .as_f64()
        .unwrap();
    let trace = rows[0][0] + rows[1][1] + rows[2][2];
    // (The OEM writes 8 significant digits.)
    let want = (vrel * 1e-3).powi(2);
    assert!((trace - want).abs() < 2e-7 * want, "{trace} vs {want}");
    // The figures: one panel per catch, and with samples the histograms.
    Relay::new()
        .args(&[
            "plot",
            script,
            "--out",
            &format!("{d}/plots"),
            "--samples",
            "200",
        ])
        .run();
    let ellipses = std::fs::read_to_string(dir.join("plots/dispersion.svg")).unwrap();
    assert_eq!(ellipses.matches("-&gt;").count(), 8);
    // With navigation errors each panel also has the corrected ellipse knowing every
    // state (green), beside the open loop (red) and the corrected one (blue).
    assert!(ellipses.contains("corrected knowing every state"));
    for colour in ["#FF0000", "#0000FF", "#00FF00"] {
        let stroke = format!("stroke=\"{colour}\"");
        assert_eq!(ellipses.matches(&stroke).count(), 8, "{colour}");
    }
    let hist = std::fs::read_to_string(dir.join("plots/dispersion_samples.svg")).unwrap();
    assert_eq!(hist.matches("caught").count(), 8);
}

#[test]
fn regress_limit_pickup_warns_with_the_least_likely_catch() {
    let base = std::fs::read_to_string("examples/base_case_dispersion_plan.relay").unwrap();
    let script = base.replace("limit pickup 40 %", "limit pickup 99 %");
    Relay::new()
        .script(&script)
        .args(&["run", "mission.relay"])
        .stderr_has("relay::pickup")
        .stderr_has("44.65 %")
        .stderr_has("under the limit of")
        .stderr_has("the least likely catch is D1 at S2")
        .run();
}

/// Every catch's sigmas against finite differences of the whole flown mission.
#[path = "dispersion/flown.rs"]
mod flown;

/// The closed loop: the 99 % example, the flag where the linear model does not hold,
/// the samples' table.
#[path = "dispersion/closed_loop.rs"]
mod closed_loop;

#[test]
fn regress_a_flight_with_its_own_correction_times_burns_at_them() {
    // `tests/missions/correct_at.relay`: A at 20 % and 95 % of its flight, B at the
    // block's 50 %; and the plan `--out` writes burns at the same instants.
    let dir = std::env::temp_dir().join(format!("relay_correct_at_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("plan.relay");
    let run = |args: &[&str]| {
        let r = Relay::new().args(args).run();
        assert_eq!(r.code, 0, "{}", r.stderr);
        serde_json::from_str::<serde_json::Value>(&r.stdout).unwrap()
    };
    let path = "tests/missions/correct_at.relay";
    let v = run(&["run", path, "--json", "--out", out.to_str().unwrap()]);
    let throws = v["dispersion"]["throws"].as_array().unwrap();
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    for (t, shares) in throws.iter().zip([&[0.2, 0.95][..], &[0.5][..]]) {
        let (t0, tof) = (f(&t["time_s"]), f(&t["tof_s"]));
        let times: Vec<f64> = t["correction"]["times_s"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .collect();
        assert_eq!(times.len(), shares.len());
        for (got, share) in times.iter().zip(shares) {
            assert!(
                (got - (t0 + share * tof)).abs() < 1e-6,
                "{got} against {share}"
            );
        }
    }
    let again = run(&["run", out.to_str().unwrap(), "--json"]);
    assert_eq!(again["dispersion"]["throws"], v["dispersion"]["throws"]);
    let _ = std::fs::remove_dir_all(&dir);
}
