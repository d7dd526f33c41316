//! The Tether Boost Facility against sums written here: the rigid arm's centre of mass and
//! tip from the masses, the catch and the toss by momentum, the free payload flown by an
//! exact Kepler step of the tests' own (`common/kepler.rs`, not the engine's); linear momentum through every
//! tip event to 1e-12, angular momentum (orbit and spin) through a catch with a residual
//! closing speed, the spin unchanged by a toss.

use crate::builder::Relay;
use crate::kepler::{V3, add, cross, norm, scale, sub, v3};

const MU: f64 = 398600.4418;

/// Periapsis and apoapsis radii of a state, km.
fn apsides(r: V3, v: V3) -> (f64, f64) {
    let a = 1.0 / (2.0 / norm(r) - norm(v).powi(2) / MU);
    let h = norm(cross(r, v));
    let e = (1.0 - h * h / (MU * a)).max(0.0).sqrt();
    (a * (1.0 - e), a * (1.0 + e))
}

fn run_example() -> serde_json::Value {
    let r = Relay::new()
        .args(&["run", "examples/tether_boost_facility.relay", "--json"])
        .run();
    serde_json::from_str(&r.stdout).unwrap()
}

#[test]
fn val_tether_boost_facility_from_the_sums() {
    let v = run_example();
    // The rigid arm: station 15,004 kg at the root, 8,274 kg at 45.23 km, the grapple's
    // 650 kg (and the payload's 2,500 kg) at 100 km.
    let (root, tether, c, grapple, pay, l) = (15004.0, 8274.0, 45.23, 650.0, 2500.0, 100.0);
    let m0 = root + tether + grapple;
    let r0 = l - (tether * c + grapple * l) / m0;
    let m1 = m0 + pay;
    let r1 = l - (tether * c + (grapple + pay) * l) / m1;
    let w = 0.015514;
    let ev = v["events"].as_array().unwrap();
    let (catch, toss) = (&ev[0]["tether"], &ev[1]["tether"]);
    assert!((catch["arm_minus_km"].as_f64().unwrap() - r0).abs() < 1e-9);
    assert!((catch["arm_plus_km"].as_f64().unwrap() - r1).abs() < 1e-9);
    assert!((catch["tip_speed_minus_km_s"].as_f64().unwrap() - w * r0).abs() < 1e-12);
    let g = w * w * r0 * 1e3 / 9.80665;
    assert!((catch["accel_minus_g"].as_f64().unwrap() - g).abs() < 1e-9);
    // The reference table within its rounding.
    assert_eq!((r0 * 1e3).round(), 81644.0);
    assert_eq!((r1 * 1e3).round(), 73920.0);
    assert_eq!((w * r0 * 1e3).round(), 1267.0);
    assert_eq!((w * r1 * 1e3).round(), 1147.0);
    // The catch by momentum: the joined centre from the facility's centre and the payload.
    let before = (v3(&ev[0]["r_km"]), v3(&ev[0]["v_minus_km_s"]));
    let pv = v3(&catch["payload_v_km_s"]);
    let tip_r = add(before.0, scale([-1.0, 0.0, 0.0], r0));
    let joined_v = scale(add(scale(before.1, m0), scale(pv, pay)), 1.0 / m1);
    let joined_r = scale(add(scale(before.0, m0), scale(tip_r, pay)), 1.0 / m1);
    assert!(norm(sub(joined_v, v3(&ev[0]["v_plus_km_s"]))) < 1e-12);
    let (rp, ra) = apsides(joined_r, joined_v);
    assert_eq!((rp - 6378.137).round(), 399.0, "joined perigee {rp}");
    assert!(((ra - 6378.137) - 7199.0).abs() < 1.0, "joined apogee {ra}");
    // Momentum through the catch and the toss, 1e-12 relative.
    let p_before = add(scale(before.1, m0), scale(pv, pay));
    let p_after = scale(v3(&ev[0]["v_plus_km_s"]), m1);
    assert!(norm(sub(p_before, p_after)) <= 1e-12 * norm(p_before));
    let (tr, tv) = (v3(&toss["payload_r_km"]), v3(&toss["payload_v_km_s"]));
    let p_toss = scale(v3(&ev[1]["v_minus_km_s"]), m1);
    let p_split = add(scale(v3(&ev[1]["v_plus_km_s"]), m0), scale(tv, pay));
    assert!(norm(sub(p_toss, p_split)) <= 1e-12 * norm(p_toss));
    // The payload leaves on GTO and the facility drops; the momentum the payload took away
    // is the table's 240 m/s.
    let (prp, pra) = apsides(tr, tv);
    assert_eq!((prp - 6378.137).round(), 473.0);
    assert!(
        ((pra - 6378.137) - 35786.0).abs() < 2.0,
        "payload apogee {pra}"
    );
    let debt = pay * (norm(tv) - norm(pv)) / m0;
    assert_eq!((debt * 1e3).round(), 240.0, "momentum debt {debt}");
    let f = &v["stations"][0]["final"];
    // The table truncates here (391.5 km).
    assert!((f["rp_km"].as_f64().unwrap() - 6378.137 - 391.0).abs() < 1.0);
    assert_eq!((f["ra_km"].as_f64().unwrap() - 6378.137).round(), 6105.0);
    // The catch window of the 10 m grapple: +-sqrt(2 d / a_n), sqrt(2 a_n d) at its edges.
    let an = w * w * r0 * 1e3;
    assert!((catch["window_s"].as_f64().unwrap() - (2.0 * 10.0 / an).sqrt()).abs() < 1e-9);
    assert!((catch["window_speed_m_s"].as_f64().unwrap() - (2.0 * an * 10.0).sqrt()).abs() < 1e-9);
    // A toss leaves the spin as it was.
    assert_eq!(toss["spin_rad_s"], catch["spin_rad_s"]);
}

