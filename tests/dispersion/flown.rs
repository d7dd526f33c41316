//! Each catch's miss and relative-velocity sigmas of the linear analysis against central
//! differences of the whole mission flown with one error at a time: Kepler arcs between
//! events and every throw re-aimed by the `lambert_izzo` crate, written here apart from
//! relay's own walk of the events.

use super::spec;
use crate::common::section_5_3;
use nalgebra::Vector3;
use relay::astro::stm::rsw_rotation;
use relay::astro::{State, propagate};
use relay::engine::dispersion::{Correction, analyse};
use relay::engine::{EventKind, Solution, simulate};

/// The corrections the flight below makes: at shares of each flight, aimed at the plan
/// or at the tracked catcher.
struct Corrections {
    at: Vec<f64>,
    station_aim: bool,
}

/// The errors of one flight of the mission: four numbers a throw (its velocity error on
/// the thrower's R, S, W axes, km/s, and its release delay, s), in the order of the
/// throws' times; and fifteen a correction burn, in each throw's order (its execution
/// error on x, y, z, km/s; the payload's navigation error on its R, S, W axes, km then
/// km/s; the catcher's likewise).
struct Errors {
    throws: Vec<[f64; 4]>,
    burns: Vec<Vec<[f64; 15]>>,
}

impl Errors {
    fn zero(throws: usize, burns: usize) -> Self {
        Self {
            throws: vec![[0.0; 4]; throws],
            burns: vec![vec![[0.0; 15]; burns]; throws],
        }
    }
}

/// The Lambert arc from `r1` to `r2` in `tof` nearest the velocity `near`: the same
/// transfer (the `lambert_izzo` crate, both ways).
fn lambert_near(
    r1: Vector3<f64>,
    r2: Vector3<f64>,
    tof: f64,
    mu: f64,
    near: Vector3<f64>,
) -> Vector3<f64> {
    [
        lambert_izzo::TransferWay::Short,
        lambert_izzo::TransferWay::Long,
    ]
    .into_iter()
    .map(|way| {
        let input = lambert_izzo::LambertInput {
            r1: r1.into(),
            r2: r2.into(),
            tof,
            mu,
            way,
            revolutions: lambert_izzo::RevolutionBudget::SingleOnly,
        };
        Vector3::from(lambert_izzo::lambert(&input).unwrap().single.v1)
    })
    .min_by(|a, b| (a - near).norm().total_cmp(&(b - near).norm()))
    .unwrap()
}

/// A state plus a navigation error on its own R, S, W axes (position km, velocity km/s).
fn known(s: &State, e: &[f64]) -> State {
    let rot_t = rsw_rotation(s).transpose();
    State {
        r_km: s.r_km + rot_t * Vector3::new(e[0], e[1], e[2]),
        v_km_s: s.v_km_s + rot_t * Vector3::new(e[3], e[4], e[5]),
    }
}

/// One step of the flight below: an event (index into the time-ordered events) or a
/// correction (throw, burn).
enum Step {
    Event(usize),
    Correct(usize, usize),
}

