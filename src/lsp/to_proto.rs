//! From relay to the protocol: diagnostics with their related places, completion items,
//! the outline as document symbols, and locations in other files.

use super::Doc;
use super::lines::LineIndex;
use crate::ide::{CompletionKind, SymbolKind as Kind};
use crate::lang::diag::Problem;
use crate::lang::syntax::Span;
use lsp_types::{
    CompletionItem, CompletionItemKind, Diagnostic, DiagnosticRelatedInformation,
    DiagnosticSeverity, DocumentSymbol, Location, NumberOrString, SymbolKind, Uri,
};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A problem of the document at `uri` as a diagnostic, its help appended to the message.
pub(super) fn diagnostic(uri: &str, doc: &Doc, p: &Problem) -> Diagnostic {
    let related = Uri::from_str(uri).ok().map(|u| {
        p.extra()
            .iter()
            .map(|(span, label)| DiagnosticRelatedInformation {
                location: Location {
                    uri: u.clone(),
                    range: doc.range(*span),
                },
                message: label.clone(),
            })
            .collect::<Vec<_>>()
    });
    let mut message = p.message.clone();
    if let Some(h) = &p.help {
        message.push_str("\nhelp: ");
        message.push_str(h);
    }
    Diagnostic {
        range: doc.range(p.span),
        severity: Some(if p.is_error() {
            DiagnosticSeverity::ERROR
        } else {
            DiagnosticSeverity::WARNING
        }),
        code: Some(NumberOrString::String(p.code.as_str().to_string())),
        source: Some("relay".into()),
        message,
        related_information: related.filter(|r| !r.is_empty()),
        ..Default::default()
    }
}

/// A completion as the protocol's item; clients sort by `sortText`, not by the label, so
/// the words that fit come first.
pub(super) fn completion(x: crate::ide::Completion) -> CompletionItem {
    CompletionItem {
        kind: Some(match x.kind {
            CompletionKind::Keyword => CompletionItemKind::KEYWORD,
            CompletionKind::Field => CompletionItemKind::FIELD,
            CompletionKind::Value => CompletionItemKind::ENUM_MEMBER,
            CompletionKind::Unit => CompletionItemKind::UNIT,
            CompletionKind::Name => CompletionItemKind::VARIABLE,
        }),
        sort_text: Some(format!("{:05}", x.rank)),
        detail: x.detail,
        label: x.label,
        ..Default::default()
    }
}

/// The document's outline as document symbols.
#[allow(deprecated)] // DocumentSymbol::deprecated is a required field
pub(super) fn outline(doc: &Doc) -> Vec<DocumentSymbol> {
    crate::ide::outline(&doc.text)
        .into_iter()
        .map(|s| {
            let (kind, what) = match s.kind {
                Kind::Station => (SymbolKind::OBJECT, "station"),
                Kind::Network => (SymbolKind::NAMESPACE, "network"),
                Kind::Payload => (SymbolKind::VARIABLE, "payload"),
                Kind::Let => (SymbolKind::CONSTANT, "let"),
            };
            DocumentSymbol {
                name: s.name,
                detail: Some(what.to_string()),
                kind,
                tags: None,
                deprecated: None,
                range: doc.range(s.span),
                selection_range: doc.range(s.name_span),
                children: None,
            }
        })
        .collect()
}

/// A place in a file other than the document, from its text.
pub(super) fn location_in(path: &Path, text: &str, span: Span) -> Option<Location> {
    Some(Location {
        uri: Uri::from_str(&format!("file://{}", path.display())).ok()?,
        range: LineIndex::new(text).range(text, span),
    })
}

/// The file that shows the built-in module `std/NAME`: `relay/std/NAME.relay` in the
/// user's cache folder (`$XDG_CACHE_HOME`, else `~/.cache`), written when it differs.
pub(super) fn std_module_file(module: &str, text: &str) -> Option<PathBuf> {
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    let dir = cache.join("relay").join("std");
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join(format!("{module}.relay"));
    if std::fs::read_to_string(&path).ok().as_deref() != Some(text) {
        crate::files::write_whole(&path, text).ok()?;
    }
    path.canonicalize().ok()
}
