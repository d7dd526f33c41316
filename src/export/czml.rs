//! CZML for CesiumJS: stations and payloads as entities with sampled positions and
//! trails, the events as labelled points, and a clock spanning the mission.
//!
//! Built with serde_json values: a CZML document is a JSON array of packets, and the
//! `czml` crates on crates.io cover too little of it (no interval lists of properties).
//! Positions are in the INERTIAL frame (CesiumJS's ICRF, which relay's frame is taken as,
//! see the OEM notes), in metres, one interval per piece between events so that no
//! interpolation runs across a velocity jump. Each sample carries its velocity, and
//! CesiumJS interpolates by Hermite polynomials through four samples and their
//! velocities; the default samples are spaced by each piece's own orbit (a fixed angle
//! of travel at its fastest), so a year-long campaign stays under a kilometre between
//! samples within its size budget.

use super::{
    BodyKind, DEFAULT_STEP_S, MIN_STEP_S, Piece, Track, count_samples, count_samples_by,
    sample_piece, tracks,
};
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
        (BodyKind::Tip, _) => [230, 200, 60, 255],
    }
}

/// The sample step of a piece: the written step, or the time its body takes at its
/// fastest on the piece (closest to the centre, on the two-body arc from its start) to
/// travel `spacing_rad`, or a circular orbit there to.
fn piece_step_s(piece: &Piece, mu_km3_s2: f64, sampling: Sampling) -> f64 {
    match sampling {
        Sampling::Step(step_s) => super::piece_step_s(piece, step_s),
        Sampling::Angle(spacing_rad) => {
            let h = crate::astro::kepler::angular_momentum_km2_s(&piece.arc_start).norm();
            let reach_s = piece.t1_s - piece.arc_t0_s;
            let r_km =
                crate::astro::kepler::min_radius_on_arc_km(&piece.arc_start, reach_s, mu_km3_s2)
                    .unwrap_or(piece.arc_start.r_km.norm());
            // A state with no rate (not a finite orbit): the default time step.
            // The faster of the angular rate and the free-fall rate there (a nearly
            // radial arc turns slowly but bends in time as fast as an orbit there).
            let rate_rad_s = (h / (r_km * r_km)).max((mu_km3_s2 / r_km.powi(3)).sqrt());
            // At a tether's tip, the arm's turning too.
            let rate_rad_s = piece
                .arm
                .map_or(rate_rad_s, |a| rate_rad_s.max(a.rate_rad_s.abs()));
            let step_s = spacing_rad / rate_rad_s;
            let step_s = if step_s.is_finite() && step_s > 0.0 {
                step_s
            } else {
                DEFAULT_STEP_S
            };
            // At least the four samples Cesium's Hermite interpolation spans.
            step_s
                .min((piece.t1_s - piece.t0_s) / (HERMITE_POINTS - 1) as f64)
                .max(MIN_STEP_S)
        }
    }
}

/// The sample times of a piece: its start, its end, and evenly between them at most
/// `step_s` apart. (Two samples far closer together than the rest would make the
/// Hermite interpolation through them amplify their rounding.)
fn even_times(piece: &Piece, step_s: f64) -> Vec<f64> {
    let span_s = piece.t1_s - piece.t0_s;
    let n = (span_s / step_s).ceil().max(1.0) as usize;
    let mut times: Vec<f64> = (0..n)
        .map(|k| piece.t0_s + span_s * k as f64 / n as f64)
        .collect();
    times.push(piece.t1_s);
    times
}

/// How the pieces are sampled: a written step, or an angle of travel at periapsis.
#[derive(Debug, Clone, Copy)]
enum Sampling {
    Step(f64),
    Angle(f64),
}

/// A number as CZML writes it, rounded to `unit` (the digits below carry nothing).
fn rounded(x: f64, unit: f64) -> f64 {
    (x / unit).round() * unit
}