fn kepler(r0: V3, v0: V3, dt: f64) -> (V3, V3) {
    crate::kepler::kepler(r0, v0, dt, MU)
}

#[test]
fn val_a_free_payload_is_caught_where_kepler_puts_it() {
    let v = run_example();
    // The payload's orbit: circular at 6703.4625 km, u = -36.3617 deg at t = 0.
    let (a, u) = (6703.4625_f64, (-36.3617_f64).to_radians());
    let speed = (MU / a).sqrt();
    let r0 = [a * u.cos(), a * u.sin(), 0.0];
    let v0 = [-speed * u.sin(), speed * u.cos(), 0.0];
    let ev = &v["events"][0];
    let t = ev["time_s"].as_f64().unwrap();
    let (r, vv) = kepler(r0, v0, t);
    let tip = &ev["tether"];
    assert!(norm(sub(r, v3(&tip["payload_r_km"]))) < 1e-6, "{r:?}");
    assert!(norm(sub(vv, v3(&tip["payload_v_km_s"]))) < 1e-9);
    // The catch at T's first perigee: T's radius there is its perigee radius.
    let rp = 10804.137 * (1.0 - 0.37199);
    assert!((norm(v3(&ev["r_km"])) - rp).abs() < 1e-6);
    // The tossed payload flown by the same step: its state at the mission end.
    let toss = &v["events"][1]["tether"];
    let p = &v["payloads"][0]["final_state"];
    let (pr, pv) = kepler(v3(&toss["payload_r_km"]), v3(&toss["payload_v_km_s"]), 0.0);
    assert!(norm(sub(pr, v3(&p["r_km"]))) < 1e-9 && norm(sub(pv, v3(&p["v_km_s"]))) < 1e-12);
}

#[test]
fn val_a_residual_closing_speed_turns_into_spin_conserving_angular_momentum() {
    // The example's catch closes at 5 cm/s: its angular momentum about the joined centre,
    // orbit and spin, is the same before and after.
    let v = run_example();
    let ev = &v["events"][0];
    let t = &ev["tether"];
    let (root, tether, c, grapple, pay, l) = (15004.0, 8274.0, 45.23, 650.0, 2500.0, 100.0);
    let m0 = root + tether + grapple;
    let m1 = m0 + pay;
    let inertia = |held: f64, m: f64| {
        let x = (tether * c + (grapple + held) * l) / m;
        root * x * x + tether * (c - x).powi(2) + (grapple + held) * (l - x).powi(2)
    };
    let (rc, vc) = (v3(&ev["r_km"]), v3(&ev["v_minus_km_s"]));
    // The grapple takes the payload at the tip (the bottom of the swing, at perigee on
    // +x), within its envelope of where the payload is.
    let r0 = l - (tether * c + grapple * l) / m0;
    let pr = add(rc, [-r0, 0.0, 0.0]);
    assert!(norm(sub(pr, v3(&t["payload_r_km"]))) < 1e-2);
    let pv = v3(&t["payload_v_km_s"]);
    let axis = [0.0, 0.0, 1.0];
    let w0 = 0.015514;
    // About the origin: each body's r x m v, and each rigid body's own spin I w.
    let h_before = add(
        add(scale(cross(rc, vc), m0), scale(cross(pr, pv), pay)),
        scale(axis, inertia(0.0, m0) * w0),
    );
    let rc1 = scale(add(scale(rc, m0), scale(pr, pay)), 1.0 / m1);
    let vc1 = v3(&ev["v_plus_km_s"]);
    let w1 = t["spin_rad_s"].as_f64().unwrap();
    let h_after = add(
        scale(cross(rc1, vc1), m1),
        scale(axis, inertia(pay, m1) * w1),
    );
    assert!(
        norm(sub(h_before, h_after)) <= 1e-9 * norm(h_before),
        "{h_before:?} {h_after:?}"
    );
    assert!(w1 != w0, "the residual changed the spin");
}

