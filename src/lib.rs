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

/// The physics, knowing nothing of the language.
pub mod astro;
/// The `relay` command.
pub mod cli;
/// The driver, the one API every front end uses.
pub mod driver;
/// The coupled-mission engine: scenario, estimator and traffic generators, the event graph, and
/// the solver that turns a plan into a [`Solution`].
pub mod engine;
/// Exchange formats for other tools: the solved trajectories cut into pieces at every event
/// (velocities jump there), sampled on a fixed step, as CCSDS OEM and CZML.
pub mod export;
/// Files read bounded and written whole, never over an input, a symlink or a device.
pub(crate) mod files;
/// Editor-agnostic queries over a script: a document's analysis (definitions, references,
/// outline), what a word means (hover) and what may be typed at a place (completion).
pub mod ide;
/// The JSON object of a run, as typed serde structs: units in the key names, optional parts
/// left out when absent.
pub mod json;
/// The .relay language: its words (`keyword`), syntax, units, checking into a `Scenario`,
/// diagnostics, the formatter and the writer of scripts.
pub mod lang;
/// Import of the thesis tool's fixed-format input files into an equivalent .relay script.
pub(crate) mod legacy;
/// `relay lsp`: a language server on stdio.
pub(crate) mod lsp;
/// Mission design by search (thesis chapter 6).
pub mod optimize;
/// The REPL's session: statements accumulate into a program, each checked at once; the terminal
/// front end (`line`) is separate so the session can be tested without one.
pub mod repl;
/// Reports of a solved mission: aligned text tables and the JSON object (the book, "JSON").
pub(crate) mod report;
/// Results to look at.
pub(crate) mod viz;
