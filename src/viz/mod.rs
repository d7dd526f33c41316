//! Results to look at: trajectories sampled along their segments (by the solution's
//! gravity), SVG plots of the thesis's figures, and (with the `rerun` feature) Rerun
//! recordings; one palette for all of them.

/// The viewer layout sent with every recording.
#[cfg(feature = "rerun")]
pub mod blueprint;
/// The campaign figure.
pub mod campaign_plot;
/// The dispersion figures as SVG.
pub mod dispersion_plot;
/// The Pareto front of cost against mission time, as SVG.
pub mod pareto_plot;
/// The thesis's figures as SVG (plotters).
pub mod plot;
/// Rerun recordings of a solved mission, on the timeline `mission_time` (seconds).
#[cfg(feature = "rerun")]
pub mod recording;
/// Trajectories sampled finely along every segment, by the solution's gravity (no visible
/// corners).
pub mod sample;
/// The time-indexed parts of a recording, sent a column at a time.
#[cfg(feature = "rerun")]
pub mod series;
/// Each tether drawn over time: its arm from the centre of mass to the tip, and the tip's
/// track.
pub mod tether;
/// The tethers' figure: tip speed, tip acceleration and tension against time.
pub mod tether_plot;

use plotters::style::RGBColor;

/// Colours of successive payloads (Tableau 10).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The colour of series `k`.
pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// An axis tick's label on an axis spanning `span`: as many decimals as ticks about a
/// tenth of the span apart need, no trailing zeros, and no `-0`.
pub fn tick(x: f64, span: f64) -> String {
    let step = (span.abs() / 10.0).max(f64::MIN_POSITIVE);
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{x:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    match text.as_str() {
        "-0" => "0".into(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn ticks_carry_the_decimals_their_spacing_needs() {
        // A LEO trajectory in 10^4 km: ticks 0.2 apart, not "1, 0, 0, -0".
        let got: Vec<String> = [-0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6]
            .iter()
            .map(|x| tick(*x, 1.5))
            .collect();
        assert_eq!(got, ["-0.6", "-0.4", "-0.2", "0", "0.2", "0.4", "0.6"]);
        assert_eq!(tick(-25.0, 55.0), "-25");
        assert_eq!(tick(5.0, 55.0), "5");
        assert_eq!(tick(-0.0005, 0.002), "-0.0005");
        assert_eq!(tick(-1e-17, 0.002), "0");
        assert_eq!(tick(20000.0, 40000.0), "20000");
    }
}
