//! Drift: what each throw of the two-body plan would miss in orbit, where J2 acts.
//!
//! For each throw of the two-body solution, the payload's departure state and the target
//! station's state at that time are propagated under J2 to the planned arrival; the
//! station gets, at each of its events during the flight, the same velocity change (same
//! time, same vector) as in the two-body solution. The drift is their distance at arrival.
//! With J2 = 0 it is zero, so it measures J2 alone.

use super::error::EngineError;
use super::plan::EventKind;
use super::scenario::{GravityModel, Scenario};
use super::solution::Solution;
use super::solve::solve;
use crate::astro::gravity::Gravity;
use crate::astro::j2::{DEFAULT_RTOL, J2Field};
use crate::astro::{AstroError, State};
use serde::{Deserialize, Serialize};

/// The drift of one throw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftRow {
    /// Payload index.
    pub payload: usize,
    /// Operation index (from 0).
    pub op: usize,
    /// Station thrown from.
    pub from: usize,
    /// Station aimed at.
    pub to: usize,
    /// Departure time, s.
    pub time_s: f64,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Distance between payload and station at the planned arrival under J2, km.
    pub drift_km: f64,
}

/// The J2 field of a scenario's settings (whatever model it is solved with).
pub fn j2_field(scn: &Scenario) -> J2Field {
    let s = &scn.settings;
    J2Field {
        mu_km3_s2: s.mu_km3_s2,
        j2: s.j2,
        radius_km: s.body_radius_km,
        rtol: DEFAULT_RTOL,
    }
}

/// Solves the scenario under two-body gravity and measures every throw's drift under J2.
pub fn drift(scn: &Scenario) -> Result<Vec<DriftRow>, EngineError> {
    let mut two_body = scn.clone();
    two_body.settings.gravity = GravityModel::TwoBody;
    let sol = solve(&two_body)?;
    drift_of(&two_body, &sol).map_err(|source| EngineError::Station {
        station: "(drift)".into(),
        source,
    })
}

/// The drift of every throw of a two-body solution.
pub fn drift_of(scn: &Scenario, sol: &Solution) -> Result<Vec<DriftRow>, AstroError> {
    let grav = Gravity::J2(j2_field(scn));
    let mut rows = Vec::new();
    for ev in sol.events.iter().filter(|e| e.kind == EventKind::Ejection) {
        let t0 = ev.time_s;
        let tof = scn.payloads[ev.payload].ops[ev.op]
            .tof
            .seconds()
            .unwrap_or(0.0);
        let t1 = t0 + tof;
        let payload = State {
            r_km: ev.station_before.r_km,
            v_km_s: ev.payload_v_after_km_s,
        };
        let arrived = grav.propagate(&payload, tof)?;
        // The target station, with its two-body kicks during the flight.
        let mut station = sol.station_state_at(ev.other, t0)?;
        let mut t = t0;
        for k in sol
            .events
            .iter()
            .filter(|k| k.station == ev.other && k.time_s > t0 && k.time_s < t1)
        {
            station = grav.propagate(&station, k.time_s - t)?;
            station.v_km_s += k.station_after.v_km_s - k.station_before.v_km_s;
            t = k.time_s;
        }
        station = grav.propagate(&station, t1 - t)?;
        rows.push(DriftRow {
            payload: ev.payload,
            op: ev.op,
            from: ev.station,
            to: ev.other,
            time_s: t0,
            tof_s: tof,
            drift_km: (arrived.r_km - station.r_km).norm(),
        });
    }
    Ok(rows)
}
