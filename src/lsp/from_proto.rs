//! From the protocol to relay: a request's parameters, the document it names, and the
//! file and display name of a `file://` URI.

use lsp_server::Request;
use std::path::PathBuf;

/// Why a request got no answer.
pub(super) enum Failure {
    /// Its parameters do not fit its method.
    Params(String),
    /// A method the server does not offer.
    Unknown(String),
}

/// A request's parameters as the type its method takes.
pub(super) fn params<T: serde::de::DeserializeOwned>(req: &Request) -> Result<T, Failure> {
    serde_json::from_value(req.params.clone()).map_err(|e| Failure::Params(e.to_string()))
}

/// The document a request's parameters name.
pub(super) fn request_uri(params: &serde_json::Value) -> Option<&str> {
    params.get("textDocument")?.get("uri")?.as_str()
}

/// The file a `file://` URI names.
pub(super) fn file_path(uri: &str) -> Option<PathBuf> {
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

/// The name a document's diagnostics carry: its path, or the URI itself.
pub(super) fn display_name(uri: &str) -> String {
    file_path(uri).map_or_else(|| uri.to_string(), |p| p.display().to_string())
}
