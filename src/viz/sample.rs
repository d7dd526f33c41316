//! Trajectories sampled finely along every Kepler segment (no visible corners).

use crate::astro::gravity::Gravity;
use crate::astro::{State, elements_to_state, state_to_elements};
use crate::engine::solution::Segment;
use crate::engine::{Scenario, Solution};

/// Points per revolution: a corner of at most 1 deg between samples.
const PER_REV: f64 = 360.0;

/// Positions along `seg`, from its start to its end, km, under the mission's gravity
/// (under J2 one integration, sampled by its dense output).
pub fn segment(seg: &Segment, grav: &Gravity) -> Vec<[f64; 3]> {
    let mu = grav.mu_km3_s2();
    let dt = seg.t1_s - seg.t0_s;
    let period = state_to_elements(&seg.start, mu).map_or(f64::INFINITY, |e| e.period_s(mu));
    let n = if period.is_finite() {
        (dt / period * PER_REV).ceil() as usize
    } else {
        64
    }
    .clamp(8, 20_000);
    let times: Vec<f64> = (0..=n).map(|k| dt * k as f64 / n as f64).collect();
    grav.sample(&seg.start, dt, &times)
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
    };
    segment(&seg, &scn.settings.dynamics())
}

/// Each station's trajectory over the mission, one polyline per Kepler segment.
pub fn station_tracks(sol: &Solution) -> Vec<Vec<Vec<[f64; 3]>>> {
    sol.station_segments
        .iter()
        .map(|segs| {
            segs.iter()
                .filter(|g| g.t1_s > g.t0_s)
                .map(|g| segment(g, &sol.gravity))
                .collect()
        })
        .collect()
}

/// Each payload's free flights, one polyline per arc.
pub fn payload_arcs(sol: &Solution) -> Vec<Vec<Vec<[f64; 3]>>> {
    sol.payload_arcs
        .iter()
        .map(|arcs| arcs.iter().map(|g| segment(g, &sol.gravity)).collect())
        .collect()
}

/// Where payload `p` is at `t_s`: on its arc if in flight, else with its station.
#[cfg_attr(not(feature = "rerun"), allow(dead_code))]
pub fn payload_state_at(scn: &Scenario, sol: &Solution, p: usize, t_s: f64) -> Option<State> {
    if let Some(arc) = sol.payload_arcs[p]
        .iter()
        .find(|a| a.t0_s <= t_s && t_s <= a.t1_s)
    {
        return sol.gravity.propagate(&arc.start, t_s - arc.t0_s).ok();
    }
    // Attached: to the target of the last arc that ended before t, or to its first station.
    let station = sol.payload_arcs[p]
        .iter()
        .zip(&scn.payloads[p].ops)
        .rfind(|(a, _)| a.t1_s <= t_s)
        .map_or(scn.payloads[p].at, |(_, op)| op.target);
    sol.station_state_at(station, t_s).ok()
}
