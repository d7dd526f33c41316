//! What `relay test` prints: a line per script, then what differs for each failure (a few
//! lines at most, with a count of the rest), then `N passed, M failed`; and the same
//! results as JUnit XML for CI.

use super::{ScriptResult, Verdict};

/// The most lines of detail shown for one failed script.
pub const MAX_DETAIL_LINES: usize = 6;

/// The text report; the same for the same results, whatever order they were run in.
pub fn text(results: &[ScriptResult]) -> String {
    let mut out = String::new();
    for r in results {
        let path = r.path.display();
        match r.verdict {
            Verdict::Passed => out.push_str(&format!("ok      {path}\n")),
            Verdict::Skipped => out.push_str(&format!("skipped {path}: {}\n", first(r))),
            Verdict::Failed => out.push_str(&format!("FAILED  {path}: {}\n", first(r))),
        }
        if let Some(b) = r.blessed {
            out.push_str(&format!(
                "blessed {} ({b})\n",
                super::snapshot_path(&r.path).display()
            ));
        }
    }
    let failed: Vec<&ScriptResult> = results
        .iter()
        .filter(|r| r.verdict == Verdict::Failed)
        .collect();
    if !failed.is_empty() {
        out.push_str("\nfailures:\n");
        for r in &failed {
            out.push_str(&format!("\n{}\n", r.path.display()));
            for line in r.reasons.iter().take(MAX_DETAIL_LINES) {
                out.push_str(&format!("  {line}\n"));
            }
            if r.reasons.len() > MAX_DETAIL_LINES {
                out.push_str(&format!(
                    "  ... and {} more\n",
                    r.reasons.len() - MAX_DETAIL_LINES
                ));
            }
        }
    }
    out.push('\n');
    out.push_str(&summary(results));
    out.push('\n');
    out
}

/// `3 passed, 1 failed` (`, 2 skipped` when any were).
pub fn summary(results: &[ScriptResult]) -> String {
    let n = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    let mut s = format!(
        "{} passed, {} failed",
        n(Verdict::Passed),
        n(Verdict::Failed)
    );
    let skipped = n(Verdict::Skipped);
    if skipped > 0 {
        s.push_str(&format!(", {skipped} skipped"));
    }
    s
}

fn first(r: &ScriptResult) -> String {
    r.reasons.first().map_or(String::new(), ToString::to_string)
}

/// The results as JUnit XML: one test suite, one test case per script, each with its
/// time; a script that no longer reads, checks or solves is an `<error>`, one whose
/// results differ a `<failure>`; either's text starts with the script's path.
pub fn junit(results: &[ScriptResult]) -> String {
    let n = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    let errored = |r: &ScriptResult| r.reasons.iter().any(|x| x.is_error());
    let errors = results
        .iter()
        .filter(|r| r.verdict == Verdict::Failed && errored(r))
        .count();
    let failures = n(Verdict::Failed) - errors;
    let time: f64 = results.iter().map(|r| r.time_s).sum();
    let counts = format!(
        "tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"{}\" time=\"{time:.3}\"",
        results.len(),
        n(Verdict::Skipped)
    );
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<testsuites {counts}>\n  <testsuite name=\"relay test\" {counts}>\n"
    ));
    for r in results {
        let path = r.path.display().to_string();
        let name = escape(&path);
        x.push_str(&format!(
            "    <testcase classname=\"relay\" name=\"{name}\" file=\"{name}\" time=\"{:.3}\"",
            r.time_s
        ));
        match r.verdict {
            Verdict::Passed => x.push_str("/>\n"),
            Verdict::Skipped => x.push_str(&format!(
                ">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                escape(&first(r))
            )),
            Verdict::Failed => {
                let tag = if errored(r) { "error" } else { "failure" };
                let text: Vec<String> = std::iter::once(path.clone())
                    .chain(r.reasons.iter().map(ToString::to_string))
                    .collect();
                x.push_str(&format!(
                    ">\n      <{tag} message=\"{}\">{}</{tag}>\n    </testcase>\n",
                    escape(&format!("{path}: {}", first(r))),
                    escape(&text.join("\n"))
                ));
            }
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

/// Text for XML attributes and content. Written here: JUnit's few elements need only the
/// five escapes, and characters XML 1.0 forbids (control characters) are dropped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\t' | '\r' => out.push(c),
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}
