//! The `dispersion` object of `relay run --json`: each throw's miss, pickup probability and
//! correction, the mission's, and the Monte Carlo's, in metres and metres per second.

use crate::engine::Scenario;
use crate::engine::dispersion::{DispersionReport, MonteCarlo};
use serde::{Deserialize, Serialize};

/// A correction of one throw.
#[derive(Debug, Clone, Serialize)]
pub struct CorrectionJson {
    /// The first burn's time, s.
    pub time_s: f64,
    /// Every burn's time, s.
    pub times_s: Vec<f64>,
    /// Mean delta-v of the burns together, m/s.
    pub dv_mean_m_s: f64,
    /// Each burn's mean delta-v, m/s.
    pub burns_dv_mean_m_s: Vec<f64>,
    /// The sum of the burns' 99th percentiles, m/s.
    pub dv_p99_m_s: f64,
    /// The mean miss after them along the catcher's R, S, W, m.
    pub miss_mean_m: [f64; 3],
    /// 1-sigma miss after them along the catcher's R, S, W, m.
    pub miss_sigma_m: [f64; 3],
    /// 1-sigma relative-velocity error after them, m/s.
    pub speed_sigma_m_s: [f64; 3],
    /// The pickup probability after them.
    pub pickup: f64,
}

/// One throw and its catch.
#[derive(Debug, Clone, Serialize)]
pub struct ThrowJson {
    /// Payload name.
    pub payload: String,
    /// Operation, from 1.
    pub op: usize,
    /// The throwing station.
    pub from: String,
    /// The catching station.
    pub to: String,
    /// Throw time, s.
    pub time_s: f64,
    /// Time of flight, s.
    pub tof_s: f64,
    /// The mean miss along the catcher's R, S, W, m (what the re-aimed throw leaves of
    /// the plan's own miss).
    pub miss_mean_m: [f64; 3],
    /// 1-sigma miss along the catcher's R, S, W, m.
    pub miss_sigma_m: [f64; 3],
    /// 1-sigma relative-velocity error, m/s.
    pub speed_sigma_m_s: [f64; 3],
    /// The pickup probability, open loop.
    pub pickup: f64,
    /// The corrections, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correction: Option<CorrectionJson>,
}

/// One catch in the Monte Carlo.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SampledThrowJson {
    /// Payload name.
    pub payload: String,
    /// Operation, from 1.
    pub op: usize,
    /// Sample standard deviation of the miss (as flown), m.
    pub miss_sigma_m: [f64; 3],
    /// Sample mean of the miss, m.
    pub miss_mean_m: [f64; 3],
    /// Sample standard deviation of the relative-velocity error (as flown), m/s.
    pub speed_sigma_m_s: [f64; 3],
    /// The fraction caught.
    pub pickup: f64,
    /// Its binomial 95 % interval.
    pub pickup_interval: [f64; 2],
    /// The open loop's fraction caught (with corrections only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop_pickup: Option<f64>,
    /// Mean and 99th percentile of the corrections' delta-v, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correction_dv_m_s: Option<[f64; 2]>,
    /// Where the linear analysis does not hold at this catch (its miss sigmas more than
    /// 20 % from the sampled ones, or its pickup outside the sampled 99.9 % interval).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_disagrees: Option<String>,
}

/// The energy cost over the samples, km^2/s^2.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EnergyJson {
    /// The plan's.
    pub nominal: f64,
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// 5th, 50th, 95th percentiles.
    pub percentiles: [f64; 3],
}