/// The whole mission flown with given errors, written here apart from relay's analysis
/// (Kepler arcs between events, every throw re-aimed by the `lambert_izzo` crate from the
/// state its station reached, at the planned catch point and time; each correction
/// re-aimed the same way from the payload's estimated state, at the planned point or at
/// the catcher's estimated state flown to the catch time with its planned velocity
/// changes): each throw's miss and relative-velocity error at its catch on the catcher's
/// R, S, W axes, in plan order.
fn fly(
    sol: &Solution,
    errors: &Errors,
    corrections: Option<&Corrections>,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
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
    let throw_of = |j: usize| {
        *events
            .iter()
            .find(|e| {
                e.event.kind == EventKind::Ejection && (e.event.payload, e.event.op) == throws[j]
            })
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
    // The steps in time order, an event before a correction at its time.
    let mut steps: Vec<(f64, Step)> = (0..events.len())
        .map(|i| (events[i].event.time_s, Step::Event(i)))
        .collect();
    if let Some(c) = corrections {
        for j in 0..throws.len() {
            let (t0, t1) = (throw_of(j).event.time_s, catch_of(j).event.time_s);
            for (b, f) in c.at.iter().enumerate() {
                steps.push((t0 + f * (t1 - t0), Step::Correct(j, b)));
            }
        }
    }
    steps.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut stations: Vec<(f64, State)> = sol
        .station_segments
        .iter()
        .map(|s| (s[0].t0_s, s[0].start))
        .collect();
    let mut flights: HashMap<usize, (f64, State)> = HashMap::new();
    let mut out = vec![(Vector3::zeros(), Vector3::zeros()); throws.len()];
    for (tk, step) in steps {
        let ev = match step {
            Step::Event(i) => events[i],
            Step::Correct(j, b) => {
                let e = &errors.burns[j][b];
                let catch = catch_of(j);
                let tc = catch.event.time_s;
                let target = if corrections.unwrap().station_aim {
                    let cat = catch.event.station;
                    let (t0, st) = stations[cat];
                    let mut s = known(&propagate(&st, tk - t0, mu).unwrap(), &e[9..15]);
                    let mut t = tk;
                    for r in events.iter().filter(|r| {
                        r.event.station == cat && r.event.time_s > tk && r.event.time_s < tc
                    }) {
                        s = propagate(&s, r.event.time_s - t, mu).unwrap();
                        s.v_km_s += r.station_after.v_km_s - r.station_before.v_km_s;
                        t = r.event.time_s;
                    }
                    propagate(&s, tc - t, mu).unwrap().r_km
                } else {
                    catch.station_before.r_km
                };
                let (tf, f) = flights[&j];
                let now = propagate(&f, tk - tf, mu).unwrap();
                let est = known(&now, &e[3..9]);
                let v = lambert_near(est.r_km, target, tc - tk, mu, est.v_km_s);
                let burn = v - est.v_km_s + Vector3::new(e[0], e[1], e[2]);
                flights.insert(
                    j,
                    (
                        tk,
                        State {
                            r_km: now.r_km,
                            v_km_s: now.v_km_s + burn,
                        },
                    ),
                );
                continue;
            }
        };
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
                let aimed = lambert_near(before.r_km, catch.station_before.r_km, tof, mu, planned);
                let [er, es, ew, delay_s] = errors.throws[j];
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
        for (k, &s) in sigma.iter().enumerate() {
            let (mut plus, mut minus) = (Errors::zero(n, 0), Errors::zero(n, 0));
            plus.throws[j][k] = s;
            minus.throws[j][k] = -s;
            let (a, b) = (fly(&sol, &plus, None), fly(&sol, &minus, None));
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

#[test]
fn val_corrections_from_estimated_states_are_the_finite_differences_of_the_flown_mission() {
    // The same mission with two corrections a flight, each computed from the payload's
    // estimated state (0.5 m and 0.5 mm/s of navigation error) and executed with 0.1 mm/s
    // of error, aimed at the plan or at the catcher's estimated state flown through its
    // planned events. Every source (each throw's four, each burn's fifteen) stepped one
    // sigma both ways through the flight above gives every catch's corrected sigmas.
    use relay::engine::uncertainty::{Aim, Navigation};
    let scn = section_5_3();
    let sol = simulate(&scn).unwrap();
    let (throw_mm_s, release_ms) = (2.0, 5.0);
    let (nav_m, nav_mm_s, exec_mm_s) = (0.5, 0.5, 0.1);
    let at = vec![0.4, 0.85];
    for aim in [Aim::Plan, Aim::Station] {
        let mut correction = Correction::at(at.clone(), exec_mm_s * 1e-6);
        correction.aim = aim;
        let mut d = spec(throw_mm_s, release_ms, Some(correction));
        d.navigation = Some(Navigation {
            position_km: nav_m * 1e-3,
            velocity_km_s: nav_mm_s * 1e-6,
        });
        let lin = analyse(&scn, &sol, &d).unwrap();
        let n = lin.throws.len();
        let burns = at.len();
        let plan = Corrections {
            at: at.clone(),
            station_aim: aim == Aim::Station,
        };
        let throw_sigma = [
            throw_mm_s * 1e-6,
            throw_mm_s * 1e-6,
            throw_mm_s * 1e-6,
            release_ms * 1e-3,
        ];
        let burn_sigma: [f64; 15] = std::array::from_fn(|k| match k {
            0..3 => exec_mm_s * 1e-6,
            3..6 | 9..12 => nav_m * 1e-3,
            _ => nav_mm_s * 1e-6,
        });
        let mut var = vec![(Vector3::<f64>::zeros(), Vector3::<f64>::zeros()); n];
        let mut add = |plus: &Errors, minus: &Errors| {
            let (a, b) = (fly(&sol, plus, Some(&plan)), fly(&sol, minus, Some(&plan)));
            for c in 0..n {
                let dr = (a[c].0 - b[c].0) / 2.0;
                let dv = (a[c].1 - b[c].1) / 2.0;
                var[c].0 += dr.component_mul(&dr);
                var[c].1 += dv.component_mul(&dv);
            }
        };
        for j in 0..n {
            for (k, &s) in throw_sigma.iter().enumerate() {
                let (mut plus, mut minus) = (Errors::zero(n, burns), Errors::zero(n, burns));
                plus.throws[j][k] = s;
                minus.throws[j][k] = -s;
                add(&plus, &minus);
            }
            for b in 0..burns {
                for (k, &s) in burn_sigma.iter().enumerate() {
                    let (mut plus, mut minus) = (Errors::zero(n, burns), Errors::zero(n, burns));
                    plus.burns[j][b][k] = s;
                    minus.burns[j][b][k] = -s;
                    add(&plus, &minus);
                }
            }
        }
        for (c, row) in lin.throws.iter().enumerate() {
            let corrected = row.correction.as_ref().unwrap();
            for k in 0..3 {
                let (miss, speed) = (var[c].0[k].sqrt(), var[c].1[k].sqrt());
                let (lm, ls) = (corrected.miss_sigma_km[k], corrected.speed_sigma_km_s[k]);
                assert!(
                    (lm - miss).abs() <= 1e-3 * miss + 1e-9,
                    "{aim:?} throw {c} miss axis {k}: linear {lm} vs flown {miss}"
                );
                assert!(
                    (ls - speed).abs() <= 1e-3 * speed + 1e-12,
                    "{aim:?} throw {c} speed axis {k}: linear {ls} vs flown {speed}"
                );
            }
        }
    }
}

#[test]
fn val_the_monte_carlo_with_navigation_is_the_sampled_flight() {
    // The flight above sampled with every error drawn (throws, executions, both bodies'
    // navigation at every burn), aimed at the tracked catcher: each catch's miss sigmas
    // against relay's own Monte Carlo of the same mission, within the two samplings' noise
    // (0.5 % each at 20,000 samples).
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use relay::engine::dispersion::{SampleOptions, monte_carlo};
    use relay::engine::uncertainty::{Aim, Navigation};
    let scn = section_5_3();
    let sol = simulate(&scn).unwrap();
    let at = vec![0.5, 0.9];
    let mut correction = Correction::at(at.clone(), 0.1e-6);
    correction.aim = Aim::Station;
    let mut d = spec(2.0, 5.0, Some(correction));
    d.navigation = Some(Navigation {
        position_km: 0.5e-3,
        velocity_km_s: 0.5e-6,
    });
    let n = 20_000;
    let opts = SampleOptions {
        samples: n,
        seed: 5,
        shard: None,
    };
    let mc = monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap();
    let plan = Corrections {
        at: at.clone(),
        station_aim: true,
    };
    let throws = mc.throws.len();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let mut z = |s: f64| -> f64 {
        s * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut rng)
    };
    let mut misses = vec![Vec::with_capacity(n); throws];
    for _ in 0..n {
        let mut e = Errors::zero(throws, at.len());
        for t in &mut e.throws {
            *t = [z(2e-6), z(2e-6), z(2e-6), z(5e-3)];
        }
        for burns in &mut e.burns {
            for b in burns.iter_mut() {
                *b = std::array::from_fn(|k| match k {
                    0..3 => z(0.1e-6),
                    3..6 | 9..12 => z(0.5e-3),
                    _ => z(0.5e-6),
                });
            }
        }
        for (c, (miss, _)) in fly(&sol, &e, Some(&plan)).into_iter().enumerate() {
            misses[c].push(miss);
        }
    }
    for (c, s) in mc.throws.iter().enumerate() {
        let mean = misses[c].iter().sum::<Vector3<f64>>() / n as f64;
        let var = misses[c].iter().fold(Vector3::zeros(), |a, m| {
            a + (m - mean).component_mul(&(m - mean))
        }) / (n as f64 - 1.0);
        for k in 0..3 {
            let (ours, theirs) = (var[k].sqrt(), s.miss_sigma_km[k]);
            assert!(
                (ours - theirs).abs() <= 0.03 * ours + 1e-9,
                "throw {c} axis {k}: sampled flight {ours} vs relay's Monte Carlo {theirs}"
            );
        }
    }
}
