//! The .relay language: its words (`keyword`), syntax, units, checking into a `Scenario`,
//! diagnostics, the formatter and the writer of scripts.

/// Checking: resolves names, units and ranges, validates the plan, and builds the `Scenario`.
pub mod check;
/// The diagnostic codes: one enum, each code with its spelling and what it means.
pub mod code;
/// Diagnostics: every problem in a script as a miette report with span, label and help.
pub mod diag;
/// `relay fmt`: the canonical layout of a `.relay` file, from its text, keeping every comment,
/// the blank-line groups and the number and unit spellings as written.
pub mod format;
/// Keyword sets: each one enum, with its spelling, the list of all its values and the help of
/// each.
pub mod keyword;
/// The one scanner of a script's words, numbers, strings, comments and marks, for the places
/// that must read half-typed text the grammar rejects.
pub mod scan;
/// Parsing: pest pairs become a typed AST with byte spans; pest types stay in here.
pub mod syntax;
/// Physical dimensions and units: parsing unit text, converting to km, s, kg, rad.
pub mod units;
/// Writing a `Scenario` back as a `.relay` script that reproduces it exactly (numbers in Rust's
/// shortest round-trip form, angles in rad, so no digit is lost).
pub mod write;
