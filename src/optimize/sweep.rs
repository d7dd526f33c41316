//! Sensitivity sweeps of thesis 4.1.5 on one operation: transfer arc angle (by shifting
//! the departure), time of flight, or both matched, each as a fraction of its Hohmann
//! value; with shards so a large sweep can be spread over a batch scheduler.

use crate::astro::{mean_motion_rad_s, synodic_period_s};
use crate::engine::estimate::station_phase_rad;
use crate::engine::{EngineError, EventKind, Scenario, Timing, solve};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Vary {
    /// The transfer arc angle, as a fraction of 180 deg, by shifting the departure.
    Arc,
    /// The time of flight, as a fraction of the planned one.
    Tof,
    /// Both by the same fraction (a scaled Hohmann-like transfer).
    Both,
}

/// One value of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Position in the whole sweep (for merging shards).
    pub index: usize,
    /// The fraction.
    pub value: f64,
    /// Wait before the ejection, s.
    pub wait_s: f64,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Transfer angle of the Lambert arc, deg.
    pub arc_deg: f64,
    /// Change of the origin station's a at the ejection, km.
    pub origin_da_km: f64,
    /// Relative change of the origin's a.
    pub origin_da_rel: f64,
    /// Change of the origin's e.
    pub origin_de: f64,
    /// Change of the target station's a at the arrival, km.
    pub target_da_km: f64,
    /// Relative change of the target's a.
    pub target_da_rel: f64,
    /// Change of the target's e.
    pub target_de: f64,
    /// Delta-v of the ejection, km/s.
    pub ejection_dv_km_s: f64,
    /// Relative speed of the catch, km/s.
    pub attachment_v_rel_km_s: f64,
    /// `ok`, or why this value could not be solved.
    pub status: String,
}

/// The CSV header of [`SweepRow`]s.
pub const CSV_HEADER: &str = "index,value,wait_s,tof_s,arc_deg,origin_da_km,origin_da_rel,origin_de,target_da_km,target_da_rel,target_de,ejection_dv_km_s,attachment_v_rel_km_s,status";

impl SweepRow {
    /// The row as CSV (numbers in round-trip form).
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.index,
            self.value,
            self.wait_s,
            self.tof_s,
            self.arc_deg,
            self.origin_da_km,
            self.origin_da_rel,
            self.origin_de,
            self.target_da_km,
            self.target_da_rel,
            self.target_de,
            self.ejection_dv_km_s,
            self.attachment_v_rel_km_s,
            self.status.replace(',', ";")
        )
    }
}

/// The values of a sweep, `from, from + step, ..., <= to`, with their indices, keeping
/// those of shard `k` of `n` (1-based: index % n == k - 1); iterated, never stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueRange {
    /// The first value.
    pub from: f64,
    /// The step.
    pub step: f64,
    /// How many values the whole sweep has.
    pub count: usize,
    /// This shard, K of N.
    pub shard: (usize, usize),
}

/// The most values one sweep may have.
pub const MAX_SWEEP_VALUES: usize = 10_000_000;

impl ValueRange {
    /// This shard's values with their indices in the whole sweep.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (k, n) = self.shard;
        (k - 1..self.count)
            .step_by(n)
            .map(|i| (i, self.from + i as f64 * self.step))
    }
}

/// Validates a sweep's range and shard.
pub fn value_range(
    from: f64,
    to: f64,
    step: f64,
    shard: (usize, usize),
) -> Result<ValueRange, String> {
    if !(step > 0.0) || !(to >= from) || !from.is_finite() || !to.is_finite() {
        return Err("the range needs from <= to and a positive step".into());
    }
    let (k, n) = shard;
    if n == 0 || k == 0 || k > n {
        return Err(format!("shard {k}/{n}: K must be in 1..=N"));
    }
    let steps = (to - from) / step + 1e-9;
    if !(steps < MAX_SWEEP_VALUES as f64) {
        return Err(format!(
            "the sweep has more than {MAX_SWEEP_VALUES} values: use a larger step"
        ));
    }
    Ok(ValueRange {
        from,
        step,
        count: steps.floor() as usize + 1,
        shard,
    })
}

/// The values of [`value_range`], collected.
pub fn values(
    from: f64,
    to: f64,
    step: f64,
    shard: (usize, usize),
) -> Result<Vec<(usize, f64)>, String> {
    Ok(value_range(from, to, step, shard)?.iter().collect())
}

