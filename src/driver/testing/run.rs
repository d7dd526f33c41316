//! One script under `relay test`: read, checked and solved on its own, its expectations
//! measured and its run compared with its snapshot (or the snapshot to bless made).

use super::snapshot;
use super::{Blessed, Reason, ScriptResult, TestOptions, Verdict, snapshot_path, states_expect};
use crate::driver::{Failure, Run, RunOptions, Source};
use crate::lang::check::DEFAULT_RTOL;
use crate::lang::check::SnapshotTolerance;
use serde_json::Value;
use std::path::Path;

/// A script's result, never a crash of the runner: a panic in a run is a failure too.
pub(super) fn test_one(path: &Path, o: &TestOptions) -> ScriptResult {
    let mut r = ScriptResult {
        path: path.to_path_buf(),
        verdict: Verdict::Failed,
        reasons: Vec::new(),
        expectations: Vec::new(),
        blessed: None,
        time_s: 0.0,
        inputs: vec![path.to_path_buf()],
        pending: None,
    };
    let started = std::time::Instant::now();
    let caught =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_one(path, o, &mut r)));
    if caught.is_err() {
        r.verdict = Verdict::Failed;
        r.reasons.insert(0, Reason::Crashed);
    }
    r.time_s = started.elapsed().as_secs_f64();
    r
}

fn run_one(path: &Path, o: &TestOptions, r: &mut ScriptResult) {
    let text = match crate::files::read_source(path) {
        Ok(t) => t,
        Err(e) => return r.reasons.push(Reason::Unreadable(e.to_string())),
    };
    let snap = snapshot_path(path);
    if !states_expect(Some(path), &text) && !snap.exists() && !o.bless {
        r.verdict = Verdict::Skipped;
        r.reasons.push(Reason::NothingToTest);
        return;
    }
    let run = match solve(path, &text) {
        Ok(run) => run,
        Err(reasons) => return r.reasons.extend(reasons),
    };
    r.inputs.extend(run.program.inputs.iter().cloned());
    r.expectations = run.expectations();
    for m in r.expectations.iter().filter(|m| !m.passed) {
        r.reasons.push(Reason::Expectation {
            line: m.line,
            text: m.line(),
        });
    }
    let tol = run.program.snapshot.unwrap_or(SnapshotTolerance {
        rtol: o.rtol.unwrap_or(DEFAULT_RTOL),
        atol: o.atol.unwrap_or(0.0),
    });
    let got =
        snapshot::of(serde_json::to_value(crate::driver::present::json(&run)).unwrap_or_default());
    let existed = std::fs::symlink_metadata(&snap).is_ok();
    let expected = read_snapshot(&snap, existed, o.bless, &mut r.reasons);
    if o.bless {
        if expected.as_ref() != Some(&got) {
            match serde_json::to_string_pretty(&got) {
                Ok(mut text) => {
                    text.push('\n');
                    let how = if existed {
                        Blessed::Changed
                    } else {
                        Blessed::New
                    };
                    r.pending = Some((snap.clone(), text, how));
                }
                Err(e) => r.reasons.push(Reason::Unwritten(e.to_string())),
            }
        }
    } else if let Some(e) = &expected {
        compare(e, &got, tol, &snap, &mut r.reasons);
    }
    if r.reasons.is_empty() {
        r.verdict = Verdict::Passed;
    }
}

/// The script checked and solved (whether or not it says `simulate`), or why not.
fn solve(path: &Path, text: &str) -> Result<Run, Vec<Reason>> {
    let name = path.display().to_string();
    let src = Source {
        path: Some(path),
        ..Source::text(&name, text)
    };
    let run = crate::driver::check(&src).and_then(|c| {
        let mut program = c.program;
        program.simulate = true;
        crate::driver::run_checked(program, c.notes, Some(path), &RunOptions::default())
    });
    run.map_err(|f| match &f {
        Failure::Problems(p) => p
            .iter()
            .filter(|p| p.is_error())
            .map(|p| Reason::Problem {
                at: position(p),
                message: p.message.clone(),
            })
            .collect(),
        Failure::Plain(m) | Failure::Usage(m) => vec![Reason::Failure(m.clone())],
    })
}

/// The snapshot at `snap`, if it exists and is JSON; what is wrong with it in `reasons`
/// (a bless writes over an unreadable one).
fn read_snapshot(
    snap: &Path,
    existed: bool,
    bless: bool,
    reasons: &mut Vec<Reason>,
) -> Option<Value> {
    // Read with the bounds of every input: a FIFO or a device is refused, not waited on.
    let read = existed.then(|| crate::files::read_text(snap, super::MAX_SNAPSHOT_BYTES));
    match read.unwrap_or_else(|| Err(String::new())) {
        Ok(t) => match serde_json::from_str::<Value>(&t) {
            Ok(v) => Some(v),
            Err(_) if bless => None,
            Err(e) => {
                reasons.push(Reason::SnapshotNotJson {
                    path: snap.to_path_buf(),
                    error: e.to_string(),
                });
                None
            }
        },
        Err(e) if existed && !bless => {
            reasons.push(Reason::SnapshotUnreadable(e));
            None
        }
        Err(_) => None,
    }
}

/// The run's `got` against the snapshot `expected` within `tol`: each difference a reason.
fn compare(
    expected: &Value,
    got: &Value,
    tol: SnapshotTolerance,
    snap: &Path,
    reasons: &mut Vec<Reason>,
) {
    let d = snapshot::compare(expected, got, tol);
    if d.is_empty() {
        return;
    }
    reasons.push(Reason::Differs {
        count: d.len(),
        file: snap
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
    });
    reasons.extend(d.into_iter().map(Reason::Difference));
}

/// `file:line:column` of a problem.
fn position(p: &crate::lang::diag::Problem) -> String {
    let (line, col) = crate::lang::diag::line_col(&p.src, p.span.start);
    format!("{}:{line}:{col}", p.src.name())
}
