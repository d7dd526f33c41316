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

#[test]
fn val_a_year_of_the_facility_from_the_sums() {
    // `examples/tether_campaign.relay`: 11 cycles, each a catch from 325 km, a toss to GTO
    // and two restore burns by the 66 kW electrodynamic tether.
    let r = Relay::new()
        .args(&["run", "examples/tether_campaign.relay", "--json"])
        .run();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let ev = v["events"].as_array().unwrap();
    let kind = |e: &serde_json::Value| e["kind"].as_str().unwrap().to_string();
    let catches: Vec<_> = ev.iter().filter(|e| kind(e) == "attachment").collect();
    let tosses: Vec<_> = ev.iter().filter(|e| kind(e) == "ejection").collect();
    let burns: Vec<_> = ev.iter().filter(|e| kind(e) == "restore").collect();
    assert_eq!((catches.len(), tosses.len(), burns.len()), (11, 11, 22));
    let (m0, pay) = (15004.0 + 8274.0 + 650.0, 2500.0);
    let (rp_d, ra_d) = (10804.137 * (1.0 - 0.37199), 10804.137 * (1.0 + 0.37199));
    let (r0, r1) = (
        catches[0]["tether"]["arm_minus_km"].as_f64().unwrap(),
        catches[0]["tether"]["arm_plus_km"].as_f64().unwrap(),
    );
    let local = |e: &serde_json::Value| {
        // The payload less the tip, radial and along-track, the tip at the bottom.
        let (r, v) = (v3(&e["r_km"]), v3(&e["v_minus_km_s"]));
        let up = scale(r, 1.0 / norm(r));
        let w = cross(r, v);
        let along = cross(scale(w, 1.0 / norm(w)), up);
        let tip = add(r, scale(up, -r0));
        let d = sub(v3(&e["tether"]["payload_r_km"]), tip);
        (
            d[0] * up[0] + d[1] * up[1],
            d[0] * along[0] + d[1] * along[1],
        )
    };
    let first = local(catches[0]);
    for (k, c) in catches.iter().enumerate() {
        // The facility back on its design orbit when each cycle's catch comes.
        let (rp, ra) = apsides(v3(&c["r_km"]), v3(&c["v_minus_km_s"]));
        assert!(
            (rp - rp_d).abs() < 1e-3 && (ra - ra_d).abs() < 1e-3,
            "cycle {k}: {rp} x {ra}"
        );
        // Each payload comes from the plan's 325 km circular orbit and meets the tip as
        // the plan's does, to a micrometre.
        let pr = v3(&c["tether"]["payload_r_km"]);
        let pv = v3(&c["tether"]["payload_v_km_s"]);
        // (Its radius and semi-major axis: an eccentricity of 1e-8 is below what the
        // apsides resolve.)
        let a = 1.0 / (2.0 / norm(pr) - norm(pv).powi(2) / MU);
        assert!((a - 6703.4625).abs() < 1e-6 && (norm(pr) - 6703.4625).abs() < 1e-6);
        let radial = pr[0] * pv[0] + pr[1] * pv[1] + pr[2] * pv[2];
        assert!(radial.abs() < 1e-9 * norm(pr) * norm(pv));
        let d = local(c);
        assert!(
            (d.0 - first.0).abs() < 1e-9 && (d.1 - first.1).abs() < 1e-9,
            "cycle {k}: {d:?} against {first:?}"
        );
        // Momentum through the catch and the toss.
        let p_before = add(scale(v3(&c["v_minus_km_s"]), m0), scale(pv, pay));
        let p_after = scale(v3(&c["v_plus_km_s"]), m0 + pay);
        assert!(norm(sub(p_before, p_after)) <= 1e-12 * norm(p_before));
        let t = tosses[k];
        let tv = v3(&t["tether"]["payload_v_km_s"]);
        let p_toss = scale(v3(&t["v_minus_km_s"]), m0 + pay);
        let p_split = add(scale(v3(&t["v_plus_km_s"]), m0), scale(tv, pay));
        assert!(norm(sub(p_toss, p_split)) <= 1e-12 * norm(p_toss));
        assert!((t["tether"]["arm_minus_km"].as_f64().unwrap() - r1).abs() < 1e-9);
        // The restore by vis-viva: at the perigee it was tossed at, up to the design
        // apogee; there, up to the design perigee.
        // (The rest's centre of mass recoils in place too: from the joined centre and
        // the tip the payload leaves.)
        let rest_r = scale(
            sub(
                scale(v3(&t["r_km"]), m0 + pay),
                scale(v3(&t["tether"]["payload_r_km"]), pay),
            ),
            1.0 / m0,
        );
        let (rp1, ra1) = apsides(rest_r, v3(&t["v_plus_km_s"]));
        let vis = |r: f64, a: f64| (MU * (2.0 / r - 1.0 / a)).sqrt();
        let dv1 = vis(rp1, (rp1 + ra_d) / 2.0) - vis(rp1, (rp1 + ra1) / 2.0);
        let dv2 = vis(ra_d, (rp_d + ra_d) / 2.0) - vis(ra_d, (rp1 + ra_d) / 2.0);
        let (b1, b2) = (burns[2 * k], burns[2 * k + 1]);
        let got = b1["dv_km_s"].as_f64().unwrap() + b2["dv_km_s"].as_f64().unwrap();
        assert!(
            (got - (dv1 + dv2)).abs() < 1e-9,
            "cycle {k}: {got} against {}",
            dv1 + dv2
        );
        // Its thrust: m dv / F at 66 kW and 33.5 uN/W, no propellant.
        let f_n = 66e3 * 33.5e-6;
        for b in [b1, b2] {
            let want = m0 * b["dv_km_s"].as_f64().unwrap() * 1e3 / f_n;
            assert!((b["burn_time_s"].as_f64().unwrap() - want).abs() < 1e-6 * want);
            assert_eq!(b["propellant_kg"].as_f64().unwrap(), 0.0);
        }
    }
    let st = &v["campaign"]["stations"][0];
    let hours = st["thrust_s"].as_f64().unwrap() / 3600.0;
    assert!((st["energy_kwh"].as_f64().unwrap() - 66.0 * hours).abs() < 1e-6 * 66.0 * hours);
    assert_eq!(v["campaign"]["delivered"], 11);
}
