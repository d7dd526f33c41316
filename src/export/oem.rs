//! CCSDS Orbit Ephemeris Messages (OEM 2.0, CCSDS 502.0-B-3), in the KVN text form: one
//! file per station and per payload, one segment per piece between events.
//!
//! Written by hand: the format is a few lines of `KEY = value` and a table, and no Rust
//! crate for CCSDS messages is kept up to date with the standard. The tests read the
//! files back with an independent parser (the Python `oem` package).
//!
//! The frame: relay's equations of motion are in an inertial frame centred on the Earth,
//! with z along the axis of J2's symmetry (the Earth's mean rotation axis) and no
//! precession or nutation. The closest named frame is EME2000, the mean equator and
//! equinox of J2000 (GCRF differs from it by a fixed 23 milliarcseconds), so that is the
//! label. Positions are in km and velocities in km/s, as the standard wants.

use super::{BodyKind, Piece, Track, count_samples, sample_piece, sample_times, tracks};
use crate::engine::epoch::{MissionEpoch, default_epoch, epoch_at, iso, round_in, seconds_after};
use crate::engine::{Scenario, Solution};
use hifitime::{Duration, Epoch, TimeScale};
use nalgebra::Matrix6;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The interpolation a reader should use between samples, and its degree (lowered for a
/// piece with fewer samples).
const INTERPOLATION: &str = "LAGRANGE";
const INTERPOLATION_DEGREE: usize = 7;

/// Decimals of the second in the epochs: samples are taken at the microsecond the
/// epoch shows, so a reader's time and relay's state agree exactly.
const DECIMALS: u32 = 6;

/// The time scale the messages are written in, and its CCSDS name: the script's own
/// scale when CCSDS names it, otherwise UTC.
pub fn time_system(e0: MissionEpoch) -> (TimeScale, &'static str) {
    match e0.scale {
        TimeScale::UTC => (TimeScale::UTC, "UTC"),
        TimeScale::TAI => (TimeScale::TAI, "TAI"),
        TimeScale::TT => (TimeScale::TT, "TT"),
        TimeScale::TDB | TimeScale::ET => (TimeScale::TDB, "TDB"),
        TimeScale::GPST => (TimeScale::GPST, "GPS"),
        TimeScale::TCG => (TimeScale::TCG, "TCG"),
        TimeScale::TCB => (TimeScale::TCB, "TCB"),
        _ => (TimeScale::UTC, "UTC"),
    }
}

/// A sample time on the microsecond grid of the written epochs: its mission seconds and
/// its epoch text.
fn grid_time(e0: MissionEpoch, ts: TimeScale, t_s: f64) -> (f64, String) {
    let step = Duration::from_total_nanoseconds(1000);
    let mut e = round_in(epoch_at(e0, t_s), ts, step);
    // No sample before the mission starts: an epoch off the grid rounds up at t = 0.
    if seconds_after(e0, e) < 0.0 {
        e = round_in(epoch_at(e0, t_s + 1e-6), ts, step);
    }
    (seconds_after(e0, e), iso(e, ts, DECIMALS))
}

/// The creation date: `SOURCE_DATE_EPOCH` (seconds since 1970, for reproducible files)
/// when set, else now.
fn creation_date() -> String {
    let unix_s = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    let e = MissionEpoch::from_epoch(Epoch::from_unix_seconds(unix_s as f64));
    iso(e, TimeScale::UTC, 0)
}

/// One piece's samples: (epoch text, state), on the written grid.
fn piece_samples(
    sol: &Solution,
    piece: &Piece,
    e0: MissionEpoch,
    ts: TimeScale,
    step_s: f64,
) -> Result<Vec<(String, crate::astro::State)>, String> {
    let mut grid: Vec<(f64, String)> = Vec::new();
    for t in sample_times(piece, super::piece_step_s(piece, step_s)) {
        let (t_r, text) = grid_time(e0, ts, t);
        if grid.last().is_none_or(|(_, last)| *last < text) {
            grid.push((t_r, text));
        }
    }
    let times: Vec<f64> = grid.iter().map(|(t, _)| *t).collect();
    let states = sample_piece(sol, piece, &times)?;
    Ok(grid.into_iter().map(|(_, s)| s).zip(states).collect())
}

/// The OEM of one body.
pub fn oem_text(
    sol: &Solution,
    track: &Track,
    e0: MissionEpoch,
    step_s: f64,
    covariances: &[&FlightCovariance],
) -> Result<String, String> {
    let (ts, ts_name) = time_system(e0);
    let mut s = String::new();
    let _ = writeln!(s, "CCSDS_OEM_VERS = 2.0");
    let _ = writeln!(
        s,
        "COMMENT {} {} of a relay mission, {} arcs split at every event",
        match track.kind {
            BodyKind::Station => "Relay station",
            BodyKind::Payload => "Payload",
            BodyKind::Tip => "Tether tip",
        },
        track.name,
        track.pieces.len()
    );
    let _ = writeln!(
        s,
        "COMMENT Frame: relay's inertial Earth-centred frame, z along the J2 axis, taken as EME2000"
    );
    let _ = writeln!(s, "CREATION_DATE = {}", creation_date());
    let _ = writeln!(s, "ORIGINATOR = relay {}", env!("CARGO_PKG_VERSION"));
    for piece in &track.pieces {
        let samples = piece_samples(sol, piece, e0, ts, step_s)?;
        let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
            continue;
        };
        s.push('\n');
        let _ = writeln!(s, "META_START");
        let _ = writeln!(s, "OBJECT_NAME = {}", track.name);
        let _ = writeln!(s, "OBJECT_ID = {}", track.name);
        let _ = writeln!(s, "CENTER_NAME = EARTH");
        let _ = writeln!(s, "REF_FRAME = EME2000");
        let _ = writeln!(s, "TIME_SYSTEM = {ts_name}");
        let _ = writeln!(s, "START_TIME = {}", first.0);
        let _ = writeln!(s, "USEABLE_START_TIME = {}", first.0);
        let _ = writeln!(s, "USEABLE_STOP_TIME = {}", last.0);
        let _ = writeln!(s, "STOP_TIME = {}", last.0);
        if samples.len() > 1 {
            let _ = writeln!(s, "INTERPOLATION = {INTERPOLATION}");
            let _ = writeln!(
                s,
                "INTERPOLATION_DEGREE = {}",
                INTERPOLATION_DEGREE.min(samples.len() - 1)
            );
        }
        let _ = writeln!(s, "META_STOP");
        let _ = writeln!(s, "COMMENT {}", piece.what);
        for (text, st) in &samples {
            let (r, v) = (st.r_km, st.v_km_s);
            let _ = writeln!(
                s,
                "{text} {:.7} {:.7} {:.7} {:.10} {:.10} {:.10}",
                r.x, r.y, r.z, v.x, v.y, v.z
            );
        }
        if let Some(c) = covariances
            .iter()
            .find(|c| (c.t0_s - piece.t0_s).abs() < 1e-6 && (c.t1_s - piece.t1_s).abs() < 1e-6)
        {
            covariance_block(&mut s, (&first.0, &last.0), c);
        }
    }
    Ok(s)
}

