//! One thin handler per request: each finds the document, asks `ide` and converts the
//! answer with `to_proto`.

use super::{Server, from_proto, to_proto};
use crate::ide::Defined;
use crate::lang::syntax::Span;
use lsp_types::{
    CompletionItem, Diagnostic, DiagnosticSeverity, DocumentSymbolResponse, Hover, HoverContents,
    Location, MarkupContent, MarkupKind, NumberOrString, Position, Range, TextEdit, Uri,
};
use std::str::FromStr;

impl Server {
    pub(super) fn hover(&self, uri: &str, pos: Position) -> Option<Hover> {
        let doc = self.doc(uri)?;
        let a = self.checked(uri)?;
        let (shown, span) = crate::ide::hover(&doc.text, doc.offset(pos), &a.name, &a.checker)?;
        Some(Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value: format!("```\n{shown}```"),
            }),
            range: Some(doc.range(span)),
        })
    }

    pub(super) fn complete(&self, uri: &str, pos: Position) -> Vec<CompletionItem> {
        let (Some(doc), Some(a)) = (self.doc(uri), self.checked(uri)) else {
            return vec![];
        };
        crate::ide::complete(&doc.text, doc.offset(pos), &a.checker)
            .into_iter()
            .map(to_proto::completion)
            .collect()
    }

    pub(super) fn definition(&self, uri: &str, pos: Position) -> Option<Location> {
        let doc = self.doc(uri)?;
        let word = word_at(&doc.text, doc.offset(pos))?;
        match self.checked(uri)?.definition(&word)? {
            Defined::Here(span) => Some(Location {
                uri: Uri::from_str(uri).ok()?,
                range: doc.range(span),
            }),
            // A built-in module has no file of its own: its text, as the checker read it,
            // is written to the cache folder and opened from there.
            Defined::Std(module, text, span) => {
                let path = to_proto::std_module_file(&module, &text)?;
                to_proto::location_in(&path, &text, span)
            }
            Defined::File(path, text, span) => to_proto::location_in(&path, &text, span),
        }
    }

    pub(super) fn references(&self, uri: &str, pos: Position, declaration: bool) -> Vec<Location> {
        let (Some(doc), Some(a), Ok(u)) = (self.doc(uri), self.checked(uri), Uri::from_str(uri))
        else {
            return vec![];
        };
        let Some(word) = word_at(&doc.text, doc.offset(pos)) else {
            return vec![];
        };
        let me = from_proto::file_path(uri);
        a.references(&doc.text, me.as_deref(), &word, declaration)
            .into_iter()
            .filter_map(|o| match &o.file {
                None => Some(Location {
                    uri: u.clone(),
                    range: doc.range(o.span),
                }),
                Some((path, text)) => to_proto::location_in(path, text, o.span),
            })
            .collect()
    }

    pub(super) fn symbols(&self, uri: &str) -> DocumentSymbolResponse {
        DocumentSymbolResponse::Nested(
            self.doc(uri)
                .and_then(|d| d.symbols.clone())
                .unwrap_or_default(),
        )
    }

    pub(super) fn format(&self, uri: &str) -> Vec<TextEdit> {
        let Some(doc) = self.doc(uri) else {
            return vec![];
        };
        let text = &doc.text;
        let formatted = crate::lang::format::format(text);
        if formatted == *text {
            return vec![];
        }
        vec![TextEdit {
            range: doc.range(Span {
                start: 0,
                end: text.len(),
            }),
            new_text: formatted,
        }]
    }
}

/// The identifier at a byte offset.
fn word_at(text: &str, at: usize) -> Option<String> {
    crate::ide::word_span(text, at).map(|s| text[s.start..s.end].to_string())
}

/// The document's `expect`s, solved and measured: a hint where one holds, an error where
/// it does not (with the value got); nothing when it has none or does not check.
pub(super) fn expect_hints(uri: &str, text: &str) -> Vec<Diagnostic> {
    // Its own: a used file's expectations are hints of that file, not of lines here.
    if !crate::driver::testing::states_own_expect(text) {
        return Vec::new();
    }
    let name = from_proto::display_name(uri);
    let path = from_proto::file_path(uri);
    let src = crate::driver::Source {
        path: path.as_deref(),
        ..crate::driver::Source::text(&name, text)
    };
    let Ok(run) = crate::driver::run(&src, &crate::driver::RunOptions::default()) else {
        return Vec::new();
    };
    run.program
        .expectations
        .iter()
        .zip(run.expectations())
        .filter(|(x, _)| x.origin.src.name() == name)
        .map(|(_, m)| {
            let line = m.line.saturating_sub(1) as u32;
            let end = text
                .lines()
                .nth(line as usize)
                .map_or(0, |l| l.encode_utf16().count());
            Diagnostic {
                range: Range {
                    start: Position { line, character: 0 },
                    end: Position {
                        line,
                        character: end as u32,
                    },
                },
                severity: Some(if m.passed {
                    DiagnosticSeverity::HINT
                } else {
                    DiagnosticSeverity::ERROR
                }),
                code: Some(NumberOrString::String("relay::expect".into())),
                source: Some("relay".into()),
                message: format!(
                    "{}{}",
                    if m.passed { "holds: " } else { "fails: " },
                    m.line()
                ),
                ..Default::default()
            }
        })
        .collect()
}
