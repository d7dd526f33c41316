//! Catches and tosses at tethers' tips in a mission: the perigee passages their times are
//! found at, the limits each is held to, and the analyses that refuse them.

use super::error::EngineError;
use super::scenario::Scenario;
use super::solution::Solution;
use super::tether::{TipOp, TipTime};
use crate::astro::{AstroError, State, state_to_elements};

/// Whether any operation of the mission is timed by a passage.
fn has_passages(scn: &Scenario) -> bool {
    scn.payloads
        .iter()
        .flat_map(|p| &p.ops)
        .any(|o| o.tip.is_some_and(|t| matches!(t.when, TipTime::Perigee(_))))
}

/// The most solves the passages are found in (each fixes the events whose passages
/// depend on the ones fixed before it).
const MAX_PASSES: usize = 32;

/// Passages agree when they move less than this, s.
const SETTLED_S: f64 = 1e-6;

/// The scenario with every tip event's time found: an `at` time as written, a passage
/// first from the tether's orbit at t = 0, then from the solved mission until none moves.
/// Returns the scenario and its solution (None when it has no tip event).
pub fn resolve_tips(
    mut cur: Scenario,
    solve: impl Fn(&Scenario) -> Result<Solution, EngineError>,
) -> Result<(Scenario, Option<Solution>), EngineError> {
    let any_tip = cur.payloads.iter().any(|p| p.at_tips());
    if !any_tip {
        return Ok((cur, None));
    }
    first_guess(&mut cur)?;
    let mut sol = solve(&cur)?;
    if !has_passages(&cur) {
        return Ok((cur, Some(sol)));
    }
    for _ in 0..MAX_PASSES {
        let moved = from_solution(&mut cur, &sol)?;
        if moved <= SETTLED_S {
            return Ok((cur, Some(sol)));
        }
        sol = solve(&cur)?;
    }
    Err(EngineError::Settings(format!(
        "the perigee passages of the tip events did not settle in {MAX_PASSES} solves of the mission"
    )))
}

/// Each tip event's time from the tethers' orbits at t = 0 (exact for every event before
/// a tether's first).
fn first_guess(scn: &mut Scenario) -> Result<(), EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let grav = scn.settings.dynamics();
    for p in 0..scn.payloads.len() {
        let mut t_ref = 0.0;
        for k in 0..scn.payloads[p].ops.len() {
            let op = &scn.payloads[p].ops[k];
            let Some(tip) = op.tip else { continue };
            let t = match tip.when {
                TipTime::At(t) => t,
                TipTime::Perigee(n) => {
                    let st = &scn.stations[op.target];
                    let start =
                        crate::astro::elements_to_state(&st.elements, mu).map_err(|source| {
                            EngineError::Station {
                                station: st.name.clone(),
                                source,
                            }
                        })?;
                    let b = scn.station_ballistic_m2_kg(op.target);
                    passage_after(&grav.with_ballistic(b), mu, (&start, 0.0), t_ref, n)
                        .map_err(|e| passage_error(scn, p, k, t_ref, e))?
                }
            };
            scn.payloads[p].ops[k].tip = Some(TipOp {
                time_s: Some(t),
                ..tip
            });
            t_ref = t;
        }
    }
    Ok(())
}

