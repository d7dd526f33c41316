//! A campaign's cycles as they are solved: each cycle's scenario from the stations'
//! states at its start, merged into the whole, and each station's quiet window with its
//! restore (impulsive or finite).

use super::campaign::{BurnModel, Campaign, CampaignSpec, CycleTraffic, Trigger};
use super::finite::finite_restore;
use super::flight::Start;
use super::maintain::{check_supply, check_tank, deviation_in_phase, maintain};
use super::restore::Deviation;
use crate::astro::gravity::Gravity;
use crate::astro::{AstroError, State, elements_to_state, state_to_elements};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{
    Burn, Convergence, CycleSummary, EventRecord, OrbitSummary, RestoreArc, Segment, SegmentThrust,
    Solution,
};
use crate::engine::summary::{costs_of, station_report};
use crate::engine::traffic::generate_traffic;

/// Solves `spec` on the network of `base` (whose own payloads are ignored). A cycle that
/// fails after others were solved is reported with what those did.
pub fn run_campaign(base: &Scenario, spec: &CampaignSpec) -> Result<Campaign, EngineError> {
    let mut done = Vec::new();
    let mut spent_kg = vec![0.0_f64; base.stations.len()];
    run_cycles(base, spec, &mut done, &mut spent_kg).map_err(|source| {
        let Some(last) = done.last() else {
            return source;
        };
        EngineError::AfterCycles {
            completed: done.len(),
            delivered: done.iter().map(|c| c.delivered).sum(),
            energy_cost_km2_s2: last.energy_cost_km2_s2,
            restore_dv_km_s: done.iter().map(|c| c.restore_dv_km_s).sum(),
            burned_down: base
                .stations
                .iter()
                .zip(&spent_kg)
                .filter(|(st, kg)| **kg > 0.5 * st.mass_kg)
                .map(|(st, kg)| (st.name.clone(), *kg, st.mass_kg))
                .collect(),
            source: Box::new(source),
        }
    })
}

/// The cycles of [`run_campaign`], each summary pushed to `cycles` and each station's
/// propellant added to `spent_kg` as it is solved.
fn run_cycles(
    base: &Scenario,
    spec: &CampaignSpec,
    cycles: &mut Vec<CycleSummary>,
    spent_kg: &mut [f64],
) -> Result<Campaign, EngineError> {
    if spec.cycles == 0 || !(spec.every_s > 0.0) || !spec.every_s.is_finite() {
        return Err(EngineError::Settings(
            "a campaign needs at least one cycle and a positive period".into(),
        ));
    }
    let mu = base.settings.mu_km3_s2;
    let design: Vec<State> = (0..base.stations.len())
        .map(|s| elements_to_state(&base.stations[s].elements, mu).map_err(station_err(base, s)))
        .collect::<Result<_, _>>()?;
    let mut whole = base.clone();
    whole.payloads.clear();
    let grav = base.settings.dynamics();
    let mut run = Cycles {
        base,
        spec,
        mu,
        grav,
        j2: !grav.is_kepler(),
        states: design.clone(),
        references: design.clone(),
        design,
        whole,
        events: Vec::new(),
        segments: vec![Vec::new(); base.stations.len()],
        payload_arcs: Vec::new(),
        burns: Vec::new(),
        restore_arcs: Vec::new(),
        arrivals: Vec::new(),
        conv: Convergence {
            iterations: 1,
            residual_history_km: Vec::new(),
            max_residual_km: 0.0,
            max_miss_km: 0.0,
            cyclic_components: 0,
            cycles: Vec::new(),
        },
        spent_kg,
    };
    for k in 0..spec.cycles {
        let (sub, sol) = run.cycle_scenario(k)?;
        if k == 0 {
            run.arrivals = super::repeat::arrivals(&sub, &sol);
        }
        run.merge(k, &sub, &sol);
        let mut summary = CycleSummary {
            cycle: k,
            start_s: run.start_s(k),
            traffic_end_s: run.start_s(k) + sol.mission_time_s,
            energy_cost_km2_s2: 0.0,
            max_deviation_km: 0.0,
            end_deviation_km: 0.0,
            restore_dv_km_s: 0.0,
            propellant_kg: 0.0,
            delivered: sub.payloads.len(),
            deferred: Vec::new(),
            off_threshold: Vec::new(),
            paused: Vec::new(),
            thrust_s: 0.0,
        };
        for s in 0..base.stations.len() {
            run.quiet_window(k, s, &sub, &sol, &mut summary)?;
        }
        // Against the design energy where it is conserved, else the event-free orbits'.
        let against = if grav.conserves_energy() {
            &run.design
        } else {
            &run.references
        };
        summary.energy_cost_km2_s2 = energy_cost(&grav, against, &run.states);
        cycles.push(summary);
    }
    run.finish(std::mem::take(cycles))
}

