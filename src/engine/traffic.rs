//! The traffic generators of thesis chapter 6: a two-way traffic of payloads through a
//! chain of stations, every hop estimated (Hohmann, or thrown at a prescribed v_rel).

use super::error::EngineError;
use super::estimate::{InitialNetwork, NetworkView, estimate_hop_in, hop_angle_rad};
use super::scenario::{Operation, PayloadSpec, Scenario, Timing};
use crate::astro::AstroError;
use serde::{Deserialize, Serialize};

/// The wait and first-guess tof of a hop thrown at `vrel_km_s`: the tangential throw
/// between the two stations' radii, phased so that the target is where it arrives.
#[allow(clippy::too_many_arguments)]
fn vrel_hop(
    scn: &Scenario,
    view: &dyn NetworkView,
    from: usize,
    to: usize,
    t_now_s: f64,
    vrel_km_s: f64,
    payload: &str,
    op: usize,
) -> Result<Result<(f64, f64), AstroError>, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let phases = view
        .phase_and_a(from, t_now_s)
        .and_then(|f| view.phase_and_a(to, t_now_s).map(|t| (f, t)));
    let ((th_from, a_from, n_from), (th_to, a_to, n_to)) = match phases {
        Ok(v) => v,
        Err(e) => return Ok(Err(e)),
    };
    let Some((tof_s, angle_rad)) = crate::astro::tangential_transfer(a_from, a_to, vrel_km_s, mu)
    else {
        return Err(EngineError::TrafficVrel {
            payload: payload.to_string(),
            op,
            from: scn.stations[from].name.clone(),
            to: scn.stations[to].name.clone(),
            vrel_km_s,
            min_km_s: crate::astro::hohmann_departure_dv_km_s(a_from, a_to, mu).abs(),
            max_km_s: if a_to < a_from {
                (mu / a_from).sqrt()
            } else {
                f64::INFINITY
            },
        });
    };
    Ok(
        crate::astro::phasing_wait_for_angle_s(th_from, n_from, th_to, n_to, tof_s, angle_rad)
            .map(|w| (w, tof_s)),
    )
}

/// How payloads in the same direction share the network (thesis 6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrafficMode {
    /// The next payload leaves once the previous one reached the far end.
    Staggered,
    /// The next payload leaves once the previous one reached the second station.
    Simultaneous,
    /// No chain: a campaign's cycles fly the mission's own payloads
    /// (`maintenance::campaign::CycleTraffic::Repeat`).
    Repeat,
}

/// A two-way traffic of payloads through the chain of stations between two ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrafficSpec {
    /// Staggered or simultaneous.
    pub mode: TrafficMode,
    /// Payloads raised from `from` to `to`.
    pub raise: usize,
    /// Payloads lowered from `to` back to `from`.
    pub descend: usize,
    /// Mass of each payload, kg.
    pub mass_kg: f64,
    /// One end of the chain (where raised payloads start).
    pub from: usize,
    /// The other end (where lowered payloads start).
    pub to: usize,
    /// Name prefix of raised payloads (numbered from 1).
    pub raise_prefix: String,
    /// Name prefix of lowered payloads.
    pub descend_prefix: String,
    /// Stations between the ends, in order from `from`; None: [`chain`] decides.
    #[serde(default)]
    pub via: Option<Vec<usize>>,
    /// Every throw at this v_rel, km/s (a launcher's capability): each hop's tof is the
    /// tangential throw's, phased for it, then solved exactly (None: Hohmann hops).
    #[serde(default)]
    pub vrel_km_s: Option<f64>,
}

/// The chain of stations from `from` to `to`: every station whose initial semi-major
/// axis lies between the two ends, ordered from `from` toward `to`.
pub fn chain(scn: &Scenario, from: usize, to: usize) -> Vec<usize> {
    let a = |s: usize| scn.stations[s].elements.a_km;
    let (lo, hi) = (a(from).min(a(to)), a(from).max(a(to)));
    let mut ids: Vec<usize> = (0..scn.stations.len())
        .filter(|&s| a(s) >= lo && a(s) <= hi)
        .collect();
    ids.sort_by(|&x, &y| a(x).total_cmp(&a(y)));
    if a(from) > a(to) {
        ids.reverse();
    }
    ids
}

