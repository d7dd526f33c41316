//! What `relay run`, `plot`, `check`, `sweep`, `test` and `fmt` do with their arguments:
//! each a call into the driver (or the formatter), turned into an `Printout`.

use crate::driver::present::{self, Printout, Style};
use crate::driver::{self, Source, SweepSpec};
use crate::optimize::sweep::{self, Vary};
use crate::report;
use std::io::Write;
use std::path::{Path, PathBuf};

pub(super) fn read(path: &Path) -> Result<String, String> {
    crate::files::read_source(path).map_err(|e| format!("error: {e}\n"))
}

/// What `relay run`, `plot` and `check` do with a script: check it, or run it with `o`.
pub(super) enum Action<'a> {
    Check,
    Run(&'a driver::RunOptions),
}

/// Reads the script `file` and hands it to `then` as a driver `Source`; a file that cannot
/// be read is the outcome.
fn with_script(file: &Path, then: impl FnOnce(&Source<'_>) -> Printout) -> Printout {
    let text = match read(file) {
        Ok(text) => text,
        Err(e) => {
            return Printout {
                stdout: String::new(),
                stderr: e,
                code: 1,
            };
        }
    };
    let name = file.display().to_string();
    then(&Source {
        path: Some(file),
        ..Source::text(&name, &text)
    })
}

pub(super) fn run_file(file: &Path, action: Action<'_>, style: Style) -> Printout {
    with_script(file, |src| match action {
        Action::Check => present::checked(&driver::check(src), style),
        Action::Run(o) => present::outcome(&driver::run(src, o), style),
    })
}

/// A failure that is not about a place in a script, as its outcome.
fn plain_error(message: String) -> Printout {
    present::failed(&driver::Failure::Plain(message), Style::default())
}

/// A sweep as the command line gives it.
pub(super) struct SweepArgs<'a> {
    pub(super) file: &'a Path,
    pub(super) spec: SweepSpec,
    pub(super) csv: Option<&'a Path>,
    pub(super) svg: Option<&'a Path>,
}

/// Values solved at a time: enough to keep both cores busy, few enough to stay small.
const SWEEP_CHUNK: usize = 4096;

/// Most rows an SVG plot of a sweep draws (it holds them in memory).
const SWEEP_SVG_MAX_ROWS: usize = 100_000;

/// Runs a sweep, streaming its rows to `stdout` (or to `--csv`, then only a summary).
pub(super) fn run_sweep(
    a: &SweepArgs<'_>,
    stdout: &mut dyn std::io::Write,
    style: Style,
) -> Printout {
    with_script(a.file, |src| stream_sweep(a, src, stdout, style))
}

/// [`run_sweep`] of a script read.
fn stream_sweep(
    a: &SweepArgs<'_>,
    src: &Source<'_>,
    stdout: &mut dyn std::io::Write,
    style: Style,
) -> Printout {
    let err = plain_error;
    let sw = match driver::sweep(src, &a.spec) {
        Ok(s) => s,
        Err(f) => return present::failed(&f, style),
    };
    for out in [a.csv, a.svg].into_iter().flatten() {
        if let Err(e) = crate::files::check_output(out, &sw.inputs) {
            return err(e);
        }
    }
    let mut csv = match a.csv {
        Some(path) => match crate::files::OutputFile::create(path) {
            Ok(mut f) => {
                let head = format!(
                    "{}\n{}\n",
                    sweep::identity_line(&sw.identity, sw.range.shard),
                    sweep::CSV_HEADER
                );
                if let Err(e) = f.write_all(head.as_bytes()) {
                    return err(format!("cannot write `{}`: {e}", path.display()));
                }
                Some((f, path))
            }
            Err(e) => return err(format!("cannot write `{}`: {e}", path.display())),
        },
        None => None,
    };
    let mut printer = report::SweepPrinter::default();
    let mut kept = Vec::new();
    let mut rows_done = 0usize;
    let mut values = sw.range.iter().peekable();
    while values.peek().is_some() {
        let chunk: Vec<(usize, f64)> = values.by_ref().take(SWEEP_CHUNK).collect();
        let rows = match sw.rows(&chunk) {
            Ok(r) => r,
            Err(e) => return err(e),
        };
        rows_done += rows.len();
        match &mut csv {
            Some((f, path)) => {
                let mut text = String::new();
                for r in &rows {
                    text.push_str(&r.csv());
                    text.push('\n');
                }
                if let Err(e) = f.write_all(text.as_bytes()) {
                    return err(format!("cannot write `{}`: {e}", path.display()));
                }
            }
            None => {
                if let Err(e) = stdout.write_all(printer.chunk(&rows).as_bytes()) {
                    return closed_or(e);
                }
            }
        }
        if a.svg.is_some() && kept.len() < SWEEP_SVG_MAX_ROWS {
            kept.extend(rows);
        }
    }
    if let Some((f, path)) = csv {
        if let Err(e) = f.commit() {
            return err(format!("cannot write `{}`: {e}", path.display()));
        }
        let line = format!("wrote {rows_done} rows to {}\n", path.display());
        if let Err(e) = stdout.write_all(line.as_bytes()) {
            return closed_or(e);
        }
    }
    if let Some(path) = a.svg {
        let what = match sw.vary {
            Vary::Arc => "Transfer arc",
            Vary::Tof => "Time of flight",
            Vary::Both => "Arc and time of flight",
        };
        let title = format!("{what} of {} as a fraction of its planned value", a.spec.op);
        let written = crate::viz::plot::sweep_svg(&kept, &title)
            .and_then(|svg| crate::files::write_whole(path, &svg).map_err(|e| e.to_string()));
        if let Err(e) = written {
            return err(format!("cannot write `{}`: {e}", path.display()));
        }
        if rows_done > kept.len() {
            return Printout {
                stdout: String::new(),
                stderr: format!(
                    "note: the plot shows the first {} of {rows_done} rows\n",
                    kept.len()
                ),
                code: 0,
            };
        }
    }
    Printout::default()
}

