//! Epochs: `set epoch`, and ejections `at` an absolute time, resolved against the epoch
//! once the whole script is read.

use super::*;
use crate::engine::epoch::{MissionEpoch, SCALES, display, epoch_at, seconds_after};
use crate::lang::syntax::EpochAst;
use hifitime::{Epoch, TimeScale};

/// Years an epoch may name: the span over which hifitime's UTC (with its leap seconds)
/// and the other scales are defined alike.
const YEARS: std::ops::RangeInclusive<i32> = 1900..=2500;

/// The furthest an `at` epoch may lie after the mission epoch, s (about 317 years).
pub const MAX_AT_S: f64 = 1e10;

/// An `at` ejection waiting for the mission epoch.
#[derive(Clone)]
pub(super) struct PendingAt {
    payload: usize,
    op: usize,
    epoch: MissionEpoch,
    origin: Origin,
}

impl Checker<'_> {
    /// The epoch written as `e`, in its time scale (UTC when none is written).
    pub(super) fn epoch(&self, e: &EpochAst) -> Result<MissionEpoch, Problem> {
        let src = &self.src;
        let scale = match &e.scale {
            None => TimeScale::UTC,
            Some(w) => match SCALES.iter().find(|(n, _)| *n == w.name) {
                Some((_, ts)) => *ts,
                None => {
                    let names = SCALES.iter().map(|(n, _)| *n);
                    return Err(err(
                        src,
                        Code::Value,
                        w.span,
                        format!("`{}` is not a time scale relay knows", w.name),
                        "unknown time scale",
                    )
                    .with_help(match did_you_mean(&w.name, names.clone()) {
                        Some(s) => format!(
                            "did you mean `{s}`? the scales are: {}",
                            names.collect::<Vec<_>>().join(", ")
                        ),
                        None => format!("the scales are: {}", names.collect::<Vec<_>>().join(", ")),
                    }));
                }
            },
        };
        let bad = |msg: String| {
            err(src, Code::Value, e.span, msg, "not a valid epoch")
                .with_help("write an epoch as YYYY-MM-DDThh:mm:ss[.fff] SCALE, such as 2031-03-20T12:00:00 UTC")
        };
        let num = |s: &str| s.parse::<u32>().ok();
        let mut d = e.date.split('-');
        let (Some(y), Some(mo), Some(day)) = (
            d.next().and_then(|s| s.parse::<i32>().ok()),
            d.next().and_then(num),
            d.next().and_then(num),
        ) else {
            return Err(bad(format!("`{}` is not a date", e.date)));
        };
        let (mut h, mut mi, mut s, mut ns) = (0, 0, 0, 0);
        if let Some(c) = &e.clock {
            let (hms, frac) = c.split_once('.').unwrap_or((c, ""));
            let mut parts = hms.split(':');
            h = parts.next().and_then(num).unwrap_or(99);
            mi = parts.next().and_then(num).unwrap_or(99);
            s = parts.next().map_or(Some(0), num).unwrap_or(99);
            if frac.len() > 9 {
                return Err(bad(format!(
                    "`{c}` has {} decimals; relay keeps epochs to the nanosecond (9)",
                    frac.len()
                )));
            }
            if !frac.is_empty() {
                ns = num(frac).unwrap_or(0) * 10u32.pow(9 - frac.len() as u32);
            }
        }
        if !YEARS.contains(&y) {
            return Err(err(
                src,
                Code::Range,
                e.span,
                format!(
                    "the year {y} is outside relay's epochs, {} to {}",
                    YEARS.start(),
                    YEARS.end()
                ),
                "year out of range",
            )
            .with_help("write an epoch between the years 1900 and 2500"));
        }
        let fit = |x: u32| u8::try_from(x).unwrap_or(u8::MAX);
        let (mo, day, h, mi, s) = (fit(mo), fit(day), fit(h), fit(mi), fit(s));
        let instant = if scale == TimeScale::UTC {
            // relay's own UTC: leap seconds where they are, `23:59:60` included.
            crate::engine::epoch::utc_instant((y, mo, day), (h, mi, s, ns))
        } else {
            Epoch::maybe_from_gregorian(y, mo, day, h, mi, s, ns, scale).ok()
        };
        instant
            .map(|tai| MissionEpoch::from_epoch(tai).in_scale(scale))
            .ok_or_else(|| {
                let p = bad(format!(
                    "{} {} is not a date and time of the {} scale",
                    e.date,
                    e.clock.as_deref().unwrap_or(""),
                    crate::engine::epoch::scale_name(scale)
                ));
                if s == 60 {
                    p.with_help("second 60 exists only in UTC, as the last second of a day that ends with a leap second (such as 2016-12-31T23:59:60 UTC)")
                } else {
                    p
                }
            })
    }

    /// `set epoch EPOCH`.
    pub(super) fn set_epoch(&mut self, v: &Value) {
        self.epoch_written = true;
        match v {
            Value::Epoch(e) => {
                if let Some(ep) = self.push(self.epoch(e)) {
                    self.program.scenario.settings.epoch = Some(ep);
                }
            }
            other => {
                let p = err(
                    &self.src,
                    Code::Value,
                    other.span(),
                    "`set epoch` takes a calendar date and time",
                    "not an epoch",
                )
                .with_help(
                    "write e.g. `set epoch 2031-03-20T12:00:00 UTC` (UTC, TAI, TT, TDB, GPST, ...)",
                );
                self.problems.push(p);
            }
        }
    }

    /// Remembers that operation `op` of payload `payload` is ejected at `epoch`.
    pub(super) fn defer_at(&mut self, payload: usize, op: usize, epoch: MissionEpoch, span: Span) {
        self.pending_at.push(PendingAt {
            payload,
            op,
            epoch,
            origin: Origin {
                src: self.src.clone(),
                span,
            },
        });
    }

    /// Turns every `at EPOCH` into seconds after the mission epoch, and refuses one before
    /// it, too far after it, or before the payload can have arrived.
    pub(super) fn resolve_at(&mut self) {
        let pending = std::mem::take(&mut self.pending_at);
        let Some(epoch0) = self.program.scenario.settings.epoch else {
            // A `set epoch` that was refused has its own diagnostic.
            for p in pending.into_iter().filter(|_| !self.epoch_written) {
                let e = err(
                    &p.origin.src,
                    Code::Missing,
                    p.origin.span,
                    "an ejection `at` an epoch needs the mission's epoch",
                    "no `set epoch`",
                )
                .with_help("add `set epoch 2031-03-20T12:00:00 UTC` (the time of t = 0), or write `after` a duration");
                self.problems.push(e);
            }
            return;
        };
        for p in pending {
            let at_s = seconds_after(epoch0, p.epoch);
            let problem = if at_s < 0.0 {
                Some((
                    Code::Range,
                    format!(
                        "{} is before the mission epoch {}",
                        display(p.epoch),
                        display(epoch0)
                    ),
                    "before t = 0".to_string(),
                    "eject at or after the mission epoch, or move `set epoch` earlier".to_string(),
                ))
            } else if at_s > MAX_AT_S {
                Some((
                    Code::Range,
                    format!(
                        "{} is {at_s:.3e} s after the mission epoch, over relay's limit of {MAX_AT_S:e} s",
                        display(p.epoch)
                    ),
                    "too far".to_string(),
                    "relay's missions span at most about 300 years".to_string(),
                ))
            } else {
                let op = &mut self.program.scenario.payloads[p.payload].ops[p.op];
                match &mut op.tip {
                    // A catch or toss at a tip: its time is checked against the events
                    // before it when they are solved.
                    Some(tip) => {
                        tip.when = crate::engine::tether::TipTime::At(at_s);
                        None
                    }
                    None => {
                        op.wait = Timing::At(at_s);
                        self.arrival_check(epoch0, &p, at_s)
                    }
                }
            };
            if let Some((code, msg, label, help)) = problem {
                let e = err(&p.origin.src, code, p.origin.span, msg, label).with_help(help);
                self.problems.push(e);
            }
        }
    }

    /// When every earlier wait and tof of the payload is given, whether it has arrived by
    /// `at_s`.
    fn arrival_check(
        &self,
        epoch0: MissionEpoch,
        p: &PendingAt,
        at_s: f64,
    ) -> Option<(Code, String, String, String)> {
        let ops = &self.program.scenario.payloads[p.payload].ops;
        let mut t_s = 0.0;
        for op in &ops[..p.op] {
            let wait_s = match op.wait {
                Timing::Seconds(s) => t_s + s,
                Timing::At(s) => s,
                Timing::Hohmann => return None,
            };
            t_s = wait_s + op.tof.seconds()?;
        }
        (at_s < t_s).then(|| {
            (
                Code::Plan,
                format!(
                    "{} arrives at its station at {} (t = {} s), after this ejection time {}",
                    self.program.scenario.payloads[p.payload].name,
                    display(epoch_at(epoch0, t_s)),
                    crate::astro::ms(t_s),
                    display(p.epoch)
                ),
                "before the payload arrives".to_string(),
                "eject at a later epoch, or shorten the waits and times of flight before it"
                    .to_string(),
            )
        })
    }
}
