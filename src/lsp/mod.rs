//! `relay lsp`: a language server on stdio. Diagnostics on open and change (those of
//! `relay check`, with their related places), hover over names, completion, go to
//! definition, references, document symbols and formatting. A half-typed file is the
//! normal case: every request is answered, and a handler that fails answers an error.

use crate::lang::check::{Checker, FsLoader};
use crate::lang::diag::Problem;
use crate::lang::syntax::{Span, Stmt};
use lsp_server::{Connection, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, References,
    Request as _,
};
use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionOptions, Diagnostic,
    DiagnosticRelatedInformation, DiagnosticSeverity, DocumentSymbol, DocumentSymbolResponse,
    Hover, HoverContents, HoverProviderCapability, Location, MarkupContent, MarkupKind,
    NumberOrString, OneOf, Position, PublishDiagnosticsParams, Range, ServerCapabilities,
    SymbolKind, TextDocumentSyncCapability, TextDocumentSyncKind, TextEdit, Uri,
};
use std::collections::HashMap;
use std::path::PathBuf;
use std::str::FromStr;

mod lines;
pub mod transport;

use lines::LineIndex;

/// Runs the server on stdin and stdout until the client shuts it down. Exits 0 after
/// `shutdown` and `exit`, 1 on `exit` without `shutdown` or when the stream closes.
pub fn run() -> i32 {
    let (connection, writer) = transport::stdio();
    let caps = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        completion_provider: Some(CompletionOptions::default()),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        ..Default::default()
    };
    let caps = match serde_json::to_value(caps) {
        Ok(c) => c,
        Err(_) => return 1,
    };
    if connection.initialize(caps).is_err() {
        return 1;
    }
    let mut server = Server {
        conn: connection,
        docs: HashMap::new(),
        shutdown: false,
    };
    let code = server.main_loop();
    drop(server);
    let _ = writer.join();
    code
}

/// The most messages taken from the queue before the pending diagnostics are published.
const BATCH: usize = 4096;

/// How long the server waits after an edit for more messages to join its batch.
const DEBOUNCE: std::time::Duration = std::time::Duration::from_millis(25);

/// The longest the messages after an edit are gathered before it is checked.
const DEBOUNCE_MAX: std::time::Duration = std::time::Duration::from_millis(200);

/// An open document, and its analysis once it has been checked.
struct Doc {
    text: String,
    version: Option<i32>,
    lines: LineIndex,
    analysis: Option<Analysis>,
    /// The analysis of an earlier version, which requests are answered from until this
    /// text's own is made (after the messages queued now are handled).
    stale: Option<Analysis>,
    /// Its outline, once asked for.
    symbols: Option<Vec<DocumentSymbol>>,
    /// Whether the diagnostics of this text are still to be published.
    dirty: bool,
}

/// A document checked once per version: the checker (for names and definitions) and the
/// diagnostics of the file itself.
struct Analysis {
    name: String,
    checker: Checker<'static>,
    diagnostics: Vec<Diagnostic>,
}

impl Doc {
    fn new(text: String, version: Option<i32>) -> Self {
        Self {
            lines: LineIndex::new(&text),
            text,
            version,
            analysis: None,
            stale: None,
            symbols: None,
            dirty: true,
        }
    }

    fn range(&self, span: Span) -> Range {
        self.lines.range(&self.text, span)
    }

    fn offset(&self, pos: Position) -> usize {
        self.lines.offset(&self.text, pos)
    }
}

struct Server {
    conn: Connection,
    /// Open documents by URI.
    docs: HashMap<String, Doc>,
    /// Whether `shutdown` was asked.
    shutdown: bool,
}

/// The document a request's parameters name.
fn request_uri(params: &serde_json::Value) -> Option<&str> {
    params.get("textDocument")?.get("uri")?.as_str()
}

