//! The Monte Carlo: every sample perturbs every throw and correction independently and
//! flies the whole mission, re-aiming each later throw from the states it reached.

use super::DispersionSpec;
use super::sampling::{CatchSample, Plan, Sample, fly};
use super::stats::{Moments, percentile, wilson_interval};
use crate::astro::State;
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::{Solution, ThrowId};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The largest number of samples one run may ask for.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The most catch samples (samples times catches) one run keeps: 8 bytes each, so at
/// most 400 MB.
pub const MAX_CATCH_SAMPLES: usize = 50_000_000;

/// Samples flown in parallel at once; their statistics are gathered in index order, so
/// the result does not depend on the threads.
const CHUNK: usize = 2048;

/// How many samples keep their misses for the Rerun cloud.
const CLOUD_MISSES: usize = 2000;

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
    /// Which throw: payload, operation, stations, time and time of flight.
    #[serde(flatten)]
    pub throw: ThrowId,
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
    pub misses_km: Vec<f32>,
    /// The first samples' misses on the catcher's R, S, W axes, km (for the Rerun
    /// cloud; not written out).
    #[serde(skip)]
    pub cloud_km: Vec<[f32; 3]>,
}

/// The open-loop side of a catch with corrections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenLoop {
    /// Sample standard deviation of the miss, km.
    pub miss_sigma_km: [f64; 3],
    /// The fraction of samples that would be caught.
    pub pickup: f64,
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
    /// Samples in all, over every shard.
    pub samples_total: usize,
    /// This run's shard (k, n), if it flew one.
    pub shard: Option<(usize, usize)>,
    /// The seed.
    pub seed: u64,
    /// Every catch, in the order of its throw.
    pub throws: Vec<CatchStats>,
    /// The fraction of samples in which every catch succeeded.
    pub pickup: f64,
    /// Its binomial 95 % interval.
    pub pickup_interval: [f64; 2],
    /// A campaign's cycles: the fraction of samples in which every catch of the cycle
    /// succeeded (empty for a single mission).
    #[serde(default)]
    pub cycles: Vec<SampledCycle>,
    /// The energy cost (over the samples that were flown to the end).
    pub energy: EnergyStats,
    /// Samples that could not be flown to the end (their catches after the failure count
    /// as missed), and the first failure's reason.
    pub failed: usize,
    /// Why the first failed sample failed (its index and the error).
    pub first_failure: Option<(usize, String)>,
    /// A digest of the plan and of the dispersion settings the samples flew: shards of
    /// other missions are never merged.
    pub plan_digest: String,
    /// The first samples' legs of flight (start time, end time, state at the start), for
    /// the cloud of trajectories around the plan; not written out.
    #[serde(skip)]
    pub legs: Vec<Vec<(f64, f64, State)>>,
}

/// One cycle of a campaign in the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledCycle {
    /// The cycle, from 0.
    pub cycle: usize,
    /// The fraction of samples that caught every catch of the cycle.
    pub pickup: f64,
    /// Its binomial 95 % interval.
    pub pickup_interval: [f64; 2],
}

/// How many samples keep their flights for the cloud of trajectories.
const CLOUD_SAMPLES: usize = 64;

/// What sees every sample as it is flown, in index order: its index and its catches (in
/// the order of the plan's throws), or why it could not be flown. An error it returns ends
/// the Monte Carlo with that error.
pub type SampleSink<'s> =
    dyn FnMut(usize, Result<&[Option<CatchSample>], &str>) -> Result<(), String> + 's;

/// Flies the samples of `opts` of the mission `sol` under the errors of `spec`.
/// `tick` is called once per sample flown (for a progress bar).
pub fn monte_carlo(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    opts: &SampleOptions,
    tick: &(dyn Fn() + Sync),
) -> Result<MonteCarlo, EngineError> {
    monte_carlo_with(scn, sol, spec, opts, tick, &mut |_, _| Ok(()))
}

