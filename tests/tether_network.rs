//! The section 6.4 base case flown by tethers (`examples/base_case_tethers.relay`) against
//! sums written here: each tip's state from its centre of mass, phase and arm; every hop
//! flown from the thrower's tip by the tests' own Kepler step to the catcher's tip, met
//! within 1 mm and 1 mm/s; linear momentum through every event and angular momentum
//! (orbit and spin) through every catch.

use crate::builder::Relay;
use crate::kepler::{V3, add, cross, norm, scale, sub, v3};

/// The thesis's mu, which `std/earth` sets.
pub(crate) const MU: f64 = 3.986e5;

pub(crate) fn unit(a: V3) -> V3 {
    scale(a, 1.0 / norm(a))
}
fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

/// The example's tethers: (root kg, length km); each 100 kg with its centroid at mid
/// length and a 10 kg grapple.
pub(crate) const MAKES: [(f64, f64); 5] = [
    (880.0, 10.602),
    (890.0, 11.263),
    (890.0, 11.172),
    (890.0, 9.693),
    (880.0, 7.134),
];
pub(crate) const TETHER_KG: f64 = 100.0;
pub(crate) const GRAPPLE_KG: f64 = 10.0;
pub(crate) const PAYLOAD_KG: f64 = 10.0;

/// Centre of mass to tip, km, and the moment of inertia about the centre, kg km^2, of
/// station `s`'s arm holding `held` kg at its tip.
pub(crate) fn arm(s: usize, held: f64) -> (f64, f64) {
    let (root, l) = MAKES[s];
    let c = l / 2.0;
    let m = root + TETHER_KG + GRAPPLE_KG + held;
    let x = (TETHER_KG * c + (GRAPPLE_KG + held) * l) / m;
    let inertia =
        root * x * x + TETHER_KG * (c - x).powi(2) + (GRAPPLE_KG + held) * (l - x).powi(2);
    (l - x, inertia)
}

/// The tip's state: the centre of mass `r`, `v`, the arm `phase_deg` from the local
/// vertical turned with the orbit (a prograde spin), `radius` long, its tip moving at
/// `speed` about the centre.
fn tip(r: V3, v: V3, phase_deg: f64, radius: f64, speed: f64) -> (V3, V3, V3) {
    let up = unit(r);
    let axis = unit(cross(r, v));
    let ahead = cross(axis, up);
    let (s, c) = phase_deg.to_radians().sin_cos();
    let dir = add(scale(up, c), scale(ahead, s));
    (
        add(r, scale(dir, radius)),
        add(v, scale(cross(axis, dir), speed)),
        axis,
    )
}

fn kepler(r0: V3, v0: V3, dt: f64) -> (V3, V3) {
    crate::kepler::kepler(r0, v0, dt, MU)
}

fn run_example() -> serde_json::Value {
    run("examples/base_case_tethers.relay")
}

