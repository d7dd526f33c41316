//! One Monte Carlo sample: the mission flown with its own errors, event by event, each
//! throw re-aimed from the states the sample reached.

use super::DispersionSpec;
use super::events::{throws, timeline, transfer_error};
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::plan::EventKind;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};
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
    /// The plan's throws, (ejection, catch), in order: a sample's catches follow it.
    pub throws: Vec<(&'a EventRecord, &'a EventRecord)>,
    catch_index: HashMap<(usize, usize), usize>,
    /// Events (`Ok`) and maintenance burns (`Err`, the burn's index) in time order.
    timeline: Vec<Result<&'a EventRecord, usize>>,
}

impl<'a> Plan<'a> {
    pub fn new(scn: &'a Scenario, sol: &'a Solution, spec: &'a DispersionSpec) -> Self {
        let throws = throws(sol);
        let catch_index = throws
            .iter()
            .enumerate()
            .map(|(k, (t, _))| ((t.payload, t.op), k))
            .collect();
        Self {
            scn,
            sol,
            spec,
            throws,
            catch_index,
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
    let (scn, sol, spec) = (plan.scn, plan.sol, plan.spec);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let grav = sol.gravity;
    let mut stations: Vec<(f64, State)> = sol
        .station_segments
        .iter()
        .map(|s| (s[0].t0_s, s[0].start))
        .collect();
    // Each station's dynamics (its drag, with what it carries).
    let mut st_grav: Vec<Gravity> = sol
        .station_segments
        .iter()
        .map(|s| grav.with_ballistic(s[0].ballistic_m2_kg))
        .collect();
    let mut flights: HashMap<usize, Flight> = HashMap::new();
    let mut catches: Vec<Option<CatchSample>> = (0..plan.throws.len()).map(|_| None).collect();
    let mut legs = Vec::new();
    let fail = |ev: &EventRecord, source: AstroError| transfer_error(scn, ev, source);
    for item in &plan.timeline {
        let ev = match item {
            Ok(ev) => *ev,
            Err(k) => {
                // A maintenance burn of a campaign: its planned velocity change.
                let b = &sol.burns[*k];
                let (t, st) = stations[b.station];
                let now = st_grav[b.station]
                    .propagate(&st, t, b.time_s - t)
                    .map_err(|e| {
                        EngineError::Settings(format!("a restore burn cannot be flown: {e}"))
                    })?;
                let burned = State {
                    r_km: now.r_km,
                    v_km_s: now.v_km_s + (b.after.v_km_s - b.before.v_km_s),
                };
                stations[b.station] = (b.time_s, burned);
                continue;
            }
        };
        let (t_st, st) = stations[ev.station];
        let station_grav = st_grav[ev.station];
        let before = station_grav
            .propagate(&st, t_st, ev.time_s - t_st)
            .map_err(|e| fail(ev, e))?;
        st_grav[ev.station] = grav.with_ballistic(ev.station_ballistic_after_m2_kg);
        let payload_grav = grav.with_ballistic(scn.payload_ballistic_m2_kg(ev.payload));
        let Some(&j) = plan.catch_index.get(&(ev.payload, ev.op)) else {
            stations[ev.station] = (ev.time_s, before);
            continue;
        };
        match ev.kind {
            EventKind::Ejection => {
                let catch = plan.throws[j].1;
                let tof_s = catch.time_s - ev.time_s;
                // The operator aims from the station's state: the plan's velocity relative
                // to the station, re-aimed at the planned catch point.
                let planned_rel = ev.payload_v_after_km_s - ev.station_before.v_km_s;
                let guess = State {
                    r_km: before.r_km,
                    v_km_s: before.v_km_s + planned_rel,
                };
                let aimed = payload_grav
                    .reaim(&guess, ev.time_s, &catch.station_before.r_km, tof_s)
                    .map_err(|e| fail(ev, e))?;
                let errors = spec.errors_of(ev.station);
                let delay_s = errors.release_s * rng.sample::<f64, _>(StandardNormal);
                let z = normal3(&mut rng);
                let released = if delay_s != 0.0 {
                    station_grav
                        .propagate(&before, ev.time_s, delay_s)
                        .map_err(|e| fail(ev, e))?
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
                let v_s = (released.v_km_s * ev.station_mass_before_kg - v_p * ev.payload_mass_kg)
                    / ev.station_mass_after_kg;
                let t_s = ev.time_s + delay_s;
                stations[ev.station] = (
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
                flights.insert(
                    j,
                    Flight {
                        throw_time_s: ev.time_s,
                        t_s,
                        state,
                    },
                );
            }
            EventKind::Attachment => {
                let Some(f) = flights.remove(&j) else {
                    stations[ev.station] = (ev.time_s, before);
                    continue;
                };
                let open = payload_grav
                    .propagate(&f.state, f.t_s, ev.time_s - f.t_s)
                    .map_err(|e| fail(ev, e))?;
                let mut state = f.state;
                let mut t = f.t_s;
                let mut dv_total = 0.0;
                if let Some(c) = &spec.correction {
                    for &frac in &c.at {
                        let tk = f.throw_time_s + frac * (ev.time_s - f.throw_time_s);
                        let now = payload_grav
                            .propagate(&state, t, tk - t)
                            .map_err(|e| fail(ev, e))?;
                        let v_new = payload_grav
                            .reaim(&now, tk, &ev.station_before.r_km, ev.time_s - tk)
                            .map_err(|e| fail(ev, e))?;
                        let burn = v_new - now.v_km_s + normal3(&mut rng) * c.error_km_s;
                        dv_total += burn.norm();
                        if keep_legs {
                            legs.push((t, tk, state));
                        }
                        state = State {
                            r_km: now.r_km,
                            v_km_s: now.v_km_s + burn,
                        };
                        t = tk;
                    }
                }
                if keep_legs {
                    legs.push((t, ev.time_s, state));
                }
                let arrived = payload_grav
                    .propagate(&state, t, ev.time_s - t)
                    .map_err(|e| fail(ev, e))?;
                let rot = rsw_rotation(&before);
                let planned_rel = ev.payload_v_before_km_s - ev.station_before.v_km_s;
                let envelope = spec.envelope_of(ev.station);
                let judge = |p: &State| -> (Vec3, Vec3, bool) {
                    let miss = rot * (p.r_km - before.r_km);
                    let speed = rot * ((p.v_km_s - before.v_km_s) - planned_rel);
                    let ok =
                        miss.norm() <= envelope.radius_km && speed.norm() <= envelope.speed_km_s;
                    (miss, speed, ok)
                };
                let (miss_km, speed_km_s, caught) = judge(&arrived);
                let (open_miss_km, _, open_caught) = judge(&open);
                catches[j] = Some(CatchSample {
                    miss_km,
                    speed_km_s,
                    caught,
                    open_miss_km,
                    open_caught,
                    correction_dv_km_s: dv_total,
                });
                // The catch takes the momentum the payload brings.
                let v_s = (before.v_km_s * ev.station_mass_before_kg
                    + arrived.v_km_s * ev.payload_mass_kg)
                    / ev.station_mass_after_kg;
                stations[ev.station] = (
                    ev.time_s,
                    State {
                        r_km: before.r_km,
                        v_km_s: v_s,
                    },
                );
            }
        }
    }
    // The energy the solution's costs use. Conserved along every arc (two-body, J2, zonal
    // N), any epoch after the last event gives it; under drag or the Moon and Sun it is
    // taken at the mission time, against the event-free reference at that time, as the
    // plan's cost is.
    let mut energy_sq = 0.0;
    for (i, ((t_s, s), rep)) in stations.iter().zip(&sol.stations).enumerate() {
        let (now, base) = if rep.conserved {
            (*s, &rep.initial)
        } else {
            let now = st_grav[i]
                .propagate(s, *t_s, sol.mission_time_s - t_s)
                .map_err(|source| EngineError::Station {
                    station: scn.stations[i].name.clone(),
                    source,
                })?;
            (now, &rep.reference)
        };
        energy_sq += (grav.energy_km2_s2(&now) - base.xi_km2_s2).powi(2);
    }
    let energy_km2_s2 = energy_sq.sqrt();
    Ok(Sample {
        catches,
        energy_km2_s2,
        legs,
    })
}
