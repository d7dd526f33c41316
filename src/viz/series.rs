//! The time-indexed parts of a recording, sent a column at a time: the stations' elements
//! as steps at their events, v_rel, a campaign's network series, the events, and the
//! bodies' positions. One chunk an entity, not one message a value, keeps a year-long
//! campaign's recording small enough for a viewer to open.

use super::color;
use super::sample;
use crate::engine::{EventKind, OrbitSummary, Scenario, Solution};
use rerun::{RecordingStream, TimeColumn};

/// The timeline every logged value is on.
pub const TIMELINE: &str = "mission_time";

/// The calendar timeline beside it, when the mission has an epoch (`set epoch`).
pub const EPOCH_TIMELINE: &str = "mission_epoch";

/// The recording's clocks: mission time, and the calendar when the mission has an epoch.
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    /// t = 0 as nanoseconds since the Unix epoch (UTC), with `set epoch`.
    unix0_ns: Option<i64>,
}

impl Clock {
    /// The clocks of `scn`'s mission.
    pub fn of(scn: &Scenario) -> Self {
        let unix0_ns = scn
            .settings
            .epoch
            .and_then(|e| i64::try_from(e.tai.to_unix_duration().total_nanoseconds()).ok());
        Self { unix0_ns }
    }

    /// The time columns of `times_s` (mission time, s).
    fn columns(&self, times_s: &[f64]) -> Vec<TimeColumn> {
        let mut out = vec![TimeColumn::new_duration_secs(
            TIMELINE,
            times_s.iter().copied(),
        )];
        if let Some(ns) = self.unix0_ns {
            out.push(TimeColumn::new_timestamp_nanos_since_epoch(
                EPOCH_TIMELINE,
                times_s
                    .iter()
                    .map(|t| ns.saturating_add((t * 1e9).round() as i64)),
            ));
        }
        out
    }

    /// Sets the stream's time to `t_s` on every clock.
    pub fn set(&self, rec: &RecordingStream, t_s: f64) {
        rec.set_duration_secs(TIMELINE, t_s);
        if let Some(ns) = self.unix0_ns {
            rec.set_timestamp_nanos_since_epoch(
                EPOCH_TIMELINE,
                ns.saturating_add((t_s * 1e9).round() as i64),
            );
        }
    }
}

/// Frames of station positions logged over the mission (plus every event time).
const FRAMES: usize = 600;

/// Frames of a payload's position along each of its free flights.
const ARC_FRAMES: usize = 32;

type Res = Result<(), String>;

/// An element of an orbit summary, by name.
type Column = (&'static str, fn(&OrbitSummary) -> f64);

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn rgb(k: usize) -> [u8; 3] {
    let c = color(k);
    [c.0, c.1, c.2]
}

/// `values` at `times_s`, as one column of `path`.
fn scalars(
    rec: &RecordingStream,
    clock: &Clock,
    path: &str,
    times_s: &[f64],
    values: &[f64],
) -> Res {
    if times_s.is_empty() {
        return Ok(());
    }
    rec.send_columns(
        path,
        clock.columns(times_s),
        rerun::Scalars::update_fields()
            .with_scalars(values.iter().copied())
            .columns_of_unit_batches()
            .map_err(err)?,
    )
    .map_err(err)
}

/// How a series is drawn: its legend name and colour, as lines or as points.
fn style(rec: &RecordingStream, path: &str, name: &str, rgb: [u8; 3], points: bool) -> Res {
    if points {
        rec.log_static(
            path,
            &rerun::SeriesPoints::new()
                .with_names([name])
                .with_colors([rgb])
                .with_marker_sizes([3.0]),
        )
    } else {
        rec.log_static(
            path,
            &rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([rgb])
                .with_widths([2.0]),
        )
    }
    .map_err(err)
}

/// Each station's orbit over time: at t = 0, then after each event or burn at it.
fn orbit_history<'a>(scn: &Scenario, sol: &'a Solution) -> Vec<Vec<(f64, &'a OrbitSummary)>> {
    let mut out: Vec<Vec<(f64, &OrbitSummary)>> = sol
        .stations
        .iter()
        .map(|s| vec![(0.0, &s.initial)])
        .collect();
    let mut changes = sample::orbit_changes(sol);
    changes.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, s, o) in changes {
        if s < scn.stations.len() {
            out[s].push((t, o));
        }
    }
    out
}

