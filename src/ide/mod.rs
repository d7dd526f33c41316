//! Editor-agnostic queries over a script: what a word means (hover) and what may be typed
//! at a place (completion). The LSP and the REPL share them; no editor protocol here.

mod complete;
mod context;
mod describe;
mod hover;

pub use complete::{Completion, CompletionKind, complete};
pub use describe::{describe, fmt_number, format_quantity};
pub use hover::{hover, word_span};
