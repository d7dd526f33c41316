//! Finite-burn restores: each burn of the apse-to-apse pair flown as thrust arcs along or
//! against the velocity, centred on successive passages of its apse as flown, their
//! lengths shot until the station is back on its reference orbit, and cut where the next
//! cycle's traffic begins (the thrust pauses for it).

use super::flight::{Flight, Pair, Params, Start, eccentricity, residual};
use super::maintain::{in_phase, mean_anomaly_rad, time_to_apse_s};
use super::restore::{Deviation, thruster_of};
use super::shooting::shoot;
use crate::astro::manoeuvre::{Apse, apse_transfers};
use crate::astro::thrust::{Direction, fly};
use crate::astro::{AstroError, State, Vec3, state_to_elements};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{OrbitSummary, RestoreArc};

/// A restore of less than this delta-v does nothing worth flying, km/s.
const NEGLIGIBLE_DV_KM_S: f64 = 1e-9;
/// Below this eccentricity the design orbit is treated as circular: the restore then aims
/// at the reference's radii along the burns' line, not at its apses.
const CIRCULAR_E: f64 = 1e-3;

/// A finite restore as planned and as flown within its window.
#[derive(Debug, Clone)]
pub(super) struct FiniteRestore {
    /// The arcs flown before the window closed, in time order.
    pub arcs: Vec<RestoreArc>,
    /// Whether the window closed before the last arc ended.
    pub paused: bool,
}

/// The most passages one burn of a restore may be split over.
pub const MAX_PASSAGES: usize = 500;

/// Plans the finite restore of `st.station` from `st.state` and flies it up to the
/// window's end; None when the station needs none.
pub(super) fn finite_restore(
    scn: &Scenario,
    st: &Start,
) -> Result<Option<FiniteRestore>, EngineError> {
    let name = &scn.stations[st.station].name;
    let err = |source| EngineError::Station {
        station: name.clone(),
        source,
    };
    // The shooting reads the reference many times over the restore: it is integrated once,
    // from the restore's start over its window and three orbits more.
    let mu = scn.settings.mu_km3_s2;
    let period_s = state_to_elements(&st.state, mu).map_err(err)?.period_s(mu);
    let dense = st
        .reference_grav
        .dense(
            &(st.reference_at)(st.t_s)?,
            st.t_s,
            st.window_end_s - st.t_s + 3.0 * period_s,
        )
        .map_err(err)?;
    let reference_at = |t: f64| match dense.at(t) {
        Some(r) => r.map_err(err),
        None => (st.reference_at)(t),
    };
    let st = &Start {
        reference_at: &reference_at,
        reference_grav: st.reference_grav,
        ..*st
    };
    match plan_pair(scn, st, &err)? {
        Some((pair, first_guess)) => shoot_rounds(scn, st, &pair, first_guess, &err).map(Some),
        None => Ok(None),
    }
}