/// Each passage-timed event's time found again on the solved mission; how far the
/// furthest moved, s.
fn from_solution(scn: &mut Scenario, sol: &Solution) -> Result<f64, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let mut moved: f64 = 0.0;
    let mut record = std::collections::HashMap::new();
    for (e, r) in sol.events.iter().enumerate() {
        record.insert((r.event.payload, r.event.op), e);
    }
    for p in 0..scn.payloads.len() {
        for k in 0..scn.payloads[p].ops.len() {
            let op = &scn.payloads[p].ops[k];
            let Some(tip) = op.tip else { continue };
            let TipTime::Perigee(n) = tip.when else {
                continue;
            };
            let Some(&e) = record.get(&(p, k)) else {
                continue;
            };
            let t_ref = match k {
                0 => 0.0,
                _ => scn.payloads[p].ops[k - 1]
                    .tip
                    .and_then(|t| t.time_s)
                    .unwrap_or(0.0),
            };
            // The tether's trajectory up to this event: from its previous event, or from
            // its start.
            let s = op.target;
            let (start, t0_s, b) = match sol.events[e].event.prev_at_station {
                Some(q) => {
                    let r = &sol.events[q];
                    (
                        r.station_after,
                        r.event.time_s,
                        r.event.station_ballistic_after_m2_kg,
                    )
                }
                None => {
                    let seg = &sol.station_segments[s][0];
                    (seg.start, seg.t0_s, seg.ballistic_m2_kg)
                }
            };
            let grav = sol.gravity.with_ballistic(b);
            let t = passage_after(&grav, mu, (&start, t0_s), t_ref, n)
                .map_err(|err| passage_error(scn, p, k, t_ref, err))?;
            let old = tip.time_s.unwrap_or(f64::INFINITY);
            moved = moved.max((t - old).abs());
            scn.payloads[p].ops[k].tip = Some(TipOp {
                time_s: Some(t),
                ..tip
            });
        }
    }
    Ok(moved)
}

fn passage_error(scn: &Scenario, p: usize, k: usize, t_s: f64, source: AstroError) -> EngineError {
    let station = &scn.stations[scn.payloads[p].ops[k].target].name;
    EngineError::Tip {
        payload: scn.payloads[p].name.clone(),
        index: Some(p),
        op: k + 1,
        time_s: t_s,
        message: format!("{station}'s perigee passage cannot be found: {source}"),
        help: "give the event a time instead (`at 5000 s`)".into(),
    }
}

