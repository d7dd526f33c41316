//! Network design: the semi-major axes (and, optionally, the masses) of chosen stations
//! searched for the least cost of a given traffic, each candidate network with its
//! traffic generated and every hop re-estimated for it.

use super::{Evaluation, Landscape, OptimizeSpec, Search, run_method};
use crate::engine::{EngineError, Scenario, TrafficSpec, estimate, generate_traffic, solve};
use std::ops::Range;

/// The stations varied and how far.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NetworkSpec {
    /// Station indices whose a is searched.
    pub vary: Vec<usize>,
    /// Each a within this fraction of its scripted value.
    pub range: f64,
    /// Station indices whose mass is searched.
    pub masses: Vec<usize>,
    /// Each mass within this fraction of its scripted value.
    pub mass_range: f64,
}

/// The default `range` and `mass_range`.
pub const DEFAULT_RANGE: f64 = 0.3;

/// The search over station radii.
pub struct NetworkProblem<'a> {
    base: &'a Scenario,
    traffic: &'a [(TrafficSpec, Range<usize>)],
    spec: &'a NetworkSpec,
    objective: super::Objective,
}

impl NetworkProblem<'_> {
    /// The network and mission of point `u`: each varied a at a0 (1 + range (2 u - 1)),
    /// then each varied mass at m0 (1 + mass_range (2 u - 1)), the traffic generated for
    /// it, every remaining Hohmann timing estimated.
    pub fn decode(&self, u: &[f64]) -> Result<Scenario, EngineError> {
        let mut scn = self.base.clone();
        let scale = |u: f64, range: f64| 1.0 + range * (2.0 * u.clamp(0.0, 1.0) - 1.0);
        for (k, &s) in self.spec.vary.iter().enumerate() {
            scn.stations[s].elements.a_km =
                self.base.stations[s].elements.a_km * scale(u[k], self.spec.range);
        }
        let n_a = self.spec.vary.len();
        for (k, &s) in self.spec.masses.iter().enumerate() {
            scn.stations[s].mass_kg =
                self.base.stations[s].mass_kg * scale(u[n_a + k], self.spec.mass_range);
        }
        for (t, range) in self.traffic {
            let payloads = generate_traffic(&scn, t)?;
            for (slot, p) in scn.payloads[range.clone()].iter_mut().zip(payloads) {
                *slot = p;
            }
        }
        estimate(&scn)
    }
}

impl Landscape for NetworkProblem<'_> {
    fn dim(&self) -> usize {
        self.spec.vary.len() + self.spec.masses.len()
    }

    fn evaluate(&self, u: &[f64]) -> Evaluation {
        self.assess(u, false).0
    }

    fn has_residuals(&self) -> bool {
        self.objective.residuals_exist()
    }

    fn evaluate_residuals(&self, u: &[f64]) -> (Evaluation, Vec<f64>) {
        self.assess(u, true)
    }
}

impl NetworkProblem<'_> {
    /// The evaluation of `u`, with the objective's residuals when `residuals` is set.
    fn assess(&self, u: &[f64], residuals: bool) -> (Evaluation, Vec<f64>) {
        let failed = (Evaluation::unsolved(1e7), Vec::new());
        let Ok(scn) = self.decode(u) else {
            return failed;
        };
        match solve(&scn) {
            Ok(sol) => {
                let v = sol.max_v_rel_km_s();
                let over =
                    super::vrel_excess_km_s(&scn, &sol) + super::pickup_shortfall(&scn, &sol);
                let objective = self.objective.of(&scn, &sol);
                let feasible = over == 0.0 && objective.is_finite();
                let res = residuals
                    .then(|| self.objective.residuals(&sol))
                    .flatten()
                    .unwrap_or_default();
                let e = Evaluation {
                    cost: if feasible {
                        objective
                    } else {
                        1e6 * (1.0 + over)
                    },
                    feasible,
                    max_v_rel_km_s: v,
                    objective,
                    mission_time_s: sol.mission_time_s,
                };
                (e, res)
            }
            Err(_) => failed,
        }
    }
}

/// Searches the radii of `net.vary` for the least cost of the mission `scn`, whose
/// payloads in `traffic` are regenerated for every candidate; returns the outcome and
/// the designed mission (estimated).
pub fn design(
    scn: &Scenario,
    traffic: &[(TrafficSpec, Range<usize>)],
    net: &NetworkSpec,
    spec: &OptimizeSpec,
) -> Result<(Search, Scenario), EngineError> {
    if (net.vary.is_empty() && net.masses.is_empty())
        || !(net.range > 0.0 && net.range < 1.0)
        || !(net.mass_range > 0.0 && net.mass_range < 1.0)
    {
        return Err(EngineError::Settings(
            "network design needs stations to vary and ranges in (0, 100 %)".into(),
        ));
    }
    let problem = NetworkProblem {
        base: scn,
        traffic,
        spec: net,
        objective: spec.objective,
    };
    let start = vec![0.5; net.vary.len() + net.masses.len()];
    let outcome = run_method(&problem, spec, &start, None);
    if !outcome.cost_after.is_finite() {
        return Err(EngineError::Settings(
            "no network within the range solves the traffic within the constraints".into(),
        ));
    }
    let designed = problem.decode(&outcome.best)?;
    Ok((outcome, designed))
}
