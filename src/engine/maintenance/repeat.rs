//! A repeated mission's cycle: the mission's own payloads flown again, each free one
//! launched to arrive at its first catch as it does in the plan.

use crate::astro::tether::Pointing;
use crate::astro::{State, Vec3, state_to_elements};

use crate::engine::error::EngineError;
use crate::engine::estimate::estimate;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};
use crate::engine::solve::{solve_tips, solve_tips_unchecked};
use nalgebra::Matrix3;

/// A free payload's arrival at its first catch: where it is and how fast it moves
/// relative to the tip, in the catcher's orbital frame (radial, along-track, normal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Arrival {
    /// The payload.
    payload: usize,
    /// Its position less the tip's, km (R, S, W).
    offset_km: Vec3,
    /// Its velocity less the tip's, km/s (R, S, W).
    closing_km_s: Vec3,
}

/// The free payloads' arrivals in a solved mission (the plan's).
pub(super) fn arrivals(scn: &Scenario, sol: &Solution) -> Vec<Arrival> {
    free(scn)
        .filter_map(|p| {
            let (tip, payload, rot) = at_first_catch(scn, sol, p)?;
            Some(Arrival {
                payload: p,
                offset_km: rot * (payload.r_km - tip.r_km),
                closing_km_s: rot * (payload.v_km_s - tip.v_km_s),
            })
        })
        .collect()
}

/// The free payloads of `scn`.
fn free(scn: &Scenario) -> impl Iterator<Item = usize> + '_ {
    (0..scn.payloads.len()).filter(|&p| scn.payloads[p].orbit.is_some())
}

/// Payload `p`'s first catch in `sol`: the tip's state just before it, the payload's, and
/// the rotation into the catcher's orbital frame then (None: it is never caught at a tip).
fn at_first_catch(
    scn: &Scenario,
    sol: &Solution,
    p: usize,
) -> Option<(State, State, Matrix3<f64>)> {
    let r: &EventRecord = sol.events.iter().find(|r| r.event.payload == p)?;
    let t = r.tether?;
    let spec = &scn.stations[r.event.station];
    let prograde = spec.tether.as_ref().is_none_or(|t| t.prograde);
    let centre = r.station_before;
    let arm = crate::engine::hop::arm_of(spec, r.event.station_mass_before_kg, t.spin_minus_rad_s)?;
    let pointing = Pointing::at_phase(&centre, t.phase_deg.to_radians(), prograde);
    let tip = arm.tip(&centre, &pointing);
    let payload = State {
        r_km: t.payload_r_km,
        v_km_s: t.payload_v_km_s,
    };
    Some((tip, payload, orbital_frame(&centre)))
}

/// The rotation from inertial axes into the radial, along-track and normal axes of
/// `centre`'s orbit.
fn orbital_frame(centre: &State) -> Matrix3<f64> {
    let r = centre.r_km.normalize();
    let w = centre.r_km.cross(&centre.v_km_s).normalize();
    let s = w.cross(&r);
    Matrix3::from_rows(&[r.transpose(), s.transpose(), w.transpose()])
}

/// A payload mass that hardly moves its catcher. The first solve of a cycle finds where
/// each tip is at a free payload's first catch, which no later event changes, with the
/// payload this light and its plan cut after that catch: however far off it arrives, what
/// its catch does to the tether is then too small to fail the rest of the solve.
const PROBE_FRACTION: f64 = 1e-6;

/// Cycle `sub` (the network as the cycle starts, the plan's payloads) estimated and
/// solved, each free payload launched onto the orbit that brings it to its first catch as
/// `arrivals` say: the cycle's scenario with its tip times, and its solution.
pub(super) fn solve_cycle(
    sub: Scenario,
    arrivals: &[Arrival],
) -> Result<(Scenario, Solution), EngineError> {
    let mut est = estimate(&sub)?;
    if !arrivals.is_empty() {
        let mut probe = est.clone();
        for a in arrivals {
            let p = &mut probe.payloads[a.payload];
            p.mass_kg *= PROBE_FRACTION;
            p.ops.truncate(1);
        }
        let (probe, first) = solve_tips_unchecked(probe)?;
        for a in arrivals {
            let p = &est.payloads[a.payload];
            let Some((tip, _, rot)) = at_first_catch(&probe, &first, a.payload) else {
                continue;
            };
            let at = State {
                r_km: tip.r_km + rot.transpose() * a.offset_km,
                v_km_s: tip.v_km_s + rot.transpose() * a.closing_km_s,
            };
            let t_catch_s = first
                .events
                .iter()
                .find(|r| r.event.payload == a.payload)
                .map_or(0.0, |r| r.event.time_s);
            let grav = est
                .settings
                .dynamics()
                .with_ballistic(est.payload_ballistic_m2_kg(a.payload));
            let err = |source| EngineError::Station {
                station: format!("{}'s orbit (payload)", p.name),
                source,
            };
            let start = grav.propagate(&at, t_catch_s, -t_catch_s).map_err(err)?;
            let el = state_to_elements(&start, est.settings.mu_km3_s2).map_err(err)?;
            est.payloads[a.payload].orbit = Some(el);
        }
    }
    solve_tips(est)
}
