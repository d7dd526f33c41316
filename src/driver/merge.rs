//! Joins the Monte Carlo shards of one script (`relay run --json --samples N --shard K/N`)
//! into one `monte_carlo` object, exactly where sums allow: counts, fractions, means and
//! standard deviations. Percentiles need every sample, which a shard does not keep: the
//! merged object has none.

use crate::engine::dispersion::monte_carlo::wilson_interval;
use serde_json::{Value, json};

/// One shard's `monte_carlo` object out of a run's JSON.
fn shard_of(name: &str, v: &Value) -> Result<Value, String> {
    let mc = v
        .get("dispersion")
        .and_then(|d| d.get("monte_carlo"))
        .ok_or_else(|| {
            format!("{name}: not the JSON of a `relay run --json --samples N --shard K/N`")
        })?;
    Ok(mc.clone())
}

fn num(v: &Value, key: &str, name: &str) -> Result<f64, String> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("{name}: no number `{key}`"))
}

fn vec3(v: &Value, key: &str, name: &str) -> Result<[f64; 3], String> {
    let a = v
        .get(key)
        .and_then(Value::as_array)
        .filter(|a| a.len() == 3)
        .ok_or_else(|| format!("{name}: no three numbers `{key}`"))?;
    let x = |k: usize| {
        a[k].as_f64()
            .ok_or_else(|| format!("{name}: `{key}` is not numbers"))
    };
    Ok([x(0)?, x(1)?, x(2)?])
}

/// Pools means and standard deviations of groups of `n` samples each.
fn pooled(groups: &[(f64, [f64; 3], [f64; 3])]) -> ([f64; 3], [f64; 3]) {
    let n: f64 = groups.iter().map(|g| g.0).sum();
    let mean: [f64; 3] =
        std::array::from_fn(|k| groups.iter().map(|g| g.0 * g.1[k]).sum::<f64>() / n.max(1.0));
    let sigma = std::array::from_fn(|k| {
        let ss: f64 = groups
            .iter()
            .map(|g| (g.0 - 1.0).max(0.0) * g.2[k].powi(2) + g.0 * (g.1[k] - mean[k]).powi(2))
            .sum();
        (ss / (n - 1.0).max(1.0)).sqrt()
    });
    (mean, sigma)
}

