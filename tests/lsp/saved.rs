//! A save runs the document's `expect`s: a hint where one holds, an error with the value
//! got where it does not; an edit clears them until the next save.

use super::*;

#[test]
fn regress_lsp_shows_expectations_after_a_save() {
    let mut c = Client::start();
    let uri = "file:///tmp/relay_lsp_expect.relay";
    let text = "use std/earth\n\
                station S1 { a: 8946.5 km, u: 45 deg, mass: 990 kg }\n\
                station S2 { a: 12239 km, u: 45 deg, mass: 1000 kg }\n\
                payload A { mass: 10 kg, at: S1 }\n\
                eject A to S2 hohmann\n\
                expect vrel <= 0.7 km/s\n\
                expect cost energy < 1e-9 km^2/s^2\n";
    c.open(uri, text);
    assert!(
        c.diagnostics().is_empty(),
        "a correct file has no diagnostics"
    );
    c.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": uri } }),
    );
    let d = c.diagnostics();
    assert_eq!(d.len(), 2, "{d:#?}");
    assert_eq!(d[0]["severity"], 4, "a hint where it holds: {d:#?}");
    assert_eq!(d[0]["range"]["start"]["line"], 5);
    assert!(
        d[0]["message"]
            .as_str()
            .unwrap()
            .starts_with("holds: expect vrel <= 0.7 km/s: got 0.4999"),
        "{d:#?}"
    );
    assert_eq!(d[1]["severity"], 1, "an error where it does not");
    assert_eq!(d[1]["range"]["start"]["line"], 6);
    assert!(
        d[1]["message"]
            .as_str()
            .unwrap()
            .contains("got 0.04262405776 km^2/s^2"),
        "{d:#?}"
    );
    // An edit is checked again; the results of the save are gone until the next.
    c.change(uri, 2, &text.replace("1e-9", "1"));
    assert!(c.diagnostics().is_empty());
    c.shutdown();
}
