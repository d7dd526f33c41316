//! The campaign figure: the network's energy cost and its largest station deviation
//! against time, cycle by cycle, with maintenance and without it on the same axes; with
//! finite-burn restores a third panel of each station's thrust arcs over time.

use super::color;
use crate::engine::Solution;
use plotters::prelude::*;

const SIZE: (u32, u32) = (900, 800);

/// Values below this are drawn at it (the log axis has no zero).
const FLOOR: f64 = 1e-16;

/// Points of a line: (day, value).
type Line = Vec<(f64, f64)>;

/// One campaign's series: (day, energy cost), (day, deviation before maintenance).
fn series(sol: &Solution) -> (Line, Line) {
    let day = 86400.0;
    let energy = std::iter::once((0.0, FLOOR))
        .chain(sol.cycles.iter().map(|c| {
            (
                (c.start_s + cycle_length(sol)) / day,
                c.energy_cost_km2_s2.max(FLOOR),
            )
        }))
        .collect();
    let deviation = sol
        .cycles
        .iter()
        .map(|c| (c.traffic_end_s / day, c.max_deviation_km.max(FLOOR)))
        .collect();
    (energy, deviation)
}

fn cycle_length(sol: &Solution) -> f64 {
    match sol.cycles.as_slice() {
        [] => 0.0,
        [only] => sol.mission_time_s - only.start_s,
        [a, b, ..] => b.start_s - a.start_s,
    }
}

/// The figure of `maintained` (and of `unmaintained`, the same campaign without
/// maintenance, when given), as SVG text.
pub fn campaign_svg(
    maintained: &Solution,
    unmaintained: Option<&Solution>,
    station_names: &[String],
) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut runs = vec![("with maintenance", maintained, color(0))];
    if let Some(u) = unmaintained {
        runs.push(("without maintenance", u, color(1)));
    }
    if unmaintained.is_none() {
        runs[0].0 = "campaign";
    }
    let all: Vec<_> = runs.iter().map(|r| (r.0, series(r.1), r.2)).collect();
    let days = maintained.mission_time_s / 86400.0;
    let energies = || all.iter().flat_map(|r| (r.1).0.iter().skip(1).map(|p| p.1));
    let deviations = || all.iter().flat_map(|r| (r.1).1.iter().map(|p| p.1));
    // Log axes from a third of the smallest value to three times the largest.
    let span = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::INFINITY, FLOOR * 10.0), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let hi = hi * 3.0;
        ((lo.min(hi / 10.0)).max(FLOOR) / 3.0, hi)
    };
    let (e_bottom, e_top) = span(&mut energies());
    let (d_bottom, d_top) = span(&mut deviations());
    let mut svg = String::new();
    let finite = !maintained.restore_arcs.is_empty();
    {
        let size = if finite {
            (SIZE.0, SIZE.1 * 3 / 2)
        } else {
            SIZE
        };
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((if finite { 3 } else { 2 }, 1));
        if finite {
            thrust_panel(&panels[2], maintained, days, station_names).map_err(|e| err(&e))?;
        }
        for (k, panel) in panels.iter().take(2).enumerate() {
            let (caption, ylabel, lo, hi) = if k == 0 {
                (
                    "Network energy cost at the end of each cycle",
                    "energy cost [km^2/s^2]",
                    e_bottom,
                    e_top,
                )
            } else {
                (
                    "Largest station deviation (a, rp or ra) before maintenance",
                    "deviation [km]",
                    d_bottom,
                    d_top,
                )
            };
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..days.max(1e-9), (lo..hi).log_scale())
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("mission time [day]")
                .x_label_formatter(&|x| super::tick(*x, days))
                .y_desc(ylabel)
                // Only the decades are labelled: plotters ticks 2..9 of each decade too,
                // and their labels (9e2, 8e2, ...) print over one another.
                .y_label_formatter(&decade_label)
                .max_light_lines(0)
                .disable_y_mesh()
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(|e| err(&e))?;
            // One grid line a decade (the mesh would draw one at every tick).
            let mut decade = 10f64.powf(lo.log10().ceil());
            while decade <= hi {
                chart
                    .draw_series(LineSeries::new(
                        [(0.0, decade), (days.max(1e-9), decade)],
                        RGBColor(220, 220, 220).stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?;
                decade *= 10.0;
            }
            for (label, (energy, deviation), c) in &all {
                let pts = if k == 0 { energy } else { deviation };
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(*label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            // Top left: early in a campaign the values are smallest, so the legend
            // covers no data there.
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Each station's thrust arcs as bars along mission time, one row a station named at its
/// middle (prograde orange, retrograde blue; a restore paused for the next cycle drawn in
/// red; a legend says which).
fn thrust_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, plotters::coord::Shift>,
    sol: &Solution,
    days: f64,
    names: &[String],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let n = sol.stations.len().max(1);
    let mut chart = ChartBuilder::on(panel)
        .caption(
            "Restore thrust arcs, station by station",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..days.max(1e-9), 0.0..n as f64)?;
    chart
        .configure_mesh()
        .x_desc("mission time [day]")
        .x_label_formatter(&|x| super::tick(*x, days))
        .y_desc("station")
        .y_labels(2 * n + 1)
        .y_label_formatter(&|y| {
            // A row's name at its middle, nothing at its edges.
            let k = (y - 0.5).round();
            if (y - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .disable_y_mesh()
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    let day = 86400.0;
    let (prograde, retrograde, paused) = (
        RGBColor(240, 130, 30),
        RGBColor(40, 140, 240),
        RGBColor(210, 30, 30),
    );
    for (label, c) in [
        ("prograde", prograde),
        ("retrograde", retrograde),
        ("paused for the next cycle", paused),
    ] {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
    }
    chart.draw_series(sol.restore_arcs.iter().map(|a| {
        let c = if a.paused {
            paused
        } else {
            match a.law.direction {
                crate::astro::thrust::Direction::Prograde => prograde,
                crate::astro::thrust::Direction::Retrograde => retrograde,
            }
        };
        let y = a.station as f64;
        Rectangle::new(
            [(a.start_s / day, y + 0.2), (a.end_s / day, y + 0.8)],
            c.filled(),
        )
    }))?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// `1e3` at a power of ten, nothing between.
fn decade_label(y: &f64) -> String {
    let l = y.log10();
    if y.is_finite() && *y > 0.0 && (l - l.round()).abs() < 1e-9 {
        format!("1e{}", l.round() as i64)
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_decades_are_labelled() {
        assert_eq!(super::decade_label(&1000.0), "1e3");
        assert_eq!(super::decade_label(&1e-7), "1e-7");
        assert_eq!(super::decade_label(&900.0), "");
        assert_eq!(super::decade_label(&0.0), "");
    }
}