/// [`monte_carlo`], each sample also shown to `sink` as it is flown (for a table of the
/// samples written as they come, whatever their number).
pub fn monte_carlo_with(
    scn: &Scenario,
    sol: &Solution,
    spec: &DispersionSpec,
    opts: &SampleOptions,
    tick: &(dyn Fn() + Sync),
    sink: &mut SampleSink,
) -> Result<MonteCarlo, EngineError> {
    let plan = Plan::new(scn, sol, spec)?;
    let indices = opts.indices();
    if opts.samples > MAX_SAMPLES
        || indices.len().saturating_mul(plan.throws.len()) > MAX_CATCH_SAMPLES
    {
        return Err(EngineError::Settings(format!(
            "{} samples of {} catches are over relay's limits ({MAX_SAMPLES} samples, {MAX_CATCH_SAMPLES} catches sampled in all): fly fewer, or split them with --shard",
            indices.len(),
            plan.throws.len()
        )));
    }
    let mut acc = Accumulator::new(&plan, indices.len());
    for chunk in indices.chunks(CHUNK) {
        if crate::astro::interrupt::requested() {
            return Err(EngineError::Interrupted);
        }
        let samples: Vec<Result<Sample, EngineError>> = chunk
            .par_iter()
            .map(|&i| {
                let s = fly(&plan, opts.seed, i, i < CLOUD_SAMPLES);
                tick();
                s
            })
            .collect();
        // A sample that cannot be flown (a perturbed throw with no arc to its catch, a
        // body brought down) is counted, its catches missed; the others stand.
        if crate::astro::interrupt::requested() {
            return Err(EngineError::Interrupted);
        }
        for (&i, s) in chunk.iter().zip(samples) {
            let shown = match s {
                Ok(s) => {
                    let shown = sink(i, Ok(&s.catches));
                    acc.add(s);
                    shown
                }
                Err(e) => {
                    let why = e.to_string();
                    let shown = sink(i, Err(&why));
                    acc.add_failed(i, why);
                    shown
                }
            };
            shown.map_err(EngineError::Settings)?;
        }
    }
    Ok(acc.finish(&plan, sol, opts, plan_digest(scn, sol, spec)))
}

/// A digest (SHA-256, hex) of what a Monte Carlo flies: the network's names and masses,
/// every event of the plan (kind, payload, operation, station, time to the microsecond)
/// and the dispersion settings. Two shards with one digest sampled the same mission.
pub fn plan_digest(scn: &Scenario, sol: &Solution, spec: &DispersionSpec) -> String {
    use sha2::{Digest, Sha256};
    use std::fmt::Write;
    let mut text = String::new();
    for st in &scn.stations {
        let _ = writeln!(text, "station {} {:.6e}", st.name, st.mass_kg);
    }
    for p in &scn.payloads {
        let _ = writeln!(text, "payload {} {:.6e}", p.name, p.mass_kg);
    }
    for e in &sol.events {
        let _ = writeln!(
            text,
            "{:?} {} {} {} {:.6}",
            e.event.kind, e.event.payload, e.event.op, e.event.station, e.event.time_s
        );
    }
    let _ = write!(text, "{}", serde_json::to_string(spec).unwrap_or_default());
    Sha256::digest(text.as_bytes())
        .iter()
        .fold(String::new(), |mut hex, b| {
            let _ = write!(hex, "{b:02x}");
            hex
        })
}

#[derive(Default, Clone)]
struct CatchAcc {
    miss: Moments,
    speed: Moments,
    open: Moments,
    hits: usize,
    open_hits: usize,
    misses_km: Vec<f32>,
    dv_km_s: Vec<f32>,
    dv_sum: f64,
    cloud_km: Vec<[f32; 3]>,
}

/// The samples' statistics, gathered one sample at a time in index order.
struct Accumulator {
    n: usize,
    failed: usize,
    first_failure: Option<(usize, String)>,
    catches: Vec<CatchAcc>,
    all_caught: usize,
    /// Each catch's cycle (an index into `cycles`), and each cycle's (cycle, samples
    /// that caught all of it).
    cycle_of: Vec<Option<usize>>,
    cycles: Vec<(usize, usize)>,
    energy: Vec<f64>,
    legs: Vec<Vec<(f64, f64, State)>>,
}

impl Accumulator {
    fn new(plan: &Plan, samples: usize) -> Self {
        let catches = plan.throws.len();
        let mut c = CatchAcc::default();
        c.misses_km.reserve(samples);
        let mut cycles: Vec<(usize, usize)> = Vec::new();
        let cycle_of = plan
            .throws
            .pairs
            .iter()
            .map(|(t, _)| {
                let c = plan.sol.cycle_of(t.event.time_s)?;
                Some(match cycles.iter().position(|(k, _)| *k == c) {
                    Some(i) => i,
                    None => {
                        cycles.push((c, 0));
                        cycles.len() - 1
                    }
                })
            })
            .collect();
        Self {
            n: 0,
            failed: 0,
            first_failure: None,
            catches: vec![c; catches],
            all_caught: 0,
            cycle_of,
            cycles,
            energy: Vec::with_capacity(samples),
            legs: Vec::new(),
        }
    }

