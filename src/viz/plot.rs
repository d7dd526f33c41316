//! The thesis's figures as SVG (plotters): the trajectory plot (figure 4.5), a stair
//! plot of relative a and e per station against event number (figure 5.7), and v_rel per
//! event with the limit.

use super::sample;
use crate::astro::EARTH_RADIUS_KM;
use crate::engine::{Scenario, Solution};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const SIZE: (u32, u32) = (900, 900);
const WIDE: (u32, u32) = (900, 500);

use super::color;

type PlotResult<T> = Result<T, String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The legend mark of a series of colour `c`.
fn swatch(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
}

/// Draws the legend of a chart, framed, on a light background.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> PlotResult<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The trajectory plot in the orbit plane's x-y projection.
pub fn trajectory_svg(scn: &Scenario, sol: &Solution) -> PlotResult<String> {
    let initial: Vec<Vec<[f64; 3]>> = (0..scn.stations.len())
        .map(|s| sample::initial_orbit(scn, s))
        .collect();
    let tracks = sample::station_tracks(sol, SVG_TRACK_POINTS);
    let arcs = sample::payload_arcs(sol, SVG_TRACK_POINTS);
    let extent = initial
        .iter()
        .chain(tracks.iter().flatten())
        .chain(arcs.iter().flatten())
        .flatten()
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(EARTH_RADIUS_KM, f64::max)
        * 1.05
        / 1e4;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Station (black) and payload trajectories",
                ("sans-serif", 24),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-extent..extent, -extent..extent)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x ECI [10^4 km]")
            .y_desc("y ECI [10^4 km]")
            .x_label_formatter(&|x| super::tick(*x, 2.0 * extent))
            .y_label_formatter(&|y| super::tick(*y, 2.0 * extent))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(err)?;
        // Points closer than a pixel to the last one drawn add bytes, not detail.
        let pixel = 2.0 * extent / f64::from(SIZE.0.min(SIZE.1));
        let xy = |pts: &[[f64; 3]]| thin(pts.iter().map(|p| (p[0] / 1e4, p[1] / 1e4)), pixel);
        let earth: Vec<(f64, f64)> = (0..=72)
            .map(|k| {
                let th = k as f64 / 72.0 * std::f64::consts::TAU;
                (
                    EARTH_RADIUS_KM / 1e4 * th.cos(),
                    EARTH_RADIUS_KM / 1e4 * th.sin(),
                )
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                earth,
                RGBColor(180, 200, 230).filled(),
            )))
            .map_err(err)?;
        for orbit in &initial {
            chart
                .draw_series(DashedLineSeries::new(
                    xy(orbit),
                    6,
                    6,
                    RGBColor(150, 150, 150).stroke_width(1),
                ))
                .map_err(err)?;
        }
        for polyline in tracks.iter().flatten() {
            chart
                .draw_series(LineSeries::new(xy(polyline), BLACK.stroke_width(1)))
                .map_err(err)?;
        }
        // A few payloads are named one by one; many are grouped by route (first station
        // to last), one colour and one legend entry a group.
        let groups = payload_groups(scn);
        for (g, (label, members)) in groups.iter().enumerate() {
            let c = color(g);
            let mut labelled = false;
            for &p in members {
                for polyline in &arcs[p] {
                    let s = chart
                        .draw_series(LineSeries::new(xy(polyline), c.stroke_width(2)))
                        .map_err(err)?;
                    if !labelled {
                        s.label(label.clone()).legend(swatch(c));
                        labelled = true;
                    }
                }
            }
        }
        // In the top left corner: outside the outermost orbit, so it covers no track.
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The points of every station track, and of every payload arc, of the trajectory SVG.
const SVG_TRACK_POINTS: usize = 60_000;

/// The most payloads the trajectory legend names one by one.
const LEGEND_PAYLOADS: usize = 10;

