//! The dispersion figures as SVG: each catch's 3-sigma miss ellipse in the catcher's S-R
//! plane against its envelope's circle, open loop and corrected, and the Monte Carlo's
//! histograms of the misses.

use super::color;
use crate::engine::Scenario;
use crate::engine::dispersion::{DispersionReport, MonteCarlo};
use nalgebra::Matrix6;
use plotters::prelude::*;

/// The most catches the figures show (the first ones, in plan order).
pub const MAX_CATCHES: usize = 24;

/// The 3-sigma ellipse of the S-R block of a catch's RSW covariance, in metres: S along
/// x, R along y.
fn ellipse_m(p: &Matrix6<f64>) -> Vec<(f64, f64)> {
    let (srr, sss, srs) = (p[(0, 0)] * 1e6, p[(1, 1)] * 1e6, p[(0, 1)] * 1e6);
    // Eigen decomposition of [[sss, srs], [srs, srr]] (x = S, y = R).
    let mean = 0.5 * (sss + srr);
    let diff = 0.5 * (sss - srr);
    let root = (diff * diff + srs * srs).sqrt();
    let (l1, l2) = ((mean + root).max(0.0), (mean - root).max(0.0));
    let angle = 0.5 * (2.0 * srs).atan2(sss - srr);
    let (sa, ca) = angle.sin_cos();
    (0..=120)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 120.0;
            let (a, b) = (3.0 * l1.sqrt() * t.cos(), 3.0 * l2.sqrt() * t.sin());
            (a * ca - b * sa, a * sa + b * ca)
        })
        .collect()
}

fn circle_m(radius_m: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 120.0;
            (radius_m * t.cos(), radius_m * t.sin())
        })
        .collect()
}

/// Each catch's 3-sigma ellipses (open loop, and corrected when there are corrections,
/// also as `known`, the same analysis with every state known exactly, would have them)
/// against its envelope: one panel per catch.
pub fn ellipses_svg(
    scn: &Scenario,
    d: &DispersionReport,
    known: Option<&DispersionReport>,
) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let shown = &d.throws[..d.throws.len().min(MAX_CATCHES)];
    let cols = shown.len().clamp(1, 4);
    let rows = shown.len().div_ceil(cols).max(1);
    let mut svg = String::new();
    {
        let width = (320 * cols as u32).max(720);
        let root =
            SVGBackend::with_string(&mut svg, (width, 300 * rows as u32 + 60)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                "3-sigma miss in the catcher's S-R plane [m]",
                ("sans-serif", 18),
            )
            .map_err(|e| err(&e))?
            .titled(
                if known.is_some() {
                    "open loop (red), corrected (blue), corrected knowing every state (green), envelope (black)"
                } else {
                    "open loop (red), corrected (blue), envelope (black)"
                },
                ("sans-serif", 13),
            )
            .map_err(|e| err(&e))?;
        for (k, (area, t)) in root
            .split_evenly((rows, cols))
            .iter()
            .zip(shown)
            .enumerate()
        {
            let radius_m = d.spec.envelope_of(t.throw.to).radius_km * 1e3;
            let open = ellipse_m(&t.covariance_rsw);
            let fixed = t.correction.as_ref().map(|c| ellipse_m(&c.covariance_rsw));
            let exact = known
                .and_then(|k2| k2.throws.get(k))
                .and_then(|t2| t2.correction.as_ref())
                .map(|c| ellipse_m(&c.covariance_rsw));
            let extent = open
                .iter()
                .chain(fixed.iter().flatten())
                .chain(exact.iter().flatten())
                .fold(radius_m, |m, p| m.max(p.0.abs()).max(p.1.abs()))
                * 1.1;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "{} {}: {} -> {}",
                        scn.payloads[t.throw.payload].name,
                        t.throw.op + 1,
                        scn.stations[t.throw.from].name,
                        scn.stations[t.throw.to].name
                    ),
                    ("sans-serif", 15),
                )
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(44)
                .build_cartesian_2d(-extent..extent, -extent..extent)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("S [m]")
                .y_desc("R [m]")
                .x_labels(5)
                .y_labels(5)
                .x_label_formatter(&|x| super::tick(*x, 2.0 * extent))
                .y_label_formatter(&|y| super::tick(*y, 2.0 * extent))
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(open, RED.stroke_width(2)))
                .map_err(|e| err(&e))?;
            if let Some(f) = fixed {
                chart
                    .draw_series(LineSeries::new(f, BLUE.stroke_width(2)))
                    .map_err(|e| err(&e))?;
            }
            if let Some(f) = exact {
                chart
                    .draw_series(LineSeries::new(f, GREEN.stroke_width(1)))
                    .map_err(|e| err(&e))?;
            }
            // The envelope last, over the ellipses, so a wide one cannot hide it.
            chart
                .draw_series(LineSeries::new(circle_m(radius_m), BLACK.stroke_width(2)))
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// The Monte Carlo's histograms of each catch's miss distance (as flown), with the
/// envelope's radius marked.
pub fn histograms_svg(
    scn: &Scenario,
    d: &DispersionReport,
    mc: &MonteCarlo,
) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let shown = &mc.throws[..mc.throws.len().min(MAX_CATCHES)];
    let cols = shown.len().clamp(1, 4);
    let rows = shown.len().div_ceil(cols).max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (320 * cols as u32, 260 * rows as u32 + 40))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                format!(
                    "Monte Carlo: miss distance at each catch [m], {} samples, seed {}",
                    mc.samples, mc.seed
                )
                .as_str(),
                ("sans-serif", 18),
            )
            .map_err(|e| err(&e))?;
        for (k, (area, s)) in root
            .split_evenly((rows, cols))
            .iter()
            .zip(shown)
            .enumerate()
        {
            let to = d.throws.get(k).map_or(0, |t| t.throw.to);
            let radius_m = d.spec.envelope_of(to).radius_km * 1e3;
            let misses: Vec<f64> = s.misses_km.iter().map(|&m| f64::from(m) * 1e3).collect();
            let top = misses.iter().copied().fold(radius_m, f64::max) * 1.05;
            const BINS: usize = 40;
            let width = top / BINS as f64;
            let mut counts = [0usize; BINS];
            for m in &misses {
                counts[((m / width) as usize).min(BINS - 1)] += 1;
            }
            let peak = counts.iter().copied().max().unwrap_or(1).max(1);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "{} {}: {:.2} % caught",
                        scn.payloads[s.throw.payload].name,
                        s.throw.op + 1,
                        100.0 * s.pickup
                    ),
                    ("sans-serif", 15),
                )
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(44)
                .build_cartesian_2d(0.0..top, 0usize..peak + peak / 10 + 1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("miss [m]")
                .y_desc("samples")
                .x_labels(5)
                .x_label_formatter(&|x| super::tick(*x, top))
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(|e| err(&e))?;
            let c = color(k);
            chart
                .draw_series(counts.iter().enumerate().map(|(b, &n)| {
                    Rectangle::new(
                        [(b as f64 * width, 0), ((b + 1) as f64 * width, n)],
                        c.mix(0.6).filled(),
                    )
                }))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(
                    vec![(radius_m, 0), (radius_m, peak)],
                    BLACK.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            // The line's label: what the black line is.
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(" grapple {} m", super::tick(radius_m, top)),
                    (radius_m, peak),
                    ("sans-serif", 11).into_font(),
                )))
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