    /// A sample that could not be flown: every catch missed.
    fn add_failed(&mut self, index: usize, why: String) {
        self.n += 1;
        self.failed += 1;
        self.first_failure.get_or_insert((index, why));
    }

    fn add(&mut self, s: Sample) {
        self.n += 1;
        let mut all = true;
        let mut cycle_all = vec![true; self.cycles.len()];
        for (k, (acc, c)) in self.catches.iter_mut().zip(&s.catches).enumerate() {
            let caught = c.as_ref().is_some_and(|c| c.caught);
            if let Some(i) = self.cycle_of.get(k).copied().flatten() {
                cycle_all[i] &= caught;
            }
            let Some(c) = c else {
                all = false;
                continue;
            };
            acc.miss.add(&c.miss_km);
            acc.speed.add(&c.speed_km_s);
            acc.open.add(&c.open_miss_km);
            acc.hits += usize::from(c.caught);
            acc.open_hits += usize::from(c.open_caught);
            all &= c.caught;
            acc.misses_km.push(c.miss_km.norm() as f32);
            acc.dv_km_s.push(c.correction_dv_km_s as f32);
            acc.dv_sum += c.correction_dv_km_s;
            if acc.cloud_km.len() < CLOUD_MISSES {
                acc.cloud_km
                    .push([c.miss_km.x as f32, c.miss_km.y as f32, c.miss_km.z as f32]);
            }
        }
        self.all_caught += usize::from(all);
        for (c, all) in self.cycles.iter_mut().zip(cycle_all) {
            c.1 += usize::from(all);
        }
        self.energy.push(s.energy_km2_s2);
        if !s.legs.is_empty() {
            self.legs.push(s.legs);
        }
    }

    fn finish(
        self,
        plan: &Plan,
        sol: &Solution,
        opts: &SampleOptions,
        plan_digest: String,
    ) -> MonteCarlo {
        let n = self.n;
        let corrected = plan.spec.correction.is_some();
        let throws = self
            .catches
            .into_iter()
            .zip(&plan.throws.pairs)
            .map(|(mut a, (t, c))| {
                let correction_dv_km_s = corrected.then(|| {
                    a.dv_km_s.sort_by(f32::total_cmp);
                    let p99 = percentile(&a.dv_km_s, 0.99);
                    [a.dv_sum / n.max(1) as f64, p99]
                });
                CatchStats {
                    throw: ThrowId::of(t, c),
                    miss_sigma_km: a.miss.sigma(),
                    miss_mean_km: a.miss.mean().into(),
                    speed_sigma_km_s: a.speed.sigma(),
                    pickup: a.hits as f64 / n.max(1) as f64,
                    pickup_interval: wilson_interval(a.hits, n),
                    open_loop: corrected.then(|| OpenLoop {
                        miss_sigma_km: a.open.sigma(),
                        pickup: a.open_hits as f64 / n.max(1) as f64,
                    }),
                    correction_dv_km_s,
                    misses_km: a.misses_km,
                    cloud_km: a.cloud_km,
                }
            })
            .collect();
        let mut energy = self.energy;
        let flown = energy.len();
        let mean = energy.iter().sum::<f64>() / flown.max(1) as f64;
        let std = (energy.iter().map(|e| (e - mean).powi(2)).sum::<f64>()
            / (flown as f64 - 1.0).max(1.0))
        .sqrt();
        energy.sort_by(f64::total_cmp);
        let pct = |p: f64| percentile(&energy, p);
        MonteCarlo {
            samples: n,
            samples_total: opts.samples,
            shard: opts.shard,
            seed: opts.seed,
            throws,
            pickup: self.all_caught as f64 / n.max(1) as f64,
            pickup_interval: wilson_interval(self.all_caught, n),
            cycles: {
                let mut cycles: Vec<SampledCycle> = self
                    .cycles
                    .iter()
                    .map(|&(cycle, hits)| SampledCycle {
                        cycle,
                        pickup: hits as f64 / n.max(1) as f64,
                        pickup_interval: wilson_interval(hits, n),
                    })
                    .collect();
                cycles.sort_by_key(|c| c.cycle);
                cycles
            },
            energy: EnergyStats {
                nominal: sol.costs.energy_km2_s2,
                mean,
                std,
                percentiles: [pct(0.05), pct(0.5), pct(0.95)],
            },
            failed: self.failed,
            first_failure: self.first_failure,
            plan_digest,
            legs: self.legs,
        }
    }
}
