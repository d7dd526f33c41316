//! A saved file whose expectations take many seconds: the server answers every request
//! meanwhile, and an edit, `shutdown` and `exit` stop the run at once.

use super::*;
use std::time::Instant;

#[test]
fn hostile_lsp_answers_while_a_saved_file_s_expectations_run() {
    let dir = std::env::temp_dir().join(format!("relay_lsp_slow_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("slow.relay");
    let text = crate::hostile::models::SLOW;
    std::fs::write(&path, text).unwrap();
    let uri = format!("file://{}", path.display());
    let mut c = Client::start();
    c.open(&uri, text);
    c.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": uri } }),
    );
    std::thread::sleep(Duration::from_millis(300));
    // While the expectations solve (11 s), every request is answered at once.
    let timed = |c: &mut Client, id: i64, method: &str, params: Value| {
        let t = Instant::now();
        let r = c.request(id, method, params);
        (r, t.elapsed())
    };
    for (id, method, params) in [
        (11, "textDocument/hover", at(2, 9, &uri)),
        (12, "textDocument/completion", at(5, 0, &uri)),
        (
            13,
            "textDocument/documentSymbol",
            json!({ "textDocument": { "uri": uri } }),
        ),
    ] {
        let (r, took) = timed(&mut c, id, method, params);
        assert!(r.get("result").is_some(), "{method}: {r}");
        // Under 100 ms on an idle machine (0.3 to 0.5 ms measured); the bound leaves room for a
        // loaded CI runner, and still fails the old server, which answered after the 11 s.
        assert!(took < Duration::from_millis(1000), "{method} took {took:?}");
    }
    // An edit stops them; a second save starts them again; shutdown and exit end it now.
    c.change(&uri, 2, text);
    c.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": uri } }),
    );
    let (r, took) = timed(&mut c, 99, "shutdown", Value::Null);
    assert!(r["error"].is_null(), "{r}");
    assert!(took < Duration::from_millis(1000), "shutdown took {took:?}");
    let t = Instant::now();
    c.notify("exit", Value::Null);
    let status = c.child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    assert!(
        t.elapsed() < Duration::from_secs(2),
        "exit took {:?}",
        t.elapsed()
    );
}
