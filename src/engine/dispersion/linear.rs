//! The linear analysis: each catch's 6 x 6 covariance, from every error of the mission
//! carried by the state transition matrices of its gravity, before and after the
//! correction burns.

use super::DispersionSpec;
use super::columns::{Columns, MEAN, Source, Tangent, gram, map_columns, reaim_maps};
use super::gauss::pickup_probability;
use super::schedule::Schedule;
use super::tip::{Tip, catch_point_km, envelope_at};
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::exchange::Exchange;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution, ThrowId};
use crate::engine::walk::{Throws, Walk, burn_error, transfer_error, walk};
use nalgebra::{Matrix3xX, Matrix6, Matrix6xX, RowDVector, Vector6};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

mod correct;
mod fold;
mod tips;

/// One correction burn of a throw, as the linear analysis sees it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CorrectionBurn {
    /// When, s.
    pub time_s: f64,
    /// Mean delta-v, km/s.
    pub dv_mean_km_s: f64,
    /// 99th percentile of the delta-v, km/s.
    pub dv_p99_km_s: f64,
}

/// A throw's corrections and what they leave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CorrectionResult {
    /// The burns, in time order.
    pub burns: Vec<CorrectionBurn>,
    /// The burns' mean delta-v together, km/s.
    pub dv_mean_km_s: f64,
    /// The sum of the burns' 99th percentiles, km/s.
    pub dv_p99_km_s: f64,
    /// The mean miss at the catch after them, along the catcher's R, S, W, km: what the
    /// corrections leave of the plan's own miss.
    #[serde(default)]
    pub miss_mean_km: [f64; 3],
    /// 1-sigma miss at the catch after them, along the catcher's R, S, W, km.
    pub miss_sigma_km: [f64; 3],
    /// 1-sigma relative-velocity error after them, km/s.
    pub speed_sigma_km_s: [f64; 3],
    /// The pickup probability after them.
    pub pickup: f64,
    /// The covariance at the catch after them, in the catcher's RSW frame.
    pub covariance_rsw: Matrix6<f64>,
}

/// One throw and its catch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrowDispersion {
    /// Which throw: payload, operation, stations, time and time of flight.
    #[serde(flatten)]
    pub throw: ThrowId,
    /// The mean miss at the catch, along the catcher's R, S, W, km: what the throw's
    /// re-aim leaves of the plan's own miss (a plan that misses its catch is flown missing
    /// it).
    #[serde(default)]
    pub miss_mean_km: [f64; 3],
    /// 1-sigma miss at the catch, along the catcher's R, S, W, km.
    pub miss_sigma_km: [f64; 3],
    /// 1-sigma relative-velocity error at the catch, km/s.
    pub speed_sigma_km_s: [f64; 3],
    /// The probability the catch succeeds (open loop).
    pub pickup: f64,
    /// The covariance at the catch (position km, velocity km/s) in the catcher's RSW frame.
    pub covariance_rsw: Matrix6<f64>,
    /// The corrections, if the mission has them.
    pub correction: Option<CorrectionResult>,
    /// The payload's own covariance just after the throw, inertial (km, km/s).
    pub start_covariance: Matrix6<f64>,
    /// Its own covariance at the catch as flown (with the corrections), inertial.
    pub arrival_covariance: Matrix6<f64>,
}

/// The linear analysis of a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DispersionReport {
    /// Every throw, in plan (time) order.
    pub throws: Vec<ThrowDispersion>,
    /// The mission's pickup probability: the product over its catches, open loop.
    pub pickup: f64,
    /// The same with the corrections (None without them).
    pub pickup_corrected: Option<f64>,
    /// What was assumed.
    pub spec: DispersionSpec,
    /// A campaign's pickups cycle by cycle (empty for a single mission): its throws
    /// dispersed, the stations' drift carried into the next cycle, the restores flown as
    /// planned.
    #[serde(default)]
    pub cycles: Vec<CyclePickup>,
}

/// One cycle of a campaign: its catches' pickup together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CyclePickup {
    /// The cycle, from 0.
    pub cycle: usize,
    /// Its throws with a catch.
    pub throws: usize,
    /// Its pickup, open loop: the product over its catches.
    pub pickup: f64,
    /// The same with the corrections.
    pub pickup_corrected: Option<f64>,
}