/// The shards (file name, the run's JSON text) joined: every shard 1..N of one seed and one
/// sample count, once each.
pub fn merge_monte_carlo(shards: &[(String, String)]) -> Result<Value, String> {
    let mut parts = Vec::new();
    for (name, text) in shards {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("{name}: not JSON: {e}"))?;
        parts.push((name.as_str(), shard_of(name, &v)?));
    }
    let Some((first_name, first)) = parts.first() else {
        return Err("no shards to join".into());
    };
    let seed = first.get("seed").cloned().unwrap_or(Value::Null);
    let total = num(first, "samples_total", first_name)?;
    let of = first
        .get("shard")
        .and_then(|s| s.get(1))
        .and_then(Value::as_u64)
        .ok_or_else(|| format!("{first_name}: not a shard (run it with --shard K/N)"))?;
    let digest = |name: &str, p: &Value| -> Result<String, String> {
        p.get("plan_digest")
            .and_then(Value::as_str)
            .map(str::to_owned)
            .ok_or_else(|| {
                format!("{name}: no plan digest (a shard of an older relay): fly it again")
            })
    };
    let first_digest = digest(first_name, first)?;
    let rows = |p: &Value| {
        p.get("throws")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default()
    };
    let ids = |p: &Value| -> Vec<(Value, Value)> {
        rows(p)
            .iter()
            .map(|r| {
                (
                    r.get("payload").cloned().unwrap_or(Value::Null),
                    r.get("op").cloned().unwrap_or(Value::Null),
                )
            })
            .collect()
    };
    let fraction = |name: &str, what: &str, x: f64| -> Result<(), String> {
        if (0.0..=1.0).contains(&x) {
            Ok(())
        } else {
            Err(format!("{name}: {what} is {x}, not a fraction in [0, 1]"))
        }
    };
    if of == 0 || of as f64 > total {
        return Err(format!(
            "{first_name}: a split into {of} shards of {total} samples"
        ));
    }
    let mut seen = vec![false; of as usize];
    for (name, p) in &parts {
        if digest(name, p)? != first_digest {
            return Err(format!(
                "{name}: a shard of another mission or dispersion than {first_name} (their plan digests differ)"
            ));
        }
        if ids(p) != ids(first) {
            return Err(format!(
                "{name}: its catches (payload, op) are not those of {first_name}"
            ));
        }
        if p.get("seed") != Some(&seed) || num(p, "samples_total", name)? != total {
            return Err(format!(
                "{name}: another seed or sample count than {first_name}"
            ));
        }
        let (k, n) = p
            .get("shard")
            .and_then(Value::as_array)
            .and_then(|a| Some((a.first()?.as_u64()?, a.get(1)?.as_u64()?)))
            .ok_or_else(|| format!("{name}: not a shard (run it with --shard K/N)"))?;
        if n != of || k == 0 || k > n {
            return Err(format!("{name}: shard {k}/{n} of a split into {of}"));
        }
        if std::mem::replace(&mut seen[k as usize - 1], true) {
            return Err(format!("{name}: shard {k}/{n} is given twice"));
        }
        // Shard k of n flies samples k-1, k-1+n, ... below the total.
        let expected = (total as u64 + n - k) / n;
        let samples = num(p, "samples", name)?;
        if samples != expected as f64 {
            return Err(format!(
                "{name}: {samples} samples, but shard {k}/{n} of {total} flies {expected}"
            ));
        }
        fraction(name, "its pickup", num(p, "pickup", name)?)?;
        for row in rows(p) {
            fraction(name, "a catch's pickup", num(&row, "pickup", name)?)?;
            if let Some(o) = row.get("open_loop_pickup").and_then(Value::as_f64) {
                fraction(name, "a catch's open-loop pickup", o)?;
            }
        }
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(format!("shard {}/{of} is missing", k + 1));
    }
    let n_rows = rows(first).len();
    let mut throws = Vec::new();
    for r in 0..n_rows {
        let mut hits = 0.0;
        let mut open = (0.0, false);
        let mut dv = (0.0, false);
        let mut miss = Vec::new();
        for (name, p) in &parts {
            let row = rows(p)
                .get(r)
                .cloned()
                .ok_or_else(|| format!("{name}: another mission"))?;
            let n = num(p, "samples", name)?;
            hits += n * num(&row, "pickup", name)?;
            if let Some(o) = row.get("open_loop_pickup").and_then(Value::as_f64) {
                open = (open.0 + n * o, true);
            }
            if let Some(d) = row
                .get("correction_dv_m_s")
                .and_then(|d| d.get(0))
                .and_then(Value::as_f64)
            {
                dv = (dv.0 + n * d, true);
            }
            miss.push((
                n,
                vec3(&row, "miss_mean_m", name)?,
                vec3(&row, "miss_sigma_m", name)?,
            ));
        }
        let n_all: f64 = miss.iter().map(|g| g.0).sum();
        let (mean, sigma) = pooled(&miss);
        let caught = hits.round() as usize;
        let row0 = &rows(first)[r];
        throws.push(json!({
            "payload": row0.get("payload"),
            "op": row0.get("op"),
            "miss_sigma_m": sigma,
            "miss_mean_m": mean,
            "pickup": hits / n_all.max(1.0),
            "pickup_interval": wilson_interval(caught, n_all as usize),
            "open_loop_pickup": open.1.then(|| open.0 / n_all.max(1.0)),
            "correction_dv_mean_m_s": dv.1.then(|| dv.0 / n_all.max(1.0)),
        }));
    }
    let n_all: f64 = parts
        .iter()
        .map(|(name, p)| num(p, "samples", name))
        .sum::<Result<f64, _>>()?;
    let mut all = 0.0;
    let mut energy = Vec::new();
    for (name, p) in &parts {
        let n = num(p, "samples", name)?;
        all += n * num(p, "pickup", name)?;
        let e = p
            .get("energy_cost_km2_s2")
            .ok_or_else(|| format!("{name}: no energy cost"))?;
        let (m, s) = (num(e, "mean", name)?, num(e, "std", name)?);
        // The energy is over the samples flown to the end.
        let failed = p
            .get("failed_samples")
            .and_then(Value::as_f64)
            .unwrap_or(0.0);
        energy.push((n - failed, [m, 0.0, 0.0], [s, 0.0, 0.0]));
    }
    let (em, es) = pooled(&energy);
    let failed: u64 = parts
        .iter()
        .map(|(_, p)| p.get("failed_samples").and_then(Value::as_u64).unwrap_or(0))
        .sum();
    let nominal = first
        .get("energy_cost_km2_s2")
        .and_then(|e| e.get("nominal"))
        .cloned()
        .unwrap_or(Value::Null);
    Ok(json!({
        "samples": n_all as usize,
        "seed": seed,
        "shards": of,
        "pickup": all / n_all.max(1.0),
        "pickup_interval": wilson_interval(all.round() as usize, n_all as usize),
        "throws": throws,
        "energy_cost_km2_s2": { "nominal": nominal, "mean": em[0], "std": es[0] },
        "failed_samples": failed,
        "plan_digest": first_digest,
    }))
}
