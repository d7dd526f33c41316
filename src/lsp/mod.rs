//! `relay lsp`: a language server on stdio. Diagnostics on open and change (those of
//! `relay check`, with their related places), hover over names, completion, go to
//! definition, references, document symbols and formatting. A half-typed file is the
//! normal case: every request is answered, and a handler that fails answers an error.
//!
//! This file is the server loop (batches, debounced checks, one analysis per version);
//! `handlers` answers each request from `ide`, `from_proto` and `to_proto` convert
//! between the protocol and relay's own types.

use crate::ide::Analysis;
use crate::lang::syntax::Span;
use lsp_server::{Connection, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, DidSaveTextDocument,
    Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, References,
    Request as _,
};
use lsp_types::{
    CompletionOptions, Diagnostic, HoverProviderCapability, OneOf, Position,
    PublishDiagnosticsParams, Range, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, Uri,
};
use std::collections::HashMap;
use std::str::FromStr;

mod from_proto;
mod handlers;
mod lines;
mod to_proto;
/// The language server's framing on stdio: `Content-Length` frames read with a bound, so that
/// no byte stream can end or stall the server.
pub mod transport;

use from_proto::Failure;

use lines::LineIndex;

/// Runs the server on stdin and stdout until the client shuts it down. Exits 0 after
/// `shutdown` and `exit`, 1 on `exit` without `shutdown` or when the stream closes.
pub fn run() -> i32 {
    let (connection, writer) = transport::stdio();
    let caps = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            lsp_types::TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::FULL),
                // A save runs the document's `expect`s, shown as hints.
                save: Some(lsp_types::TextDocumentSyncSaveOptions::Supported(true)),
                ..Default::default()
            },
        )),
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
        job: None,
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
    analysis: Option<Checked>,
    /// The analysis of an earlier version, which requests are answered from until this
    /// text's own is made (after the messages queued now are handled).
    stale: Option<Checked>,
    /// Its outline, once asked for.
    symbols: Option<Vec<lsp_types::DocumentSymbol>>,
    /// Whether the diagnostics of this text are still to be published.
    dirty: bool,
    /// The results of the document's `expect`s at its last save, as diagnostics.
    expect_hints: Vec<Diagnostic>,
}

/// A document checked once per version (`ide::Analysis`), with its diagnostics in the
/// protocol's terms.
struct Checked {
    analysis: Analysis,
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
            expect_hints: Vec::new(),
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
    /// The saved document whose `expect`s run off the request thread, if one does.
    job: Option<ExpectJob>,
}

/// A saved document's `expect`s, solved on a thread of their own (a slow mission takes
/// minutes): the server answers every request meanwhile, and the next edit, save,
/// `shutdown` or `exit` stops them through their token.
struct ExpectJob {
    uri: String,
    /// The version saved, whose hints the result is.
    version: Option<i32>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    done: std::sync::mpsc::Receiver<Vec<Diagnostic>>,
}

