//! `relay test`: every script under the paths that states an `expect` or has a snapshot
//! (`NAME.golden.json` beside it) is run, in parallel and each on its own; its
//! expectations are checked and its result compared with the snapshot, quantity by
//! quantity; `bless` writes the snapshots. The results are data: the command line, the
//! REPL and Python each show them their way.

use super::snapshot::{self, Difference, Tolerance};
use super::{Failure, Measured, RunOptions, Source};
use crate::lang::check::DEFAULT_RTOL;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How a test run runs.
#[derive(Debug, Clone, Default)]
pub struct TestOptions {
    /// Relative tolerance of the snapshots' numbers (a script's `set golden` wins).
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    pub atol: Option<f64>,
    /// Write the snapshots instead of failing on a difference.
    pub bless: bool,
    /// Only scripts whose path contains this.
    pub filter: Option<String>,
    /// Scripts run at once (0: one per core).
    pub jobs: usize,
}

/// How one script did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every expectation holds and the run matches its snapshot.
    Passed,
    /// Something differs, or the script no longer checks or solves.
    Failed,
    /// Named but with nothing to test (no `expect`, no snapshot).
    Skipped,
}

/// One script's result.
#[derive(Debug, Clone, Serialize)]
pub struct ScriptResult {
    /// The script.
    pub path: PathBuf,
    /// How it did.
    pub verdict: Verdict,
    /// Why it failed (or was skipped), first reason first.
    pub reasons: Vec<String>,
    /// Its expectations, measured.
    pub expectations: Vec<Measured>,
    /// With `bless`: `new` or `changed` when its snapshot was written.
    pub blessed: Option<&'static str>,
    /// What the run read: the script and every file it `use`s. No output of the test run
    /// (a blessed snapshot, the JUnit file) may be one of them, nor a snapshot of the run.
    #[serde(skip)]
    pub inputs: Vec<PathBuf>,
    /// The snapshot to write with `bless` (its path and text), written once every script
    /// has run and its path is checked against every input of the run.
    #[serde(skip)]
    pending: Option<(PathBuf, String, &'static str)>,
}

/// The largest snapshot read: 256 MiB (a year-long campaign's is a few MB).
pub const MAX_SNAPSHOT_BYTES: u64 = 256 * 1024 * 1024;

/// The snapshot beside a script: `NAME.golden.json`.
pub fn snapshot_path(script: &Path) -> PathBuf {
    script.with_extension("golden.json")
}

/// Whether a script states an `expect` (by its syntax, without checking it).
pub fn states_expect(text: &str) -> bool {
    let (stmts, _) = crate::lang::syntax::parse(text);
    stmts
        .iter()
        .any(|s| matches!(s.stmt, crate::lang::syntax::Stmt::Expect(_)))
}

/// The scripts under `paths`, sorted: a file named is taken as it is; a folder gives every
/// `.relay` file in it (hidden folders, `target` and `node_modules` left out) that states
/// an `expect` or has a snapshot.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for p in paths {
        let meta =
            std::fs::metadata(p).map_err(|e| format!("cannot read `{}`: {e}", p.display()))?;
        if !meta.is_dir() {
            out.push(p.clone());
            continue;
        }
        let mut todo = vec![p.clone()];
        while let Some(dir) = todo.pop() {
            let entries = std::fs::read_dir(&dir)
                .map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
            for e in entries.flatten() {
                let path = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                let Ok(kind) = e.file_type() else { continue };
                if kind.is_dir() {
                    if !name.starts_with('.') && name != "target" && name != "node_modules" {
                        todo.push(path);
                    }
                } else if name.ends_with(".relay")
                    && (snapshot_path(&path).exists()
                        || crate::files::read_source(&path).is_ok_and(|t| states_expect(&t)))
                {
                    // `./a.relay` is shown as `a.relay`.
                    out.push(
                        path.strip_prefix(".")
                            .map_or(path.clone(), Path::to_path_buf),
                    );
                }
            }
        }
    }
    out.sort();
    out.dedup();
    // A script reached twice (a folder linked into another, two names of one file) runs
    // once, under its first name.
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(crate::files::identity(p)));
    Ok(out)
}

