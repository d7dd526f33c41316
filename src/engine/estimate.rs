//! The Hohmann estimator of thesis 4.2: each hop's wait and tof from the stations' phases.
//!
//! Estimates use the stations' initial (unperturbed) orbits, as the thesis did for its
//! optimization bounds: the phase of a station at time t is the true longitude of its
//! initial orbit propagated to t.

use super::error::EngineError;
use super::scenario::{Scenario, Timing};
use crate::astro::gravity::Gravity;
use crate::astro::j2::secular_rates_rad_s;
use crate::astro::{
    self, AstroError, elements_to_state, hohmann_tof_s, mean_motion_rad_s,
    phasing_wait_for_angle_s, state_to_elements, tangential_tof_for_angle_s,
};
use std::f64::consts::PI;

/// The angle an estimated hop turns where the forces lift stations out of their planes
/// (odd zonal terms, the Moon, the Sun), deg: short of the Hohmann half revolution, whose
/// plane the two end points do not fix (a target 27 m out of it took 11 m/s across it,
/// and a shot in the plane missed by 27 m). The throw is still along the motion, a
/// little faster than Hohmann's. On the section 6.4 base case under J2, Moon and Sun,
/// and under zonal 3 to 8 with them, 179 deg catches every payload within the 1 mm
/// tolerance (0.7 mm at most), with throws at most 1.5 m/s across their planes and an
/// energy cost 0.7 % below the Hohmann estimate's; 178 deg costs 0.8 % more, 175 deg
/// 25 % more, 170 deg twice as much.
pub const OFF_PLANE_HOP_ANGLE_DEG: f64 = 179.0;

/// The angle an estimated (Hohmann) hop turns under the scenario's forces, rad: pi, or
/// [`OFF_PLANE_HOP_ANGLE_DEG`] where they lift stations out of their planes.
pub fn hop_angle_rad(scn: &Scenario) -> f64 {
    match scn.settings.dynamics() {
        Gravity::Model(m) if m.degree >= 3 || m.moon || m.sun => {
            OFF_PLANE_HOP_ANGLE_DEG.to_radians()
        }
        _ => PI,
    }
}

/// The mean rate of the true longitude of an orbit, rad/s: the mean motion, plus under J2
/// the first-order secular drift of the node, the periapsis and the mean anomaly.
pub fn longitude_rate_rad_s(scn: &Scenario, a_km: f64, e: f64, i_rad: f64) -> f64 {
    let mu = scn.settings.mu_km3_s2;
    match scn.settings.dynamics().j2_part() {
        None => mean_motion_rad_s(a_km, mu),
        Some(f) => {
            let (raan, argp, mean) = secular_rates_rad_s(&f, a_km, e, i_rad);
            raan + argp + mean
        }
    }
}

/// The phase (true longitude) of station `s` on its initial orbit at time `t_s` (under
/// J2, with the secular drift of its longitude added).
pub fn station_phase_rad(scn: &Scenario, s: usize, t_s: f64) -> Result<f64, AstroError> {
    let mu = scn.settings.mu_km3_s2;
    let el = &scn.stations[s].elements;
    let n = mean_motion_rad_s(el.a_km, mu);
    let drift = (longitude_rate_rad_s(scn, el.a_km, el.e, el.i_rad) - n) * t_s;
    if el.e == 0.0 {
        return Ok(el.true_longitude_rad() + n * t_s + drift);
    }
    let state = astro::propagate(&elements_to_state(el, mu)?, t_s, mu)?;
    Ok(state_to_elements(&state, mu)?.true_longitude_rad() + drift)
}

/// What the estimator knows of a station at a time: its phase (true longitude, rad), the
/// semi-major axis (km) that sets its transfer time, and the rate of its phase (rad/s).
pub trait NetworkView {
    /// Phase, semi-major axis and phase rate of `station` at `t_s`.
    fn phase_and_a(&self, station: usize, t_s: f64) -> Result<(f64, f64, f64), AstroError>;
}

/// The stations' initial orbits, unperturbed by any event.
pub struct InitialNetwork<'a>(pub &'a Scenario);

impl NetworkView for InitialNetwork<'_> {
    fn phase_and_a(&self, station: usize, t_s: f64) -> Result<(f64, f64, f64), AstroError> {
        let el = &self.0.stations[station].elements;
        Ok((
            station_phase_rad(self.0, station, t_s)?,
            el.a_km,
            longitude_rate_rad_s(self.0, el.a_km, el.e, el.i_rad),
        ))
    }
}