/// The payloads as the legend shows them: each by name when they are few, else grouped
/// by route (`S1 to S5 (91 payloads)`), in order of first appearance.
fn payload_groups(scn: &Scenario) -> Vec<(String, Vec<usize>)> {
    if scn.payloads.len() <= LEGEND_PAYLOADS {
        return scn
            .payloads
            .iter()
            .enumerate()
            .map(|(p, pl)| (pl.name.clone(), vec![p]))
            .collect();
    }
    let mut groups: Vec<((usize, usize), Vec<usize>)> = Vec::new();
    for (p, pl) in scn.payloads.iter().enumerate() {
        let route = (pl.at, pl.ops.last().map_or(pl.at, |o| o.target));
        match groups.iter_mut().find(|(r, _)| *r == route) {
            Some((_, members)) => members.push(p),
            None => groups.push((route, vec![p])),
        }
    }
    groups
        .into_iter()
        .map(|((from, to), members)| {
            let n = members.len();
            let what = if n == 1 { "payload" } else { "payloads" };
            (
                format!(
                    "{} to {} ({n} {what})",
                    scn.stations[from].name, scn.stations[to].name
                ),
                members,
            )
        })
        .collect()
}

/// `points` without those closer than `tol` to the last one kept (the last point is
/// always kept, so a polyline still ends where it ends).
fn thin(points: impl Iterator<Item = (f64, f64)>, tol: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut skipped = None;
    for p in points {
        match out.last() {
            Some(q) if (p.0 - q.0).hypot(p.1 - q.1) < tol => skipped = Some(p),
            _ => {
                out.push(p);
                skipped = None;
            }
        }
    }
    out.extend(skipped);
    out
}

