//! The plan's events as the dispersion analyses walk them: each throw with its catch, and
//! the events and maintenance burns in time order.

use crate::astro::AstroError;
use crate::engine::error::EngineError;
use crate::engine::plan::EventKind;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};

/// The error of a throw (or its catch) that cannot be flown, at its operation.
pub fn transfer_error(scn: &Scenario, ev: &EventRecord, source: AstroError) -> EngineError {
    EngineError::Transfer {
        payload: scn.payloads[ev.payload].name.clone(),
        index: Some(ev.payload),
        op: ev.op + 1,
        time_s: ev.time_s,
        source,
    }
}

/// The ejection and catch records of every throw, in time order of the throws.
pub fn throws(sol: &Solution) -> Vec<(&EventRecord, &EventRecord)> {
    let mut catches = std::collections::HashMap::new();
    for e in &sol.events {
        if e.kind == EventKind::Attachment {
            catches.insert((e.payload, e.op), e);
        }
    }
    sol.events
        .iter()
        .filter(|e| e.kind == EventKind::Ejection)
        .filter_map(|e| catches.get(&(e.payload, e.op)).map(|c| (e, *c)))
        .collect()
}

/// A solution's events (`Ok`) and maintenance burns (`Err`, the burn's index) in time
/// order; an event and a burn at the same time keep the event first.
pub fn timeline(sol: &Solution) -> Vec<Result<&EventRecord, usize>> {
    let mut timeline: Vec<(f64, Result<&EventRecord, usize>)> =
        sol.events.iter().map(|e| (e.time_s, Ok(e))).collect();
    timeline.extend(
        sol.burns
            .iter()
            .enumerate()
            .map(|(k, b)| (b.time_s, Err(k))),
    );
    timeline.sort_by(|a, b| a.0.total_cmp(&b.0));
    timeline.into_iter().map(|(_, x)| x).collect()
}
