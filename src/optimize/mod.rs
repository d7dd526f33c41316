//! Mission design by search (thesis chapter 6): the waits and tofs of a mission as a point
//! of the unit cube, decoded so that every point respects the bounds and constraints of
//! thesis 6.3, and the three methods that search it.

pub mod cmaes;
pub mod de;
pub mod ga;
mod hopping;
pub mod network;
pub mod nsga2;
pub mod refine;
pub mod sweep;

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
            Objective::Propellant => {
                crate::engine::restore::restore(scn, sol).map_or(f64::INFINITY, |r| r.propellant_kg)
            }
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

/// One free operation: its estimated event times and the half-widths of their windows.
#[derive(Debug, Clone, Copy)]
struct FreeOp {
    payload: usize,
    op: usize,
    te0_s: f64,
    ta0_s: f64,
    tof_lo_s: f64,
    tof_hi_s: f64,
    margin_s: f64,
    /// Latest ejection that still leaves room for this arrival and the next operations.
    hi_e_s: f64,
    /// Latest arrival that still leaves room for the next operations.
    hi_a_s: f64,
    /// A prescribed-v_rel throw: only its ejection time is free (its tof is solved).
    vrel: bool,
}

impl FreeOp {
    /// The ejection window given the previous arrival.
    fn ejection_window(&self, t_prev: f64) -> (f64, f64) {
        let lo = (self.te0_s - self.margin_s)
            .max(t_prev + MIN_TIME_S)
            .max(self.ta0_s - self.margin_s - self.tof_hi_s);
        (lo, self.hi_e_s)
    }

    /// The arrival window given the ejection time.
    fn arrival_window(&self, te: f64) -> (f64, f64) {
        (
            (self.ta0_s - self.margin_s).max(te + self.tof_lo_s),
            self.hi_a_s.min(te + self.tof_hi_s),
        )
    }
}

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

/// The search problem over a resolved mission.
pub struct Problem {
    base: Scenario,
    free: Vec<FreeOp>,
    objective: Objective,
    max_time_s: Option<f64>,
}

impl Problem {
    /// Builds the problem around `estimated` (every wait and tof given): its plan is the
    /// centre of the windows.
    pub fn new(estimated: &Scenario, spec: &OptimizeSpec) -> Result<Self, EngineError> {
        if !(0.0..1.0).contains(&spec.tof_range) || !(spec.margin >= 0.0) {
            return Err(EngineError::Settings(
                "tof_range must be in [0, 1) and margin >= 0".into(),
            ));
        }
        let mu = estimated.settings.mu_km3_s2;
        let mut free = Vec::new();
        for (p, pl) in estimated.payloads.iter().enumerate() {
            let mut t = 0.0;
            for (k, op) in pl.ops.iter().enumerate() {
                let (Timing::Seconds(w), Timing::Seconds(tof)) = (op.wait, op.tof) else {
                    return Err(EngineError::Settings(
                        "optimize needs an estimated plan".into(),
                    ));
                };
                let te = t + w;
                let ta = te + tof;
                if spec.free.as_ref().is_none_or(|f| f.contains(&p)) {
                    let period = estimated.stations[op.target].elements.period_s(mu);
                    free.push(FreeOp {
                        payload: p,
                        op: k,
                        te0_s: te,
                        ta0_s: ta,
                        tof_lo_s: ((1.0 - spec.tof_range) * tof).max(MIN_TIME_S),
                        tof_hi_s: ((1.0 + spec.tof_range) * tof).max(MIN_TIME_S),
                        margin_s: spec.margin * period,
                        hi_e_s: f64::INFINITY,
                        hi_a_s: f64::INFINITY,
                        vrel: op.vrel_km_s.is_some(),
                    });
                }
                t = ta;
            }
        }
        if free.is_empty() {
            return Err(EngineError::Settings(
                "optimize: no operation is free".into(),
            ));
        }
        // Latest times, from the last operation of each payload back: an arrival leaves 5 s
        // before the next ejection's latest time, an ejection leaves its shortest tof.
        for k in (0..free.len()).rev() {
            let next = free
                .get(k + 1)
                .filter(|n| n.payload == free[k].payload && n.op == free[k].op + 1)
                .map(|n| n.hi_e_s);
            let f = &mut free[k];
            f.hi_a_s = (f.ta0_s + f.margin_s).min(next.map_or(f64::INFINITY, |h| h - MIN_TIME_S));
            f.hi_e_s = (f.te0_s + f.margin_s).min(f.hi_a_s - f.tof_lo_s);
        }
        Ok(Self {
            base: estimated.clone(),
            free,
            objective: spec.objective,
            max_time_s: spec.max_time_s,
        })
    }

    /// The objective.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// Decodes a point of [0, 1]^dim (components outside are clamped) into a scenario and
    /// the total constraint violation, s (0 when every window could be met).
    ///
    /// Operations are decoded in order along each payload: the ejection time within its
    /// window and at least 5 s after the previous arrival, then the arrival time within its
    /// window and within the tof range. Every decoded plan with zero violation respects all
    /// the constraints of thesis 6.3.
    pub fn decode(&self, u: &[f64]) -> (Scenario, f64) {
        let mut scn = self.base.clone();
        let mut violation = 0.0;
        let (mut k, mut var) = (0, 0);
        for (p, pl) in scn.payloads.iter_mut().enumerate() {
            let mut t = 0.0;
            for (j, op) in pl.ops.iter_mut().enumerate() {
                let f = self.free.get(k).filter(|f| f.payload == p && f.op == j);
                let (Timing::Seconds(w0), Timing::Seconds(tof0)) = (op.wait, op.tof) else {
                    continue;
                };
                let (te, ta) = match f {
                    Some(f) => {
                        k += 1;
                        let ue = u[var].clamp(0.0, 1.0);
                        var += 1;
                        let (lo, hi) = f.ejection_window(t);
                        let te = pick(lo, hi, ue, &mut violation);
                        if f.vrel {
                            // The tof is solved when the plan is evaluated; this one is
                            // its first guess.
                            (te, te + tof0)
                        } else {
                            let ua = u[var].clamp(0.0, 1.0);
                            var += 1;
                            let (lo, hi) = f.arrival_window(te);
                            (te, pick(lo, hi, ua, &mut violation))
                        }
                    }
                    None => (t + w0, t + w0 + tof0),
                };
                op.wait = Timing::Seconds(te - t);
                op.tof = Timing::Seconds(ta - te);
                t = ta;
            }
        }
        (scn, violation)
    }