/// The stair plot of one station: (a - a0) / a0 and e after each event (event 0: start),
/// each line from one event's value to the next event's value just before it (a drift
/// under drag or thrust shows as a slope), then a step.
pub fn station_stairs_svg(scn: &Scenario, sol: &Solution, s: usize) -> PlotResult<String> {
    let a0 = sol.stations[s].initial.a_km;
    let e0 = sol.stations[s].initial.e;
    // (before, after) of each change, event 0 the start.
    let (mut rel_a, mut ecc) = (vec![(0.0, 0.0)], vec![(e0, e0)]);
    // Payload events and maintenance burns, in time order.
    let timeline = sample::orbit_changes_from(sol);
    for (_, station, before, after) in &timeline {
        let last = (
            rel_a.last().map_or(0.0, |v| v.1),
            ecc.last().map_or(e0, |v| v.1),
        );
        if *station == s {
            let (ba, be) = before.map_or(last, |b| ((b.a_km - a0) / a0, b.e));
            rel_a.push((ba, (after.a_km - a0) / a0));
            ecc.push((be, after.e));
        } else {
            rel_a.push((last.0, last.0));
            ecc.push((last.1, last.1));
        }
    }
    let n = timeline.len() as f64;
    let lim = rel_a
        .iter()
        .chain(&ecc)
        .fold(1e-6f64, |m, v| m.max(v.0.abs()).max(v.1.abs()))
        * 1.15;
    let steps = |v: &[(f64, f64)]| {
        let mut pts = vec![(0.0, v[0].1)];
        for (k, (before, after)) in v.iter().enumerate().skip(1) {
            pts.push((k as f64, *before));
            pts.push((k as f64, *after));
        }
        pts.push((n + 0.5, v.last().map_or(0.0, |x| x.1)));
        pts
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, WIDE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Elements of station {} against event number",
                    scn.stations[s].name
                ),
                ("sans-serif", 22),
            )
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..n + 0.5, -lim..lim)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("event number")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| super::tick(*y, 2.0 * lim))
            .y_desc("relative variation [-]")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        for (label, values, c) in [("(a - a0) / a0", &rel_a, color(0)), ("e", &ecc, color(1))] {
            chart
                .draw_series(LineSeries::new(steps(values), c.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(swatch(c));
        }
        draw_legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// v_rel of every event, with the limit if one is set.
pub fn vrel_svg(scn: &Scenario, sol: &Solution) -> PlotResult<String> {
    let v: Vec<(f64, f64)> = sol
        .events
        .iter()
        .enumerate()
        .map(|(k, e)| ((k + 1) as f64, e.v_rel_km_s))
        .collect();
    let limit = scn.settings.vrel_limit_km_s;
    let top = v.iter().map(|p| p.1).chain(limit).fold(0.1f64, f64::max) * 1.15;
    let n = sol.events.len() as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, WIDE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Relative speed of each throw and catch", ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5..n + 0.5, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("event number")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| super::tick(*y, top))
            .y_desc("v_rel [km/s]")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        let c = color(0);
        chart
            .draw_series(LineSeries::new(v.clone(), c.stroke_width(1)))
            .map_err(err)?
            .label("v_rel")
            .legend(swatch(c));
        chart
            .draw_series(v.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(err)?;
        if let Some(l) = limit {
            let r = color(1);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.5, l), (n + 0.5, l)],
                    8,
                    6,
                    r.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("limit {l} km/s"))
                .legend(swatch(r));
        }
        draw_legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A sweep (thesis figures 4.12-4.20): da/a of both stations, de of both, and the
/// ejection delta-v against the fraction, in three stacked panels.
pub fn sweep_svg(rows: &[crate::optimize::sweep::SweepRow], title: &str) -> PlotResult<String> {
    let ok: Vec<&crate::optimize::sweep::SweepRow> =
        rows.iter().filter(|r| r.status == "ok").collect();
    if ok.is_empty() {
        return Err("no value of the sweep could be solved".into());
    }
    let (x0, x1) = ok
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.value), b.max(r.value))
        });
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        (x0 - 0.5, x0 + 0.5)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 1000)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(err)?;
        let panels = root.split_evenly((3, 1));
        type Getter = fn(&crate::optimize::sweep::SweepRow) -> f64;
        let specs: [(&str, [(&str, Getter); 2]); 3] = [
            (
                "da / a [%]",
                [
                    ("origin", |r| 100.0 * r.origin_da_rel),
                    ("target", |r| 100.0 * r.target_da_rel),
                ],
            ),
            (
                "de [-]",
                [("origin", |r| r.origin_de), ("target", |r| r.target_de)],
            ),
            (
                "delta-v [km/s]",
                [
                    ("ejection dv", |r| r.ejection_dv_km_s),
                    ("catch v_rel", |r| r.attachment_v_rel_km_s),
                ],
            ),
        ];
        for (area, (ylabel, series)) in panels.iter().zip(specs) {
            let values: Vec<f64> = series
                .iter()
                .flat_map(|(_, g)| ok.iter().map(|r| g(r)))
                .collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            let pad = ((hi - lo) * 0.1).max(1e-9);
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("fraction of the planned value")
                .x_label_formatter(&|x| super::tick(*x, x1 - x0))
                .y_desc(ylabel)
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(err)?;
            for (k, (name, g)) in series.iter().enumerate() {
                let c = color(k);
                chart
                    .draw_series(LineSeries::new(
                        ok.iter().map(|r| (r.value, g(r))),
                        c.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label(*name)
                    .legend(swatch(c));
            }
            draw_legend(&mut chart)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The most per-station figures `write_all` writes; a larger network gets those of its
/// first stations (the trajectory and v_rel figures still show every station).
pub const MAX_STATION_FIGURES: usize = 64;

/// Writes every figure of a solved mission into `dir`; returns the files written. A
/// mission with tethers adds `tether.svg`; a campaign adds `campaign.svg`, with `unmaintained` (the same campaign without
/// maintenance) beside it when given.
pub fn write_all(
    scn: &Scenario,
    sol: &Solution,
    unmaintained: Option<&Solution>,
    dir: &Path,
) -> PlotResult<Vec<PathBuf>> {
    crate::files::make_output_dir(dir)?;
    let mut files = vec![
        ("trajectory.svg".to_string(), trajectory_svg(scn, sol)?),
        ("vrel.svg".to_string(), vrel_svg(scn, sol)?),
    ];
    if !sol.cycles.is_empty() {
        let names: Vec<String> = scn.stations.iter().map(|s| s.name.clone()).collect();
        files.push((
            "campaign.svg".to_string(),
            super::campaign_plot::campaign_svg(sol, unmaintained, &names)?,
        ));
    }
    if let Some(svg) = super::tether_plot::tether_svg(scn, sol)? {
        files.push(("tether.svg".to_string(), svg));
    }
    for s in 0..scn.stations.len().min(MAX_STATION_FIGURES) {
        files.push((
            format!("station_{}.svg", scn.stations[s].name),
            station_stairs_svg(scn, sol, s)?,
        ));
    }
    let mut out = Vec::new();
    for (name, svg) in files {
        let path = dir.join(name);
        crate::files::write_whole(&path, &svg)
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        out.push(path);
    }
    Ok(out)
}
