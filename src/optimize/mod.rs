//! Mission design by search (thesis chapter 6): the waits and tofs of a mission as a point
//! of the unit cube, decoded so that every point respects the bounds and constraints of
//! thesis 6.3, and the three methods that search it.

/// CMA-ES (Hansen's covariance matrix adaptation) in the unit cube, with restarts of doubling
/// population (IPOP) from the best point until the budget is spent.
pub mod cmaes;
/// Differential evolution, current-to-pbest/1/bin with adaptive F and CR (JADE, Zhang and
/// Sanderson 2009), in the unit cube.
pub mod de;
/// The genetic algorithm of thesis 6.1-6.4, as MATLAB's `ga` ran it.
pub mod ga;
mod hopping;
/// Network design.
pub mod network;
/// NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002) for two objectives, the cost and the
/// mission time, in the unit cube.
pub mod nsga2;
mod problem;
/// Local refinement after a global search.
pub mod refine;
/// Sensitivity sweeps of thesis 4.1.5 on one operation.
pub mod sweep;

pub use problem::Problem;

use crate::engine::{EngineError, Scenario, Solution, Timing, solve};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Smallest wait or tof of any evaluated plan, s (thesis 6.3).
pub const MIN_TIME_S: f64 = 5.0;
/// Cost of a plan that breaks a constraint (before its violation is added).
const PENALTY: f64 = 1e6;

/// What to minimize.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// sqrt(sum dxi^2).
    Energy,
    /// sqrt(sum de^2).
    Eccentricity,
    /// sqrt(sum drp^2 + dra^2).
    Apsis,
    /// The stations' propellant to restore their design orbits after the mission, kg
    /// (`report restore`'s total).
    Propellant,
}

impl Objective {
    /// The objective's value for a solution of `scn` (infinite for a station that
    /// cannot be restored, such as one on an escape orbit).
    pub fn of(self, scn: &Scenario, sol: &Solution) -> f64 {
        match self {
            Objective::Energy => sol.costs.energy_km2_s2,
            Objective::Eccentricity => sol.costs.eccentricity,
            Objective::Apsis => sol.costs.apsis_km,
            Objective::Propellant => crate::engine::maintenance::restore::restore(scn, sol)
                .map_or(f64::INFINITY, |r| r.propellant_kg),
        }
    }

    /// Whether the objective is a root sum of squares ([`Objective::residuals`] is Some).
    pub fn residuals_exist(self) -> bool {
        self != Objective::Propellant
    }

    /// The residuals whose root sum of squares the objective is (one per station, two
    /// for apsis), in its units; None for propellant, which is not such a sum.
    pub fn residuals(self, sol: &Solution) -> Option<Vec<f64>> {
        let st = sol.stations.iter();
        match self {
            Objective::Energy => Some(st.map(|r| r.energy_change_km2_s2()).collect()),
            Objective::Eccentricity => Some(st.map(|r| r.eccentricity_change()).collect()),
            Objective::Apsis => Some(st.flat_map(|r| r.apsis_changes_km()).collect()),
            Objective::Propellant => None,
        }
    }

    /// The name as written in scripts.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Energy => "energy",
            Objective::Eccentricity => "eccentricity",
            Objective::Apsis => "apsis",
            Objective::Propellant => "propellant",
        }
    }
}

/// The search method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The thesis's genetic algorithm.
    Ga,
    /// CMA-ES with restarts of growing population (IPOP).
    Cmaes,
    /// Differential evolution (current-to-pbest/1 with adaptive F and CR).
    De,
}

impl Method {
    /// The name as written in scripts.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ga => "ga",
            Method::Cmaes => "cmaes",
            Method::De => "de",
        }
    }
}

/// What an `optimize` statement asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeSpec {
    /// What to minimize.
    pub objective: Objective,
    /// How.
    pub method: Method,
    /// Population size (method default if None).
    pub population: Option<usize>,
    /// Generation limit (GA), None for the method's default.
    pub generations: Option<usize>,
    /// Stall generations before the GA stops.
    pub stall: usize,
    /// Event-time margin as a fraction of the target station's period.
    pub margin: f64,
    /// Tof range as a fraction of the estimate.
    pub tof_range: f64,
    /// Random seed.
    pub seed: u64,
    /// Evaluation budget (None: the method's default).
    pub evaluations: Option<usize>,
    /// Payloads whose operations are free (None: all).
    pub free: Option<Vec<usize>>,
    /// Share of the budget for the local refinement after the global method (None: the
    /// method's default, 30 % for DE and CMA-ES, none for the thesis's GA).
    #[serde(default)]
    pub refine: Option<f64>,
    /// Search the front of the objective against the mission time (NSGA-II).
    #[serde(default)]
    pub pareto_time: bool,
    /// Longest acceptable mission time, s.
    #[serde(default)]
    pub max_time_s: Option<f64>,
    /// Network design: the station radii to search instead of the waits and tofs.
    #[serde(default)]
    pub network: Option<network::NetworkSpec>,
}