impl Server {
    fn main_loop(&mut self) -> i32 {
        loop {
            // Everything already queued is taken at once: edits replace each other, and the
            // diagnostics of the latest text only are published after the batch.
            let Ok(first) = self.conn.receiver.recv() else {
                return 1;
            };
            let mut batch = vec![first];
            while batch.len() < BATCH
                && let Ok(m) = self.conn.receiver.try_recv()
            {
                batch.push(m);
            }
            // After an edit, what follows within a few milliseconds (the next keystroke, a
            // request the editor sends with it) joins the batch, up to a bound, so that the
            // edit is checked once and the request answered without waiting for the check.
            let edits = |b: &[Message]| {
                b.iter().any(|m| {
                    matches!(m, Message::Notification(n)
                        if n.method == DidChangeTextDocument::METHOD
                            || n.method == DidOpenTextDocument::METHOD)
                })
            };
            if edits(&batch) {
                let until = std::time::Instant::now() + DEBOUNCE_MAX;
                while batch.len() < BATCH && std::time::Instant::now() < until {
                    match self.conn.receiver.recv_timeout(DEBOUNCE) {
                        Ok(m) => batch.push(m),
                        Err(_) => break,
                    }
                }
            }
            for msg in batch {
                match msg {
                    Message::Request(req) => self.on_request(req),
                    Message::Notification(n) if n.method == "exit" => {
                        return if self.shutdown { 0 } else { 1 };
                    }
                    Message::Notification(n) => {
                        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            self.notification(&n)
                        }));
                    }
                    Message::Response(_) => {}
                }
            }
            self.publish_pending();
        }
    }

    fn on_request(&mut self, req: Request) {
        let id = req.id.clone();
        let resp = if self.shutdown {
            Response::new_err(
                id,
                lsp_server::ErrorCode::InvalidRequest as i32,
                "the server is shutting down".into(),
            )
        } else if req.method == "shutdown" {
            self.shutdown = true;
            Response::new_ok(id, serde_json::Value::Null)
        } else {
            if let Some(uri) = request_uri(&req.params).map(str::to_string) {
                // An edited document is answered from its last analysis: the new text is
                // checked once the queue is empty, not before every request.
                if self.docs.get(&uri).is_some_and(|d| d.stale.is_none()) {
                    self.analyse(&uri);
                }
                if req.method == DocumentSymbolRequest::METHOD
                    && let Some(doc) = self.docs.get_mut(&uri)
                    && doc.symbols.is_none()
                {
                    doc.symbols = Some(outline(doc));
                }
            }
            let method = req.method.clone();
            // Never crash on any input: a panicking handler answers an error.
            let reply =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.request(&req)));
            match reply {
                Ok(Ok(v)) => Response::new_ok(id, v),
                Ok(Err(Failure::Params(e))) => {
                    Response::new_err(id, lsp_server::ErrorCode::InvalidParams as i32, e)
                }
                Ok(Err(Failure::Unknown(e))) => {
                    Response::new_err(id, lsp_server::ErrorCode::MethodNotFound as i32, e)
                }
                Err(_) => Response::new_err(
                    id,
                    lsp_server::ErrorCode::InternalError as i32,
                    format!("relay could not answer `{method}`"),
                ),
            }
        };
        let _ = self.conn.sender.send(Message::Response(resp));
    }

    fn notification(&mut self, n: &Notification) {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params.clone())
                {
                    let uri = p.text_document.uri.as_str().to_string();
                    let doc = Doc::new(p.text_document.text, Some(p.text_document.version));
                    self.docs.insert(uri, doc);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(
                    n.params.clone(),
                ) && let Some(change) = p.content_changes.into_iter().last()
                {
                    let uri = p.text_document.uri.as_str().to_string();
                    let mut doc = Doc::new(change.text, Some(p.text_document.version));
                    doc.stale = self
                        .docs
                        .remove(&uri)
                        .and_then(|old| old.analysis.or(old.stale));
                    self.docs.insert(uri, doc);
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(
                    n.params.clone(),
                ) {
                    self.docs.remove(p.text_document.uri.as_str());
                }
            }
            _ => {}
        }
    }

    fn request(&self, req: &Request) -> Result<serde_json::Value, Failure> {
        let v = |x: serde_json::Result<serde_json::Value>| {
            x.map_err(|e| Failure::Params(e.to_string()))
        };
        match req.method.as_str() {
            HoverRequest::METHOD => {
                let p: lsp_types::HoverParams = parse(req)?;
                let pos = p.text_document_position_params;
                v(serde_json::to_value(
                    self.hover(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            Completion::METHOD => {
                let p: lsp_types::CompletionParams = parse(req)?;
                let pos = p.text_document_position;
                v(serde_json::to_value(
                    self.complete(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            GotoDefinition::METHOD => {
                let p: lsp_types::GotoDefinitionParams = parse(req)?;
                let pos = p.text_document_position_params;
                v(serde_json::to_value(
                    self.definition(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            References::METHOD => {
                let p: lsp_types::ReferenceParams = parse(req)?;
                let pos = p.text_document_position;
                v(serde_json::to_value(self.references(
                    pos.text_document.uri.as_str(),
                    pos.position,
                    p.context.include_declaration,
                )))
            }
            DocumentSymbolRequest::METHOD => {
                let p: lsp_types::DocumentSymbolParams = parse(req)?;
                v(serde_json::to_value(
                    self.symbols(p.text_document.uri.as_str()),
                ))
            }
            Formatting::METHOD => {
                let p: lsp_types::DocumentFormattingParams = parse(req)?;
                v(serde_json::to_value(
                    self.format(p.text_document.uri.as_str()),
                ))
            }
            other => Err(Failure::Unknown(format!("relay does not handle `{other}`"))),
        }
    }

    /// The document at `uri`, if it is open.
    fn doc(&self, uri: &str) -> Option<&Doc> {
        self.docs.get(uri)
    }

    /// Checks the document at `uri` if its text has not been checked yet.
    fn analyse(&mut self, uri: &str) {
        let Some(doc) = self.docs.get_mut(uri) else {
            return;
        };
        if doc.analysis.is_some() {
            return;
        }
        static LOADER: FsLoader = FsLoader;
        let name = display_name(uri);
        let mut c = Checker::new(&LOADER);
        let path = file_path(uri);
        c.check_file(&name, &doc.text, path.as_deref());
        let diagnostics = c
            .clone()
            .finish()
            .map_or_else(|p| p, |(_, w)| w)
            .iter()
            .filter(|p| p.src.name() == name)
            .map(|p| diagnostic(uri, doc, p))
            .collect();
        doc.analysis = Some(Analysis {
            name,
            checker: c,
            diagnostics,
        });
        doc.stale = None;
    }

    /// The document's analysis, or the last one of an earlier version. Every request on an
    /// open document is preceded by [`Server::analyse`] when it has neither, so an open
    /// document has one here.
    fn checked(&self, uri: &str) -> Option<(&str, &Checker<'static>)> {
        let d = self.docs.get(uri)?;
        let a = d.analysis.as_ref().or(d.stale.as_ref())?;
        Some((a.name.as_str(), &a.checker))
    }

    /// Publishes the diagnostics of every document whose text changed since it last did.
    fn publish_pending(&mut self) {
        let pending: Vec<String> = self
            .docs
            .iter()
            .filter(|(_, d)| d.dirty)
            .map(|(u, _)| u.clone())
            .collect();
        for uri in pending {
            self.analyse(&uri);
            let Some(doc) = self.docs.get_mut(&uri) else {
                continue;
            };
            doc.dirty = false;
            let Ok(uri_t) = Uri::from_str(&uri) else {
                continue;
            };
            let params = PublishDiagnosticsParams {
                uri: uri_t,
                diagnostics: doc
                    .analysis
                    .as_ref()
                    .map_or_else(Vec::new, |a| a.diagnostics.clone()),
                version: doc.version,
            };
            if let Ok(p) = serde_json::to_value(params) {
                let _ = self
                    .conn
                    .sender
                    .send(Message::Notification(Notification::new(
                        PublishDiagnostics::METHOD.to_string(),
                        p,
                    )));
            }
        }
    }

    fn hover(&self, uri: &str, pos: Position) -> Option<Hover> {
        let doc = self.doc(uri)?;
        let (name, c) = self.checked(uri)?;
        let (shown, span) = crate::ide::hover(&doc.text, doc.offset(pos), name, c)?;
        Some(Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value: format!("```\n{shown}```"),
            }),
            range: Some(doc.range(span)),
        })
    }

    fn complete(&self, uri: &str, pos: Position) -> Vec<CompletionItem> {
        let (Some(doc), Some((_, c))) = (self.doc(uri), self.checked(uri)) else {
            return vec![];
        };
        use crate::ide::CompletionKind as K;
        crate::ide::complete(&doc.text, doc.offset(pos), c)
            .into_iter()
            .map(|x| CompletionItem {
                kind: Some(match x.kind {
                    K::Keyword => CompletionItemKind::KEYWORD,
                    K::Field => CompletionItemKind::FIELD,
                    K::Value => CompletionItemKind::ENUM_MEMBER,
                    K::Unit => CompletionItemKind::UNIT,
                    K::Name => CompletionItemKind::VARIABLE,
                }),
                // Clients sort by this, not by the label: the words that fit come first.
                sort_text: Some(format!("{:05}", x.rank)),
                detail: x.detail,
                label: x.label,
                ..Default::default()
            })
            .collect()
    }

    fn definition(&self, uri: &str, pos: Position) -> Option<Location> {
        let doc = self.doc(uri)?;
        let text = &doc.text;
        let (word, _) = word_at(text, doc.offset(pos))?;
        let (name, c) = self.checked(uri)?;
        let (file, span) = c.definition(&word)?;
        if file == name {
            return Some(Location {
                uri: Uri::from_str(uri).ok()?,
                range: doc.range(span),
            });
        }
        // A built-in module (`use std/earth`) has no file of its own: its text, as the
        // checker read it, is written to the cache folder and opened from there.
        if let Some(module) = file.strip_prefix("std/")
            && !std::path::Path::new(&file).exists()
        {
            let text = c.source_of(&word)?;
            let path = std_module_file(module, &text)?;
            return Some(Location {
                uri: Uri::from_str(&format!("file://{}", path.display())).ok()?,
                range: LineIndex::new(&text).range(&text, span),
            });
        }
        // Defined in a `use`d file: its path is the diagnostic name the checker gave it.
        let path = std::path::Path::new(&file).canonicalize().ok()?;
        let other = crate::files::read_source(&path).ok()?;
        Some(Location {
            uri: Uri::from_str(&format!("file://{}", path.display())).ok()?,
            range: LineIndex::new(&other).range(&other, span),
        })
    }

    fn references(&self, uri: &str, pos: Position, declaration: bool) -> Vec<Location> {
        let Some(doc) = self.doc(uri) else {
            return vec![];
        };
        let text = &doc.text;
        let Some((word, _)) = word_at(text, doc.offset(pos)) else {
            return vec![];
        };
        let Ok(u) = Uri::from_str(uri) else {
            return vec![];
        };
        let Some((name, c)) = self.checked(uri) else {
            return vec![];
        };
        // Without the declaration: every occurrence but the one that defines the name.
        let skip = (!declaration).then(|| c.definition(&word)).flatten();
        let keep = |file: &str, span: &Span| skip.as_ref() != Some(&(file.to_string(), *span));
        let mut out: Vec<Location> = occurrences(text, &word)
            .into_iter()
            .filter(|span| keep(name, span))
            .map(|span| Location {
                uri: u.clone(),
                range: doc.range(span),
            })
            .collect();
        // And in every file the document `use`s (directly or not), as read from disk.
        let me = file_path(uri).and_then(|p| p.canonicalize().ok());
        for path in &c.program.inputs {
            if Some(path) == me.as_ref() {
                continue;
            }
            let (Ok(other), Ok(ou)) = (
                crate::files::read_source(path),
                Uri::from_str(&format!("file://{}", path.display())),
            ) else {
                continue;
            };
            let ix = LineIndex::new(&other);
            let file = path.display().to_string();
            out.extend(
                occurrences(&other, &word)
                    .into_iter()
                    .filter(|span| keep(&file, span))
                    .map(|span| Location {
                        uri: ou.clone(),
                        range: ix.range(&other, span),
                    }),
            );
        }
        out
    }

    fn symbols(&self, uri: &str) -> DocumentSymbolResponse {
        DocumentSymbolResponse::Nested(
            self.doc(uri)
                .and_then(|d| d.symbols.clone())
                .unwrap_or_default(),
        )
    }

    fn format(&self, uri: &str) -> Vec<TextEdit> {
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

/// The stations, networks, payloads and `let`s of a document, as its outline.
#[allow(deprecated)] // DocumentSymbol::deprecated is a required field
fn outline(doc: &Doc) -> Vec<DocumentSymbol> {
    let (stmts, _) = crate::lang::syntax::parse(&doc.text);
    let mut out = Vec::new();
    for st in &stmts {
        let (id, kind, what) = match &st.stmt {
            Stmt::Station(id, _) => (id, SymbolKind::OBJECT, "station"),
            Stmt::Network(id, _) => (id, SymbolKind::NAMESPACE, "network"),
            Stmt::Payload(id, _) => (id, SymbolKind::VARIABLE, "payload"),
            Stmt::Let(id, _) => (id, SymbolKind::CONSTANT, "let"),
            _ => continue,
        };
        out.push(DocumentSymbol {
            name: id.name.clone(),
            detail: Some(what.to_string()),
            kind,
            tags: None,
            deprecated: None,
            range: doc.range(st.span),
            selection_range: doc.range(id.span),
            children: None,
        });
    }
    out
}

/// Why a request got no answer.
enum Failure {
    /// Its parameters do not fit its method.
    Params(String),
    /// A method the server does not offer.
    Unknown(String),
}

fn parse<T: serde::de::DeserializeOwned>(req: &Request) -> Result<T, Failure> {
    serde_json::from_value(req.params.clone()).map_err(|e| Failure::Params(e.to_string()))
}

/// The file a `file://` URI names.
fn file_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    Some(PathBuf::from(percent_decode(rest)))
}

/// `%XX` escapes of a URI path decoded (written here: three lines do not need a crate).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let Ok(v) =
                u8::from_str_radix(std::str::from_utf8(&b[i + 1..i + 3]).unwrap_or(""), 16)
        {
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn display_name(uri: &str) -> String {
    file_path(uri).map_or_else(|| uri.to_string(), |p| p.display().to_string())
}

fn diagnostic(uri: &str, doc: &Doc, p: &Problem) -> Diagnostic {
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

/// The file that shows the built-in module `std/NAME`: `relay/std/NAME.relay` in the
/// user's cache folder (`$XDG_CACHE_HOME`, else `~/.cache`), written when it differs.
fn std_module_file(module: &str, text: &str) -> Option<PathBuf> {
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

fn is_word(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The identifier at a byte offset, and its span.
fn word_at(text: &str, at: usize) -> Option<(String, Span)> {
    crate::ide::word_span(text, at).map(|s| (text[s.start..s.end].to_string(), s))
}

/// Every occurrence of the identifier `name` outside comments and strings.
fn occurrences(text: &str, name: &str) -> Vec<Span> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let mut in_str = false;
        let mut word_start: Option<usize> = None;
        for (i, c) in line.char_indices() {
            if c == '"' {
                in_str = !in_str;
            }
            if c == '#' && !in_str {
                break;
            }
            if is_word(c) && !in_str {
                word_start.get_or_insert(i);
            } else if let Some(s) = word_start.take()
                && &line[s..i] == name
            {
                out.push(Span {
                    start: offset + s,
                    end: offset + i,
                });
            }
        }
        if let Some(s) = word_start
            && line[s..].trim_end() == name
        {
            out.push(Span {
                start: offset + s,
                end: offset + s + name.len(),
            });
        }
        offset += line.len();
    }
    out
}
