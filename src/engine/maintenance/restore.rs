//! What it costs to put the network back: per station, the apse-to-apse transfer from its
//! final orbit to its design orbit, its propellant and thrusting time; and the ledger of
//! that propellant against what the payloads would have burnt with their own engines.

use crate::astro::manoeuvre::{
    ApseTransfer, G0_M_S2, cheapest_apse_transfer, plane_angle_rad, propellant_carried_kg,
    propellant_spent_kg,
};
use crate::astro::{State, elements_to_state};
use crate::engine::error::EngineError;
use crate::engine::scenario::{Scenario, Thruster};
use crate::engine::solution::{Burn, RestoreArc, Solution};
use serde::{Deserialize, Serialize};

/// How far a station's orbit is from where it should be, km: the differences of a, rp and
/// ra from the reference orbit (two-body: the design orbit; J2: the event-free trajectory
/// at the same time).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Deviation {
    /// a - a_ref, km.
    pub da_km: f64,
    /// rp - rp_ref, km.
    pub drp_km: f64,
    /// ra - ra_ref, km.
    pub dra_km: f64,
}

impl Deviation {
    /// The largest of |da|, |drp|, |dra|, km.
    pub fn max_km(&self) -> f64 {
        self.da_km
            .abs()
            .max(self.drp_km.abs())
            .max(self.dra_km.abs())
    }
}

/// The restore of one station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestoreRow {
    /// Station index.
    pub station: usize,
    /// Its mass when the restore starts (with the payloads it holds), kg.
    pub mass_kg: f64,
    /// How far it is from its design orbit.
    pub deviation: Deviation,
    /// The two burns.
    pub transfer: ApseTransfer,
    /// Propellant by the rocket equation, kg.
    pub propellant_kg: f64,
    /// Thrusting time at the thruster's thrust, s.
    pub burn_time_s: f64,
    /// The thruster used.
    pub thruster: Thruster,
}

/// Every station's restore and the network's totals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Restore {
    /// One row per station, in scenario order.
    pub rows: Vec<RestoreRow>,
    /// Sum of the stations' delta-v, km/s.
    pub dv_km_s: f64,
    /// Sum of the propellant, kg.
    pub propellant_kg: f64,
    /// Sum of the thrusting times, s.
    pub burn_time_s: f64,
}

/// The thruster of station `s`.
pub fn thruster_of(scn: &Scenario, s: usize) -> Thruster {
    scn.stations[s].thruster.unwrap_or(scn.settings.thruster)
}

/// Propellant for `dv_km_s` at `mass_kg` on `thruster`, kg, and its thrusting time, s.
pub fn burn_cost(thruster: &Thruster, mass_kg: f64, dv_km_s: f64) -> (f64, f64) {
    if thruster.is_electrodynamic() {
        // No propellant: the mass stays, the time is m dv / F.
        return (0.0, mass_kg * dv_km_s * 1e3 / thruster.thrust_n);
    }
    let m = propellant_spent_kg(mass_kg, dv_km_s, thruster.isp_s);
    // Mass flow F / (g0 Isp).
    (m, m * G0_M_S2 * thruster.isp_s / thruster.thrust_n)
}

/// The mass of station `s` at the end of a solved mission, kg.
pub fn final_mass_kg(scn: &Scenario, sol: &Solution, s: usize) -> f64 {
    match sol.events.iter().rev().find(|e| e.event.station == s) {
        Some(e) => e.event.station_mass_after_kg,
        None => {
            scn.stations[s].mass_kg
                + scn
                    .payloads
                    .iter()
                    .filter(|p| p.at == s && p.board_s <= 0.0)
                    .map(|p| p.mass_kg)
                    .sum::<f64>()
        }
    }
}

/// The deviation of `now` from `reference` (both osculating, about `mu`), and the plane
/// angle between them.
pub fn deviation_of(
    now: &State,
    reference: &State,
    mu_km3_s2: f64,
) -> Result<(Deviation, f64), crate::astro::AstroError> {
    let (a, b) = (
        crate::astro::state_to_elements(now, mu_km3_s2)?,
        crate::astro::state_to_elements(reference, mu_km3_s2)?,
    );
    Ok((
        Deviation {
            da_km: a.a_km - b.a_km,
            drp_km: a.rp_km() - b.rp_km(),
            dra_km: a.ra_km() - b.ra_km(),
        },
        plane_angle_rad(now, reference),
    ))
}