/// A sweep of one operation, ready to solve values chunk by chunk.
pub struct Sweeper<'a> {
    scn: &'a Scenario,
    payload: usize,
    op: usize,
    vary: Vary,
    at: usize,
    t_attach: f64,
    w0: f64,
    tof0: f64,
    na: f64,
    nb: f64,
    synodic: f64,
}

impl<'a> Sweeper<'a> {
    /// Prepares the sweep on operation `op` of payload `payload` of a resolved scenario.
    pub fn new(
        scn: &'a Scenario,
        payload: usize,
        op: usize,
        vary: Vary,
    ) -> Result<Self, EngineError> {
        let pl = scn
            .payloads
            .get(payload)
            .ok_or_else(|| EngineError::BadReference("no such payload".into()))?;
        let o = pl.ops.get(op).ok_or_else(|| {
            EngineError::BadReference(format!(
                "payload {} has {} operations, not {}",
                pl.name,
                pl.ops.len(),
                op + 1
            ))
        })?;
        let (Timing::Seconds(w0), Timing::Seconds(tof0)) = (o.wait, o.tof) else {
            return Err(EngineError::BadReference(
                "sweep needs an estimated plan".into(),
            ));
        };
        if o.hop.is_some() && vary != Vary::Tof {
            return Err(EngineError::BadReference(format!(
                "operation {} of payload {} is thrown tip to tip, whose wait and phases relay solves: sweep its tof (`--vary tof`)",
                op + 1,
                pl.name
            )));
        }
        // Where the payload is and when it was attached there.
        let mut at = pl.at;
        let mut t_attach = 0.0;
        for prev in &pl.ops[..op] {
            t_attach += prev.wait.seconds().unwrap_or(0.0) + prev.tof.seconds().unwrap_or(0.0);
            at = prev.target;
        }
        let mu = scn.settings.mu_km3_s2;
        let (na, nb) = (
            mean_motion_rad_s(scn.stations[at].elements.a_km, mu),
            mean_motion_rad_s(scn.stations[o.target].elements.a_km, mu),
        );
        let synodic = synodic_period_s(na, nb).unwrap_or(f64::INFINITY);
        Ok(Self {
            scn,
            payload,
            op,
            vary,
            at,
            t_attach,
            w0,
            tof0,
            na,
            nb,
            synodic,
        })
    }

    /// Phase of the target at arrival relative to the origin at departure (initial orbits).
    fn separation(&self, wait: f64, tof: f64) -> Result<f64, EngineError> {
        let dep = self.t_attach + wait;
        let target = self.scn.payloads[self.payload].ops[self.op].target;
        let th = |s, t| {
            station_phase_rad(self.scn, s, t).map_err(|e| EngineError::Settings(e.to_string()))
        };
        Ok((th(target, dep + tof)? - th(self.at, dep)?).rem_euclid(2.0 * PI))
    }

    fn wait_for(&self, angle: f64, tof: f64) -> Result<f64, EngineError> {
        let now = self.separation(self.w0, tof)?;
        let mut d = (angle - now).rem_euclid(2.0 * PI);
        if d > PI {
            d -= 2.0 * PI;
        }
        let mut w = self.w0 + d / (self.nb - self.na);
        while w < 0.0 && self.synodic.is_finite() {
            w += self.synodic;
        }
        Ok(w)
    }

    /// Solves these values (in parallel), in their order.
    pub fn rows(&self, values: &[(usize, f64)]) -> Result<Vec<SweepRow>, EngineError> {
        let (w0, tof0) = (self.w0, self.tof0);
        values
            .par_iter()
            .map(|&(index, f)| {
                let (wait, tof) = match self.vary {
                    Vary::Tof => (w0, f * tof0),
                    Vary::Arc => (self.wait_for(f * PI, tof0)?, tof0),
                    Vary::Both => (self.wait_for(f * PI, f * tof0)?, f * tof0),
                };
                let mut s = self.scn.clone();
                let o = &mut s.payloads[self.payload].ops[self.op];
                o.wait = Timing::Seconds(wait);
                o.tof = Timing::Seconds(tof);
                // A throw aimed tip to tip flies the swept tof; its wait and phases (and
                // the spins) are solved around it.
                if let Some(h) = o.hop.as_mut() {
                    h.free_tof = false;
                    h.free_wait = true;
                }
                Ok(row(&s, self.payload, self.op, index, f, (wait, tof)))
            })
            .collect()
    }
}