/// How long before an event a step's old value is last shown, s: the viewer joins rows
/// in time order, so two rows at one time could be drawn as a ramp.
const STEP_S: f64 = 1e-3;

/// The rows of `history` (time, values) as true stairs: each value held until just before
/// the next change (at most [`STEP_S`] before it), then the new value, on to `end_s`.
/// Changes at one time keep the last.
fn stairs(history: &[(f64, Vec<f64>)], end_s: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut times: Vec<f64> = Vec::with_capacity(2 * history.len() + 1);
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(times.capacity());
    for (t, here) in history {
        match times.last().copied() {
            Some(prev) if *t <= prev => {
                if let Some(last) = rows.last_mut() {
                    last.clone_from(here);
                }
                continue;
            }
            Some(prev) => {
                let before = rows.last().cloned().unwrap_or_default();
                times.push(t - STEP_S.min(0.5 * (t - prev)));
                rows.push(before);
            }
            None => {}
        }
        times.push(*t);
        rows.push(here.clone());
    }
    if let (Some(&last), Some(row)) = (times.last(), rows.last().cloned())
        && last < end_s
    {
        times.push(end_s);
        rows.push(row);
    }
    (times, rows)
}

/// The stations' elements as steps: each value holds until just before the event that
/// changes it, where the series jumps, and on to the mission's end.
/// `series/NAME/da` is the deviation from the design semi-major axis, km.
pub fn elements(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    let end_s = sol.mission_time_s;
    for (s, history) in orbit_history(scn, sol).iter().enumerate() {
        let name = &scn.stations[s].name;
        let a0 = history[0].1.a_km;
        let fields: [Column; 5] = [
            ("a", |o| o.a_km),
            ("e", |o| o.e),
            ("xi", |o| o.xi_km2_s2),
            ("rp", |o| o.rp_km),
            ("ra", |o| o.ra_km),
        ];
        let rows: Vec<(f64, Vec<f64>)> = history
            .iter()
            .map(|(t, o)| {
                let here = fields.iter().map(|(_, f)| f(o)).chain([o.a_km - a0]);
                (*t, here.collect())
            })
            .collect();
        let (times, rows) = stairs(&rows, end_s);
        let values: Vec<Vec<f64>> = (0..=fields.len())
            .map(|k| rows.iter().map(|r| r[k]).collect())
            .collect();
        for ((field, _), v) in fields.iter().zip(&values) {
            let path = format!("series/{name}/{field}");
            style(rec, &path, name, rgb(s + 2), false)?;
            scalars(rec, &clock, &path, &times, v)?;
        }
        let path = format!("series/{name}/da");
        style(rec, &path, name, rgb(s + 2), false)?;
        scalars(rec, &clock, &path, &times, &values[5])?;
    }
    Ok(())
}

/// v_rel of every event (points: the events are not a continuous quantity) and the limit
/// (a red line over the whole mission) when the script sets one.
pub fn vrel(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    style(rec, "series/vrel", "v_rel", [40, 110, 200], true)?;
    let times: Vec<f64> = sol.events.iter().map(|e| e.event.time_s).collect();
    let values: Vec<f64> = sol.events.iter().map(|e| e.v_rel_km_s).collect();
    scalars(rec, &clock, "series/vrel", &times, &values)?;
    if let Some(l) = scn.settings.vrel_limit_km_s {
        style(rec, "series/vrel_limit", "limit", [220, 40, 40], false)?;
        scalars(
            rec,
            &clock,
            "series/vrel_limit",
            &[0.0, sol.mission_time_s],
            &[l, l],
        )?;
    }
    Ok(())
}