/// The pair a restore flies (None when it needs none) and the first guesses of its
/// burns' lengths: the impulsive burns' thrusting times, s. A burn of more passages than
/// a restore may fly (a weak thruster's burn of millions of arcs, whose shooting would
/// never end) is refused before any is flown.
fn plan_pair(
    scn: &Scenario,
    st: &Start,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<Option<(Pair, [f64; 2])>, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let el0 = &scn.stations[st.station].elements;
    let dev = st.deviation;
    let (p, q) = (el0.rp_km() + dev.drp_km, el0.ra_km() + dev.dra_km);
    let plans =
        apse_transfers((p.min(q), p.max(q)), (el0.rp_km(), el0.ra_km()), 0.0, mu).map_err(err)?;
    let plan = plans[0];
    if plan.dv_km_s() < NEGLIGIBLE_DV_KM_S || dev.max_km() <= st.aim_km / 10.0 {
        return Ok(None);
    }
    let r1_opp = if plan.first == Apse::Periapsis {
        p.max(q)
    } else {
        p.min(q)
    };
    let dir = |up: bool| {
        if up {
            Direction::Prograde
        } else {
            Direction::Retrograde
        }
    };
    let thruster = thruster_of(scn, st.station);
    let period = |a_km: f64| std::f64::consts::TAU * (a_km.powi(3) / mu).sqrt();
    let period0 = period(0.5 * (p + q));
    // The first passage of the first burn's apse with room before it for a centred arc.
    let el = state_to_elements(&st.state, mu).map_err(err)?;
    let circular = el0.e < CIRCULAR_E;
    let mut first_centre_s = st.t_s
        + match circular.then(|| line_of_change(st, plan.first, mu)) {
            Some(Some(u)) => time_to_direction_s(&st.state, &el, &u, mu),
            _ => time_to_apse_s(&el, plan.first, mu),
        };
    let max_shift_s = period0 / 12.0;
    let (_, first_s) = super::restore::burn_cost(&thruster, st.mass_kg, plan.dv1_km_s);
    let first_arc_s = (1.1 * first_s).min(thruster.arc_share() * period0);
    if first_centre_s - max_shift_s - 0.5 * first_arc_s < st.t_s {
        first_centre_s += period0;
    }
    let at_centre = st
        .grav
        .propagate(&st.state, st.t_s, first_centre_s - st.t_s)
        .map_err(err)?;
    let pair = Pair {
        first_centre_s,
        u1: at_centre.r_km.normalize(),
        base: [dir(plan.r2_km > r1_opp), dir(plan.r_other_km > plan.r1_km)],
        max_arc_s: [
            thruster.arc_share() * period0,
            thruster.arc_share() * period(0.5 * (plan.r1_km + plan.r2_km)),
        ],
        max_shift_s,
        targets_km: [plan.r2_km, plan.r_other_km],
        circular,
        thruster,
    };
    // First guesses: the impulsive burns' thrusting times, signed by their direction.
    let mut mass_kg = st.mass_kg;
    let mut d = [0.0; 2];
    for (k, dv) in [plan.dv1_km_s, plan.dv2_km_s].into_iter().enumerate() {
        let (prop, time) = super::restore::burn_cost(&pair.thruster, mass_kg, dv);
        d[k] = time;
        mass_kg -= prop;
    }
    for (k, &burn_s) in d.iter().enumerate() {
        let passages = arcs_for(burn_s, pair.max_arc_s[k], 1.1);
        if passages > MAX_PASSAGES {
            return Err(EngineError::TooManyArcs {
                cycle: st.cycle + 1,
                station: scn.stations[st.station].name.clone(),
                passages,
                limit: MAX_PASSAGES,
                burn_s,
            });
        }
    }
    Ok(Some((pair, d)))
}

/// Rounds of shooting from the first guesses `d`, each with as many passages as the
/// lengths found need, until the arcs fit their passages; the restore flown.
fn shoot_rounds(
    scn: &Scenario,
    st: &Start,
    pair: &Pair,
    d: [f64; 2],
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<FiniteRestore, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let name = &scn.stations[st.station].name;
    let mut n = [0usize; 2];
    let mut worst_km = f64::INFINITY;
    let miss = |f: &Flight| -> Result<([f64; 3], Deviation), EngineError> {
        residual(st, pair, f, mu, err)
    };
    let mut x: Params = [d[0], d[1], 0.0, 0.0];
    for round in 0..4 {
        for k in 0..2 {
            // First from the impulsive guess with a margin; then as many passages as the
            // lengths the shooting found need.
            n[k] = if round == 0 {
                arcs_for(x[k], pair.max_arc_s[k], 1.1)
            } else {
                n[k].max(arcs_for(x[k], pair.max_arc_s[k], 1.02))
            };
        }
        let (best, flight, dev_end) = shoot(st, pair, x, n, &miss, err)?;
        x = best;
        worst_km = dev_end.max_km();
        let fits = (0..2).all(|k| n[k] == 0 || x[k].abs() / n[k] as f64 <= pair.max_arc_s[k]);
        if !fits {
            continue;
        }
        // A restore that outlasts its window is flown only to the window's end and
        // planned again after the next cycle: the best plan found serves until then.
        if dev_end.max_km() > st.aim_km && flight.end_s <= st.window_end_s {
            return Err(EngineError::RestoreMissed {
                cycle: st.cycle + 1,
                station: name.clone(),
                deviation_km: dev_end.max_km(),
                aim_km: st.aim_km,
            });
        }
        return flown(scn, st, flight, err);
    }
    Err(EngineError::RestoreMissed {
        cycle: st.cycle + 1,
        station: name.clone(),
        deviation_km: worst_km,
        aim_km: st.aim_km,
    })
}

