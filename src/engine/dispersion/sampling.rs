//! One Monte Carlo sample: the mission flown with its own errors, event by event, each
//! throw re-aimed from the states the sample reached.

use super::DispersionSpec;
use super::schedule::{Schedule, predict};
use super::tip::{Tip, catch_point_km, envelope_at};
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::exchange::Exchange;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};
use crate::engine::uncertainty::{Aim, Navigation};
use crate::engine::walk::{Throws, Walk, burn_error, transfer_error, walk};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::HashMap;

mod tips;

/// What the samples share: the plan's events and maintenance burns in time order, and
/// which catch ends which throw.
pub(super) struct Plan<'a> {
    pub scn: &'a Scenario,
    pub sol: &'a Solution,
    pub spec: &'a DispersionSpec,
    /// The plan's throws with their catches, in order: a sample's catches follow them.
    pub throws: Throws<'a>,
    /// The steps with the corrections, and each flight's correction times.
    schedule: Schedule,
}

impl<'a> Plan<'a> {
    pub fn new(
        scn: &'a Scenario,
        sol: &'a Solution,
        spec: &'a DispersionSpec,
    ) -> Result<Self, EngineError> {
        let throws = Throws::of(sol);
        let schedule = Schedule::of(scn, sol, &throws, spec)?;
        Ok(Self {
            scn,
            sol,
            spec,
            throws,
            schedule,
        })
    }
}

/// One catch of one sample.
#[derive(Debug, Clone)]
pub struct CatchSample {
    /// The miss as flown, on the catcher's R, S, W axes, km.
    pub miss_km: Vec3,
    /// The relative-velocity error as flown, km/s.
    pub speed_km_s: Vec3,
    /// Whether it was caught.
    pub caught: bool,
    /// The miss the payload would have had without its corrections, km.
    pub open_miss_km: Vec3,
    /// Whether that would have been caught.
    pub open_caught: bool,
    /// The corrections' delta-v together, km/s.
    pub correction_dv_km_s: f64,
}

/// One sample.
pub(super) struct Sample {
    /// Its catches, in the order of the plan's throws.
    pub catches: Vec<Option<CatchSample>>,
    /// The network's energy cost, km^2/s^2.
    pub energy_km2_s2: f64,
    /// Its payloads' legs of flight (start time, end time, state at the start), when kept.
    pub legs: Vec<(f64, f64, State)>,
}

/// A payload in flight: where it was released (for the open loop) and its state since
/// its last burn, with the corrections' delta-v so far.
struct Flight {
    released_s: f64,
    released: State,
    t_s: f64,
    state: State,
    dv_km_s: f64,
}

fn normal3(rng: &mut ChaCha8Rng) -> Vec3 {
    Vec3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

/// Flies sample `index` of `seed`: stream `index` of the seed's ChaCha8 generator, so a
/// sample's numbers do not depend on which thread or shard flies it. `keep_legs` keeps its
/// flights for the cloud of trajectories.
pub(super) fn fly(
    plan: &Plan,
    seed: u64,
    index: usize,
    keep_legs: bool,
) -> Result<Sample, EngineError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let sol = plan.sol;
    let grav = sol.gravity;
    let mut sample = Flown {
        plan,
        rng,
        keep_legs,
        stations: sol
            .station_segments
            .iter()
            .map(|s| (s[0].t0_s, s[0].start))
            .collect(),
        st_grav: sol
            .station_segments
            .iter()
            .map(|s| grav.with_ballistic(s[0].ballistic_m2_kg))
            .collect(),
        spins: vec![0.0; sol.station_segments.len()],
        flights: HashMap::new(),
        catches: (0..plan.throws.len()).map(|_| None).collect(),
        legs: Vec::new(),
    };
    walk(&mut sample, plan.schedule.steps.iter().copied())?;
    let energy_km2_s2 = sample.energy_km2_s2()?;
    Ok(Sample {
        catches: sample.catches,
        energy_km2_s2,
        legs: sample.legs,
    })
}

