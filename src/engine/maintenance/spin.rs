//! A tether's spin kept: the energy and time its motor takes to put the spin back to the
//! design rate after the mission, and to rephase the arm between its events.

use crate::engine::hop::arm_of;
use crate::engine::scenario::Scenario;
use crate::engine::solution::Solution;
use serde::{Deserialize, Serialize};

/// One tether station's spin upkeep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpinUpkeep {
    /// The station.
    pub station: usize,
    /// Its spin before its first event, rad/s.
    pub design_spin_rad_s: f64,
    /// Its spin after its last, rad/s.
    pub final_spin_rad_s: f64,
    /// The rotational energy between the two at the final arm, J: what the motor gives
    /// (or takes) to put the spin back (in a campaign, summed over the cycles' ends).
    pub restore_energy_j: f64,
    /// The events that needed rephasing against the free spin.
    pub rephasings: usize,
    /// The energy of those rephasings, J: each a spin change at the start of its interval
    /// and its undoing at the end, neither given back.
    pub rephase_energy_j: f64,
    /// The motor's power, W, with `spin_power`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_w: Option<f64>,
    /// The restore's time at that power, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restore_time_s: Option<f64>,
    /// The rephasings' time at that power, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rephase_time_s: Option<f64>,
    /// The events whose rephasing the motor cannot make within its interval (indices).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub too_slow: Vec<usize>,
    /// In a campaign, each cycle's spin energy (its restore and rephasings), J.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cycle_energy_j: Vec<f64>,
}

/// Joules in relay's base unit of energy, kg km^2/s^2.
const J_PER_BASE: f64 = 1e6;

/// Every tether station's spin upkeep over the solved mission (those with a tip event).
pub fn spin_upkeep(scn: &Scenario, sol: &Solution) -> Vec<SpinUpkeep> {
    let mut out = Vec::new();
    for (s, spec) in scn.stations.iter().enumerate() {
        let Some(t) = spec.tether.as_ref() else {
            continue;
        };
        let events: Vec<(usize, &crate::engine::EventRecord)> = sol
            .events
            .iter()
            .enumerate()
            .filter(|(_, r)| r.event.station == s && r.tether.is_some())
            .collect();
        let (Some(first), Some(last)) = (events.first(), events.last()) else {
            continue;
        };
        let tip = |r: &crate::engine::EventRecord| r.tether.expect("a tip event");
        let design = tip(first.1).spin_minus_rad_s;
        let fin = tip(last.1).spin_rad_s;
        // The arm after an event: the station with what its tip holds then.
        let inertia = |r: &crate::engine::EventRecord, w: f64| {
            arm_of(spec, spec.total_mass_kg() + tip(r).held_plus_kg, w)
                .map_or(0.0, |a| a.inertia_kg_km2())
        };
        // A campaign's cycles each start at the design spin: the motor puts it back at
        // each cycle's end.
        let cycle = |r: &crate::engine::EventRecord| sol.cycle_of(r.event.time_s).unwrap_or(0);
        let n_cycles = sol.cycles.len().max(1);
        let mut cycle_energy_j = vec![0.0; n_cycles];
        let mut restore_energy_j = 0.0;
        for (k, energy) in cycle_energy_j.iter_mut().enumerate() {
            let Some(end) = events.iter().rev().find(|(_, r)| cycle(r) == k) else {
                continue;
            };
            let w = tip(end.1).spin_rad_s;
            let j = 0.5 * inertia(end.1, w) * (design * design - w * w).abs() * J_PER_BASE;
            restore_energy_j += j;
            *energy += j;
        }
        let (mut rephasings, mut rephase_energy_j, mut too_slow) = (0, 0.0, Vec::new());
        for pair in events.windows(2) {
            let (prev, (e, r)) = (pair[0].1, pair[1]);
            let Some(dw) = tip(r).rephase_rate_rad_s.filter(|dw| *dw != 0.0) else {
                continue;
            };
            let w = tip(prev).spin_rad_s;
            // Up (or down) by dw at the interval's start, back at its end.
            let energy_j = inertia(prev, w) * ((w + dw).powi(2) - w * w).abs() * J_PER_BASE;
            rephasings += 1;
            rephase_energy_j += energy_j;
            if let Some(c) = cycle_energy_j.get_mut(cycle(r)) {
                *c += energy_j;
            }
            let interval_s = r.event.time_s - prev.event.time_s;
            if t.spin_power_w.is_some_and(|p| energy_j / p > interval_s) {
                too_slow.push(e);
            }
        }
        out.push(SpinUpkeep {
            station: s,
            design_spin_rad_s: design,
            final_spin_rad_s: fin,
            restore_energy_j,
            rephasings,
            rephase_energy_j,
            power_w: t.spin_power_w,
            restore_time_s: t.spin_power_w.map(|p| restore_energy_j / p),
            rephase_time_s: t.spin_power_w.map(|p| rephase_energy_j / p),
            too_slow,
            cycle_energy_j: if sol.cycles.is_empty() {
                Vec::new()
            } else {
                cycle_energy_j
            },
        });
    }
    out
}
