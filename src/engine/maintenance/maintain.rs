//! Maintenance burns of a campaign: the apse-to-apse pair that restores a station in its
//! quiet window, aimed by two-body geometry and, under J2, corrected on its deviation from
//! the reference trajectory (compared where the reference is at the station's place).

use super::restore::{Deviation, burn_cost, deviation_of, thruster_of};
use crate::astro::manoeuvre::{Apse, apse_transfers};
use crate::astro::{AstroError, State, elements_to_state, state_to_elements};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::Burn;
use crate::engine::solution::OrbitSummary;

/// A burn of less than this does nothing worth recording, km/s.
const NEGLIGIBLE_DV_KM_S: f64 = 1e-12;

/// The two burns that restore station `s` from `state` at `t_s`, within its window that
/// ends at `end_s` (none when it is already on its orbit); None when they do not fit.
#[allow(clippy::too_many_arguments)]
pub(super) fn maintain(
    scn: &Scenario,
    s: usize,
    grav: &crate::astro::gravity::Gravity,
    state: &State,
    t_s: f64,
    end_s: f64,
    mass_kg: f64,
    dev: Deviation,
    plane_rad: f64,
    reference_at: &dyn Fn(f64) -> Result<State, EngineError>,
) -> Result<Option<Vec<Burn>>, EngineError> {
    let mu = scn.settings.mu_km3_s2;
    let err = |source| EngineError::Station {
        station: scn.stations[s].name.clone(),
        source,
    };
    // The transfers that restore it, cheapest first (as `report restore` has them).
    let el0 = &scn.stations[s].elements;
    let (p, q) = (el0.rp_km() + dev.drp_km, el0.ra_km() + dev.dra_km);
    let plans = apse_transfers(
        (p.min(q), p.max(q)),
        (el0.rp_km(), el0.ra_km()),
        plane_rad,
        mu,
    )
    .map_err(err)?;
    if plans[0].dv_km_s() < NEGLIGIBLE_DV_KM_S {
        return Ok(Some(Vec::new()));
    }
    // The first burn at the next passage of the chosen apse, the second half the transfer
    // orbit's period later: the cheapest transfer whose two burns fit the window.
    let el = state_to_elements(state, mu).map_err(err)?;
    let Some((plan, t1, t2)) = plans.into_iter().find_map(|plan| {
        let t1 = t_s + time_to_apse_s(&el, plan.first, mu);
        let t2 = t1 + plan.coast_s(mu);
        (t2 <= end_s).then_some((plan, t1, t2))
    }) else {
        return Ok(None);
    };
    let thruster = thruster_of(scn, s);
    let reference_plane = |t: f64| -> Result<crate::astro::Vec3, EngineError> {
        let r = reference_at(t)?;
        Ok(r.r_km.cross(&r.v_km_s))
    };
    let design_state = elements_to_state(&scn.stations[s].elements, mu).map_err(err)?;
    let design_energy = grav.energy_km2_s2(&design_state);
    let j2_offset = design_energy + mu / (2.0 * scn.stations[s].elements.a_km);
    // The pair with its targets moved by `adj`: the transfer's far apse by adj.0 km, the
    // final energy by adj.1 km^2/s^2 (both zero under two-body gravity, where the pair is
    // exact).
    let pair = |adj: (f64, f64)| -> Result<Vec<Burn>, EngineError> {
        let mut burns = Vec::with_capacity(2);
        let mut now = *state;
        let mut now_s = t_s;
        // The second burn starts lighter by the first one's propellant.
        let mut mass_kg = mass_kg;
        for (second, t, r_opp, at_larger) in [
            (false, t1, plan.r2_km, plan.r1_km >= plan.r2_km),
            (true, t2, plan.r_other_km, plan.r2_km > plan.r1_km),
        ] {
            let before = grav.propagate(&now, now_s, t - now_s).map_err(err)?;
            let plane = (at_larger && plane_rad > 0.0)
                .then(|| reference_plane(t))
                .transpose()?;
            // The speed from the energy the new orbit must have: the transfer orbit's
            // (apses r1 and r2), then the design orbit's. Under J2 both are shifted by the
            // J2 part of the design state's energy.
            let energy_km2_s2 = if second {
                design_energy + adj.1
            } else {
                let r2 = r_opp + reference_offset(&reference_at(t)?, scn, s, r_opp, mu) + adj.0;
                -mu / (before.r_km.norm() + r2) + j2_offset
            };
            let after = energy_burn(grav, &before, energy_km2_s2, plane).map_err(err)?;
            let dv = (after.v_km_s - before.v_km_s).norm();
            let (propellant_kg, burn_time_s) = burn_cost(&thruster, mass_kg, dv);
            let summary = |x: &State| -> Result<OrbitSummary, EngineError> {
                OrbitSummary::osculating(x, grav).map_err(err)
            };
            burns.push(Burn {
                time_s: t,
                station: s,
                cycle: 0,
                second,
                apse: plan.first,
                before,
                after,
                orbit_before: summary(&before)?,
                orbit_after: summary(&after)?,
                dv_km_s: dv,
                mass_kg,
                propellant_kg,
                burn_time_s,
                energy_kwh: thruster
                    .electrodynamic_power_w
                    .map_or(0.0, |w| w * burn_time_s / 3.6e6),
            });
            mass_kg -= propellant_kg;
            now = after;
            now_s = t;
        }
        Ok(burns)
    };
    let mut burns = pair((0.0, 0.0))?;
    if !grav.is_kepler() {
        let name = &scn.stations[s].name;
        burns = corrected(&pair, &burns, grav, (end_s, mu), reference_at, name)?;
    }
    Ok(Some(burns))
}

