//! The JSON of maintenance: restore costs, the ledger, campaign cycles and restore burns.

use super::{EventJson, arr};
use crate::engine::maintenance::campaign::Burn;
use crate::engine::maintenance::restore::{Ledger, Restore};
use crate::engine::{Scenario, Solution};
use serde::Serialize;

/// The burn fields of a `restore` event.
#[derive(Debug, Clone, Serialize)]
pub struct BurnJson {
    /// Campaign cycle, from 1.
    pub cycle: usize,
    /// 1 or 2: the burn's place in its apse-to-apse transfer.
    pub burn: usize,
    /// Delta-v, km/s.
    pub dv_km_s: f64,
    /// Station mass, kg.
    pub mass_kg: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// Thrusting time, s.
    pub burn_time_s: f64,
    /// rp before, km.
    pub rp_minus_km: f64,
    /// ra before, km.
    pub ra_minus_km: f64,
    /// rp after, km.
    pub rp_plus_km: f64,
    /// ra after, km.
    pub ra_plus_km: f64,
}

/// A maintenance burn as an event.
pub(super) fn burn_event(scn: &Scenario, b: &Burn) -> EventJson {
    let name = scn.stations[b.station].name.clone();
    EventJson {
        index: 0,
        kind: "restore",
        time_s: b.time_s,
        epoch: crate::engine::epoch::label(scn.settings.epoch, b.time_s, 9),
        payload: None,
        station: name.clone(),
        target: name,
        r_km: arr(&b.before.r_km),
        v_minus_km_s: arr(&b.before.v_km_s),
        v_plus_km_s: arr(&b.after.v_km_s),
        a_minus_km: b.orbit_before.a_km,
        a_plus_km: b.orbit_after.a_km,
        e_minus: b.orbit_before.e,
        e_plus: b.orbit_after.e,
        v_rel_km_s: None,
        burn: Some(BurnJson {
            cycle: b.cycle + 1,
            burn: if b.second { 2 } else { 1 },
            dv_km_s: b.dv_km_s,
            mass_kg: b.mass_kg,
            propellant_kg: b.propellant_kg,
            burn_time_s: b.burn_time_s,
            rp_minus_km: b.orbit_before.rp_km,
            ra_minus_km: b.orbit_before.ra_km,
            rp_plus_km: b.orbit_after.rp_km,
            ra_plus_km: b.orbit_after.ra_km,
        }),
        arc: None,
        delta_v_km_s: None,
        miss_km: None,
        tether: None,
    }
}

/// The fields of a finite restore's thrust arc (an event of kind `restore` at its end).
#[derive(Debug, Clone, Serialize)]
pub struct ArcJson {
    /// Campaign cycle, from 1.
    pub cycle: usize,
    /// 1 or 2: the burn of the apse-to-apse pair it is part of.
    pub burn: usize,
    /// Its passage of that burn's apse, from 1.
    pub passage: usize,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// `prograde` or `retrograde`.
    pub direction: &'static str,
    /// Mass at the start, kg.
    pub mass_before_kg: f64,
    /// Mass at the end, kg.
    pub mass_after_kg: f64,
    /// Position at the start, km.
    pub r_start_km: [f64; 3],
    /// Velocity at the start, km/s.
    pub v_start_km_s: [f64; 3],
    /// The velocity change, the integral of F / m, km/s.
    pub dv_km_s: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// An electrodynamic tether's electric energy, kWh.
    pub energy_kwh: f64,
    /// Whether the next cycle's start cut it (the thrust pauses for the traffic).
    pub paused: bool,
}

