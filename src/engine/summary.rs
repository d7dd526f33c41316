//! A solved mission's summaries: each station's report at the mission time and the
//! costs of thesis 6.4 over them.

use super::error::EngineError;
use super::scenario::StationSpec;
use super::solution::{Costs, OrbitSummary, Segment, StationReport};
use crate::astro::State;
use crate::astro::gravity::Gravity;

/// The report of a station that started at `initial` (its design orbit `spec`, with its
/// ballistic coefficient then) and whose last segment is `last`, at `mission_time_s`.
/// `last_after` is the summary just after its last event, if it had one (two-body: its
/// final elements).
pub(crate) fn station_report(
    grav: &Gravity,
    spec: &StationSpec,
    (initial, initial_ballistic_m2_kg): (&State, f64),
    last: &Segment,
    mission_time_s: f64,
    last_after: Option<OrbitSummary>,
) -> Result<StationReport, EngineError> {
    let mu = grav.mu_km3_s2();
    let station_error = |source| EngineError::Station {
        station: spec.name.clone(),
        source,
    };
    let osculating = |s: &State| -> Result<OrbitSummary, EngineError> {
        OrbitSummary::osculating(s, grav).map_err(station_error)
    };
    let initial_summary = if grav.is_kepler() {
        OrbitSummary::of(&spec.elements, mu)
    } else {
        osculating(initial)?
    };
    let final_state = last.state_at(grav, mission_time_s).map_err(station_error)?;
    // Two-body: elements are constant between events, and the reference orbit is the
    // initial one. Otherwise: the final osculating elements at the mission time, against
    // those of the event-free trajectory under the same model at that time (the
    // short-period terms cancel, and so do drag's decay and the Moon's and Sun's pull).
    let (final_, reference) = if grav.is_kepler() {
        (last_after.unwrap_or(initial_summary), initial_summary)
    } else {
        let free = grav
            .with_ballistic(initial_ballistic_m2_kg)
            .propagate(initial, 0.0, mission_time_s)
            .map_err(station_error)?;
        (osculating(&final_state)?, osculating(&free)?)
    };
    let conserved = grav.conserves_energy();
    Ok(StationReport {
        conserved,
        initial: initial_summary,
        final_,
        final_state,
        reference,
    })
}

/// The three costs of thesis 6.4 over the stations' reports.
pub(crate) fn costs_of(stations: &[StationReport]) -> Costs {
    let mut sq = [0.0f64; 3];
    for r in stations {
        let [drp, dra] = r.apsis_changes_km();
        sq[0] += r.energy_change_km2_s2().powi(2);
        sq[1] += r.eccentricity_change().powi(2);
        sq[2] += drp.powi(2) + dra.powi(2);
    }
    Costs {
        energy_km2_s2: sq[0].sqrt(),
        eccentricity: sq[1].sqrt(),
        apsis_km: sq[2].sqrt(),
    }
}

/// Where payload `p` is at the mission time: its state and osculating orbit (the model's
/// energy). Free after a toss, or on its own orbit before any catch, it is flown there;
/// on a station, it is at the station's centre of mass, or at a tether's tip.
pub fn payload_final(
    scn: &super::Scenario,
    sol: &super::Solution,
    p: usize,
) -> Result<(State, OrbitSummary), crate::astro::AstroError> {
    use super::walk::Step;
    let last = sol
        .events
        .iter()
        .enumerate()
        .rev()
        .find(|(_, r)| r.event.payload == p);
    let t = sol.mission_time_s;
    let state = match last.map(|(e, r)| (Step::event(e, &r.event), r)) {
        Some((Step::Throw(_), r)) if r.event.partner == usize::MAX => sol.payload_arcs[p]
            .last()
            .map_or(Ok(r.station_after), |seg| seg.state_at(&sol.gravity, t))?,
        Some((_, r)) => held(sol, r.event.station, t),
        None => match scn.payloads[p].orbit {
            Some(el) => {
                let s0 = crate::astro::elements_to_state(&el, sol.mu_km3_s2)?;
                sol.gravity
                    .with_ballistic(scn.payload_ballistic_m2_kg(p))
                    .propagate(&s0, scn.payloads[p].board_s, t - scn.payloads[p].board_s)?
            }
            None => held(sol, scn.payloads[p].at, t),
        },
    };
    let orbit = OrbitSummary::osculating(&state, &sol.gravity)?;
    Ok((state, orbit))
}

/// A payload held at station `s` at the mission's end `t_s`: at its centre, or at a
/// tether's tip, where the arm points then.
fn held(sol: &super::Solution, s: usize, t_s: f64) -> State {
    let centre = sol.stations[s].final_state;
    let spans = super::arm::arm_spans(sol, s);
    match super::arm::span_at(&spans, t_s) {
        Some(arm) => {
            let off = arm.offset_at(t_s);
            State {
                r_km: centre.r_km + off.r_km,
                v_km_s: centre.v_km_s + off.v_km_s,
            }
        }
        None => centre,
    }
}
