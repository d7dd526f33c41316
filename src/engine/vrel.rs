//! Throws by v_rel: the time of flight of every ejection with a prescribed v_rel, solved
//! on the mission it belongs to. The target's position at arrival depends on the whole
//! plan, so the tofs are a fixed point over whole solves: solve, re-solve each tof
//! against the stations as solved, repeat until no tof moves.

use super::error::EngineError;
use super::plan::EventKind;
use super::scenario::{ArcRule, Scenario, Timing};
use super::solution::Solution;
use super::solve::solve;
use crate::astro::{
    ArcDirection, AstroError, LambertProblem, State, elements_to_state, hohmann_tof_s,
    solve_lambert,
};

/// Passes over the whole mission before the tofs must have settled.
const MAX_PASSES: usize = 30;
/// Samples of the tof range when bracketing a root.
const SAMPLES: usize = 400;
/// Tofs that settle within this are converged, s.
const SETTLED_S: f64 = 1e-7;

/// The scenario with every prescribed-v_rel tof solved (unchanged if there is none).
pub fn resolve_vrel(scn: &Scenario) -> Result<Scenario, EngineError> {
    let wanted: Vec<(usize, usize, f64)> = scn
        .payloads
        .iter()
        .enumerate()
        .flat_map(|(p, pl)| {
            pl.ops
                .iter()
                .enumerate()
                .filter_map(move |(j, o)| o.vrel_km_s.map(|v| (p, j, v)))
        })
        .collect();
    if wanted.is_empty() {
        return Ok(scn.clone());
    }
    let mut cur = scn.clone();
    for _ in 0..MAX_PASSES {
        let sol = solve(&cur)?;
        let mut moved: f64 = 0.0;
        for &(p, j, vrel) in &wanted {
            let tof = solve_tof(&cur, &sol, p, j, vrel)?;
            let old = cur.payloads[p].ops[j]
                .tof
                .seconds()
                .unwrap_or(f64::INFINITY);
            moved = moved.max((tof - old).abs());
            cur.payloads[p].ops[j].tof = Timing::Seconds(tof);
        }
        if moved <= SETTLED_S {
            return Ok(cur);
        }
    }
    Err(EngineError::Settings(format!(
        "the tofs of the prescribed-v_rel throws did not settle in {MAX_PASSES} passes over the mission"
    )))
}

