//! Which throws are aimed tip to tip (hops), the phases and spins they are first guessed
//! at, and a tether's arm at an event: the plan of a tether network, before the solver
//! closes it (`solve::hops`).

use super::error::EngineError;
use super::scenario::{Scenario, StationSpec, Timing};
use super::tether::{Hop, Spin};
use crate::astro::tether::Arm;
use std::f64::consts::PI;

/// Marks every operation of `out` thrown from or to a tether's tip (`written` is the same
/// scenario before its waits and tofs were estimated, to tell which were written):
/// its phases start at the swing that throws along the motion (the top of a prograde
/// spin, when raising) and catches against it.
pub fn mark_hops(written: &Scenario, out: &mut Scenario) {
    let mut marks = Vec::new();
    for (pi, p) in out.payloads.iter().enumerate() {
        if p.at_tips() {
            continue;
        }
        let mut at = p.at;
        for (k, op) in p.ops.iter().enumerate() {
            let (from, to) = (at, op.target);
            at = op.target;
            let w = &written.payloads[pi].ops[k];
            let free = (w.wait == Timing::Hohmann, w.tof == Timing::Hohmann);
            if op.hop.is_none()
                && let Some(hop) = new_hop(out, (from, to), free)
            {
                marks.push((pi, k, hop));
            }
        }
    }
    for (pi, k, hop) in marks {
        out.payloads[pi].ops[k].hop = Some(hop);
    }
}

/// The hop of a throw from station `from` to `to`, if either is a tether, with its wait
/// and tof free or not (`free`): its phases at the swing that throws along the motion
/// (the top of a prograde spin, when raising) and catches against it.
pub fn new_hop(scn: &Scenario, (from, to): (usize, usize), free: (bool, bool)) -> Option<Hop> {
    let tethered = |s: usize| scn.stations[s].tether.as_ref().map(|t| t.prograde);
    if tethered(from).is_none() && tethered(to).is_none() {
        return None;
    }
    let raising = scn.stations[to].elements.a_km >= scn.stations[from].elements.a_km;
    // The top of a prograde swing moves ahead of the centre of mass.
    let ahead = |prograde: bool| if prograde { 0.0 } else { PI };
    let behind = |prograde: bool| if prograde { PI } else { 0.0 };
    Some(Hop {
        release_rad: tethered(from).map(|pg| if raising { ahead(pg) } else { behind(pg) }),
        catch_rad: tethered(to).map(|pg| if raising { behind(pg) } else { ahead(pg) }),
        free_wait: free.0,
        free_tof: free.1,
    })
}

/// The arm of tether station `spec` weighing `mass_kg` in all, spinning at `spin_rad_s`.
pub fn arm_of(spec: &StationSpec, mass_kg: f64, spin_rad_s: f64) -> Option<Arm> {
    let t = spec.tether.as_ref()?;
    Some(Arm {
        make: t.make,
        root_kg: spec.mass_kg,
        held_kg: (mass_kg - spec.total_mass_kg()).max(0.0),
        spin_rad_s,
    })
}

/// Gives every tether with `spin: auto` the tip speed of its first hop, estimated: the
/// Hohmann transfer's v_rel between the ends' tip radii, at this tether's tip. A tether
/// with `spin: auto` and no hop is an error.
pub fn auto_spins(scn: &mut Scenario) -> Result<(), EngineError> {
    for s in 0..scn.stations.len() {
        let spec = &scn.stations[s];
        if !spec.tether.as_ref().is_some_and(|t| t.spin == Spin::Auto) {
            continue;
        }
        // The first hop at this station: (time, other end, thrown from here).
        let mut first: Option<(f64, usize, bool)> = None;
        for p in &scn.payloads {
            let (mut at, mut t_s) = (p.at, 0.0);
            for op in &p.ops {
                let wait = op.wait.seconds().unwrap_or(0.0);
                let tof = op.tof.seconds().unwrap_or(0.0);
                let ends = op.hop.map(|_| (at, op.target));
                if let Some((from, to)) = ends {
                    let cand = if from == s {
                        Some((t_s + wait, to, true))
                    } else if to == s {
                        Some((t_s + wait + tof, from, false))
                    } else {
                        None
                    };
                    if let Some(c) = cand
                        && first.is_none_or(|f| c.0 < f.0)
                    {
                        first = Some(c);
                    }
                }
                t_s += wait + tof;
                at = op.target;
            }
        }
        let Some((_, other, throws)) = first else {
            return Err(EngineError::Settings(format!(
                "{} has `spin: auto` and no throw aimed from or to its tip to take its spin from",
                spec.name
            )));
        };
        let v_tip_km_s = hohmann_tip_speed_km_s(scn, s, other, throws);
        let spin_rad_s = arm_of(&scn.stations[s], scn.stations[s].total_mass_kg(), 0.0)
            .map_or(0.0, |a| a.spin_for_tip_speed(v_tip_km_s));
        if let Some(t) = scn.stations[s].tether.as_mut() {
            t.spin = Spin::AutoRadS(spin_rad_s);
        }
    }
    Ok(())
}

/// The Hohmann transfer's v_rel at tether station `s`'s tip for a hop to or from
/// `other` (`throws`: from `s`), between the ends' tip radii (an ideal end's at its
/// centre), km/s.
fn hohmann_tip_speed_km_s(scn: &Scenario, s: usize, other: usize, throws: bool) -> f64 {
    let mu = scn.settings.mu_km3_s2;
    let radius = |st: usize| -> f64 {
        let sp = &scn.stations[st];
        let held: f64 = scn
            .payloads
            .iter()
            .filter(|p| p.orbit.is_none() && p.at == st && p.board_s <= 0.0)
            .map(|p| p.mass_kg)
            .sum();
        arm_of(sp, sp.total_mass_kg() + held, 0.0).map_or(0.0, |a| a.tip_radius_km())
    };
    let (a_here, a_there) = (
        scn.stations[s].elements.a_km,
        scn.stations[other].elements.a_km,
    );
    let up = (a_there >= a_here) == throws;
    // The tip radii: the lower end's tip above its centre, the upper's below.
    let (lo, hi) = if throws { (s, other) } else { (other, s) };
    let (lo, hi) = if up { (lo, hi) } else { (hi, lo) };
    let r_lo = scn.stations[lo].elements.a_km + radius(lo);
    let r_hi = scn.stations[hi].elements.a_km - radius(hi);
    let (r, r_other) = if s == lo { (r_lo, r_hi) } else { (r_hi, r_lo) };
    // The transfer's speed at this end, against the centre of mass's circular speed.
    let v_transfer = (2.0 * mu * r_other / (r * (r + r_other))).sqrt();
    (v_transfer - (mu / a_here).sqrt()).abs()
}
