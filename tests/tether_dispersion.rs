//! The dispersion of a tether network (`examples/base_case_tethers.relay` with throw and
//! spin-state errors) against the mission flown here with one error at a time: each tip
//! from its centre of mass, the plan's arm direction and the arm from the masses, every arc
//! by the tests' own Kepler step, each toss's rest and each catch's merge by the momentum
//! and angular-momentum sums written here, the spin a catch leaves carried into the
//! tether's later tosses. Central differences of that flight give every catch's sigmas;
//! the Monte Carlo must agree with them within its noise.

use crate::builder::Relay;
use crate::kepler::{V3, add, cross, norm, scale, sub, v3};
use crate::tether_network::{GRAPPLE_KG, MAKES, MU, PAYLOAD_KG, TETHER_KG, arm, station, unit};
use serde_json::Value;

/// The errors of the mission below, 1 sigma: a throw's velocity per axis (km/s), its
/// release (s), the spin (a ratio of it), the arm's phase (rad) and length (km).
const THROW: f64 = 1e-6;
const RELEASE: f64 = 1e-3;
const SPIN: f64 = 1e-6;
const PHASE: f64 = 1e-5;
const ARM: f64 = 1e-4;
const ERRORS: &str =
    "dispersion { throw: 1 mm/s, release: 1 ms, spin: 1e-6, phase: 0.01 mrad, arm: 0.1 m }";

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn kepler(r: V3, v: V3, dt: f64) -> (V3, V3) {
    if dt == 0.0 {
        return (r, v);
    }
    crate::kepler::kepler(r, v, dt, MU)
}

/// The R, S, W axes of a body at `r`, `v`.
fn rsw(r: V3, v: V3) -> [V3; 3] {
    let rr = unit(r);
    let w = unit(cross(r, v));
    [rr, cross(w, rr), w]
}

fn on(axes: &[V3; 3], a: V3) -> V3 {
    axes.map(|x| dot(x, a))
}

/// The example with the errors, solved: its JSON (events in time order, dispersion).
fn solved(extra: &[&str]) -> Value {
    let text = std::fs::read_to_string("examples/base_case_tethers.relay").unwrap();
    let script = text.replace(
        "report impact, tether, sizing, costs",
        &format!("{ERRORS}\nreport dispersion"),
    );
    let mut args = vec!["run", "mission.relay", "--json"];
    args.extend_from_slice(extra);
    let out = Relay::new().script(&script).args(&args).run();
    assert_eq!(out.code, 0, "{}", out.stderr);
    serde_json::from_str(&out.stdout).unwrap()
}

/// The arm's direction at event `ev` as the plan points it (from its centre of mass's
/// local vertical, turned with a prograde spin), and the spin axis.
fn planned_arm(ev: &Value) -> (V3, V3) {
    let (r, v) = (v3(&ev["r_km"]), v3(&ev["v_minus_km_s"]));
    let (up, axis) = (unit(r), unit(cross(r, v)));
    let (s, c) = f(&ev["tether"]["phase_deg"]).to_radians().sin_cos();
    (add(scale(up, c), scale(cross(axis, up), s)), axis)
}

fn turned(dir: V3, axis: V3, angle: f64) -> V3 {
    let (s, c) = angle.sin_cos();
    add(scale(dir, c), scale(cross(axis, dir), s))
}

fn mass(s: usize, held: f64) -> f64 {
    MAKES[s].0 + TETHER_KG + GRAPPLE_KG + held
}

/// The mission flown with `errors` per toss, in time order (velocity R, S, W km/s,
/// release s, spin rad/s, phase rad, arm km): each catch's miss from the tip and closing
/// velocity on the planned catcher's R, S, W axes, in the order of the tosses.
fn fly(events: &[Value], errors: &[[f64; 7]]) -> Vec<(V3, V3)> {
    // Each station's centre of mass (time, r, v) and spin since its last event.
    let mut stations: Vec<Option<(f64, V3, V3, f64)>> = vec![None; MAKES.len()];
    let mut held = [PAYLOAD_KG, 0.0, 0.0, 0.0, PAYLOAD_KG];
    let mut flights = std::collections::HashMap::new();
    let mut out = vec![([0.0; 3], [0.0; 3]); errors.len()];
    let mut tosses = 0;
    for ev in events {
        let s = station(ev);
        let t = f(&ev["time_s"]);
        let tr = &ev["tether"];
        let (radius, inertia) = arm(s, held[s]);
        let (r, v, w) = match stations[s] {
            None => (
                v3(&ev["r_km"]),
                v3(&ev["v_minus_km_s"]),
                f(&tr["tip_speed_minus_km_s"]) / radius,
            ),
            Some((t0, r0, v0, w)) => {
                let (r, v) = kepler(r0, v0, t - t0);
                (r, v, w)
            }
        };
        let (dir, axis) = planned_arm(ev);
        let m_before = mass(s, held[s]);
        if ev["kind"] == "ejection" {
            let e = errors[tosses];
            let (rc, vc) = kepler(r, v, e[3]);
            let spin = w + e[4];
            let d = turned(dir, axis, spin * e[3] + e[5]);
            let reach = radius + e[6];
            let tip_r = add(rc, scale(d, reach));
            let axes = rsw(rc, vc);
            let mut pv = add(vc, scale(cross(axis, d), spin * reach));
            for k in 0..3 {
                pv = add(pv, scale(axes[k], e[k]));
            }
            let m_after = m_before - PAYLOAD_KG;
            let rest_r = scale(
                sub(scale(rc, m_before), scale(tip_r, PAYLOAD_KG)),
                1.0 / m_after,
            );
            let rest_v = scale(
                sub(scale(vc, m_before), scale(pv, PAYLOAD_KG)),
                1.0 / m_after,
            );
            stations[s] = Some((t + e[3], rest_r, rest_v, w));
            flights.insert(ev["payload"].to_string(), (tosses, t + e[3], tip_r, pv));
            held[s] -= PAYLOAD_KG;
            tosses += 1;
        } else {
            let (j, t0, pr0, pv0) = flights.remove(&ev["payload"].to_string()).unwrap();
            let (pr, pv) = kepler(pr0, pv0, t - t0);
            let tip_r = add(r, scale(dir, radius));
            let tip_v = add(v, scale(cross(axis, dir), w * radius));
            let axes = rsw(v3(&ev["r_km"]), v3(&ev["v_minus_km_s"]));
            out[j] = (on(&axes, sub(pr, tip_r)), on(&axes, sub(pv, tip_v)));
            // The merge: momentum, the masses' centre, and the angular momentum about it.
            let m_after = m_before + PAYLOAD_KG;
            let rn = scale(
                add(scale(r, m_before), scale(tip_r, PAYLOAD_KG)),
                1.0 / m_after,
            );
            let vn = scale(
                add(scale(v, m_before), scale(pv, PAYLOAD_KG)),
                1.0 / m_after,
            );
            let h = add(
                add(
                    scale(axis, inertia * w),
                    scale(cross(sub(r, rn), sub(v, vn)), m_before),
                ),
                scale(cross(sub(tip_r, rn), sub(pv, vn)), PAYLOAD_KG),
            );
            held[s] += PAYLOAD_KG;
            let (_, inertia_after) = arm(s, held[s]);
            stations[s] = Some((t, rn, vn, dot(h, axis) / inertia_after));
        }
    }
    out
}