impl Default for OptimizeSpec {
    fn default() -> Self {
        Self {
            objective: Objective::Energy,
            method: Method::De,
            population: None,
            generations: None,
            stall: 4,
            margin: 0.02,
            tof_range: 0.2,
            seed: 1,
            evaluations: None,
            free: None,
            refine: None,
            pareto_time: false,
            max_time_s: None,
            network: None,
        }
    }
}

impl OptimizeSpec {
    /// The share of the budget the refinement gets.
    pub fn refine_share(&self) -> f64 {
        if self.pareto_time {
            return 0.0;
        }
        self.refine.unwrap_or(match self.method {
            Method::Ga => 0.0,
            Method::De | Method::Cmaes if self.objective.residuals_exist() => DEFAULT_REFINE,
            Method::De | Method::Cmaes => DEFAULT_REFINE_SIMPLEX,
        })
    }
}

/// The default share of the budget for local refinement of a root-sum-of-squares cost
/// (Gauss-Newton and basin hopping, which find the faces the optimum sits on better than
/// the global methods do).
pub const DEFAULT_REFINE: f64 = 0.7;
/// The default share for Nelder-Mead, for the propellant objective.
pub const DEFAULT_REFINE_SIMPLEX: f64 = 0.3;

/// The value of one evaluated point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The objective, or a penalty above 1e6 for a plan that breaks a constraint.
    pub cost: f64,
    /// Whether the plan met every constraint (v_rel limit included) and solved. A point
    /// outside the unit cube decodes to the plan of the nearest point inside, and that
    /// plan, whose cost is `objective`, is what this judges.
    pub feasible: bool,
    /// Largest v_rel of the plan, km/s (NaN if it did not solve).
    pub max_v_rel_km_s: f64,
    /// The objective itself, constraints aside (NaN if it did not solve).
    pub objective: f64,
    /// The plan's mission time, s (NaN if it did not solve).
    pub mission_time_s: f64,
}

impl Evaluation {
    /// A point whose plan did not solve, at `cost`.
    pub fn unsolved(cost: f64) -> Self {
        Evaluation {
            cost,
            feasible: false,
            max_v_rel_km_s: f64::NAN,
            objective: f64::NAN,
            mission_time_s: f64::NAN,
        }
    }
}

/// How far the fastest throw or catch of `sol` goes over the scenario's `limit vrel`,
/// km/s (0 within it, or without one).
pub fn vrel_excess_km_s(scn: &Scenario, sol: &Solution) -> f64 {
    let v = sol.max_v_rel_km_s();
    scn.settings
        .vrel_limit_km_s
        .map_or(0.0, |l| (v - l).max(0.0))
}

/// How far the mission's pickup probability (with its corrections) falls short of its
/// `limit pickup` (0 when it meets it, or without one): the linear dispersion analysis
/// of `sol`, so a search keeps to plans that will be caught. A plan whose analysis fails
/// falls short by the whole limit.
pub fn pickup_shortfall(scn: &Scenario, sol: &Solution) -> f64 {
    let Some(spec) = &scn.dispersion else {
        return 0.0;
    };
    let Some(limit) = spec.pickup_limit else {
        return 0.0;
    };
    match crate::engine::dispersion::linear::mission_pickup(scn, sol, spec) {
        Ok(p) => (limit - p).max(0.0),
        Err(_) => limit,
    }
}

