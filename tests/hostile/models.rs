//! Hostile use of the force models, the dispersion analyses, merges, mission tests and
//! the interactive front ends: every number that was silently wrong and every freeze
//! found has its test here, each failing before its fix.

use super::{relay_in, scratch, write};
use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

fn json_of(dir: &Path, args: &[&str]) -> Value {
    let r = relay_in(dir, args, None);
    assert!(r.ok(), "{args:?}: {}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

const LEO_PAIR: &str = "use std/earth
set mu mu_wgs84
station L1 { a: earth_radius + 400 km, i: 51.6 deg, mass: 2000 kg }
station L2 { a: earth_radius + 500 km, i: 51.6 deg, u: -0.37 deg, mass: 2000 kg }
payload P { mass: 1e-6 kg, at: L1 }
eject P to L2 after 600 s tof 2700 s
simulate
";

#[test]
fn hostile_a_milligram_throw_costs_almost_nothing_under_every_zonal_field() {
    // The energy a 1 mg payload takes from two 2 t stations is of order
    // (m / M) v dv ~ 1e-10 km^2/s^2; with the zonal terms' potential of the wrong sign
    // every station's energy was off by the zonal potential's change along its arc
    // (1.8e-3 under zonal 3).
    let d = scratch("mg_throw");
    for gravity in ["j2", "zonal 3", "zonal 6"] {
        let text = LEO_PAIR.replace(
            "set mu mu_wgs84\n",
            &format!("set mu mu_wgs84\nset gravity {gravity}\n"),
        );
        write(&d, "mg.relay", &text);
        let j = json_of(&d, &["run", "mg.relay", "--json"]);
        let cost = j["costs"]["energy_km2_s2"].as_f64().unwrap();
        assert!(cost < 1e-8, "{gravity}: energy cost {cost:e}");
    }
}

#[test]
fn hostile_a_station_under_drag_reports_its_energy_falling() {
    // L1's initial energy under drag without a ballistic coefficient is the zonal field's
    // (within the J3..J6 terms of J2's), and a station that drag slows ends lower.
    let d = scratch("drag_energy");
    let base = "use std/earth\nset mu mu_wgs84\nGRAVITY\nstation L1 { a: earth_radius + 400 km, i: 51.6 deg, mass: 2000 kg BALLISTIC }\nstation L2 { a: earth_radius + 500 km, i: 51.6 deg, mass: 2000 kg }\nstation L3 { a: earth_radius + 600 km, i: 51.6 deg, u: 20 deg, mass: 2000 kg }\npayload P { mass: 1 kg, at: L2 }\neject P to L3 after 20000 s tof 2700 s\nsimulate\n";
    let xi = |gravity: &str, ballistic: &str| -> (f64, f64) {
        let text = base
            .replace("GRAVITY", gravity)
            .replace("BALLISTIC", ballistic);
        write(&d, "e.relay", &text);
        let j = json_of(&d, &["run", "e.relay", "--json"]);
        let s = &j["stations"][0];
        (
            s["initial"]["xi_km2_s2"].as_f64().unwrap(),
            s["final"]["xi_km2_s2"].as_f64().unwrap(),
        )
    };
    let (j2, _) = xi("set gravity j2", "");
    let (zonal, _) = xi("set gravity zonal 6\nset drag exponential", "");
    assert!((j2 - zonal).abs() < 1e-4, "J2 {j2} against zonal 6 {zonal}");
    let (start, end) = xi(
        "set gravity zonal 6\nset drag exponential",
        ", ballistic: 0.02 m^2/kg",
    );
    assert!(
        end < start,
        "a station under drag gains energy: {start} -> {end}"
    );
}

#[test]
fn hostile_a_monte_carlo_without_errors_gives_the_plan_s_energy_cost() {
    // Each sample's stations are taken to the mission time (under drag or the Moon and
    // Sun their energy is not conserved, and the plan's cost is taken there); with no
    // errors every sample is the plan. Before, drag's samples gave 4.7e-2 for a plan's
    // 3.5e-3.
    let d = scratch("mc_zero");
    for (model, ballistic) in [
        ("", ""),
        ("set gravity j2", ""),
        ("set gravity zonal 4", ""),
        (
            "set gravity zonal 6\nset drag exponential",
            ", ballistic: 0.01 m^2/kg",
        ),
        (
            "set gravity j2\nset third_body moon, sun\nset epoch 2031-03-20T12:00:00 UTC",
            "",
        ),
    ] {
        let text = format!(
            "use std/earth\nset mu mu_wgs84\n{model}\n\
             station L1 {{ a: earth_radius + 400 km, i: 51.6 deg, mass: 2000 kg{ballistic} }}\n\
             station L2 {{ a: earth_radius + 500 km, i: 51.6 deg, u: -0.37 deg, mass: 2000 kg }}\n\
             payload P1 {{ mass: 20 kg, at: L1{ballistic} }}\n\
             eject P1 to L2 after 600 s tof 2700 s\n\
             eject P1 to L1 after 1200 s tof 2750 s\n\
             dispersion {{ throw: 0 mm/s, release: 0 ms }}\n\
             simulate\n"
        );
        write(&d, "z.relay", &text);
        let j = json_of(&d, &["run", "z.relay", "--json", "--samples", "3"]);
        let e = &j["dispersion"]["monte_carlo"]["energy_cost_km2_s2"];
        let (plan, mean) = (e["nominal"].as_f64().unwrap(), e["mean"].as_f64().unwrap());
        assert!(
            (mean - plan).abs() <= 1e-6 * plan,
            "{model:?}: plan {plan:e}, samples {mean:e}"
        );
        assert_eq!(j["dispersion"]["monte_carlo"]["pickup"], 1.0, "{model:?}");
    }
}

#[test]
fn hostile_a_plan_that_misses_its_catch_is_not_called_caught() {
    // The golden catch_miss: the Moon lifts S4 out of the half revolution's plane and the
    // plan misses it by 26.8 m. Centred on the plan's own miss, the linear analysis says
    // what the Monte Carlo says: with a 10 m grapple it is never caught.
    let d = scratch("catch_miss");
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/missions/catch_miss.relay"),
    )
    .unwrap();
    text.push_str(
        "dispersion { throw: 0.01 mm/s, release: 0.01 ms }\nset catch { radius: 10 m, speed: 0.5 m/s }\n",
    );
    write(&d, "m.relay", &text);
    let j = json_of(&d, &["run", "m.relay", "--json", "--samples", "50"]);
    let disp = &j["dispersion"];
    let third = &disp["throws"][2];
    assert!(third["pickup"].as_f64().unwrap() < 1e-6, "{third}");
    let w = third["miss_mean_m"][2].as_f64().unwrap();
    assert!((w.abs() - 26.8).abs() < 0.1, "{third}");
    assert!(disp["pickup"].as_f64().unwrap() < 1e-6);
    let sampled = disp["monte_carlo"]["throws"][2]["miss_mean_m"][2]
        .as_f64()
        .unwrap();
    assert!(
        (sampled - w).abs() < 0.01,
        "linear {w} against sampled {sampled}"
    );
    // `expect pickup > 99 %` fails, and `limit pickup` warns.
    write(
        &d,
        "e.relay",
        &format!("{text}expect pickup > 99 %\nlimit pickup 99 %\n"),
    );
    let r = relay_in(&d, &["test", "e.relay"], None);
    assert_eq!(r.code, 1, "{}", r.stdout);
    assert!(r.stdout.contains("expect pickup >"), "{}", r.stdout);
    let r = relay_in(&d, &["run", "e.relay"], None);
    assert!(r.stderr.contains("relay::pickup"), "{}", r.stderr);
}

/// The base case with a dispersion, for the Monte Carlo shards.
const SHARDED: &str = "use std/earth
station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }
station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }
payload A { mass: 10 kg, at: S1 }
eject A to S2 hohmann
dispersion { throw: 1 mm/s, release: 1 ms }
simulate
";