/// A finite restore's thrust arc as an event at its end (`r_km`, `v_plus_km_s`; the
/// orbit before is the one at its start).
pub(super) fn arc_event(scn: &Scenario, a: &crate::engine::solution::RestoreArc) -> EventJson {
    let name = scn.stations[a.station].name.clone();
    EventJson {
        index: 0,
        kind: "restore",
        time_s: a.end_s,
        epoch: None,
        payload: None,
        station: name.clone(),
        target: name,
        r_km: arr(&a.end.r_km),
        v_minus_km_s: arr(&a.end.v_km_s),
        v_plus_km_s: arr(&a.end.v_km_s),
        a_minus_km: a.orbit_before.a_km,
        a_plus_km: a.orbit_after.a_km,
        e_minus: a.orbit_before.e,
        e_plus: a.orbit_after.e,
        v_rel_km_s: None,
        burn: None,
        arc: Some(ArcJson {
            cycle: a.cycle + 1,
            burn: a.burn,
            passage: a.passage,
            start_s: a.start_s,
            end_s: a.end_s,
            thrust_n: a.law.thrust_n,
            direction: a.law.direction.name(),
            mass_before_kg: a.mass_before_kg,
            mass_after_kg: a.mass_after_kg,
            r_start_km: arr(&a.start.r_km),
            v_start_km_s: arr(&a.start.v_km_s),
            dv_km_s: a.dv_km_s,
            propellant_kg: a.propellant_kg(),
            energy_kwh: a.energy_kwh,
            paused: a.paused,
        }),
        delta_v_km_s: None,
        miss_km: None,
        tether: None,
    }
}

/// One station's restore.
#[derive(Debug, Clone, Serialize)]
pub struct RestoreStationJson {
    /// Station name.
    pub station: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// a - a_ref, km.
    pub da_km: f64,
    /// rp - rp_ref, km.
    pub drp_km: f64,
    /// ra - ra_ref, km.
    pub dra_km: f64,
    /// Plane change, deg.
    pub plane_change_deg: f64,
    /// `periapsis` or `apoapsis`: where the first burn is.
    pub first_burn: &'static str,
    /// First burn, km/s.
    pub dv1_km_s: f64,
    /// Second burn, km/s.
    pub dv2_km_s: f64,
    /// Both, km/s.
    pub dv_km_s: f64,
    /// The thruster's specific impulse, s (not for an electrodynamic tether).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isp_s: Option<f64>,
    /// An electrodynamic tether's electric power, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_w: Option<f64>,
    /// The thruster's thrust, N.
    pub thrust_n: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// Thrusting time, s.
    pub burn_time_s: f64,
}

/// Every station's restore and the totals.
#[derive(Debug, Clone, Serialize)]
pub struct RestoreJson {
    /// Per station.
    pub stations: Vec<RestoreStationJson>,
    /// Total delta-v, km/s.
    pub dv_km_s: f64,
    /// Total propellant, kg.
    pub propellant_kg: f64,
    /// Total thrusting time, s.
    pub burn_time_s: f64,
}

/// The restore part.
pub fn restore(scn: &Scenario, r: &Restore) -> RestoreJson {
    RestoreJson {
        stations: r
            .rows
            .iter()
            .map(|x| RestoreStationJson {
                station: scn.stations[x.station].name.clone(),
                mass_kg: x.mass_kg,
                da_km: x.deviation.da_km,
                drp_km: x.deviation.drp_km,
                dra_km: x.deviation.dra_km,
                plane_change_deg: x.transfer.plane_change_rad.to_degrees(),
                first_burn: match x.transfer.first {
                    crate::astro::manoeuvre::Apse::Periapsis => "periapsis",
                    crate::astro::manoeuvre::Apse::Apoapsis => "apoapsis",
                },
                dv1_km_s: x.transfer.dv1_km_s,
                dv2_km_s: x.transfer.dv2_km_s,
                dv_km_s: x.transfer.dv_km_s(),
                isp_s: (!x.thruster.is_electrodynamic()).then_some(x.thruster.isp_s),
                power_w: x.thruster.electrodynamic_power_w,
                thrust_n: x.thruster.thrust_n,
                propellant_kg: x.propellant_kg,
                burn_time_s: x.burn_time_s,
            })
            .collect(),
        dv_km_s: r.dv_km_s,
        propellant_kg: r.propellant_kg,
        burn_time_s: r.burn_time_s,
    }
}

/// One payload in the ledger.
#[derive(Debug, Clone, Serialize)]
pub struct LedgerPayloadJson {
    /// Payload name.
    pub payload: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Its velocity changes at every throw and catch, km/s.
    pub dv_km_s: f64,
    /// Propellant with its own engine, kg.
    pub propellant_kg: f64,
    /// The mean delta-v of its correction burns (with `correct`), km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correction_dv_km_s: Option<f64>,
    /// Their propellant at the payload Isp, kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correction_propellant_kg: Option<f64>,
}