/// Runs the sweep on operation `op` of payload `payload` of a resolved scenario.
pub fn sweep(
    scn: &Scenario,
    payload: usize,
    op: usize,
    vary: Vary,
    values: &[(usize, f64)],
) -> Result<Vec<SweepRow>, EngineError> {
    Sweeper::new(scn, payload, op, vary)?.rows(values)
}

fn row(
    s: &Scenario,
    payload: usize,
    op: usize,
    index: usize,
    value: f64,
    (wait_s, tof_s): (f64, f64),
) -> SweepRow {
    let mut r = SweepRow {
        index,
        value,
        wait_s,
        tof_s,
        arc_deg: f64::NAN,
        origin_da_km: f64::NAN,
        origin_da_rel: f64::NAN,
        origin_de: f64::NAN,
        target_da_km: f64::NAN,
        target_da_rel: f64::NAN,
        target_de: f64::NAN,
        ejection_dv_km_s: f64::NAN,
        attachment_v_rel_km_s: f64::NAN,
        status: "ok".into(),
    };
    let solved = if s
        .payloads
        .iter()
        .any(|p| p.ops.iter().any(|o| o.hop.is_some()))
    {
        crate::engine::solve::solve_tips(s.clone()).map(|(resolved, sol)| {
            // The wait as the hop solved it.
            r.wait_s = resolved.payloads[payload].ops[op]
                .wait
                .seconds()
                .unwrap_or(wait_s);
            sol
        })
    } else {
        solve(s)
    };
    match solved {
        Ok(sol) => {
            for e in sol
                .events
                .iter()
                .filter(|e| e.event.payload == payload && e.event.op == op)
            {
                let da = e.after.a_km - e.before.a_km;
                let de = e.after.e - e.before.e;
                match e.event.kind {
                    EventKind::Ejection => {
                        (r.origin_da_km, r.origin_da_rel, r.origin_de) =
                            (da, da / e.before.a_km, de);
                        r.ejection_dv_km_s = e.delta_v_km_s.unwrap_or(f64::NAN);
                        r.arc_deg = e.transfer_angle_rad.unwrap_or(f64::NAN).to_degrees();
                    }
                    EventKind::Attachment => {
                        (r.target_da_km, r.target_da_rel, r.target_de) =
                            (da, da / e.before.a_km, de);
                        r.attachment_v_rel_km_s = e.v_rel_km_s;
                    }
                }
            }
        }
        Err(e) => r.status = e.to_string(),
    }
    r
}

/// What makes a sweep the sweep it is: the script's name and a hash of its text, the
/// operation, what varies, the range and its count. Written as the first line of a CSV
/// (`# relay sweep: ...; shard=K/N`), so that `merge` joins only shards of one sweep.
pub fn identity(script: &str, text: &str, op: &str, vary: Vary, range: &ValueRange) -> String {
    // FNV-1a: a stable fingerprint of the script, not a security measure.
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let vary = match vary {
        Vary::Arc => "arc",
        Vary::Tof => "tof",
        Vary::Both => "both",
    };
    format!(
        "script={script}, plan={hash:016x}, op={op}, vary={vary}, from={}, step={}, values={}",
        range.from, range.step, range.count
    )
}

/// The first line of a shard's CSV.
pub fn identity_line(identity: &str, shard: (usize, usize)) -> String {
    format!("{IDENTITY_PREFIX}{identity}; shard={}/{}", shard.0, shard.1)
}

const IDENTITY_PREFIX: &str = "# relay sweep: ";

/// How many fields a CSV row has.
const CSV_FIELDS: usize = 14;

struct Shard<'a> {
    identity: &'a str,
    k: usize,
    n: usize,
    count: usize,
}

