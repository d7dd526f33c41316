//! The tethers' figure: each tether's tip speed and tip acceleration against time, as
//! steps at its catches and tosses, and the grapple's tension at each event.

use super::color;
use crate::engine::{Scenario, Solution};
use plotters::prelude::*;

const SIZE: (u32, u32) = (900, 900);

/// One tether's series: (hour, value) steps of tip speed (m/s) and acceleration (g), and
/// (hour, kN) points of tension.
struct Series {
    name: String,
    speed: Vec<(f64, f64)>,
    accel: Vec<(f64, f64)>,
    tension: Vec<(f64, f64)>,
}

fn series(scn: &Scenario, sol: &Solution) -> Vec<Series> {
    let end_h = sol.mission_time_s / 3600.0;
    let mut out = Vec::new();
    for (s, st) in scn.stations.iter().enumerate() {
        let mut x = Series {
            name: st.name.clone(),
            speed: Vec::new(),
            accel: Vec::new(),
            tension: Vec::new(),
        };
        for r in sol.events.iter().filter(|r| r.event.station == s) {
            let Some(t) = &r.tether else { continue };
            let h = r.event.time_s / 3600.0;
            if x.speed.is_empty() {
                x.speed.push((0.0, t.tip_speed_minus_km_s * 1e3));
                x.accel.push((0.0, t.accel_minus_g));
            }
            x.speed.push((h, t.tip_speed_minus_km_s * 1e3));
            x.speed.push((h, t.tip_speed_plus_km_s * 1e3));
            x.accel.push((h, t.accel_minus_g));
            x.accel.push((h, t.accel_plus_g));
            x.tension.push((h, t.tension_n * 1e-3));
        }
        if let (Some(&(_, v)), Some(&(_, a))) = (x.speed.last(), x.accel.last()) {
            x.speed.push((end_h, v));
            x.accel.push((end_h, a));
            out.push(x);
        }
    }
    out
}

/// The figure, or None when no station has an event at a tip.
pub fn tether_svg(scn: &Scenario, sol: &Solution) -> Result<Option<String>, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let all = series(scn, sol);
    if all.is_empty() {
        return Ok(None);
    }
    let end_h = (sol.mission_time_s / 3600.0).max(1e-3);
    let top = |f: &dyn Fn(&Series) -> &Vec<(f64, f64)>| {
        all.iter()
            .flat_map(|x| f(x).iter().map(|p| p.1))
            .fold(0.0f64, f64::max)
            .max(1e-9)
            * 1.15
    };
    let tops = [top(&|x| &x.speed), top(&|x| &x.accel), top(&|x| &x.tension)];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((3, 1));
        let titles = [
            ("Tip speed about the centre of mass", "tip speed [m/s]"),
            ("Tip acceleration", "a_n [g]"),
            ("Tension at the grapple at each event", "tension [kN]"),
        ];
        for (k, panel) in panels.iter().enumerate() {
            let mut chart = ChartBuilder::on(panel)
                .caption(titles[k].0, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..end_h * 1.02, 0.0..tops[k])
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("mission time [h]")
                .x_label_formatter(&|x| super::tick(*x, end_h))
                .y_label_formatter(&|y| super::tick(*y, tops[k]))
                .y_desc(titles[k].1)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(&e))?;
            for (i, x) in all.iter().enumerate() {
                let c = color(i + 2);
                let line = match k {
                    0 => &x.speed,
                    1 => &x.accel,
                    _ => &x.tension,
                };
                if k < 2 {
                    chart
                        .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))
                        .map_err(|e| err(&e))?
                        .label(x.name.clone())
                        .legend(move |(a, b)| {
                            PathElement::new(vec![(a, b), (a + 18, b)], c.stroke_width(3))
                        });
                } else {
                    chart
                        .draw_series(line.iter().map(|p| Circle::new(*p, 4, c.filled())))
                        .map_err(|e| err(&e))?;
                }
            }
            if k == 0 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(Some(svg))
}