/// Each catch's sigmas (miss m, speed m/s, on R, S, W) by central differences of the
/// flight over every error source, each one sigma.
fn differenced(events: &[Value]) -> Vec<[f64; 6]> {
    let tosses: Vec<&Value> = events.iter().filter(|e| e["kind"] == "ejection").collect();
    // Each toss's spin sigma, from its planned spin.
    let sigmas: Vec<[f64; 7]> = tosses
        .iter()
        .map(|ev| {
            let w = f(&ev["tether"]["tip_speed_minus_km_s"]) / f(&ev["tether"]["arm_minus_km"]);
            [THROW, THROW, THROW, RELEASE, SPIN * w, PHASE, ARM]
        })
        .collect();
    let n = tosses.len();
    let mut cov = vec![[0.0; 6]; n];
    for j in 0..n {
        for q in 0..7 {
            let mut plus = vec![[0.0; 7]; n];
            let mut minus = plus.clone();
            plus[j][q] = sigmas[j][q];
            minus[j][q] = -sigmas[j][q];
            let (a, b) = (fly(events, &plus), fly(events, &minus));
            for (c, (pa, pb)) in cov.iter_mut().zip(a.iter().zip(&b)) {
                for k in 0..3 {
                    let dr = (pa.0[k] - pb.0[k]) / 2.0;
                    let dv = (pa.1[k] - pb.1[k]) / 2.0;
                    c[k] += dr * dr;
                    c[3 + k] += dv * dv;
                }
            }
        }
    }
    cov.iter()
        .map(|c| std::array::from_fn(|k| c[k].sqrt() * 1e3))
        .collect()
}

fn relay_sigmas(row: &Value) -> [f64; 6] {
    let (m, s) = (v3(&row["miss_sigma_m"]), v3(&row["speed_sigma_m_s"]));
    [m[0], m[1], m[2], s[0], s[1], s[2]]
}

#[test]
fn val_tether_network_dispersion_matches_the_differenced_flight() {
    let j = solved(&[]);
    let events = j["events"].as_array().unwrap();
    let expected = differenced(events);
    let rows = j["dispersion"]["throws"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    for (k, (row, want)) in rows.iter().zip(&expected).enumerate() {
        let got = relay_sigmas(row);
        let scale_m = want[..3].iter().cloned().fold(0.0, f64::max);
        let scale_v = want[3..].iter().cloned().fold(0.0, f64::max);
        for a in 0..6 {
            let floor = 1e-7 * if a < 3 { scale_m } else { scale_v };
            assert!(
                (got[a] - want[a]).abs() <= 1e-6 * want[a] + floor,
                "catch {k} axis {a}: relay {} against the flight's {}",
                got[a],
                want[a]
            );
        }
    }
}

#[test]
fn val_tether_network_monte_carlo_agrees_with_the_linear_sigmas() {
    let n = 3000;
    let j = solved(&["--samples", &n.to_string(), "--seed", "11"]);
    let linear = j["dispersion"]["throws"].as_array().unwrap();
    let sampled = j["dispersion"]["monte_carlo"]["throws"].as_array().unwrap();
    assert_eq!(sampled.len(), linear.len());
    // A sampled sigma's standard error is sigma / sqrt(2 (n - 1)): within 4.5 of them.
    let within = 4.5 / (2.0 * (n as f64 - 1.0)).sqrt();
    for (k, (l, s)) in linear.iter().zip(sampled).enumerate() {
        let (lm, sm) = (v3(&l["miss_sigma_m"]), v3(&s["miss_sigma_m"]));
        for a in 0..3 {
            assert!(
                (sm[a] - lm[a]).abs() <= within * lm[a],
                "catch {k} axis {a}: sampled {} against linear {}",
                sm[a],
                lm[a]
            );
        }
    }
    let closing = norm(v3(&sampled[0]["speed_sigma_m_s"]));
    assert!(closing > 0.0);
}
