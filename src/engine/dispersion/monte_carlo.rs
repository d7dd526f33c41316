//! The Monte Carlo: every sample perturbs every throw and correction independently and
//! flies the whole mission, re-aiming each later throw from the states it reached.

use super::DispersionSpec;
use super::linear::throws;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::plan::EventKind;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{EventRecord, Solution};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The largest number of samples one run may ask for.
pub const MAX_SAMPLES: usize = 10_000_000;

/// How many samples, from which seed, and which share of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleOptions {
    /// Samples in all (over every shard).
    pub samples: usize,
    /// The seed: sample i draws from the ChaCha8 stream i of this seed, so a sample's
    /// numbers do not depend on the threads or shards that run it.
    pub seed: u64,
    /// This run's shard, (k, n) with 1 <= k <= n: samples k-1, k-1+n, ... (None: all).
    pub shard: Option<(usize, usize)>,
}

impl SampleOptions {
    /// The indices of the samples this run flies.
    pub fn indices(&self) -> Vec<usize> {
        match self.shard {
            None => (0..self.samples).collect(),
            Some((k, n)) => (k - 1..self.samples).step_by(n).collect(),
        }
    }
}

/// One catch over the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CatchStats {
    /// Payload index.
    pub payload: usize,
    /// Operation index, from 0.
    pub op: usize,
    /// Sample standard deviation of the miss along the catcher's R, S, W, km (as flown,
    /// with the corrections if any).
    pub miss_sigma_km: [f64; 3],
    /// Its sample mean, km.
    pub miss_mean_km: [f64; 3],
    /// Sample standard deviation of the relative-velocity error, km/s.
    pub speed_sigma_km_s: [f64; 3],
    /// The fraction of samples caught.
    pub pickup: f64,
    /// Its binomial 95 % interval (Wilson's).
    pub pickup_interval: [f64; 2],
    /// The same of the open-loop flight (no corrections), when there are corrections.
    pub open_loop: Option<OpenLoop>,
    /// Mean and 99th percentile of the corrections' delta-v together, km/s.
    pub correction_dv_km_s: Option<[f64; 2]>,
    /// Every sample's miss distance, km (for the histogram; not written out).
    #[serde(skip)]
    pub misses_km: Vec<f64>,
}

/// The open-loop side of a catch with corrections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenLoop {
    /// Sample standard deviation of the miss, km.
    pub miss_sigma_km: [f64; 3],
    /// The fraction of samples that would be caught.
    pub pickup: f64,
    /// Every sample's open-loop miss distance, km (not written out).
    #[serde(skip)]
    pub misses_km: Vec<f64>,
}

/// The network's energy cost over the samples, km^2/s^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyStats {
    /// The plan's.
    pub nominal: f64,
    /// Sample mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// 5th, 50th and 95th percentiles.
    pub percentiles: [f64; 3],
}

/// What the samples showed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarlo {
    /// Samples flown by this run.
    pub samples: usize,
    /// The seed.
    pub seed: u64,
    /// Every catch, in the order of its throw.
    pub throws: Vec<CatchStats>,
    /// The fraction of samples in which every catch succeeded.
    pub pickup: f64,
    /// Its binomial 95 % interval.
    pub pickup_interval: [f64; 2],
    /// The energy cost.
    pub energy: EnergyStats,
    /// A few samples' payload flights (start time, state after the throw), for the cloud
    /// of trajectories around the plan; not written out.
    #[serde(skip)]
    pub flights: Vec<Vec<(f64, State)>>,
}

/// How many samples keep their flights for the cloud.
const CLOUD_SAMPLES: usize = 64;

struct CatchSample {
    miss_km: Vec3,
    speed_km_s: Vec3,
    caught: bool,
    open_miss_km: Vec3,
    open_caught: bool,
    correction_dv_km_s: f64,
}

struct Sample {
    catches: Vec<CatchSample>,
    energy_km2_s2: f64,
    flights: Vec<(f64, State)>,
}

struct Flight {
    throw_time_s: f64,
    t_s: f64,
    state: State,
}