/// The osculating periapsis passage nearest `guess_s` of the body in state `start` at
/// `t0_s`: where its osculating mean anomaly is zero, by Newton's steps on it.
fn refine(
    grav: &crate::astro::gravity::Gravity,
    mu_km3_s2: f64,
    (start, t0_s): (&State, f64),
    mut guess_s: f64,
) -> Result<f64, AstroError> {
    for _ in 0..8 {
        let s = grav.propagate(start, t0_s, guess_s - t0_s)?;
        let el = state_to_elements(&s, mu_km3_s2)?;
        let m = crate::astro::kepler::mean_anomaly_rad(&el);
        let m = (m + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let step = m / (std::f64::consts::TAU / el.period_s(mu_km3_s2));
        guess_s -= step;
        if step.abs() < 1e-9 {
            break;
        }
    }
    Ok(guess_s)
}

/// The `n`-th osculating periapsis passage after `t_ref_s` (n from 1) of the body in state
/// `start` at `t0_s` (t0_s <= t_ref_s), under `grav`: the time, s. Counted from the later
/// of the two, passages within a hundredth of a revolution of it not counted; each passage is first estimated from the osculating orbit and then found
/// where the osculating mean anomaly is zero.
pub fn passage_after(
    grav: &crate::astro::gravity::Gravity,
    mu_km3_s2: f64,
    (start, t0_s): (&State, f64),
    t_ref_s: f64,
    n: u32,
) -> Result<f64, AstroError> {
    let from_s = t_ref_s.max(t0_s);
    let mut t = from_s;
    let mut state = grav.propagate(start, t0_s, from_s - t0_s)?;
    for _ in 0..n {
        // From a state at (or just past) a passage, the next one is a period on.
        let el = state_to_elements(&state, mu_km3_s2)?;
        if !(el.e < 1.0) {
            return Err(AstroError::InvalidInput(
                "an orbit that is not closed has no next perigee passage",
            ));
        }
        if el.e < 1e-6 {
            return Err(AstroError::InvalidInput(
                "its orbit is circular (e below 1e-6), so its perigee is nowhere in particular",
            ));
        }
        let period = el.period_s(mu_km3_s2);
        let dt = crate::astro::kepler::time_to_periapsis_s(&el, mu_km3_s2);
        // Each passage is flown to from the one before (not from the arc's start), so the
        // N-th costs N revolutions, not N^2.
        let mut found = refine(grav, mu_km3_s2, (&state, t), t + dt)?;
        // A passage at (or, for an osculating perigee under a force model, within a
        // hundredth of a revolution of) the instant counted from, an event at perigee, is
        // that event's, not the next.
        if found <= t + 0.01 * period {
            found = refine(grav, mu_km3_s2, (&state, t), found + period)?;
        }
        state = grav.propagate(&state, t, found - t)?;
        t = found;
    }
    Ok(t)
}

/// Every tip event held to its tether's limits: the catch envelope (the miss from the tip
/// and the closing speed) and the tip's acceleration against `g_limit`.
pub fn check_limits(scn: &Scenario, sol: &Solution) -> Result<(), EngineError> {
    for r in &sol.events {
        let Some(tip) = &r.tether else { continue };
        let ev = &r.event;
        let Some(t) = scn.stations[ev.station].tether.as_ref() else {
            continue;
        };
        let name = &scn.stations[ev.station].name;
        let fail = |message: String, help: String| EngineError::Tip {
            payload: scn.payloads[ev.payload].name.clone(),
            index: Some(ev.payload),
            op: ev.op + 1,
            time_s: ev.time_s,
            message,
            help,
        };
        if let (Some(miss_m), Some(closing_m_s)) = (tip.miss_m, tip.closing_speed_m_s) {
            let (radius_m, speed_m_s) = (t.catch.radius_km * 1e3, t.catch.speed_km_s * 1e3);
            if !(miss_m <= radius_m) || !(closing_m_s <= speed_m_s) {
                return Err(fail(
                    format!(
                        "{name}'s tip misses the payload by {} m closing at {} m/s, outside its catch envelope ({} m, {} m/s)",
                        sig(miss_m),
                        sig(closing_m_s),
                        sig(radius_m),
                        sig(speed_m_s)
                    ),
                    "put the payload where the tip will be (its orbit, or the catch's time or phase), or widen the tether's `catch: { radius, speed }`".into(),
                ));
            }
        }
        let g = tip.accel_minus_g.max(tip.accel_plus_g);
        if let Some(limit) = t.g_limit_g
            && !(g <= limit)
        {
            return Err(fail(
                format!(
                    "{name}'s tip pulls {} g here, over its g_limit of {} g",
                    sig(g),
                    sig(limit)
                ),
                format!("spin {name} slower (the tip's acceleration is w^2 R), or raise `g_limit`"),
            ));
        }
    }
    Ok(())
}

/// A measure in an error's text: three decimals, or the exponent form when small.
fn sig(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        format!("{x:.3}")
    }
}

/// An analysis that does not yet follow tips refuses a mission with catches or tosses at
/// them, or throws aimed from or to a tether's tip, naming itself, rather than treating
/// the tip as an ideal station.
pub fn refuse_tips(scn: &Scenario, what: &str) -> Result<(), EngineError> {
    let tethered = |s: usize| scn.stations.get(s).is_some_and(|st| st.tether.is_some());
    for p in &scn.payloads {
        if p.at_tips() {
            return Err(EngineError::Settings(format!(
                "{what} does not follow catches and tosses at tethers' tips yet, and payload {} is caught or tossed at one",
                p.name
            )));
        }
        let mut at = p.at;
        for op in &p.ops {
            if tethered(at) || tethered(op.target) {
                return Err(EngineError::Settings(format!(
                    "{what} does not follow throws aimed at tethers' tips yet, and payload {} is thrown tip to tip",
                    p.name
                )));
            }
            at = op.target;
        }
    }
    Ok(())
}