/// The ledger.
#[derive(Debug, Clone, Serialize)]
pub struct LedgerJson {
    /// The payloads' engine, s.
    pub payload_isp_s: f64,
    /// The payloads' delta-v, km/s.
    pub payload_dv_km_s: f64,
    /// The payloads' propellant, kg.
    pub payload_propellant_kg: f64,
    /// The network's delta-v (maintenance and final restore), km/s.
    pub network_dv_km_s: f64,
    /// The network's propellant, kg.
    pub network_propellant_kg: f64,
    /// Of that, in maintenance burns, kg.
    pub maintenance_propellant_kg: f64,
    /// Payload propellant over network propellant (null when the network spends none).
    pub ratio: Option<f64>,
    /// Per payload.
    pub payloads: Vec<LedgerPayloadJson>,
    /// Per station, over a campaign: thrust time, propellant, an electrodynamic tether's energy.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stations: Vec<UpkeepJson>,
    /// Per tether station: its spin's restore and rephasings.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spins: Vec<SpinUpkeepJson>,
}

/// One tether station's spin upkeep.
#[derive(Debug, Clone, Serialize)]
pub struct SpinUpkeepJson {
    /// The station.
    pub station: String,
    /// Its spin before its first event, rad/s.
    pub design_spin_rad_s: f64,
    /// Its spin after its last, rad/s.
    pub final_spin_rad_s: f64,
    /// The energy to put the spin back, J.
    pub restore_energy_j: f64,
    /// The events rephased against the free spin.
    pub rephasings: usize,
    /// Their energy, J (each spin change made and undone, neither given back).
    pub rephase_energy_j: f64,
    /// The motor's power, W (`spin_power`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_w: Option<f64>,
    /// The restore's time at that power, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restore_time_s: Option<f64>,
    /// The rephasings' time at that power, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rephase_time_s: Option<f64>,
    /// The events (from 1) whose rephasing the motor cannot make within its interval.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub too_slow_events: Vec<usize>,
}

/// The ledger part.
pub fn ledger(scn: &Scenario, l: &Ledger) -> LedgerJson {
    LedgerJson {
        payload_isp_s: l.payload_isp_s,
        payload_dv_km_s: l.payload_dv_km_s,
        payload_propellant_kg: l.payload_propellant_kg,
        network_dv_km_s: l.network_dv_km_s,
        network_propellant_kg: l.network_propellant_kg,
        maintenance_propellant_kg: l.maintenance_propellant_kg,
        ratio: l.ratio.is_finite().then_some(l.ratio),
        stations: l.stations.iter().map(|u| upkeep_json(scn, u)).collect(),
        spins: l
            .spins
            .iter()
            .map(|u| SpinUpkeepJson {
                station: scn.stations[u.station].name.clone(),
                design_spin_rad_s: u.design_spin_rad_s,
                final_spin_rad_s: u.final_spin_rad_s,
                restore_energy_j: u.restore_energy_j,
                rephasings: u.rephasings,
                rephase_energy_j: u.rephase_energy_j,
                power_w: u.power_w,
                restore_time_s: u.restore_time_s,
                rephase_time_s: u.rephase_time_s,
                too_slow_events: u.too_slow.iter().map(|e| e + 1).collect(),
            })
            .collect(),
        payloads: l
            .payloads
            .iter()
            .map(|r| LedgerPayloadJson {
                payload: scn.payloads[r.payload].name.clone(),
                mass_kg: r.mass_kg,
                dv_km_s: r.dv_km_s,
                propellant_kg: r.propellant_kg,
                correction_dv_km_s: (r.correction_dv_km_s > 0.0).then_some(r.correction_dv_km_s),
                correction_propellant_kg: (r.correction_dv_km_s > 0.0)
                    .then_some(r.correction_propellant_kg),
            })
            .collect(),
    }
}