#[test]
fn hostile_merge_refuses_shards_of_other_missions_and_forged_counts() {
    let d = scratch("merge_forged");
    write(&d, "a.relay", SHARDED);
    write(&d, "b.relay", &SHARDED.replace("1 mm/s", "2 mm/s"));
    write(&d, "c.relay", &SHARDED.replace("990 kg", "980 kg"));
    let shard = |script: &str, k: &str, out: &str| {
        let r = relay_in(
            &d,
            &[
                "run",
                script,
                "--json",
                "--samples",
                "40",
                "--seed",
                "3",
                "--shard",
                k,
            ],
            None,
        );
        assert!(r.ok(), "{}", r.stderr);
        write(&d, out, &r.stdout);
        r.stdout
    };
    let a1 = shard("a.relay", "1/2", "a1.json");
    shard("a.relay", "2/2", "a2.json");
    shard("b.relay", "2/2", "b2.json");
    shard("c.relay", "2/2", "c2.json");
    let merged = relay_in(&d, &["merge", "a1.json", "a2.json"], None);
    assert!(merged.ok(), "{}", merged.stderr);
    // Another dispersion, another network: refused, naming the shard.
    for other in ["b2.json", "c2.json"] {
        let r = relay_in(&d, &["merge", "a1.json", other], None);
        assert_eq!(r.code, 1, "{other}: {}", r.stdout);
        assert!(r.stderr.contains("another mission"), "{}", r.stderr);
        assert!(r.stderr.contains(other), "{}", r.stderr);
    }
    // Forged: a count that is not the slice's, a fraction outside [0, 1].
    let mut v: Value = serde_json::from_str(&a1).unwrap();
    v["dispersion"]["monte_carlo"]["samples"] = 7.into();
    write(&d, "forged_count.json", &v.to_string());
    let mut v: Value = serde_json::from_str(&a1).unwrap();
    v["dispersion"]["monte_carlo"]["throws"][0]["pickup"] = 1.5.into();
    write(&d, "forged_fraction.json", &v.to_string());
    let mut v: Value = serde_json::from_str(&a1).unwrap();
    v["dispersion"]["monte_carlo"]["throws"][0]["op"] = 2.into();
    write(&d, "forged_row.json", &v.to_string());
    for (f, says) in [
        ("forged_count.json", "flies 20"),
        ("forged_fraction.json", "not a fraction"),
        ("forged_row.json", "(payload, op)"),
    ] {
        let r = relay_in(&d, &["merge", f, "a2.json"], None);
        assert_eq!(r.code, 1, "{f}");
        assert!(r.stderr.contains(says), "{f}: {}", r.stderr);
    }
}

