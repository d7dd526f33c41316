//! CZML for CesiumJS: stations and payloads as entities with sampled positions and
//! trails, the events as labelled points, and a clock spanning the mission.
//!
//! Built with serde_json values: a CZML document is a JSON array of packets, and the
//! `czml` crates on crates.io cover too little of it (no interval lists of properties).
//! Positions are in the INERTIAL frame (CesiumJS's ICRF, which relay's frame is taken as,
//! see the OEM notes), in metres, one interval per piece between events so that no
//! interpolation runs across a velocity jump.

use super::{BodyKind, DEFAULT_STEP_S, Track, count_samples, sample_piece, sample_times, tracks};
use crate::engine::epoch::MissionEpoch;
use crate::engine::epoch::{default_epoch, epoch_at, iso};
use crate::engine::{EventKind, Scenario, Solution};
use hifitime::TimeScale;
use serde_json::{Value, json};

/// A UTC time as CZML writes it, `2031-03-20T12:00:00.000000Z`.
fn utc(e0: MissionEpoch, t_s: f64) -> String {
    format!("{}Z", iso(epoch_at(e0, t_s), TimeScale::UTC, 6))
}

fn rgba(kind: BodyKind, k: usize) -> [u8; 4] {
    // Stations in blues, payloads in warm colours, alternating in lightness.
    let light = k.is_multiple_of(2);
    match (kind, light) {
        (BodyKind::Station, true) => [90, 170, 255, 255],
        (BodyKind::Station, false) => [60, 120, 220, 255],
        (BodyKind::Payload, true) => [255, 170, 40, 255],
        (BodyKind::Payload, false) => [240, 90, 60, 255],
    }
}

/// The packet of one body: its positions by piece, a point, a label and a trail.
fn body_packet(
    sol: &Solution,
    track: &Track,
    k: usize,
    e0: MissionEpoch,
    step_s: f64,
) -> Result<Value, String> {
    let mut intervals = Vec::new();
    for piece in &track.pieces {
        let times = sample_times(piece, step_s);
        let states = sample_piece(sol, piece, &times)?;
        let mut cartesian = Vec::with_capacity(4 * times.len());
        for (t, s) in times.iter().zip(&states) {
            cartesian.extend([
                t - piece.t0_s,
                s.r_km.x * 1e3,
                s.r_km.y * 1e3,
                s.r_km.z * 1e3,
            ]);
        }
        intervals.push(json!({
            "interval": format!("{}/{}", utc(e0, piece.t0_s), utc(e0, piece.t1_s)),
            "epoch": utc(e0, piece.t0_s),
            "referenceFrame": "INERTIAL",
            "interpolationAlgorithm": "LAGRANGE",
            "interpolationDegree": 5.min(times.len().saturating_sub(1)).max(1),
            "cartesian": cartesian,
        }));
    }
    let (Some(first), Some(last)) = (track.pieces.first(), track.pieces.last()) else {
        return Ok(Value::Null);
    };
    let color = rgba(track.kind, k);
    // A trail of about one revolution of the body's orbit at its start.
    let trail_s = crate::astro::state_to_elements(&first.arc_start, sol.mu_km3_s2)
        .map(|el| el.period_s(sol.mu_km3_s2))
        .ok()
        .filter(|p| p.is_finite())
        .unwrap_or(6.0 * 3600.0);
    let what = match track.kind {
        BodyKind::Station => "relay station",
        BodyKind::Payload => "payload",
    };
    Ok(json!({
        "id": track.name,
        "name": track.name,
        "description": format!("{what} {}", track.name),
        "availability": format!("{}/{}", utc(e0, first.t0_s), utc(e0, last.t1_s)),
        "position": intervals,
        "point": {
            "pixelSize": if track.kind == BodyKind::Station { 9 } else { 6 },
            "color": { "rgba": color },
            "outlineColor": { "rgba": [0, 0, 0, 255] },
            "outlineWidth": 1,
        },
        "label": {
            "text": track.name,
            "font": "12pt sans-serif",
            "fillColor": { "rgba": color },
            "horizontalOrigin": "LEFT",
            "pixelOffset": { "cartesian2": [10, 0] },
        },
        "path": {
            "leadTime": 0,
            "trailTime": trail_s,
            "width": if track.kind == BodyKind::Station { 2.0 } else { 1.5 },
            "resolution": step_s.max(1.0),
            "material": { "solidColor": { "color": { "rgba": [color[0], color[1], color[2], 160] } } },
        },
    }))
}

