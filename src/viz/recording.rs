//! Rerun recordings of a solved mission, on the timeline `mission_time` (seconds).
//!
//! Entity paths (stable; documented in the README):
//! - `earth`: the Earth, an ellipsoid of its radius at the origin (static)
//! - `stations/NAME/initial_orbit`: the initial orbit, dashed-grey in spirit (static)
//! - `stations/NAME/trajectory`: the orbit flown, one strip per Kepler segment (static)
//! - `stations/NAME/position`, `payloads/NAME/position`: where each body is, over time
//! - `payloads/NAME/arcs`: each free flight (static)
//! - `events`: a labelled point at each event (kind, payload, stations, v_rel)
//! - `series/NAME/a`, `/e`, `/xi`, `/rp`, `/ra`: station elements after each event
//! - `series/vrel` (and `series/vrel_limit`): v_rel per event
//! - campaigns: `series/network/energy_cost` (each cycle's end), `max_deviation` (each
//!   cycle's last arrival, before maintenance) and `restore_dv` (each burn, m/s); restore
//!   burns are also labelled points of `events`, and the elements series include them
//! - `convergence`: the convergence log as text

use super::blueprint::ViewSpec;
use super::plot::color;
use super::sample;
use crate::astro::EARTH_RADIUS_KM;
use crate::engine::{EventKind, Scenario, Solution};
use rerun::{RecordingStream, RecordingStreamBuilder};

/// The timeline every logged value is on.
pub const TIMELINE: &str = "mission_time";
/// Frames of body positions logged over the mission (plus every event time).
const FRAMES: usize = 600;

/// Where a recording goes.
#[derive(Debug, Clone)]
pub enum Sink {
    /// An .rrd file.
    File(std::path::PathBuf),
    /// A viewer started now (the `rerun` executable on PATH).
    Spawn,
    /// A running viewer at this gRPC URL.
    Connect(String),
}

/// The views of this mission: orbits, elements, v_rel, a campaign's network series, and
/// the convergence log.
fn views(scn: &Scenario, sol: &Solution) -> (ViewSpec, Vec<ViewSpec>) {
    let series = |name: &str, contents: Vec<String>| ViewSpec {
        name: name.into(),
        class: "TimeSeries",
        origin: "/series".into(),
        contents,
    };
    let per_station = |suffix: &str| {
        scn.stations
            .iter()
            .map(|s| format!("/series/{}/{suffix}", s.name))
            .collect::<Vec<_>>()
    };
    let mut right = vec![
        series("Semi-major axis [km]", per_station("a")),
        series("Eccentricity", per_station("e")),
        series(
            "v_rel [km/s]",
            vec!["/series/vrel".into(), "/series/vrel_limit".into()],
        ),
    ];
    if !sol.cycles.is_empty() {
        right.push(series(
            "Network energy cost [km2/s2]",
            vec!["/series/network/energy_cost".into()],
        ));
        right.push(series(
            "Largest deviation [km] and restore dv [m/s]",
            vec![
                "/series/network/max_deviation".into(),
                "/series/network/restore_dv".into(),
            ],
        ));
    }
    right.push(ViewSpec {
        name: "Convergence".into(),
        class: "TextDocument",
        origin: "/convergence".into(),
        contents: vec!["$origin/**".into()],
    });
    let orbits = ViewSpec {
        name: "Orbits".into(),
        class: "3D",
        origin: "/".into(),
        contents: vec![
            "/earth".into(),
            "/stations/**".into(),
            "/payloads/**".into(),
            "/events".into(),
        ],
    };
    (orbits, right)
}

/// Opens a recording stream to `sink`, with the layout of this mission.
pub fn open(scn: &Scenario, sol: &Solution, sink: &Sink) -> Result<RecordingStream, String> {
    let b = RecordingStreamBuilder::new("relay");
    let r = match sink {
        Sink::File(p) => b.save(p),
        Sink::Spawn => b.spawn(),
        Sink::Connect(url) => b.connect_grpc_opts(url.clone()),
    };
    let rec = r.map_err(|e| e.to_string())?;
    // Only mission time: a wall-clock timeline would make every recording different.
    rec.set_log_time_enabled(false);
    let (left, right) = views(scn, sol);
    super::blueprint::send(&rec, "relay", left, right, TIMELINE, sol.mission_time_s)?;
    Ok(rec)
}

