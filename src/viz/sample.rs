//! Trajectories sampled finely along every segment, by the solution's gravity (no visible
//! corners).

use crate::astro::gravity::Gravity;
use crate::astro::{State, elements_to_state, state_to_elements};
use crate::engine::solution::Segment;
use crate::engine::{OrbitSummary, Scenario, Solution};

/// Points per revolution: a corner of at most 1 deg between samples.
const PER_REV: f64 = 360.0;

/// The points of every station track and payload arc of one figure or recording, over
/// all bodies: a year-long campaign sampled every degree would be tens of millions of
/// bytes that viewers cannot open. Within it the most recent revolutions are drawn in
/// full, and the history before them as the orbit flown at evenly spread times.
pub const TRACK_POINTS: usize = 300_000;

/// Positions along `seg`, from its start to its end, km, under the mission's gravity
/// (under J2 one integration, sampled by its dense output).
pub fn segment(seg: &Segment, grav: &Gravity) -> Vec<[f64; 3]> {
    segment_at(seg, grav, PER_REV)
}

/// How many intervals [`segment_at`] cuts `seg` into at `per_rev` points a revolution.
fn intervals(seg: &Segment, grav: &Gravity, per_rev: f64) -> usize {
    let mu = grav.mu_km3_s2();
    let dt = seg.t1_s - seg.t0_s;
    let period = state_to_elements(&seg.start, mu).map_or(f64::INFINITY, |e| e.period_s(mu));
    if period.is_finite() {
        (dt / period * per_rev).ceil() as usize
    } else {
        64
    }
    .clamp(8, 20_000)
}

/// [`segment`] at `per_rev` points a revolution.
fn segment_at(seg: &Segment, grav: &Gravity, per_rev: f64) -> Vec<[f64; 3]> {
    let dt = seg.t1_s - seg.t0_s;
    let n = intervals(seg, grav, per_rev);
    let times: Vec<f64> = (0..=n).map(|k| dt * k as f64 / n as f64).collect();
    seg.sample(grav, &times)
        .unwrap_or_default()
        .iter()
        .map(|s| [s.r_km.x, s.r_km.y, s.r_km.z])
        .collect()
}

/// One full revolution of a station's initial orbit, km.
pub fn initial_orbit(scn: &Scenario, s: usize) -> Vec<[f64; 3]> {
    let mu = scn.settings.mu_km3_s2;
    let el = &scn.stations[s].elements;
    let Ok(start) = elements_to_state(el, mu) else {
        return vec![];
    };
    let seg = Segment {
        t0_s: 0.0,
        t1_s: el.period_s(mu),
        start,
        ballistic_m2_kg: scn.station_ballistic_m2_kg(s),
        thrust: None,
    };
    segment(&seg, &scn.settings.dynamics())
}

/// Each station's trajectory over the mission, one polyline per segment between events,
/// within `points` in all. A track over its share is drawn as its most recent
/// revolutions in full (half its share) and, before them, as one revolution of the orbit
/// flown at evenly spread segment starts (the other half): how the orbit evolved, without
/// drawing every one of thousands of revolutions.
pub fn station_tracks(sol: &Solution, points: usize) -> Vec<Vec<Vec<[f64; 3]>>> {
    let share = points / sol.station_segments.len().max(1);
    sol.station_segments
        .iter()
        .map(|segs| {
            let segs: Vec<&Segment> = segs.iter().filter(|g| g.t1_s > g.t0_s).collect();
            let full: usize = segs
                .iter()
                .map(|g| intervals(g, &sol.gravity, PER_REV) + 1)
                .sum();
            if full <= share {
                segs.iter().map(|g| segment(g, &sol.gravity)).collect()
            } else {
                decimated(&segs, &sol.gravity, share)
            }
        })
        .collect()
}

/// A track of `segs` in about `share` points: see [`station_tracks`].
fn decimated(segs: &[&Segment], grav: &Gravity, share: usize) -> Vec<Vec<[f64; 3]>> {
    let mu = grav.mu_km3_s2();
    let period = |g: &Segment| {
        state_to_elements(&g.start, mu)
            .map(|e| e.period_s(mu))
            .ok()
            .filter(|p| p.is_finite())
    };
    // The recent part: whole segments from the end while they fit, then the tail of the
    // one that does not.
    let mut recent: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut left = share / 2;
    let mut cut = segs.len();
    while cut > 0 {
        let g = segs[cut - 1];
        let n = intervals(g, grav, PER_REV) + 1;
        if n <= left {
            recent.push(segment(g, grav));
            left -= n;
            cut -= 1;
            continue;
        }
        if let Some(p) = period(g) {
            let keep_s = (left as f64 / PER_REV * p).min(g.t1_s - g.t0_s);
            if g.thrust.is_some() {
                // A thrust arc is short: drawn whole.
                recent.push(segment(g, grav));
            } else if keep_s > 0.0
                && let Ok(start) = g.state_at(grav, g.t1_s - keep_s)
            {
                let tail = Segment {
                    t0_s: g.t1_s - keep_s,
                    t1_s: g.t1_s,
                    start,
                    ..*g
                };
                recent.push(segment(&tail, grav));
            }
        }
        break;
    }
    recent.reverse();
    // The history: one revolution of the orbit at evenly spread segment starts.
    let orbits = (share / 2) / (PER_REV as usize + 1);
    let mut history = Vec::new();
    if cut > 0 && orbits > 0 {
        let mut last = None;
        for k in 0..orbits {
            let i = k * cut / orbits;
            if last == Some(i) {
                continue;
            }
            last = Some(i);
            let g = segs[i];
            let Some(p) = period(g) else { continue };
            // The orbit it is on then (a thrust arc's osculating orbit, coasted).
            let rev = Segment {
                t1_s: g.t0_s + p,
                thrust: None,
                ..*g
            };
            history.push(segment(&rev, grav));
        }
    }
    history.extend(recent);
    history
}