/// The covariance `p` (inertial) in the RSW frame of `station`.
pub fn to_rsw(p: &Matrix6<f64>, station: &State) -> Matrix6<f64> {
    let rot = rsw_rotation(station);
    let mut t = Matrix6::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
    t * p * t.transpose()
}

fn sigmas(p: &Matrix6<f64>, first: usize) -> [f64; 3] {
    std::array::from_fn(|k| p[(first + k, first + k)].max(0.0).sqrt())
}

/// The linear analysis of every throw of `sol` under the errors of `spec`.
///
/// It is the Monte Carlo linearised: every body's deviation from the plan is carried as a
/// linear function of all the error sources, through the transition matrices of the
/// mission's gravity between events, and through each event as the Monte Carlo flies it
/// (a throw re-aimed from the station's state, its errors and the station's recoil; a
/// catch that takes the payload's momentum; corrections re-aimed at the catch point). So
/// a catch's miss includes what earlier errors did to its catcher.
pub fn analyse(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
) -> Result<DispersionReport, EngineError> {
    analyse_with(scn, sol, spec, true, true)
}

/// The mission's pickup probability with its corrections (open loop without them), as
/// [`analyse`] finds it but without the burns' delta-v statistics: what an optimizer's
/// `limit pickup` needs of every candidate.
pub fn mission_pickup(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
) -> Result<f64, EngineError> {
    let d = analyse_with(scn, sol, spec, false, true)?;
    Ok(d.pickup_corrected.unwrap_or(d.pickup))
}

fn analyse_with(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    burn_stats: bool,
    fold: bool,
) -> Result<DispersionReport, EngineError> {
    let grav = sol.gravity;
    let throws = Throws::of(sol);
    let schedule = Schedule::of(scn, sol, &throws, spec)?;
    let burns = schedule.times.iter().map(Vec::len).max().unwrap_or(0);
    let station_aim = spec
        .correction
        .as_ref()
        .is_some_and(|c| c.aim == crate::engine::uncertainty::Aim::Station);
    let columns = Columns::new(
        (throws.with_errors(), throws.len()),
        burns,
        tips::spin_state_errors(sol, spec),
    );
    let k = columns.total();
    let mut linear = Linear {
        scn,
        sol,
        spec,
        burn_stats,
        fold,
        station_aim,
        schedule,
        stations: sol
            .station_segments
            .iter()
            .map(|s| Tangent {
                t_s: s[0].t0_s,
                state: s[0].start,
                d: Matrix6xX::zeros(k),
                grav: grav.with_ballistic(s[0].ballistic_m2_kg),
            })
            .collect(),
        spins: vec![RowDVector::zeros(k); sol.station_segments.len()],
        flights: HashMap::new(),
        rows: vec![None; throws.len()],
        starts: HashMap::new(),
        columns,
        throws,
    };
    let steps = std::mem::take(&mut linear.schedule.steps);
    walk(&mut linear, steps)?;
    let throws: Vec<ThrowDispersion> = linear.rows.into_iter().flatten().collect();
    let pickup = throws.iter().map(|r| r.pickup).product();
    let pickup_corrected = spec.correction.as_ref().map(|_| {
        throws
            .iter()
            .filter_map(|r| r.correction.as_ref().map(|c| c.pickup))
            .product()
    });
    let mut cycles: Vec<CyclePickup> = Vec::new();
    for t in &throws {
        let Some(cycle) = sol.cycle_of(t.throw.time_s) else {
            continue;
        };
        let k = match cycles.iter().position(|c| c.cycle == cycle) {
            Some(k) => k,
            None => {
                cycles.push(CyclePickup {
                    cycle,
                    throws: 0,
                    pickup: 1.0,
                    pickup_corrected: spec.correction.as_ref().map(|_| 1.0),
                });
                cycles.len() - 1
            }
        };
        let c = &mut cycles[k];
        c.throws += 1;
        c.pickup *= t.pickup;
        if let (Some(p), Some(r)) = (c.pickup_corrected.as_mut(), &t.correction) {
            *p *= r.pickup;
        }
    }
    cycles.sort_by_key(|c| c.cycle);
    Ok(DispersionReport {
        throws,
        pickup,
        pickup_corrected,
        spec: spec.clone(),
        cycles,
    })
}