/// One sample as it is flown: every station's state since its last step, the payloads in
/// flight, the catches so far.
struct Flown<'p, 'a> {
    plan: &'p Plan<'a>,
    rng: ChaCha8Rng,
    keep_legs: bool,
    /// Each station's (time, state) after its last step.
    stations: Vec<(f64, State)>,
    /// Each station's dynamics (its drag, with what it carries).
    st_grav: Vec<Gravity>,
    /// Each tether's spin less the plan's, rad/s: what the sample's catches left.
    spins: Vec<f64>,
    /// The payloads in flight, by throw.
    flights: HashMap<usize, Flight>,
    catches: Vec<Option<CatchSample>>,
    legs: Vec<(f64, f64, State)>,
}

impl Flown<'_, '_> {
    fn fail(&self, ev: &EventRecord, source: AstroError) -> EngineError {
        transfer_error(self.plan.scn, &ev.event, source)
    }

    /// Station of event `ev` flown to it, and the dynamics it flew with; from then on
    /// they take what it carries after.
    fn arrive(&mut self, ev: &EventRecord) -> Result<(State, Gravity), EngineError> {
        let s = ev.event.station;
        let (t_st, st) = self.stations[s];
        let station_grav = self.st_grav[s];
        let before = station_grav
            .propagate(&st, t_st, ev.event.time_s - t_st)
            .map_err(|e| self.fail(ev, e))?;
        self.st_grav[s] = self
            .plan
            .sol
            .gravity
            .with_ballistic(ev.event.station_ballistic_after_m2_kg);
        Ok((before, station_grav))
    }

    fn payload_grav(&self, ev: &EventRecord) -> Gravity {
        let b = self.plan.scn.payload_ballistic_m2_kg(ev.event.payload);
        self.plan.sol.gravity.with_ballistic(b)
    }

    /// The energy the solution's costs use. Conserved along every arc (two-body, J2,
    /// zonal N), any epoch after the last event gives it; under drag or the Moon and Sun
    /// it is taken at the mission time, against the event-free reference at that time, as
    /// the plan's cost is.
    fn energy_km2_s2(&self) -> Result<f64, EngineError> {
        let sol = self.plan.sol;
        let mut energy_sq = 0.0;
        for (i, ((t_s, s), rep)) in self.stations.iter().zip(&sol.stations).enumerate() {
            let (now, base) = if rep.conserved {
                (*s, &rep.initial)
            } else {
                let now = self.st_grav[i]
                    .propagate(s, *t_s, sol.mission_time_s - t_s)
                    .map_err(|source| EngineError::Station {
                        station: self.plan.scn.stations[i].name.clone(),
                        source,
                    })?;
                (now, &rep.reference)
            };
            energy_sq += (sol.gravity.energy_km2_s2(&now) - base.xi_km2_s2).powi(2);
        }
        Ok(energy_sq.sqrt())
    }
}

impl Walk for Flown<'_, '_> {
    /// A maintenance burn of a campaign: its planned velocity change.
    fn burn(&mut self, k: usize) -> Result<(), EngineError> {
        let b = &self.plan.sol.burns[k];
        let (t, st) = self.stations[b.station];
        let now = self.st_grav[b.station]
            .propagate(&st, t, b.time_s - t)
            .map_err(burn_error)?;
        let burned = State {
            r_km: now.r_km,
            v_km_s: now.v_km_s + (b.after.v_km_s - b.before.v_km_s),
        };
        self.stations[b.station] = (b.time_s, burned);
        Ok(())
    }

