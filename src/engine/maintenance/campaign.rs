//! Campaigns: one traffic repeated every period, each cycle estimated and solved from the
//! stations' solved states when it starts, with maintenance burns in each station's quiet
//! window (after its last event of the cycle, before the next cycle starts).
//!
//! A cycle's payloads board their first station when the cycle starts and leave their
//! last station when it ends, both at the station's velocity, so cycles exchange no
//! momentum except through the stations' orbits. Cycles must not overlap: a cycle's
//! traffic ends before the next begins, which is what makes the quiet windows exist.

use crate::engine::scenario::{PayloadSpec, Scenario};
pub use crate::engine::solution::{Burn, CycleSummary};
use crate::engine::solution::{RestoreArc, Solution};
use crate::engine::traffic::TrafficSpec;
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

/// What one cycle of a campaign flies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CycleTraffic {
    /// A two-way traffic through a chain of stations, generated from the network as it is
    /// when the cycle starts.
    Chain(TrafficSpec),
    /// The mission's own payloads and their plan, flown again every cycle (times counted
    /// from its start). A payload that starts free on its own orbit is launched each cycle
    /// to arrive at its first catch as it does in the plan: the same offset from the tip
    /// and the same closing velocity in the catcher's orbital frame, its orbit at the
    /// cycle's start flown back from there.
    Repeat(Vec<PayloadSpec>),
}

/// A repeated traffic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSpec {
    /// The traffic of one cycle.
    pub traffic: CycleTraffic,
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