fn parse_identity<'a>(name: &str, line: Option<&'a str>) -> Result<Shard<'a>, String> {
    let bad = || {
        format!(
            "{name}:1: not a relay sweep CSV: the first line must be `{IDENTITY_PREFIX}...; shard=K/N` \
             (write shards with `relay sweep --csv`)"
        )
    };
    let line = line.ok_or_else(bad)?;
    let rest = line.strip_prefix(IDENTITY_PREFIX).ok_or_else(bad)?;
    let (identity, shard) = rest.rsplit_once("; shard=").ok_or_else(bad)?;
    let (k, n) = shard
        .split_once('/')
        .and_then(|(k, n)| Some((k.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
        .filter(|&(k, n)| k >= 1 && k <= n)
        .ok_or_else(bad)?;
    let count = identity
        .rsplit_once("values=")
        .and_then(|(_, c)| c.parse::<usize>().ok())
        .filter(|&c| c <= MAX_SWEEP_VALUES)
        .ok_or_else(bad)?;
    Ok(Shard {
        identity,
        k,
        n,
        count,
    })
}

/// Joins the CSV text of the shards of one sweep: one identity line and header, rows in
/// index order. Refuses shards of different sweeps, malformed rows, an index that appears
/// twice with different values, and a sweep with values missing.
pub fn merge(files: &[(String, String)]) -> Result<String, String> {
    let mut rows: Vec<(usize, &str)> = Vec::new();
    let mut first: Option<(&str, Shard<'_>)> = None;
    for (name, text) in files {
        let mut lines = text.lines().enumerate();
        let shard = parse_identity(name, lines.next().map(|(_, l)| l))?;
        let (n, k, count) = (shard.n, shard.k, shard.count);
        match &first {
            None => first = Some((name, shard)),
            Some((fname, f)) => {
                if f.identity != shard.identity {
                    return Err(format!(
                        "{name} is a shard of another sweep than {fname}:\n  {fname}: {}\n  {name}: {}",
                        f.identity, shard.identity
                    ));
                }
                if f.n != shard.n {
                    return Err(format!(
                        "{name} is shard {}/{} but {fname} is shard {}/{}: the shards of one sweep share N",
                        shard.k, shard.n, f.k, f.n
                    ));
                }
            }
        }
        match lines.next() {
            Some((_, h)) if h == CSV_HEADER => {}
            _ => {
                return Err(format!(
                    "{name}:2: the second line is not the sweep's CSV header"
                ));
            }
        }
        for (k0, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
            let at = format!("{name}:{}", k0 + 1);
            let fields = line.split(',').count();
            if fields != CSV_FIELDS {
                return Err(format!(
                    "{at}: the row has {fields} fields, not {CSV_FIELDS} (a truncated or edited file?)"
                ));
            }
            let index = line
                .split(',')
                .next()
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| format!("{at}: the row does not start with an index"))?;
            if index >= count {
                return Err(format!(
                    "{at}: index {index} is outside the sweep's {count} values"
                ));
            }
            if index % n != k - 1 {
                return Err(format!(
                    "{at}: index {index} does not belong to shard {k}/{n}"
                ));
            }
            rows.push((index, line));
        }
    }
    let Some((_, f)) = first else {
        return Err("no shards to merge".into());
    };
    rows.sort_by_key(|r| r.0);
    let mut out = identity_line(f.identity, (1, 1));
    out.push('\n');
    out.push_str(CSV_HEADER);
    out.push('\n');
    let mut last: Option<(usize, &str)> = None;
    let mut missing = Vec::new();
    let mut next = 0;
    for &(index, line) in &rows {
        if let Some((li, ll)) = last
            && li == index
        {
            if ll != line {
                return Err(format!("index {index} appears twice with different values"));
            }
            continue;
        }
        missing.extend(next..index);
        next = index + 1;
        out.push_str(line);
        out.push('\n');
        last = Some((index, line));
    }
    missing.extend(next..f.count);
    if !missing.is_empty() {
        let mut shards: Vec<usize> = missing.iter().map(|i| i % f.n + 1).collect();
        shards.sort_unstable();
        shards.dedup();
        let list: Vec<String> = shards
            .iter()
            .take(10)
            .map(|k| format!("{k}/{}", f.n))
            .collect();
        return Err(format!(
            "the sweep is incomplete: {} of its {} values are missing (first: index {}); \
             missing shards: {}{}",
            missing.len(),
            f.count,
            missing[0],
            list.join(", "),
            if shards.len() > 10 { ", ..." } else { "" }
        ));
    }
    Ok(out)
}