/// A campaign's network series, from t = 0: the energy cost at each cycle's end (also as
/// log10, for its view: it spans decades; 0 at t = 0 has no logarithm), the largest
/// deviation at each cycle's last arrival, and each restore burn's delta-v, m/s.
pub fn campaign(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    if sol.cycles.is_empty() {
        return Ok(());
    }
    let ends: Vec<f64> = (0..sol.cycles.len())
        .map(|k| {
            sol.cycles
                .get(k + 1)
                .map_or(sol.mission_time_s, |n| n.start_s)
        })
        .collect();
    let cost: Vec<f64> = sol.cycles.iter().map(|c| c.energy_cost_km2_s2).collect();
    let with_start = |v: Vec<f64>| [0.0].into_iter().chain(v).collect::<Vec<_>>();
    let cost_path = "series/network/energy_cost";
    style(rec, cost_path, "energy cost", [120, 60, 180], false)?;
    scalars(
        rec,
        &clock,
        cost_path,
        &with_start(ends.clone()),
        &with_start(cost.clone()),
    )?;
    let (log_t, log_v): (Vec<f64>, Vec<f64>) = ends
        .iter()
        .zip(&cost)
        .filter(|(_, c)| **c > 0.0)
        .map(|(t, c)| (*t, c.log10()))
        .unzip();
    let log_path = "series/network/energy_cost_log10";
    style(rec, log_path, "log10 energy cost", [120, 60, 180], false)?;
    scalars(rec, &clock, log_path, &log_t, &log_v)?;
    let dev_path = "series/network/max_deviation";
    style(rec, dev_path, "largest deviation", [200, 90, 30], false)?;
    scalars(
        rec,
        &clock,
        dev_path,
        &with_start(sol.cycles.iter().map(|c| c.traffic_end_s).collect()),
        &with_start(sol.cycles.iter().map(|c| c.max_deviation_km).collect()),
    )?;
    let dv_path = "series/network/restore_dv";
    style(rec, dv_path, "restore dv", [200, 40, 160], true)?;
    // Each burn, or each thrust arc at its end.
    let mut dv: Vec<(f64, f64)> = sol
        .burns
        .iter()
        .map(|b| (b.time_s, b.dv_km_s * 1e3))
        .chain(sol.restore_arcs.iter().map(|a| (a.end_s, a.dv_km_s * 1e3)))
        .collect();
    dv.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (t, v): (Vec<f64>, Vec<f64>) = dv.into_iter().unzip();
    scalars(rec, &clock, dv_path, &t, &v)
}

/// Each station's mass (`series/NAME/mass`, kg) at each of its events and at the start
/// and end of each thrust arc of its finite restores.
pub fn masses(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    if sol.restore_arcs.is_empty() {
        return Ok(());
    }
    for (s, st) in scn.stations.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = sol
            .events
            .iter()
            .filter(|e| e.event.station == s)
            .map(|e| (e.event.time_s, e.event.station_mass_after_kg))
            .collect();
        for a in sol.restore_arcs.iter().filter(|a| a.station == s) {
            pts.push((a.start_s, a.mass_before_kg));
            pts.push((a.end_s, a.mass_after_kg));
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let path = format!("series/{}/mass", st.name);
        style(
            rec,
            &path,
            &format!("{} mass", st.name),
            color_of(s + 2),
            false,
        )?;
        let (t, v): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        scalars(rec, &clock, &path, &t, &v)?;
    }
    Ok(())
}

fn color_of(k: usize) -> [u8; 3] {
    let c = super::color(k);
    [c.0, c.1, c.2]
}

