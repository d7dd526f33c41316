//! The search problem over a resolved mission: its free operations, each wait and tof a
//! coordinate of the unit cube, decoded within the windows and constraints of thesis 6.3
//! and solved to the objective's cost.

use super::*;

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

    /// The plan of point `u`, ready to solve (prescribed-v_rel tofs solved, throws aimed
    /// tip to tip closed from the point's times).
    pub fn plan(&self, u: &[f64]) -> Result<Scenario, EngineError> {
        Ok(solved(self.resolve(self.decode(u).0)?)?.0)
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
        match solved(scn) {
            Ok((scn, sol)) => {
                let v = sol.max_v_rel_km_s();
                // v_rel over its limit (km/s) and pickup under its limit (a share) make a
                // plan infeasible by their excess.
                let over = vrel_excess_km_s(&scn, &sol) + super::pickup_shortfall(&scn, &sol);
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

/// `scn` solved: a network of tethers with its throws aimed tip to tip closed first,
/// each hop's wait and tof free and starting from the plan's (the point's times are where
/// the closing starts, and the plan it reaches is the one costed), and every tip held to
/// its tether's limits (a `g_limit` broken makes the point infeasible).
fn solved(mut scn: Scenario) -> Result<(Scenario, Solution), EngineError> {
    let mut hops = false;
    for op in scn.payloads.iter_mut().flat_map(|p| p.ops.iter_mut()) {
        if let Some(h) = op.hop.as_mut() {
            h.free_wait = true;
            h.free_tof = true;
            hops = true;
        }
    }
    if hops {
        crate::engine::solve::solve_tips(scn)
    } else {
        let sol = solve(&scn)?;
        Ok((scn, sol))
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