/// The CZML document of a solved mission, sampled every `step_s` (0: the default step).
pub fn czml(scn: &Scenario, sol: &Solution, step_s: f64) -> Result<Value, String> {
    let tracks = tracks(scn, sol);
    let step_s = if step_s > 0.0 {
        step_s
    } else {
        budget_step_s(&tracks)
    };
    count_samples(&tracks, step_s)?;
    let e0 = scn.settings.epoch.unwrap_or_else(default_epoch);
    let end_s = sol.mission_time_s.max(1.0);
    let mut packets = vec![json!({
        "id": "document",
        "name": "relay mission",
        "version": "1.0",
        "clock": {
            "interval": format!("{}/{}", utc(e0, 0.0), utc(e0, end_s)),
            "currentTime": utc(e0, 0.0),
            "multiplier": (end_s / 120.0).round().max(1.0),
            "range": "LOOP_STOP",
            "step": "SYSTEM_CLOCK_MULTIPLIER",
        },
    })];
    let (mut ks, mut kp) = (0, 0);
    for t in &tracks {
        let k = match t.kind {
            BodyKind::Station => &mut ks,
            BodyKind::Payload => &mut kp,
        };
        let p = body_packet(sol, t, *k, e0, step_s)?;
        *k += 1;
        if !p.is_null() {
            packets.push(p);
        }
    }
    // Each event is a labelled point where it happened, shown for a while after it.
    let shown_s = (end_s / 50.0).max(600.0);
    for (n, ev) in sol.events.iter().enumerate() {
        let r = ev.station_before.r_km;
        let (payload, at) = (
            &scn.payloads[ev.event.payload].name,
            &scn.stations[ev.event.station].name,
        );
        let text = match ev.event.kind {
            EventKind::Ejection => format!(
                "{payload} thrown {at} -> {} ({:.3} km/s)",
                scn.stations[ev.event.other].name, ev.v_rel_km_s
            ),
            EventKind::Attachment => {
                format!("{payload} caught by {at} ({:.3} km/s)", ev.v_rel_km_s)
            }
        };
        packets.push(json!({
            "id": format!("event/{}", n + 1),
            "name": text,
            "description": format!("{text} at t = {:.3} s ({})", ev.event.time_s, utc(e0, ev.event.time_s)),
            "availability": format!("{}/{}", utc(e0, ev.event.time_s), utc(e0, ev.event.time_s + shown_s)),
            "position": {
                "referenceFrame": "INERTIAL",
                "cartesian": [r.x * 1e3, r.y * 1e3, r.z * 1e3],
            },
            "point": {
                "pixelSize": 5,
                "color": { "rgba": if ev.event.kind == EventKind::Ejection { [255, 255, 255, 255] } else { [120, 255, 120, 255] } },
            },
            "label": {
                "text": text,
                "font": "10pt sans-serif",
                "verticalOrigin": "BOTTOM",
                "pixelOffset": { "cartesian2": [0, -8] },
            },
        }));
    }
    Ok(Value::Array(packets))
}

/// Writes the CZML document of a solved mission to `path`.
/// The most samples a CZML of the default step holds, over all bodies: about 16 MB of
/// JSON, which CesiumJS loads in seconds (a year-long campaign at one minute would be
/// ten times that, and take a minute and a gigabyte to load).
pub const CZML_SAMPLES: usize = 200_000;

/// The default sample step: [`DEFAULT_STEP_S`], or longer so that the whole document
/// stays within [`CZML_SAMPLES`]. Cesium interpolates between samples (Lagrange, degree
/// 5), so a step of a few degrees of orbit still draws it smoothly.
fn budget_step_s(tracks: &[Track]) -> f64 {
    let pieces = tracks.iter().map(|t| t.pieces.len()).sum::<usize>();
    let span_s: f64 = tracks
        .iter()
        .flat_map(|t| &t.pieces)
        .map(|p| p.t1_s - p.t0_s)
        .sum();
    let room = CZML_SAMPLES
        .saturating_sub(2 * pieces)
        .max(CZML_SAMPLES / 4) as f64;
    (span_s / room).max(DEFAULT_STEP_S)
}

/// Writes the CZML document of a solved mission; a `step_s` of 0 is the default step
/// (see [`CZML_SAMPLES`]).
pub fn write_czml(
    scn: &Scenario,
    sol: &Solution,
    path: &std::path::Path,
    step_s: f64,
) -> Result<(), String> {
    let doc = czml(scn, sol, step_s)?;
    let text = serde_json::to_string(&doc).map_err(|e| format!("cannot write the CZML: {e}"))?;
    crate::files::write_whole(path, &text)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}