/// The propellant the restore `pair` of station `s` needs in cycle `cycle` (from 0), after
/// `spent_kg` burnt before: an error if its tank cannot give it, or if its burns would
/// thrust for longer than its quiet window of `window_s`.
pub(super) fn check_supply(
    scn: &Scenario,
    s: usize,
    cycle: usize,
    spent_kg: f64,
    pair: &[Burn],
    window_s: f64,
) -> Result<f64, EngineError> {
    let needed_kg: f64 = pair.iter().map(|b| b.propellant_kg).sum();
    check_tank(scn, s, cycle, spent_kg, needed_kg)?;
    // The burns are impulses at their apses, but their thruster must still deliver them
    // within the window.
    let burn_s: f64 = pair.iter().map(|b| b.burn_time_s).sum();
    if burn_s > window_s {
        return Err(EngineError::BurnTooLong {
            cycle: cycle + 1,
            station: scn.stations[s].name.clone(),
            burn_s,
            window_s,
        });
    }
    Ok(needed_kg)
}

/// An error if station `s`'s tank, `spent_kg` burnt before cycle `cycle` (from 0), cannot
/// give `needed_kg` more.
pub(super) fn check_tank(
    scn: &Scenario,
    s: usize,
    cycle: usize,
    spent_kg: f64,
    needed_kg: f64,
) -> Result<(), EngineError> {
    if let Some(tank_kg) = thruster_of(scn, s).propellant_kg
        && spent_kg + needed_kg > tank_kg
    {
        return Err(EngineError::RunsDry {
            cycle: cycle + 1,
            station: scn.stations[s].name.clone(),
            needed_kg,
            left_kg: tank_kg - spent_kg,
            tank_kg,
        });
    }
    Ok(())
}

