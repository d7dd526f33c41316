//! The coupled solver: components of the event graph in topological order, acyclic ones
//! in one exact pass, cyclic ones iterated to the tolerance within themselves.

use super::error::EngineError;
use super::estimate::estimate;
use super::exchange::Exchange;
use super::plan::{EventGraph, EventKind, build_graph};
use super::scenario::{ArcRule, Scenario};
use super::solution::{Convergence, EventRecord, OrbitSummary, Segment, Solution, StationReport};
use super::summary::{costs_of, station_report};
use super::walk::{Step, Walk, transfer_error, walk};
use crate::astro::gravity::Gravity;
use crate::astro::{ArcDirection, AstroError, LambertProblem, State, Vec3, elements_to_state};

mod hops;
mod records;
mod tip;

/// Estimates whatever the scenario leaves to the estimator, then solves it (its tip
/// events at their tethers' passages, each held to its tether's limits).
pub fn simulate(scn: &Scenario) -> Result<Solution, EngineError> {
    Ok(solve_tips(estimate(scn)?)?.1)
}

/// Solves a scenario whose throws' waits and tofs are all given, finding its tip events'
/// times first (`tip::resolve_tips`) and holding each to its tether's limits: the
/// scenario with those times, and its solution.
pub fn solve_tips(scn: Scenario) -> Result<(Scenario, Solution), EngineError> {
    let (resolved, sol) = solve_tips_unchecked(scn)?;
    super::tip::check_limits(&resolved, &sol)?;
    Ok((resolved, sol))
}

/// [`solve_tips`] without holding the catches to their tethers' limits: where the tips
/// are, whatever the payloads do.
pub fn solve_tips_unchecked(scn: Scenario) -> Result<(Scenario, Solution), EngineError> {
    hops::resolve_hops(
        scn,
        |scn, lean| {
            let plan = if lean { solve_lean } else { solve };
            let (resolved, sol) = super::tip::resolve_tips(scn, plan)?;
            let sol = match sol {
                Some(sol) => sol,
                None => plan(&resolved)?,
            };
            Ok((resolved, sol))
        },
        solve,
    )
}

/// Solves a scenario whose waits and tofs are all given.
pub fn solve(scn: &Scenario) -> Result<Solution, EngineError> {
    solve_as(scn, false)
}

/// [`solve`] for a fixed point over solves, which reads the events and the stations'
/// segments alone: without the stations' reports at the mission time (and so the costs)
/// or the least radius of each flight. The same events to the bit.
fn solve_lean(scn: &Scenario) -> Result<Solution, EngineError> {
    solve_as(scn, true)
}

fn solve_as(scn: &Scenario, lean: bool) -> Result<Solution, EngineError> {
    let s = &scn.settings;
    if !(s.mu_km3_s2 > 0.0) || !s.mu_km3_s2.is_finite() {
        return Err(EngineError::Settings(format!(
            "mu must be positive, got {}",
            s.mu_km3_s2
        )));
    }
    if !(s.tolerance_km > 0.0) || !s.tolerance_km.is_finite() {
        return Err(EngineError::Settings(format!(
            "tolerance must be positive, got {} km",
            s.tolerance_km
        )));
    }
    if s.max_iterations == 0 {
        return Err(EngineError::Settings(
            "max_iterations must be at least 1".into(),
        ));
    }
    let graph = build_graph(scn)?;
    let mut solver = Solver::new(scn, &graph)?;
    solver.lean = lean;
    solver.run()
}

/// The Lambert problem of operation `op` = (payload, index) thrown from a station in
/// state `before` at the point `target`, `tof_s` later: the operation's arc rule (or the
/// mission's), revolutions and branch.
pub(crate) fn throw_problem(
    scn: &Scenario,
    (payload, op): (usize, usize),
    before: &State,
    target: Vec3,
    tof_s: f64,
) -> LambertProblem {
    let op = &scn.payloads[payload].ops[op];
    let h = before.r_km.cross(&before.v_km_s);
    let direction = match op.arc.unwrap_or(scn.settings.arc) {
        ArcRule::Prograde => ArcDirection::Prograde(h),
        ArcRule::Short => ArcDirection::Short { plane: Some(h) },
    };
    LambertProblem {
        r1_km: before.r_km,
        r2_km: target,
        tof_s,
        mu_km3_s2: scn.settings.mu_km3_s2,
        direction,
        revs: op.revs,
        branch: op.branch,
    }
}

