//! Each catch's miss and relative-velocity sigmas of the linear analysis against central
//! differences of the whole mission flown with one error at a time: Kepler arcs between
//! events and every throw re-aimed by the `lambert_izzo` crate, written here apart from
//! relay's own walk of the events.

use super::spec;
use crate::common::section_5_3;
use nalgebra::Vector3;
use relay::astro::stm::rsw_rotation;
use relay::astro::{State, propagate};
use relay::engine::dispersion::analyse;
use relay::engine::{EventKind, Solution, simulate};

/// The whole mission flown with given errors, written here apart from relay's analysis
/// (Kepler arcs between events, every throw re-aimed by the `lambert_izzo` crate from the
/// state its station reached, at the planned catch point and time): each throw's miss and
/// relative-velocity error at its catch on the catcher's R, S, W axes, in plan order.
/// `errors` holds four numbers a throw (its velocity error on the thrower's R, S, W axes,
/// km/s, and its release delay, s), in the order of the throws' times.
fn fly_with_errors(sol: &Solution, errors: &[[f64; 4]]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    use std::collections::HashMap;
    let mu = sol.mu_km3_s2;
    let mut events: Vec<&relay::engine::EventRecord> = sol.events.iter().collect();
    events.sort_by(|a, b| a.event.time_s.total_cmp(&b.event.time_s));
    let throws: Vec<(usize, usize)> = events
        .iter()
        .filter(|e| e.event.kind == EventKind::Ejection)
        .map(|e| (e.event.payload, e.event.op))
        .collect();
    let index = |e: &relay::engine::EventRecord| {
        throws
            .iter()
            .position(|&k| k == (e.event.payload, e.event.op))
            .unwrap()
    };
    let catch_of = |j: usize| {
        *events
            .iter()
            .find(|e| {
                e.event.kind == EventKind::Attachment && (e.event.payload, e.event.op) == throws[j]
            })
            .unwrap()
    };
    let mut stations: Vec<(f64, State)> = sol
        .station_segments
        .iter()
        .map(|s| (s[0].t0_s, s[0].start))
        .collect();
    let mut flights: HashMap<usize, (f64, State)> = HashMap::new();
    let mut out = vec![(Vector3::zeros(), Vector3::zeros()); throws.len()];
    for ev in events.iter().copied() {
        let (t0, st) = stations[ev.event.station];
        let before = propagate(&st, ev.event.time_s - t0, mu).unwrap();
        let j = index(ev);
        let (mb, ma, m) = (
            ev.event.station_mass_before_kg,
            ev.event.station_mass_after_kg,
            ev.payload_mass_kg,
        );
        match ev.event.kind {
            EventKind::Ejection => {
                let catch = catch_of(j);
                let tof = catch.event.time_s - ev.event.time_s;
                let planned = ev.payload_v_after_km_s - ev.station_before.v_km_s + before.v_km_s;
                // The Lambert arc nearest the planned velocity: the same transfer.
                let aimed = [
                    lambert_izzo::TransferWay::Short,
                    lambert_izzo::TransferWay::Long,
                ]
                .into_iter()
                .map(|way| {
                    let input = lambert_izzo::LambertInput {
                        r1: before.r_km.into(),
                        r2: catch.station_before.r_km.into(),
                        tof,
                        mu,
                        way,
                        revolutions: lambert_izzo::RevolutionBudget::SingleOnly,
                    };
                    Vector3::from(lambert_izzo::lambert(&input).unwrap().single.v1)
                })
                .min_by(|a, b| (a - planned).norm().total_cmp(&(b - planned).norm()))
                .unwrap();
                let [er, es, ew, delay_s] = errors[j];
                let released = propagate(&before, delay_s, mu).unwrap();
                let v_p = released.v_km_s
                    + (aimed - before.v_km_s)
                    + rsw_rotation(&released).transpose() * Vector3::new(er, es, ew);
                let v_s = (released.v_km_s * mb - v_p * m) / ma;
                stations[ev.event.station] = (
                    ev.event.time_s + delay_s,
                    State {
                        r_km: released.r_km,
                        v_km_s: v_s,
                    },
                );
                flights.insert(
                    j,
                    (
                        ev.event.time_s + delay_s,
                        State {
                            r_km: released.r_km,
                            v_km_s: v_p,
                        },
                    ),
                );
            }
            EventKind::Attachment => {
                let (tf, f) = flights.remove(&j).unwrap();
                let p = propagate(&f, ev.event.time_s - tf, mu).unwrap();
                let rot = rsw_rotation(&before);
                let planned_rel = ev.payload_v_before_km_s - ev.station_before.v_km_s;
                out[j] = (
                    rot * (p.r_km - before.r_km),
                    rot * ((p.v_km_s - before.v_km_s) - planned_rel),
                );
                let v_s = (before.v_km_s * mb + p.v_km_s * m) / ma;
                stations[ev.event.station] = (
                    ev.event.time_s,
                    State {
                        r_km: before.r_km,
                        v_km_s: v_s,
                    },
                );
            }
        }
    }
    out
}

#[test]
fn val_every_catch_s_sigmas_are_the_finite_differences_of_the_flown_mission() {
    // Section 5.3 (short arcs): S3 catches A and B, throws B, and catches it back, so its
    // later catches carry what its earlier events did to it. Each error source is stepped
    // by one sigma both ways through the whole mission flown above; the central
    // differences, summed in quadrature, are every catch's 1-sigma miss and speed error.
    let scn = section_5_3();
    let sol = simulate(&scn).unwrap();
    let (throw_mm_s, release_ms) = (2.0, 5.0);
    let lin = analyse(&scn, &sol, &spec(throw_mm_s, release_ms, None)).unwrap();
    let n = lin.throws.len();
    let sigma = [
        throw_mm_s * 1e-6,
        throw_mm_s * 1e-6,
        throw_mm_s * 1e-6,
        release_ms * 1e-3,
    ];
    let mut var = vec![(Vector3::<f64>::zeros(), Vector3::<f64>::zeros()); n];
    for j in 0..n {
        for k in 0..4 {
            let mut plus = vec![[0.0; 4]; n];
            let mut minus = vec![[0.0; 4]; n];
            plus[j][k] = sigma[k];
            minus[j][k] = -sigma[k];
            let (a, b) = (fly_with_errors(&sol, &plus), fly_with_errors(&sol, &minus));
            for c in 0..n {
                let dr = (a[c].0 - b[c].0) / 2.0;
                let dv = (a[c].1 - b[c].1) / 2.0;
                var[c].0 += dr.component_mul(&dr);
                var[c].1 += dv.component_mul(&dv);
            }
        }
    }
    for (c, row) in lin.throws.iter().enumerate() {
        for k in 0..3 {
            let (miss, speed) = (var[c].0[k].sqrt(), var[c].1[k].sqrt());
            let (lm, ls) = (row.miss_sigma_km[k], row.speed_sigma_km_s[k]);
            assert!(
                (lm - miss).abs() <= 1e-3 * miss + 1e-9,
                "throw {c} miss axis {k}: linear {lm} vs flown {miss}"
            );
            assert!(
                (ls - speed).abs() <= 1e-3 * speed + 1e-12,
                "throw {c} speed axis {k}: linear {ls} vs flown {speed}"
            );
        }
    }
}