#[test]
fn hostile_relay_test_never_writes_over_an_input_of_its_run() {
    let d = scratch("test_outputs");
    write(
        &d,
        "net.relay",
        "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n",
    );
    let script = "use \"net.relay\"\nstation S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\nexpect delivered = 1 within 0\n";
    write(&d, "a.relay", script);
    write(&d, "b.relay", &script.replace("12239 km", "12300 km"));
    let r = relay_in(&d, &["test", "--bless", "a.relay"], None);
    assert!(r.ok(), "{}", r.stdout);
    let snapshot = std::fs::read_to_string(d.join("a.snapshot.json")).unwrap();
    // --junit onto a used file, a script, or a snapshot just compared: refused, untouched.
    for target in ["net.relay", "a.relay", "a.snapshot.json"] {
        let before = std::fs::read_to_string(d.join(target)).unwrap();
        let r = relay_in(&d, &["test", "a.relay", "--junit", target], None);
        assert_eq!(r.code, 1, "{target}");
        assert!(
            r.stderr.contains("input of this run"),
            "{target}: {}",
            r.stderr
        );
        assert_eq!(std::fs::read_to_string(d.join(target)).unwrap(), before);
    }
    assert_eq!(
        std::fs::read_to_string(d.join("a.snapshot.json")).unwrap(),
        snapshot
    );
    // --bless through a snapshot that is a symlink onto another script of the run, or
    // onto a file a script uses: refused, the script kept.
    for target in ["a.relay", "net.relay"] {
        let _ = std::fs::remove_file(d.join("b.snapshot.json"));
        std::os::unix::fs::symlink(target, d.join("b.snapshot.json")).unwrap();
        let before = std::fs::read_to_string(d.join(target)).unwrap();
        let r = relay_in(&d, &["test", "--bless", "a.relay", "b.relay"], None);
        assert_eq!(r.code, 1, "{target}: {}", r.stdout);
        assert!(
            r.stdout.contains("input of this run"),
            "{target}: {}",
            r.stdout
        );
        assert_eq!(std::fs::read_to_string(d.join(target)).unwrap(), before);
    }
}

