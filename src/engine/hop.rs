//! Throws aimed tip to tip: each hop's free wait, time of flight and phases solved so that
//! the payload leaves the thrower's tip at the tip's velocity and meets the catcher's tip
//! at its velocity. The ends move with the whole mission, so this is a fixed point over
//! whole solves, like the prescribed-v_rel tofs: solve, close every hop by Gauss-Newton
//! against the mission as solved, repeat until no hop moves.

use super::error::EngineError;
use super::plan::EventKind;
use super::scenario::{Scenario, StationSpec, Timing};
use super::solution::{EventRecord, Solution};
use super::solve::throw_problem;
use super::tether::{Hop, Spin};
use crate::astro::gravity::Gravity;
use crate::astro::tether::{Arm, Pointing};
use crate::astro::{AstroError, State};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Passes over the whole mission before the hops must have closed.
const MAX_PASSES: usize = 40;
/// Gauss-Newton iterations of one hop against one solved mission.
const MAX_STEPS: usize = 40;
/// A closing speed counts as much as the miss it makes in this time, s.
const SPEED_SCALE_S: f64 = 1000.0;

/// Marks every operation of `out` thrown from or to a tether's tip (`estimated` is the
/// same scenario before its waits and tofs were estimated, to tell which were written):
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
    let mu = scn.settings.mu_km3_s2;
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
        let (a_here, a_there) = (spec.elements.a_km, scn.stations[other].elements.a_km);
        let up = (a_there >= a_here) == throws;
        // The tip radii: the lower end's tip above its centre, the upper's below.
        let (lo, hi) = if throws { (s, other) } else { (other, s) };
        let (lo, hi) = if up { (lo, hi) } else { (hi, lo) };
        let r_lo = scn.stations[lo].elements.a_km + radius(lo);
        let r_hi = scn.stations[hi].elements.a_km - radius(hi);
        let here_lo = s == lo;
        let (r, a) = if here_lo {
            (r_lo, a_here)
        } else {
            (r_hi, a_here)
        };
        let r_other = if here_lo { r_hi } else { r_lo };
        // The transfer's speed at this end, and the centre of mass's circular speed.
        let v_transfer = (2.0 * mu * r_other / (r * (r + r_other))).sqrt();
        let v_tip_km_s = (v_transfer - (mu / a).sqrt()).abs();
        let spin_rad_s = arm_of(&scn.stations[s], scn.stations[s].total_mass_kg(), 0.0)
            .map_or(0.0, |a| a.spin_for_tip_speed(v_tip_km_s));
        if let Some(t) = scn.stations[s].tether.as_mut() {
            t.spin = Spin::AutoRadS(spin_rad_s);
        }
    }
    Ok(())
}

/// Every hop of `scn`: (payload, operation).
fn hops(scn: &Scenario) -> Vec<(usize, usize)> {
    scn.payloads
        .iter()
        .enumerate()
        .flat_map(|(p, pl)| {
            pl.ops
                .iter()
                .enumerate()
                .filter(|(_, o)| o.hop.is_some())
                .map(move |(j, _)| (p, j))
        })
        .collect()
}

/// Solves `scn` by `solve` with every hop's free times and phases, and every `spin: auto`,
/// closed: the scenario with them and its solution. Without hops, one solve.
pub fn resolve_hops(
    scn: Scenario,
    solve: impl Fn(Scenario) -> Result<(Scenario, Solution), EngineError>,
) -> Result<(Scenario, Solution), EngineError> {
    let list = hops(&scn);
    if list.is_empty() {
        return solve(scn);
    }
    let tol_km = 0.1 * scn.settings.tolerance_km;
    let mut cur = scn;
    for _ in 0..MAX_PASSES {
        let (solved, sol) = solve(cur)?;
        cur = solved;
        let net = Network::of(&cur, &sol, &list)?;
        let z0 = net.z0();
        let r0 = net.residual(&z0)?;
        if r0.amax() <= tol_km {
            return Ok((cur, sol));
        }
        let (z, r) = net.close(z0)?;
        if r.amax() > tol_km {
            return Err(net.mismatch(&z, &r));
        }
        let updates = net.updates(&z);
        let spins = net.spins(&z);
        for ((p, j), u) in list.iter().zip(updates) {
            u.apply(&mut cur.payloads[*p].ops[*j]);
        }
        for (s, w) in spins {
            if let Some(t) = cur.stations[s].tether.as_mut() {
                t.spin = Spin::AutoRadS(w);
            }
        }
        super::vrel::pin_absolute(&mut cur)?;
    }
    Err(EngineError::Settings(format!(
        "the throws aimed tip to tip did not settle in {MAX_PASSES} solves of the mission"
    )))
}

