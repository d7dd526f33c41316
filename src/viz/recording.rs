//! Rerun recordings of a solved mission, on the timeline `mission_time` (seconds).
//!
//! Entity paths (stable; documented in the book, "Pictures"):
//! - `earth`: the Earth, an ellipsoid of its radius at the origin (static)
//! - `stations/NAME/initial_orbit`: the initial orbit, dashed-grey in spirit (static)
//! - `stations/NAME/trajectory`: the orbit flown, one strip per segment between events;
//!   a long history as its last revolutions and the orbit at evenly spread times (static)
//! - `stations/NAME/position`, `payloads/NAME/position`: where each body is, over time
//!   (a payload from its first throw to its last catch)
//! - `payloads/NAME/arcs`: each free flight (static)
//! - `events`: a labelled point at each event (kind, payload, stations, v_rel)
//! - `series/NAME/a`, `/e`, `/xi`, `/rp`, `/ra`, `/da` (a - a0, km): station elements as
//!   steps at each event
//! - `series/vrel` (and `series/vrel_limit`): v_rel per event
//! - campaigns: `series/network/energy_cost` (from t = 0, then each cycle's end; also as
//!   `energy_cost_log10`), `max_deviation` (from t = 0, then each cycle's last arrival,
//!   before maintenance) and `restore_dv` (each burn, m/s); restore burns are also
//!   labelled points of `events`, and the elements series include them
//! - finite restores: `stations/NAME/thrust_arcs`, each thrust arc along the orbit
//!   (prograde orange, retrograde blue; static), and `series/NAME/mass` (kg)
//! - tethers: `stations/NAME/tether`, the arm from the centre of mass to the tip over time
//!   (at most 2000 instants, 16 a turn), `stations/NAME/tip` the tip over time and
//!   `stations/NAME/tip_track` its path (static)
//! - `convergence`: the convergence log as text

use super::blueprint::ViewSpec;
use super::color;
use super::sample;
use crate::astro::EARTH_RADIUS_KM;
use crate::engine::{Scenario, Solution};
use rerun::{RecordingStream, RecordingStreamBuilder};

use super::series::TIMELINE;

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
        tab: None,
        y_range: None,
    };
    // A campaign's many views share rows as tabs: the stations' elements, the network's.
    let tab = |mut v: ViewSpec, tab: &'static str| {
        v.tab = Some(tab);
        v
    };
    let from_zero = |mut v: ViewSpec, top: f64| {
        v.y_range = (top > 0.0 && top.is_finite()).then_some([0.0, 1.1 * top]);
        v
    };
    let per_station = |suffix: &str| {
        scn.stations
            .iter()
            .map(|s| format!("/series/{}/{suffix}", s.name))
            .collect::<Vec<_>>()
    };
    let campaign = !sol.cycles.is_empty();
    let stations_tab = |v: ViewSpec| if campaign { tab(v, "stations") } else { v };
    let mut right = vec![
        stations_tab(series("Deviation from design a [km]", per_station("da"))),
        stations_tab(series("Eccentricity", per_station("e"))),
        series(
            "v_rel [km/s]",
            vec!["/series/vrel".into(), "/series/vrel_limit".into()],
        ),
    ];
    if !sol.cycles.is_empty() {
        let deviation = sol
            .cycles
            .iter()
            .map(|c| c.max_deviation_km)
            .fold(0.0, f64::max);
        let dv_m_s = sol
            .burns
            .iter()
            .map(|b| b.dv_km_s)
            .chain(sol.restore_arcs.iter().map(|a| a.dv_km_s))
            .fold(0.0, f64::max)
            * 1e3;
        right.push(tab(
            series(
                "Network energy cost, log10 [km2/s2]",
                vec!["/series/network/energy_cost_log10".into()],
            ),
            "network",
        ));
        right.push(tab(
            from_zero(
                series(
                    "Largest deviation [km]",
                    vec!["/series/network/max_deviation".into()],
                ),
                deviation,
            ),
            "network",
        ));
        right.push(tab(
            from_zero(
                series(
                    "Restore delta-v [m/s]",
                    vec!["/series/network/restore_dv".into()],
                ),
                dv_m_s,
            ),
            "network",
        ));
    }
    if !sol.restore_arcs.is_empty() {
        right.push(stations_tab(series(
            "Station mass [kg]",
            per_station("mass"),
        )));
    }
    right.push(ViewSpec {
        name: "Convergence".into(),
        class: "TextDocument",
        origin: "/convergence".into(),
        contents: vec!["$origin/**".into()],
        tab: None,
        y_range: None,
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
        tab: None,
        y_range: None,
    };
    (orbits, right)
}