/// Anything the methods can search: points of [0, 1]^dim with a cost.
pub trait Landscape: Sync {
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Evaluates one point.
    fn evaluate(&self, u: &[f64]) -> Evaluation;
    /// Evaluates points in parallel; the result does not depend on the thread count.
    fn evaluate_batch(&self, points: &[Vec<f64>]) -> Vec<Evaluation> {
        points.par_iter().map(|u| self.evaluate(u)).collect()
    }
    /// Whether the cost is the root sum of squares of residuals that
    /// [`Landscape::evaluate_residuals`] returns.
    fn has_residuals(&self) -> bool {
        false
    }
    /// Evaluates one point with the residuals its cost is the root sum of squares of, when
    /// the cost is such a sum (an empty vector otherwise, or where the plan did not solve).
    fn evaluate_residuals(&self, u: &[f64]) -> (Evaluation, Vec<f64>) {
        (self.evaluate(u), Vec::new())
    }
}

/// The result of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Search {
    /// Method used.
    pub method: Method,
    /// Seed used.
    pub seed: u64,
    /// Points evaluated.
    pub evaluations: usize,
    /// Objective of the estimated plan (whether or not it met the constraints).
    pub cost_before: f64,
    /// Objective of the best feasible plan found.
    pub cost_after: f64,
    /// The best point.
    pub best: Vec<f64>,
    /// Best cost after each generation or iteration.
    pub history: Vec<f64>,
    /// Evaluations the local refinement spent (of `evaluations`).
    pub refine_evaluations: usize,
    /// The refinement's method, [`refine::GAUSS_NEWTON`] or [`refine::NELDER_MEAD`] (None
    /// without one).
    pub refinement: Option<&'static str>,
    /// The best cost when the global method handed over to the refinement.
    pub cost_global: f64,
    /// With `pareto_time`: the non-dominated plans of cost against mission time, by time.
    pub front: Vec<nsga2::FrontPoint>,
}

impl Search {
    /// The name of the method that ran: `nsga2` for a front, else the spec's method.
    pub fn method_name(&self) -> &'static str {
        if self.front.is_empty() {
            self.method.name()
        } else {
            "nsga2"
        }
    }
}

/// Keeps the best point seen and counts evaluations.
pub(crate) struct Tracker {
    pub best: Vec<f64>,
    pub best_cost: f64,
    pub evaluations: usize,
    pub budget: usize,
    pub history: Vec<f64>,
    pub progress: Option<Box<dyn FnMut(usize, f64) + Send>>,
}

impl Tracker {
    fn new(start: Vec<f64>, start_cost: f64, budget: usize) -> Self {
        Self {
            best: start,
            best_cost: start_cost,
            evaluations: 1,
            budget,
            history: vec![],
            progress: None,
        }
    }

    /// Evaluates a batch (cut to the remaining budget) and records the best.
    pub fn eval(&mut self, problem: &dyn Landscape, points: &[Vec<f64>]) -> Vec<Evaluation> {
        self.stop_if_interrupted();
        let n = points
            .len()
            .min(self.budget.saturating_sub(self.evaluations));
        let evals = problem.evaluate_batch(&points[..n]);
        self.note(points, evals.iter());
        evals
    }

    /// [`Tracker::eval`] with each point's residuals.
    pub fn eval_residuals(
        &mut self,
        problem: &dyn Landscape,
        points: &[Vec<f64>],
    ) -> Vec<(Evaluation, Vec<f64>)> {
        self.stop_if_interrupted();
        let n = points
            .len()
            .min(self.budget.saturating_sub(self.evaluations));
        let out: Vec<(Evaluation, Vec<f64>)> = points[..n]
            .par_iter()
            .map(|u| problem.evaluate_residuals(u))
            .collect();
        self.note(points, out.iter().map(|(e, _)| e));
        out
    }

    /// Counts the evaluations of `points` (as many as `evals` holds), keeps the best
    /// feasible one, and reports progress.
    fn note<'a>(&mut self, points: &[Vec<f64>], evals: impl Iterator<Item = &'a Evaluation>) {
        for (u, e) in points.iter().zip(evals) {
            self.evaluations += 1;
            // A point outside the cube stands for its clamped plan, whose cost is the
            // objective: so the bounds themselves, where optima often lie, can be best.
            if e.feasible && e.objective < self.best_cost {
                self.best_cost = e.objective;
                self.best = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
            }
        }
        if let Some(p) = self.progress.as_mut() {
            p(self.evaluations, self.best_cost);
        }
    }

    /// The first population of a population method: the start (already evaluated as
    /// `e0`) and `others`, evaluated now; cut to what the budget allowed.
    pub fn first_population(
        &mut self,
        problem: &dyn Landscape,
        start: &[f64],
        e0: Evaluation,
        others: Vec<Vec<f64>>,
    ) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut cost = vec![e0.cost];
        cost.extend(self.eval(problem, &others).iter().map(|e| e.cost));
        let mut pop = vec![start.to_vec()];
        pop.extend(others);
        pop.truncate(cost.len());
        (pop, cost)
    }

    pub fn exhausted(&self) -> bool {
        self.evaluations >= self.budget || crate::astro::interrupt::requested()
    }

    /// An interrupted search spends no more of its budget.
    fn stop_if_interrupted(&mut self) {
        if crate::astro::interrupt::requested() {
            self.budget = self.evaluations;
        }
    }
}

