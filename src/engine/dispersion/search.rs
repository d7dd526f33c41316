//! `optimize corrections`: each flight's correction times, and how many, chosen by the
//! linear analysis to meet a pickup goal at the least mean correction delta-v.

use super::{DispersionSpec, analyse};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{Solution, ThrowId};
use crate::engine::walk::Throws;
use serde::{Deserialize, Serialize};

/// The shares of a flight a burn may be placed at.
pub const GRID: &[f64] = &[0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.95, 0.98];
/// The most burns a flight may be given.
pub const MAX_BURNS: usize = 4;
/// Passes over the flights: each pass tries every schedule of every flight.
const PASSES: usize = 3;

/// What `optimize corrections` asks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchSpec {
    /// The mission's pickup (with its corrections) to reach.
    pub pickup: f64,
    /// The most burns a flight may have (1 to [`MAX_BURNS`]).
    pub max_burns: usize,
}

/// One flight's schedule as found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightSchedule {
    /// Which throw.
    #[serde(flatten)]
    pub throw: ThrowId,
    /// Its burns, as shares of the flight.
    pub at: Vec<f64>,
    /// Their mean delta-v together, km/s.
    pub dv_mean_km_s: f64,
    /// Its catch's pickup with them.
    pub pickup: f64,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// What was asked.
    pub spec: SearchSpec,
    /// Every flight's schedule, in the order of the throws.
    pub flights: Vec<FlightSchedule>,
    /// The mission's pickup with them.
    pub pickup: f64,
    /// The mean correction delta-v of every flight together, km/s.
    pub dv_mean_km_s: f64,
    /// Whether the goal is met.
    pub met: bool,
    /// The written schedule's pickup and delta-v, where the search began.
    pub start: (f64, f64),
    /// Linear analyses made.
    pub evaluations: usize,
}

/// Every schedule of 1 to `max` burns on the grid, in order.
fn schedules(max: usize) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut frontier: Vec<Vec<usize>> = (0..GRID.len()).map(|i| vec![i]).collect();
    for _ in 0..max {
        out.extend(
            frontier
                .iter()
                .map(|s| s.iter().map(|&i| GRID[i]).collect()),
        );
        frontier = frontier
            .iter()
            .flat_map(|s| {
                let last = *s.last().unwrap_or(&0);
                (last + 1..GRID.len()).map(move |i| {
                    let mut t = s.clone();
                    t.push(i);
                    t
                })
            })
            .collect();
    }
    out
}

/// Whether (pickup, delta-v) `a` is better than `b` for the goal: feasible beats
/// infeasible, then less delta-v among the feasible and more pickup among the others.
fn better(a: (f64, f64), b: (f64, f64), goal: f64) -> bool {
    match (a.0 >= goal, b.0 >= goal) {
        (true, true) => a.1 < b.1 * (1.0 - 1e-9),
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.0 > b.0 + 1e-12,
    }
}

/// Chooses every flight's correction shares for `goal`: from the written schedule, each
/// flight's every schedule of the grid in turn with the others held, kept where it is
/// better, over a few passes. The aim, the errors and the navigation are the spec's.
pub fn search(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    goal: &SearchSpec,
) -> Result<SearchResult, EngineError> {
    let Some(base) = &spec.correction else {
        return Err(EngineError::Settings(
            "`optimize corrections` places the burns of a `correct`: add `correct { at: [50 %, 95 %], aim: station }` for their aim and errors".into(),
        ));
    };
    let throws = Throws::of(sol);
    let start_at = if base.at.is_empty() {
        vec![0.5, 0.95]
    } else {
        base.at.clone()
    };
    let mut plan: Vec<Vec<f64>> = vec![start_at; throws.len()];
    let mut evaluations = 0;
    let mut eval = |plan: &[Vec<f64>]| -> Result<(f64, f64, super::DispersionReport), EngineError> {
        evaluations += 1;
        let mut c = base.clone();
        c.per_throw = Some(plan.to_vec());
        let trial = DispersionSpec {
            correction: Some(c),
            ..spec.clone()
        };
        let d = analyse(scn, sol, &trial)?;
        let dv = d
            .throws
            .iter()
            .filter_map(|t| t.correction.as_ref().map(|c| c.dv_mean_km_s))
            .sum();
        Ok((d.pickup_corrected.unwrap_or(0.0), dv, d))
    };
    let first = eval(&plan)?;
    let start = (first.0, first.1);
    let mut best = start;
    let candidates = schedules(goal.max_burns.clamp(1, MAX_BURNS));
    for _ in 0..PASSES {
        let mut changed = false;
        for j in 0..plan.len() {
            for cand in &candidates {
                if crate::astro::interrupt::requested() {
                    return Err(EngineError::Interrupted);
                }
                if *cand == plan[j] {
                    continue;
                }
                let mut trial = plan.clone();
                trial[j] = cand.clone();
                let (p, dv, _) = eval(&trial)?;
                if better((p, dv), best, goal.pickup) {
                    best = (p, dv);
                    plan = trial;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let (pickup, dv_mean_km_s, report) = eval(&plan)?;
    let flights = report
        .throws
        .iter()
        .zip(&plan)
        .map(|(t, at)| FlightSchedule {
            throw: t.throw,
            at: at.clone(),
            dv_mean_km_s: t.correction.as_ref().map_or(0.0, |c| c.dv_mean_km_s),
            pickup: t.correction.as_ref().map_or(t.pickup, |c| c.pickup),
        })
        .collect();
    Ok(SearchResult {
        spec: *goal,
        flights,
        pickup,
        dv_mean_km_s,
        met: pickup >= goal.pickup,
        start,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_schedules_are_every_ordered_choice_of_the_grid() {
        let n = super::GRID.len();
        let all = super::schedules(3);
        assert_eq!(all.len(), n + n * (n - 1) / 2 + n * (n - 1) * (n - 2) / 6);
        assert!(all.iter().all(|s| s.windows(2).all(|w| w[0] < w[1])));
    }
}
