//! `relay lsp` driven as a real client would: JSON-RPC over stdio with Content-Length
//! frames, initialize, didOpen and didChange of a broken then repaired file, hover,
//! completion, definition, references, symbols, formatting and shutdown. And random edit
//! sequences, each request answered, the server never gone.

use proptest::prelude::*;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: Receiver<Value>,
}

impl Client {
    fn start() -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_relay"))
            .arg("lsp")
            .env("XDG_CACHE_HOME", cache_dir())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            loop {
                let mut len = 0usize;
                loop {
                    let mut line = String::new();
                    if out.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(v) = line.strip_prefix("Content-Length: ") {
                        len = v.parse().unwrap();
                    }
                }
                let mut body = vec![0; len];
                if out.read_exact(&mut body).is_err() {
                    return;
                }
                if tx.send(serde_json::from_slice(&body).unwrap()).is_err() {
                    return;
                }
            }
        });
        let mut c = Client { child, stdin, rx };
        let r = c.request(1, "initialize", json!({ "capabilities": {} }));
        assert!(
            r["result"]["capabilities"]["hoverProvider"]
                .as_bool()
                .unwrap()
        );
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Sends a request and waits for its response (skipping notifications).
    fn request(&mut self, id: i64, method: &str, params: Value) -> Value {
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(30))
                .expect("a response");
            if m["id"] == json!(id) {
                return m;
            }
        }
    }

    /// The next diagnostics published.
    fn diagnostics(&mut self) -> Vec<Value> {
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(30))
                .expect("diagnostics");
            if m["method"] == "textDocument/publishDiagnostics" {
                return m["params"]["diagnostics"].as_array().unwrap().clone();
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": uri, "languageId": "relay", "version": 1, "text": text } }),
        );
    }

    fn change(&mut self, uri: &str, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": uri, "version": version }, "contentChanges": [{ "text": text }] }),
        );
    }

    fn shutdown(mut self) {
        let r = self.request(999, "shutdown", Value::Null);
        assert!(r.get("error").is_none(), "{r}");
        self.notify("exit", Value::Null);
        let status = self.child.wait().unwrap();
        assert!(status.success(), "{status:?}");
    }
}

/// The cache folder of the servers these tests start (built-in modules are shown there).
fn cache_dir() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("relay_lsp_cache_{}", std::process::id()))
}

fn at(line: u32, character: u32, uri: &str) -> Value {
    json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": character } })
}

const URI: &str = "file:///tmp/relay_lsp_test/mission.relay";

