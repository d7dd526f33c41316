//! The campaign figure: the network's energy cost and its largest station deviation
//! against time, cycle by cycle, with maintenance and without it on the same axes.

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
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((2, 1));
        for (k, panel) in panels.iter().enumerate() {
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
