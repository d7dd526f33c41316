//! Throws by v_rel: the time of flight of every ejection with a prescribed v_rel, solved
//! on the mission it belongs to. The target's position at arrival depends on the whole
//! plan, so the tofs are a fixed point over whole solves: solve, re-solve each tof
//! against the stations as solved, repeat until no tof moves.

use super::error::EngineError;
use super::plan::EventKind;
use super::scenario::{Scenario, Timing};
use super::solution::Solution;
use super::solve::{solve, throw_problem};
use crate::astro::{
    AstroError, LambertProblem, State, elements_to_state, hohmann_tof_s, solve_lambert,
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
        super::plan::pin_absolute(&mut cur)?;
        if moved <= SETTLED_S {
            return Ok(cur);
        }
    }
    Err(EngineError::Settings(format!(
        "the tofs of the prescribed-v_rel throws did not settle in {MAX_PASSES} passes over the mission"
    )))
}

/// The target station of a throw as the solver sees it at arrival: from its last event
/// before then, the throw's own catch aside.
struct Target<'a> {
    sol: &'a Solution,
    /// (time, state after, ballistic coefficient after) of its other events.
    events: Vec<(f64, State, f64)>,
    ballistic0_m2_kg: f64,
    start: State,
}

impl<'a> Target<'a> {
    /// The target of operation `j` of payload `p` in `sol`.
    fn of(scn: &Scenario, sol: &'a Solution, (p, j): (usize, usize)) -> Result<Self, AstroError> {
        let target = scn.payloads[p].ops[j].target;
        let events = sol
            .events
            .iter()
            .filter(|e| e.event.station == target && !(e.event.payload == p && e.event.op == j))
            .map(|e| {
                (
                    e.event.time_s,
                    e.station_after,
                    e.event.station_ballistic_after_m2_kg,
                )
            })
            .collect();
        let mu = scn.settings.mu_km3_s2;
        Ok(Self {
            sol,
            events,
            ballistic0_m2_kg: sol.station_segments[target][0].ballistic_m2_kg,
            start: elements_to_state(&scn.stations[target].elements, mu)?,
        })
    }

    /// Its state at `t_s`.
    fn at(&self, t_s: f64) -> Result<State, AstroError> {
        let k = self.events.partition_point(|(ts, _, _)| *ts < t_s);
        let grav = self.sol.gravity;
        match k.checked_sub(1) {
            Some(i) => {
                let (ts, st, b) = self.events[i];
                grav.with_ballistic(b).propagate(&st, ts, t_s - ts)
            }
            None => grav
                .with_ballistic(self.ballistic0_m2_kg)
                .propagate(&self.start, 0.0, t_s),
        }
    }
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
        .find(|e| e.event.payload == p && e.event.op == j && e.event.kind == EventKind::Ejection)
    else {
        return Err(EngineError::Settings(
            "a prescribed-v_rel throw has no ejection".into(),
        ));
    };
    let (te, before) = (ev.event.time_s, ev.station_before);
    let mu = scn.settings.mu_km3_s2;
    let target = Target::of(scn, sol, (p, j)).map_err(|e| err(e, te))?;
    let problem = |tof: f64| -> Result<LambertProblem, AstroError> {
        let r2_km = target.at(te + tof)?.r_km;
        Ok(throw_problem(scn, (p, j), &before, r2_km, tof))
    };
    // Two-body v_rel, for bracketing.
    let two_body = |tof: f64| -> Option<f64> {
        let s = solve_lambert(&problem(tof).ok()?).ok()?;
        Some((s.v1_km_s - before.v_km_s).norm())
    };
    let a_target = scn.stations[op.target].elements.a_km;
    let t_h = hohmann_tof_s(before.r_km.norm(), a_target, mu);
    let (lo, hi) = (0.05 * t_h, 3.0 * t_h * (1 + op.revs) as f64);
    let grid: Vec<f64> = (0..=SAMPLES)
        .map(|k| lo + (hi - lo) * k as f64 / SAMPLES as f64)
        .collect();
    let unreachable = |(min_km_s, max_km_s): (f64, f64)| EngineError::VrelUnreachable {
        payload: scn.payloads[p].name.clone(),
        index: Some(p),
        op: j + 1,
        vrel_km_s: vrel,
        min_km_s,
        max_km_s,
        tof_lo_s: lo,
        tof_hi_s: hi,
    };
    let two_body_f = |t: f64| two_body(t).map(|v| v - vrel);
    let tof_2b = root_on_grid(&two_body_f, &grid, op.vrel_longest);
    if sol.gravity.is_kepler() {
        return tof_2b.map_err(|range| unreachable(shift(range, vrel)));
    }
    // Under J2: the root of the J2 throw's v_rel, first bracketed next to the two-body
    // root (or the two-body minimum, when the v_rel is just below it), else looked for over
    // the whole grid; a v_rel the J2 throws cannot give is an error naming their range.
    let tol_km = 0.1 * scn.settings.tolerance_km;
    let payload_grav = sol.gravity.with_ballistic(scn.payload_ballistic_m2_kg(p));
    let j2_vrel = |tof: f64| -> Option<f64> {
        let t = payload_grav
            .throw(&problem(tof).ok()?, te, tol_km, None)
            .ok()?;
        Some((t.v1_km_s - before.v_km_s).norm() - vrel)
    };
    let start = match tof_2b {
        Ok(t) => Some(t),
        Err(_) => grid
            .iter()
            .filter_map(|&t| two_body_f(t).map(|f| (t, f)))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|g| g.0),
    };
    let cell_s = (hi - lo) / SAMPLES as f64;
    if let Some(t0) = start
        && let Some(tof) = bracket_near(&j2_vrel, t0, cell_s, lo, hi, op.vrel_longest)
            .and_then(|(a, b)| refine_root(&j2_vrel, a, b))
    {
        return Ok(tof);
    }
    root_on_grid(&j2_vrel, &grid, op.vrel_longest).map_err(|range| unreachable(shift(range, vrel)))
}