/// A payload in flight: its deviation as flown (with the corrections so far), its
/// deviation just after the throw and the whole flight's transition matrix (for the open
/// loop), the plan's own miss of its catch and its burns so far.
struct InFlight {
    flown: Tangent,
    open_start: Matrix6xX<f64>,
    phi: Matrix6<f64>,
    plan_miss_km: Vec3,
    burns: Vec<CorrectionBurn>,
}

/// The linear analysis as it walks the mission: every station's tangent, the payloads in
/// flight, the rows so far.
struct Linear<'a> {
    scn: &'a Scenario,
    sol: &'a Solution,
    spec: &'a DispersionSpec,
    /// Whether the correction burns' delta-v statistics are wanted.
    burn_stats: bool,
    /// Whether a campaign's columns are folded at each new cycle.
    fold: bool,
    /// Whether the corrections aim at the tracked catcher.
    station_aim: bool,
    /// When the corrections burn.
    schedule: Schedule,
    throws: Throws<'a>,
    columns: Columns,
    stations: Vec<Tangent>,
    /// Each station's spin deviation (rad/s per column): what catches at its tip left.
    spins: Vec<RowDVector<f64>>,
    flights: HashMap<usize, InFlight>,
    rows: Vec<Option<ThrowDispersion>>,
    /// Each payload's own covariance just after its throw.
    starts: HashMap<usize, Matrix6<f64>>,
}

impl Linear<'_> {
    /// Throw `j`'s payload leaves on `flown` (its deviation just after the throw), the
    /// whole flight's transition matrix `phi` and the plan's own miss of its catch.
    fn depart(&mut self, j: usize, flown: Tangent, phi: Matrix6<f64>, plan_miss_km: Vec3) {
        self.starts.insert(j, gram(&flown.d));
        self.flights.insert(
            j,
            InFlight {
                open_start: flown.d.clone(),
                flown,
                phi,
                plan_miss_km,
                burns: Vec::new(),
            },
        );
    }

    fn fail(&self, ev: &EventRecord, source: AstroError) -> EngineError {
        transfer_error(self.scn, &ev.event, source)
    }

    fn payload_grav(&self, ev: &EventRecord) -> Gravity {
        let b = self.scn.payload_ballistic_m2_kg(ev.event.payload);
        self.sol.gravity.with_ballistic(b)
    }
}

