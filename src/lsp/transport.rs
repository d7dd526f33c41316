//! The language server's framing on stdio: `Content-Length` frames read with a bound, so
//! that no byte stream can end or stall the server. A malformed frame is answered with a
//! JSON-RPC error and the server reads on; only a closed stream ends it.

use lsp_server::{Connection, Message};
use std::io::{self, BufRead, Read, Write};

/// The largest message the server reads: 64 MiB (a script is at most 64 MiB, and its
/// JSON string a little more than that at worst is refused with the script).
pub const MAX_FRAME_BYTES: usize = 64 * 1024 * 1024;

/// The longest header line read before it is called malformed.
const MAX_HEADER_BYTES: u64 = 8 * 1024;

/// What reading one frame gave.
#[derive(Debug, PartialEq)]
pub enum Frame {
    /// A well-formed JSON-RPC message's text.
    Text(String),
    /// A frame that cannot be read, with what was wrong; the stream goes on after it.
    Bad(String),
    /// The stream is closed.
    Closed,
}

/// Reads one frame of at most `cap` bytes from `r`.
pub fn read_frame(r: &mut impl BufRead, cap: usize) -> Frame {
    let mut length: Option<Result<usize, String>> = None;
    let mut saw_header = false;
    loop {
        let mut line = Vec::new();
        match r
            .by_ref()
            .take(MAX_HEADER_BYTES)
            .read_until(b'\n', &mut line)
        {
            Ok(0) => return Frame::Closed,
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(_) => return Frame::Closed,
        }
        if !line.ends_with(b"\n") {
            // Over-long: skip the rest of the line.
            if skip_line(r).is_err() {
                return Frame::Closed;
            }
            return Frame::Bad("a header line longer than 8 KiB".into());
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            if !saw_header {
                continue; // blank lines between frames
            }
            break;
        }
        saw_header = true;
        // The header is looked for anywhere in the line, so that the rest of a frame whose
        // length was too short does not hide the next frame's header.
        let at = text.to_ascii_lowercase().find("content-length");
        if let Some(at) = at
            && let Some((_, value)) = text[at..].split_once(':')
        {
            length = Some(
                value
                    .trim()
                    .parse::<u64>()
                    .map_err(|_| format!("a Content-Length of `{}` is not a number", value.trim()))
                    .and_then(|n| {
                        usize::try_from(n)
                            .ok()
                            .filter(|&n| n <= cap)
                            .ok_or_else(|| {
                                format!(
                                    "a message of {n} bytes is over the server's limit of {} MiB",
                                    cap / (1024 * 1024)
                                )
                            })
                    }),
            );
        }
    }
    let n = match length {
        None => return Frame::Bad("a message without a Content-Length header".into()),
        Some(Err(e)) => {
            return Frame::Bad(e);
        }
        Some(Ok(n)) => n,
    };
    let mut body = Vec::with_capacity(n.min(1 << 20));
    match r.by_ref().take(n as u64).read_to_end(&mut body) {
        Ok(k) if k == n => {}
        _ => return Frame::Closed,
    }
    match String::from_utf8(body) {
        Ok(s) => Frame::Text(s),
        Err(_) => Frame::Bad("a message that is not UTF-8".into()),
    }
}

fn skip_line(r: &mut impl BufRead) -> io::Result<()> {
    loop {
        let buf = r.fill_buf()?;
        if buf.is_empty() {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        if let Some(k) = buf.iter().position(|&b| b == b'\n') {
            r.consume(k + 1);
            return Ok(());
        }
        let k = buf.len();
        r.consume(k);
    }
}

/// A message's text as a JSON-RPC message, or the error to answer it with: its code, its
/// text, and the request id when one could be read.
pub fn parse_message(text: &str) -> Result<Message, (i32, String, serde_json::Value)> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        (
            lsp_server::ErrorCode::ParseError as i32,
            format!("the message is not JSON: {e}"),
            serde_json::Value::Null,
        )
    })?;
    let id = value.get("id").cloned().unwrap_or(serde_json::Value::Null);
    let invalid = |why: String| {
        (
            lsp_server::ErrorCode::InvalidRequest as i32,
            why,
            id.clone(),
        )
    };
    // Which kind it is, by its members: a method makes a request (with an id) or a
    // notification; a result or an error makes a response; anything else is no message.
    let is_message = match &value {
        serde_json::Value::Object(m) => {
            m.get("method").is_some_and(serde_json::Value::is_string)
                || m.contains_key("result")
                || m.contains_key("error")
        }
        _ => false,
    };
    if !is_message {
        return Err(invalid(
            "the message is not a JSON-RPC request, response or notification".into(),
        ));
    }
    serde_json::from_value(value).map_err(|e| {
        invalid(format!(
            "the message is not a JSON-RPC request, response or notification: {e}"
        ))
    })
}

