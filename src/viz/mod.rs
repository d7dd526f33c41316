//! Results to look at: trajectories sampled along their Kepler segments, SVG plots of
//! the thesis's figures, and (with the `rerun` feature) Rerun recordings.

#[cfg(feature = "rerun")]
pub mod blueprint;
pub mod campaign_plot;
pub mod pareto_plot;
pub mod plot;
#[cfg(feature = "rerun")]
pub mod recording;
pub mod sample;
#[cfg(feature = "rerun")]
pub mod series;