/// Each payload's free flights, one polyline per arc, within `points` in all (fewer
/// points a revolution when the arcs are many).
pub fn payload_arcs(sol: &Solution, points: usize) -> Vec<Vec<Vec<[f64; 3]>>> {
    let full: usize = sol
        .payload_arcs
        .iter()
        .flatten()
        .map(|g| intervals(g, &sol.gravity, PER_REV) + 1)
        .sum();
    let per_rev = if full <= points {
        PER_REV
    } else {
        (PER_REV * points as f64 / full as f64).max(24.0)
    };
    sol.payload_arcs
        .iter()
        .map(|arcs| {
            arcs.iter()
                .map(|g| segment_at(g, &sol.gravity, per_rev))
                .collect()
        })
        .collect()
}

/// Where payload `p` is at `t_s`: on its arc if in flight, else with its station.
#[cfg_attr(not(feature = "rerun"), allow(dead_code))]
pub fn payload_state_at(scn: &Scenario, sol: &Solution, p: usize, t_s: f64) -> Option<State> {
    if let Some(arc) = sol.payload_arcs[p]
        .iter()
        .find(|a| a.t0_s <= t_s && t_s <= a.t1_s)
    {
        return arc.state_at(&sol.gravity, t_s).ok();
    }
    // Attached: to the target of the last arc that ended before t, or to its first station.
    let station = sol.payload_arcs[p]
        .iter()
        .zip(&scn.payloads[p].ops)
        .rfind(|(a, _)| a.t1_s <= t_s)
        .map_or(scn.payloads[p].at, |(_, op)| op.target);
    sol.station_state_at(station, t_s).ok()
}

/// Every change of a station's orbit, as (time, station, orbit after): the payload
/// events in their order, and with maintenance burns or restore thrust arcs (at their
/// ends), everything in time order.
pub fn orbit_changes(sol: &Solution) -> Vec<(f64, usize, &OrbitSummary)> {
    orbit_changes_from(sol)
        .into_iter()
        .map(|(t, s, _, after)| (t, s, after))
        .collect()
}

/// As [`orbit_changes`], with the orbit just before each event and impulsive burn (a
/// thrust arc's change has none: it spans its arc).
pub fn orbit_changes_from(
    sol: &Solution,
) -> Vec<(f64, usize, Option<&OrbitSummary>, &OrbitSummary)> {
    let mut changes: Vec<(f64, usize, Option<&OrbitSummary>, &OrbitSummary)> = sol
        .events
        .iter()
        .map(|e| (e.event.time_s, e.event.station, Some(&e.before), &e.after))
        .chain(
            sol.burns
                .iter()
                .map(|b| (b.time_s, b.station, Some(&b.orbit_before), &b.orbit_after)),
        )
        .chain(
            sol.restore_arcs
                .iter()
                .map(|a| (a.end_s, a.station, None, &a.orbit_after)),
        )
        .collect();
    if !sol.burns.is_empty() || !sol.restore_arcs.is_empty() {
        changes.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    changes
}

/// Points along each thrust arc of a thrust segment.
const THRUST_ARC_POINTS: usize = 24;

/// Each station's thrust arcs (finite restores) as polylines with their direction.
pub fn thrust_arcs(sol: &Solution) -> Vec<Vec<(Vec<[f64; 3]>, crate::astro::thrust::Direction)>> {
    sol.station_segments
        .iter()
        .map(|segs| {
            segs.iter()
                .filter_map(|g| {
                    let th = g.thrust?;
                    let dt = g.t1_s - g.t0_s;
                    let times: Vec<f64> = (0..=THRUST_ARC_POINTS)
                        .map(|k| dt * k as f64 / THRUST_ARC_POINTS as f64)
                        .collect();
                    let pts = g.sample(&sol.gravity, &times).ok()?;
                    Some((
                        pts.iter().map(|s| [s.r_km.x, s.r_km.y, s.r_km.z]).collect(),
                        th.law.direction,
                    ))
                })
                .collect()
        })
        .collect()
}
