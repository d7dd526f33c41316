//! Drift: what each throw of a lower-fidelity plan would miss in orbit, where the model set
//! acts.
//!
//! The plan is the mission solved under a simpler model (two-body unless the script names
//! another with `set drift_plan`). For each of its throws, the payload's departure state
//! and the target station's state at that time are propagated under the mission's model
//! (under J2 when the mission itself is two-body) to the planned arrival; the station gets,
//! at each of its events during the flight, the same velocity change (same time, same
//! vector) as in the plan. The drift is their distance at arrival: zero when the plan's
//! model is the flown one, so it measures what the plan leaves out.

use super::error::EngineError;
use super::plan::EventKind;
use super::scenario::{GravityModel, Scenario};
use super::solution::{Solution, ThrowId};
use super::solve::solve;
use crate::astro::gravity::Gravity;
use crate::astro::j2::{DEFAULT_RTOL, J2Field};
use crate::astro::{AstroError, State};
use serde::{Deserialize, Serialize};

/// The drift of one throw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftRow {
    /// Which throw: payload, operation, stations, time and time of flight.
    #[serde(flatten)]
    pub throw: ThrowId,
    /// Distance between payload and station at the planned arrival, km.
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

/// The model a plan's drift is measured under: the mission's, or J2 when that is two-body.
pub fn flown_model(scn: &Scenario) -> Gravity {
    match scn.settings.dynamics() {
        Gravity::TwoBody { .. } => Gravity::J2(j2_field(scn)),
        g => g,
    }
}

/// Solves the scenario under `plan` (gravity alone: no drag, Moon or Sun) and measures
/// every throw's drift under the mission's model.
pub fn drift(scn: &Scenario, plan: GravityModel) -> Result<Vec<DriftRow>, EngineError> {
    super::tip::refuse_tips(scn, "the drift")?;
    let mut planned = scn.clone();
    planned.settings = scn.settings.with_only_gravity(plan);
    let sol = solve(&planned)?;
    drift_of(&planned, &sol, &flown_model(scn)).map_err(|source| EngineError::Station {
        station: "(drift)".into(),
        source,
    })
}

/// The drift of every throw of a solution `sol` of `scn`, flown under `flown`.
pub fn drift_of(
    scn: &Scenario,
    sol: &Solution,
    flown: &Gravity,
) -> Result<Vec<DriftRow>, AstroError> {
    let mut rows = Vec::new();
    for ev in sol
        .events
        .iter()
        .filter(|e| e.event.kind == EventKind::Ejection)
    {
        let t0 = ev.event.time_s;
        let tof = scn.payloads[ev.event.payload].ops[ev.event.op]
            .tof
            .seconds()
            .unwrap_or(0.0);
        let t1 = t0 + tof;
        let payload = State {
            r_km: ev.station_before.r_km,
            v_km_s: ev.payload_v_after_km_s,
        };
        let arrived = flown
            .with_ballistic(scn.payload_ballistic_m2_kg(ev.event.payload))
            .propagate(&payload, t0, tof)?;
        // The target station, with the plan's kicks during the flight.
        let segs = &sol.station_segments[ev.event.other];
        let seg = segs.iter().rev().find(|g| g.t0_s <= t0).unwrap_or(&segs[0]);
        let mut station = sol.station_state_at(ev.event.other, t0)?;
        let mut b = seg.ballistic_m2_kg;
        let mut t = t0;
        for k in sol.events.iter().filter(|k| {
            k.event.station == ev.event.other && k.event.time_s > t0 && k.event.time_s < t1
        }) {
            station = flown
                .with_ballistic(b)
                .propagate(&station, t, k.event.time_s - t)?;
            station.v_km_s += k.station_after.v_km_s - k.station_before.v_km_s;
            b = k.event.station_ballistic_after_m2_kg;
            t = k.event.time_s;
        }
        station = flown.with_ballistic(b).propagate(&station, t, t1 - t)?;
        rows.push(DriftRow {
            throw: ThrowId {
                payload: ev.event.payload,
                op: ev.event.op,
                from: ev.event.station,
                to: ev.event.other,
                time_s: t0,
                tof_s: tof,
            },
            drift_km: (arrived.r_km - station.r_km).norm(),
        });
    }
    Ok(rows)
}