/// What one pass changes of a hop: its wait and tof, s, and its phases, rad.
struct Update {
    wait_s: Option<f64>,
    tof_s: Option<f64>,
    release_rad: Option<f64>,
    catch_rad: Option<f64>,
}

impl Update {
    fn apply(&self, op: &mut super::scenario::Operation) {
        if let Some(w) = self.wait_s {
            op.wait = Timing::Seconds(w.max(0.0));
        }
        if let Some(t) = self.tof_s {
            op.tof = Timing::Seconds(t);
        }
        if let Some(h) = op.hop.as_mut() {
            h.release_rad = self.release_rad.or(h.release_rad);
            h.catch_rad = self.catch_rad.or(h.catch_rad);
        }
    }
}

/// One end of a hop as the solved mission has it: the station's centre of mass just
/// before the event, its dynamics, and its arm if it is a tether (with the index of its
/// spin among the solved ones, for `spin: auto`).
struct End {
    station: usize,
    t0_s: f64,
    before: State,
    grav: Gravity,
    arm: Option<(Arm, bool)>,
    auto: Option<usize>,
}

impl End {
    fn of(scn: &Scenario, sol: &Solution, rec: &EventRecord, autos: &[usize]) -> End {
        let s = rec.event.station;
        let t0_s = rec.event.time_s;
        let segs = &sol.station_segments[s];
        // The segment the station flies into the event.
        let k = segs.partition_point(|g| g.t0_s < t0_s).saturating_sub(1);
        let ballistic = segs.get(k).map_or(0.0, |g| g.ballistic_m2_kg);
        let spec = &scn.stations[s];
        let arm = rec.tether.and_then(|t| {
            arm_of(spec, rec.event.station_mass_before_kg, t.spin_minus_rad_s)
                .map(|a| (a, spec.tether.as_ref().is_none_or(|t| t.prograde)))
        });
        End {
            station: s,
            t0_s,
            before: rec.station_before,
            grav: sol.gravity.with_ballistic(ballistic),
            arm,
            auto: autos.iter().position(|&a| a == s),
        }
    }

    /// The centre of mass at `t_s`.
    fn centre(&self, t_s: f64) -> Result<State, AstroError> {
        self.grav
            .propagate(&self.before, self.t0_s, t_s - self.t0_s)
    }

    /// The point the payload leaves or meets at `t_s`, the arm at `phase_rad` and its
    /// spin changed by `dspin_rad_s`: the tip's state, or the centre's for an ideal
    /// station.
    fn point(
        &self,
        t_s: f64,
        phase_rad: Option<f64>,
        dspin_rad_s: f64,
    ) -> Result<State, AstroError> {
        let c = self.centre(t_s)?;
        Ok(match (self.arm, phase_rad) {
            (Some((mut arm, prograde)), Some(ph)) => {
                arm.spin_rad_s += dspin_rad_s;
                arm.tip(&c, &Pointing::at_phase(&c, ph, prograde))
            }
            _ => c,
        })
    }

    /// Its spin's change in `z` (zero unless it is solved).
    fn dspin(&self, z: &DVector<f64>, base: usize) -> f64 {
        self.auto.map_or(0.0, |k| z[base + k])
    }
}

/// One hop against a solved mission: its unknowns and the residual they leave.
struct HopModel<'a> {
    scn: &'a Scenario,
    payload: usize,
    op: usize,
    hop: Hop,
    wait0_s: f64,
    tof0_s: f64,
    from: End,
    to: End,
    payload_grav: Gravity,
}