/// Writes one frame of `text` to standard output.
fn write_frame(text: &str) -> io::Result<()> {
    let mut out = io::stdout().lock();
    write!(out, "Content-Length: {}\r\n\r\n", text.len())?;
    out.write_all(text.as_bytes())?;
    out.flush()
}

/// Answers a frame that could not be read with a JSON-RPC error.
fn answer_error(code: i32, message: &str, id: serde_json::Value) -> io::Result<()> {
    let id = match id {
        v @ (serde_json::Value::Number(_) | serde_json::Value::String(_)) => v,
        _ => serde_json::Value::Null,
    };
    let reply = serde_json::json!({
        "jsonrpc": "2.0",
        "id": id,
        "error": { "code": code, "message": message },
    });
    write_frame(&reply.to_string())
}

/// A connection over stdio with bounded, forgiving framing, and the threads that carry it.
pub fn stdio() -> (Connection, std::thread::JoinHandle<()>) {
    let (server, wire) = Connection::memory();
    let Connection {
        sender: to_server,
        receiver: from_server,
    } = wire;
    let writer = std::thread::spawn(move || {
        for msg in from_server {
            let mut buf = Vec::new();
            if msg.write(&mut buf).is_err() {
                continue;
            }
            // Message::write frames the text itself; pass the frame through whole.
            let mut out = io::stdout().lock();
            if out.write_all(&buf).and_then(|()| out.flush()).is_err() {
                break;
            }
        }
    });
    std::thread::spawn(move || {
        let stdin = io::stdin();
        let mut input = io::BufReader::with_capacity(1 << 16, stdin.lock());
        loop {
            match read_frame(&mut input, MAX_FRAME_BYTES) {
                Frame::Closed => break,
                Frame::Bad(why) => {
                    let code = lsp_server::ErrorCode::InvalidRequest as i32;
                    if answer_error(code, &why, serde_json::Value::Null).is_err() {
                        break;
                    }
                }
                Frame::Text(text) => match parse_message(&text) {
                    Ok(msg) => {
                        if to_server.send(msg).is_err() {
                            break;
                        }
                    }
                    Err((code, why, id)) => {
                        if answer_error(code, &why, id).is_err() {
                            break;
                        }
                    }
                },
            }
        }
        // Dropping the sender closes the server's receiver: the stream is over.
    });
    (server, writer)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Frame> {
        let mut r = io::BufReader::new(input);
        let mut out = Vec::new();
        loop {
            match read_frame(&mut r, 1024) {
                Frame::Closed => return out,
                f => out.push(f),
            }
        }
    }

    #[test]
    fn frames_good_bad_and_huge() {
        let got = frames(
            b"Content-Length: 2\r\n\r\n{}Content-Length: 1000000000000\r\n\r\nContent-Length: x\r\n\r\nFoo: 1\r\n\r\nContent-Length: 4\r\n\r\nnull",
        );
        assert_eq!(got.len(), 5, "{got:?}");
        assert_eq!(got[0], Frame::Text("{}".into()));
        assert!(matches!(&got[1], Frame::Bad(e) if e.contains("limit")));
        assert!(matches!(&got[2], Frame::Bad(e) if e.contains("not a number")));
        assert!(matches!(&got[3], Frame::Bad(e) if e.contains("without a Content-Length")));
        assert_eq!(got[4], Frame::Text("null".into()));
    }

    #[test]
    fn a_short_length_loses_only_its_own_frame() {
        let got = frames(b"Content-Length: 3\r\n\r\n{\"a\":1}Content-Length: 2\r\n\r\n{}");
        assert_eq!(got.last(), Some(&Frame::Text("{}".into())), "{got:?}");
    }

    #[test]
    fn short_body_is_a_closed_stream() {
        assert!(frames(b"Content-Length: 10\r\n\r\n{}").is_empty());
    }

    #[test]
    fn messages_parse_or_name_their_error() {
        assert!(parse_message(r#"{"jsonrpc":"2.0","method":"exit"}"#).is_ok());
        let (code, _, _) = parse_message("{oops").unwrap_err();
        assert_eq!(code, -32700);
        let (code, _, id) = parse_message(r#"{"jsonrpc":"2.0","id":7}"#).unwrap_err();
        assert_eq!((code, id), (-32600, serde_json::json!(7)));
    }
}