/// Estimates one hop from `from` to `to` starting at `t_now_s`: the tof of the Hohmann
/// half-ellipse and the smallest phasing wait, for whichever of the two is not given.
pub fn estimate_hop(
    scn: &Scenario,
    from: usize,
    to: usize,
    t_now_s: f64,
    wait: Timing,
    tof: Timing,
) -> Result<(f64, f64), AstroError> {
    estimate_hop_in(
        &InitialNetwork(scn),
        scn.settings.mu_km3_s2,
        hop_angle_rad(scn),
        from,
        to,
        t_now_s,
        wait,
        tof,
    )
}

/// [`estimate_hop`] against any view of the network; an estimated tof turns `angle_rad`
/// ([`hop_angle_rad`]: the Hohmann half revolution, or a throw along the motion that
/// turns less).
#[allow(clippy::too_many_arguments)]
pub fn estimate_hop_in(
    view: &dyn NetworkView,
    mu: f64,
    angle_rad: f64,
    from: usize,
    to: usize,
    t_now_s: f64,
    wait: Timing,
    tof: Timing,
) -> Result<(f64, f64), AstroError> {
    let (th_from, a_from, n_from) = view.phase_and_a(from, t_now_s)?;
    let (th_to, a_to, n_to) = view.phase_and_a(to, t_now_s)?;
    let (tof_s, angle) = match tof {
        Timing::Seconds(s) | Timing::At(s) => (s, PI),
        Timing::Hohmann if angle_rad < PI => (
            tangential_tof_for_angle_s(a_from, a_to, angle_rad, mu).ok_or(
                AstroError::InvalidInput("no throw along the motion turns the hop's angle"),
            )?,
            angle_rad,
        ),
        Timing::Hohmann => (hohmann_tof_s(a_from, a_to, mu), PI),
    };
    let wait_s = match wait {
        Timing::Seconds(s) => s,
        // An absolute time: the wait ends then (`estimate` refuses one already past).
        Timing::At(s) => s - t_now_s,
        Timing::Hohmann => phasing_wait_for_angle_s(th_from, n_from, th_to, n_to, tof_s, angle)?,
    };
    Ok((wait_s, tof_s))
}

fn check_refs(scn: &Scenario) -> Result<(), EngineError> {
    let n = scn.stations.len();
    for p in &scn.payloads {
        if p.at >= n
            || p.ops
                .iter()
                .any(|o| o.target >= n || o.from.is_some_and(|f| f >= n))
        {
            return Err(EngineError::BadReference(format!(
                "payload {} refers to a station that does not exist",
                p.name
            )));
        }
    }
    Ok(())
}

/// A copy of `scn` in which every estimated wait and tof is replaced by its value,
/// applied per payload in sequence from the stations' phases at the payload's current time.
pub fn estimate(scn: &Scenario) -> Result<Scenario, EngineError> {
    check_refs(scn)?;
    let mut out = scn.clone();
    for (pi, p) in out.payloads.iter_mut().enumerate() {
        // Catches and tosses at tips are timed by their tethers' passages (`tip`).
        if p.at_tips() {
            continue;
        }
        let mut at = p.at;
        let mut t_s = 0.0;
        // After a prescribed-v_rel throw the arrival is only a first guess: an absolute time
        // is checked against it once its tof is solved (`vrel::resolve_vrel`).
        let mut guessed = false;
        for (k, op) in p.ops.iter_mut().enumerate() {
            if let Timing::At(at_s) = op.wait
                && at_s < t_s
            {
                if !guessed {
                    return Err(EngineError::AtPassed {
                        payload: p.name.clone(),
                        index: Some(pi),
                        op: k + 1,
                        at_s,
                        arrival_s: t_s,
                    });
                }
                op.wait = Timing::Seconds(0.0);
            }
            let (wait_s, tof_s) =
                estimate_hop(scn, at, op.target, t_s, op.wait, op.tof).map_err(|source| {
                    EngineError::Estimate {
                        payload: p.name.clone(),
                        index: Some(pi),
                        op: k + 1,
                        source,
                    }
                })?;
            if let Timing::At(at_s) = scn.payloads[pi].ops[k].wait {
                op.at_s = Some(at_s);
            }
            op.wait = Timing::Seconds(wait_s);
            op.tof = Timing::Seconds(tof_s);
            guessed |= op.vrel_km_s.is_some();
            t_s += wait_s + tof_s;
            at = op.target;
        }
    }
    super::hop::mark_hops(scn, &mut out);
    super::hop::auto_spins(&mut out)?;
    Ok(out)
}
