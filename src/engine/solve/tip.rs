//! The solver at a tether's tip: a toss and a free payload's catch, the spin each leaves,
//! and the record of the arm and its loads.

use super::*;
use crate::astro::tether::{Arm, Pointing};
use crate::engine::hop::arm_of;
use crate::engine::scenario::StationSpec;
use crate::engine::solution::TipRecord;
use crate::engine::tether::{Phase, Spin};
use std::f64::consts::TAU;

/// The solver's record of tether stations: each station's spin at the start and, for
/// each event at a tip, the spin it leaves, the arm's pointing and its record (all empty
/// for a mission without a tether).
#[derive(Default)]
pub(super) struct Tethers {
    /// Per station: its spin before its first event (NaN without a tether).
    initial_spin: Vec<f64>,
    /// Per payload: its state at t = 0 when it starts free.
    free_start: Vec<Option<State>>,
    /// Per event: where in `solved` its tip's solution is (`NONE`: not at a tip, or not
    /// solved yet). Only tip events take a slot, so a plan of many ideal events and a
    /// few at tips keeps a few.
    slot: Vec<u32>,
    /// The solved tip events, in the order first solved.
    solved: Vec<TipSolved>,
}

/// A tip event as solved: the spin after it, where the arm pointed, and its record.
#[derive(Clone, Copy)]
struct TipSolved {
    spin_after_rad_s: f64,
    pointing: Pointing,
    record: TipRecord,
}

const NONE: u32 = u32::MAX;

impl Tethers {
    /// The record of event `e`, if it is at a tip.
    pub(super) fn record(&self, e: usize) -> Option<TipRecord> {
        self.solved_at(e).map(|t| t.record)
    }

    /// Event `e` as solved at its tip, if it is one.
    fn solved_at(&self, e: usize) -> Option<&TipSolved> {
        match self.slot.get(e) {
            Some(&k) if k != NONE => Some(&self.solved[k as usize]),
            _ => None,
        }
    }

    /// Keeps tip event `e` as solved (again, in a cycle's later passes).
    fn keep(&mut self, e: usize, t: TipSolved) {
        match self.slot[e] {
            NONE => {
                self.slot[e] =
                    u32::try_from(self.solved.len()).expect("fewer tip events than 2^32");
                self.solved.push(t);
            }
            k => self.solved[k as usize] = t,
        }
    }

    /// The tethers of `scn`, whose graph has `g`'s events.
    pub(super) fn new(scn: &Scenario, g: &EventGraph) -> Result<Self, EngineError> {
        if scn.stations.iter().all(|s| s.tether.is_none()) {
            return Ok(Self::default());
        }
        let mu = scn.settings.mu_km3_s2;
        let mut initial_held = vec![0.0; scn.stations.len()];
        for p in scn.payloads.iter().filter(|p| p.orbit.is_none()) {
            initial_held[p.at] += if p.board_s > 0.0 { 0.0 } else { p.mass_kg };
        }
        // `spin: auto` is given its rate by the estimator; one that reaches the solver
        // unresolved has no spin to fly.
        if let Some(st) = scn
            .stations
            .iter()
            .find(|st| st.tether.as_ref().is_some_and(|t| t.spin == Spin::Auto))
        {
            return Err(EngineError::Settings(format!(
                "{}'s `spin: auto` has no rate yet: estimate the mission first",
                st.name
            )));
        }
        let initial_spin = scn
            .stations
            .iter()
            .zip(&initial_held)
            .map(|(s, held)| initial_spin_rad_s(s, s.total_mass_kg() + held).unwrap_or(f64::NAN))
            .collect();
        let free_start = scn
            .payloads
            .iter()
            .map(|p| {
                p.orbit
                    .map(|el| {
                        elements_to_state(&el, mu).map_err(|source| EngineError::Station {
                            station: format!("{}'s orbit (payload)", p.name),
                            source,
                        })
                    })
                    .transpose()
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            initial_spin,
            free_start,
            slot: vec![NONE; g.events.len()],
            solved: Vec::new(),
        })
    }
}

