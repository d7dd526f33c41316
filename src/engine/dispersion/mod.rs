//! Throw dispersion: the errors of every throw, the catch envelopes, the correction burns,
//! the linear analysis that carries every error of the mission to every catch, and the
//! Monte Carlo that flies the whole mission with sampled errors.

/// Where the linear analysis and the Monte Carlo part.
pub mod agreement;
mod columns;
/// Probabilities of Gaussian vectors, computed by quadrature (never by sampling).
pub mod gauss;
/// The linear analysis.
pub mod linear;
/// The Monte Carlo: every sample perturbs every throw and correction independently and flies
/// the whole mission, re-aiming each later throw from the states it reached.
pub mod monte_carlo;
/// The length of a Gaussian 3-vector (a correction burn's delta-v).
pub mod norm;
mod sampling;
mod schedule;
/// `optimize corrections`: each flight's correction times chosen for a pickup goal.
pub mod search;
/// The samples' statistics that shards can join: sums for a mean and standard deviation,
/// percentiles of sorted samples, and Wilson's interval of a fraction.
pub mod stats;
mod tip;

pub use linear::{CorrectionBurn, CorrectionResult, DispersionReport, ThrowDispersion, analyse};
pub use monte_carlo::{
    CatchStats, EnergyStats, MonteCarlo, SampleOptions, SampleSink, monte_carlo, monte_carlo_with,
};
pub use sampling::CatchSample;

pub use crate::engine::uncertainty::{Correction, DispersionSpec, Envelope, ThrowErrors};