/// Every event and restore burn as a labelled point at its time, in one column.
pub fn events(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    let mut rows: Vec<(f64, [f32; 3], String, [u8; 3])> = Vec::new();
    for ev in &sol.events {
        let st = &scn.stations[ev.event.station];
        let (label, c) = match ev.event.kind {
            EventKind::Ejection => (
                format!(
                    "ejection: {} {} -> {}, v_rel {:.4} km/s",
                    scn.payloads[ev.event.payload].name,
                    st.name,
                    scn.stations[ev.event.other].name,
                    ev.v_rel_km_s
                ),
                [230u8, 120, 20],
            ),
            EventKind::Attachment => (
                format!(
                    "attachment: {} {} -> {}, v_rel {:.4} km/s",
                    scn.payloads[ev.event.payload].name,
                    scn.stations[ev.event.other].name,
                    st.name,
                    ev.v_rel_km_s
                ),
                [40, 170, 60],
            ),
        };
        rows.push((ev.event.time_s, f32s(&ev.station_before.r_km), label, c));
    }
    for b in &sol.burns {
        rows.push((
            b.time_s,
            f32s(&b.before.r_km),
            format!(
                "restore: {} burn {} of cycle {}, dv {:.4} m/s, {:.4} kg",
                scn.stations[b.station].name,
                if b.second { 2 } else { 1 },
                b.cycle + 1,
                b.dv_km_s * 1e3,
                b.propellant_kg
            ),
            [200, 40, 160],
        ));
    }
    if rows.is_empty() {
        return Ok(());
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    rec.log_static(
        "events",
        &rerun::Points3D::update_fields().with_radii([rerun::Radius::new_ui_points(6.0)]),
    )
    .map_err(err)?;
    rec.send_columns(
        "events",
        clock.columns(&rows.iter().map(|r| r.0).collect::<Vec<_>>()),
        rerun::Points3D::update_fields()
            .with_positions(rows.iter().map(|r| r.1))
            .with_labels(rows.iter().map(|r| r.2.clone()))
            .with_colors(rows.iter().map(|r| r.3))
            .columns_of_unit_batches()
            .map_err(err)?,
    )
    .map_err(err)
}

fn f32s(r: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [r.x as f32, r.y as f32, r.z as f32]
}

/// One body's positions at `times_s`, as one column, drawn as `style`.
fn positions(
    rec: &RecordingStream,
    clock: &Clock,
    path: &str,
    times_s: &[f64],
    points: &[[f32; 3]],
    style: &rerun::Points3D,
) -> Res {
    if times_s.is_empty() {
        return Ok(());
    }
    rec.log_static(path, style).map_err(err)?;
    rec.send_columns(
        path,
        clock.columns(times_s),
        rerun::Points3D::update_fields()
            .with_positions(points.iter().copied())
            .columns_of_unit_batches()
            .map_err(err)?,
    )
    .map_err(err)
}

/// Where each body is over time, so scrubbing the timeline animates the mission: the
/// stations at [`FRAMES`] times and every event; each payload from its first throw to its
/// last catch (then it is cleared: it rides its station), along each free flight at
/// [`ARC_FRAMES`] times and between them at the stations' frames.
pub fn bodies(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Res {
    let clock = Clock::of(scn);
    let end = sol.mission_time_s.max(1.0);
    let mut grid: Vec<f64> = (0..=FRAMES)
        .map(|k| end * k as f64 / FRAMES as f64)
        .collect();
    grid.extend(sol.events.iter().map(|e| e.event.time_s));
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    for (s, st) in scn.stations.iter().enumerate() {
        let (times, points): (Vec<f64>, Vec<[f32; 3]>) = grid
            .iter()
            .filter_map(|&t| Some((t, f32s(&sol.station_state_at(s, t).ok()?.r_km))))
            .unzip();
        let look = rerun::Points3D::update_fields()
            .with_colors([rgb(s + 2)])
            .with_labels([st.name.clone()])
            .with_radii([rerun::Radius::new_ui_points(5.0)]);
        positions(
            rec,
            &clock,
            &format!("stations/{}/position", st.name),
            &times,
            &points,
            &look,
        )?;
    }
    for (p, pl) in scn.payloads.iter().enumerate() {
        let arcs = &sol.payload_arcs[p];
        let (Some(first), Some(last)) = (arcs.first(), arcs.last()) else {
            continue;
        };
        let (t0, t1) = (first.t0_s, last.t1_s);
        let mut times: Vec<f64> = grid
            .iter()
            .copied()
            .filter(|t| (t0..=t1).contains(t))
            .collect();
        for a in arcs {
            times.extend(
                (0..=ARC_FRAMES).map(|k| a.t0_s + (a.t1_s - a.t0_s) * k as f64 / ARC_FRAMES as f64),
            );
        }
        times.sort_by(f64::total_cmp);
        times.dedup();
        let (times, points): (Vec<f64>, Vec<[f32; 3]>) = times
            .iter()
            .filter_map(|&t| Some((t, f32s(&sample::payload_state_at(scn, sol, p, t)?.r_km))))
            .unzip();
        let path = format!("payloads/{}/position", pl.name);
        let look = rerun::Points3D::update_fields()
            .with_colors([rgb(p)])
            .with_radii([rerun::Radius::new_ui_points(3.0)]);
        positions(rec, &clock, &path, &times, &points, &look)?;
        if t1 < sol.mission_time_s {
            clock.set(rec, t1 + 1e-3);
            rec.log(path, &rerun::Clear::flat()).map_err(err)?;
        }
    }
    Ok(())
}