impl<'a> HopModel<'a> {
    fn of(
        scn: &'a Scenario,
        sol: &Solution,
        (p, j): (usize, usize),
        autos: &[usize],
    ) -> Result<Self, EngineError> {
        let find = |kind: EventKind| {
            sol.events
                .iter()
                .find(|e| e.event.payload == p && e.event.op == j && e.event.kind == kind)
                .ok_or_else(|| EngineError::Settings("a hop's event is missing".into()))
        };
        let (ej, at) = (find(EventKind::Ejection)?, find(EventKind::Attachment)?);
        let op = &scn.payloads[p].ops[j];
        Ok(Self {
            scn,
            payload: p,
            op: j,
            hop: op.hop.expect("a hop is marked"),
            wait0_s: op.wait.seconds().unwrap_or(0.0),
            tof0_s: ej.event.tof_s,
            from: End::of(scn, sol, ej, autos),
            to: End::of(scn, sol, at, autos),
            payload_grav: sol.gravity.with_ballistic(scn.payload_ballistic_m2_kg(p)),
        })
    }

    /// How many unknowns of its own it has.
    fn len(&self) -> usize {
        let h = &self.hop;
        h.free_wait as usize
            + h.free_tof as usize
            + h.release_rad.is_some() as usize
            + h.catch_rad.is_some() as usize
    }

    /// Its unknowns as they stand: [wait shift, tof, release phase, catch phase], the
    /// free ones only.
    fn x0(&self) -> Vec<f64> {
        let h = &self.hop;
        let mut x = Vec::new();
        if h.free_wait {
            x.push(0.0);
        }
        if h.free_tof {
            x.push(self.tof0_s);
        }
        x.extend(h.release_rad);
        x.extend(h.catch_rad);
        x
    }

    /// Each unknown's kind: 0 a time, 1 a phase.
    fn kinds(&self) -> Vec<u8> {
        let h = &self.hop;
        let mut k = vec![0; h.free_wait as usize + h.free_tof as usize];
        k.extend(h.release_rad.map(|_| 1));
        k.extend(h.catch_rad.map(|_| 1));
        k
    }

    /// The hop's (release time, tof, release phase, catch phase) at its unknowns `x`, its
    /// release moved `shift_s` by the hops before it.
    fn times(&self, x: &[f64], shift_s: f64) -> (f64, f64, Option<f64>, Option<f64>) {
        let h = &self.hop;
        let mut it = x.iter().copied();
        let dt = if h.free_wait {
            it.next().unwrap_or(0.0)
        } else {
            0.0
        };
        let tof = if h.free_tof {
            it.next().unwrap_or(self.tof0_s)
        } else {
            self.tof0_s
        };
        let rel = h.release_rad.and_then(|_| it.next());
        let cat = h.catch_rad.and_then(|_| it.next());
        (self.from.t0_s + shift_s + dt, tof, rel, cat)
    }

    /// How far its catch moves at `x`, its release moved `shift_s`, s.
    fn arrival_shift_s(&self, x: &[f64], shift_s: f64) -> f64 {
        let (t1, tof, _, _) = self.times(x, shift_s);
        t1 + tof - (self.from.t0_s + self.tof0_s)
    }

    fn update(&self, x: &[f64]) -> Update {
        let (t1, tof, rel, cat) = self.times(x, 0.0);
        Update {
            wait_s: self
                .hop
                .free_wait
                .then_some(self.wait0_s + (t1 - self.from.t0_s)),
            tof_s: self.hop.free_tof.then_some(tof),
            release_rad: rel,
            catch_rad: cat,
        }
    }

    /// The payload's flight at `x` with the ends' spins changed by `dspin`: its state at
    /// the catch, and the point it must meet there.
    fn flight(
        &self,
        x: &[f64],
        dspin: (f64, f64),
        shift_s: f64,
    ) -> Result<(State, State), AstroError> {
        let (t1, tof, rel, cat) = self.times(x, shift_s);
        if !(tof > 0.0) {
            return Err(AstroError::InvalidInput(
                "the time of flight is not positive",
            ));
        }
        let meet = self.to.point(t1 + tof, cat, dspin.1)?;
        let start = if rel.is_some() {
            self.from.point(t1, rel, dspin.0)?
        } else {
            // An ideal thrower aims at the catcher's tip at any v_rel.
            let c = self.from.centre(t1)?;
            let problem = throw_problem(self.scn, (self.payload, self.op), &c, meet.r_km, tof);
            let tol = 0.01 * self.scn.settings.tolerance_km;
            let v1 = self.payload_grav.throw(&problem, t1, tol, None)?.v1_km_s;
            State {
                r_km: c.r_km,
                v_km_s: v1,
            }
        };
        Ok((self.payload_grav.propagate(&start, t1, tof)?, meet))
    }