/// The deviation of `now` (at `t_s`) from the reference trajectory, and the angle between
/// their planes. Under J2 the osculating apses of one orbit vary along it, so the station
/// is compared with the reference where the reference is at the station's place in its
/// orbit (three Newton steps on the time), not where it is at the same time.
pub(super) fn deviation_in_phase(
    now: &State,
    t_s: f64,
    reference_at: &dyn Fn(f64) -> Result<State, EngineError>,
    mu: f64,
    j2: bool,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<(Deviation, f64), EngineError> {
    let reference = if j2 {
        in_phase(now, t_s, reference_at)?
    } else {
        reference_at(t_s)?
    };
    deviation_of(now, &reference, mu).map_err(err)
}

/// The reference where `now` (at `t_s`) is in its orbit: three Newton steps on the time.
pub(super) fn in_phase(
    now: &State,
    t_s: f64,
    reference_at: &dyn Fn(f64) -> Result<State, EngineError>,
) -> Result<State, EngineError> {
    let mut t = t_s;
    let mut reference = reference_at(t)?;
    for _ in 0..3 {
        let h = reference.r_km.cross(&reference.v_km_s);
        let ahead = reference.r_km.cross(&now.r_km).dot(&h.normalize());
        let angle = ahead.atan2(reference.r_km.dot(&now.r_km));
        let rate = h.norm() / reference.r_km.norm_squared();
        t += angle / rate;
        reference = reference_at(t)?;
    }
    Ok(reference)
}

/// The deviation of a station restored by `burns` at `end_s`, as `rp - ra` of its
/// deviation (zero when both apses are where the reference's are, the energy being
/// exact), km.
fn restore_miss(
    burns: &[Burn],
    grav: &crate::astro::gravity::Gravity,
    (end_s, mu): (f64, f64),
    reference_at: &dyn Fn(f64) -> Result<State, EngineError>,
    name: &str,
) -> Result<f64, EngineError> {
    let Some(last) = burns.last() else {
        return Ok(0.0);
    };
    let station = |source| EngineError::Station {
        station: name.to_string(),
        source,
    };
    let at_end = grav
        .propagate(&last.after, last.time_s, end_s - last.time_s)
        .map_err(station)?;
    let (dev, _) = deviation_in_phase(&at_end, end_s, reference_at, mu, true, &station)?;
    Ok(dev.drp_km - dev.dra_km)
}

/// Under J2 an apse-to-apse pair aimed by two-body geometry leaves the orbit's shape a few
/// kilometres off the reference's: the transfer's far apse is corrected by secant steps
/// (the final energy stays exact) until the apses are within a metre of the reference's
/// or no step helps.
fn corrected(
    pair: &dyn Fn((f64, f64)) -> Result<Vec<Burn>, EngineError>,
    first: &[Burn],
    grav: &crate::astro::gravity::Gravity,
    window: (f64, f64),
    reference_at: &dyn Fn(f64) -> Result<State, EngineError>,
    name: &str,
) -> Result<Vec<Burn>, EngineError> {
    let miss = |b: &[Burn]| restore_miss(b, grav, window, reference_at, name);
    let f0 = miss(first)?;
    let mut best = (first.to_vec(), f0);
    let try_at = |x: f64, best: &mut (Vec<Burn>, f64)| -> Result<Option<f64>, EngineError> {
        let Ok(cand) = pair((x, 0.0)) else {
            return Ok(None);
        };
        let f = miss(&cand)?;
        if f.abs() < best.1.abs() {
            *best = (cand, f);
        }
        Ok(Some(f))
    };
    // Secant steps from the two-body aim, then, if they stall, a bracket of growing width
    // closed by regula falsi.
    let (mut x0, mut g0, mut x1) = (0.0, f0, 0.05);
    for _ in 0..12 {
        if best.1.abs() < 1e-3 {
            return Ok(best.0);
        }
        let Some(g1) = try_at(x1, &mut best)? else {
            break;
        };
        if g1 == g0 {
            break;
        }
        (x0, g0, x1) = (x1, g1, x1 - g1 * (x1 - x0) / (g1 - g0));
    }
    let mut bracket = None;
    for w in [0.5, 2.0, 8.0, 32.0] {
        for x in [-w, w] {
            if let Some(g) = try_at(x, &mut best)?
                && g.signum() != f0.signum()
            {
                bracket = Some(if x < 0.0 {
                    ((x, g), (0.0, f0))
                } else {
                    ((0.0, f0), (x, g))
                });
                break;
            }
        }
        if bracket.is_some() {
            break;
        }
    }
    if let Some(((mut a, mut fa), (mut b, mut fb))) = bracket {
        for _ in 0..40 {
            if best.1.abs() < 1e-3 {
                break;
            }
            let m = (a * fb - b * fa) / (fb - fa);
            let m = if m > a && m < b { m } else { 0.5 * (a + b) };
            let Some(fm) = try_at(m, &mut best)? else {
                break;
            };
            if fm.signum() == fa.signum() {
                (a, fa, fb) = (m, fm, 0.5 * fb);
            } else {
                (b, fb, fa) = (m, fm, 0.5 * fa);
            }
        }
    }
    Ok(best.0)
}

/// How far the reference trajectory's apse nearest `r_km` is from the design's, km
/// (zero under two-body gravity, where the reference is the design orbit).
fn reference_offset(reference: &State, scn: &Scenario, s: usize, r_km: f64, mu: f64) -> f64 {
    let el = &scn.stations[s].elements;
    let Ok(now) = state_to_elements(reference, mu) else {
        return 0.0;
    };
    if (r_km - el.rp_km()).abs() <= (r_km - el.ra_km()).abs() {
        now.rp_km() - el.rp_km()
    } else {
        now.ra_km() - el.ra_km()
    }
}

/// Time from the state with elements `el` to its next passage of `apse`, s.
pub(super) fn time_to_apse_s(el: &crate::astro::Elements, apse: Apse, mu: f64) -> f64 {
    let n = (mu / el.a_km.powi(3)).sqrt();
    let target = match apse {
        Apse::Periapsis => 0.0,
        Apse::Apoapsis => std::f64::consts::PI,
    };
    (target - mean_anomaly_rad(el.e, el.nu_rad)).rem_euclid(std::f64::consts::TAU) / n
}

/// The mean anomaly at the true anomaly `nu_rad` of an ellipse of eccentricity `e`.
pub(super) fn mean_anomaly_rad(e: f64, nu_rad: f64) -> f64 {
    let ecc = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (nu_rad / 2.0).tan()).atan();
    ecc - e * ecc.sin()
}

/// The state after a burn at `s` that leaves the velocity horizontal (so that the present
/// radius is an apse), in the plane normal to `plane` (the present one when None), with
/// the speed that gives the orbit the specific energy `energy_km2_s2` under `grav`.
fn energy_burn(
    grav: &crate::astro::gravity::Gravity,
    s: &State,
    energy_km2_s2: f64,
    plane: Option<crate::astro::Vec3>,
) -> Result<State, AstroError> {
    let at_rest = State {
        r_km: s.r_km,
        v_km_s: crate::astro::Vec3::zeros(),
    };
    let v2 = 2.0 * (energy_km2_s2 - grav.energy_km2_s2(&at_rest));
    if !(v2 > 0.0) {
        return Err(AstroError::InvalidInput(
            "a restore burn would need an orbit that does not reach this radius",
        ));
    }
    let h = plane.unwrap_or_else(|| s.r_km.cross(&s.v_km_s));
    let dir = h.cross(&s.r_km).normalize();
    Ok(State {
        r_km: s.r_km,
        v_km_s: dir * v2.sqrt(),
    })
}