fn run(path: &str) -> serde_json::Value {
    let r = Relay::new().args(&["run", path, "--json"]).run();
    assert_eq!(r.code, 0, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

pub(crate) fn station(ev: &serde_json::Value) -> usize {
    let s = ev["station"].as_str().unwrap();
    s[1..].parse::<usize>().unwrap() - 1
}

#[test]
fn val_base_case_tethers_every_hop_meets_the_next_tip_by_kepler() {
    every_hop_meets_the_next_tip_by_kepler(&run_example());
}

#[test]
fn val_the_optimized_tether_network_still_meets_every_tip_by_kepler() {
    // The optimizer's plan (`optimize_base_case_tethers.relay`) is a closed network too,
    // cheaper than the plan it started from, and every tip within its 3 g.
    let v = run("examples/optimize_base_case_tethers.relay");
    every_hop_meets_the_next_tip_by_kepler(&v);
    let energy = |v: &serde_json::Value| f(&v["costs"]["energy_km2_s2"]);
    assert!(energy(&v) < 0.99 * energy(&run_example()), "{}", energy(&v));
    for ev in v["events"].as_array().unwrap() {
        let t = &ev["tether"];
        assert!(f(&t["accel_minus_g"]).max(f(&t["accel_plus_g"])) <= 3.0 + 1e-12);
    }
}

fn every_hop_meets_the_next_tip_by_kepler(v: &serde_json::Value) {
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 16);
    // What each station's tip holds as the events go: U1 starts on S1, D1 on S5.
    let mut held = [PAYLOAD_KG, 0.0, 0.0, 0.0, PAYLOAD_KG];
    let mut checked = 0;
    for (k, ev) in events.iter().enumerate() {
        let s = station(ev);
        let t = &ev["tether"];
        // The arm from the masses, and the tip from the centre, phase and tip speed.
        let (radius, _) = arm(s, held[s]);
        assert!((f(&t["arm_minus_km"]) - radius).abs() < 1e-12, "event {k}");
        let (r, vv) = (v3(&ev["r_km"]), v3(&ev["v_minus_km_s"]));
        let (tr, tv, _) = tip(
            r,
            vv,
            f(&t["phase_deg"]),
            radius,
            f(&t["tip_speed_minus_km_s"]),
        );
        // A toss releases at the tip; a catch takes the payload within 1 mm of it.
        let within = if ev["kind"] == "ejection" { 1e-9 } else { 1e-6 };
        assert!(norm(sub(tr, v3(&t["payload_r_km"]))) < within, "event {k}");
        if ev["kind"] == "ejection" {
            // A toss leaves at the tip's velocity; flown to its catch, it meets that tip.
            assert!(norm(sub(tv, v3(&t["payload_v_km_s"]))) < 1e-12, "event {k}");
            let catch = events[k + 1..]
                .iter()
                .find(|e| e["payload"] == ev["payload"])
                .unwrap();
            let dt = f(&catch["time_s"]) - f(&ev["time_s"]);
            let (pr, pv) = kepler(tr, tv, dt);
            let c = station(catch);
            let ct = &catch["tether"];
            let (cr, cv, _) = tip(
                v3(&catch["r_km"]),
                v3(&catch["v_minus_km_s"]),
                f(&ct["phase_deg"]),
                arm(c, held[c]).0,
                f(&ct["tip_speed_minus_km_s"]),
            );
            assert!(
                norm(sub(pr, cr)) < 1e-6,
                "hop from event {k}: {} km",
                norm(sub(pr, cr))
            );
            assert!(
                norm(sub(pv, cv)) < 1e-6,
                "hop from event {k}: {} km/s",
                norm(sub(pv, cv))
            );
            checked += 1;
            held[s] -= PAYLOAD_KG;
        } else {
            held[s] += PAYLOAD_KG;
        }
    }
    assert_eq!(checked, 8);
}

#[test]
fn val_base_case_tethers_conserves_momentum_and_angular_momentum() {
    let v = run_example();
    let events = v["events"].as_array().unwrap();
    let mut held = [PAYLOAD_KG, 0.0, 0.0, 0.0, PAYLOAD_KG];
    for (k, ev) in events.iter().enumerate() {
        let s = station(ev);
        let t = &ev["tether"];
        let m0 = MAKES[s].0 + TETHER_KG + GRAPPLE_KG + held[s];
        let (r, v0, v1) = (
            v3(&ev["r_km"]),
            v3(&ev["v_minus_km_s"]),
            v3(&ev["v_plus_km_s"]),
        );
        let (pr, pv) = (v3(&t["payload_r_km"]), v3(&t["payload_v_km_s"]));
        let (radius0, inertia0) = arm(s, held[s]);
        let w0 = f(&t["tip_speed_minus_km_s"]) / radius0;
        let w1 = f(&t["spin_rad_s"]);
        let axis = unit(cross(r, v0));
        let toss = ev["kind"] == "ejection";
        let (m1, held1) = if toss {
            (m0 - PAYLOAD_KG, held[s] - PAYLOAD_KG)
        } else {
            (m0 + PAYLOAD_KG, held[s] + PAYLOAD_KG)
        };
        let (_, inertia1) = arm(s, held1);
        // Linear momentum: the station and the payload before and after.
        let (p_before, p_after) = if toss {
            (scale(v0, m0), add(scale(v1, m1), scale(pv, PAYLOAD_KG)))
        } else {
            (add(scale(v0, m0), scale(pv, PAYLOAD_KG)), scale(v1, m1))
        };
        assert!(
            norm(sub(p_before, p_after)) <= 1e-12 * norm(p_before),
            "event {k}"
        );
        // Angular momentum about the Earth's centre: each body's r x m v and the arm's
        // I w, the centre of mass moving to the joined (or remaining) body's.
        let (r1, h_before, h_after);
        if toss {
            r1 = scale(sub(scale(r, m0), scale(pr, PAYLOAD_KG)), 1.0 / m1);
            h_before = add(scale(cross(r, v0), m0), scale(axis, inertia0 * w0));
            h_after = add(
                add(scale(cross(r1, v1), m1), scale(cross(pr, pv), PAYLOAD_KG)),
                scale(axis, inertia1 * w1),
            );
        } else {
            r1 = scale(add(scale(r, m0), scale(pr, PAYLOAD_KG)), 1.0 / m1);
            h_before = add(
                add(scale(cross(r, v0), m0), scale(cross(pr, pv), PAYLOAD_KG)),
                scale(axis, inertia0 * w0),
            );
            h_after = add(scale(cross(r1, v1), m1), scale(axis, inertia1 * w1));
        }
        assert!(
            norm(sub(h_before, h_after)) <= 1e-10 * norm(h_before),
            "event {k}: {h_before:?} {h_after:?}"
        );
        // Caught at the tip's own velocity, the spin is the one it had.
        assert!((w1 - w0).abs() <= 1e-9 * w0, "event {k}: {w0} -> {w1}");
        held[s] = held1;
    }
}

#[test]
fn regress_an_unresolved_auto_spin_is_an_error_not_a_nan() {
    // A scenario built by hand with `spin: auto` and no hop to solve it: the solver says
    // so rather than flying a tether with no spin.
    let text = std::fs::read_to_string("examples/tether_boost_facility.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("t.relay", &text, None).unwrap();
    let mut scn = prog.scenario;
    scn.stations[0].tether.as_mut().unwrap().spin = relay::engine::tether::Spin::Auto;
    let err = relay::engine::solve::solve_tips(scn)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`spin: auto` has no rate yet"), "{err}");
}

#[test]
fn regress_the_plan_written_by_out_flies_the_solved_network() {
    // `--out` writes each solved `spin: auto` rate and each hop's solved phases: the plan
    // it writes flies the same mission, every tip event at the same time, spin and phase.
    let dir = std::env::temp_dir().join(format!("relay_tether_out_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("solved.relay");
    let r = Relay::new()
        .args(&[
            "run",
            "examples/base_case_tethers.relay",
            "--out",
            out.to_str().unwrap(),
        ])
        .run();
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        !text.contains("spin: auto") && text.contains("release_phase"),
        "{text}"
    );
    let again = Relay::new()
        .args(&["run", out.to_str().unwrap(), "--json"])
        .run();
    assert_eq!(again.code, 0, "{}", again.stderr);
    let b: serde_json::Value = serde_json::from_str(&again.stdout).unwrap();
    let a = run_example();
    let cost = |v: &serde_json::Value| f(&v["costs"]["energy_km2_s2"]);
    assert!(
        (cost(&a) / cost(&b) - 1.0).abs() < 1e-12,
        "{} vs {}",
        cost(&a),
        cost(&b)
    );
    let (ea, eb) = (
        a["events"].as_array().unwrap(),
        b["events"].as_array().unwrap(),
    );
    assert_eq!(ea.len(), eb.len());
    for (x, y) in ea.iter().zip(eb) {
        assert!((f(&x["time_s"]) - f(&y["time_s"])).abs() < 1e-6);
        let (tx, ty) = (&x["tether"], &y["tether"]);
        if tx.is_object() {
            assert!((f(&tx["spin_rad_s"]) - f(&ty["spin_rad_s"])).abs() < 1e-12);
            assert!((f(&tx["phase_deg"]) - f(&ty["phase_deg"])).abs() < 1e-7);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