/// `relay test`: the report on stdout, JUnit XML on request; exit 1 if any script failed
/// or there was nothing to test.
pub(super) fn run_tests(
    paths: &[PathBuf],
    o: &driver::TestOptions,
    junit: Option<&Path>,
) -> Printout {
    let err = plain_error;
    let paths = if paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        paths.to_vec()
    };
    let results = match driver::test(&paths, o) {
        Ok(r) => r,
        Err(e) => return err(e),
    };
    if results.is_empty() {
        let shown: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        return err(format!(
            "nothing to test under {}: no script has an `expect` or a snapshot (write `expect` lines, or make snapshots with `relay test --bless FILE`)",
            shown.join(", ")
        ));
    }
    if let Some(path) = junit {
        // Never over a script, a file one `use`s, or a snapshot of the run.
        let inputs = driver::testing::all_inputs(&results);
        let written = crate::files::check_output(path, &inputs).and_then(|()| {
            crate::files::write_whole(path, &driver::testing::report::junit(&results))
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
        });
        if let Err(e) = written {
            return err(e);
        }
    }
    let failed = results.iter().any(|r| r.verdict == driver::Verdict::Failed);
    Printout {
        stdout: driver::testing::report::text(&results),
        stderr: String::new(),
        code: i32::from(failed),
    }
}

/// `relay fmt`: formats each file (in place, whole), or checks that it is formatted.
pub(super) fn run_fmt(files: &[PathBuf], check: bool) -> Printout {
    let mut stdout = String::new();
    let mut stderr = String::new();
    let mut code = 0;
    for f in files {
        let text = match read(f) {
            Ok(t) => t,
            Err(e) => {
                // A file that cannot be read is not one that would change: exit 2.
                stderr.push_str(&e);
                code = 2;
                continue;
            }
        };
        let formatted = crate::lang::format::format(&text);
        if crate::files::is_stdin(f) && !check {
            stdout.push_str(&formatted);
            continue;
        }
        if formatted == text {
            continue;
        }
        if check {
            let name = f.display().to_string();
            let diff = similar::TextDiff::from_lines(&text, &formatted);
            stdout.push_str(
                &diff
                    .unified_diff()
                    .header(&name, &format!("{name} (formatted)"))
                    .to_string(),
            );
            code = code.max(1);
        } else if let Err(e) = crate::files::write_whole(f, &formatted) {
            stderr.push_str(&format!("error: cannot write `{}`: {e}\n", f.display()));
            code = code.max(1);
        }
    }
    Printout {
        stdout,
        stderr,
        code,
    }
}

/// A write to stdout that failed: a closed pipe ends quietly, anything else is an error.
fn closed_or(e: std::io::Error) -> Printout {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Printout {
            stdout: String::new(),
            stderr: String::new(),
            code: 0,
        }
    } else {
        Printout {
            stdout: String::new(),
            stderr: format!("error: cannot write to standard output: {e}\n"),
            code: 1,
        }
    }
}