/// The spin of tether station `spec` before its first event, holding what weighs it to
/// `mass_kg`.
fn initial_spin_rad_s(spec: &StationSpec, mass_kg: f64) -> Option<f64> {
    let t = spec.tether.as_ref()?;
    let arm = arm_of(spec, mass_kg, 0.0)?;
    Some(match t.spin {
        Spin::RateRadS(w) | Spin::AutoRadS(w) => w,
        Spin::TipSpeedKmS(v) => arm.spin_for_tip_speed(v),
        // The estimator gives an automatic spin its first hop's rate.
        Spin::Auto => return None,
    })
}

/// Where the arm of `spec` points at phase `phase` with its centre of mass at `centre`.
fn pointing(spec: &StationSpec, centre: &State, phase: Phase) -> Pointing {
    let prograde = spec.tether.as_ref().is_none_or(|t| t.prograde);
    Pointing::at_phase(centre, phase.angle_rad(), prograde)
}

/// Degrees in (-180, 180] of an angle in radians.
fn wrapped_deg(rad: f64) -> f64 {
    let d = rad.to_degrees();
    // Within a turn the remainder is the angle itself, exactly (no `fmod` to call).
    let d = if d.abs() < 360.0 {
        if d < 0.0 { d + 360.0 } else { d }
    } else {
        d.rem_euclid(360.0)
    };
    if d > 180.0 { d - 360.0 } else { d }
}