/// Opens a recording stream to `sink`, with the layout of this mission (and a view of
/// the catches' sampled misses when `cloud`).
pub fn open(
    scn: &Scenario,
    sol: &Solution,
    sink: &Sink,
    cloud: bool,
) -> Result<RecordingStream, String> {
    let b = RecordingStreamBuilder::new("relay");
    let r = match sink {
        Sink::File(p) => b.save(p),
        Sink::Spawn => b.spawn(),
        Sink::Connect(url) => {
            listening(url)?;
            b.connect_grpc_opts(url.clone())
        }
    };
    let rec = r.map_err(|e| e.to_string())?;
    // Only mission time: a wall-clock timeline would make every recording different.
    rec.set_log_time_enabled(false);
    let (left, mut right) = views(scn, sol);
    if cloud {
        right.insert(
            0,
            ViewSpec {
                name: "Sampled misses on the catcher's R, S, W [m]".into(),
                class: "3D",
                origin: "/dispersion".into(),
                contents: vec!["$origin/**".into()],
                tab: None,
                y_range: None,
            },
        );
    }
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
    let tracks = sample::station_tracks(sol, sample::TRACK_POINTS);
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
    for (s, arcs) in sample::thrust_arcs(sol).iter().enumerate() {
        if arcs.is_empty() {
            continue;
        }
        let colours: Vec<[u8; 3]> = arcs
            .iter()
            .map(|(_, d)| match d {
                crate::astro::thrust::Direction::Prograde => [240u8, 130, 30],
                crate::astro::thrust::Direction::Retrograde => [40, 140, 240],
            })
            .collect();
        rec.log_static(
            format!("stations/{}/thrust_arcs", scn.stations[s].name),
            &rerun::LineStrips3D::new(arcs.iter().map(|(p, _)| f32s(p)))
                .with_colors(colours)
                .with_radii([rerun::Radius::new_ui_points(3.0)]),
        )
        .map_err(e)?;
    }
    for (p, arcs) in sample::payload_arcs(sol, sample::TRACK_POINTS / 2)
        .iter()
        .enumerate()
    {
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
    super::series::elements(rec, scn, sol)?;
    super::series::vrel(rec, scn, sol)?;
    super::series::campaign(rec, scn, sol)?;
    super::series::masses(rec, scn, sol)?;
    super::series::events(rec, scn, sol)?;
    super::series::bodies(rec, scn, sol)?;
    super::tether::log(rec, scn, sol)?;
    flush(rec)
}

/// Whether a viewer listens at `url` (`rerun+http://HOST:PORT/proxy`): the gRPC sink
/// would otherwise wait for one for ever once its buffer is full.
fn listening(url: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let hostport = url
        .split_once("://")
        .map_or(url, |(_, rest)| rest)
        .split('/')
        .next()
        .unwrap_or_default();
    let none = || {
        format!(
            "no Rerun viewer is listening at {url}: start one with `rerun` (or use --spawn, or write a file with --rrd)"
        )
    };
    // Without a port, Rerun's own default, 9876.
    let with_port = if hostport
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        hostport.to_string()
    } else {
        format!("{hostport}:9876")
    };
    let addrs: Vec<_> = with_port.to_socket_addrs().map_err(|_| none())?.collect();
    let timeout = std::time::Duration::from_secs(3);
    addrs
        .iter()
        .find_map(|a| std::net::TcpStream::connect_timeout(a, timeout).ok())
        .map(|_| ())
        .ok_or_else(none)
}

/// How long a recording may take to reach its sink (a file, or a viewer) at the end.
const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

/// Waits until everything logged reached the sink; a viewer that does not take it in
/// [`FLUSH_TIMEOUT`] (none listening at `--connect`'s address) is an error, not a wait.
pub fn flush(rec: &RecordingStream) -> Result<(), String> {
    rec.flush_with_timeout(FLUSH_TIMEOUT).map_err(|e| match e {
        rerun::sink::SinkFlushError::Timeout => format!(
            "the recording did not reach its sink within {} s: is a Rerun viewer listening there? (start one with `rerun`, or write a file with --rrd)",
            FLUSH_TIMEOUT.as_secs()
        ),
        e => e.to_string(),
    })
}