/// The restore of one station of `mass_kg` whose orbit deviates by `dev` (and
/// `plane_rad`) from its design orbit with apses `design` (km).
pub fn restore_station(
    scn: &Scenario,
    s: usize,
    mass_kg: f64,
    dev: Deviation,
    plane_rad: f64,
) -> Result<RestoreRow, EngineError> {
    let el = &scn.stations[s].elements;
    let (rp0, ra0) = (el.rp_km(), el.ra_km());
    let (p, q) = (rp0 + dev.drp_km, ra0 + dev.dra_km);
    let transfer = cheapest_apse_transfer(
        (p.min(q), p.max(q)),
        (rp0, ra0),
        plane_rad,
        scn.settings.mu_km3_s2,
    )
    .map_err(|source| EngineError::Station {
        station: scn.stations[s].name.clone(),
        source,
    })?;
    let thruster = thruster_of(scn, s);
    let (propellant_kg, burn_time_s) = burn_cost(&thruster, mass_kg, transfer.dv_km_s());
    Ok(RestoreRow {
        station: s,
        mass_kg,
        deviation: dev,
        transfer,
        propellant_kg,
        burn_time_s,
        thruster,
    })
}

/// Every station's restore from its state at the end of `sol`.
pub fn restore(scn: &Scenario, sol: &Solution) -> Result<Restore, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let mut rows = Vec::with_capacity(scn.stations.len());
    for (s, spec) in scn.stations.iter().enumerate() {
        let err = |source| EngineError::Station {
            station: spec.name.clone(),
            source,
        };
        let start = elements_to_state(&spec.elements, mu).map_err(err)?;
        // The event-free trajectory: the station alone, under the same model.
        let reference = sol
            .gravity
            .with_ballistic(scn.station_ballistic_m2_kg(s))
            .propagate(&start, 0.0, sol.mission_time_s)
            .map_err(err)?;
        let (dev, plane) =
            deviation_of(&sol.stations[s].final_state, &reference, mu).map_err(err)?;
        rows.push(restore_station(
            scn,
            s,
            final_mass_kg(scn, sol, s),
            dev,
            plane,
        )?);
    }
    Ok(Restore {
        dv_km_s: rows
            .iter()
            .map(|r| r.transfer.dv_km_s())
            .fold(0.0, |a, b| a + b),
        propellant_kg: rows.iter().map(|r| r.propellant_kg).fold(0.0, |a, b| a + b),
        burn_time_s: rows.iter().map(|r| r.burn_time_s).fold(0.0, |a, b| a + b),
        rows,
    })
}

/// One station's maintenance over a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StationUpkeep {
    /// Station index.
    pub station: usize,
    /// Thrusting time, s.
    pub thrust_s: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// The electric energy of an electrodynamic tether, kWh.
    pub energy_kwh: f64,
    /// Restores it started (cycles with thrust or burns).
    pub restores: usize,
    /// Restores still thrusting when the next cycle began.
    pub paused: usize,
    /// The longest restore, from its first thrust to its last, s.
    pub longest_s: f64,
}

/// Each station's maintenance: thrust, propellant, energy and restore times.
pub fn upkeep(sol: &Solution) -> Vec<StationUpkeep> {
    (0..sol.stations.len())
        .map(|s| {
            let arcs: Vec<&RestoreArc> =
                sol.restore_arcs.iter().filter(|a| a.station == s).collect();
            let burns: Vec<&Burn> = sol.burns.iter().filter(|b| b.station == s).collect();
            let mut cycles: Vec<usize> = arcs
                .iter()
                .map(|a| a.cycle)
                .chain(burns.iter().map(|b| b.cycle))
                .collect();
            cycles.dedup();
            // From the first thrust of a cycle's restore to its last.
            let longest_s = cycles
                .iter()
                .map(|&c| {
                    let spans = arcs
                        .iter()
                        .filter(|a| a.cycle == c)
                        .map(|a| (a.start_s, a.end_s))
                        .chain(burns.iter().filter(|b| b.cycle == c).map(|b| {
                            (
                                b.time_s - b.burn_time_s / 2.0,
                                b.time_s + b.burn_time_s / 2.0,
                            )
                        }));
                    let (t0, t1) = spans.fold((f64::INFINITY, f64::NEG_INFINITY), |a, b| {
                        (a.0.min(b.0), a.1.max(b.1))
                    });
                    (t1 - t0).max(0.0)
                })
                .fold(0.0, f64::max);
            let total = |x: &mut dyn Iterator<Item = f64>| x.fold(0.0, |a, b| a + b);
            StationUpkeep {
                station: s,
                thrust_s: total(&mut arcs.iter().map(|a| a.duration_s()))
                    + total(&mut burns.iter().map(|b| b.burn_time_s)),
                propellant_kg: total(&mut arcs.iter().map(|a| a.propellant_kg()))
                    + total(&mut burns.iter().map(|b| b.propellant_kg)),
                energy_kwh: total(&mut arcs.iter().map(|a| a.energy_kwh))
                    + total(&mut burns.iter().map(|b| b.energy_kwh)),
                restores: cycles.len(),
                paused: sol.cycles.iter().filter(|c| c.paused.contains(&s)).count(),
                longest_s,
            }
        })
        .collect()
}