    /// Its rows of the residual: the miss (km) and, at a tether's tip, the closing
    /// velocity scaled to km by [`SPEED_SCALE_S`].
    fn residual(&self, x: &[f64], dspin: (f64, f64), shift_s: f64) -> Result<Vec<f64>, AstroError> {
        let (arr, meet) = self.flight(x, dspin, shift_s)?;
        let miss = arr.r_km - meet.r_km;
        let mut r = vec![miss.x, miss.y, miss.z];
        if self.hop.catch_rad.is_some() {
            let c = (arr.v_km_s - meet.v_km_s) * SPEED_SCALE_S;
            r.extend([c.x, c.y, c.z]);
        }
        Ok(r)
    }

    fn rows(&self) -> usize {
        if self.hop.catch_rad.is_some() { 6 } else { 3 }
    }

    fn error(&self, source: AstroError) -> EngineError {
        EngineError::Transfer {
            payload: self.scn.payloads[self.payload].name.clone(),
            index: Some(self.payload),
            op: self.op + 1,
            time_s: self.from.t0_s,
            source,
        }
    }
}

/// Every hop against one solved mission, and the `spin: auto` tethers they share: one
/// vector of unknowns (each hop's, then each solved spin's change) and one residual.
struct Network<'a> {
    hops: Vec<HopModel<'a>>,
    /// The stations whose spin is solved, and each one's spin as solved, rad/s.
    autos: Vec<(usize, f64)>,
    /// Where each hop's unknowns start in the vector; the spins start at `spins_at`.
    offsets: Vec<usize>,
    spins_at: usize,
    /// Per hop: whether it is its payload's next throw after the hop before it (so that
    /// it leaves when that one arrives, plus its wait).
    chained: Vec<bool>,
    tol_km: f64,
}

impl<'a> Network<'a> {
    fn of(scn: &'a Scenario, sol: &Solution, list: &[(usize, usize)]) -> Result<Self, EngineError> {
        let autos: Vec<(usize, f64)> = scn
            .stations
            .iter()
            .enumerate()
            .filter_map(|(s, st)| match st.tether.as_ref()?.spin {
                Spin::AutoRadS(w) => Some((s, w)),
                _ => None,
            })
            .collect();
        let ids: Vec<usize> = autos.iter().map(|a| a.0).collect();
        let hops = list
            .iter()
            .map(|&h| HopModel::of(scn, sol, h, &ids))
            .collect::<Result<Vec<_>, _>>()?;
        let mut offsets = Vec::with_capacity(hops.len());
        let mut n = 0;
        for h in &hops {
            offsets.push(n);
            n += h.len();
        }
        let chained = (0..list.len())
            .map(|k| {
                let (p, j) = list[k];
                k > 0
                    && list[k - 1] == (p, j.wrapping_sub(1))
                    && scn.payloads[p].ops[j].at_s.is_none()
            })
            .collect();
        Ok(Self {
            hops,
            autos,
            offsets,
            spins_at: n,
            chained,
            tol_km: 1e-3 * scn.settings.tolerance_km,
        })
    }

    fn z0(&self) -> DVector<f64> {
        let mut z: Vec<f64> = self.hops.iter().flat_map(|h| h.x0()).collect();
        z.extend(self.autos.iter().map(|_| 0.0));
        DVector::from_vec(z)
    }

