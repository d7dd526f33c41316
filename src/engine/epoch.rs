//! Absolute time: the mission epoch, and mission seconds as calendar epochs (hifitime).
//!
//! The mission clock counts uniform seconds from the epoch: the independent variable of
//! the equations of motion, taken as Terrestrial Time (TT), the coordinate time of a
//! geocentric problem (TDB differs from it by under 2 ms, periodically). A calendar date
//! in UTC therefore steps over leap seconds: 86400 mission seconds from noon UTC before a
//! leap second is 11:59:59 UTC the next day.

use hifitime::{Duration, Epoch, TimeScale};

/// The epoch of t = 0 when a script sets none: J2000.0, 2000-01-01T12:00:00 TT.
pub fn default_epoch() -> Epoch {
    Epoch::from_gregorian(2000, 1, 1, 12, 0, 0, 0, TimeScale::TT)
}

/// The calendar epoch `t_s` mission seconds after `epoch0`, in `epoch0`'s time scale.
pub fn epoch_at(epoch0: Epoch, t_s: f64) -> Epoch {
    let tt = epoch0.to_time_scale(TimeScale::TT) + Duration::from_seconds(t_s);
    tt.to_time_scale(epoch0.time_scale)
}

/// Mission seconds from `epoch0` to `e` (negative before it).
pub fn seconds_after(epoch0: Epoch, e: Epoch) -> f64 {
    (e.to_time_scale(TimeScale::TT) - epoch0.to_time_scale(TimeScale::TT)).to_seconds()
}

/// The name of a time scale as scripts write it (the first word [`SCALES`] gives it).
/// Every epoch relay holds comes from a script or is [`default_epoch`], so every scale
/// it meets is listed.
pub fn scale_name(ts: TimeScale) -> &'static str {
    SCALES
        .iter()
        .find(|(_, t)| *t == ts)
        .map_or("TT", |(name, _)| name)
}

/// `e` as `YYYY-MM-DDThh:mm:ss.fff` in time scale `ts`, rounded to `decimals` (0 to 9)
/// digits of the second, without the scale's name.
pub fn iso(e: Epoch, ts: TimeScale, decimals: u32) -> String {
    let decimals = decimals.min(9);
    let step_ns = 10i64.pow(9 - decimals);
    let rounded = e
        .to_time_scale(ts)
        .round(Duration::from_total_nanoseconds(i128::from(step_ns)));
    let (y, mo, d, h, mi, s, ns) = rounded.to_gregorian(ts);
    let mut out = format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}");
    if decimals > 0 {
        let frac = i64::from(ns) / step_ns;
        out.push_str(&format!(".{frac:0width$}", width = decimals as usize));
    }
    out
}

/// `e` in its own time scale to `decimals` digits, with the scale's name:
/// `2031-03-20T12:00:00.000 UTC`.
pub fn text(e: Epoch, decimals: u32) -> String {
    format!(
        "{} {}",
        iso(e, e.time_scale, decimals),
        scale_name(e.time_scale)
    )
}

/// [`text`] to the millisecond.
pub fn display(e: Epoch) -> String {
    text(e, 3)
}

/// The calendar epoch of mission time `t_s` as [`text`], when the mission has an epoch.
pub fn label(epoch0: Option<Epoch>, t_s: f64, decimals: u32) -> Option<String> {
    epoch0.map(|e0| text(epoch_at(e0, t_s), decimals))
}

/// The time scales a script may name, with their words (the first is the canonical one).
pub const SCALES: &[(&str, TimeScale)] = &[
    ("UTC", TimeScale::UTC),
    ("TAI", TimeScale::TAI),
    ("TT", TimeScale::TT),
    ("TDB", TimeScale::TDB),
    ("ET", TimeScale::ET),
    ("GPST", TimeScale::GPST),
    ("GPS", TimeScale::GPST),
    ("GST", TimeScale::GST),
    ("BDT", TimeScale::BDT),
    ("QZSST", TimeScale::QZSST),
    ("TCG", TimeScale::TCG),
    ("TCB", TimeScale::TCB),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_day_across_a_leap_second_is_one_second_short_in_utc() {
        // 2016-12-31 ended with a leap second.
        let e0 = Epoch::from_gregorian(2016, 12, 31, 12, 0, 0, 0, TimeScale::UTC);
        assert_eq!(
            iso(epoch_at(e0, 86_400.0), TimeScale::UTC, 3),
            "2017-01-01T11:59:59.000"
        );
        assert_eq!(
            iso(epoch_at(e0, 86_400.0), TimeScale::TAI, 0),
            "2017-01-01T12:00:36"
        );
    }

    #[test]
    fn seconds_after_inverts_epoch_at() {
        let e0 = Epoch::from_gregorian(2031, 3, 20, 12, 0, 0, 0, TimeScale::UTC);
        for t in [0.0, 1.5, 2_500.123_456_789, 3.1e7] {
            assert!((seconds_after(e0, epoch_at(e0, t)) - t).abs() < 2e-9, "{t}");
        }
        // J2000 is 2000-01-01T11:58:55.816 UTC.
        assert_eq!(
            iso(default_epoch(), TimeScale::UTC, 3),
            "2000-01-01T11:58:55.816"
        );
    }

    #[test]
    fn rounding_carries_into_the_minute() {
        let e = Epoch::from_gregorian(2031, 3, 20, 12, 0, 59, 999_600_000, TimeScale::UTC);
        assert_eq!(iso(e, TimeScale::UTC, 3), "2031-03-20T12:01:00.000");
        assert_eq!(display(e), "2031-03-20T12:01:00.000 UTC");
    }
}