/// The error of station `s` of `base`.
fn station_err(base: &Scenario, s: usize) -> impl Fn(AstroError) -> EngineError + use<> {
    let name = base.stations[s].name.clone();
    move |source: AstroError| EngineError::Station {
        station: name.clone(),
        source,
    }
}

/// A campaign as it is solved: the network's states, the merged mission so far.
struct Cycles<'a> {
    base: &'a Scenario,
    spec: &'a CampaignSpec,
    mu: f64,
    grav: Gravity,
    /// Whether the model moves the osculating apses (anything but two-body).
    j2: bool,
    /// The stations' design states at t = 0.
    design: Vec<State>,
    /// Each station's state at the current cycle's start.
    states: Vec<State>,
    /// Each station's event-free reference then.
    references: Vec<State>,
    whole: Scenario,
    events: Vec<EventRecord>,
    segments: Vec<Vec<Segment>>,
    payload_arcs: Vec<Vec<Segment>>,
    burns: Vec<Burn>,
    restore_arcs: Vec<RestoreArc>,
    /// A repeated mission's free payloads, as they arrive at their first catches in the
    /// first cycle (the plan's).
    arrivals: Vec<super::repeat::Arrival>,
    conv: Convergence,
    /// Propellant each station has burnt so far: its mass goes down by it, cycle by cycle.
    spent_kg: &'a mut [f64],
}

/// One station's quiet window: where it is, what it flies with, and its reference.
struct Window {
    station: usize,
    /// The time and state reached so far in the window.
    at_s: f64,
    state: State,
    /// Its ballistic coefficient after its traffic, with what it still carries.
    ballistic_m2_kg: f64,
    grav: Gravity,
    /// The dynamics of the event-free trajectory.
    reference_grav: Gravity,
    /// The event-free trajectory's state at the cycle's start.
    reference0: State,
    t0_s: f64,
    t1_s: f64,
    mass_kg: f64,
}

impl Window {
    /// Where the event-free trajectory is at `t_s`.
    fn reference_at(&self, base: &Scenario, t_s: f64) -> Result<State, EngineError> {
        self.reference_grav
            .propagate(&self.reference0, self.t0_s, t_s - self.t0_s)
            .map_err(station_err(base, self.station))
    }
}