    /// `scn` with the tofs of its prescribed-v_rel throws solved.
    fn resolve(&self, scn: Scenario) -> Result<Scenario, EngineError> {
        if self.free.iter().any(|f| f.vrel) {
            crate::engine::vrel::resolve_vrel(&scn)
        } else {
            Ok(scn)
        }
    }

    /// The plan of point `u`, ready to solve (prescribed-v_rel tofs solved).
    pub fn plan(&self, u: &[f64]) -> Result<Scenario, EngineError> {
        self.resolve(self.decode(u).0)
    }

    /// The point that decodes to the estimated plan.
    pub fn estimate_point(&self) -> Vec<f64> {
        let mut u = Vec::with_capacity(self.dim());
        let mut t = vec![0.0; self.base.payloads.len()];
        let mut next_op = vec![0usize; self.base.payloads.len()];
        for f in &self.free {
            // Arrival time of the previous operation of this payload, free or not.
            let pl = &self.base.payloads[f.payload];
            for op in &pl.ops[next_op[f.payload]..f.op] {
                t[f.payload] += op.wait.seconds().unwrap_or(0.0) + op.tof.seconds().unwrap_or(0.0);
            }
            let (lo, hi) = f.ejection_window(t[f.payload]);
            u.push(unpick(lo, hi, f.te0_s));
            if !f.vrel {
                let (lo, hi) = f.arrival_window(f.te0_s);
                u.push(unpick(lo, hi, f.ta0_s));
            }
            t[f.payload] = f.ta0_s;
            next_op[f.payload] = f.op + 1;
        }
        u
    }
}

impl Landscape for Problem {
    /// Two variables per free operation, its ejection and arrival times; one for a
    /// prescribed-v_rel throw, its ejection time.
    fn dim(&self) -> usize {
        self.free.iter().map(|f| if f.vrel { 1 } else { 2 }).sum()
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

impl Problem {
    /// The evaluation of `u`, with the objective's residuals when `residuals` is set and
    /// the objective has them.
    fn assess(&self, u: &[f64], residuals: bool) -> (Evaluation, Vec<f64>) {
        let (scn, violation) = self.decode(u);
        let failed = (Evaluation::unsolved(10.0 * PENALTY + violation), Vec::new());
        let Ok(scn) = self.resolve(scn) else {
            return failed;
        };
        // Points outside the cube cost their distance to it, so searches stay inside.
        let outside: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        match solve(&scn) {
            Ok(sol) => {
                let v = sol.max_v_rel_km_s();
                let over = vrel_excess_km_s(&scn, &sol);
                let objective = self.objective.of(&scn, &sol);
                let res = residuals
                    .then(|| self.objective.residuals(&sol))
                    .flatten()
                    .unwrap_or_default();
                let mission_time_s = sol.mission_time_s;
                // A plan over `max_time` is infeasible by its excess, in hours.
                let late = self
                    .max_time_s
                    .map_or(0.0, |m| (mission_time_s - m).max(0.0) / 3600.0);
                // A station that cannot be restored makes the plan infeasible.
                let e = if violation > 0.0 || over > 0.0 || late > 0.0 || !objective.is_finite() {
                    Evaluation {
                        cost: PENALTY * (1.0 + over + late) + violation,
                        feasible: false,
                        max_v_rel_km_s: v,
                        objective,
                        mission_time_s,
                    }
                } else {
                    Evaluation {
                        cost: objective * (1.0 + outside),
                        feasible: true,
                        max_v_rel_km_s: v,
                        objective,
                        mission_time_s,
                    }
                };
                (e, res)
            }
            Err(_) => failed,
        }
    }
}

/// The point `u` of the window [lo, hi]. A window narrower than nothing by rounding only
/// (a nanosecond in a mission's seconds, as when margin and tof_range are both 0) is the
/// point lo; a truly empty one adds its overlap to `violation`.
fn pick(lo: f64, hi: f64, u: f64, violation: &mut f64) -> f64 {
    if hi >= lo {
        lo + u * (hi - lo)
    } else if lo - hi <= 1e-9 * lo.abs().max(1.0) {
        lo
    } else {
        *violation += lo - hi;
        lo
    }
}

fn unpick(lo: f64, hi: f64, x: f64) -> f64 {
    if hi > lo {
        ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// The result of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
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

impl Outcome {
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
        self.evaluations >= self.budget
    }
}

/// Runs the method of `spec` on any landscape from `start`, within the budget.
pub fn run_method(
    landscape: &dyn Landscape,
    spec: &OptimizeSpec,
    start: &[f64],
    progress: Option<Box<dyn FnMut(usize, f64) + Send>>,
) -> Outcome {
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
    Outcome {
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
) -> Result<(Outcome, Scenario), EngineError> {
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