#[test]
fn regress_lsp_session_as_an_editor_drives_it() {
    let mut c = Client::start();
    let broken = "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\nstation S2 { a: 12239 kms, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\neject A to S3 hohmann\n";
    c.open(URI, broken);
    let d = c.diagnostics();
    assert_eq!(d.len(), 2, "{d:?}");
    assert!(
        d.iter()
            .any(|x| x["code"] == "relay::unit" && x["range"]["start"]["line"] == 1)
    );
    assert!(
        d.iter()
            .any(|x| x["code"] == "relay::unknown_name" && x["range"]["start"]["line"] == 3)
    );
    assert!(
        d.iter()
            .all(|x| x["message"].as_str().unwrap().contains("help:"))
    );
    let fixed = "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\nstation S2 {a:12239 km,mass: 1000 kg}\npayload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\n";
    c.change(URI, 2, fixed);
    assert!(c.diagnostics().is_empty());
    // Hover over a station's name: its elements, period and mass.
    let h = c.request(2, "textDocument/hover", at(2, 29, URI));
    let shown = h["result"]["contents"]["value"].as_str().unwrap();
    assert!(
        shown.contains("station S1") && shown.contains("period") && shown.contains("990 kg"),
        "{shown}"
    );
    // Hover over `hohmann`: the estimated wait and tof of that throw.
    let h = c.request(20, "textDocument/hover", at(3, 17, URI));
    let shown = h["result"]["contents"]["value"].as_str().unwrap();
    assert!(
        shown.contains("A, operation 1") && shown.contains("tof 5424.93 s"),
        "{shown}"
    );
    // Completion where a station block's field goes offers the fields: those that start
    // with the word typed (`a`) first, each group in the block's order.
    let r = c.request(3, "textDocument/completion", at(1, 13, URI));
    let labels: Vec<&str> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    let fields = "a argp e i raan nu u mass thruster catch dispersion navigation ballistic tether";
    assert_eq!(labels, fields.split(' ').collect::<Vec<_>>());
    // Go to definition of S1 from its use in the payload line.
    let r = c.request(4, "textDocument/definition", at(2, 29, URI));
    assert_eq!(
        r["result"]["range"]["start"],
        json!({ "line": 0, "character": 8 }),
        "{r}"
    );
    let r = c.request(5, "textDocument/references", json!({
        "textDocument": { "uri": URI }, "position": { "line": 0, "character": 9 }, "context": { "includeDeclaration": true }
    }));
    assert_eq!(r["result"].as_array().unwrap().len(), 2, "{r}");
    let r = c.request(
        6,
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    let names: Vec<&str> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["S1", "S2", "A"]);
    // Formatting, through relay fmt.
    let r = c.request(
        7,
        "textDocument/formatting",
        json!({
            "textDocument": { "uri": URI }, "options": { "tabSize": 4, "insertSpaces": true }
        }),
    );
    let edit = &r["result"][0];
    assert_eq!(
        edit["newText"].as_str().unwrap(),
        relay::lang::format::format(fixed)
    );
    // An unknown request is an error response, not silence.
    let r = c.request(8, "textDocument/rename", json!({}));
    assert!(r.get("error").is_some());
    c.shutdown();
}

#[test]
fn regress_lsp_definition_and_references_across_used_files() {
    let d = std::env::temp_dir().join(format!("relay_lsp_use_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let d = d.canonicalize().unwrap();
    std::fs::write(
        d.join("net.relay"),
        "let r1 = 8946.5 km\nstation S1 { a: r1, mass: 990 kg }\n",
    )
    .unwrap();
    let main = "use \"net.relay\"\nstation S2 { a: 2 * r1, mass: 1000 kg }\npayload A { mass: 10 kg, at: S1 }\n";
    std::fs::write(d.join("main.relay"), main).unwrap();
    let uri = format!("file://{}", d.join("main.relay").display());
    let mut c = Client::start();
    c.open(&uri, main);
    assert!(c.diagnostics().is_empty());
    let r = c.request(2, "textDocument/definition", at(1, 22, &uri));
    assert!(
        r["result"]["uri"].as_str().unwrap().ends_with("/net.relay"),
        "{r}"
    );
    assert_eq!(
        r["result"]["range"]["start"],
        json!({ "line": 0, "character": 4 })
    );
    let r = c.request(3, "textDocument/references", json!({
        "textDocument": { "uri": uri }, "position": { "line": 1, "character": 22 }, "context": { "includeDeclaration": true }
    }));
    let locs = r["result"].as_array().unwrap();
    assert_eq!(locs.len(), 3, "{r}");
    assert_eq!(
        locs.iter()
            .filter(|l| l["uri"].as_str().unwrap().ends_with("/net.relay"))
            .count(),
        2
    );
    c.shutdown();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn regress_lsp_answers_every_request_of_random_edits(
        edits in prop::collection::vec(("[a-zA-Z0-9 {}:,\\[\\]()+*/\\-.#\"%\n]{0,80}", 0u32..6, 0u32..40), 1..8)
    ) {
        let mut c = Client::start();
        let mut text = String::from(include_str!("../examples/coupled.relay"));
        c.open(URI, &text);
        let mut id = 10;
        for (k, (insert, line, col)) in edits.iter().enumerate() {
            let at_byte = (line * 97 + col) as usize % (text.len() + 1);
            if text.is_char_boundary(at_byte) {
                text.insert_str(at_byte, insert);
            }
            c.change(URI, k as i64 + 2, &text);
            for method in ["textDocument/hover", "textDocument/completion", "textDocument/definition"] {
                id += 1;
                let r = c.request(id, method, at(*line, *col, URI));
                prop_assert!(r.get("result").is_some() || r.get("error").is_some());
            }
        }
        c.shutdown();
    }
}

impl Client {
    /// Writes raw bytes to the server.
    fn raw(&mut self, bytes: &[u8]) {
        self.stdin.write_all(bytes).unwrap();
        self.stdin.flush().unwrap();
    }

    /// The next message that is not a notification.
    fn next_reply(&mut self) -> Value {
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(30))
                .expect("a reply");
            if m.get("method").is_none() {
                return m;
            }
        }
    }
}