/// One cycle.
#[derive(Debug, Clone, Serialize)]
pub struct CycleJson {
    /// Cycle, from 1.
    pub cycle: usize,
    /// Start, s.
    pub start_s: f64,
    /// Last arrival, s.
    pub traffic_end_s: f64,
    /// Energy cost at the cycle's end, km^2/s^2.
    pub energy_cost_km2_s2: f64,
    /// Largest deviation before maintenance, km.
    pub max_deviation_km: f64,
    /// Largest deviation at the cycle's end, km.
    pub end_deviation_km: f64,
    /// Maintenance delta-v, km/s.
    pub restore_dv_km_s: f64,
    /// Maintenance propellant, kg.
    pub propellant_kg: f64,
    /// Payloads delivered in the cycle.
    pub delivered: usize,
    /// Stations whose restore did not fit its quiet window.
    pub deferred: Vec<String>,
    /// Stations whose finite restore was still thrusting when the next cycle began.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub paused: Vec<String>,
    /// Thrusting time of the cycle's finite restores, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust_s: Option<f64>,
}

/// A campaign.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignJson {
    /// Per cycle.
    pub cycles: Vec<CycleJson>,
    /// Payloads delivered.
    pub delivered: usize,
    /// Maintenance burns.
    pub burns: usize,
    /// Their delta-v, km/s.
    pub maintenance_dv_km_s: f64,
    /// Their propellant, kg.
    pub maintenance_propellant_kg: f64,
    /// Thrust arcs of finite restores.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restore_arcs: Option<usize>,
    /// Each station's maintenance.
    pub stations: Vec<UpkeepJson>,
}

/// One station's maintenance over the campaign.
#[derive(Debug, Clone, Serialize)]
pub struct UpkeepJson {
    /// Station name.
    pub station: String,
    /// Thrusting time, s.
    pub thrust_s: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// An electrodynamic tether's electric energy, kWh.
    pub energy_kwh: f64,
    /// Restores started.
    pub restores: usize,
    /// Restores still thrusting when the next cycle began.
    pub paused: usize,
    /// The longest restore, first thrust to last, s.
    pub longest_restore_s: f64,
}

/// The campaign part (None for a single mission).
pub fn campaign(scn: &Scenario, sol: &Solution) -> Option<CampaignJson> {
    if sol.cycles.is_empty() {
        return None;
    }
    let (dv, prop) = crate::engine::maintenance::campaign::maintenance_totals(sol);
    Some(CampaignJson {
        cycles: sol
            .cycles
            .iter()
            .map(|c| CycleJson {
                cycle: c.cycle + 1,
                start_s: c.start_s,
                traffic_end_s: c.traffic_end_s,
                energy_cost_km2_s2: c.energy_cost_km2_s2,
                max_deviation_km: c.max_deviation_km,
                end_deviation_km: c.end_deviation_km,
                restore_dv_km_s: c.restore_dv_km_s,
                propellant_kg: c.propellant_kg,
                delivered: c.delivered,
                deferred: c
                    .deferred
                    .iter()
                    .map(|&s| scn.stations[s].name.clone())
                    .collect(),
                paused: c
                    .paused
                    .iter()
                    .map(|&s| scn.stations[s].name.clone())
                    .collect(),
                thrust_s: (!sol.restore_arcs.is_empty()).then_some(c.thrust_s),
            })
            .collect(),
        delivered: sol.cycles.iter().map(|c| c.delivered).sum(),
        burns: sol.burns.len(),
        maintenance_dv_km_s: dv,
        maintenance_propellant_kg: prop,
        restore_arcs: (!sol.restore_arcs.is_empty()).then_some(sol.restore_arcs.len()),
        stations: crate::engine::maintenance::restore::upkeep(sol)
            .iter()
            .map(|u| upkeep_json(scn, u))
            .collect(),
    })
}

fn upkeep_json(
    scn: &Scenario,
    u: &crate::engine::maintenance::restore::StationUpkeep,
) -> UpkeepJson {
    UpkeepJson {
        station: scn.stations[u.station].name.clone(),
        thrust_s: u.thrust_s,
        propellant_kg: u.propellant_kg,
        energy_kwh: u.energy_kwh,
        restores: u.restores,
        paused: u.paused,
        longest_restore_s: u.longest_s,
    }
}