impl Solver<'_> {
    /// The spin of event `e`'s station just before it, and the arm's pointing and time
    /// after its previous solved event there (None: its first).
    fn spin_before(&self, e: usize) -> (f64, Option<(Pointing, f64)>) {
        let mut prev = self.g.events[e].prev_at_station;
        while let Some(p) = prev {
            if let (Some(_), Some(t)) = (&self.after[p], self.tethers.solved_at(p)) {
                return (
                    t.spin_after_rad_s,
                    Some((t.pointing, self.g.events[p].time_s)),
                );
            }
            prev = self.g.events[p].prev_at_station;
        }
        (self.tethers.initial_spin[self.g.events[e].station], None)
    }

    /// The arm of event `e` just before it, with the station's centre of mass at `before`,
    /// and where it points.
    fn arm_before(&self, e: usize, before: &State) -> (Arm, Pointing, Option<(Pointing, f64)>) {
        let ev = &self.g.events[e];
        let spec = &self.scn.stations[ev.station];
        let (spin, last) = self.spin_before(e);
        let arm = arm_of(spec, ev.station_mass_before_kg, spin)
            .expect("a tip event's station has a tether");
        let phase = ev.tip.expect("a tip event has a phase");
        (arm, pointing(spec, before, phase), last)
    }

    /// The tip's state at tip event `e`, the centre of mass at `centre`, just before it.
    pub(super) fn tip_state(&self, e: usize, centre: &State) -> State {
        let (arm, p, _) = self.arm_before(e, centre);
        arm.tip(centre, &p)
    }

    /// The record of tip event `e`: the arm before and after, the payload at the tip.
    fn tip_record(
        &self,
        e: usize,
        (minus, plus): (&Arm, &Arm),
        (p, last): (&Pointing, Option<(Pointing, f64)>),
        payload: &State,
        tension_n: f64,
    ) -> TipRecord {
        let ev = &self.g.events[e];
        // The arm points at the event's own phase (no need to measure it back).
        let phase_rad = ev.tip.expect("a tip event has a phase").angle_rad();
        let phase_rad = if (0.0..TAU).contains(&phase_rad) {
            phase_rad
        } else {
            crate::astro::elements::wrap_tau(phase_rad)
        };
        let rephase = last.map(|(pt, t_s)| {
            let dt_s = ev.time_s - t_s;
            let free = pt.turned(minus.spin_rad_s, dt_s);
            let angle = free
                .arm
                .cross(&p.arm)
                .dot(&p.axis)
                .atan2(free.arm.dot(&p.arm));
            (
                wrapped_deg(angle),
                if dt_s > 0.0 { angle / dt_s } else { 0.0 },
            )
        });
        TipRecord {
            arm_minus_km: minus.tip_radius_km(),
            arm_plus_km: plus.tip_radius_km(),
            tip_speed_minus_km_s: minus.tip_speed_km_s(),
            tip_speed_plus_km_s: plus.tip_speed_km_s(),
            accel_minus_g: minus.tip_accel_g(),
            accel_plus_g: plus.tip_accel_g(),
            spin_minus_rad_s: minus.spin_rad_s,
            spin_rad_s: plus.spin_rad_s,
            phase_deg: phase_rad.to_degrees(),
            tension_n,
            payload_r_km: payload.r_km,
            payload_v_km_s: payload.v_km_s,
            miss_m: None,
            closing_speed_m_s: None,
            window_s: None,
            window_speed_m_s: None,
            rephase_deg: rephase.map(|r| r.0),
            rephase_rate_rad_s: rephase.map(|r| r.1),
            arm_unit: p.arm,
            axis_unit: p.axis,
            held_plus_kg: plus.held_kg,
        }
    }

    /// Toss `e` from the tip, the station's centre of mass at `before`.
    pub(super) fn toss(&mut self, e: usize, before: &State) -> Result<(), ArcFailure> {
        let ev = &self.g.events[e];
        let m = self.scn.payloads[ev.payload].mass_kg;
        let (arm, p, last) = self.arm_before(e, before);
        let toss = Exchange::of(ev, m).toss_at_tip(&arm, before, &p).ok_or((
            AstroError::InvalidInput("the tip does not hold the payload"),
            Arc::Aim,
        ))?;
        // The steady pull on the grapple and what it holds, just before the release.
        let tension_n = (arm.make.grapple_kg + arm.held_kg) * arm.tip_accel_km_s2() * 1e3;
        let record = self.tip_record(e, (&arm, &toss.arm), (&p, last), &toss.payload, tension_n);
        self.after[e] = Some(toss.centre);
        self.departure[e] = toss.payload;
        self.aimed[e] = toss.payload.r_km;
        self.tethers.keep(
            e,
            TipSolved {
                spin_after_rad_s: toss.arm.spin_rad_s,
                pointing: p,
                record,
            },
        );
        Ok(())
    }

    /// The free payload of catch `e`: where its flight began (its toss, or its orbit at
    /// its `board_s`, the start but in a campaign's later cycles) and its state then.
    pub(super) fn free_flight_start(&self, e: usize) -> (State, f64) {
        let ev = &self.g.events[e];
        match ev.partner {
            usize::MAX => (
                self.tethers.free_start[ev.payload]
                    .expect("a payload caught first at a tip starts free"),
                self.scn.payloads[ev.payload].board_s,
            ),
            toss => (self.departure[toss], self.g.events[toss].time_s),
        }
    }

    /// Catch `e` of a free payload at the tip, the station's centre of mass at `before`.
    pub(super) fn tip_catch(&mut self, e: usize, before: &State) -> Result<(), ArcFailure> {
        let ev = &self.g.events[e];
        let m = self.scn.payloads[ev.payload].mass_kg;
        let (start, t0_s) = self.free_flight_start(e);
        let arr = self
            .payload_gravity(ev.payload)
            .propagate(&start, t0_s, ev.time_s - t0_s)
            .map_err(|err| (err, Arc::Flight { t0_s }))?;
        let (arm, p, last) = self.arm_before(e, before);
        let caught = Exchange::of(ev, m).catch_at_tip(&arm, before, &p, &arr);
        let tension_n = arm.catch_tension_n(m);
        let mut record = self.tip_record(e, (&arm, &caught.arm), (&p, last), &arr, tension_n);
        let reach_km = self.scn.stations[ev.station]
            .tether
            .as_ref()
            .map_or(0.0, |t| t.catch.radius_km);
        let (half_s, edge_km_s) = arm.catch_window(reach_km);
        record.miss_m = Some(caught.miss_km.norm() * 1e3);
        record.closing_speed_m_s = Some(caught.closing_km_s.norm() * 1e3);
        record.window_s = Some(half_s);
        record.window_speed_m_s = Some(edge_km_s * 1e3);
        self.after[e] = Some(caught.centre);
        self.arrival[e] = arr;
        self.tethers.keep(
            e,
            TipSolved {
                spin_after_rad_s: caught.arm.spin_rad_s,
                pointing: p,
                record,
            },
        );
        Ok(())
    }
}