/// Two cycles of the base case's traffic with finite restores at a thrust of THRUST.
const FINITE: &str = "use std/earth
use std/thesis
set thruster { isp: 3000 s, thrust: THRUST }
station S1 { a: dv1, u: u_inner, mass: 1000 kg }
station S2 { a: dv2, u: u_inner, mass: 1000 kg }
station S3 { a: dv3, u: u_inner, mass: 1000 kg }
station S4 { a: dv4, u: u_inner, mass: 1000 kg }
station S5 { a: dv5, u: u_outer, mass: 1000 kg }
traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: S1, to: S5, every: 4 day, cycles: 2 }
maintain { when: every_cycle, burns: finite }
simulate
";

#[test]
fn hostile_a_finite_restore_of_a_weak_thruster_is_refused_at_once() {
    // 1 uN is within the thruster's documented range; a restore at that thrust needs
    // millions of passages. It is refused within seconds, naming the limit, instead of
    // shooting for minutes at hundreds of megabytes.
    let d = scratch("weak_thrust");
    let text = FINITE.replace("THRUST", "1 uN");
    write(&d, "weak.relay", &text);
    let t = Instant::now();
    let r = relay_in(&d, &["run", "weak.relay"], None);
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    assert_eq!(r.code, 1, "{}", r.stdout);
    let flat = r.stderr.replace("\n", " ").replace('│', "");
    let flat = flat.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(flat.contains("relay's limit of 500"), "{flat}");
    assert!(flat.contains("stronger thruster"), "{flat}");
}

/// A solve of many seconds (also the language server's): one J2 throw of 1600 revolutions, shot with the variational
/// equations over 231 days at every Newton step.
pub(crate) const SLOW: &str = "use std/earth
set gravity j2
station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }
station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }
payload A { mass: 10 kg, at: S1 }
eject A to S2 after 100 s tof 20000000 s revs 1600
expect delivered = 1 within 0
";

#[test]
fn hostile_ctrl_c_abandons_a_solve_and_keeps_the_session() {
    let d = scratch("ctrl_c");
    write(&d, "slow.relay", SLOW);
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_relay"));
    cmd.env("XDG_STATE_HOME", &d)
        .env("NO_COLOR", "1")
        .env("TERM", "xterm")
        .current_dir(&d);
    let mut p = rexpect::session::spawn_command(cmd, Some(20_000)).unwrap();
    let prompt = "\u{1b}[?2004h";
    p.exp_string(prompt).unwrap();
    p.send_line(":load slow.relay").unwrap();
    p.exp_string("loaded slow.relay").unwrap();
    p.exp_string(prompt).unwrap();
    for work in ["simulate", ":test"] {
        p.send_line(work).unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        let t = Instant::now();
        p.send_control('c').unwrap();
        p.exp_string("interrupted")
            .unwrap_or_else(|e| panic!("{work}: {e}"));
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{work}: {:?}",
            t.elapsed()
        );
        p.exp_string(prompt).unwrap();
    }
    // The session is whole: its statements are all there, and it goes on.
    p.send_line(":show A").unwrap();
    p.exp_string("S1 -> S2").unwrap();
    p.exp_string(prompt).unwrap();
    p.send_line("1 km + 2 km").unwrap();
    p.exp_string("3 km").unwrap();
    p.exp_string(prompt).unwrap();
    p.send_line(":quit").unwrap();
    p.exp_eof().unwrap();
}

#[test]
fn hostile_a_station_s_partial_dispersion_keeps_the_mission_s_other_field() {
    // `dispersion: { release: 1 ms }` on S1 leaves the mission's `throw`: the same sigmas
    // as without it (before, its `throw` was silently zero).
    let d = scratch("partial_dispersion");
    write(&d, "a.relay", SHARDED);
    write(
        &d,
        "b.relay",
        &SHARDED.replace(
            "mass: 990 kg }",
            "mass: 990 kg, dispersion: { release: 1 ms } }",
        ),
    );
    let a = json_of(&d, &["run", "a.relay", "--json"]);
    let b = json_of(&d, &["run", "b.relay", "--json"]);
    assert_eq!(
        a["dispersion"]["throws"][0]["miss_sigma_m"],
        b["dispersion"]["throws"][0]["miss_sigma_m"]
    );
}