fn rgb(k: usize) -> [u8; 3] {
    let c = color(k);
    [c.0, c.1, c.2]
}

/// Logs a solved mission; `log` is the convergence text.
pub fn log(rec: &RecordingStream, scn: &Scenario, sol: &Solution, log: &str) -> Result<(), String> {
    let e = |e: rerun::RecordingStreamError| e.to_string();
    rec.log_static(
        "earth",
        &rerun::Ellipsoids3D::from_radii([EARTH_RADIUS_KM as f32]).with_colors([[90u8, 130, 200]]),
    )
    .map_err(e)?;
    let f32s = |pts: &[[f64; 3]]| {
        pts.iter()
            .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
            .collect::<Vec<_>>()
    };
    let tracks = sample::station_tracks(sol);
    for (s, st) in scn.stations.iter().enumerate() {
        let base = format!("stations/{}", st.name);
        let c = rgb(s + 2);
        rec.log_static(
            format!("{base}/initial_orbit"),
            &rerun::LineStrips3D::new([f32s(&sample::initial_orbit(scn, s))])
                .with_colors([[150u8, 150, 150]])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )
        .map_err(e)?;
        rec.log_static(
            format!("{base}/trajectory"),
            &rerun::LineStrips3D::new(tracks[s].iter().map(|p| f32s(p)))
                .with_colors([c])
                .with_radii([rerun::Radius::new_ui_points(1.0)]),
        )
        .map_err(e)?;
    }
    for (p, arcs) in sample::payload_arcs(sol).iter().enumerate() {
        rec.log_static(
            format!("payloads/{}/arcs", scn.payloads[p].name),
            &rerun::LineStrips3D::new(arcs.iter().map(|a| f32s(a)))
                .with_colors([rgb(p)])
                .with_radii([rerun::Radius::new_ui_points(1.5)]),
        )
        .map_err(e)?;
    }
    rec.log_static("convergence", &rerun::TextDocument::new(log))
        .map_err(e)?;
    if let Some(l) = scn.settings.vrel_limit_km_s {
        rec.set_duration_secs(TIMELINE, 0.0);
        rec.log("series/vrel_limit", &rerun::Scalars::single(l))
            .map_err(e)?;
        rec.set_duration_secs(TIMELINE, sol.mission_time_s);
        rec.log("series/vrel_limit", &rerun::Scalars::single(l))
            .map_err(e)?;
    }
    // Elements at t = 0, then after each event at the station concerned.
    let elements = |rec: &RecordingStream,
                    name: &str,
                    o: &crate::engine::OrbitSummary|
     -> Result<(), String> {
        for (k, v) in [
            ("a", o.a_km),
            ("e", o.e),
            ("xi", o.xi_km2_s2),
            ("rp", o.rp_km),
            ("ra", o.ra_km),
        ] {
            rec.log(format!("series/{name}/{k}"), &rerun::Scalars::single(v))
                .map_err(e)?;
        }
        Ok(())
    };
    rec.set_duration_secs(TIMELINE, 0.0);
    for (s, st) in scn.stations.iter().enumerate() {
        elements(rec, &st.name, &sol.stations[s].initial)?;
    }
    for ev in &sol.events {
        rec.set_duration_secs(TIMELINE, ev.time_s);
        let st = &scn.stations[ev.station];
        elements(rec, &st.name, &ev.after)?;
        rec.log("series/vrel", &rerun::Scalars::single(ev.v_rel_km_s))
            .map_err(e)?;
        let label = match ev.kind {
            EventKind::Ejection => format!(
                "ejection: {} {} -> {}, v_rel {:.4} km/s",
                scn.payloads[ev.payload].name, st.name, scn.stations[ev.other].name, ev.v_rel_km_s
            ),
            EventKind::Attachment => format!(
                "attachment: {} {} -> {}, v_rel {:.4} km/s",
                scn.payloads[ev.payload].name, scn.stations[ev.other].name, st.name, ev.v_rel_km_s
            ),
        };
        let r = ev.station_before.r_km;
        rec.log(
            "events",
            &rerun::Points3D::new([[r.x as f32, r.y as f32, r.z as f32]])
                .with_labels([label])
                .with_colors([if ev.kind == EventKind::Ejection {
                    [230u8, 120, 20]
                } else {
                    [40, 170, 60]
                }])
                .with_radii([rerun::Radius::new_ui_points(6.0)]),
        )
        .map_err(e)?;
    }
    // A campaign: restore burns as events, and the network's series cycle by cycle.
    for b in &sol.burns {
        rec.set_duration_secs(TIMELINE, b.time_s);
        let st = &scn.stations[b.station];
        elements(rec, &st.name, &b.orbit_after)?;
        rec.log(
            "series/network/restore_dv",
            &rerun::Scalars::single(b.dv_km_s * 1e3),
        )
        .map_err(e)?;
        let r = b.before.r_km;
        rec.log(
            "events",
            &rerun::Points3D::new([[r.x as f32, r.y as f32, r.z as f32]])
                .with_labels([format!(
                    "restore: {} burn {} of cycle {}, dv {:.4} m/s, {:.4} kg",
                    st.name,
                    if b.second { 2 } else { 1 },
                    b.cycle + 1,
                    b.dv_km_s * 1e3,
                    b.propellant_kg
                )])
                .with_colors([[200u8, 40, 160]])
                .with_radii([rerun::Radius::new_ui_points(6.0)]),
        )
        .map_err(e)?;
    }
    for (k, c) in sol.cycles.iter().enumerate() {
        let end = sol
            .cycles
            .get(k + 1)
            .map_or(sol.mission_time_s, |n| n.start_s);
        rec.set_duration_secs(TIMELINE, c.traffic_end_s);
        rec.log(
            "series/network/max_deviation",
            &rerun::Scalars::single(c.max_deviation_km),
        )
        .map_err(e)?;
        rec.set_duration_secs(TIMELINE, end);
        rec.log(
            "series/network/energy_cost",
            &rerun::Scalars::single(c.energy_cost_km2_s2),
        )
        .map_err(e)?;
    }
    // Bodies' positions over time, so scrubbing the timeline animates the mission.
    let end = sol.mission_time_s.max(1.0);
    let mut times: Vec<f64> = (0..=FRAMES)
        .map(|k| end * k as f64 / FRAMES as f64)
        .collect();
    times.extend(sol.events.iter().map(|e| e.time_s));
    times.sort_by(f64::total_cmp);
    times.dedup();
    for t in times {
        rec.set_duration_secs(TIMELINE, t);
        for (s, st) in scn.stations.iter().enumerate() {
            if let Ok(x) = sol.station_state_at(s, t) {
                rec.log(
                    format!("stations/{}/position", st.name),
                    &rerun::Points3D::new([[x.r_km.x as f32, x.r_km.y as f32, x.r_km.z as f32]])
                        .with_colors([rgb(s + 2)])
                        .with_labels([st.name.clone()])
                        .with_radii([rerun::Radius::new_ui_points(5.0)]),
                )
                .map_err(e)?;
            }
        }
        for (p, pl) in scn.payloads.iter().enumerate() {
            if let Some(x) = sample::payload_state_at(scn, sol, p, t) {
                rec.log(
                    format!("payloads/{}/position", pl.name),
                    &rerun::Points3D::new([[x.r_km.x as f32, x.r_km.y as f32, x.r_km.z as f32]])
                        .with_colors([rgb(p)])
                        .with_radii([rerun::Radius::new_ui_points(3.0)]),
                )
                .map_err(e)?;
            }
        }
    }
    rec.flush_blocking().map_err(|e| e.to_string())?;
    Ok(())
}
