//! Finite-burn restores: each burn of the apse-to-apse pair flown as thrust arcs along or
//! against the velocity, centred on successive passages of its apse as flown, their
//! lengths shot until the station is back on its reference orbit, and cut where the next
//! cycle's traffic begins (the thrust pauses for it).

use super::error::EngineError;
use super::maintain::{in_phase, mean_anomaly_rad, time_to_apse_s};
use super::restore::{Deviation, deviation_of, thruster_of};
use super::scenario::{Scenario, Thruster};
use super::solution::{OrbitSummary, RestoreArc};
use crate::astro::gravity::Gravity;
use crate::astro::manoeuvre::{Apse, apse_transfers};
use crate::astro::thrust::{Direction, ThrustLaw, fly};
use crate::astro::{AstroError, State, Vec3, state_to_elements};

/// A restore of less than this delta-v does nothing worth flying, km/s.
const NEGLIGIBLE_DV_KM_S: f64 = 1e-9;
/// The shooting stops once the deviation is within this share of the aim.
const GOAL_SHARE: f64 = 1e-3;
/// Newton steps of the shooting on the two burns' lengths.
const MAX_SHOTS: usize = 24;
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

/// Where a station's restore starts and what bounds it.
pub(super) struct Start<'a> {
    /// The station.
    pub station: usize,
    /// The cycle, from 0.
    pub cycle: usize,
    /// Its dynamics (with its drag).
    pub grav: &'a Gravity,
    /// Its state after its last event of the cycle.
    pub state: State,
    /// The time of that state, s.
    pub t_s: f64,
    /// When the next cycle's traffic begins (the thrust pauses there), s.
    pub window_end_s: f64,
    /// Its mass, kg.
    pub mass_kg: f64,
    /// How far it is from its reference orbit.
    pub deviation: Deviation,
    /// Where the event-free trajectory is at a time.
    pub reference_at: &'a dyn Fn(f64) -> Result<State, EngineError>,
    /// The dynamics the event-free trajectory flies.
    pub reference_grav: &'a Gravity,
    /// The deviation it must end within, km.
    pub aim_km: f64,
}

/// One arc of a planned flight.
#[derive(Debug, Clone, Copy)]
struct Piece {
    burn: usize,
    passage: usize,
    start_s: f64,
    duration_s: f64,
    law: ThrustLaw,
    start: State,
    mass_kg: f64,
    end: State,
    end_mass_kg: f64,
}

/// A flight of the pair with given burn lengths.
struct Flight {
    pieces: Vec<Piece>,
    end: State,
    end_s: f64,
}

