//! The .relay language: syntax, units, checking into a `Scenario`, and diagnostics.

pub mod check;
pub mod code;
pub mod diag;
pub mod format;
pub mod keyword;
pub mod syntax;
pub mod units;
pub mod write;