/// Payloads for `spec`, every hop Hohmann-estimated with all waits and tofs resolved:
/// raised payloads first, then lowered ones, each queue starting at t = 0.
pub fn generate_traffic(
    scn: &Scenario,
    spec: &TrafficSpec,
) -> Result<Vec<PayloadSpec>, EngineError> {
    generate_traffic_in(scn, &InitialNetwork(scn), spec)
}

/// [`generate_traffic`] against any view of the network.
pub fn generate_traffic_in(
    scn: &Scenario,
    view: &dyn NetworkView,
    spec: &TrafficSpec,
) -> Result<Vec<PayloadSpec>, EngineError> {
    let n = scn.stations.len();
    if spec.mode == TrafficMode::Repeat {
        return Err(EngineError::BadReference(
            "a repeat traffic flies the mission's own payloads: it generates none".into(),
        ));
    }
    if spec.from >= n || spec.to >= n {
        return Err(EngineError::BadReference(
            "traffic end station does not exist".into(),
        ));
    }
    if spec.from == spec.to {
        return Err(EngineError::BadReference(
            "traffic needs two different end stations".into(),
        ));
    }
    let up = match &spec.via {
        Some(via) => {
            if via
                .iter()
                .any(|&s| s >= n || s == spec.from || s == spec.to)
            {
                return Err(EngineError::BadReference(
                    "traffic `via` must name existing stations other than the two ends".into(),
                ));
            }
            std::iter::once(spec.from)
                .chain(via.iter().copied())
                .chain(std::iter::once(spec.to))
                .collect()
        }
        None => chain(scn, spec.from, spec.to),
    };
    let down: Vec<usize> = up.iter().rev().copied().collect();
    let angle_rad = hop_angle_rad(scn);
    let mut out = Vec::new();
    for (route, count, prefix) in [
        (&up, spec.raise, &spec.raise_prefix),
        (&down, spec.descend, &spec.descend_prefix),
    ] {
        let mut release_s = 0.0;
        for k in 0..count {
            let name = format!("{prefix}{}", k + 1);
            let mut ops = Vec::new();
            let mut t_s = release_s;
            let mut since_attach_s = release_s;
            let mut second_arrival_s = release_s;
            for (hop, pair) in route.windows(2).enumerate() {
                let estimated = match spec.vrel_km_s {
                    None => estimate_hop_in(
                        view,
                        scn.settings.mu_km3_s2,
                        angle_rad,
                        pair[0],
                        pair[1],
                        t_s,
                        Timing::Hohmann,
                        Timing::Hohmann,
                    ),
                    Some(v) => vrel_hop(scn, view, pair[0], pair[1], t_s, v, &name, hop + 1)?,
                };
                let (wait_s, tof_s) = estimated.map_err(|source| EngineError::Estimate {
                    payload: name.clone(),
                    index: None,
                    op: hop + 1,
                    source,
                })?;
                let mut op = Operation::new(
                    pair[1],
                    Timing::Seconds(since_attach_s + wait_s),
                    Timing::Seconds(tof_s),
                );
                op.vrel_km_s = spec.vrel_km_s;
                // Estimated, so free to close at tethers' tips.
                op.hop = super::hop::new_hop(scn, (pair[0], pair[1]), (true, true));
                ops.push(op);
                t_s += wait_s + tof_s;
                since_attach_s = 0.0;
                if hop == 0 {
                    second_arrival_s = t_s;
                }
            }
            release_s = match spec.mode {
                TrafficMode::Staggered => t_s,
                TrafficMode::Simultaneous | TrafficMode::Repeat => second_arrival_s,
            };
            out.push(PayloadSpec {
                name,
                mass_kg: spec.mass_kg,
                at: route[0],
                ops,
                board_s: 0.0,
                leave_s: None,
                ballistic_m2_kg: None,
                orbit: None,
            });
        }
    }
    Ok(out)
}
