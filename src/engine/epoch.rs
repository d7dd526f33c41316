//! Absolute time: the mission epoch, and mission seconds as calendar epochs (hifitime).
//!
//! The mission clock counts uniform seconds from the epoch: the independent variable of
//! the equations of motion, taken as Terrestrial Time (TT), the coordinate time of a
//! geocentric problem (TDB differs from it by under 2 ms, periodically). A calendar date
//! in UTC therefore steps over leap seconds: 86400 mission seconds from noon UTC before a
//! leap second is 11:59:59 UTC the next day.

use hifitime::leap_seconds::LatestLeapSeconds;
use hifitime::{Duration, Epoch, TimeScale};
use serde::{Deserialize, Serialize};

/// An instant and the time scale it is written in. The instant is held in TAI, which
/// every scale converts to without ambiguity; UTC, whose leap seconds hifitime's own
/// conversion from TAI places up to a leap's length early, is read and written here
/// (`23:59:60` included).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissionEpoch {
    /// The instant, in TAI.
    pub tai: Epoch,
    /// The scale it is shown in.
    pub scale: TimeScale,
}

impl MissionEpoch {
    /// The instant `e`, shown in `e`'s own scale.
    pub fn from_epoch(e: Epoch) -> Self {
        Self {
            tai: e.to_time_scale(TimeScale::TAI),
            scale: e.time_scale,
        }
    }

    /// The same instant shown in `scale`.
    pub fn in_scale(self, scale: TimeScale) -> Self {
        Self { scale, ..self }
    }
}

/// The epoch of t = 0 when a script sets none: J2000.0, 2000-01-01T12:00:00 TT.
pub fn default_epoch() -> MissionEpoch {
    MissionEpoch::from_epoch(Epoch::from_gregorian(
        2000,
        1,
        1,
        12,
        0,
        0,
        0,
        TimeScale::TT,
    ))
}

/// The instant `t_s` mission seconds after `epoch0`, in `epoch0`'s time scale.
pub fn epoch_at(epoch0: MissionEpoch, t_s: f64) -> MissionEpoch {
    MissionEpoch {
        tai: epoch0.tai + Duration::from_seconds(t_s),
        scale: epoch0.scale,
    }
}

/// The instant `e` as TT seconds after J2000.0 (2000-01-01T12:00:00 TT), the time the
/// Moon's and Sun's series take.
pub fn tt_seconds_after_j2000(e: MissionEpoch) -> f64 {
    seconds_after(default_epoch(), e)
}

/// Mission seconds from `epoch0` to `e` (negative before it).
pub fn seconds_after(epoch0: MissionEpoch, e: MissionEpoch) -> f64 {
    (e.tai - epoch0.tai).to_seconds()
}

/// The IERS leap seconds: each as the UTC midnight it starts (as TAI-calendar seconds
/// since 1900, the count a leap-free calendar gives) and TAI - UTC from then on, s.
fn leaps() -> impl Iterator<Item = (Duration, Duration)> {
    LatestLeapSeconds::default()
        .filter(|l| l.announced_by_iers)
        .map(|l| {
            (
                Duration::from_seconds(l.timestamp_tai_s),
                Duration::from_seconds(l.delta_at),
            )
        })
}

/// TAI - UTC at the UTC time whose leap-free count is `nominal` (0 before 1972, as the
/// conversion of every other scale has it).
fn offset_at_utc(nominal: Duration) -> Duration {
    leaps()
        .take_while(|(t, _)| *t <= nominal)
        .last()
        .map_or(Duration::ZERO, |(_, d)| d)
}

/// A UTC calendar time as an instant: `second` may be 60 in the last minute of a day that
/// ends with a leap second. None for a time that is not one.
pub fn utc_instant(
    (y, mo, d): (i32, u8, u8),
    (h, mi, second, ns): (u8, u8, u8, u32),
) -> Option<Epoch> {
    if second == 60 {
        // The leap second starts where 23:59:59 + 1 s would be the next midnight.
        let last = Epoch::maybe_from_gregorian(y, mo, d, h, mi, 59, 0, TimeScale::TAI).ok()?;
        let midnight = last.to_tai_duration() + Duration::from_seconds(1.0);
        let mut before = Duration::ZERO;
        for (t, delta) in leaps() {
            if t == midnight && (h, mi) == (23, 59) {
                if delta <= before {
                    return None;
                }
                let tai = midnight + before + Duration::from_total_nanoseconds(i128::from(ns));
                return Some(Epoch::from_tai_duration(tai));
            }
            before = delta;
        }
        return None;
    }
    let nominal = Epoch::maybe_from_gregorian(y, mo, d, h, mi, second, ns, TimeScale::TAI)
        .ok()?
        .to_tai_duration();
    Some(Epoch::from_tai_duration(nominal + offset_at_utc(nominal)))
}

