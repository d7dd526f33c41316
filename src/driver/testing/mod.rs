//! `relay test`: every script under the paths that states an `expect` or has a snapshot
//! (`NAME.snapshot.json` beside it; an older `NAME.golden.json` is still read) is run, in parallel and each on its own; its
//! expectations are checked and its result compared with the snapshot, quantity by
//! quantity; `bless` writes the snapshots. The results are data: the command line, the
//! REPL and Python each show them their way.

/// What `relay test` prints.
pub mod report;
mod run;
/// Snapshots of runs.
pub mod snapshot;

use super::Measured;
use serde::Serialize;
use snapshot::Difference;
use std::fmt;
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

/// How a snapshot was blessed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Blessed {
    /// The script had none.
    New,
    /// Its numbers moved.
    Changed,
}

impl fmt::Display for Blessed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Blessed::New => "new",
            Blessed::Changed => "changed",
        })
    }
}

/// Why a script failed or was skipped.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// The script cannot be read.
    Unreadable(String),
    /// It states no `expect` and has no snapshot.
    NothingToTest,
    /// An error of its check or its solve, at `file:line:column`.
    Problem {
        /// Where.
        at: String,
        /// What.
        message: String,
    },
    /// A run that failed without a place in the script.
    Failure(String),
    /// An `expect` that does not hold.
    Expectation {
        /// Its line.
        line: usize,
        /// What it says and what it got.
        text: String,
    },
    /// The snapshot is not JSON.
    SnapshotNotJson {
        /// Its path.
        path: PathBuf,
        /// The parser's word.
        error: String,
    },
    /// The snapshot cannot be read.
    SnapshotUnreadable(String),
    /// Quantities of the snapshot differ: how many, and its file name.
    Differs {
        /// How many.
        count: usize,
        /// The snapshot's file name.
        file: String,
    },
    /// One quantity that differs.
    Difference(Difference),
    /// A snapshot that could not be written.
    Unwritten(String),
    /// relay stopped on the script.
    Crashed,
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::Unreadable(e) | Reason::Failure(e) | Reason::Unwritten(e) => f.write_str(e),
            Reason::NothingToTest => f.write_str("nothing to test: no `expect` and no snapshot"),
            Reason::Problem { at, message } => write!(f, "{at}: {message}"),
            Reason::Expectation { line, text } => write!(f, "line {line}: {text}"),
            Reason::SnapshotNotJson { path, error } => write!(
                f,
                "the snapshot {} is not JSON ({error}): bless it again with `relay test --bless`",
                path.display()
            ),
            Reason::SnapshotUnreadable(e) => write!(f, "the snapshot cannot be read: {e}"),
            Reason::Differs { count, file } => write!(
                f,
                "{} of the snapshot {file} differ{}",
                super::present::counted_as(*count, "quantity", "quantities"),
                if *count == 1 { "s" } else { "" }
            ),
            Reason::Difference(d) => d.fmt(f),
            Reason::Crashed => {
                f.write_str("relay stopped on this script (a defect: please report it)")
            }
        }
    }
}

impl Reason {
    /// Whether it stopped the script from being tested at all (it no longer reads,
    /// checks or solves, or its snapshot cannot be read), rather than a result that
    /// differs from what it should be.
    pub fn is_error(&self) -> bool {
        matches!(
            self,
            Reason::Unreadable(_)
                | Reason::Problem { .. }
                | Reason::Failure(_)
                | Reason::SnapshotNotJson { .. }
                | Reason::SnapshotUnreadable(_)
                | Reason::Unwritten(_)
                | Reason::Crashed
        )
    }
}

impl Serialize for Reason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One script's result.
#[derive(Debug, Clone, Serialize)]
pub struct ScriptResult {
    /// The script.
    pub path: PathBuf,
    /// How it did.
    pub verdict: Verdict,
    /// Why it failed (or was skipped), first reason first.
    pub reasons: Vec<Reason>,
    /// Its expectations, measured.
    pub expectations: Vec<Measured>,
    /// With `bless`: whether its snapshot was written new or changed.
    pub blessed: Option<Blessed>,
    /// How long it took, s (wall clock; in the JUnit file, not the text report).
    pub time_s: f64,
    /// What the run read: the script and every file it `use`s. No output of the test run
    /// (a blessed snapshot, the JUnit file) may be one of them, nor a snapshot of the run.
    #[serde(skip)]
    pub inputs: Vec<PathBuf>,
    /// The snapshot to write with `bless` (its path and text), written once every script
    /// has run and its path is checked against every input of the run.
    #[serde(skip)]
    pending: Option<(PathBuf, String, Blessed)>,
}

/// The largest snapshot read: 256 MiB (a year-long campaign's is a few MB).
pub const MAX_SNAPSHOT_BYTES: u64 = 256 * 1024 * 1024;

/// The snapshot beside a script: `NAME.snapshot.json`, or the `NAME.golden.json` of an
/// older relay when only that exists (read, and blessed, where it is).
pub fn snapshot_path(script: &Path) -> PathBuf {
    let now = script.with_extension("snapshot.json");
    let old = script.with_extension("golden.json");
    if std::fs::symlink_metadata(&now).is_err() && std::fs::symlink_metadata(&old).is_ok() {
        old
    } else {
        now
    }
}

/// Whether a script's own text states an `expect` (by its syntax, without checking it).
pub fn states_own_expect(text: &str) -> bool {
    let (stmts, _) = crate::lang::syntax::parse(text);
    stmts
        .iter()
        .any(|s| matches!(s.stmt, crate::lang::syntax::Stmt::Expect(_)))
}

/// Whether a script states an `expect`, itself or in a file it `use`s (the rule of
/// `relay run`, `:test` and the language server too). By its syntax alone when it has one
/// or uses nothing; else checked (not solved), its files read from beside `path`.
pub fn states_expect(path: Option<&Path>, text: &str) -> bool {
    use crate::lang::syntax::Stmt;
    if states_own_expect(text) {
        return true;
    }
    let (stmts, _) = crate::lang::syntax::parse(text);
    if !stmts.iter().any(|s| matches!(s.stmt, Stmt::Use(_))) {
        return false;
    }
    let name = path.map_or("<script>".to_string(), |p| p.display().to_string());
    let src = super::Source {
        path,
        ..super::Source::text(&name, text)
    };
    super::check(&src).is_ok_and(|c| !c.program.expectations.is_empty())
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
                        || crate::files::read_source(&path)
                            .is_ok_and(|t| states_expect(Some(&path), &t)))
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
        pool.install(|| scripts.par_iter().map(|s| run::test_one(s, o)).collect());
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
                r.reasons.push(Reason::Unwritten(e));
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
