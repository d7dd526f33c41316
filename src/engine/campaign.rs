//! Campaigns: one traffic repeated every period, each cycle estimated and solved from the
//! stations' solved states when it starts, with maintenance burns in each station's quiet
//! window (after its last event of the cycle, before the next cycle starts).
//!
//! A cycle's payloads board their first station when the cycle starts and leave their
//! last station when it ends, both at the station's velocity, so cycles exchange no
//! momentum except through the stations' orbits. Cycles must not overlap: a cycle's
//! traffic ends before the next begins, which is what makes the quiet windows exist.

use super::error::EngineError;
use super::finite::{Start, finite_restore};
use super::maintain::{check_supply, check_tank, deviation_in_phase, maintain};
use super::scenario::Scenario;
pub use super::solution::{Burn, CycleSummary};
use super::solution::{Convergence, OrbitSummary, RestoreArc, Segment, SegmentThrust, Solution};
use super::solve::solve;
use super::summary::{costs_of, station_report};
use super::traffic::{TrafficSpec, generate_traffic};
use crate::astro::{AstroError, State, elements_to_state, state_to_elements};
use serde::{Deserialize, Serialize};

/// When a station is restored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// Never (the campaign shows the drift).
    Never,
    /// In every cycle's quiet window.
    EveryCycle,
    /// When its deviation in a, rp or ra exceeds the threshold, km.
    Deviation {
        /// The threshold, km.
        threshold_km: f64,
    },
}

/// How a restore's burns are flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BurnModel {
    /// Two impulses at the apses.
    #[default]
    Impulsive,
    /// Thrust arcs at the thruster's thrust, shot onto the design orbit.
    Finite,
}

/// The aim of a finite restore under `when: every_cycle` unless a threshold is given, km.
pub const DEFAULT_FINITE_AIM_KM: f64 = 1.0;

/// Which stations are maintained, and when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaintainSpec {
    /// The stations (None: all).
    pub stations: Option<Vec<usize>>,
    /// When.
    pub trigger: Trigger,
    /// How the burns are flown.
    #[serde(default)]
    pub burns: BurnModel,
    /// The deviation a finite restore under `every_cycle` must end within, km (None:
    /// [`DEFAULT_FINITE_AIM_KM`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_km: Option<f64>,
}

impl MaintainSpec {
    /// The deviation (a, rp or ra) a finite restore must end within, km.
    pub fn aim_km(&self) -> f64 {
        match self.trigger {
            Trigger::Deviation { threshold_km } => threshold_km,
            _ => self.threshold_km.unwrap_or(DEFAULT_FINITE_AIM_KM),
        }
    }
}

/// A repeated traffic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSpec {
    /// The traffic of one cycle.
    pub traffic: TrafficSpec,
    /// The period of the cycles, s.
    pub every_s: f64,
    /// How many cycles.
    pub cycles: usize,
    /// Maintenance (None: never).
    pub maintain: Option<MaintainSpec>,
}

/// A solved campaign: all cycles as one mission (its solution holds the maintenance
/// burns and the cycles' summaries).
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// The whole campaign as one scenario: every cycle's payloads with absolute times.
    pub scenario: Scenario,
    /// Its solution, merged from the cycles (mission time: the end of the last cycle).
    pub solution: Solution,
}