#[test]
fn hostile_lsp_survives_any_frame_and_answers_malformed_ones() {
    let mut c = Client::start();
    // A length over the bound: answered with an error, no allocation, and the server goes on.
    c.raw(b"Content-Length: 1000000000000\r\n\r\n");
    let r = c.next_reply();
    assert_eq!(r["error"]["code"], json!(-32600), "{r}");
    assert!(r["id"].is_null(), "{r}");
    // Not JSON: a parse error.
    c.raw(b"Content-Length: 5\r\n\r\n{oops");
    let r = c.next_reply();
    assert_eq!(r["error"]["code"], json!(-32700), "{r}");
    // No Content-Length at all.
    c.raw(b"Content-Type: text/plain\r\n\r\n");
    let r = c.next_reply();
    assert_eq!(r["error"]["code"], json!(-32600), "{r}");
    // JSON that is no JSON-RPC message keeps its id in the error.
    c.send(json!({ "jsonrpc": "2.0", "id": 77 }));
    let r = c.next_reply();
    assert_eq!(
        (r["id"].clone(), r["error"]["code"].clone()),
        (json!(77), json!(-32600)),
        "{r}"
    );
    // A method the server does not offer.
    let r = c.request(
        5,
        "textDocument/codeLens",
        json!({ "textDocument": { "uri": URI } }),
    );
    assert_eq!(r["error"]["code"], json!(-32601), "{r}");
    // Still serving.
    c.open(
        URI,
        "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n",
    );
    let r = c.request(6, "textDocument/hover", at(0, 9, URI));
    assert!(
        r["result"]["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("S1"),
        "{r}"
    );
    c.shutdown();
}

#[test]
fn hostile_lsp_exit_codes_follow_the_protocol() {
    // `exit` without `shutdown`: 1.
    let mut c = Client::start();
    c.notify("exit", Value::Null);
    assert_eq!(c.child.wait().unwrap().code(), Some(1));
    // A closed stream: 1, not a silent 0.
    let mut c = Client::start();
    let Client {
        mut child, stdin, ..
    } = c;
    drop(stdin);
    assert_eq!(child.wait().unwrap().code(), Some(1));
    // Requests after `shutdown` are refused, `exit` then ends with 0.
    c = Client::start();
    let r = c.request(2, "shutdown", Value::Null);
    assert!(r["error"].is_null(), "{r}");
    let r = c.request(
        3,
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    assert_eq!(r["error"]["code"], json!(-32600), "{r}");
    c.notify("exit", Value::Null);
    assert_eq!(c.child.wait().unwrap().code(), Some(0));
}

#[test]
fn hostile_lsp_stays_responsive_on_a_large_file_and_a_burst_of_edits() {
    let mut c = Client::start();
    let mut text = String::from("use std/earth\n");
    for k in 0..50_000 {
        text.push_str(&format!("let x{k} = {k} km\n"));
    }
    c.open(URI, &text);
    let t = std::time::Instant::now();
    let r = c.request(
        2,
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    assert_eq!(r["result"].as_array().unwrap().len(), 50_000);
    let last = &r["result"][49_999]["selectionRange"]["start"];
    assert_eq!(last["line"], json!(50_000), "{last}");
    // Generous, against a hang: the scan from the start of the file for each position
    // took minutes here.
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    // Later requests are answered from the analysis already made.
    let t = std::time::Instant::now();
    for k in 0..20 {
        let r = c.request(10 + k, "textDocument/hover", at(1 + k as u32, 5, URI));
        assert!(r["result"].is_object(), "{r}");
    }
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    // A burst of edits: only the latest text is checked and published.
    let small = "station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n";
    let mut burst = Vec::new();
    for v in 2..=31 {
        let body = json!({ "jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
            "textDocument": { "uri": URI, "version": v },
            "contentChanges": [{ "text": format!("{small}# edit {v}\n") }] } })
        .to_string();
        burst.extend_from_slice(format!("Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes());
    }
    c.raw(&burst);
    c.send(
        json!({ "jsonrpc": "2.0", "id": 100, "method": "textDocument/documentSymbol",
        "params": { "textDocument": { "uri": URI } } }),
    );
    let mut versions = Vec::new();
    let mut answered = false;
    while let Ok(m) =
        c.rx.recv_timeout(Duration::from_millis(if answered { 500 } else { 30_000 }))
    {
        if m["method"] == "textDocument/publishDiagnostics" {
            versions.push(m["params"]["version"].as_i64().unwrap_or(-1));
        } else if m["id"] == json!(100) {
            assert_eq!(m["result"].as_array().unwrap().len(), 1, "{m}");
            answered = true;
        }
    }
    assert!(answered);
    assert_eq!(versions.last(), Some(&31), "{versions:?}");
    assert!(versions.len() < 30, "every edit was checked: {versions:?}");
    c.shutdown();
}

#[test]
fn hostile_lsp_answers_a_request_after_an_edit_without_waiting_for_the_check() {
    let mut c = Client::start();
    let mut text = String::from("use std/earth\n");
    for k in 0..50_000 {
        text.push_str(&format!("let x{k} = {k} km\n"));
    }
    c.open(URI, &text);
    let _ = c.diagnostics();
    // An edit and a hover sent together: the hover is answered from the last analysis,
    // before the edited text (a check of about a second) is published.
    let edit = json!({ "jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
        "textDocument": { "uri": URI, "version": 2 },
        "contentChanges": [{ "text": format!("{text}let y = 1 km\n") }] } })
    .to_string();
    let hover = json!({ "jsonrpc": "2.0", "id": 7, "method": "textDocument/hover",
        "params": at(30_000, 5, URI) })
    .to_string();
    let mut bytes = format!("Content-Length: {}\r\n\r\n{edit}", edit.len()).into_bytes();
    bytes.extend_from_slice(format!("Content-Length: {}\r\n\r\n{hover}", hover.len()).as_bytes());
    c.raw(&bytes);
    let mut order = Vec::new();
    while order.len() < 2 {
        let m =
            c.rx.recv_timeout(Duration::from_secs(30))
                .expect("a message");
        if m["id"] == json!(7) {
            assert!(
                m["result"]["contents"]["value"]
                    .as_str()
                    .unwrap()
                    .contains("x29999"),
                "{m}"
            );
            order.push("hover");
        } else if m["method"] == "textDocument/publishDiagnostics" {
            assert_eq!(m["params"]["version"], json!(2));
            order.push("published");
        }
    }
    assert_eq!(order, ["hover", "published"]);
    c.shutdown();
}

/// The editor knows where the cursor is: completions that fit the place come first (by
/// `sortText`), hovers answer for fields, settings, reports, units and clauses, names from
/// `use std/...` open the built-in module, `references` honours `includeDeclaration`,
/// diagnostics carry the document's version and sit on the unfinished statement's line,
/// and formatting keeps CRLF.
#[test]
fn regress_lsp_knows_where_you_are() {
    let mut c = Client::start();
    let uri = "file:///tmp/relay_lsp_where/m.relay";
    let text = "use std/earth\nset arc short\nstation S1 { a: 8946.5 km, mass: 990 kg }\n\
station S2 { a: 17913 km, mass: 990 kg }\npayload A { mass: 10 kg, at: S1 }\n\
eject A to S2 after 100 s tof 2 h vrel_tof longest\nreport drift\n";
    c.open(uri, text);
    c.diagnostics();
    let sorted = |r: &Value| {
        let mut items = r["result"].as_array().unwrap().clone();
        assert!(items.iter().all(|i| i["sortText"].is_string()), "{r}");
        items.sort_by_key(|i| i["sortText"].as_str().unwrap().to_string());
        items
            .iter()
            .map(|i| i["label"].as_str().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    // Line 5 is the eject: after `to ` come the stations.
    let r = c.request(2, "textDocument/completion", at(5, 11, uri));
    assert_eq!(sorted(&r)[..2], ["S1", "S2"]);
    // After `report `: the reports.
    let r = c.request(3, "textDocument/completion", at(6, 7, uri));
    assert_eq!(sorted(&r)[0], "impact");
    let hover = |c: &mut Client, id, line, ch| {
        let r = c.request(id, "textDocument/hover", at(line, ch, uri));
        r["result"]["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    assert!(hover(&mut c, 4, 1, 5).contains("arc rule"), "a setting");
    assert!(hover(&mut c, 5, 2, 23).contains("kilometre"), "a unit");
    assert!(hover(&mut c, 6, 2, 28).contains("own mass"), "a field");
    assert!(hover(&mut c, 7, 5, 35).contains("vrel_tof"), "a clause");
    assert!(
        hover(&mut c, 8, 5, 45).contains("the longer"),
        "a clause value"
    );
    assert!(hover(&mut c, 9, 6, 8).contains("under J2"), "a report");
    // `mu_earth`, say, comes from std/earth: definition opens the module's text.
    let earth = include_str!("../stdlib/earth.relay");
    let name = earth
        .lines()
        .find_map(|l| l.strip_prefix("let "))
        .and_then(|l| l.split_whitespace().next())
        .unwrap()
        .to_string();
    let with_use = format!("{text}let z = {name}\n");
    c.change(uri, 2, &with_use);
    let ds = c.diagnostics();
    assert!(ds.is_empty(), "{ds:?}");
    let r = c.request(10, "textDocument/definition", at(7, 9, uri));
    let target = r["result"]["uri"].as_str().unwrap_or_else(|| panic!("{r}"));
    let path = target.strip_prefix("file://").unwrap();
    assert_eq!(std::fs::read_to_string(path).unwrap(), earth);
    assert!(path.starts_with(cache_dir().canonicalize().unwrap().to_str().unwrap()));
    // references: with and without the declaration.
    let refs = |c: &mut Client, id, decl: bool| {
        let mut p = at(3, 9, uri);
        p["context"] = json!({ "includeDeclaration": decl });
        c.request(id, "textDocument/references", p)["result"]
            .as_array()
            .unwrap()
            .len()
    };
    assert_eq!(refs(&mut c, 11, true), refs(&mut c, 12, false) + 1);
    // An unfinished statement at the very end: its diagnostic is on its own line (the
    // last), with the version it was published for.
    c.change(uri, 3, &format!("{text}eject A to\n"));
    let m = loop {
        let m = c.rx.recv_timeout(Duration::from_secs(30)).unwrap();
        if m["method"] == "textDocument/publishDiagnostics" {
            break m;
        }
    };
    assert_eq!(m["params"]["version"], 3);
    let d = &m["params"]["diagnostics"][0];
    assert_eq!(d["range"]["start"]["line"], 7, "{d}");
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .contains("a station name after `to`")
    );
    // Formatting keeps CRLF.
    let crlf =
        "station S1 {a: 8946.5 km, mass: 990 kg}\r\nstation S2 { a: 17913 km, mass: 990 kg }\r\n";
    c.change(uri, 4, crlf);
    let r = c.request(13, "textDocument/formatting", json!({ "textDocument": { "uri": uri }, "options": { "tabSize": 4, "insertSpaces": true } }));
    let edit = r["result"][0]["newText"].as_str().unwrap();
    assert_eq!(
        edit.matches('\n').count(),
        edit.matches("\r\n").count(),
        "{edit:?}"
    );
    c.shutdown();
}
#[path = "lsp/saved.rs"]
mod saved;

#[path = "lsp/slow.rs"]
mod slow;
