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

/// The values `from, from + step, ..., <= to` with their indices, keeping those of shard
/// `k` of `n` (1-based: index % n == k - 1).
pub fn values(
    from: f64,
    to: f64,
    step: f64,
    shard: (usize, usize),
) -> Result<Vec<(usize, f64)>, String> {
    if !(step > 0.0) || !(to >= from) || !from.is_finite() || !to.is_finite() {
        return Err("the range needs from <= to and a positive step".into());
    }
    let (k, n) = shard;
    if n == 0 || k == 0 || k > n {
        return Err(format!("shard {k}/{n}: K must be in 1..=N"));
    }
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    if count > 10_000_000 {
        return Err("the sweep has more than 10 million values: use a larger step".into());
    }
    Ok((0..count)
        .filter(|i| i % n == k - 1)
        .map(|i| (i, from + i as f64 * step))
        .collect())
}

/// Runs the sweep on operation `op` of payload `payload` of a resolved scenario.
pub fn sweep(
    scn: &Scenario,
    payload: usize,
    op: usize,
    vary: Vary,
    values: &[(usize, f64)],
) -> Result<Vec<SweepRow>, EngineError> {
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
    // Phase of the target at arrival relative to the origin at departure (initial orbits).
    let sep = |wait: f64, tof: f64| -> Result<f64, EngineError> {
        let dep = t_attach + wait;
        let th =
            |s, t| station_phase_rad(scn, s, t).map_err(|e| EngineError::Settings(e.to_string()));
        Ok((th(o.target, dep + tof)? - th(at, dep)?).rem_euclid(2.0 * PI))
    };
    let synodic = synodic_period_s(na, nb).unwrap_or(f64::INFINITY);
    let wait_for = |angle: f64, tof: f64| -> Result<f64, EngineError> {
        let now = sep(w0, tof)?;
        let mut d = (angle - now).rem_euclid(2.0 * PI);
        if d > PI {
            d -= 2.0 * PI;
        }
        let mut w = w0 + d / (nb - na);
        while w < 0.0 && synodic.is_finite() {
            w += synodic;
        }
        Ok(w)
    };
    values
        .par_iter()
        .map(|&(index, f)| {
            let (wait, tof) = match vary {
                Vary::Tof => (w0, f * tof0),
                Vary::Arc => (wait_for(f * PI, tof0)?, tof0),
                Vary::Both => (wait_for(f * PI, f * tof0)?, f * tof0),
            };
            let mut s = scn.clone();
            s.payloads[payload].ops[op].wait = Timing::Seconds(wait);
            s.payloads[payload].ops[op].tof = Timing::Seconds(tof);
            Ok(row(&s, payload, op, index, f, (wait, tof)))
        })
        .collect()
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
    match solve(s) {
        Ok(sol) => {
            for e in sol
                .events
                .iter()
                .filter(|e| e.payload == payload && e.op == op)
            {
                let da = e.after.a_km - e.before.a_km;
                let de = e.after.e - e.before.e;
                match e.kind {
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

/// Joins the CSV text of shards: one header, rows in index order, duplicates dropped if
/// identical and reported if not.
pub fn merge(files: &[(String, String)]) -> Result<String, String> {
    let mut rows: Vec<(usize, String)> = Vec::new();
    for (name, text) in files {
        let mut lines = text.lines();
        match lines.next() {
            Some(h) if h == CSV_HEADER => {}
            _ => {
                return Err(format!(
                    "{name}: not a relay sweep CSV (its first line is not the header)"
                ));
            }
        }
        for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let index = line
                .split(',')
                .next()
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| format!("{name}:{}: the row does not start with an index", k + 2))?;
            rows.push((index, line.to_string()));
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    let mut last: Option<&(usize, String)> = None;
    for r in &rows {
        if let Some(l) = last
            && l.0 == r.0
        {
            if l.1 != r.1 {
                return Err(format!("index {} appears twice with different values", r.0));
            }
            continue;
        }
        out.push_str(&r.1);
        out.push('\n');
        last = Some(r);
    }
    Ok(out)
}