#[test]
fn regress_a_payload_never_caught_is_exported_on_its_own_orbit() {
    // A free payload no tether catches is still a body of the mission: its OEM is its own
    // orbit over the mission, and its end is where Kepler puts it.
    let r = Relay::new()
        .script(
            "use std/earth\nstation S1 { a: 8000 km, mass: 1000 kg }\nstation S2 { a: 9000 km, u: 90 deg, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\npayload F { mass: 5 kg, orbit: { a: 7000 km, e: 0.01, nu: 10 deg } }\neject A to S2 hohmann\nsimulate\n",
        )
        .args(&["run", "mission.relay", "--oem", "oem", "--json"])
        .code(0)
        .run();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let f = v["payloads"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "F")
        .unwrap();
    assert!((f["final"]["a_km"].as_f64().unwrap() - 7000.0).abs() < 1e-6);
    let oem = std::fs::read_to_string(r.dir.join("oem").join("F.oem")).unwrap();
    assert!(
        oem.contains("COMMENT free flight on its own orbit"),
        "{oem}"
    );
    assert!(oem.contains("META_START"));
}

#[test]
fn val_the_spin_upkeep_is_the_arm_s_rotational_energy() {
    // The facility's motor (20 kW): the energy to put the spin back to its design 0.015514
    // rad/s after the catch's residual turned it, and to rephase the arm by the 97.14 deg
    // the toss needs against the free spin, each from the arm's own inertia written here.
    let v = run_example();
    let (root, tether, c, grapple, pay, l) = (15004.0, 8274.0, 45.23, 650.0, 2500.0, 100.0);
    let inertia = |held: f64| {
        let m = root + tether + grapple + held;
        let x = (tether * c + (grapple + held) * l) / m;
        (root * x * x + tether * (c - x).powi(2) + (grapple + held) * (l - x).powi(2)) * 1e6
    };
    let ev = v["events"].as_array().unwrap();
    let (w0, w1) = (0.015514, ev[0]["tether"]["spin_rad_s"].as_f64().unwrap());
    let spins = &v["ledger"]["spins"][0];
    let restore = 0.5 * inertia(0.0) * (w0 * w0 - w1 * w1).abs();
    let got = spins["restore_energy_j"].as_f64().unwrap();
    assert!((got - restore).abs() <= 1e-9 * restore, "{got} {restore}");
    // The rephasing: the rate that turns the arm by the needed angle over the interval,
    // made at the catch (the tip holding the payload) and undone at the toss.
    let dt = ev[1]["time_s"].as_f64().unwrap() - ev[0]["time_s"].as_f64().unwrap();
    let dw = ev[1]["tether"]["rephase_deg"]
        .as_f64()
        .unwrap()
        .to_radians()
        / dt;
    let rephase = inertia(pay) * ((w1 + dw).powi(2) - w1 * w1).abs();
    let got = spins["rephase_energy_j"].as_f64().unwrap();
    assert!((got - rephase).abs() <= 1e-9 * rephase, "{got} {rephase}");
    // At 20 kW it fits its interval.
    let t = spins["rephase_time_s"].as_f64().unwrap();
    assert!((t - rephase / 20e3).abs() <= 1e-9 * t && t < dt);
    assert!(spins.get("too_slow_events").is_none());
}
