//! A sensitivity sweep of one operation, prepared once for every front end: the script
//! checked, the operation found, the range validated, the plan resolved; the rows are
//! then solved chunk by chunk by whoever streams them.

use super::{Failure, Source};
pub use crate::optimize::sweep::Vary;
use crate::optimize::sweep::{SweepRow, Sweeper, ValueRange, value_range};

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The operation: `PAYLOAD` or `PAYLOAD:N` (N from 1).
    pub op: String,
    /// What varies, as a fraction of its planned value.
    pub vary: Vary,
    /// First fraction.
    pub from: f64,
    /// Last fraction.
    pub to: f64,
    /// Step between fractions.
    pub step: f64,
    /// This slice, K of N.
    pub shard: (usize, usize),
}

/// A sweep ready to solve: the plan as it is flown and the operation varied.
pub struct Sweep {
    /// The plan, every wait and tof in seconds (prescribed-v_rel tofs solved), so that
    /// the sweep centres on the plan flown.
    pub plan: crate::engine::Scenario,
    /// The payload's index.
    pub payload: usize,
    /// The operation's index (from 0).
    pub op: usize,
    /// What varies.
    pub vary: Vary,
    /// The values (this shard's).
    pub range: ValueRange,
    /// The files the script read (outputs may not overwrite them).
    pub inputs: Vec<std::path::PathBuf>,
    /// What makes this sweep the sweep it is, for the CSV's first line.
    pub identity: String,
}

/// Checks the script and prepares the sweep `spec` of it.
pub fn sweep(src: &Source, spec: &SweepSpec) -> Result<Sweep, Failure> {
    let plain = |m: String| Failure::Plain(m);
    let super::Checked { program, .. } = super::check(src)?;
    if program.campaign.is_some() {
        return Err(plain(format!(
            "{} repeats its traffic as a campaign; a sweep varies one operation of one mission (drop `every` and `cycles` to sweep one cycle)",
            src.name
        )));
    }
    let op = spec.op.as_str();
    let scn = &program.scenario;
    let (name, n) = match op.split_once(':') {
        Some((p, n)) => match n.parse::<usize>() {
            Ok(n) if n >= 1 => (p, n),
            Ok(_) => {
                return Err(plain(format!(
                    "--op {op}: the operation number counts from 1"
                )));
            }
            Err(_) => {
                return Err(plain(format!(
                    "--op {op}: `{n}` is not an operation number (1, 2, ... up to the payload's count)"
                )));
            }
        },
        None => (op, 1),
    };
    let Some(payload) = scn.payloads.iter().position(|x| x.name == name) else {
        let names: Vec<&str> = scn.payloads.iter().map(|x| x.name.as_str()).collect();
        return Err(plain(format!(
            "no payload `{name}` in {} (payloads: {})",
            src.name,
            names.join(", ")
        )));
    };
    let count = scn.payloads[payload].ops.len();
    if n > count {
        return Err(plain(format!(
            "--op {op}: payload {name} has {count} operation{}, so N is at most {count}",
            if count == 1 { "" } else { "s" }
        )));
    }
    if scn.payloads[payload].ops[n - 1].tip.is_some() {
        return Err(plain(format!(
            "--op {op}: operation {n} of payload {name} is a catch or toss at a tether's tip, which a sweep does not vary (its time is a perigee passage or a given time)"
        )));
    }
    let range = value_range(spec.from, spec.to, spec.step, spec.shard).map_err(plain)?;
    if let Some(p) = scn.payloads.iter().find(|p| p.at_tips()) {
        return Err(plain(format!(
            "a sweep does not vary catches and tosses at tethers' tips yet, and payload {} is caught or tossed at one",
            p.name
        )));
    }
    let plan = crate::engine::estimate(scn)
        .and_then(|e| crate::engine::vrel::resolve_vrel(&e))
        .map_err(|e| plain(e.to_string()))?;
    // The operation must be one a sweep can vary.
    Sweeper::new(&plan, payload, n - 1, spec.vary).map_err(|e| plain(e.to_string()))?;
    let identity = crate::optimize::sweep::identity(src.name, src.text, op, spec.vary, &range);
    let mut inputs = program.inputs.clone();
    inputs.extend(src.path.map(std::path::Path::to_path_buf));
    Ok(Sweep {
        plan,
        payload,
        op: n - 1,
        vary: spec.vary,
        range,
        inputs,
        identity,
    })
}

impl Sweep {
    /// Solves these values (in parallel), in their order.
    pub fn rows(&self, values: &[(usize, f64)]) -> Result<Vec<SweepRow>, String> {
        Sweeper::new(&self.plan, self.payload, self.op, self.vary)
            .and_then(|s| s.rows(values))
            .map_err(|e| e.to_string())
    }
}