/// Delta-v (km/s) and propellant (kg) of all maintenance burns of a solution.
pub fn maintenance_totals(sol: &Solution) -> (f64, f64) {
    (
        sol.burns.iter().map(|b| b.dv_km_s).fold(0.0, |a, b| a + b)
            + sol.restore_arcs.iter().map(|a| a.dv_km_s).sum::<f64>(),
        sol.burns
            .iter()
            .map(|b| b.propellant_kg)
            .fold(0.0, |a, b| a + b)
            + sol
                .restore_arcs
                .iter()
                .map(RestoreArc::propellant_kg)
                .sum::<f64>(),
    )
}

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
    let grav = base.settings.dynamics();
    let j2 = !grav.is_kepler();
    let n_st = base.stations.len();
    let station_err = |s: usize| {
        let name = base.stations[s].name.clone();
        move |source: AstroError| EngineError::Station {
            station: name.clone(),
            source,
        }
    };
    let design: Vec<State> = (0..n_st)
        .map(|s| elements_to_state(&base.stations[s].elements, mu).map_err(station_err(s)))
        .collect::<Result<_, _>>()?;
    let maintained = |s: usize| {
        spec.maintain.as_ref().is_some_and(|m| {
            m.trigger != Trigger::Never && m.stations.as_ref().is_none_or(|v| v.contains(&s))
        })
    };
    let mut states = design.clone();
    let mut references = design.clone();
    let mut whole = base.clone();
    whole.payloads.clear();
    let mut events = Vec::new();
    let mut segments: Vec<Vec<Segment>> = vec![Vec::new(); n_st];
    let mut payload_arcs = Vec::new();
    let mut burns = Vec::new();
    let mut restore_arcs: Vec<RestoreArc> = Vec::new();
    // `spent_kg`: propellant each station has burnt so far: its mass goes down by it,
    // cycle by cycle.
    let mut conv = Convergence {
        iterations: 1,
        residual_history_km: Vec::new(),
        max_residual_km: 0.0,
        max_miss_km: 0.0,
        cyclic_components: 0,
        cycles: Vec::new(),
    };
    for k in 0..spec.cycles {
        let t0 = k as f64 * spec.every_s;
        let t1 = t0 + spec.every_s;
        // The cycle on its own: the network as it is at t0, time counted from t0.
        let mut sub = base.clone();
        // The Moon and Sun where they are at the cycle's start.
        sub.settings.epoch = base.settings.epoch.map(|e| super::epoch::epoch_at(e, t0));
        for (s, st) in sub.stations.iter_mut().enumerate() {
            st.elements = state_to_elements(&states[s], mu).map_err(station_err(s))?;
            st.mass_kg = base.stations[s].mass_kg - spent_kg[s];
        }
        sub.payloads = generate_traffic(&sub, &spec.traffic)?;
        for p in &mut sub.payloads {
            p.name = format!("{}_c{}", p.name, k + 1);
        }
        // A traffic at a prescribed v_rel has its tofs solved cycle by cycle.
        let cycle_err = |e| EngineError::Cycle {
            cycle: k + 1,
            start_s: t0,
            source: Box::new(e),
        };
        if spec.traffic.vrel_km_s.is_some() {
            sub = super::vrel::resolve_vrel(&sub).map_err(cycle_err)?;
        }
        let sol = solve(&sub).map_err(cycle_err)?;
        if sol.mission_time_s > spec.every_s {
            return Err(EngineError::CycleOverlap {
                cycle: k + 1,
                traffic_s: sol.mission_time_s,
                every_s: spec.every_s,
            });
        }
        // Merge: events and arcs at absolute times, payload indices after the earlier ones.
        let offset = whole.payloads.len();
        let first_event = events.len();
        for mut p in sub.payloads.clone() {
            if let Some(op) = p.ops.first_mut()
                && let Some(w) = op.wait.seconds()
            {
                op.wait = super::scenario::Timing::Seconds(w + t0);
            }
            p.board_s = t0;
            p.leave_s = Some(t1);
            whole.payloads.push(p);
        }
        for mut e in sol.events.iter().cloned() {
            e.event = e.event.shifted(t0, offset, first_event);
            events.push(e);
        }
        for arcs in &sol.payload_arcs {
            payload_arcs.push(
                arcs.iter()
                    .map(|g| Segment {
                        t0_s: g.t0_s + t0,
                        t1_s: g.t1_s + t0,
                        ..*g
                    })
                    .collect::<Vec<_>>(),
            );
        }
        conv.iterations = conv.iterations.max(sol.convergence.iterations);
        conv.max_residual_km = conv.max_residual_km.max(sol.convergence.max_residual_km);
        conv.max_miss_km = conv.max_miss_km.max(sol.convergence.max_miss_km);
        conv.cyclic_components += sol.convergence.cyclic_components;
        for (i, r) in sol.convergence.residual_history_km.iter().enumerate() {
            match conv.residual_history_km.get_mut(i) {
                Some(h) => *h = h.max(*r),
                None => conv.residual_history_km.push(*r),
            }
        }
        conv.cycles.extend(
            sol.convergence
                .cycles
                .iter()
                .map(|c| c.iter().map(|e| e + first_event).collect::<Vec<_>>()),
        );
        // Each station from its last event of the cycle to the cycle's end.
        let mut summary = CycleSummary {
            cycle: k,
            start_s: t0,
            traffic_end_s: t0 + sol.mission_time_s,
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
        for s in 0..n_st {
            let segs = &sol.station_segments[s];
            for g in &segs[..segs.len() - 1] {
                segments[s].push(Segment {
                    t0_s: g.t0_s + t0,
                    t1_s: g.t1_s + t0,
                    ..*g
                });
            }
            let last = segs.last().expect("a station has a segment");
            let mut at_s = last.t0_s + t0;
            let mut state = last.start;
            let mass_kg = super::restore::final_mass_kg(&sub, &sol, s);
            // The event-free trajectory, from where it is at the cycle's start.
            let ref0 = references[s];
            let grav_ref = grav.with_ballistic(base.station_ballistic_m2_kg(s));
            let reference_at = |t: f64| {
                grav_ref
                    .propagate(&ref0, t0, t - t0)
                    .map_err(station_err(s))
            };
            // The station after its traffic, with what it still carries.
            let b_last = last.ballistic_m2_kg;
            let grav_st = grav.with_ballistic(b_last);
            let (dev, plane) =
                deviation_in_phase(&state, at_s, &reference_at, mu, j2, &station_err(s))?;
            summary.max_deviation_km = summary.max_deviation_km.max(dev.max_km());
            // Under J2, where the osculating apses move along the orbit, a station is also
            // restored when it would end the cycle off, as the campaign reports it.
            let off_at_end = |threshold_km: f64| -> Result<bool, EngineError> {
                let at_end = grav_st
                    .propagate(&state, at_s, t1 - at_s)
                    .map_err(station_err(s))?;
                let (d, _) =
                    deviation_in_phase(&at_end, t1, &reference_at, mu, j2, &station_err(s))?;
                Ok(d.max_km() > threshold_km)
            };
            let trigger = spec.maintain.as_ref().map(|m| m.trigger);
            let triggered = maintained(s)
                && match trigger {
                    Some(Trigger::EveryCycle) => true,
                    Some(Trigger::Deviation { threshold_km }) => {
                        dev.max_km() > threshold_km || (j2 && off_at_end(threshold_km)?)
                    }
                    _ => false,
                };
            let finite = spec
                .maintain
                .as_ref()
                .filter(|m| m.burns == BurnModel::Finite);
            if let (true, Some(m)) = (triggered, finite) {
                let start = Start {
                    station: s,
                    cycle: k,
                    grav: &grav_st,
                    state,
                    t_s: at_s,
                    window_end_s: t1,
                    mass_kg,
                    deviation: dev,
                    reference_at: &reference_at,
                    reference_grav: &grav_ref,
                    aim_km: m.aim_km(),
                };
                if let Some(r) = finite_restore(base, &start)? {
                    let needed_kg: f64 = r.arcs.iter().map(RestoreArc::propellant_kg).sum();
                    check_tank(base, s, k, spent_kg[s], needed_kg)?;
                    spent_kg[s] += needed_kg;
                    for a in r.arcs {
                        segments[s].push(Segment::coast(at_s, a.start_s, state, b_last));
                        segments[s].push(Segment {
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
                        at_s = a.end_s;
                        state = a.end;
                        restore_arcs.push(a);
                    }
                    if r.paused {
                        summary.paused.push(s);
                    }
                }
            } else if triggered {
                match maintain(
                    base,
                    s,
                    &grav_st,
                    &state,
                    at_s,
                    t1,
                    mass_kg,
                    dev,
                    plane,
                    &reference_at,
                )? {
                    Some(pair) => {
                        let needed_kg = check_supply(base, s, k, spent_kg[s], &pair, spec.every_s)?;
                        spent_kg[s] += needed_kg;
                        for mut b in pair {
                            b.cycle = k;
                            segments[s].push(Segment {
                                t0_s: at_s,
                                t1_s: b.time_s,
                                start: state,
                                ballistic_m2_kg: b_last,
                                thrust: None,
                            });
                            summary.restore_dv_km_s += b.dv_km_s;
                            summary.propellant_kg += b.propellant_kg;
                            at_s = b.time_s;
                            state = b.after;
                            burns.push(b);
                        }
                    }
                    None => summary.deferred.push(s),
                }
            }
            segments[s].push(Segment {
                t0_s: at_s,
                t1_s: t1,
                start: state,
                ballistic_m2_kg: b_last,
                thrust: None,
            });
            states[s] = grav_st
                .propagate(&state, at_s, t1 - at_s)
                .map_err(station_err(s))?;
            let ref1 = reference_at(t1)?;
            let (end_dev, _) =
                deviation_in_phase(&states[s], t1, &reference_at, mu, j2, &station_err(s))?;
            references[s] = ref1;
            summary.end_deviation_km = summary.end_deviation_km.max(end_dev.max_km());
            let restored = triggered && !summary.deferred.contains(&s);
            if let Some(Trigger::Deviation { threshold_km }) = trigger
                && restored
                && !summary.paused.contains(&s)
                && end_dev.max_km() > threshold_km
            {
                summary.off_threshold.push((s, end_dev.max_km()));
            }
        }
        // Against the design energy where it is conserved, else the event-free orbits'.
        let conserved = grav.conserves_energy();
        let against = if conserved { &design } else { &references };
        summary.energy_cost_km2_s2 = energy_cost(&grav, against, &states);
        cycles.push(summary);
    }
    let mission_time_s = spec.cycles as f64 * spec.every_s;
    let mut stations = Vec::with_capacity(n_st);
    for s in 0..n_st {
        let last = *segments[s].last().expect("every cycle adds a segment");
        let last_after = state_to_elements(&last.start, mu)
            .ok()
            .map(|el| OrbitSummary::of(&el, mu));
        stations.push(station_report(
            &grav,
            &base.stations[s],
            (&design[s], base.station_ballistic_m2_kg(s)),
            &last,
            mission_time_s,
            last_after,
        )?);
    }
    burns.sort_by(|a: &Burn, b: &Burn| a.time_s.total_cmp(&b.time_s));
    restore_arcs.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    let costs = costs_of(&stations);
    Ok(Campaign {
        scenario: whole,
        solution: Solution {
            events,
            stations,
            costs,
            mission_time_s,
            convergence: conv,
            station_segments: segments,
            payload_arcs,
            mu_km3_s2: mu,
            gravity: grav,
            burns,
            restore_arcs,
            cycles: std::mem::take(cycles),
        },
    })
}

/// The network energy cost of `states` against the design orbits, km^2/s^2.
fn energy_cost(grav: &crate::astro::gravity::Gravity, design: &[State], states: &[State]) -> f64 {
    design
        .iter()
        .zip(states)
        .map(|(d, s)| (grav.energy_km2_s2(s) - grav.energy_km2_s2(d)).powi(2))
        .sum::<f64>()
        .sqrt()
}