/// One payload's side of the ledger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LedgerRow {
    /// Payload index.
    pub payload: usize,
    /// Its mass, kg.
    pub mass_kg: f64,
    /// The sum of its velocity changes at every throw and catch, km/s.
    pub dv_km_s: f64,
    /// What it would burn to make them itself, kg.
    pub propellant_kg: f64,
    /// The mean delta-v of its correction burns (`correct`), km/s.
    #[serde(default)]
    pub correction_dv_km_s: f64,
    /// The propellant those burns take at the payload Isp, kg.
    #[serde(default)]
    pub correction_propellant_kg: f64,
}

/// The network's propellant against the payloads' own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ledger {
    /// The payloads, in scenario order.
    pub payloads: Vec<LedgerRow>,
    /// Specific impulse assumed for the payloads' engines, s.
    pub payload_isp_s: f64,
    /// Sum of the payloads' velocity changes, km/s.
    pub payload_dv_km_s: f64,
    /// Sum of the payloads' propellant, kg.
    pub payload_propellant_kg: f64,
    /// The stations' delta-v: maintenance burns plus the final restore, km/s.
    pub network_dv_km_s: f64,
    /// The stations' propellant, kg.
    pub network_propellant_kg: f64,
    /// Of that, spent in maintenance burns, kg.
    pub maintenance_propellant_kg: f64,
    /// Payload propellant over network propellant (infinite when the network spends none).
    pub ratio: f64,
    /// Each station's maintenance over a campaign (empty for one mission).
    #[serde(default)]
    pub stations: Vec<StationUpkeep>,
    /// Each tether station's spin upkeep (empty without tethers).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spins: Vec<super::spin::SpinUpkeep>,
}

/// The ledger of `sol`, with the final restore `rest` and `maintenance` burns already
/// spent (delta-v km/s, propellant kg).
pub fn ledger(scn: &Scenario, sol: &Solution, rest: &Restore, maintenance: (f64, f64)) -> Ledger {
    let isp = scn.settings.payload_isp_s;
    let mut dv = vec![0.0; scn.payloads.len()];
    for e in &sol.events {
        // Ejection: |v1 - v_station|; catch: |v_station - v_arrival|. Both are v_rel.
        dv[e.event.payload] += e.v_rel_km_s;
    }
    let payloads: Vec<LedgerRow> = scn
        .payloads
        .iter()
        .enumerate()
        .map(|(k, p)| LedgerRow {
            payload: k,
            mass_kg: p.mass_kg,
            dv_km_s: dv[k],
            propellant_kg: propellant_carried_kg(p.mass_kg, dv[k], isp),
            correction_dv_km_s: 0.0,
            correction_propellant_kg: 0.0,
        })
        .collect();
    let payload_propellant_kg: f64 = payloads
        .iter()
        .map(|r| r.propellant_kg)
        .fold(0.0, |a, b| a + b);
    let network_propellant_kg = rest.propellant_kg + maintenance.1;
    Ledger {
        payload_dv_km_s: payloads.iter().map(|r| r.dv_km_s).fold(0.0, |a, b| a + b),
        payload_propellant_kg,
        payloads,
        payload_isp_s: isp,
        network_dv_km_s: rest.dv_km_s + maintenance.0,
        network_propellant_kg,
        maintenance_propellant_kg: maintenance.1,
        stations: if sol.cycles.is_empty() {
            Vec::new()
        } else {
            upkeep(sol)
        },
        spins: super::spin::spin_upkeep(scn, sol),
        ratio: if network_propellant_kg > 0.0 {
            payload_propellant_kg / network_propellant_kg
        } else {
            f64::INFINITY
        },
    }
}

/// Adds the payloads' correction burns of a linear dispersion analysis to the ledger: each
/// payload's mean correction delta-v over its flights and its propellant at the payload
/// Isp (the payloads burn them; the network's side does not change).
pub fn add_corrections(
    l: &mut Ledger,
    scn: &Scenario,
    d: &crate::engine::dispersion::DispersionReport,
) {
    for t in &d.throws {
        if let (Some(c), Some(row)) = (&t.correction, l.payloads.get_mut(t.throw.payload)) {
            row.correction_dv_km_s += c.dv_mean_km_s;
        }
    }
    for row in &mut l.payloads {
        let mass_kg = scn
            .payloads
            .get(row.payload)
            .map_or(row.mass_kg, |p| p.mass_kg);
        row.correction_propellant_kg =
            propellant_carried_kg(mass_kg, row.correction_dv_km_s, l.payload_isp_s);
    }
}
