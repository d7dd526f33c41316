//! Joins the Monte Carlo shards of one script (`relay run --json --samples N --shard K/N`)
//! into one `monte_carlo` object, exactly where sums allow: counts, fractions, means and
//! standard deviations. Percentiles need every sample, which a shard does not keep: the
//! merged object has none.

use crate::engine::dispersion::stats::{Moments, wilson_interval};
use crate::json::dispersion::{MonteCarloJson, SampledThrowJson};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The part of a run's JSON a merge reads.
#[derive(Deserialize)]
struct RunJson {
    dispersion: Option<DispersionPart>,
}

#[derive(Deserialize)]
struct DispersionPart {
    monte_carlo: Option<MonteCarloJson>,
}

/// One catch of the merged Monte Carlo.
#[derive(Serialize)]
struct MergedThrow {
    payload: String,
    op: usize,
    miss_sigma_m: [f64; 3],
    miss_mean_m: [f64; 3],
    pickup: f64,
    pickup_interval: [f64; 2],
    open_loop_pickup: Option<f64>,
    correction_dv_mean_m_s: Option<f64>,
}

/// The merged energy cost, km^2/s^2.
#[derive(Serialize)]
struct MergedEnergy {
    nominal: f64,
    mean: f64,
    std: f64,
}

/// The merged Monte Carlo.
#[derive(Serialize)]
struct Merged {
    samples: usize,
    seed: u64,
    shards: usize,
    pickup: f64,
    pickup_interval: [f64; 2],
    throws: Vec<MergedThrow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    cycles: Vec<crate::engine::dispersion::monte_carlo::SampledCycle>,
    energy_cost_km2_s2: MergedEnergy,
    failed_samples: usize,
    plan_digest: String,
}

/// One shard's `monte_carlo` object out of a run's JSON text.
fn shard_of(name: &str, text: &str) -> Result<MonteCarloJson, String> {
    let not_a_shard =
        || format!("{name}: not the JSON of a `relay run --json --samples N --shard K/N`");
    let v: Value = serde_json::from_str(text).map_err(|e| format!("{name}: not JSON: {e}"))?;
    let has_mc = v
        .get("dispersion")
        .and_then(|d| d.get("monte_carlo"))
        .is_some();
    if !has_mc {
        return Err(not_a_shard());
    }
    let run: RunJson = serde_json::from_value(v).map_err(|e| format!("{}: {e}", not_a_shard()))?;
    run.dispersion
        .and_then(|d| d.monte_carlo)
        .ok_or_else(not_a_shard)
}

/// The shards (file name, the run's JSON text) joined: every shard 1..N of one seed and one
/// sample count, once each.
pub fn merge_monte_carlo(shards: &[(String, String)]) -> Result<Value, String> {
    let parts = shards
        .iter()
        .map(|(name, text)| Ok((name.as_str(), shard_of(name, text)?)))
        .collect::<Result<Vec<_>, String>>()?;
    let Some((first_name, first)) = parts.first() else {
        return Err("no shards to join".into());
    };
    let of = check_split(first_name, first)?;
    let mut seen = vec![false; of];
    for (name, p) in &parts {
        check_shard(name, p, (first_name, first), &mut seen)?;
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(format!("shard {}/{of} is missing", k + 1));
    }
    let throws = (0..first.throws.len())
        .map(|r| merged_throw(&parts, r))
        .collect();
    let n_all: usize = parts.iter().map(|(_, p)| p.samples).sum();
    let caught: f64 = parts.iter().map(|(_, p)| p.samples as f64 * p.pickup).sum();
    // The energy is over the samples flown to the end.
    let mut energy = Moments::default();
    for (_, p) in &parts {
        let e = &p.energy_cost_km2_s2;
        let flown = p.samples.saturating_sub(p.failed_samples) as f64;
        energy.merge(&Moments::of_summary(
            flown,
            [e.mean, 0.0, 0.0],
            [e.std, 0.0, 0.0],
        ));
    }
    let merged = Merged {
        samples: n_all,
        seed: first.seed,
        shards: of,
        pickup: caught / (n_all as f64).max(1.0),
        pickup_interval: wilson_interval(caught.round() as usize, n_all),
        throws,
        cycles: merged_cycles(&parts, n_all),
        energy_cost_km2_s2: MergedEnergy {
            nominal: first.energy_cost_km2_s2.nominal,
            mean: energy.mean()[0],
            std: energy.sigma()[0],
        },
        failed_samples: parts.iter().map(|(_, p)| p.failed_samples).sum(),
        plan_digest: first.plan_digest.clone(),
    };
    serde_json::to_value(merged).map_err(|e| e.to_string())
}