/// The file name of each body's OEM in the output folder.
pub fn file_names(scn: &Scenario) -> Vec<String> {
    let tips = scn
        .stations
        .iter()
        .filter(|s| s.tether.is_some())
        .map(|s| format!("{}.tip", s.name));
    scn.stations
        .iter()
        .map(|s| s.name.clone())
        .chain(tips)
        .chain(scn.payloads.iter().map(|p| p.name.clone()))
        .map(|n| format!("{n}.oem"))
        .collect()
}

/// A payload's free flight with its covariances (inertial, km and km/s): just after the
/// throw and at the catch, from a dispersion analysis.
#[derive(Debug, Clone)]
pub struct FlightCovariance {
    /// The payload's name.
    pub payload: String,
    /// The throw's time, s.
    pub t0_s: f64,
    /// The catch's time, s.
    pub t1_s: f64,
    /// At the throw.
    pub start: Matrix6<f64>,
    /// At the catch.
    pub end: Matrix6<f64>,
}

/// The payloads' flights of a dispersion analysis, for the OEM's COVARIANCE blocks.
pub fn flight_covariances(
    scn: &Scenario,
    d: &crate::engine::dispersion::DispersionReport,
) -> Vec<FlightCovariance> {
    d.throws
        .iter()
        .map(|t| FlightCovariance {
            payload: scn.payloads[t.throw.payload].name.clone(),
            t0_s: t.throw.time_s,
            t1_s: t.throw.time_s + t.throw.tof_s,
            start: t.start_covariance,
            end: t.arrival_covariance,
        })
        .collect()
}

/// The COVARIANCE block of a flight: the lower triangle of each 6 x 6 matrix, a row per
/// line, at the flight's first and last epochs (CCSDS 502.0-B-2, section 5.2.5).
fn covariance_block(s: &mut String, epochs: (&str, &str), c: &FlightCovariance) {
    let _ = writeln!(s, "COVARIANCE_START");
    for (epoch, m) in [(epochs.0, &c.start), (epochs.1, &c.end)] {
        let _ = writeln!(s, "EPOCH = {epoch}");
        let _ = writeln!(s, "COV_REF_FRAME = EME2000");
        for i in 0..6 {
            let row: Vec<String> = (0..=i).map(|j| format!("{:.7e}", m[(i, j)])).collect();
            let _ = writeln!(s, "{}", row.join(" "));
        }
    }
    let _ = writeln!(s, "COVARIANCE_STOP");
}

/// Writes one OEM per station and payload into `dir`, with the covariances of the
/// payloads' flights given (from a `dispersion`); returns the files written.
pub fn write_oem(
    scn: &Scenario,
    sol: &Solution,
    dir: &Path,
    step_s: f64,
    covariances: &[FlightCovariance],
) -> Result<Vec<PathBuf>, String> {
    let tracks = tracks(scn, sol);
    count_samples(&tracks, step_s)?;
    let e0 = scn.settings.epoch.unwrap_or_else(default_epoch);
    crate::files::make_output_dir(dir)?;
    let mut written = Vec::new();
    for t in &tracks {
        let mine: Vec<&FlightCovariance> = covariances
            .iter()
            .filter(|c| c.payload == t.name && t.kind == BodyKind::Payload)
            .collect();
        let text = oem_text(sol, t, e0, step_s, &mine)?;
        let path = dir.join(format!("{}.oem", t.name));
        crate::files::write_whole(&path, &text)
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}