impl ExpectJob {
    fn start(uri: String, version: Option<i32>, text: String) -> Self {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let (tx, done) = std::sync::mpsc::channel();
        let token = stop.clone();
        let at = uri.clone();
        std::thread::spawn(move || {
            let hints = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                crate::driver::interrupt::with_token(token, || handlers::expect_hints(&at, &text))
            }))
            .unwrap_or_default();
            let _ = tx.send(hints);
        });
        Self {
            uri,
            version,
            stop,
            done,
        }
    }

    /// Stops it: its thread ends at its next check, and its result is never read.
    fn cancel(self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// How often the server looks for a finished `expect` run while one is under way.
const JOB_POLL: std::time::Duration = std::time::Duration::from_millis(20);

impl Server {
    fn main_loop(&mut self) -> i32 {
        loop {
            // Everything already queued is taken at once: edits replace each other, and the
            // diagnostics of the latest text only are published after the batch.
            let first = if self.job.is_some() {
                match self.conn.receiver.recv_timeout(JOB_POLL) {
                    Ok(m) => m,
                    Err(e) if e.is_timeout() => {
                        self.collect_job();
                        self.publish_pending();
                        continue;
                    }
                    Err(_) => {
                        self.cancel_job();
                        return 1;
                    }
                }
            } else {
                let Ok(first) = self.conn.receiver.recv() else {
                    return 1;
                };
                first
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
                        self.cancel_job();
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
            self.collect_job();
            self.publish_pending();
        }
    }

    /// Takes the finished `expect` run's hints into its document (if the document is still
    /// the version saved).
    fn collect_job(&mut self) {
        let Some(job) = &self.job else {
            return;
        };
        let hints = match job.done.try_recv() {
            Ok(h) => h,
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => Vec::new(),
        };
        let job = self.job.take().expect("a job");
        if let Some(doc) = self.docs.get_mut(&job.uri)
            && doc.version == job.version
        {
            doc.expect_hints = hints;
            doc.dirty = true;
        }
    }

    fn cancel_job(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel();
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
            self.cancel_job();
            self.shutdown = true;
            Response::new_ok(id, serde_json::Value::Null)
        } else {
            if let Some(uri) = from_proto::request_uri(&req.params).map(str::to_string) {
                // An edited document is answered from its last analysis: the new text is
                // checked once the queue is empty, not before every request.
                if self.docs.get(&uri).is_some_and(|d| d.stale.is_none()) {
                    self.analyse(&uri);
                }
                if req.method == DocumentSymbolRequest::METHOD
                    && let Some(doc) = self.docs.get_mut(&uri)
                    && doc.symbols.is_none()
                {
                    doc.symbols = Some(to_proto::outline(doc));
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
                    if self.job.as_ref().is_some_and(|j| j.uri == uri) {
                        self.cancel_job();
                    }
                    let mut doc = Doc::new(change.text, Some(p.text_document.version));
                    doc.stale = self
                        .docs
                        .remove(&uri)
                        .and_then(|old| old.analysis.or(old.stale));
                    self.docs.insert(uri, doc);
                }
            }
            DidSaveTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidSaveTextDocumentParams>(n.params.clone())
                {
                    let uri = p.text_document.uri.as_str().to_string();
                    if let Some((version, text)) =
                        self.docs.get(&uri).map(|d| (d.version, d.text.clone()))
                    {
                        // A save stops the run of an earlier save and starts its own.
                        self.cancel_job();
                        self.job = Some(ExpectJob::start(uri.clone(), version, text));
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(
                    n.params.clone(),
                ) {
                    let uri = p.text_document.uri.as_str();
                    if self.job.as_ref().is_some_and(|j| j.uri == uri) {
                        self.cancel_job();
                    }
                    self.docs.remove(uri);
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
                let p: lsp_types::HoverParams = from_proto::params(req)?;
                let pos = p.text_document_position_params;
                v(serde_json::to_value(
                    self.hover(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            Completion::METHOD => {
                let p: lsp_types::CompletionParams = from_proto::params(req)?;
                let pos = p.text_document_position;
                v(serde_json::to_value(
                    self.complete(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            GotoDefinition::METHOD => {
                let p: lsp_types::GotoDefinitionParams = from_proto::params(req)?;
                let pos = p.text_document_position_params;
                v(serde_json::to_value(
                    self.definition(pos.text_document.uri.as_str(), pos.position),
                ))
            }
            References::METHOD => {
                let p: lsp_types::ReferenceParams = from_proto::params(req)?;
                let pos = p.text_document_position;
                v(serde_json::to_value(self.references(
                    pos.text_document.uri.as_str(),
                    pos.position,
                    p.context.include_declaration,
                )))
            }
            DocumentSymbolRequest::METHOD => {
                let p: lsp_types::DocumentSymbolParams = from_proto::params(req)?;
                v(serde_json::to_value(
                    self.symbols(p.text_document.uri.as_str()),
                ))
            }
            Formatting::METHOD => {
                let p: lsp_types::DocumentFormattingParams = from_proto::params(req)?;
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
        let name = from_proto::display_name(uri);
        let path = from_proto::file_path(uri);
        let analysis = Analysis::new(&name, &doc.text, path.as_deref());
        let diagnostics = analysis
            .problems
            .iter()
            .map(|p| to_proto::diagnostic(uri, doc, p))
            .collect();
        doc.analysis = Some(Checked {
            analysis,
            diagnostics,
        });
        doc.stale = None;
    }

    /// The document's analysis, or the last one of an earlier version. Every request on an
    /// open document is preceded by [`Server::analyse`] when it has neither, so an open
    /// document has one here.
    fn checked(&self, uri: &str) -> Option<&Analysis> {
        let d = self.docs.get(uri)?;
        Some(&d.analysis.as_ref().or(d.stale.as_ref())?.analysis)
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
                    .map_or_else(Vec::new, |a| a.diagnostics.clone())
                    .into_iter()
                    .chain(doc.expect_hints.iter().cloned())
                    .collect(),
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
}
