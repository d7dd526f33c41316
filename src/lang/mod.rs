//! The .relay language: its words (`keyword`), syntax, units, checking into a `Scenario`,
//! diagnostics, the formatter and the writer of scripts.

pub mod check;
pub mod code;
pub mod diag;
pub mod format;
pub mod keyword;
pub mod scan;
pub mod syntax;
pub mod units;
pub mod write;