/// The Monte Carlo.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MonteCarloJson {
    /// Samples flown.
    pub samples: usize,
    /// Samples in all, over every shard.
    pub samples_total: usize,
    /// This run's shard [K, N], if it flew one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<[usize; 2]>,
    /// The seed.
    pub seed: u64,
    /// The fraction of samples with every catch made.
    pub pickup: f64,
    /// Its binomial 95 % interval.
    pub pickup_interval: [f64; 2],
    /// Every catch, in plan order.
    pub throws: Vec<SampledThrowJson>,
    /// A campaign's cycles: the fraction of samples that caught every catch of each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cycles: Vec<crate::engine::dispersion::monte_carlo::SampledCycle>,
    /// The energy cost, km^2/s^2.
    pub energy_cost_km2_s2: EnergyJson,
    /// Samples that could not be flown to the end (their catches count as missed).
    #[serde(default)]
    pub failed_samples: usize,
    /// Why the first of them failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_failure: Option<String>,
    /// A digest of the plan and the dispersion settings (SHA-256): `relay merge` joins
    /// only shards of one.
    #[serde(default)]
    pub plan_digest: String,
}

/// What the corrections were asked.
#[derive(Debug, Clone, Serialize)]
pub struct CorrectSpecJson {
    /// Shares of each flight.
    pub at: Vec<f64>,
    /// Lead times before each catch, s.
    pub before_s: Vec<f64>,
    /// `plan` or `station`.
    pub aim: crate::engine::uncertainty::Aim,
    /// Fixed execution error per axis, m/s.
    pub error_m_s: f64,
    /// Magnitude error, a ratio of the burn.
    pub magnitude: f64,
    /// Pointing error, rad.
    pub pointing_rad: f64,
}

/// A body's navigation.
#[derive(Debug, Clone, Serialize)]
pub struct NavigationJson {
    /// 1-sigma position knowledge per R, S, W axis, m.
    pub position_m: f64,
    /// 1-sigma velocity knowledge per axis, m/s.
    pub velocity_m_s: f64,
}

/// The whole `dispersion` object.
#[derive(Debug, Clone, Serialize)]
pub struct DispersionJson {
    /// The corrections asked, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correct: Option<CorrectSpecJson>,
    /// The mission's navigation, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navigation: Option<NavigationJson>,
    /// Stations and payloads with navigation of their own, by name.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub own_navigation: std::collections::BTreeMap<String, NavigationJson>,
    /// Every throw, in plan order.
    pub throws: Vec<ThrowJson>,
    /// The mission's pickup probability (the product over its catches), open loop.
    pub pickup: f64,
    /// The same with the corrections.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pickup_corrected: Option<f64>,
    /// A campaign's pickups cycle by cycle (cycles from 0), the restores flown as planned.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cycles: Vec<crate::engine::dispersion::linear::CyclePickup>,
    /// The throws' errors, 1 sigma: velocity per axis (m/s), release (s) and, at tethers'
    /// tips, spin (a ratio, or `spin_rad_s`), phase (rad) and arm (m).
    pub errors: ErrorsJson,
    /// The Monte Carlo, with `--samples`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarloJson>,
    /// What `optimize corrections` chose (delta-v in km/s, shares of each flight).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correction_search: Option<crate::engine::dispersion::search::SearchResult>,
}

/// A throw's errors, in the JSON's units.
#[derive(Debug, Clone, Serialize)]
pub struct ErrorsJson {
    /// Velocity per R, S, W axis, m/s.
    pub throw_m_s: [f64; 3],
    /// Release timing, s.
    pub release_s: f64,
    /// A tether's spin, a ratio of it.
    pub spin: f64,
    /// Or an absolute spin error, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spin_rad_s: Option<f64>,
    /// A tether arm's phase, rad.
    pub phase_rad: f64,
    /// A tether arm's length, m.
    pub arm_m: f64,
}

fn m(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| x * 1e3)
}