/// The packet of one body: its positions and velocities by piece, a point, a label and
/// a trail.
fn body_packet(
    sol: &Solution,
    track: &Track,
    k: usize,
    e0: MissionEpoch,
    sampling: Sampling,
) -> Result<Value, String> {
    let mut intervals = Vec::new();
    let mut finest_s = f64::INFINITY;
    for piece in &track.pieces {
        let step_s = piece_step_s(piece, sol.mu_km3_s2, sampling);
        finest_s = finest_s.min(step_s);
        let times = even_times(piece, step_s);
        let states = sample_piece(sol, piece, &times)?;
        let mut cartesian = Vec::with_capacity(7 * times.len());
        for (t, s) in times.iter().zip(&states) {
            // Positions to 0.1 mm, velocities to 1 um/s, times to 1 us.
            let (r, v) = (s.r_km * 1e3, s.v_km_s * 1e3);
            cartesian.push(rounded(t - piece.t0_s, 1e-6));
            cartesian.extend(r.iter().map(|x| rounded(*x, 1e-4)));
            cartesian.extend(v.iter().map(|x| rounded(*x, 1e-6)));
        }
        intervals.push(json!({
            "interval": format!("{}/{}", utc(e0, piece.t0_s), utc(e0, piece.t1_s)),
            "epoch": utc(e0, piece.t0_s),
            "referenceFrame": "INERTIAL",
            "interpolationAlgorithm": "HERMITE",
            "interpolationDegree": HERMITE_DEGREE.min(2 * times.len() - 1),
            "cartesianVelocity": cartesian,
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
        BodyKind::Tip => "the tip of tether",
    };
    // A tip's trail: one turn of its arm.
    let trail_s = match first.arm {
        Some(arm) if track.kind == BodyKind::Tip && arm.rate_rad_s > 0.0 => {
            std::f64::consts::TAU / arm.rate_rad_s
        }
        _ => trail_s,
    };
    Ok(json!({
        "id": track.name,
        "name": track.name,
        "description": format!("{what} {}", track.name),
        "availability": format!("{}/{}", utc(e0, first.t0_s), utc(e0, last.t1_s)),
        "position": intervals,
        "point": {
            "pixelSize": match track.kind { BodyKind::Station => 9, BodyKind::Payload => 6, BodyKind::Tip => 4 },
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
            "width": match track.kind { BodyKind::Station => 2.0, BodyKind::Payload => 1.5, BodyKind::Tip => 1.0 },
            // Cesium draws the trail through interpolated points this far apart.
            "resolution": (finest_s / 4.0).clamp(1.0, 600.0),
            "material": { "solidColor": { "color": { "rgba": [color[0], color[1], color[2], 160] } } },
        },
    }))
}

/// The CZML document of a solved mission, sampled every `step_s` (0: the default step).
pub fn czml(scn: &Scenario, sol: &Solution, step_s: f64) -> Result<Value, String> {
    let tracks = tracks(scn, sol);
    let sampling = if step_s > 0.0 {
        count_samples(&tracks, step_s)?;
        Sampling::Step(step_s)
    } else {
        let sampling = Sampling::Angle(budget_spacing_rad(&tracks, sol.mu_km3_s2));
        // Four samples a piece at least: a mission of very many pieces can still be over.
        count_samples_by(
            &tracks,
            |p| piece_step_s(p, sol.mu_km3_s2, sampling),
            "sampling each piece by its orbit",
            "the mission has too many events for one CZML",
        )?;
        sampling
    };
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
    let (mut ks, mut kp, mut kt) = (0, 0, 0);
    for t in &tracks {
        let k = match t.kind {
            BodyKind::Station => &mut ks,
            BodyKind::Payload => &mut kp,
            BodyKind::Tip => &mut kt,
        };
        let p = body_packet(sol, t, *k, e0, sampling)?;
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

/// The most samples a CZML of the default sampling holds, over all bodies: about 16 MB
/// of JSON, which CesiumJS loads in seconds (a year-long campaign at one minute would be
/// ten times that, and take a minute and a gigabyte to load).
pub const CZML_SAMPLES: usize = 150_000;

/// The Hermite degree Cesium interpolates with: through four samples and their
/// velocities, an error of (angle between samples)^8 / 40320 of the radius, about 1 m at
/// 35 deg in LEO.
const HERMITE_DEGREE: usize = 7;

/// The samples a Hermite interpolation of [`HERMITE_DEGREE`] with velocities spans.
const HERMITE_POINTS: usize = HERMITE_DEGREE.div_ceil(2);

/// The default angle of travel between samples at a piece's periapsis, rad (10 deg).
const SPACING_RAD: f64 = std::f64::consts::PI / 18.0;

/// The default sample spacing: [`SPACING_RAD`] of travel at each piece's periapsis, or
/// wider so that the whole document stays within [`CZML_SAMPLES`].
fn budget_spacing_rad(tracks: &[Track], mu_km3_s2: f64) -> f64 {
    let pieces = tracks.iter().map(|t| t.pieces.len()).sum::<usize>();
    let room = CZML_SAMPLES
        .saturating_sub(2 * pieces)
        .max(CZML_SAMPLES / 4) as f64;
    // Samples at the default spacing, of which the room keeps a share.
    let at_default: f64 = tracks
        .iter()
        .flat_map(|t| &t.pieces)
        .map(|p| (p.t1_s - p.t0_s) / piece_step_s(p, mu_km3_s2, Sampling::Angle(SPACING_RAD)))
        .sum();
    SPACING_RAD * (at_default / room).max(1.0)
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