    fn correct(&mut self, j: usize, b: usize) -> Result<(), EngineError> {
        let plan = self.plan;
        let Some(c) = &plan.spec.correction else {
            return Ok(());
        };
        let (throw, catch) = plan.throws.pairs[j];
        let (tk, time_s) = (plan.schedule.times[j][b], catch.event.time_s);
        let fail = |err| transfer_error(plan.scn, &catch.event, err);
        let target = match c.aim {
            Aim::Plan => catch_point_km(plan.scn, catch),
            Aim::Station => {
                // The catcher's estimated state now, flown through the changes planned
                // at it before the catch.
                let cat = catch.event.station;
                let (t_st, st) = self.stations[cat];
                let now = self.st_grav[cat]
                    .propagate(&st, t_st, tk - t_st)
                    .map_err(fail)?;
                let nav = plan.spec.navigation_of_station(cat);
                let known = estimate(&now, &nav, &mut self.rng);
                let changes = &plan.schedule.changes[j][b];
                let centre = predict(plan.sol, self.st_grav[cat], &known, (tk, time_s), changes)
                    .map_err(fail)?
                    .r_km;
                // A tether's tip sits where the plan points its arm.
                centre + (catch_point_km(plan.scn, catch) - catch.station_before.r_km)
            }
        };
        let payload_grav = self.payload_grav(throw);
        let nav = plan.spec.navigation_of_payload(throw.event.payload);
        let Some(f) = self.flights.get(&j) else {
            return Ok(());
        };
        let (t0, state0) = (f.t_s, f.state);
        let now = payload_grav.propagate(&state0, t0, tk - t0).map_err(fail)?;
        let known = estimate(&now, &nav, &mut self.rng);
        let v_new = payload_grav
            .reaim(&known, tk, &target, time_s - tk)
            .map_err(fail)?;
        let planned = v_new - known.v_km_s;
        let fixed = normal3(&mut self.rng);
        let own = normal3(&mut self.rng);
        let burn = planned + c.execution_error(&planned, fixed.into(), own.into());
        if self.keep_legs {
            self.legs.push((t0, tk, state0));
        }
        if let Some(f) = self.flights.get_mut(&j) {
            f.dv_km_s += burn.norm();
            f.t_s = tk;
            f.state = State {
                r_km: now.r_km,
                v_km_s: now.v_km_s + burn,
            };
        }
        Ok(())
    }

    fn throw(&mut self, e: usize) -> Result<(), EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (before, station_grav) = self.arrive(ev)?;
        let (station, time_s) = (ev.event.station, ev.event.time_s);
        if let Some(tip) = Tip::of(plan.scn, ev) {
            return self.toss(e, &tip, &before, station_grav);
        }
        let Some(j) = plan.throws.index(e) else {
            self.stations[station] = (time_s, before);
            return Ok(());
        };
        let catch = plan.throws.pairs[j].1;
        let tof_s = catch.event.time_s - time_s;
        // The operator aims from the station's state: the plan's velocity relative to the
        // station, re-aimed at the planned catch point.
        let planned_rel = ev.payload_v_after_km_s - ev.station_before.v_km_s;
        let guess = State {
            r_km: before.r_km,
            v_km_s: before.v_km_s + planned_rel,
        };
        let aimed = self
            .payload_grav(ev)
            .reaim(&guess, time_s, &catch_point_km(plan.scn, catch), tof_s)
            .map_err(|err| self.fail(ev, err))?;
        let errors = plan.spec.errors_of(station);
        let delay_s = errors.release_s * self.rng.sample::<f64, _>(StandardNormal);
        let z = normal3(&mut self.rng);
        let released = if delay_s != 0.0 {
            station_grav
                .propagate(&before, time_s, delay_s)
                .map_err(|err| self.fail(ev, err))?
        } else {
            before
        };
        let err_rsw = Vec3::new(
            errors.velocity_km_s[0] * z[0],
            errors.velocity_km_s[1] * z[1],
            errors.velocity_km_s[2] * z[2],
        );
        let v_p = released.v_km_s
            + (aimed - before.v_km_s)
            + rsw_rotation(&released).transpose() * err_rsw;
        // The station recoils from the velocity the payload actually has.
        let v_s = Exchange::of(&ev.event, ev.payload_mass_kg).recoil(released.v_km_s, v_p);
        let t_s = time_s + delay_s;
        self.stations[station] = (
            t_s,
            State {
                r_km: released.r_km,
                v_km_s: v_s,
            },
        );
        let state = State {
            r_km: released.r_km,
            v_km_s: v_p,
        };
        self.flights.insert(
            j,
            Flight {
                released_s: t_s,
                released: state,
                t_s,
                state,
                dv_km_s: 0.0,
            },
        );
        Ok(())
    }

    fn catch(&mut self, e: usize) -> Result<(), EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (before, _) = self.arrive(ev)?;
        let (station, time_s) = (ev.event.station, ev.event.time_s);
        let tip = Tip::of(plan.scn, ev);
        let flight = plan
            .throws
            .index(e)
            .and_then(|j| Some((j, self.flights.remove(&j)?)));
        let arrived = match flight {
            Some((j, f)) => Some(self.judge(e, j, f, &before, tip.as_ref())?),
            None => None,
        };
        if let Some(tip) = tip {
            return self.tip_catch(e, &tip, &before, arrived);
        }
        let Some(arrived) = arrived else {
            self.stations[station] = (time_s, before);
            return Ok(());
        };
        // The catch takes the momentum the payload brings.
        let v_s = Exchange::of(&ev.event, ev.payload_mass_kg).merge(before.v_km_s, arrived.v_km_s);
        self.stations[station] = (
            time_s,
            State {
                r_km: before.r_km,
                v_km_s: v_s,
            },
        );
        Ok(())
    }
}