impl Cycles<'_> {
    fn start_s(&self, k: usize) -> f64 {
        k as f64 * self.spec.every_s
    }

    /// Cycle `k` on its own, solved: the network as it is at its start, time counted
    /// from then.
    fn cycle_scenario(&self, k: usize) -> Result<(Scenario, Solution), EngineError> {
        let (base, t0) = (self.base, self.start_s(k));
        let mut sub = base.clone();
        // The Moon and Sun where they are at the cycle's start.
        sub.settings.epoch = base
            .settings
            .epoch
            .map(|e| crate::engine::epoch::epoch_at(e, t0));
        for (s, st) in sub.stations.iter_mut().enumerate() {
            st.elements =
                state_to_elements(&self.states[s], self.mu).map_err(station_err(base, s))?;
            st.mass_kg = base.stations[s].mass_kg - self.spent_kg[s];
        }
        sub.payloads = match &self.spec.traffic {
            CycleTraffic::Chain(t) => generate_traffic(&sub, t)?,
            CycleTraffic::Repeat(payloads) => payloads.clone(),
        };
        for p in &mut sub.payloads {
            p.name = format!("{}_c{}", p.name, k + 1);
        }
        let cycle_err = |e| EngineError::Cycle {
            cycle: k + 1,
            start_s: t0,
            source: Box::new(e),
        };
        let (sub, sol) = match &self.spec.traffic {
            // A traffic at a prescribed v_rel has its tofs solved cycle by cycle.
            CycleTraffic::Chain(t) => {
                if t.vrel_km_s.is_some() {
                    sub = crate::engine::vrel::resolve_vrel(&sub).map_err(cycle_err)?;
                }
                crate::engine::solve::solve_tips(sub).map_err(cycle_err)?
            }
            CycleTraffic::Repeat(_) => {
                super::repeat::solve_cycle(sub, &self.arrivals).map_err(cycle_err)?
            }
        };
        if sol.mission_time_s > self.spec.every_s {
            return Err(EngineError::CycleOverlap {
                cycle: k + 1,
                traffic_s: sol.mission_time_s,
                every_s: self.spec.every_s,
            });
        }
        Ok((sub, sol))
    }

    /// Cycle `k`'s payloads, events, arcs and convergence merged into the campaign's: at
    /// absolute times, payload indices after the earlier ones.
    fn merge(&mut self, k: usize, sub: &Scenario, sol: &Solution) {
        let (t0, t1) = (self.start_s(k), self.start_s(k) + self.spec.every_s);
        let offset = self.whole.payloads.len();
        let first_event = self.events.len();
        for mut p in sub.payloads.clone() {
            if let Some(op) = p.ops.first_mut()
                && let Some(w) = op.wait.seconds()
            {
                op.wait = crate::engine::scenario::Timing::Seconds(w + t0);
            }
            for tip in p.ops.iter_mut().filter_map(|o| o.tip.as_mut()) {
                tip.time_s = tip.time_s.map(|t| t + t0);
                if let crate::engine::tether::TipTime::At(t) = &mut tip.when {
                    *t += t0;
                }
            }
            // A free payload's orbit is its state at the cycle's start.
            p.board_s = t0;
            p.leave_s = Some(t1);
            self.whole.payloads.push(p);
        }
        for mut e in sol.events.iter().cloned() {
            e.event = e.event.shifted(t0, offset, first_event);
            self.events.push(e);
        }
        for arcs in &sol.payload_arcs {
            let shifted = arcs.iter().map(|g| Segment {
                t0_s: g.t0_s + t0,
                t1_s: g.t1_s + t0,
                ..*g
            });
            self.payload_arcs.push(shifted.collect());
        }
        let (conv, c) = (&mut self.conv, &sol.convergence);
        conv.iterations = conv.iterations.max(c.iterations);
        conv.max_residual_km = conv.max_residual_km.max(c.max_residual_km);
        conv.max_miss_km = conv.max_miss_km.max(c.max_miss_km);
        conv.cyclic_components += c.cyclic_components;
        for (i, r) in c.residual_history_km.iter().enumerate() {
            match conv.residual_history_km.get_mut(i) {
                Some(h) => *h = h.max(*r),
                None => conv.residual_history_km.push(*r),
            }
        }
        conv.cycles.extend(
            c.cycles
                .iter()
                .map(|c| c.iter().map(|e| e + first_event).collect::<Vec<_>>()),
        );
    }

    /// Station `s` from its last event of cycle `k` to the cycle's end: its traffic's
    /// segments, a restore if it is triggered, and its state and reference then.
    fn quiet_window(
        &mut self,
        k: usize,
        s: usize,
        sub: &Scenario,
        sol: &Solution,
        summary: &mut CycleSummary,
    ) -> Result<(), EngineError> {
        let (base, t0) = (self.base, self.start_s(k));
        let segs = &sol.station_segments[s];
        for g in &segs[..segs.len() - 1] {
            self.segments[s].push(Segment {
                t0_s: g.t0_s + t0,
                t1_s: g.t1_s + t0,
                ..*g
            });
        }
        let last = segs.last().expect("a station has a segment");
        let mut w = Window {
            station: s,
            at_s: last.t0_s + t0,
            state: last.start,
            ballistic_m2_kg: last.ballistic_m2_kg,
            grav: self.grav.with_ballistic(last.ballistic_m2_kg),
            reference_grav: self.grav.with_ballistic(base.station_ballistic_m2_kg(s)),
            reference0: self.references[s],
            t0_s: t0,
            t1_s: t0 + self.spec.every_s,
            mass_kg: super::restore::final_mass_kg(sub, sol, s),
        };
        let reference_at = |t: f64| w.reference_at(base, t);
        let (dev, plane) = deviation_in_phase(
            &w.state,
            w.at_s,
            &reference_at,
            self.mu,
            self.j2,
            &station_err(base, s),
        )?;
        summary.max_deviation_km = summary.max_deviation_km.max(dev.max_km());
        let triggered = self.triggered(&w, dev)?;
        let finite = self
            .spec
            .maintain
            .as_ref()
            .filter(|m| m.burns == BurnModel::Finite);
        if let (true, Some(m)) = (triggered, finite) {
            self.finite(k, &mut w, dev, m.aim_km(), summary)?;
        } else if triggered {
            self.impulsive(k, &mut w, dev, plane, summary)?;
        }
        self.close(&w, triggered, summary)
    }

    /// Whether station `w` is restored in this window, deviating `dev` from its reference.
    fn triggered(&self, w: &Window, dev: Deviation) -> Result<bool, EngineError> {
        let s = w.station;
        let maintained = self.spec.maintain.as_ref().is_some_and(|m| {
            m.trigger != Trigger::Never && m.stations.as_ref().is_none_or(|v| v.contains(&s))
        });
        if !maintained {
            return Ok(false);
        }
        match self.spec.maintain.as_ref().map(|m| m.trigger) {
            Some(Trigger::EveryCycle) => Ok(true),
            Some(Trigger::Deviation { threshold_km }) => {
                if dev.max_km() > threshold_km {
                    return Ok(true);
                }
                if !self.j2 {
                    return Ok(false);
                }
                // Under J2, where the osculating apses move along the orbit, a station is
                // also restored when it would end the cycle off, as the campaign reports it.
                let err = station_err(self.base, s);
                let at_end = w
                    .grav
                    .propagate(&w.state, w.at_s, w.t1_s - w.at_s)
                    .map_err(&err)?;
                let reference_at = |t: f64| w.reference_at(self.base, t);
                let (d, _) =
                    deviation_in_phase(&at_end, w.t1_s, &reference_at, self.mu, self.j2, &err)?;
                Ok(d.max_km() > threshold_km)
            }
            _ => Ok(false),
        }
    }

    /// A finite restore of station `w` in cycle `k`: its thrust arcs, as segments.
    fn finite(
        &mut self,
        k: usize,
        w: &mut Window,
        dev: Deviation,
        aim_km: f64,
        summary: &mut CycleSummary,
    ) -> Result<(), EngineError> {
        let (base, s) = (self.base, w.station);
        let reference_at = |t: f64| w.reference_at(base, t);
        let start = Start {
            station: s,
            cycle: k,
            grav: &w.grav,
            state: w.state,
            t_s: w.at_s,
            window_end_s: w.t1_s,
            mass_kg: w.mass_kg,
            deviation: dev,
            reference_at: &reference_at,
            reference_grav: &w.reference_grav,
            aim_km,
        };
        let Some(r) = finite_restore(base, &start)? else {
            return Ok(());
        };
        let needed_kg: f64 = r.arcs.iter().map(RestoreArc::propellant_kg).sum();
        check_tank(base, s, k, self.spent_kg[s], needed_kg)?;
        self.spent_kg[s] += needed_kg;
        let b_last = w.ballistic_m2_kg;
        for a in r.arcs {
            self.segments[s].push(Segment::coast(w.at_s, a.start_s, w.state, b_last));
            self.segments[s].push(Segment {
                t0_s: a.start_s,
                t1_s: a.end_s,
                start: a.start,
                ballistic_m2_kg: b_last,
                thrust: Some(SegmentThrust {
                    law: a.law,
                    mass_kg: a.mass_before_kg,
                }),
            });
            summary.restore_dv_km_s += a.dv_km_s;
            summary.propellant_kg += a.propellant_kg();
            summary.thrust_s += a.duration_s();
            w.at_s = a.end_s;
            w.state = a.end;
            self.restore_arcs.push(a);
        }
        if r.paused {
            summary.paused.push(s);
        }
        Ok(())
    }

    /// An impulsive restore of station `w` in cycle `k`: the apse-to-apse pair, or a
    /// deferral when the window cannot hold it.
    fn impulsive(
        &mut self,
        k: usize,
        w: &mut Window,
        dev: Deviation,
        plane: f64,
        summary: &mut CycleSummary,
    ) -> Result<(), EngineError> {
        let (base, s) = (self.base, w.station);
        let reference_at = |t: f64| w.reference_at(base, t);
        let pair = maintain(
            base,
            s,
            &w.grav,
            &w.state,
            w.at_s,
            w.t1_s,
            w.mass_kg,
            dev,
            plane,
            &reference_at,
        )?;
        let Some(pair) = pair else {
            summary.deferred.push(s);
            return Ok(());
        };
        let window_s = w.t1_s - w.at_s;
        let needed_kg = check_supply(base, s, k, self.spent_kg[s], &pair, window_s)?;
        self.spent_kg[s] += needed_kg;
        for mut b in pair {
            b.cycle = k;
            self.segments[s].push(Segment {
                t0_s: w.at_s,
                t1_s: b.time_s,
                start: w.state,
                ballistic_m2_kg: w.ballistic_m2_kg,
                thrust: None,
            });
            summary.restore_dv_km_s += b.dv_km_s;
            summary.propellant_kg += b.propellant_kg;
            summary.thrust_s += b.burn_time_s;
            w.at_s = b.time_s;
            w.state = b.after;
            self.burns.push(b);
        }
        Ok(())
    }

    /// The end of station `w`'s window: its last segment, its state and reference at the
    /// cycle's end, and whether a restore left it off its threshold.
    fn close(
        &mut self,
        w: &Window,
        triggered: bool,
        summary: &mut CycleSummary,
    ) -> Result<(), EngineError> {
        let (base, s) = (self.base, w.station);
        let err = station_err(base, s);
        self.segments[s].push(Segment {
            t0_s: w.at_s,
            t1_s: w.t1_s,
            start: w.state,
            ballistic_m2_kg: w.ballistic_m2_kg,
            thrust: None,
        });
        self.states[s] = w
            .grav
            .propagate(&w.state, w.at_s, w.t1_s - w.at_s)
            .map_err(&err)?;
        let reference_at = |t: f64| w.reference_at(base, t);
        let ref1 = reference_at(w.t1_s)?;
        let (end_dev, _) = deviation_in_phase(
            &self.states[s],
            w.t1_s,
            &reference_at,
            self.mu,
            self.j2,
            &err,
        )?;
        self.references[s] = ref1;
        summary.end_deviation_km = summary.end_deviation_km.max(end_dev.max_km());
        let restored = triggered && !summary.deferred.contains(&s);
        let trigger = self.spec.maintain.as_ref().map(|m| m.trigger);
        if let Some(Trigger::Deviation { threshold_km }) = trigger
            && restored
            && !summary.paused.contains(&s)
            && end_dev.max_km() > threshold_km
        {
            summary.off_threshold.push((s, end_dev.max_km()));
        }
        Ok(())
    }

    /// The merged campaign, its stations' reports at the end of the last cycle.
    fn finish(mut self, cycles: Vec<CycleSummary>) -> Result<Campaign, EngineError> {
        let (base, mu) = (self.base, self.mu);
        let mission_time_s = self.spec.cycles as f64 * self.spec.every_s;
        let mut stations = Vec::with_capacity(base.stations.len());
        for s in 0..base.stations.len() {
            let last = *self.segments[s].last().expect("every cycle adds a segment");
            let last_after = OrbitSummary::of_state(&last.start, mu).ok();
            stations.push(station_report(
                &self.grav,
                &base.stations[s],
                (&self.design[s], base.station_ballistic_m2_kg(s)),
                &last,
                mission_time_s,
                last_after,
            )?);
        }
        self.burns
            .sort_by(|a: &Burn, b: &Burn| a.time_s.total_cmp(&b.time_s));
        self.restore_arcs
            .sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
        let costs = costs_of(&stations);
        Ok(Campaign {
            scenario: self.whole,
            solution: Solution {
                events: self.events,
                stations,
                costs,
                mission_time_s,
                convergence: self.conv,
                station_segments: self.segments,
                payload_arcs: self.payload_arcs,
                mu_km3_s2: mu,
                gravity: self.grav,
                burns: self.burns,
                restore_arcs: self.restore_arcs,
                cycles,
            },
        })
    }
}

/// The network energy cost of `states` against the design orbits, km^2/s^2.
fn energy_cost(grav: &Gravity, design: &[State], states: &[State]) -> f64 {
    design
        .iter()
        .zip(states)
        .map(|(d, s)| (grav.energy_km2_s2(s) - grav.energy_km2_s2(d)).powi(2))
        .sum::<f64>()
        .sqrt()
}
