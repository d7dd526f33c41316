//! One Monte Carlo sample: the mission flown with its own errors, event by event, each
//! throw re-aimed from the states the sample reached.

use super::DispersionSpec;
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::exchange::Exchange;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};
use crate::engine::walk::{Step, Throws, Walk, burn_error, timeline, transfer_error, walk};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::HashMap;

/// What the samples share: the plan's events and maintenance burns in time order, and
/// which catch ends which throw.
pub(super) struct Plan<'a> {
    pub scn: &'a Scenario,
    pub sol: &'a Solution,
    pub spec: &'a DispersionSpec,
    /// The plan's throws with their catches, in order: a sample's catches follow them.
    pub throws: Throws<'a>,
    timeline: Vec<Step>,
}

impl<'a> Plan<'a> {
    pub fn new(scn: &'a Scenario, sol: &'a Solution, spec: &'a DispersionSpec) -> Self {
        Self {
            scn,
            sol,
            spec,
            throws: Throws::of(sol),
            timeline: timeline(sol),
        }
    }
}

/// One catch of one sample.
pub(super) struct CatchSample {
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

struct Flight {
    throw_time_s: f64,
    t_s: f64,
    state: State,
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
        flights: HashMap::new(),
        catches: (0..plan.throws.len()).map(|_| None).collect(),
        legs: Vec::new(),
    };
    walk(&mut sample, plan.timeline.iter().copied())?;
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

    fn throw(&mut self, e: usize) -> Result<(), EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (before, station_grav) = self.arrive(ev)?;
        let (station, time_s) = (ev.event.station, ev.event.time_s);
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
            .reaim(&guess, time_s, &catch.station_before.r_km, tof_s)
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
                throw_time_s: time_s,
                t_s,
                state,
            },
        );
        Ok(())
    }

    fn catch(&mut self, e: usize) -> Result<(), EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (before, _) = self.arrive(ev)?;
        let (station, time_s) = (ev.event.station, ev.event.time_s);
        let flight = plan
            .throws
            .index(e)
            .and_then(|j| Some((j, self.flights.remove(&j)?)));
        let Some((j, f)) = flight else {
            self.stations[station] = (time_s, before);
            return Ok(());
        };
        let payload_grav = self.payload_grav(ev);
        let open = payload_grav
            .propagate(&f.state, f.t_s, time_s - f.t_s)
            .map_err(|err| self.fail(ev, err))?;
        let (mut state, mut t) = (f.state, f.t_s);
        let mut dv_total = 0.0;
        if let Some(c) = &plan.spec.correction {
            for &frac in &c.at {
                let tk = f.throw_time_s + frac * (time_s - f.throw_time_s);
                let now = payload_grav
                    .propagate(&state, t, tk - t)
                    .map_err(|err| self.fail(ev, err))?;
                let v_new = payload_grav
                    .reaim(&now, tk, &ev.station_before.r_km, time_s - tk)
                    .map_err(|err| self.fail(ev, err))?;
                let burn = v_new - now.v_km_s + normal3(&mut self.rng) * c.error_km_s;
                dv_total += burn.norm();
                if self.keep_legs {
                    self.legs.push((t, tk, state));
                }
                state = State {
                    r_km: now.r_km,
                    v_km_s: now.v_km_s + burn,
                };
                t = tk;
            }
        }
        if self.keep_legs {
            self.legs.push((t, time_s, state));
        }
        let arrived = payload_grav
            .propagate(&state, t, time_s - t)
            .map_err(|err| self.fail(ev, err))?;
        let rot = rsw_rotation(&before);
        let planned_rel = ev.payload_v_before_km_s - ev.station_before.v_km_s;
        let envelope = plan.spec.envelope_of(station);
        let judge = |p: &State| -> (Vec3, Vec3, bool) {
            let miss = rot * (p.r_km - before.r_km);
            let speed = rot * ((p.v_km_s - before.v_km_s) - planned_rel);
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
            correction_dv_km_s: dv_total,
        });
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