impl Walk for Linear<'_> {
    /// A campaign's maintenance burn: a planned impulse, which moves the plan and leaves
    /// the deviations as they are.
    fn burn(&mut self, k: usize) -> Result<(), EngineError> {
        let b = &self.sol.burns[k];
        let st = &mut self.stations[b.station];
        st.advance(b.time_s).map_err(burn_error)?;
        st.state.v_km_s += b.after.v_km_s - b.before.v_km_s;
        Ok(())
    }

    fn correct(&mut self, j: usize, b: usize) -> Result<(), EngineError> {
        self.correction(j, b)
    }

    fn throw(&mut self, e: usize) -> Result<(), EngineError> {
        let Some(j) = self.throws.errors_index(e) else {
            return Ok(());
        };
        self.fold_before(j);
        let ev = &self.sol.events[e];
        let station = ev.event.station;
        let time_s = ev.event.time_s;
        let fail = |err| transfer_error(self.scn, &ev.event, err);
        self.stations[station].advance(time_s).map_err(fail)?;
        if let Some(tip) = Tip::of(self.scn, ev) {
            return self.toss(e, j, &tip);
        }
        let payload_grav = self.payload_grav(ev);
        let catch = self.throws.pairs[j].1;
        let tof_s = catch.event.time_s - time_s;
        let start = State {
            r_km: ev.station_before.r_km,
            v_km_s: ev.payload_v_after_km_s,
        };
        // The re-aim from the station's state: dv = G dr + (I - P) dv, P the
        // pseudo-inverse's projector.
        let (end, phi) = payload_grav
            .propagate_with_stm(&start, time_s, tof_s)
            .map_err(fail)?;
        let (g, keep, pinv) = reaim_maps(&phi);
        // The plan's own miss of this catch, which every re-aim sees.
        let plan_miss_km = end.r_km - catch_point_km(self.scn, catch);
        let st = &mut self.stations[station];
        let mut d = Matrix6xX::zeros(self.columns.total());
        let (dr, dv) = (
            st.d.fixed_rows::<3>(0).into_owned(),
            st.d.fixed_rows::<3>(3).into_owned(),
        );
        d.fixed_rows_mut::<3>(0).copy_from(&dr);
        d.fixed_rows_mut::<3>(3).copy_from(&(g * &dr + keep * &dv));
        // The re-aim from the plan's state takes out what it can of the plan's miss.
        let aim = -pinv * plan_miss_km;
        for i in 0..3 {
            d[(3 + i, MEAN)] += aim[i];
        }
        let errors = self.spec.errors_of(station);
        let rot_t = rsw_rotation(&ev.station_before).transpose();
        tips::add_velocity_errors(&self.columns, &mut d, j, &rot_t, &errors.velocity_km_s);
        let v_before = ev.station_before.v_km_s;
        let v_after = ev.station_after.v_km_s;
        let payload_shift = -(start.v_km_s - v_before) * errors.release_s;
        let station_shift = (v_before - v_after) * errors.release_s;
        // The station's recoil, the state's map carrying the deviations.
        let recoil = Exchange::of(&ev.event, ev.payload_mass_kg).recoil(
            st.d.fixed_rows::<3>(3).into_owned(),
            d.fixed_rows::<3>(3).into_owned(),
        );
        st.d.fixed_rows_mut::<3>(3).copy_from(&recoil);
        if let Some(c) = self.columns.throw(j, Source::Release) {
            for i in 0..3 {
                d[(i, c)] += payload_shift[i];
                st.d[(i, c)] += station_shift[i];
            }
        }
        st.state = ev.station_after;
        st.grav = self
            .sol
            .gravity
            .with_ballistic(ev.event.station_ballistic_after_m2_kg);
        let flown = Tangent {
            t_s: time_s,
            state: start,
            d,
            grav: payload_grav,
        };
        self.depart(j, flown, phi, plan_miss_km);
        Ok(())
    }

    fn catch(&mut self, e: usize) -> Result<(), EngineError> {
        let ev = &self.sol.events[e];
        let station = ev.event.station;
        self.stations[station]
            .advance(ev.event.time_s)
            .map_err(|err| self.fail(ev, err))?;
        let tip = Tip::of(self.scn, ev);
        let flight = self
            .throws
            .index(e)
            .and_then(|j| Some((j, self.flights.remove(&j)?)));
        // A free payload caught at a tip arrives as planned.
        let payload_dv = match flight {
            Some((j, f)) => self.measure(e, j, f, tip.as_ref())?,
            None if tip.is_some() => Matrix3xX::zeros(self.columns.total()),
            None => return Ok(()),
        };
        let st = &mut self.stations[station];
        let x = Exchange::of(&ev.event, ev.payload_mass_kg);
        if let Some(tip) = &tip {
            // The rigid body's spin takes the angular momentum of the payload's velocity
            // relative to the centre, along the tip's motion.
            let (carry, gain) = tip.catch_spin_maps(ev.payload_mass_kg);
            let rel = &payload_dv - st.d.fixed_rows::<3>(3);
            let along = tip.t().transpose() * rel;
            self.spins[station] = if tip.restored {
                RowDVector::zeros(along.ncols())
            } else {
                &self.spins[station] * carry + along * gain
            };
        }
        // The catch takes the momentum the payload brings (as flown); at a tip the centre
        // of mass moves to the tip's point, which moves with it.
        let v = x.merge(st.d.fixed_rows::<3>(3).into_owned(), payload_dv);
        st.d.fixed_rows_mut::<3>(3).copy_from(&v);
        st.state = ev.station_after;
        st.grav = self
            .sol
            .gravity
            .with_ballistic(ev.event.station_ballistic_after_m2_kg);
        Ok(())
    }
}

