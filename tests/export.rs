//! CCSDS OEM and CZML exports through the real binary, against analytic truth (a circular
//! orbit before its station's first event), and the refusals of bad export requests.
//! The Python suite also reads the OEM back with an independent parser.

use crate::builder::Relay;
use std::path::{Path, PathBuf};

const MU: f64 = 398_600.441_8;

const SCRIPT: &str = "set mu 398600.4418 km^3/s^2
set epoch 2031-03-20T12:00:00 UTC
station S1 { a: 8000 km, mass: 1000 kg }
station S2 { a: 9000 km, u: 90 deg, mass: 1000 kg }
payload A { mass: 10 kg, at: S1 }
eject A to S2 at 2031-03-20T13:00:00 UTC tof 5000 s
eject A to S1 after 2200.5 s tof 4000 s
simulate
";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relay-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn relay(dir: &Path, args: &[&str]) -> (String, String, i32) {
    let r = Relay::new()
        .current_dir(dir)
        .env("SOURCE_DATE_EPOCH", "1900000000")
        .args(args)
        .run();
    (r.stdout, r.stderr, r.code)
}

/// Seconds after 2031-03-20T12:00:00 of an epoch on that day or the next.
fn secs(epoch: &str) -> f64 {
    let (date, clock) = epoch.split_once('T').unwrap();
    let day: f64 = date[8..10].parse().unwrap();
    let mut p = clock.split(':');
    let h: f64 = p.next().unwrap().parse().unwrap();
    let m: f64 = p.next().unwrap().parse().unwrap();
    let s: f64 = p.next().unwrap().parse().unwrap();
    (day - 20.0) * 86_400.0 + (h - 12.0) * 3600.0 + m * 60.0 + s
}

/// The segments of an OEM: (metadata lines, samples (t, state)).
type Segments = Vec<(Vec<(String, String)>, Vec<(f64, [f64; 6])>)>;

fn segments(text: &str) -> Segments {
    let mut out: Segments = Vec::new();
    let mut in_meta = false;
    for line in text.lines() {
        match line.trim() {
            "META_START" => {
                in_meta = true;
                out.push((Vec::new(), Vec::new()));
            }
            "META_STOP" => in_meta = false,
            l if in_meta => {
                let (k, v) = l.split_once('=').unwrap();
                out.last_mut()
                    .unwrap()
                    .0
                    .push((k.trim().into(), v.trim().into()));
            }
            l if !out.is_empty() && !l.is_empty() && !l.starts_with("COMMENT") => {
                let f: Vec<&str> = l.split_whitespace().collect();
                assert_eq!(f.len(), 7, "{l}");
                let mut s = [0.0; 6];
                for k in 0..6 {
                    s[k] = f[k + 1].parse().unwrap();
                }
                out.last_mut().unwrap().1.push((secs(f[0]), s));
            }
            _ => {}
        }
    }
    out
}

