//! What each station carries over a plan: its mass and Cd A at the start and the
//! payloads that board or leave later.

use super::Raw;
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;

/// What each station carries: its mass and Cd A now, and the payloads that board or leave
/// later (at the station's velocity), in time order.
pub(super) struct Loads {
    pub mass_kg: Vec<f64>,
    pub cda_m2: Vec<f64>,
    /// (time, station, mass, Cd A) added.
    pub changes: Vec<(f64, usize, f64, f64)>,
}

impl Loads {
    /// The stations' loads at t = 0: own mass plus the payloads that start on them.
    pub fn of(scn: &Scenario, raw: &[Raw]) -> Result<Self, EngineError> {
        let n_st = scn.stations.len();
        let mut mass_kg: Vec<f64> = scn.stations.iter().map(|s| s.total_mass_kg()).collect();
        // Cd A (m^2) likewise: B m of the station (with its tether) and of each payload it
        // carries.
        let mut cda_m2: Vec<f64> = (0..n_st)
            .map(|s| scn.station_ballistic_m2_kg(s) * scn.stations[s].total_mass_kg())
            .collect();
        let mut changes: Vec<(f64, usize, f64, f64)> = Vec::new();
        // Each payload's first event and last one (each payload's raw events are in time
        // order).
        let mut span: Vec<(f64, Option<(usize, f64)>)> =
            vec![(f64::INFINITY, None); scn.payloads.len()];
        for r in raw {
            let (first_s, last) = &mut span[r.payload];
            *first_s = first_s.min(r.time_s);
            *last = Some((r.station, r.time_s));
        }
        for (pi, p) in scn.payloads.iter().enumerate() {
            if p.orbit.is_some() {
                // Free at the start: no station carries it.
                continue;
            }
            let (first, last) = span[pi];
            let (last_at, last) = last.unwrap_or((p.at, p.board_s));
            if !(p.board_s >= 0.0) || !p.board_s.is_finite() || p.board_s > first {
                return Err(EngineError::BadReference(format!(
                    "payload {} must board before its first throw",
                    p.name
                )));
            }
            let cda = scn.payload_ballistic_m2_kg(pi) * p.mass_kg;
            if p.board_s > 0.0 {
                changes.push((p.board_s, p.at, p.mass_kg, cda));
            } else {
                mass_kg[p.at] += p.mass_kg;
                cda_m2[p.at] += cda;
            }
            if let Some(t) = p.leave_s {
                if !(t >= last) || !t.is_finite() {
                    return Err(EngineError::BadReference(format!(
                        "payload {} must leave after its last arrival",
                        p.name
                    )));
                }
                changes.push((t, last_at, -p.mass_kg, -cda));
            }
        }
        changes.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self {
            mass_kg,
            cda_m2,
            changes,
        })
    }
}