/// Runs the method of `spec` on any landscape from `start`, within the budget.
pub fn run_method(
    landscape: &dyn Landscape,
    spec: &OptimizeSpec,
    start: &[f64],
    progress: Option<Box<dyn FnMut(usize, f64) + Send>>,
) -> Search {
    let e0 = landscape.evaluate(start);
    let budget = spec.evaluations.unwrap_or(match spec.method {
        Method::Ga => 25 * 25,
        _ => 3000,
    });
    let start_cost = if e0.feasible {
        e0.objective
    } else {
        f64::INFINITY
    };
    let budget = budget.max(1);
    let share = spec.refine_share().clamp(0.0, 0.9);
    let global = budget - ((budget as f64 * share) as usize).min(budget - 1);
    let mut tracker = Tracker::new(start.to_vec(), start_cost, global);
    tracker.progress = progress;
    let mut front = Vec::new();
    if spec.pareto_time {
        let size = spec.population.unwrap_or(40);
        front = nsga2::run(landscape, size, spec.seed, start, e0, &mut tracker);
        // The cheapest plan of the front stands for the search in the single-cost fields.
        if let Some(p) = front.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)) {
            tracker.best = p.u.clone();
            tracker.best_cost = p.cost;
        }
    } else {
        match spec.method {
            Method::Ga => ga::run(landscape, spec, start, e0, &mut tracker),
            Method::Cmaes => cmaes::run(landscape, spec, start, &mut tracker),
            Method::De => de::run(landscape, spec, start, e0, &mut tracker),
        }
    }
    let cost_global = tracker.best_cost;
    let mut refine_evaluations = 0;
    let mut refinement = None;
    if share > 0.0 && tracker.best_cost.is_finite() {
        tracker.budget = budget;
        refine_evaluations = refine::run(landscape, spec.seed, &mut tracker);
        refinement = Some(refine::name(landscape));
    }
    Search {
        front,
        refine_evaluations,
        refinement,
        cost_global,
        method: spec.method,
        seed: spec.seed,
        evaluations: tracker.evaluations,
        cost_before: e0.objective,
        cost_after: tracker.best_cost,
        best: tracker.best,
        history: tracker.history,
    }
}

/// Runs the search `spec` asks for on `estimated` (every wait and tof given) and returns
/// the outcome with the best plan found.
pub fn optimize(
    estimated: &Scenario,
    spec: &OptimizeSpec,
    progress: Option<Box<dyn FnMut(usize, f64) + Send>>,
) -> Result<(Search, Scenario), EngineError> {
    // A free payload's catches and tosses have no wait or tof to vary; throws aimed tip to
    // tip are varied as any throw is, each closed from the point's times.
    if let Some(p) = estimated.payloads.iter().find(|p| p.at_tips()) {
        return Err(EngineError::Settings(format!(
            "the optimizer does not vary catches and tosses at tethers' tips yet, and payload {} is caught or tossed at one",
            p.name
        )));
    }
    let problem = Problem::new(estimated, spec)?;
    let start = problem.estimate_point();
    let outcome = run_method(&problem, spec, &start, progress);
    if !outcome.cost_after.is_finite() {
        return Err(EngineError::Settings(
            "no plan within the bounds meets the constraints (the estimate breaks them too)".into(),
        ));
    }
    let scn = problem.plan(&outcome.best)?;
    Ok((outcome, scn))
}

/// The plans of a front found by `optimize` on `estimated` with `spec`, in its order.
pub fn decode_front(
    estimated: &Scenario,
    spec: &OptimizeSpec,
    front: &[nsga2::FrontPoint],
) -> Result<Vec<Scenario>, EngineError> {
    let problem = Problem::new(estimated, spec)?;
    front.iter().map(|p| problem.plan(&p.u)).collect()
}
