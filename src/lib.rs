//! relay: design networks of orbital relay stations that pass payloads by momentum exchange.
//!
//! The crate follows a staged pipeline: `astro` (two-body physics), `engine` (scenario,
//! estimator, event graph and coupled solver), then the language and the front ends.

pub mod astro;
pub mod engine;