/// The UTC calendar of a TAI instant: (y, mo, d, h, mi, s, ns), with s = 60 during a
/// leap second.
fn utc_calendar(tai: Duration) -> (i32, u8, u8, u8, u8, u8, u32) {
    let mut before = Duration::ZERO;
    let mut nominal = tai;
    for (t, delta) in leaps() {
        let starts = t + delta; // the TAI instant of that UTC midnight
        if tai >= starts {
            nominal = tai - delta;
            before = delta;
            continue;
        }
        let leap_starts = t + before;
        if tai >= leap_starts {
            // Inside the leap: 23:59:59 of the day before, plus the seconds into it.
            let into = tai - leap_starts;
            let last = Epoch::from_tai_duration(t - Duration::from_seconds(1.0));
            let (y, mo, d, h, mi, _, _) = last.to_gregorian(TimeScale::TAI);
            let whole = into.to_seconds().floor();
            let ns = (into - Duration::from_seconds(whole)).total_nanoseconds();
            return (y, mo, d, h, mi, 60 + whole as u8, ns as u32);
        }
        break;
    }
    Epoch::from_tai_duration(nominal).to_gregorian(TimeScale::TAI)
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

/// `e` rounded to a multiple of `step` of its time scale `ts`.
pub fn round_in(e: MissionEpoch, ts: TimeScale, step: Duration) -> MissionEpoch {
    let tai = match ts {
        // Whole seconds from TAI: rounding the instant is rounding its UTC time.
        TimeScale::UTC => e.tai.round(step),
        _ => e
            .tai
            .to_time_scale(ts)
            .round(step)
            .to_time_scale(TimeScale::TAI),
    };
    MissionEpoch {
        tai,
        scale: e.scale,
    }
}

/// `e` as `YYYY-MM-DDThh:mm:ss.fff` in time scale `ts`, rounded to `decimals` (0 to 9)
/// digits of the second, without the scale's name.
pub fn iso(e: MissionEpoch, ts: TimeScale, decimals: u32) -> String {
    let decimals = decimals.min(9);
    let step_ns = 10i64.pow(9 - decimals);
    let rounded = round_in(e, ts, Duration::from_total_nanoseconds(i128::from(step_ns)));
    let (y, mo, d, h, mi, s, ns) = match ts {
        TimeScale::UTC => utc_calendar(rounded.tai.to_tai_duration()),
        _ => rounded.tai.to_time_scale(ts).to_gregorian(ts),
    };
    let mut out = format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}");
    if decimals > 0 {
        let frac = i64::from(ns) / step_ns;
        out.push_str(&format!(".{frac:0width$}", width = decimals as usize));
    }
    out
}

/// `e` in its own time scale to `decimals` digits, with the scale's name:
/// `2031-03-20T12:00:00.000 UTC`.
pub fn text(e: MissionEpoch, decimals: u32) -> String {
    format!("{} {}", iso(e, e.scale, decimals), scale_name(e.scale))
}

/// [`text`] to the millisecond.
pub fn display(e: MissionEpoch) -> String {
    text(e, 3)
}

/// The calendar epoch of mission time `t_s` as [`text`], when the mission has an epoch.
pub fn label(epoch0: Option<MissionEpoch>, t_s: f64, decimals: u32) -> Option<String> {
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

    fn utc(y: i32, mo: u8, d: u8, h: u8, mi: u8, s: u8, ns: u32) -> MissionEpoch {
        MissionEpoch {
            tai: utc_instant((y, mo, d), (h, mi, s, ns)).expect("a UTC time"),
            scale: TimeScale::UTC,
        }
    }

    #[test]
    fn a_day_across_a_leap_second_is_one_second_short_in_utc() {
        // 2016-12-31 ended with a leap second.
        let e0 = utc(2016, 12, 31, 12, 0, 0, 0);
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
    fn the_seconds_around_a_leap_are_shown_as_they_are() {
        let e = utc(2016, 12, 31, 23, 59, 59, 0);
        assert_eq!(display(e), "2016-12-31T23:59:59.000 UTC");
        let leap = utc(2016, 12, 31, 23, 59, 60, 500_000_000);
        assert_eq!(display(leap), "2016-12-31T23:59:60.500 UTC");
        assert_eq!(seconds_after(e, leap), 1.5);
        assert_eq!(display(epoch_at(e, 2.0)), "2017-01-01T00:00:00.000 UTC");
        assert_eq!(iso(leap, TimeScale::TAI, 1), "2017-01-01T00:00:36.5");
        // 23:59:60 only where a leap second is.
        assert!(utc_instant((2016, 12, 30), (23, 59, 60, 0)).is_none());
        assert!(utc_instant((2016, 12, 31), (23, 58, 60, 0)).is_none());
        for (y, mo, d) in [(2015, 6, 30), (2012, 6, 30), (1972, 6, 30)] {
            let e = utc(y, mo, d, 23, 59, 60, 0);
            assert_eq!(
                iso(e, TimeScale::UTC, 0),
                format!("{y}-{mo:02}-{d}T23:59:60")
            );
            assert_eq!(
                display(epoch_at(e, -1.0)),
                format!("{y}-{mo:02}-{d}T23:59:59.000 UTC")
            );
        }
    }

    #[test]
    fn seconds_after_inverts_epoch_at() {
        let e0 = utc(2031, 3, 20, 12, 0, 0, 0);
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
        let e = utc(2031, 3, 20, 12, 0, 59, 999_600_000);
        assert_eq!(iso(e, TimeScale::UTC, 3), "2031-03-20T12:01:00.000");
        assert_eq!(display(e), "2031-03-20T12:01:00.000 UTC");
    }
}