#[test]
fn oem_has_the_standard_keywords_a_segment_per_arc_and_circular_truth() {
    let d = tmp("oem");
    std::fs::write(d.join("m.relay"), SCRIPT).unwrap();
    let (_, err, code) = relay(
        &d,
        &["run", "m.relay", "--oem", "oem", "--sample-step", "120"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("wrote 3 CCSDS OEM files"), "{err}");
    let s2 = std::fs::read_to_string(d.join("oem/S2.oem")).unwrap();
    for k in [
        "CCSDS_OEM_VERS = 2.0",
        "CREATION_DATE = 2030-03-17T17:46:40",
        "ORIGINATOR = relay",
    ] {
        assert!(s2.contains(k), "{k}");
    }
    let segs = segments(&s2);
    // S2 catches A at 8600 s and throws it at 10800.5 s: three arcs.
    assert_eq!(segs.len(), 3);
    for (meta, samples) in &segs {
        let get = |k: &str| meta.iter().find(|(x, _)| x == k).map(|(_, v)| v.as_str());
        for k in [
            "OBJECT_NAME",
            "OBJECT_ID",
            "CENTER_NAME",
            "REF_FRAME",
            "TIME_SYSTEM",
            "START_TIME",
            "STOP_TIME",
        ] {
            assert!(get(k).is_some(), "{k}");
        }
        assert_eq!(get("CENTER_NAME"), Some("EARTH"));
        assert_eq!(get("REF_FRAME"), Some("EME2000"));
        assert_eq!(get("TIME_SYSTEM"), Some("UTC"));
        assert_eq!(secs(get("START_TIME").unwrap()), samples[0].0);
        assert_eq!(secs(get("STOP_TIME").unwrap()), samples.last().unwrap().0);
        assert!(
            samples.windows(2).all(|w| w[1].0 > w[0].0),
            "times increase"
        );
    }
    assert_eq!(segs[0].1.last().unwrap().0, 8600.0);
    assert_eq!(segs[1].1[0].0, 8600.0);
    assert_eq!(segs[2].1[0].0, 10_800.5);
    // Before its first event S2 is on its circular orbit, u = 90 deg at t = 0.
    let (r, n) = (9000.0, (MU / 9000.0_f64.powi(3)).sqrt());
    for (t, s) in &segs[0].1 {
        let u = std::f64::consts::FRAC_PI_2 + n * t;
        let want = [
            r * u.cos(),
            r * u.sin(),
            0.0,
            -r * n * u.sin(),
            r * n * u.cos(),
            0.0,
        ];
        let dr = ((s[0] - want[0]).powi(2) + (s[1] - want[1]).powi(2) + s[2].powi(2)).sqrt();
        let dv = ((s[3] - want[3]).powi(2) + (s[4] - want[4]).powi(2) + s[5].powi(2)).sqrt();
        assert!(dr < 1e-6, "t = {t}: {dr} km");
        assert!(dv < 1e-6, "t = {t}: {dv} km/s");
    }
    // The payload rides S1, flies, rides S2 and flies back (arriving as the mission ends).
    let a = segments(&std::fs::read_to_string(d.join("oem/A.oem")).unwrap());
    assert_eq!(a.len(), 4);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn without_an_epoch_the_oem_is_in_tt_from_j2000() {
    let d = tmp("tt");
    let text = SCRIPT
        .replace("set epoch 2031-03-20T12:00:00 UTC\n", "")
        .replace("at 2031-03-20T13:00:00 UTC", "after 3600 s");
    std::fs::write(d.join("m.relay"), text).unwrap();
    let (_, err, code) = relay(&d, &["run", "m.relay", "--oem", "oem"]);
    assert_eq!(code, 0, "{err}");
    let s1 = std::fs::read_to_string(d.join("oem/S1.oem")).unwrap();
    assert!(s1.contains("TIME_SYSTEM = TT"));
    assert!(s1.contains("START_TIME = 2000-01-01T12:00:00.000000"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn czml_has_a_clock_entities_and_events_at_the_right_places() {
    let d = tmp("czml");
    std::fs::write(d.join("m.relay"), SCRIPT).unwrap();
    let (_, err, code) = relay(
        &d,
        &["run", "m.relay", "--czml", "m.czml", "--sample-step", "60"],
    );
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m.czml")).unwrap()).unwrap();
    let packets = doc.as_array().unwrap();
    assert_eq!(packets[0]["id"], "document");
    assert_eq!(
        packets[0]["clock"]["interval"],
        "2031-03-20T12:00:00.000000Z/2031-03-20T16:06:40.500000Z"
    );
    let ids: Vec<&str> = packets.iter().map(|p| p["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "document", "S1", "S2", "A", "event/1", "event/2", "event/3", "event/4"
        ]
    );
    // S1's first interval is its circular orbit before the first throw at 3600 s, in metres
    // and metres per second, for Cesium's Hermite interpolation through the velocities.
    let first = &packets[1]["position"][0];
    assert_eq!(first["referenceFrame"], "INERTIAL");
    assert_eq!(first["interpolationAlgorithm"], "HERMITE");
    let c: Vec<f64> = first["cartesianVelocity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let n = (MU / 8000.0_f64.powi(3)).sqrt();
    let v = 8.0e6 * n;
    assert_eq!(c.len(), 7 * 61, "every 60 s from 0 to 3600 s");
    for k in c.chunks(7) {
        let (t, x, y, vx, vy) = (k[0], k[1], k[2], k[4], k[5]);
        assert!(
            (x - 8.0e6 * (n * t).cos()).abs() < 1e-3 && (y - 8.0e6 * (n * t).sin()).abs() < 1e-3
        );
        assert!((vx + v * (n * t).sin()).abs() < 1e-5 && (vy - v * (n * t).cos()).abs() < 1e-5);
    }
    assert_eq!(c[c.len() - 7], 3600.0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_export_requests_are_refused_before_any_work() {
    let d = tmp("bad");
    std::fs::write(d.join("m.relay"), SCRIPT).unwrap();
    std::fs::write(d.join("file"), "x").unwrap();
    let (_, err, code) = relay(&d, &["run", "m.relay", "--oem", "file"]);
    assert_eq!(code, 1);
    assert!(err.contains("not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(d.join("file")).unwrap(), "x");
    let (_, err, code) = relay(&d, &["run", "m.relay", "--czml", "m.relay"]);
    assert_eq!(code, 1);
    assert!(err.contains("input of this run"), "{err}");
    assert_eq!(std::fs::read_to_string(d.join("m.relay")).unwrap(), SCRIPT);
    let (_, err, code) = relay(
        &d,
        &["run", "m.relay", "--czml", "x.czml", "--sample-step", "0"],
    );
    assert_eq!(code, 2, "{err}");
    let (_, err, code) = relay(
        &d,
        &["run", "m.relay", "--oem", "o", "--sample-step", "nan"],
    );
    assert_eq!(code, 2, "{err}");
    // A sample count over the limit is refused, and nothing is written.
    let (_, err, code) = relay(
        &d,
        &["run", "m.relay", "--oem", "o2", "--sample-step", "0.001"],
    );
    assert_eq!(code, 1);
    assert!(err.contains("over relay's limit"), "{err}");
    assert!(std::fs::read_dir(d.join("o2")).map_or(true, |mut e| e.next().is_none()));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn json_gives_every_event_and_drift_row_its_epoch() {
    let d = tmp("json");
    std::fs::write(
        d.join("m.relay"),
        SCRIPT.replace("simulate\n", "simulate\nreport drift\n"),
    )
    .unwrap();
    let (out, err, code) = relay(&d, &["run", "m.relay", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The script throws at 13:00:00 UTC; t = 0 is 12:00:00 UTC and the last catch comes
    // 14800.5 s after it.
    assert_eq!(j["epoch"], "2031-03-20T12:00:00.000000000 UTC");
    assert_eq!(j["end_epoch"], "2031-03-20T16:06:40.500000000 UTC");
    let events = j["events"].as_array().unwrap();
    assert_eq!(events[0]["time_s"], 3600.0);
    assert_eq!(events[0]["epoch"], "2031-03-20T13:00:00.000000000 UTC");
    for e in events {
        let t = e["time_s"].as_f64().unwrap();
        let ep = e["epoch"].as_str().unwrap();
        assert!((secs(&ep[..29]) - t).abs() < 1e-6, "{ep} vs {t}");
    }
    let drift = j["drift"].as_array().unwrap();
    assert_eq!(drift[0]["epoch"], "2031-03-20T13:00:00.000000000 UTC");
    // Without an epoch, there are no epoch fields.
    let plain = SCRIPT
        .replace("set epoch 2031-03-20T12:00:00 UTC\n", "")
        .replace("at 2031-03-20T13:00:00 UTC", "after 3600 s");
    std::fs::write(d.join("p.relay"), plain).unwrap();
    let (out, _, code) = relay(&d, &["run", "p.relay", "--json"]);
    assert_eq!(code, 0);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(j.get("epoch").is_none() && j["events"][0].get("epoch").is_none());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn val_a_tethers_tip_is_an_object_of_its_own_the_arm_from_its_centre_of_mass() {
    // The Tether Boost Facility: `T.tip.oem` beside `T.oem`. Its tip, checked against the
    // centre of mass flown here by Kepler from T's own segment: as far from it as the arm
    // the masses give (81.644 km before the catch, 73.920 km holding the payload), turning
    // at least at its spin (its rephasing adds to it), perpendicular to the arm; the
    // payload held at the tip is the tip, and its free flight ends there.
    let dir = tmp("tip");
    let text = std::fs::read_to_string("examples/tether_boost_facility.relay")
        .unwrap()
        .replace(
            "set mu mu_wgs84",
            "set mu mu_wgs84\nset epoch 2031-03-20T12:00:00 UTC",
        );
    std::fs::write(dir.join("t.relay"), text).unwrap();
    let (_, err, code) = relay(&dir, &["run", "t.relay", "--oem", "oem"]);
    assert_eq!(code, 0, "{err}");
    let read = |n: &str| segments(&std::fs::read_to_string(dir.join("oem").join(n)).unwrap());
    let (cm, tip, payload) = (read("T.oem"), read("T.tip.oem"), read("P.oem"));
    let mass = |held: f64| 15004.0 + 8274.0 + 650.0 + held;
    let arm = |held: f64| 100.0 - (8274.0 * 45.23 + (650.0 + held) * 100.0) / mass(held);
    let v3 = |s: &[f64; 6], k: usize| [s[k], s[k + 1], s[k + 2]];
    let mut checked = 0;
    for (k, (_, samples)) in tip.iter().enumerate() {
        let (t0, s0) = cm[k].1[0];
        let held = if k == 0 { 0.0 } else { 2500.0 };
        for (t, s) in samples {
            let (r, v) = crate::kepler::kepler(v3(&s0, 0), v3(&s0, 3), t - t0, MU);
            let rel = crate::kepler::sub(v3(s, 0), r);
            let rel_v = crate::kepler::sub(v3(s, 3), v);
            let d = crate::kepler::norm(rel);
            assert!((d - arm(held)).abs() < 1e-5, "piece {k} at {t}: {d} km");
            let along = rel.iter().zip(&rel_v).map(|(a, b)| a * b).sum::<f64>();
            let cos = along / (d * crate::kepler::norm(rel_v));
            assert!(cos.abs() < 1e-6, "piece {k} at {t}: {cos}");
            assert!(crate::kepler::norm(rel_v) >= 0.015514 * d * (1.0 - 1e-9));
            checked += 1;
        }
    }
    assert!(checked > 900, "{checked}");
    // The payload: its own orbit, the tip, then tossed.
    assert_eq!(payload.len(), 3);
    let (t_catch, held) = payload[1].1[0];
    let (_, flown) = *payload[0].1.last().unwrap();
    let miss = crate::kepler::norm(crate::kepler::sub(v3(&flown, 0), v3(&held, 0)));
    assert!(miss < 1e-3, "the free flight ends {miss} km from the tip");
    for (t, s) in &payload[1].1 {
        let at = tip
            .iter()
            .flat_map(|(_, x)| x)
            .find(|(u, _)| u == t)
            .unwrap();
        assert!(crate::kepler::norm(crate::kepler::sub(v3(s, 0), v3(&at.1, 0))) < 1e-9);
    }
    assert!(t_catch > 0.0);
}