/// A campaign's cycles over every shard: each one's samples that caught all of it.
fn merged_cycles(
    parts: &[(&str, MonteCarloJson)],
    n_all: usize,
) -> Vec<crate::engine::dispersion::monte_carlo::SampledCycle> {
    let Some((_, first)) = parts.first() else {
        return Vec::new();
    };
    first
        .cycles
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let caught: f64 = parts
                .iter()
                .filter_map(|(_, p)| Some(p.samples as f64 * p.cycles.get(k)?.pickup))
                .sum();
            crate::engine::dispersion::monte_carlo::SampledCycle {
                cycle: c.cycle,
                pickup: caught / (n_all as f64).max(1.0),
                pickup_interval: wilson_interval(caught.round() as usize, n_all),
            }
        })
        .collect()
}

/// How many shards the first one says its split has.
fn check_split(name: &str, first: &MonteCarloJson) -> Result<usize, String> {
    let [_, of] = first
        .shard
        .ok_or_else(|| format!("{name}: not a shard (run it with --shard K/N)"))?;
    if of == 0 || of > first.samples_total {
        return Err(format!(
            "{name}: a split into {of} shards of {} samples",
            first.samples_total
        ));
    }
    Ok(of)
}

fn fraction(name: &str, what: &str, x: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&x) {
        Ok(())
    } else {
        Err(format!("{name}: {what} is {x}, not a fraction in [0, 1]"))
    }
}

/// That shard `p` belongs with the first: one plan, one seed and sample count, its slice's
/// count of samples, fractions in [0, 1], and not given twice (`seen`).
fn check_shard(
    name: &str,
    p: &MonteCarloJson,
    (first_name, first): (&str, &MonteCarloJson),
    seen: &mut [bool],
) -> Result<(), String> {
    if p.plan_digest.is_empty() {
        return Err(format!(
            "{name}: no plan digest (a shard of an older relay): fly it again"
        ));
    }
    if p.plan_digest != first.plan_digest {
        return Err(format!(
            "{name}: a shard of another mission or dispersion than {first_name} (their plan digests differ)"
        ));
    }
    let ids = |m: &MonteCarloJson| -> Vec<(String, usize)> {
        m.throws.iter().map(|t| (t.payload.clone(), t.op)).collect()
    };
    if ids(p) != ids(first) {
        return Err(format!(
            "{name}: its catches (payload, op) are not those of {first_name}"
        ));
    }
    if p.seed != first.seed || p.samples_total != first.samples_total {
        return Err(format!(
            "{name}: another seed or sample count than {first_name}"
        ));
    }
    let [k, n] = p
        .shard
        .ok_or_else(|| format!("{name}: not a shard (run it with --shard K/N)"))?;
    if n != seen.len() || k == 0 || k > n {
        return Err(format!(
            "{name}: shard {k}/{n} of a split into {}",
            seen.len()
        ));
    }
    if std::mem::replace(&mut seen[k - 1], true) {
        return Err(format!("{name}: shard {k}/{n} is given twice"));
    }
    // Shard k of n flies samples k-1, k-1+n, ... below the total.
    let expected = (p.samples_total + n - k) / n;
    if p.samples != expected {
        return Err(format!(
            "{name}: {} samples, but shard {k}/{n} of {} flies {expected}",
            p.samples, p.samples_total
        ));
    }
    fraction(name, "its pickup", p.pickup)?;
    for row in &p.throws {
        fraction(name, "a catch's pickup", row.pickup)?;
        if let Some(o) = row.open_loop_pickup {
            fraction(name, "a catch's open-loop pickup", o)?;
        }
    }
    Ok(())
}

/// Catch `r` over every shard.
fn merged_throw(parts: &[(&str, MonteCarloJson)], r: usize) -> MergedThrow {
    let (mut hits, mut open, mut dv) = (0.0, None, None);
    let mut miss = Moments::default();
    for (_, p) in parts {
        let row: &SampledThrowJson = &p.throws[r];
        let n = p.samples as f64;
        hits += n * row.pickup;
        if let Some(o) = row.open_loop_pickup {
            *open.get_or_insert(0.0) += n * o;
        }
        if let Some([d, _]) = row.correction_dv_m_s {
            *dv.get_or_insert(0.0) += n * d;
        }
        miss.merge(&Moments::of_summary(n, row.miss_mean_m, row.miss_sigma_m));
    }
    let n_all = miss.count();
    let row0 = &parts[0].1.throws[r];
    MergedThrow {
        payload: row0.payload.clone(),
        op: row0.op,
        miss_sigma_m: miss.sigma(),
        miss_mean_m: miss.mean().into(),
        pickup: hits / n_all.max(1.0),
        pickup_interval: wilson_interval(hits.round() as usize, n_all as usize),
        open_loop_pickup: open.map(|o| o / n_all.max(1.0)),
        correction_dv_mean_m_s: dv.map(|d| d / n_all.max(1.0)),
    }
}