impl Flown<'_, '_> {
    /// Throw `j`'s flight `f` ends at catch `e`, the catcher at `before`: its miss and
    /// relative-velocity error from the point caught at (the station's centre, or a
    /// tether's tip spinning as the sample left it), judged against the envelope, with
    /// and without the corrections; the payload's state as it arrives.
    fn judge(
        &mut self,
        e: usize,
        j: usize,
        f: Flight,
        before: &State,
        tip: Option<&Tip>,
    ) -> Result<State, EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (station, time_s) = (ev.event.station, ev.event.time_s);
        let payload_grav = self.payload_grav(ev);
        let open = payload_grav
            .propagate(&f.released, f.released_s, time_s - f.released_s)
            .map_err(|err| self.fail(ev, err))?;
        if self.keep_legs {
            self.legs.push((f.t_s, time_s, f.state));
        }
        let arrived = payload_grav
            .propagate(&f.state, f.t_s, time_s - f.t_s)
            .map_err(|err| self.fail(ev, err))?;
        let rot = rsw_rotation(before);
        // The point caught at, and the relative velocity the catcher expects there.
        let (point, expected) = match tip {
            Some(tip) => (
                tip.spun(self.spins[station]).tip(before, &tip.pointing),
                Vec3::zeros(),
            ),
            None => (*before, ev.payload_v_before_km_s - ev.station_before.v_km_s),
        };
        let envelope = envelope_at(plan.scn, plan.spec, station);
        let judge = |p: &State| -> (Vec3, Vec3, bool) {
            let miss = rot * (p.r_km - point.r_km);
            let speed = rot * ((p.v_km_s - point.v_km_s) - expected);
            let ok = miss.norm() <= envelope.radius_km && speed.norm() <= envelope.speed_km_s;
            (miss, speed, ok)
        };
        let (miss_km, speed_km_s, caught) = judge(&arrived);
        let (open_miss_km, _, open_caught) = judge(&open);
        self.catches[j] = Some(CatchSample {
            miss_km,
            speed_km_s,
            caught,
            open_miss_km,
            open_caught,
            correction_dv_km_s: f.dv_km_s,
        });
        Ok(arrived)
    }
}

/// What a body at `state` believes its state is: the truth plus a fresh navigation error
/// on its own R, S, W axes.
fn estimate(state: &State, nav: &Navigation, rng: &mut ChaCha8Rng) -> State {
    if nav.is_exact() {
        return *state;
    }
    let rot_t = rsw_rotation(state).transpose();
    let (zr, zv) = (normal3(rng), normal3(rng));
    State {
        r_km: state.r_km + rot_t * zr * nav.position_km,
        v_km_s: state.v_km_s + rot_t * zv * nav.velocity_km_s,
    }
}
