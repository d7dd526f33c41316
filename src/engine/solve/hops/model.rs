//! One hop against a solved mission: its ends (the stations' centres of mass and arms as
//! solved), its unknowns and the miss and closing velocity they leave.

use crate::astro::gravity::Gravity;
use crate::astro::tether::{Arm, Pointing};
use crate::astro::{AstroError, State};
use crate::engine::error::EngineError;
use crate::engine::hop::arm_of;
use crate::engine::scenario::{Operation, Scenario, Timing};
use crate::engine::solution::{EventRecord, Solution};
use crate::engine::solve::throw_problem;
use crate::engine::tether::Hop;
use nalgebra::DVector;
use std::cell::Cell;

/// A closing speed counts as much as the miss it makes in this time, s.
pub(super) const SPEED_SCALE_S: f64 = 1000.0;

/// What one pass changes of a hop: its wait and tof, s, and its phases, rad.
pub(super) struct Update {
    wait_s: Option<f64>,
    tof_s: Option<f64>,
    release_rad: Option<f64>,
    catch_rad: Option<f64>,
}

impl Update {
    pub(super) fn apply(&self, op: &mut Operation) {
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
pub(super) struct End {
    pub(super) station: usize,
    pub(super) t0_s: f64,
    pub(super) before: State,
    pub(super) grav: Gravity,
    pub(super) arm: Option<(Arm, bool)>,
    pub(super) auto: Option<usize>,
    /// The last centre flown, by its time: a Jacobian's phase and spin columns, and the
    /// line search's, ask it again at the same time.
    last: Cell<Option<(f64, State)>>,
    /// The last point, by its time, phase and spin change: the columns of the other end's
    /// unknowns ask it again unchanged.
    last_point: Cell<Option<([u64; 3], State)>>,
}

impl End {
    pub(super) fn of(scn: &Scenario, sol: &Solution, rec: &EventRecord, autos: &[usize]) -> End {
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
            last: Cell::new(None),
            last_point: Cell::new(None),
        }
    }

    /// The centre of mass at `t_s`.
    pub(super) fn centre(&self, t_s: f64) -> Result<State, AstroError> {
        if let Some((t, c)) = self.last.get()
            && t.to_bits() == t_s.to_bits()
        {
            return Ok(c);
        }
        let c = self
            .grav
            .propagate(&self.before, self.t0_s, t_s - self.t0_s)?;
        self.last.set(Some((t_s, c)));
        Ok(c)
    }

    /// The point the payload leaves or meets at `t_s`, the arm at `phase_rad` and its
    /// spin changed by `dspin_rad_s`: the tip's state, or the centre's for an ideal
    /// station.
    pub(super) fn point(
        &self,
        t_s: f64,
        phase_rad: Option<f64>,
        dspin_rad_s: f64,
    ) -> Result<State, AstroError> {
        let key = [
            t_s.to_bits(),
            phase_rad.unwrap_or(f64::NAN).to_bits(),
            dspin_rad_s.to_bits(),
        ];
        if let Some((k, p)) = self.last_point.get()
            && k == key
        {
            return Ok(p);
        }
        let c = self.centre(t_s)?;
        let p = match (self.arm, phase_rad) {
            (Some((mut arm, prograde)), Some(ph)) => {
                arm.spin_rad_s += dspin_rad_s;
                arm.tip(&c, &Pointing::at_phase(&c, ph, prograde))
            }
            _ => c,
        };
        self.last_point.set(Some((key, p)));
        Ok(p)
    }

    /// Its spin's change in `z` (zero unless it is solved).
    pub(super) fn dspin(&self, z: &DVector<f64>, base: usize) -> f64 {
        self.auto.map_or(0.0, |k| z[base + k])
    }
}

/// One hop against a solved mission: its unknowns and the residual they leave.
pub(super) struct HopModel<'a> {
    pub(super) scn: &'a Scenario,
    pub(super) payload: usize,
    pub(super) op: usize,
    pub(super) hop: Hop,
    pub(super) wait0_s: f64,
    pub(super) tof0_s: f64,
    pub(super) from: End,
    pub(super) to: End,
    pub(super) payload_grav: Gravity,
    /// The flights last flown, by their start, release time and tof: the one at the
    /// point the Gauss-Newton stands on, and the last other one. A Jacobian's columns
    /// that move only the catcher's point (its phase, its spin) fly the first again.
    flights: Cell<[Option<FlightKey>; 2]>,
}

/// A hop's rows of the residual: the first `len` of the miss's three and the closing
/// velocity's three.
#[derive(Clone, Copy)]
pub(super) struct Rows {
    v: [f64; 6],
    len: usize,
}