    fn own<'z>(&self, k: usize, z: &'z DVector<f64>) -> &'z [f64] {
        let h = &self.hops[k];
        &z.as_slice()[self.offsets[k]..self.offsets[k] + h.len()]
    }

    /// How far hop `k`'s release moves at `z`: its payload's earlier hops' arrivals.
    fn shift_s(&self, k: usize, z: &DVector<f64>) -> f64 {
        let mut first = k;
        while first > 0 && self.chained[first] {
            first -= 1;
        }
        let mut shift = 0.0;
        for i in first..k {
            shift = self.hops[i].arrival_shift_s(self.own(i, z), shift);
        }
        shift
    }

    fn hop_residual(&self, k: usize, z: &DVector<f64>) -> Result<Vec<f64>, EngineError> {
        let h = &self.hops[k];
        let dspin = (h.from.dspin(z, self.spins_at), h.to.dspin(z, self.spins_at));
        h.residual(self.own(k, z), dspin, self.shift_s(k, z))
            .map_err(|e| h.error(e))
    }

    /// The hops whose rows unknown `c` moves: its own hop and those chained after it, or,
    /// for a spin, the hops at that tether.
    fn touched(&self, c: usize) -> Vec<usize> {
        if c >= self.spins_at {
            let a = c - self.spins_at;
            return (0..self.hops.len())
                .filter(|&k| self.hops[k].from.auto == Some(a) || self.hops[k].to.auto == Some(a))
                .collect();
        }
        let k = self.offsets.partition_point(|&o| o <= c) - 1;
        let mut out = vec![k];
        let mut next = k + 1;
        while next < self.hops.len() && self.chained[next] {
            out.push(next);
            next += 1;
        }
        out
    }

    fn residual(&self, z: &DVector<f64>) -> Result<DVector<f64>, EngineError> {
        let mut r = Vec::new();
        for k in 0..self.hops.len() {
            r.extend(self.hop_residual(k, z)?);
        }
        Ok(DVector::from_vec(r))
    }

    /// The residual's Jacobian by forward differences, each column over the hops its
    /// unknown moves.
    fn jacobian(&self, z: &DVector<f64>, r: &DVector<f64>) -> Result<DMatrix<f64>, EngineError> {
        let mut jac = DMatrix::zeros(r.len(), z.len());
        let mut rows = Vec::with_capacity(self.hops.len());
        let mut row = 0;
        for h in &self.hops {
            rows.push(row);
            row += h.rows();
        }
        let mut steps: Vec<f64> = self
            .hops
            .iter()
            .flat_map(|h| h.kinds())
            .map(|kind| if kind == 0 { 1e-3 } else { 1e-7 })
            .collect();
        steps.extend(self.autos.iter().map(|(_, w)| 1e-6 * w.max(1e-6)));
        for (c, step) in steps.into_iter().enumerate() {
            let mut zp = z.clone();
            zp[c] += step;
            for k in self.touched(c) {
                let rp = self.hop_residual(k, &zp)?;
                for (i, v) in rp.iter().enumerate() {
                    jac[(rows[k] + i, c)] = (v - r[rows[k] + i]) / step;
                }
            }
        }
        Ok(jac)
    }

    /// The largest fraction of `dz` a step may take: times by 5 % of the hop's tof (at
    /// least a minute), phases by 0.3 rad, spins by 5 %.
    fn step_limit(&self, z: &DVector<f64>, dz: &DVector<f64>) -> f64 {
        let mut worst: f64 = 1.0;
        for (k, h) in self.hops.iter().enumerate() {
            let limit_s = (0.05 * h.tof0_s).max(60.0);
            for (i, kind) in h.kinds().iter().enumerate() {
                let d = dz[self.offsets[k] + i].abs();
                let lim = if *kind == 0 { limit_s } else { 0.3 };
                worst = worst.max(d / lim);
            }
        }
        for (a, (_, w)) in self.autos.iter().enumerate() {
            worst = worst.max(dz[self.spins_at + a].abs() / (0.05 * w));
        }
        let _ = z;
        1.0 / worst
    }

    /// Gauss-Newton from `z`: each step the least-squares solution of the linearised
    /// residual (the least-norm one, where the hops leave more unknowns than
    /// conditions), its columns scaled to unit norm, limited, and halved until it lowers
    /// the residual.
    fn close(&self, mut z: DVector<f64>) -> Result<(DVector<f64>, DVector<f64>), EngineError> {
        let mut r = self.residual(&z)?;
        for _ in 0..MAX_STEPS {
            if r.amax() <= self.tol_km {
                break;
            }
            let mut jac = self.jacobian(&z, &r)?;
            let norms: Vec<f64> = (0..z.len())
                .map(|c| jac.column(c).norm().max(1e-300))
                .collect();
            for (c, n) in norms.iter().enumerate() {
                jac.column_mut(c).scale_mut(1.0 / n);
            }
            let Ok(dy) = jac.svd(true, true).solve(&(-&r), 1e-12) else {
                break;
            };
            let dz = DVector::from_iterator(z.len(), dy.iter().zip(&norms).map(|(d, n)| d / n));
            let mut lambda = self.step_limit(&z, &dz);
            let mut improved = false;
            for _ in 0..16 {
                let zt = &z + &dz * lambda;
                if let Ok(rt) = self.residual(&zt)
                    && rt.norm() < r.norm()
                {
                    z = zt;
                    r = rt;
                    improved = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !improved {
                break;
            }
        }
        Ok((z, r))
    }

    fn updates(&self, z: &DVector<f64>) -> Vec<Update> {
        (0..self.hops.len())
            .map(|k| self.hops[k].update(self.own(k, z)))
            .collect()
    }

    fn spins(&self, z: &DVector<f64>) -> Vec<(usize, f64)> {
        self.autos
            .iter()
            .enumerate()
            .map(|(a, &(s, w))| (s, w + z[self.spins_at + a]))
            .collect()
    }

    /// The error of hops that do not close (`z` where the pass began, `r` the residual
    /// the solve came down to), named by the one that misses most: the closest it came;
    /// where its tethers orbit in different planes, the plane each spin would need;
    /// beside each tip's speed, the speed the two-body arc between its ends needs there.
    fn mismatch(&self, z: &DVector<f64>, r: &DVector<f64>) -> EngineError {
        let mut worst = (0, -1.0, 0);
        let mut row = 0;
        for (k, h) in self.hops.iter().enumerate() {
            let v = r.rows(row, h.rows()).amax();
            if v > worst.1 {
                worst = (k, v, row);
            }
            row += h.rows();
        }
        let (k, _, row) = worst;
        let h = &self.hops[k];
        let miss_m = r.rows(row, 3).norm() * 1e3;
        let closing_m_s = if h.rows() == 6 {
            r.rows(row + 3, 3).norm() / SPEED_SCALE_S * 1e3
        } else {
            0.0
        };
        let mut parts = vec![format!(
            "the closest the wait, tof and phases come is a miss of {miss_m:.3} m closing at {closing_m_s:.4} m/s"
        )];
        let name = |e: &End| h.scn.stations[e.station].name.clone();
        let normal = |e: &End| e.before.r_km.cross(&e.before.v_km_s).normalize();
        if h.from.arm.is_some() && h.to.arm.is_some() {
            let (n1, n2) = (normal(&h.from), normal(&h.to));
            let apart_deg = n1.cross(&n2).norm().min(1.0).asin().to_degrees();
            if apart_deg > 1e-3 {
                parts.push(format!(
                    "{} and {} orbit in planes {apart_deg:.4} deg apart, and each spins in its own: the payload leaves {}'s tip in that plane and meets {}'s in the other, so {}'s spin would need {}'s orbital plane (normal [{:.5}, {:.5}, {:.5}])",
                    name(&h.from), name(&h.to), name(&h.from), name(&h.to), name(&h.from), name(&h.to), n2.x, n2.y, n2.z
                ));
            }
        }
        let x = self.own(k, z);
        let (t1, tof, rel, cat) = h.times(x, self.shift_s(k, z));
        let ends = (h.from.point(t1, rel, 0.0), h.to.point(t1 + tof, cat, 0.0));
        if let (Ok(a), Ok(b)) = ends {
            let problem = throw_problem(h.scn, (h.payload, h.op), &a, b.r_km, tof);
            if let Ok(l) = crate::astro::solve_lambert(&problem) {
                let sides = [(&h.from, l.v1_km_s, t1), (&h.to, l.v2_km_s, t1 + tof)];
                for (end, v, t_s) in sides {
                    let (Some((arm, _)), Ok(c)) = (end.arm, end.centre(t_s)) else {
                        continue;
                    };
                    parts.push(format!(
                        "{}'s tip moves at {:.4} km/s about its centre, and the hop as estimated needs {:.4} km/s there",
                        name(end),
                        arm.tip_speed_km_s(),
                        (v - c.v_km_s).norm()
                    ));
                }
            }
        }
        EngineError::Tip {
            payload: h.scn.payloads[h.payload].name.clone(),
            index: Some(h.payload),
            op: h.op + 1,
            time_s: t1,
            message: format!("the tips do not meet: {}", parts.join("; ")),
            help: "give the tethers the speeds the hop needs (`spin: auto` solves them with the hops), or free another time (`tof hohmann`, no `after`)".into(),
        }
    }
}