/// Working state of one solve.
struct Solver<'a> {
    scn: &'a Scenario,
    g: &'a EventGraph,
    mu: f64,
    grav: Gravity,
    initial: Vec<State>,
    before: Vec<State>,
    after: Vec<Option<State>>,
    /// Payload state just after an ejection (indexed by the ejection).
    departure: Vec<State>,
    /// Payload state at arrival (indexed by the attachment).
    arrival: Vec<State>,
    /// Target position an ejection aimed at (indexed by the ejection).
    aimed: Vec<Vec3>,
    transfer_angle: Vec<f64>,
    /// The tether stations' spins and the tip events' records.
    tethers: tip::Tethers,
    /// Whether the solution leaves out the stations' reports and the flights' least
    /// radii (see [`solve_lean`]).
    lean: bool,
}

/// Why an event could not be solved: the error, and whose arc it was.
type ArcFailure = (AstroError, Arc);

/// The arc an event's solution flew.
enum Arc {
    /// A station's own, to the event, begun after its event `prev` (None: from the start).
    Station { station: usize, prev: Option<usize> },
    /// The payload's flight to a catch, begun at `t0_s`.
    Flight { t0_s: f64 },
    /// The throw's aim (Lambert and the shooting).
    Aim,
}

impl<'a> Solver<'a> {
    fn new(scn: &'a Scenario, g: &'a EventGraph) -> Result<Self, EngineError> {
        let mu = scn.settings.mu_km3_s2;
        let initial = scn
            .stations
            .iter()
            .map(|s| {
                elements_to_state(&s.elements, mu).map_err(|source| EngineError::Station {
                    station: s.name.clone(),
                    source,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = g.events.len();
        let zero = State {
            r_km: Vec3::zeros(),
            v_km_s: Vec3::zeros(),
        };
        Ok(Self {
            scn,
            g,
            mu,
            grav: scn.settings.dynamics(),
            initial,
            before: vec![zero; n],
            after: vec![None; n],
            departure: vec![zero; n],
            arrival: vec![zero; n],
            aimed: vec![Vec3::zeros(); n],
            transfer_angle: vec![0.0; n],
            tethers: tip::Tethers::new(scn, g)?,
            lean: false,
        })
    }

    /// The dynamics of payload `p` in flight (its own drag).
    fn payload_gravity(&self, p: usize) -> Gravity {
        self.grav
            .with_ballistic(self.scn.payload_ballistic_m2_kg(p))
    }

    /// A body that drag brought down `t_s` into an arc that began at `t0_s`: the station or
    /// payload, and when it fell.
    fn fell(&self, station: Option<usize>, e: usize, t0_s: f64, t_s: f64) -> EngineError {
        let ev = &self.g.events[e];
        let (kind, index, name) = match station {
            Some(s) => ("station", s, &self.scn.stations[s].name),
            None => ("payload", ev.payload, &self.scn.payloads[ev.payload].name),
        };
        let time_s = t0_s + t_s;
        EngineError::Fell {
            kind,
            name: name.clone(),
            index,
            time_s,
            epoch: super::epoch::label(self.scn.settings.epoch, time_s, 3),
        }
    }

    fn transfer_error(&self, e: usize, source: AstroError) -> EngineError {
        transfer_error(self.scn, &self.g.events[e], source)
    }

    /// State of `station` at `t_s` given that `prev` is its last event before then. If
    /// `prev` is not solved yet (first pass of a cycle), the nearest solved earlier event
    /// is used: the guess the iteration starts from.
    fn station_at(
        &self,
        station: usize,
        mut prev: Option<usize>,
        t_s: f64,
    ) -> Result<State, AstroError> {
        loop {
            match prev {
                None => {
                    let b = self.g.initial_ballistic_m2_kg[station];
                    return self
                        .grav
                        .with_ballistic(b)
                        .propagate(&self.initial[station], 0.0, t_s);
                }
                Some(p) => match &self.after[p] {
                    Some(st) => {
                        let ev = &self.g.events[p];
                        return self
                            .grav
                            .with_ballistic(ev.station_ballistic_after_m2_kg)
                            .propagate(st, ev.time_s, t_s - ev.time_s);
                    }
                    None => prev = self.g.events[p].prev_at_station,
                },
            }
        }
    }

    /// Where throw `e` aims: its catcher's centre at the catch, or its tip there.
    fn target_position(&self, e: usize) -> Result<Vec3, AstroError> {
        let ev = &self.g.events[e];
        let arrival = &self.g.events[ev.partner];
        let centre = self.station_at(ev.other, arrival.prev_at_station, arrival.time_s)?;
        Ok(match arrival.tip {
            None => centre.r_km,
            Some(_) => self.tip_state(ev.partner, &centre).r_km,
        })
    }

    /// The time the arc `station_at` flies to reach `t_s` begins: its last solved event
    /// before, or 0.
    fn arc_start_s(&self, mut prev: Option<usize>) -> f64 {
        while let Some(p) = prev {
            if self.after[p].is_some() {
                return self.g.events[p].time_s;
            }
            prev = self.g.events[p].prev_at_station;
        }
        0.0
    }

    /// Solves event `e` by `exchange` (a throw or a catch) from the station's state just
    /// before, with a body that drag brought down named as itself.
    fn eval(
        &mut self,
        e: usize,
        exchange: fn(&mut Self, usize, &State) -> Result<(), ArcFailure>,
    ) -> Result<(), EngineError> {
        let ev = &self.g.events[e];
        let solved = self
            .station_at(ev.station, ev.prev_at_station, ev.time_s)
            .map_err(|err| {
                let (station, prev) = (ev.station, ev.prev_at_station);
                (err, Arc::Station { station, prev })
            })
            .and_then(|before| {
                exchange(self, e, &before)?;
                self.before[e] = before;
                Ok(())
            });
        match solved {
            Ok(()) => Ok(()),
            Err((AstroError::Fell { t_s }, Arc::Station { station, prev })) => {
                let t0 = self.arc_start_s(prev);
                Err(self.fell(Some(station), e, t0, t_s))
            }
            Err((AstroError::Fell { t_s }, Arc::Flight { t0_s })) => {
                Err(self.fell(None, e, t0_s, t_s))
            }
            Err((err, _)) => Err(self.transfer_error(e, err)),
        }
    }

    /// Throw `e` from the station at `before`: the payload aimed at its catch, the
    /// station's recoil.
    fn eject(&mut self, e: usize, before: &State) -> Result<(), ArcFailure> {
        let ev = &self.g.events[e];
        if ev.tip.is_some() {
            return self.toss(e, before);
        }
        let arrival = self.g.events[ev.partner].prev_at_station;
        let target = self.target_position(e).map_err(|err| {
            let (station, prev) = (ev.other, arrival);
            (err, Arc::Station { station, prev })
        })?;
        let problem = throw_problem(self.scn, (ev.payload, ev.op), before, target, ev.tof_s);
        // Under J2 the shot is closed well inside the coupling tolerance, so the coupling
        // residual measures the coupling alone.
        let warm = self.after[e].is_some().then_some(self.departure[e].v_km_s);
        let sol = self
            .payload_gravity(ev.payload)
            .throw(
                &problem,
                ev.time_s,
                0.1 * self.scn.settings.tolerance_km,
                warm,
            )
            .map_err(|err| (err, Arc::Aim))?;
        let exchange = Exchange::of(ev, self.scn.payloads[ev.payload].mass_kg);
        self.after[e] = Some(State {
            r_km: before.r_km,
            v_km_s: exchange.recoil(before.v_km_s, sol.v1_km_s),
        });
        self.departure[e] = State {
            r_km: before.r_km,
            v_km_s: sol.v1_km_s,
        };
        self.aimed[e] = target;
        self.transfer_angle[e] = sol.transfer_angle_rad;
        Ok(())
    }

    /// Catch `e` at the station at `before`: the payload's flight, the merge.
    fn attach(&mut self, e: usize, before: &State) -> Result<(), ArcFailure> {
        let ev = &self.g.events[e];
        if ev.tip.is_some() {
            return self.tip_catch(e, before);
        }
        let t0_s = ev.time_s - ev.tof_s;
        let arr = self
            .payload_gravity(ev.payload)
            .propagate(&self.departure[ev.partner], t0_s, ev.tof_s)
            .map_err(|err| (err, Arc::Flight { t0_s }))?;
        let exchange = Exchange::of(ev, self.scn.payloads[ev.payload].mass_kg);
        self.after[e] = Some(State {
            r_km: before.r_km,
            v_km_s: exchange.merge(before.v_km_s, arr.v_km_s),
        });
        self.arrival[e] = arr;
        Ok(())
    }

    /// One pass over `events` (a component's, in time order).
    fn pass(&mut self, events: &[usize]) -> Result<(), EngineError> {
        let g = self.g;
        walk(self, events.iter().map(|&e| Step::event(e, &g.events[e])))
    }

    fn run(mut self) -> Result<Solution, EngineError> {
        let tol = self.scn.settings.tolerance_km;
        let max_it = self.scn.settings.max_iterations;
        let mut iterations = 1u32;
        let mut history: Vec<f64> = Vec::new();
        let mut max_residual: f64 = 0.0;
        let mut cycles = Vec::new();
        for comp in &self.g.components {
            if crate::astro::interrupt::requested() {
                return Err(EngineError::Interrupted);
            }
            let members = self.g.members(comp);
            if !comp.cyclic {
                self.pass(members)?;
                continue;
            }
            cycles.push(members.to_vec());
            let mut converged = false;
            let mut residual = f64::INFINITY;
            let mut pass = 0u32;
            while pass < max_it {
                if crate::astro::interrupt::requested() {
                    return Err(EngineError::Interrupted);
                }
                pass += 1;
                self.pass(members)?;
                residual = 0.0;
                for &e in members {
                    if self.g.events[e].kind == EventKind::Ejection
                        && self.g.events[e].tip.is_none()
                    {
                        let now = self
                            .target_position(e)
                            .map_err(|err| self.transfer_error(e, err))?;
                        residual = residual.max((now - self.aimed[e]).norm());
                    }
                }
                let k = pass as usize - 1;
                if history.len() <= k {
                    history.push(residual);
                } else {
                    history[k] = history[k].max(residual);
                }
                if residual <= tol {
                    converged = true;
                    break;
                }
            }
            if !converged {
                return Err(EngineError::NoConvergence {
                    events: members.iter().map(|&e| self.describe(e)).collect(),
                    iterations: pass,
                    residual_km: residual,
                    tolerance_km: tol,
                });
            }
            iterations = iterations.max(pass);
            max_residual = max_residual.max(residual);
        }
        self.finish(iterations, history, max_residual, cycles)
    }

    fn describe(&self, e: usize) -> String {
        let ev = &self.g.events[e];
        let p = &self.scn.payloads[ev.payload].name;
        let st = &self.scn.stations;
        match ev.kind {
            EventKind::Ejection => {
                format!(
                    "{p} leaves {} at t = {} s",
                    st[ev.station].name,
                    crate::astro::ms(ev.time_s)
                )
            }
            EventKind::Attachment => {
                format!(
                    "{p} reaches {} at t = {} s",
                    st[ev.station].name,
                    crate::astro::ms(ev.time_s)
                )
            }
        }
    }
}

impl Walk for Solver<'_> {
    fn throw(&mut self, e: usize) -> Result<(), EngineError> {
        self.eval(e, Self::eject)
    }

    fn catch(&mut self, e: usize) -> Result<(), EngineError> {
        self.eval(e, Self::attach)
    }

    /// A plan's graph has no maintenance burns: a campaign adds them after its cycles'
    /// solves.
    fn burn(&mut self, _k: usize) -> Result<(), EngineError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::GravityModel;

    /// A lean solve flies the same events as a full one, bit for bit, under two-body and
    /// J2, and leaves out exactly the stations' reports and the flights' least radii.
    #[test]
    fn a_lean_solve_has_the_full_solves_events() {
        let text = std::fs::read_to_string("examples/base_case_tethers.relay").unwrap();
        let (prog, _) = crate::lang::check::check_text("t.relay", &text, None).unwrap();
        for model in [GravityModel::TwoBody, GravityModel::J2] {
            let mut scn = prog.scenario.clone();
            scn.settings.gravity = model;
            let (resolved, full) = solve_tips(estimate(&scn).unwrap()).unwrap();
            let lean = solve_lean(&resolved).unwrap();
            assert_eq!(full.events.len(), lean.events.len());
            for (f, l) in full.events.iter().zip(&lean.events) {
                let mut f = f.clone();
                if f.event.kind == EventKind::Ejection {
                    assert!(f.arc_min_radius_km.is_some() && l.arc_min_radius_km.is_none());
                }
                f.arc_min_radius_km = None;
                assert_eq!(&f, l);
            }
            assert_eq!(full.station_segments, lean.station_segments);
            assert_eq!(full.payload_arcs, lean.payload_arcs);
            assert_eq!(full.stations.len(), resolved.stations.len());
            assert!(lean.stations.is_empty());
        }
    }
}