/// The tof of operation `j` of payload `p` that gives `vrel` at ejection, against `sol`.
fn solve_tof(
    scn: &Scenario,
    sol: &Solution,
    p: usize,
    j: usize,
    vrel: f64,
) -> Result<f64, EngineError> {
    let op = &scn.payloads[p].ops[j];
    let err = |source: AstroError, time_s: f64| EngineError::Transfer {
        payload: scn.payloads[p].name.clone(),
        index: Some(p),
        op: j + 1,
        time_s,
        source,
    };
    let Some(ev) = sol
        .events
        .iter()
        .find(|e| e.payload == p && e.op == j && e.kind == EventKind::Ejection)
    else {
        return Err(EngineError::Settings(
            "a prescribed-v_rel throw has no ejection".into(),
        ));
    };
    let (te, before) = (ev.time_s, ev.station_before);
    let mu = scn.settings.mu_km3_s2;
    let target = op.target;
    // The target as the solver sees it at arrival: from its last event before then, this
    // payload's own catch aside.
    let target_events: Vec<(f64, State)> = sol
        .events
        .iter()
        .filter(|e| e.station == target && !(e.payload == p && e.op == j))
        .map(|e| (e.time_s, e.station_after))
        .collect();
    let start = elements_to_state(&scn.stations[target].elements, mu).map_err(|e| err(e, te))?;
    let target_at = |t: f64| -> Result<State, AstroError> {
        let k = target_events.partition_point(|(ts, _)| *ts < t);
        match k.checked_sub(1) {
            Some(i) => sol
                .gravity
                .propagate(&target_events[i].1, t - target_events[i].0),
            None => sol.gravity.propagate(&start, t),
        }
    };
    let h = before.r_km.cross(&before.v_km_s);
    let direction = match op.arc.unwrap_or(scn.settings.arc) {
        ArcRule::Prograde => ArcDirection::Prograde(h),
        ArcRule::Short => ArcDirection::Short { plane: Some(h) },
    };
    let problem = |tof: f64| -> Result<LambertProblem, AstroError> {
        Ok(LambertProblem {
            r1_km: before.r_km,
            r2_km: target_at(te + tof)?.r_km,
            tof_s: tof,
            mu_km3_s2: mu,
            direction,
            revs: op.revs,
            branch: op.branch,
        })
    };
    // Two-body v_rel, for bracketing.
    let two_body = |tof: f64| -> Option<f64> {
        let s = solve_lambert(&problem(tof).ok()?).ok()?;
        Some((s.v1_km_s - before.v_km_s).norm())
    };
    let a_target = scn.stations[target].elements.a_km;
    let t_h = hohmann_tof_s(before.r_km.norm(), a_target, mu);
    let (lo, hi) = (0.05 * t_h, 3.0 * t_h * (1 + op.revs) as f64);
    let grid: Vec<(f64, Option<f64>)> = (0..=SAMPLES)
        .map(|k| {
            let tof = lo + (hi - lo) * k as f64 / SAMPLES as f64;
            (tof, two_body(tof).map(|v| v - vrel))
        })
        .collect();
    let crossings: Vec<(f64, f64)> = grid
        .windows(2)
        .filter_map(|w| match (w[0].1, w[1].1) {
            (Some(a), Some(b)) if a.signum() != b.signum() || a == 0.0 => Some((w[0].0, w[1].0)),
            _ => None,
        })
        .collect();
    let pick = if op.vrel_longest {
        crossings.last()
    } else {
        crossings.first()
    };
    let Some(&(mut a, mut b)) = pick else {
        let vs: Vec<f64> = grid.iter().filter_map(|g| g.1.map(|x| x + vrel)).collect();
        return Err(EngineError::VrelUnreachable {
            payload: scn.payloads[p].name.clone(),
            index: Some(p),
            op: j + 1,
            vrel_km_s: vrel,
            min_km_s: vs.iter().copied().fold(f64::INFINITY, f64::min),
            max_km_s: vs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            tof_lo_s: lo,
            tof_hi_s: hi,
        });
    };
    // Bisection on the two-body v_rel.
    let fa = two_body(a).unwrap_or(f64::NAN) - vrel;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if b - a <= 1e-9 * m.max(1.0) {
            break;
        }
        let fm = two_body(m).unwrap_or(f64::NAN) - vrel;
        if fm.signum() == fa.signum() {
            a = m;
        } else {
            b = m;
        }
    }
    let mut tof = 0.5 * (a + b);
    if sol.gravity.j2().is_none() {
        return Ok(tof);
    }
    // Under J2: secant steps on the v_rel of the J2 throw, from the two-body root.
    let tol_km = 0.1 * scn.settings.tolerance_km;
    let j2_vrel = |tof: f64| -> Result<f64, AstroError> {
        let t = sol.gravity.throw(&problem(tof)?, tol_km, None)?;
        Ok((t.v1_km_s - before.v_km_s).norm() - vrel)
    };
    let (mut t0, mut f0) = (tof, j2_vrel(tof).map_err(|e| err(e, te))?);
    let mut t1 = tof * (1.0 + 1e-5);
    for _ in 0..30 {
        let f1 = j2_vrel(t1).map_err(|e| err(e, te))?;
        if f1.abs() < 1e-13 || f1 == f0 {
            tof = t1;
            break;
        }
        let t2 = t1 - f1 * (t1 - t0) / (f1 - f0);
        (t0, f0, t1) = (t1, f1, t2);
        tof = t1;
    }
    Ok(tof)
}
