//! relay: design networks of orbital relay stations that pass payloads by momentum exchange.
//!
//! The crate follows a staged pipeline (ARCHITECTURE.md): `astro` (two-body and J2
//! physics), `engine` (scenario, estimator, event graph and coupled solver), `lang` (the
//! language: syntax, checking, diagnostics, formatting), `optimize` (searches and sweeps),
//! `json` (the typed results), and `driver`, the one API from text to outputs (`check`,
//! `run`, `sweep`, returning data; `driver::present` shows it) that every front end
//! (`cli`, `repl`, the language server, the Python package) calls; `ide` answers editors'
//! questions without an editor protocol. Files, the importer and the language server are
//! internal to the binary.

// `!(x > 0.0)` is written on purpose throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod astro;
pub mod cli;
pub mod driver;
pub mod engine;
pub mod export;
pub(crate) mod files;
pub mod ide;
pub mod json;
pub mod lang;
pub(crate) mod legacy;
pub(crate) mod lsp;
pub mod optimize;
pub mod repl;
pub(crate) mod report;
pub(crate) mod viz;