impl Linear<'_> {
    /// Throw `j`'s catch at event `e`: its row (the miss from the station's centre, or
    /// from a tether's tip), and the payload's velocity deviation as it arrives.
    fn measure(
        &mut self,
        e: usize,
        j: usize,
        f: InFlight,
        tip: Option<&Tip>,
    ) -> Result<Matrix3xX<f64>, EngineError> {
        let ev = &self.sol.events[e];
        let station = ev.event.station;
        let InFlight {
            mut flown,
            open_start,
            phi,
            plan_miss_km,
            burns,
        } = f;
        let throw = self.throws.pairs[j].0;
        let corrected = self.spec.correction.is_some();
        let arrival = State {
            r_km: ev.tether.map_or(ev.station_before.r_km, |t| t.payload_r_km),
            v_km_s: ev.payload_v_before_km_s,
        };
        // Open loop: the whole flight's transition matrix, from the throw.
        let open = Tangent {
            t_s: ev.event.time_s,
            state: arrival,
            d: {
                let mut d = open_start;
                map_columns(&mut d, &phi);
                d
            },
            grav: flown.grav,
        };
        if !corrected {
            flown = open.clone();
        } else {
            flown
                .advance(ev.event.time_s)
                .map_err(|err| self.fail(ev, err))?;
        }
        // The point caught at: the station's centre, or its tip, which the spin's
        // deviation moves along its motion; at a tip the plan's own closing velocity is
        // part of the mean.
        let mut point = self.stations[station].d.clone();
        let mut closing_km_s = Vec3::zeros();
        if let Some(tip) = tip {
            let along = tip.t() * tip.arm_km();
            for i in 0..3 {
                let mut row = point.row_mut(3 + i);
                row += &self.spins[station] * along[i];
            }
            closing_km_s = ev.payload_v_before_km_s - tip.tip_at(&ev.station_before).v_km_s;
        }
        let catcher = ev.station_before;
        let envelope = envelope_at(self.scn, self.spec, station);
        // The miss's mean (the plan's own, and what the events made of it) and
        // covariance, on the catcher's axes.
        let rot = rsw_rotation(&catcher);
        let miss = |p: &Tangent| -> (Vector6<f64>, Matrix6<f64>) {
            let rel = &p.d - &point;
            let m = rel.column(MEAN);
            let r = rot * (plan_miss_km + m.fixed_rows::<3>(0));
            let v = rot * (closing_km_s + m.fixed_rows::<3>(3));
            let mean = Vector6::new(r[0], r[1], r[2], v[0], v[1], v[2]);
            (mean, to_rsw(&gram(&rel), &catcher))
        };
        let (mf, pf) = miss(&open);
        let correction = corrected.then(|| {
            let (mc, pc) = miss(&flown);
            CorrectionResult {
                dv_mean_km_s: burns.iter().map(|b| b.dv_mean_km_s).sum(),
                dv_p99_km_s: burns.iter().map(|b| b.dv_p99_km_s).sum(),
                burns,
                miss_mean_km: [mc[0], mc[1], mc[2]],
                miss_sigma_km: sigmas(&pc, 0),
                speed_sigma_km_s: sigmas(&pc, 3),
                pickup: pickup_probability(&mc, &pc, envelope.radius_km, envelope.speed_km_s),
                covariance_rsw: pc,
            }
        });
        self.rows[j] = Some(ThrowDispersion {
            throw: ThrowId::of(throw, ev),
            miss_mean_km: [mf[0], mf[1], mf[2]],
            miss_sigma_km: sigmas(&pf, 0),
            speed_sigma_km_s: sigmas(&pf, 3),
            pickup: pickup_probability(&mf, &pf, envelope.radius_km, envelope.speed_km_s),
            covariance_rsw: pf,
            correction,
            start_covariance: self.starts.remove(&j).unwrap_or_else(Matrix6::zeros),
            arrival_covariance: gram(&flown.d),
        });
        Ok(flown.d.fixed_rows::<3>(3).into_owned())
    }
}