/// Flies the samples of `opts` of the mission `sol` under the errors of `spec`.
/// `tick` is called once per sample flown (for a progress bar).
pub fn monte_carlo(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    opts: &SampleOptions,
    tick: &(dyn Fn() + Sync),
) -> Result<MonteCarlo, EngineError> {
    let indices = opts.indices();
    let samples: Vec<Sample> = indices
        .par_iter()
        .map(|&i| {
            let s = fly(scn, sol, spec, opts.seed, i);
            tick();
            s
        })
        .collect::<Result<_, _>>()?;
    Ok(summarise(sol, &samples, opts.seed))
}

fn normal3(rng: &mut ChaCha8Rng) -> Vec3 {
    Vec3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

/// One sample: the events in plan order, each from the states this sample reached.
fn fly(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    seed: u64,
    index: usize,
) -> Result<Sample, EngineError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let grav = sol.gravity;
    let mut stations: Vec<(f64, State)> = sol
        .station_segments
        .iter()
        .map(|s| (s[0].t0_s, s[0].start))
        .collect();
    let catch_of: HashMap<(usize, usize), &EventRecord> = throws(sol)
        .into_iter()
        .map(|(t, c)| ((t.payload, t.op), c))
        .collect();
    let mut flights: HashMap<(usize, usize), Flight> = HashMap::new();
    let mut catches = Vec::new();
    let mut kept = Vec::new();
    let fail = |ev: &EventRecord, source: AstroError| EngineError::Transfer {
        payload: scn.payloads[ev.payload].name.clone(),
        index: Some(ev.payload),
        op: ev.op + 1,
        time_s: ev.time_s,
        source,
    };
    for ev in &sol.events {
        let (t_st, st) = stations[ev.station];
        let before = grav
            .propagate(&st, ev.time_s - t_st)
            .map_err(|e| fail(ev, e))?;
        match ev.kind {
            EventKind::Ejection => {
                let Some(catch) = catch_of.get(&(ev.payload, ev.op)) else {
                    continue;
                };
                let tof_s = catch.time_s - ev.time_s;
                // The operator aims from the station's state: the plan's velocity relative
                // to the station, re-aimed at the planned catch point.
                let planned_rel = ev.payload_v_after_km_s - ev.station_before.v_km_s;
                let guess = State {
                    r_km: before.r_km,
                    v_km_s: before.v_km_s + planned_rel,
                };
                let aimed = grav
                    .reaim(&guess, &catch.station_before.r_km, tof_s)
                    .map_err(|e| fail(ev, e))?;
                let errors = spec.errors_of(ev.station);
                let delay_s = errors.release_s * rng.sample::<f64, _>(StandardNormal);
                let z = normal3(&mut rng);
                let released = if delay_s != 0.0 {
                    grav.propagate(&before, delay_s).map_err(|e| fail(ev, e))?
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
                let m_p = ev.payload_mass_kg;
                let v_s = (released.v_km_s * ev.station_mass_before_kg - v_p * m_p)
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
                if index < CLOUD_SAMPLES {
                    kept.push((t_s, state));
                }
                flights.insert(
                    (ev.payload, ev.op),
                    Flight {
                        throw_time_s: ev.time_s,
                        t_s,
                        state,
                    },
                );
            }
            EventKind::Attachment => {
                let Some(f) = flights.remove(&(ev.payload, ev.op)) else {
                    stations[ev.station] = (ev.time_s, before);
                    continue;
                };
                let open = grav
                    .propagate(&f.state, ev.time_s - f.t_s)
                    .map_err(|e| fail(ev, e))?;
                let mut state = f.state;
                let mut t = f.t_s;
                let mut dv_total = 0.0;
                if let Some(c) = &spec.correction {
                    for &frac in &c.at {
                        let tk = f.throw_time_s + frac * (ev.time_s - f.throw_time_s);
                        let now = grav.propagate(&state, tk - t).map_err(|e| fail(ev, e))?;
                        let v_new = grav
                            .reaim(&now, &ev.station_before.r_km, ev.time_s - tk)
                            .map_err(|e| fail(ev, e))?;
                        let burn = v_new - now.v_km_s + normal3(&mut rng) * c.error_km_s;
                        dv_total += burn.norm();
                        state = State {
                            r_km: now.r_km,
                            v_km_s: now.v_km_s + burn,
                        };
                        t = tk;
                    }
                }
                let arrived = grav
                    .propagate(&state, ev.time_s - t)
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
                catches.push(CatchSample {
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
    // The energy the solution's costs use: conserved along every arc (under J2 with its
    // potential term), so any epoch after the last event gives it.
    let energy_km2_s2 = stations
        .iter()
        .zip(&sol.stations)
        .map(|((_, s), rep)| (grav.energy_km2_s2(s) - rep.initial.xi_km2_s2).powi(2))
        .sum::<f64>()
        .sqrt();
    Ok(Sample {
        catches,
        energy_km2_s2,
        flights: kept,
    })
}

/// Wilson's 95 % interval of a binomial fraction.
pub fn wilson_interval(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (nf, p, z) = (n as f64, k as f64 / n as f64, 1.959_963_984_540_054);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / (1.0 + z2 / nf);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

fn mean_sigma(xs: impl Iterator<Item = Vec3> + Clone, n: usize) -> ([f64; 3], [f64; 3]) {
    let nf = n as f64;
    let mean = xs.clone().fold(Vec3::zeros(), |a, x| a + x) / nf;
    let var = xs.fold(Vec3::zeros(), |a, x| {
        a + (x - mean).component_mul(&(x - mean))
    }) / (nf - 1.0).max(1.0);
    (mean.into(), var.map(f64::sqrt).into())
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

fn summarise(sol: &Solution, samples: &[Sample], seed: u64) -> MonteCarlo {
    let n = samples.len();
    let rows = throws(sol);
    let corrected = samples
        .iter()
        .any(|s| s.catches.iter().any(|c| c.correction_dv_km_s > 0.0));
    let stats = rows
        .iter()
        .enumerate()
        .map(|(k, (t, _))| {
            let col = || samples.iter().map(move |s| &s.catches[k]);
            let (miss_mean, miss_sigma) = mean_sigma(col().map(|c| c.miss_km), n);
            let (_, speed_sigma) = mean_sigma(col().map(|c| c.speed_km_s), n);
            let hits = col().filter(|c| c.caught).count();
            let open_loop = corrected.then(|| OpenLoop {
                miss_sigma_km: mean_sigma(col().map(|c| c.open_miss_km), n).1,
                pickup: col().filter(|c| c.open_caught).count() as f64 / n.max(1) as f64,
                misses_km: col().map(|c| c.open_miss_km.norm()).collect(),
            });
            let correction_dv_km_s = corrected.then(|| {
                let mut dv: Vec<f64> = col().map(|c| c.correction_dv_km_s).collect();
                dv.sort_by(f64::total_cmp);
                [
                    dv.iter().sum::<f64>() / n.max(1) as f64,
                    percentile(&dv, 0.99),
                ]
            });
            CatchStats {
                payload: t.payload,
                op: t.op,
                miss_sigma_km: miss_sigma,
                miss_mean_km: miss_mean,
                speed_sigma_km_s: speed_sigma,
                pickup: hits as f64 / n.max(1) as f64,
                pickup_interval: wilson_interval(hits, n),
                open_loop,
                correction_dv_km_s,
                misses_km: col().map(|c| c.miss_km.norm()).collect(),
            }
        })
        .collect();
    let all = samples
        .iter()
        .filter(|s| s.catches.iter().all(|c| c.caught))
        .count();
    let mut energy: Vec<f64> = samples.iter().map(|s| s.energy_km2_s2).collect();
    let mean = energy.iter().sum::<f64>() / n.max(1) as f64;
    let std =
        (energy.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0).max(1.0)).sqrt();
    energy.sort_by(f64::total_cmp);
    MonteCarlo {
        samples: n,
        seed,
        throws: stats,
        pickup: all as f64 / n.max(1) as f64,
        pickup_interval: wilson_interval(all, n),
        energy: EnergyStats {
            nominal: sol.costs.energy_km2_s2,
            mean,
            std,
            percentiles: [
                percentile(&energy, 0.05),
                percentile(&energy, 0.5),
                percentile(&energy, 0.95),
            ],
        },
        flights: samples
            .iter()
            .take(CLOUD_SAMPLES)
            .map(|s| s.flights.clone())
            .collect(),
    }
}