/// The plan a flight is built on: the impulsive pair and the thruster.
struct Pair {
    /// The first burn's first centre, s: a passage of its apse.
    first_centre_s: f64,
    /// The direction of the station there: the pair's line of apses.
    u1: Vec3,
    /// The directions of the two burns when their lengths are positive.
    base: [Direction; 2],
    /// The longest arc of each burn, s: its share of the orbit's period.
    max_arc_s: [f64; 2],
    /// The largest shift of an arc's centre from its apse, s.
    max_shift_s: f64,
    /// The radii the two burns put the opposite apses at (an elliptic design), km.
    targets_km: [f64; 2],
    /// Whether the design orbit is circular.
    circular: bool,
    thruster: Thruster,
}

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
        let (prop, time) = super::restore::burn_cost(&thruster, mass_kg, dv);
        d[k] = time;
        mass_kg -= prop;
    }
    // A burn of more passages than a restore may fly (a weak thruster's burn of millions
    // of arcs, whose shooting would never end) is refused before any is flown.
    for (k, &burn_s) in d.iter().enumerate() {
        let passages = arcs_for(burn_s, pair.max_arc_s[k], 1.1);
        if passages > MAX_PASSAGES {
            return Err(EngineError::TooManyArcs {
                cycle: st.cycle + 1,
                station: name.clone(),
                passages,
                limit: MAX_PASSAGES,
                burn_s,
            });
        }
    }
    let mut n = [0usize; 2];
    let mut worst_km = f64::INFINITY;
    let miss = |f: &Flight| -> Result<([f64; 3], Deviation), EngineError> {
        residual(st, &pair, f, mu, &err)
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
        let (best, flight, dev_end) = shoot(st, &pair, x, n, &miss, &err)?;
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
        return flown(scn, st, flight, &err).map(Some);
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

/// Gauss-Newton steps on the shooting's parameters (a difference Jacobian, then
/// Broyden's updates): the burns' lengths, and for a circular design also the shifts of
/// their centres; returns the best flight.
fn shoot(
    st: &Start,
    pair: &Pair,
    x0: Params,
    n: [usize; 2],
    miss: &Miss,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<(Params, Flight, Deviation), EngineError> {
    // A burn without passages has no length or centre to vary; under an elliptic design
    // the apse line is free and the centres stay on the apses.
    let free: Vec<usize> = (0..4)
        .filter(|&k| n[k % 2] > 0 && (k < 2 || pair.circular))
        .collect();
    let eval = |x: Params| -> Result<(Flight, [f64; 3], Deviation), EngineError> {
        let f = fly_pair(st, pair, x, n, err)?;
        let (r, dev) = miss(&f)?;
        Ok((f, r, dev))
    };
    let mut x = x0;
    let (flight, mut r, dev) = eval(x)?;
    let mut best = (x, flight, dev);
    let goal_km = st.aim_km * GOAL_SHARE;
    let norm = |r: &[f64; 3]| r.iter().map(|v| v * v).sum::<f64>();
    // The Jacobian d(residual)/d(parameter) by forward differences at `x`.
    let jacobian =
        |x: &Params, r: &[f64; 3]| -> Result<nalgebra::SMatrix<f64, 3, 4>, EngineError> {
            let mut jac = nalgebra::SMatrix::<f64, 3, 4>::zeros();
            for &k in &free {
                // At least a second, or a hundredth of the first guess when that is
                // shorter (a strong thruster's millisecond burn).
                let h = if k < 2 {
                    (1e-3 * x[k].abs()).max((1e-2 * x0[k].abs()).clamp(1e-9, 1.0))
                } else {
                    1.0
                };
                let mut xk = *x;
                xk[k] += h;
                let (_, rk, _) = eval(xk)?;
                for i in 0..3 {
                    jac[(i, k)] = (rk[i] - r[i]) / h;
                }
            }
            Ok(jac)
        };
    let mut jac = jacobian(&x, &r)?;
    let mut fresh = true;
    for _ in 0..MAX_SHOTS {
        if best.2.max_km() <= goal_km {
            break;
        }
        let jf = nalgebra::DMatrix::from_fn(3, free.len(), |i, j| jac[(i, free[j])]);
        let Ok(pinv) = jf.pseudo_inverse(1e-12) else {
            break;
        };
        let step = pinv * nalgebra::DVector::from_column_slice(&r);
        // The shifts stay near the apses, and a step that does not reduce the residual
        // is halved, three times at most.
        let mut accepted = None;
        let mut scale = 1.0;
        for _ in 0..4 {
            let mut next = x;
            for (j, &k) in free.iter().enumerate() {
                next[k] -= scale * step[j];
                if k >= 2 {
                    next[k] = next[k].clamp(-pair.max_shift_s, pair.max_shift_s);
                }
            }
            let (f2, r2, dev2) = eval(next)?;
            if norm(&r2) < norm(&r) {
                accepted = Some((next, f2, r2, dev2));
                break;
            }
            scale *= 0.5;
        }
        let Some((next, f2, r2, dev2)) = accepted else {
            // Broyden's Jacobian has gone stale: differences again, once.
            if fresh {
                break;
            }
            jac = jacobian(&x, &r)?;
            fresh = true;
            continue;
        };
        // Broyden: J += (dr - J dx) dx^T / |dx|^2.
        let dx: Vec<f64> = (0..4).map(|k| next[k] - x[k]).collect();
        let norm2: f64 = dx.iter().map(|v| v * v).sum();
        if norm2 > 0.0 {
            for i in 0..3 {
                let jdx: f64 = (0..4).map(|k| jac[(i, k)] * dx[k]).sum();
                let u = (r2[i] - r[i] - jdx) / norm2;
                for &k in &free {
                    jac[(i, k)] += u * dx[k];
                }
            }
        }
        fresh = false;
        (x, r) = (next, r2);
        if dev2.max_km() < best.2.max_km() {
            best = (next, f2, dev2);
        }
    }
    Ok(best)
}

/// A flight's residuals (km) and its deviation from the reference.
type Miss<'a> = dyn Fn(&Flight) -> Result<([f64; 3], Deviation), EngineError> + 'a;

/// The shooting's parameters: the two burns' lengths (signed: a negative length thrusts
/// the other way), s, and the shifts of their arcs' centres from the apses, s.
type Params = [f64; 4];

/// Flies the pair with parameters `x` over `n` passages a burn, each arc centred on its
/// apse as flown (shifted by the burn's shift): the first burn's first centre at the next
/// passage of its apse, each next one an osculating period after the last, the second
/// burn's first half a period after the first burn's last.
fn fly_pair(
    st: &Start,
    pair: &Pair,
    x: Params,
    n: [usize; 2],
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<Flight, EngineError> {
    let mu = st.grav.mu_km3_s2();
    let period = |x: &State| -> Result<f64, EngineError> {
        let el = state_to_elements(x, mu).map_err(err)?;
        Ok(el.period_s(mu))
    };
    let (mut s, mut t, mut m) = (st.state, st.t_s, st.mass_kg);
    let mut centre = pair.first_centre_s;
    let mut pieces = Vec::with_capacity(n[0] + n[1]);
    let mut last_centre = centre;
    for b in 0..2 {
        if n[b] == 0 {
            continue;
        }
        let len = x[b].abs() / n[b] as f64;
        let direction = match (x[b] >= 0.0, pair.base[b]) {
            (true, d) => d,
            (false, Direction::Prograde) => Direction::Retrograde,
            (false, Direction::Retrograde) => Direction::Prograde,
        };
        let law = ThrustLaw {
            thrust_n: pair.thruster.thrust_n,
            mdot_kg_s: pair.thruster.mdot_kg_s(),
            direction,
        };
        if b == 1 {
            centre = last_centre + 0.5 * period(&s)?;
        }
        for k in 0..n[b] {
            // An arc that would begin before the last one ended begins when it ends.
            let start_s = (centre + x[2 + b] - 0.5 * len).max(t);
            s = st.grav.propagate(&s, t, start_s - t).map_err(err)?;
            t = start_s;
            let out = fly(st.grav, &s, m, t, len, &law).map_err(err)?;
            pieces.push(Piece {
                burn: b + 1,
                passage: k + 1,
                start_s,
                duration_s: len,
                law,
                start: s,
                mass_kg: m,
                end: out.state,
                end_mass_kg: out.mass_kg,
            });
            (s, m) = (out.state, out.mass_kg);
            t += len;
            last_centre = centre;
            centre += period(&s)?;
        }
    }
    Ok(Flight {
        pieces,
        end: s,
        end_s: t,
    })
}

/// The radius of the osculating orbit of `x` in the direction `u`, km.
fn radius_along_km(x: &State, u: &Vec3, mu: f64) -> f64 {
    let h = x.r_km.cross(&x.v_km_s);
    h.norm_squared() / mu / (1.0 + eccentricity(x, mu).dot(u))
}

/// The eccentricity vector of `x`.
fn eccentricity(x: &State, mu: f64) -> Vec3 {
    let h = x.r_km.cross(&x.v_km_s);
    x.v_km_s.cross(&h) / mu - x.r_km.normalize()
}

/// The residuals of a flight, km, and its deviation from the reference. A circular
/// design: the differences of a and of the eccentricity vector (times a, along and across
/// the pair's line) from the reference where the station is in its orbit. An elliptic
/// one, whose apse line is free: the end orbit's radii opposite and along the first
/// burn's line against the design's apses.
fn residual(
    st: &Start,
    pair: &Pair,
    f: &Flight,
    mu: f64,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<([f64; 3], Deviation), EngineError> {
    // The reference the deviation is measured against (where the station is in its orbit
    // unless the orbits are Kepler's), read once for both.
    let reference = if st.grav.is_kepler() {
        (st.reference_at)(f.end_s)?
    } else {
        in_phase(&f.end, f.end_s, st.reference_at)?
    };
    let (dev, _) = deviation_of(&f.end, &reference, mu).map_err(err)?;
    if !pair.circular {
        let along = |u: &Vec3| radius_along_km(&f.end, u, mu);
        return Ok((
            [
                along(&-pair.u1) - pair.targets_km[0],
                along(&pair.u1) - pair.targets_km[1],
                0.0,
            ],
            dev,
        ));
    }
    let (a, a_ref) = (
        state_to_elements(&f.end, mu).map_err(err)?.a_km,
        state_to_elements(&reference, mu).map_err(err)?.a_km,
    );
    let de = (eccentricity(&f.end, mu) - eccentricity(&reference, mu)) * a_ref;
    let across = f.end.r_km.cross(&f.end.v_km_s).normalize().cross(&pair.u1);
    Ok(([a - a_ref, de.dot(&pair.u1), de.dot(&across)], dev))
}

/// The arcs of `flight` that begin before the window closes, the last one cut there.
fn flown(
    scn: &Scenario,
    st: &Start,
    flight: Flight,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<FiniteRestore, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let summary = |x: &State| -> Result<OrbitSummary, EngineError> {
        let el = state_to_elements(x, mu).map_err(err)?;
        let mut o = OrbitSummary::of(&el, mu);
        o.xi_km2_s2 = st.grav.energy_km2_s2(x);
        Ok(o)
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
            energy_kwh: thruster.tether_power_w.map_or(0.0, |w| w * dt / 3.6e6),
            paused: cut,
        });
        if cut {
            paused = true;
            break;
        }
    }
    Ok(FiniteRestore { arcs, paused })
}