/// The `dispersion` object of a run.
pub fn dispersion(scn: &Scenario, d: &DispersionReport, mc: Option<&MonteCarlo>) -> DispersionJson {
    let name = |s: usize| scn.stations[s].name.clone();
    let nav = |n: &crate::engine::uncertainty::Navigation| NavigationJson {
        position_m: n.position_km * 1e3,
        velocity_m_s: n.velocity_km_s * 1e3,
    };
    let spec = &d.spec;
    DispersionJson {
        correct: spec.correction.as_ref().map(|c| CorrectSpecJson {
            at: c.at.clone(),
            before_s: c.before_s.clone(),
            aim: c.aim,
            error_m_s: c.error_km_s * 1e3,
            magnitude: c.magnitude,
            pointing_rad: c.pointing_rad,
        }),
        navigation: spec.navigation.as_ref().map(nav),
        own_navigation: spec
            .station_navigation
            .iter()
            .map(|(i, n)| (name(*i), nav(n)))
            .chain(
                spec.payload_navigation
                    .iter()
                    .map(|(i, n)| (scn.payloads[*i].name.clone(), nav(n))),
            )
            .collect(),
        throws: d
            .throws
            .iter()
            .map(|t| ThrowJson {
                payload: scn.payloads[t.throw.payload].name.clone(),
                op: t.throw.op + 1,
                from: name(t.throw.from),
                to: name(t.throw.to),
                time_s: t.throw.time_s,
                tof_s: t.throw.tof_s,
                miss_mean_m: m(t.miss_mean_km),
                miss_sigma_m: m(t.miss_sigma_km),
                speed_sigma_m_s: m(t.speed_sigma_km_s),
                pickup: t.pickup,
                correction: t.correction.as_ref().map(|c| CorrectionJson {
                    time_s: c.burns.first().map_or(t.throw.time_s, |b| b.time_s),
                    times_s: c.burns.iter().map(|b| b.time_s).collect(),
                    dv_mean_m_s: c.dv_mean_km_s * 1e3,
                    burns_dv_mean_m_s: c.burns.iter().map(|b| b.dv_mean_km_s * 1e3).collect(),
                    dv_p99_m_s: c.dv_p99_km_s * 1e3,
                    miss_mean_m: m(c.miss_mean_km),
                    miss_sigma_m: m(c.miss_sigma_km),
                    speed_sigma_m_s: m(c.speed_sigma_km_s),
                    pickup: c.pickup,
                }),
            })
            .collect(),
        pickup: d.pickup,
        pickup_corrected: d.pickup_corrected,
        cycles: d.cycles.clone(),
        errors: ErrorsJson {
            throw_m_s: m(spec.errors.velocity_km_s),
            release_s: spec.errors.release_s,
            spin: spec.errors.spin_ratio,
            spin_rad_s: spec.errors.spin_rad_s,
            phase_rad: spec.errors.phase_rad,
            arm_m: spec.errors.arm_km * 1e3,
        },
        monte_carlo: mc.map(|mc| MonteCarloJson {
            samples: mc.samples,
            samples_total: mc.samples_total,
            shard: mc.shard.map(|(k, n)| [k, n]),
            seed: mc.seed,
            pickup: mc.pickup,
            pickup_interval: mc.pickup_interval,
            throws: mc
                .throws
                .iter()
                .zip(&d.throws)
                .map(|(s, lin)| SampledThrowJson {
                    payload: scn.payloads[s.throw.payload].name.clone(),
                    op: s.throw.op + 1,
                    miss_sigma_m: m(s.miss_sigma_km),
                    miss_mean_m: m(s.miss_mean_km),
                    speed_sigma_m_s: m(s.speed_sigma_km_s),
                    pickup: s.pickup,
                    pickup_interval: s.pickup_interval,
                    open_loop_pickup: s.open_loop.as_ref().map(|o| o.pickup),
                    correction_dv_m_s: s.correction_dv_km_s.map(|v| v.map(|x| x * 1e3)),
                    linear_disagrees: crate::engine::dispersion::agreement::compare(
                        lin, s, mc.samples,
                    )
                    .map(|g| g.describe()),
                })
                .collect(),
            cycles: mc.cycles.clone(),
            energy_cost_km2_s2: EnergyJson {
                nominal: mc.energy.nominal,
                mean: mc.energy.mean,
                std: mc.energy.std,
                percentiles: mc.energy.percentiles,
            },
            failed_samples: mc.failed,
            first_failure: mc
                .first_failure
                .as_ref()
                .map(|(i, why)| format!("sample {i}: {why}")),
            plan_digest: mc.plan_digest.clone(),
        }),
        correction_search: None,
    }
}
