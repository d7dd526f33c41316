//! The Pareto front of cost against mission time, as SVG.

use super::color;
use crate::optimize::nsga2::FrontPoint;
use plotters::prelude::*;

/// The front (points joined in order of mission time), with the cost axis named `what`.
pub fn pareto_svg(front: &[FrontPoint], what: &str) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let pts: Vec<(f64, f64)> = front
        .iter()
        .map(|p| (p.mission_time_s / 3600.0, p.cost))
        .collect();
    let (t0, t1) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (c0, c1) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    if !(t0.is_finite() && c0.is_finite()) {
        return Err("the front is empty".into());
    }
    let pad = |lo: f64, hi: f64| {
        let d = ((hi - lo) * 0.08).max(hi.abs() * 1e-3).max(1e-12);
        (lo - d, hi + d)
    };
    let ((t0, t1), (c0, c1)) = (pad(t0, t1), pad(c0, c1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Pareto front: {what} cost against mission time"),
                ("sans-serif", 22),
            )
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(t0..t1, c0..c1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("mission time [h]")
            .x_label_formatter(&|x| super::tick(*x, t1 - t0))
            .y_desc(format!("{what} cost"))
            .y_label_formatter(&|y| format!("{y:.3e}"))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(|e| err(&e))?;
        let c = color(0);
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(1)))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