/// Runs the scripts under `paths`.
pub fn test(paths: &[PathBuf], o: &TestOptions) -> Result<Vec<ScriptResult>, String> {
    let mut scripts = discover(paths)?;
    if let Some(f) = &o.filter {
        let found = scripts.len();
        scripts.retain(|p| p.to_string_lossy().contains(f.as_str()));
        if scripts.is_empty() && found > 0 {
            return Err(format!(
                "no script's path contains `{f}` (--filter): {found} script{} to test {} under the paths given",
                if found == 1 { "" } else { "s" },
                if found == 1 { "is" } else { "are" }
            ));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.jobs)
        .build()
        .map_err(|e| format!("cannot start {} workers: {e}", o.jobs))?;
    use rayon::prelude::*;
    let mut results: Vec<ScriptResult> =
        pool.install(|| scripts.par_iter().map(|s| test_one(s, o)).collect());
    // Snapshots are written last, each checked against every input of every script and
    // every other script's snapshot (a symlinked snapshot may point at another script, a
    // file another uses, or another's snapshot: identities are compared).
    let inputs = all_inputs(&results);
    for r in &mut results {
        let Some((snap, text, how)) = r.pending.take() else {
            continue;
        };
        let own = snapshot_path(&r.path);
        let others: Vec<PathBuf> = inputs.iter().filter(|p| **p != own).cloned().collect();
        let written = crate::files::check_output(&snap, &others).and_then(|()| {
            crate::files::write_whole(&snap, &text)
                .map_err(|e| format!("cannot write `{}`: {e}", snap.display()))
        });
        match written {
            Ok(()) => r.blessed = Some(how),
            Err(e) => {
                r.reasons.push(e);
                r.verdict = Verdict::Failed;
            }
        }
    }
    Ok(results)
}

/// Every input of a test run: each script, the files it `use`s and its snapshot.
pub fn all_inputs(results: &[ScriptResult]) -> Vec<PathBuf> {
    let mut inputs: Vec<PathBuf> = results
        .iter()
        .flat_map(|r| r.inputs.iter().cloned())
        .collect();
    inputs.extend(results.iter().map(|r| snapshot_path(&r.path)));
    inputs
}

/// A script's result, never a crash of the runner: a panic in a run is a failure too.
fn test_one(path: &Path, o: &TestOptions) -> ScriptResult {
    let mut r = ScriptResult {
        path: path.to_path_buf(),
        verdict: Verdict::Failed,
        reasons: Vec::new(),
        expectations: Vec::new(),
        blessed: None,
        inputs: vec![path.to_path_buf()],
        pending: None,
    };
    let caught =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_one(path, o, &mut r)));
    if caught.is_err() {
        r.verdict = Verdict::Failed;
        r.reasons.insert(
            0,
            "relay stopped on this script (a defect: please report it)".into(),
        );
    }
    r
}

fn run_one(path: &Path, o: &TestOptions, r: &mut ScriptResult) {
    let text = match crate::files::read_source(path) {
        Ok(t) => t,
        Err(e) => return r.reasons.push(e.to_string()),
    };
    let snap = snapshot_path(path);
    if !states_expect(&text) && !snap.exists() && !o.bless {
        r.verdict = Verdict::Skipped;
        r.reasons
            .push("nothing to test: no `expect` and no snapshot".into());
        return;
    }
    let name = path.display().to_string();
    let src = Source {
        path: Some(path),
        ..Source::text(&name, &text)
    };
    // A script under test is solved whether or not it says `simulate`.
    let run = super::check(&src).and_then(|c| {
        let mut program = c.program;
        program.simulate = true;
        super::run_checked(program, c.notes, Some(path), &RunOptions::default())
    });
    let run = match run {
        Ok(run) => run,
        Err(f) => {
            let shown = match &f {
                Failure::Problems(p) => p
                    .iter()
                    .filter(|p| p.is_error())
                    .map(|p| format!("{}: {}", position(p), p.message))
                    .collect(),
                Failure::Plain(m) | Failure::Usage(m) => vec![m.clone()],
            };
            r.reasons.extend(shown);
            return;
        }
    };
    r.inputs.extend(run.program.inputs.iter().cloned());
    r.expectations = run.expectations();
    for m in r.expectations.iter().filter(|m| !m.passed) {
        r.reasons.push(expectation_reason(m));
    }
    let golden = run.program.golden;
    let tol = Tolerance {
        rtol: golden.map_or(o.rtol.unwrap_or(DEFAULT_RTOL), |g| g.rtol),
        atol: golden.map_or(o.atol.unwrap_or(0.0), |g| g.atol),
    };
    let got = snapshot::of(serde_json::to_value(super::present::json(&run)).unwrap_or_default());
    let existed = std::fs::symlink_metadata(&snap).is_ok();
    // Read with the bounds of every input: a FIFO or a device is refused, not waited on.
    let read = existed.then(|| crate::files::read_text(&snap, MAX_SNAPSHOT_BYTES));
    let expected = match read.unwrap_or_else(|| Err(String::new())) {
        Ok(t) => match serde_json::from_str::<serde_json::Value>(&t) {
            Ok(v) => Some(v),
            Err(_) if o.bless => None,
            Err(e) => {
                r.reasons.push(format!(
                    "the snapshot {} is not JSON ({e}): bless it again with `relay test --bless`",
                    snap.display()
                ));
                None
            }
        },
        Err(e) if existed && !o.bless => {
            r.reasons.push(format!("the snapshot cannot be read: {e}"));
            None
        }
        Err(_) => None,
    };
    if o.bless {
        if expected.as_ref() != Some(&got) {
            match serde_json::to_string_pretty(&got) {
                Ok(mut text) => {
                    text.push('\n');
                    let how = if existed { "changed" } else { "new" };
                    r.pending = Some((snap.clone(), text, how));
                }
                Err(e) => r.reasons.push(e.to_string()),
            }
        }
    } else if let Some(e) = &expected {
        let d = snapshot::compare(e, &got, tol);
        if !d.is_empty() {
            r.reasons.push(format!(
                "{} of the snapshot {} differ{}",
                super::present::counted_as(d.len(), "quantity", "quantities"),
                snap.file_name()
                    .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
                if d.len() == 1 { "s" } else { "" }
            ));
            r.reasons.extend(d.iter().map(Difference::to_string));
        }
    }
    if r.reasons.is_empty() {
        r.verdict = Verdict::Passed;
    }
}

/// `line 9: expect station S1 a = 8946.37 km within 0.01 km: got 8932.99 km`.
fn expectation_reason(m: &Measured) -> String {
    format!("line {}: {}", m.line, m.line())
}

/// `file:line:column` of a problem.
fn position(p: &crate::lang::diag::Problem) -> String {
    let (line, col) = crate::lang::diag::line_col(&p.src, p.span.start);
    format!("{}:{line}:{col}", p.src.name())
}
