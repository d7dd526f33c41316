//! relay: design networks of orbital relay stations that pass payloads by momentum exchange.
//!
//! The crate follows a staged pipeline: `astro` (two-body physics), `engine` (scenario,
//! estimator, event graph and coupled solver), then the language and the front ends.

// `!(x > 0.0)` is written on purpose throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod astro;
pub mod cli;
pub mod driver;
pub mod engine;
pub mod files;
pub mod json;
pub mod lang;
pub mod legacy;
pub mod lsp;
pub mod optimize;
pub mod repl;
pub mod report;
pub mod viz;
