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

/// The results as JUnit XML: one test suite, one test case per script.
pub fn junit(results: &[ScriptResult]) -> String {
    let n = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<testsuites tests=\"{}\" failures=\"{}\" skipped=\"{}\">\n  <testsuite name=\"relay test\" tests=\"{}\" failures=\"{}\" skipped=\"{}\">\n",
        results.len(),
        n(Verdict::Failed),
        n(Verdict::Skipped),
        results.len(),
        n(Verdict::Failed),
        n(Verdict::Skipped)
    ));
    for r in results {
        let name = escape(&r.path.display().to_string());
        x.push_str(&format!(
            "    <testcase classname=\"relay\" name=\"{name}\""
        ));
        match r.verdict {
            Verdict::Passed => x.push_str("/>\n"),
            Verdict::Skipped => x.push_str(&format!(
                ">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                escape(&first(r))
            )),
            Verdict::Failed => x.push_str(&format!(
                ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                escape(&first(r)),
                escape(
                    &r.reasons
                        .iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join("\n")
                )
            )),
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