#[test]
fn hostile_a_station_that_drag_brings_down_is_named_with_when_it_fell() {
    let d = scratch("fell");
    let text = "use std/earth\nset mu mu_wgs84\nset gravity zonal 6\nset drag exponential\n\
        set epoch 2031-03-20T12:00:00 UTC\n\
        station L1 { a: earth_radius + 150 km, i: 51.6 deg, mass: 2000 kg, ballistic: 0.05 m^2/kg }\n\
        station L2 { a: earth_radius + 500 km, i: 51.6 deg, u: -0.37 deg, mass: 2000 kg }\n\
        payload P1 { mass: 20 kg, at: L2 }\neject P1 to L1 after 400000 s tof 2600 s\nsimulate\n";
    write(&d, "fall.relay", text);
    let r = relay_in(&d, &["run", "fall.relay", "--json"], None);
    assert_eq!(r.code, 1);
    let j: Value = serde_json::from_str(&r.stdout).unwrap();
    let diag = &j["diagnostics"][0];
    let message = diag["message"].as_str().unwrap();
    assert!(message.contains("station L1 fell"), "{message}");
    assert!(message.contains("2031-03-20T"), "{message}");
    assert!(!message.contains("payload P1"), "{message}");
    assert_eq!(diag["line"], 6, "it points at L1's declaration: {diag}");
}

#[test]
fn hostile_oem_and_czml_share_one_sample_step() {
    // The README's own `--oem DIR --czml PATH --sample-step 30`: exit 2 before.
    let d = scratch("oem_czml");
    write(&d, "x.relay", super::BASE);
    std::fs::create_dir_all(d.join("oem")).unwrap();
    let r = relay_in(
        &d,
        &[
            "run",
            "x.relay",
            "--oem",
            "oem",
            "--czml",
            "x.czml",
            "--sample-step",
            "30",
        ],
        None,
    );
    assert!(r.ok(), "{}", r.stderr);
    assert!(d.join("oem/S1.oem").is_file() && d.join("x.czml").is_file());
}

#[test]
fn hostile_a_finite_restore_of_a_millisecond_burn_flies() {
    // 5e6 to 1e7 N: restores of a millisecond, whose shooting stepped a full second (and
    // then failed with "propagation time must be finite"). They fly, with the impulsive
    // restores' delta-v.
    let d = scratch("strong_thrust");
    let text = &FINITE.replace("THRUST", "8e6 N");
    let dv = |text: &str| -> f64 {
        write(&d, "m.relay", text);
        let j = json_of(&d, &["run", "m.relay", "--json"]);
        j["campaign"]["maintenance_dv_km_s"].as_f64().unwrap()
    };
    let finite = dv(text);
    let impulsive = dv(&text.replace(", burns: finite", ""));
    assert!(
        (finite - impulsive).abs() < 1e-3 * impulsive,
        "finite {finite} against impulsive {impulsive} km/s"
    );
}

#[test]
fn hostile_the_moon_and_sun_serve_to_the_end_of_2099() {
    // The README's 1900 to 2100: an epoch in 2096 was refused (from 2095 on), and a
    // mission in the last days of 2099 failed with "state not finite" (the Sun's window
    // asked its series past 2100). Now 2096 flies, the end of 2099 flies, and an arc that
    // runs into 2100 is the span's own error.
    let d = scratch("ephemeris_end");
    let golden = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/missions/catch_miss.relay"),
    )
    .unwrap();
    for (epoch, flies) in [
        ("2096-03-20T12", true),
        ("2099-12-25T12", true),
        ("2099-12-30T12", false),
    ] {
        write(&d, "e.relay", &golden.replace("2031-03-20T12", epoch));
        let r = relay_in(&d, &["run", "e.relay"], None);
        assert!(!r.stderr.contains("not finite"), "{epoch}: {}", r.stderr);
        if flies {
            assert!(r.ok(), "{epoch}: {}", r.stderr);
        } else {
            assert_eq!(r.code, 1, "{epoch}");
            assert!(
                r.stderr.contains("cover 1900 to 2100"),
                "{epoch}: {}",
                r.stderr
            );
        }
    }
}