/// Where a circular design's first burn goes: the station's periapsis relative to its
/// reference (opposite the eccentricity vector's change the restore must make), or its
/// apoapsis, in the station's plane; None when no change of shape is needed. Under
/// two-body gravity this is the station's own apse; under J2 it takes in the
/// reference's short-period eccentricity where the station is.
fn line_of_change(st: &Start, first: Apse, mu: f64) -> Option<Vec3> {
    let reference = in_phase(&st.state, st.t_s, st.reference_at).ok()?;
    let de = eccentricity(&reference, mu) - eccentricity(&st.state, mu);
    let h = st.state.r_km.cross(&st.state.v_km_s).normalize();
    let de = de - h * de.dot(&h);
    (de.norm() > 1e-12).then(|| match first {
        Apse::Periapsis => -de.normalize(),
        Apse::Apoapsis => de.normalize(),
    })
}

/// Time from `x` (elements `el`) until it passes the direction `u` of its plane, s.
fn time_to_direction_s(x: &State, el: &crate::astro::Elements, u: &Vec3, mu: f64) -> f64 {
    let h = x.r_km.cross(&x.v_km_s).normalize();
    let r = x.r_km.normalize();
    let ahead = r
        .cross(u)
        .dot(&h)
        .atan2(r.dot(u))
        .rem_euclid(std::f64::consts::TAU);
    let n = (mu / el.a_km.powi(3)).sqrt();
    (mean_anomaly_rad(el.e, el.nu_rad + ahead) - mean_anomaly_rad(el.e, el.nu_rad))
        .rem_euclid(std::f64::consts::TAU)
        / n
}

/// How many passages a burn of `d_s` needs when one arc may last `max_s`.
/// (`margin` above 1, so that the shooting's lengthening seldom needs another passage).
fn arcs_for(d_s: f64, max_s: f64, margin: f64) -> usize {
    if d_s.abs() < 1e-9 {
        0
    } else {
        ((margin * d_s.abs() / max_s).ceil() as usize).max(1)
    }
}

/// The arcs of `flight` that begin before the window closes, the last one cut there.
fn flown(
    scn: &Scenario,
    st: &Start,
    flight: Flight,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<FiniteRestore, EngineError> {
    let summary = |x: &State| -> Result<OrbitSummary, EngineError> {
        OrbitSummary::osculating(x, st.grav).map_err(err)
    };
    let thruster = thruster_of(scn, st.station);
    let mut arcs = Vec::with_capacity(flight.pieces.len());
    let mut paused = false;
    for p in &flight.pieces {
        if p.start_s >= st.window_end_s {
            paused = true;
            break;
        }
        let cut = p.start_s + p.duration_s > st.window_end_s;
        let dt = if cut {
            st.window_end_s - p.start_s
        } else {
            p.duration_s
        };
        let out = if cut {
            fly(st.grav, &p.start, p.mass_kg, p.start_s, dt, &p.law).map_err(err)?
        } else {
            crate::astro::thrust::Flown {
                state: p.end,
                mass_kg: p.end_mass_kg,
            }
        };
        let dv_km_s = if p.law.mdot_kg_s > 0.0 {
            p.law.thrust_n / p.law.mdot_kg_s * (p.mass_kg / out.mass_kg).ln() * 1e-3
        } else {
            p.law.thrust_n * dt / p.mass_kg * 1e-3
        };
        arcs.push(RestoreArc {
            station: st.station,
            cycle: st.cycle,
            burn: p.burn,
            passage: p.passage,
            start_s: p.start_s,
            end_s: p.start_s + dt,
            law: p.law,
            start: p.start,
            end: out.state,
            orbit_before: summary(&p.start)?,
            orbit_after: summary(&out.state)?,
            mass_before_kg: p.mass_kg,
            mass_after_kg: out.mass_kg,
            dv_km_s,
            energy_kwh: thruster
                .electrodynamic_power_w
                .map_or(0.0, |w| w * dt / 3.6e6),
            paused: cut,
        });
        if cut {
            paused = true;
            break;
        }
    }
    Ok(FiniteRestore { arcs, paused })
}