/// A range of `f = v_rel - vrel` as a range of v_rel.
fn shift((lo, hi): (f64, f64), vrel: f64) -> (f64, f64) {
    (lo + vrel, hi + vrel)
}

/// The root of `f` over the tofs `grid`: the first sign change (the last when `longest`)
/// closed to [`VREL_TOL_KM_S`]; with none, the grid's lowest point is refined to the true
/// minimum, since two roots close to a minimum can fall within one cell. `Err` gives the
/// range of `f` met when there is no root.
fn root_on_grid(
    f: &dyn Fn(f64) -> Option<f64>,
    grid: &[f64],
    longest: bool,
) -> Result<f64, (f64, f64)> {
    let values: Vec<(f64, f64)> = grid.iter().filter_map(|&t| f(t).map(|v| (t, v))).collect();
    let crossings: Vec<(f64, f64)> = values
        .windows(2)
        .filter(|w| w[0].1.signum() != w[1].1.signum() || w[0].1 == 0.0)
        .map(|w| (w[0].0, w[1].0))
        .collect();
    let pick = if longest {
        crossings.last()
    } else {
        crossings.first()
    };
    if let Some(&(a, b)) = pick
        && let Some(t) = refine_root(f, a, b)
    {
        return Ok(t);
    }
    let mut min = values.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
    let max = values.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
    if let Some(k) = values
        .iter()
        .position(|v| v.1 == min)
        .filter(|&k| k > 0 && k + 1 < values.len())
    {
        let (l, r) = (values[k - 1].0, values[k + 1].0);
        if let Some((t_min, f_min)) = golden_min(f, l, r) {
            min = min.min(f_min);
            if f_min <= 0.0 {
                let (a, b) = if longest { (t_min, r) } else { (l, t_min) };
                if let Some(t) = refine_root(f, a, b) {
                    return Ok(t);
                }
            }
        }
    }
    Err((min, max))
}

/// The minimum of `f` on `[a, b]` by golden-section search.
fn golden_min(f: &dyn Fn(f64) -> Option<f64>, mut a: f64, mut b: f64) -> Option<(f64, f64)> {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut c, mut d) = (b - R * (b - a), a + R * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..80 {
        if (b - a).abs() <= 1e-9 * b.abs().max(1.0) {
            break;
        }
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - R * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + R * (b - a);
            fd = f(d)?;
        }
    }
    Some(if fc < fd { (c, fc) } else { (d, fd) })
}

/// The v_rel every solved throw must reach, km/s.
const VREL_TOL_KM_S: f64 = 1e-9;

/// A sign change of `f` next to `t0`: points at growing distances on both sides (up to
/// four grid cells, within `[lo, hi]`), and of the brackets found the one nearest `t0`,
/// the later one on a tie when `longest`.
fn bracket_near(
    f: &dyn Fn(f64) -> Option<f64>,
    t0: f64,
    cell_s: f64,
    lo: f64,
    hi: f64,
    longest: bool,
) -> Option<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = f(t0).map(|v| (t0, v)).into_iter().collect();
    if pts.first().is_some_and(|p| p.1 == 0.0) {
        return Some((t0, t0));
    }
    let mut d = cell_s / 256.0;
    while d <= 4.0 * cell_s {
        for t in [t0 - d, t0 + d] {
            if (lo..=hi).contains(&t)
                && let Some(v) = f(t)
            {
                pts.push((t, v));
            }
        }
        pts.sort_by(|x, y| x.0.total_cmp(&y.0));
        let best = pts
            .windows(2)
            .filter(|w| w[0].1.signum() != w[1].1.signum())
            .map(|w| (w[0].0, w[1].0))
            .min_by(|x, y| {
                let dist = |b: &(f64, f64)| (0.5 * (b.0 + b.1) - t0).abs();
                dist(x).total_cmp(&dist(y)).then(if longest {
                    y.0.total_cmp(&x.0)
                } else {
                    x.0.total_cmp(&y.0)
                })
            });
        if best.is_some() {
            return best;
        }
        d *= 2.0;
    }
    None
}

/// The root of `f` in the bracket `[a, b]` by the Illinois method (regula falsi that
/// halves the weight of a side kept twice), to v_rel within [`VREL_TOL_KM_S`]; `None`
/// if `f` fails inside or does not get there.
fn refine_root(f: &dyn Fn(f64) -> Option<f64>, mut a: f64, mut b: f64) -> Option<f64> {
    if a == b {
        return Some(a);
    }
    let (mut fa, mut fb) = (f(a)?, f(b)?);
    let mut side = 0i8;
    let mut best = if fa.abs() < fb.abs() {
        (a, fa)
    } else {
        (b, fb)
    };
    for _ in 0..100 {
        if best.1.abs() <= 1e-3 * VREL_TOL_KM_S || (b - a).abs() <= 1e-12 * b.abs() {
            break;
        }
        let mut m = (a * fb - b * fa) / (fb - fa);
        if !(m > a.min(b) && m < a.max(b)) {
            m = 0.5 * (a + b);
        }
        let fm = f(m)?;
        if fm.abs() < best.1.abs() {
            best = (m, fm);
        }
        if fm.signum() == fb.signum() {
            (b, fb) = (m, fm);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (m, fm);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    (best.1.abs() <= VREL_TOL_KM_S).then_some(best.0)
}
