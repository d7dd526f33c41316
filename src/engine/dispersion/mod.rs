//! Throw dispersion: the errors of every throw, the catch envelopes, the correction burns,
//! the linear analysis that carries every error of the mission to every catch, and the
//! Monte Carlo that flies the whole mission with sampled errors.

pub mod gauss;
pub mod linear;
pub mod monte_carlo;
pub mod norm;
mod sampling;
pub mod stats;

pub use linear::{CorrectionBurn, CorrectionResult, DispersionReport, ThrowDispersion, analyse};
pub use monte_carlo::{CatchStats, EnergyStats, MonteCarlo, SampleOptions, monte_carlo};

pub use crate::engine::uncertainty::{Correction, DispersionSpec, Envelope, ThrowErrors};