/// Logs a Monte Carlo: the sampled payload flights as a cloud of thin lines around each
/// nominal arc (`payloads/NAME/samples`), and each catch's sampled misses in metres on
/// its catcher's R, S, W axes with the envelope's sphere (`dispersion/NAME_N`).
pub fn log_cloud(
    rec: &RecordingStream,
    scn: &Scenario,
    sol: &Solution,
    d: &crate::engine::dispersion::DispersionReport,
    mc: &crate::engine::dispersion::MonteCarlo,
) -> Result<(), String> {
    let e = |e: rerun::RecordingStreamError| e.to_string();
    let grav = sol.gravity;
    let mut strips: Vec<Vec<Vec<[f32; 3]>>> = vec![Vec::new(); scn.payloads.len()];
    // A sample's legs follow the plan's throws: corrections split a flight into several.
    for legs in &mc.legs {
        let mut k = 0;
        for &(t0, t1, start) in legs {
            let payload = d.throws.get(k).map_or(0, |t| t.throw.payload);
            let span = t1 - t0;
            let times: Vec<f64> = (0..=24).map(|i| span * i as f64 / 24.0).collect();
            let b = scn.payload_ballistic_m2_kg(payload);
            let pts = grav
                .with_ballistic(b)
                .sample(&start, t0, span, &times)
                .map_err(|e| e.to_string())?;
            strips[payload].push(
                pts.iter()
                    .map(|s| [s.r_km.x as f32, s.r_km.y as f32, s.r_km.z as f32])
                    .collect(),
            );
            let ends_flight = d
                .throws
                .get(k)
                .is_some_and(|t| (t.throw.time_s + t.throw.tof_s - t1).abs() < 1e-6);
            if ends_flight {
                k += 1;
            }
        }
    }
    for (p, lines) in strips.into_iter().enumerate() {
        if lines.is_empty() {
            continue;
        }
        rec.log_static(
            format!("payloads/{}/samples", scn.payloads[p].name),
            &rerun::LineStrips3D::new(lines)
                .with_colors([[110u8, 110, 110, 140]])
                .with_radii([rerun::Radius::new_ui_points(0.8)]),
        )
        .map_err(e)?;
    }
    // Each catch beside the last along the view's x axis, far enough apart that the
    // clouds do not overlap, each with its R, S, W axes and a label.
    let reach_m = mc
        .throws
        .iter()
        .zip(&d.throws)
        .map(|(s, t)| {
            let radius_m = d.spec.envelope_of(t.throw.to).radius_km * 1e3;
            s.cloud_km
                .iter()
                .map(|p| (p[0].powi(2) + p[1].powi(2) + p[2].powi(2)).sqrt() as f64 * 1e3)
                .fold(radius_m, f64::max)
        })
        .fold(1.0, f64::max);
    for (k, (s, t)) in mc.throws.iter().zip(&d.throws).enumerate() {
        let name = format!("{} {}", scn.payloads[s.throw.payload].name, s.throw.op + 1);
        let base = format!(
            "dispersion/{}_{}",
            scn.payloads[s.throw.payload].name,
            s.throw.op + 1
        );
        rec.log_static(
            base.clone(),
            &rerun::Transform3D::from_translation([(2.5 * reach_m * k as f64) as f32, 0.0, 0.0]),
        )
        .map_err(e)?;
        let pts: Vec<[f32; 3]> = s.cloud_km.iter().map(|p| p.map(|x| x * 1e3)).collect();
        rec.log_static(
            format!("{base}/misses"),
            &rerun::Points3D::new(pts)
                .with_colors([rgb(k)])
                .with_radii([rerun::Radius::new_ui_points(1.5)]),
        )
        .map_err(e)?;
        let radius_m = d.spec.envelope_of(t.throw.to).radius_km * 1e3;
        rec.log_static(
            format!("{base}/envelope"),
            &rerun::Ellipsoids3D::from_radii([radius_m as f32])
                .with_colors([[0u8, 0, 0]])
                .with_fill_mode(rerun::FillMode::MajorWireframe)
                .with_labels([format!(
                    "{name}: {} m grapple",
                    super::tick(radius_m, radius_m)
                )])
                .with_show_labels(true),
        )
        .map_err(e)?;
        let axis = (1.2 * reach_m) as f32;
        rec.log_static(
            format!("{base}/axes"),
            &rerun::Arrows3D::from_vectors([[axis, 0.0, 0.0], [0.0, axis, 0.0], [0.0, 0.0, axis]])
                .with_labels(["R [m]", "S [m]", "W [m]"])
                .with_colors([[200u8, 60, 60], [60, 160, 60], [60, 90, 200]])
                .with_show_labels(true),
        )
        .map_err(e)?;
    }
    Ok(())
}