impl std::ops::Deref for Rows {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.v[..self.len]
    }
}

/// A flight flown: its start's six numbers, its release time and tof (their bits), and
/// where it arrived.
type FlightKey = ([u64; 8], State);

impl<'a> HopModel<'a> {
    pub(super) fn of(
        scn: &'a Scenario,
        sol: &Solution,
        (p, j): (usize, usize),
        autos: &[usize],
    ) -> Result<Self, EngineError> {
        // Its two events, the throw before the catch.
        let mut own = sol
            .events
            .iter()
            .filter(|e| e.event.payload == p && e.event.op == j);
        let (Some(ej), Some(at)) = (own.next(), own.next()) else {
            return Err(EngineError::Settings("a hop's events are missing".into()));
        };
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
            flights: Cell::new([None, None]),
        })
    }

    /// How many unknowns of its own it has.
    pub(super) fn len(&self) -> usize {
        let h = &self.hop;
        h.free_wait as usize
            + h.free_tof as usize
            + h.release_rad.is_some() as usize
            + h.catch_rad.is_some() as usize
    }

    /// Its unknowns as they stand: [wait shift, tof, release phase, catch phase], the
    /// free ones only.
    pub(super) fn x0(&self) -> Vec<f64> {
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
    pub(super) fn kinds(&self) -> Vec<u8> {
        let h = &self.hop;
        let mut k = vec![0; h.free_wait as usize + h.free_tof as usize];
        k.extend(h.release_rad.map(|_| 1));
        k.extend(h.catch_rad.map(|_| 1));
        k
    }

    /// The hop's (release time, tof, release phase, catch phase) at its unknowns `x`, its
    /// release moved `shift_s` by the hops before it.
    pub(super) fn times(&self, x: &[f64], shift_s: f64) -> (f64, f64, Option<f64>, Option<f64>) {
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
    pub(super) fn arrival_shift_s(&self, x: &[f64], shift_s: f64) -> f64 {
        let (t1, tof, _, _) = self.times(x, shift_s);
        t1 + tof - (self.from.t0_s + self.tof0_s)
    }

    pub(super) fn update(&self, x: &[f64]) -> Update {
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
    /// the catch, and the point it must meet there. `base`: `x` is the point the
    /// Gauss-Newton stands on (or tries), whose flight is kept apart from the columns'.
    pub(super) fn flight(
        &self,
        x: &[f64],
        dspin: (f64, f64),
        shift_s: f64,
        base: bool,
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
        Ok((self.fly(&start, t1, tof, base)?, meet))
    }

    /// The payload flown from `start` at `t1_s` for `tof_s`, or the same flight's arrival
    /// again.
    fn fly(&self, start: &State, t1_s: f64, tof_s: f64, base: bool) -> Result<State, AstroError> {
        let (r, v) = (&start.r_km, &start.v_km_s);
        let key = [r.x, r.y, r.z, v.x, v.y, v.z, t1_s, tof_s].map(f64::to_bits);
        let mut kept = self.flights.get();
        if let Some((_, arr)) = kept.iter().flatten().find(|(k, _)| *k == key) {
            return Ok(*arr);
        }
        let arr = self.payload_grav.propagate(start, t1_s, tof_s)?;
        kept[usize::from(!base)] = Some((key, arr));
        self.flights.set(kept);
        Ok(arr)
    }

    /// Its rows of the residual: the miss (km) and, at a tether's tip, the closing
    /// velocity scaled to km by [`SPEED_SCALE_S`].
    pub(super) fn residual(
        &self,
        x: &[f64],
        dspin: (f64, f64),
        shift_s: f64,
        base: bool,
    ) -> Result<Rows, AstroError> {
        let (arr, meet) = self.flight(x, dspin, shift_s, base)?;
        let miss = arr.r_km - meet.r_km;
        let c = (arr.v_km_s - meet.v_km_s) * SPEED_SCALE_S;
        Ok(Rows {
            v: [miss.x, miss.y, miss.z, c.x, c.y, c.z],
            len: self.rows(),
        })
    }

    pub(super) fn rows(&self) -> usize {
        if self.hop.catch_rad.is_some() { 6 } else { 3 }
    }

    pub(super) fn error(&self, source: AstroError) -> EngineError {
        EngineError::Transfer {
            payload: self.scn.payloads[self.payload].name.clone(),
            index: Some(self.payload),
            op: self.op + 1,
            time_s: self.from.t0_s,
            source,
        }
    }
}
