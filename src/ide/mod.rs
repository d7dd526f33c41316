//! Editor-agnostic queries over a script: a document's analysis (definitions, references,
//! outline), what a word means (hover) and what may be typed at a place (completion).
//! The LSP and the REPL share them; no editor protocol here.

mod analysis;
mod complete;
mod context;
mod describe;
mod hover;
mod plan;

pub use analysis::{Analysis, Defined, Occurrence, Symbol, SymbolKind, outline};
pub use complete::{Completion, CompletionKind, complete};
pub use describe::{describe, fmt_number, format_quantity};
pub use hover::{hover, word_span};
pub use plan::{event_graph, hohmann, period};
