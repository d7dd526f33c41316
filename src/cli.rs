//! The `relay` command: clap's arguments turned into driver calls (run, plot, check,
//! sweep), and the commands of their own (merge, fmt, import, lsp, repl); prints through
//! `emit`, where a closed pipe is a quiet end.

use crate::driver::present::{self, Outcome, Style};
use crate::driver::{self, RerunSink, RunOptions, Source, SweepSpec};
use crate::lang::keyword::Keyword;
use crate::optimize::sweep::{self, Vary};
use crate::report;
use clap::{Parser, Subcommand};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Design networks of orbital relay stations.
#[derive(Parser, Debug)]
#[command(name = "relay", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Explore a network interactively (also what `relay` alone does).
    Repl,
    /// Check and run a script: simulate it and print the reports it asks for.
    Run {
        /// The .relay script.
        file: PathBuf,
        /// Print the solution as one JSON object instead of the reports.
        #[arg(long)]
        json: bool,
        /// Print every row of long tables (they are clipped to the first and last rows).
        #[arg(long)]
        full: bool,
        /// Write the solved plan (the optimized one, with `optimize`) as a script.
        #[arg(long, value_name = "OPT.relay")]
        out: Option<PathBuf>,
        /// Write a Rerun recording of the solution.
        #[arg(long, value_name = "PATH")]
        rrd: Option<PathBuf>,
        /// Start a Rerun viewer (the `rerun` executable on PATH) and stream to it.
        #[arg(long)]
        spawn: bool,
        /// Stream to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
        #[arg(long, value_name = "URL")]
        connect: Option<String>,
        /// Write CCSDS OEM 2.0 ephemerides into this folder, one file per station and payload.
        #[arg(long, value_name = "DIR", group = "export")]
        oem: Option<PathBuf>,
        /// Write a CZML document for CesiumJS.
        #[arg(long, value_name = "PATH", group = "export")]
        czml: Option<PathBuf>,
        /// The step between samples of the OEM and CZML, s (default 60; needs --oem or --czml).
        #[arg(long, value_name = "SECONDS", value_parser = sample_step, requires = "export")]
        sample_step: Option<f64>,
    },
    /// Solve a script and write its figures as SVG: trajectories, per-station stairs, v_rel.
    Plot {
        /// The .relay script.
        file: PathBuf,
        /// Folder for the SVG files.
        #[arg(long, default_value = "plots")]
        out: PathBuf,
    },
    /// Check a script without running it.
    Check {
        /// The .relay script.
        file: PathBuf,
    },
    /// Sensitivity sweep of one operation (thesis 4.1.5): arc angle, tof, or both.
    Sweep {
        /// The .relay script (its plan, estimated, is the baseline).
        file: PathBuf,
        /// The operation: PAYLOAD or PAYLOAD:N (N from 1).
        #[arg(long)]
        op: String,
        /// What to vary, as a fraction of its planned value.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(Vary::words()))]
        vary: String,
        /// First fraction.
        #[arg(long, default_value_t = 0.5)]
        from: f64,
        /// Last fraction.
        #[arg(long, default_value_t = 1.5)]
        to: f64,
        /// Step between fractions (positive).
        #[arg(long, default_value_t = 0.05, value_parser = positive_step)]
        step: f64,
        /// Also write the rows as CSV.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Run only slice K of N (K from 1), e.g. from a Slurm array or an indexed job.
        #[arg(long, value_name = "K/N", value_parser = parse_shard)]
        shard: Option<(usize, usize)>,
        /// Also plot the sweep as SVG.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Run the mission tests under the paths: every `expect`, and each script's result
    /// against its snapshot (NAME.golden.json beside it).
    Test {
        /// Files or folders (default: the current folder).
        paths: Vec<PathBuf>,
        /// Write the snapshots from this run (whole; prints which changed).
        #[arg(long)]
        bless: bool,
        /// Relative tolerance of the snapshots' numbers (default 1e-9; a script's own
        /// `set golden` wins).
        #[arg(long, value_parser = tolerance)]
        rtol: Option<f64>,
        /// Absolute tolerance, in each quantity's own units (default 0).
        #[arg(long, value_parser = tolerance)]
        atol: Option<f64>,
        /// Only the scripts whose path contains TEXT.
        #[arg(long, value_name = "TEXT")]
        filter: Option<String>,
        /// Also write the results as JUnit XML, for CI.
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
        /// Scripts run at once (default: one per core).
        #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
        jobs: Option<u16>,
    },
    /// Join the CSV files of sweep shards into one (on stdout, or --out).
    Merge {
        /// The shards' CSV files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A language server on stdio (diagnostics, hover, completion, definition, formatting).
    Lsp,
    /// Format .relay files in place in the canonical layout (`-` formats stdin to stdout).
    Fmt {
        /// The files (or `-`).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Change nothing: print a diff and exit 1 if any file would change.
        #[arg(long)]
        check: bool,
    },
    /// Convert the thesis tool's input files into a .relay script (printed on stdout).
    Import {
        /// The stations file (RelayStationsInput.txt format).
        stations: PathBuf,
        /// A mission file (MissionInputFile.txt, Mission00 or Mission01 format).
        mission: Option<PathBuf>,
    },
}

/// `--rtol`, `--atol`: a finite number, zero or more.
fn tolerance(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v >= 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!(
            "`{s}` is not a tolerance: write a number of zero or more, such as 1e-9"
        )),
    }
}

/// `--step`: a positive, finite number.
fn positive_step(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        Ok(_) => Err("the step must be a positive number such as 0.05".into()),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// `--sample-step`: a finite number of seconds, at least a millisecond.
fn sample_step(s: &str) -> Result<f64, String> {
    let min = crate::export::MIN_STEP_S;
    match s.parse::<f64>() {
        Ok(v) if v >= min && v.is_finite() => Ok(v),
        Ok(_) => Err(format!(
            "the sample step is in seconds, at least {min}, such as 60"
        )),
        Err(_) => Err(format!("`{s}` is not a number of seconds")),
    }
}

/// `--shard K/N`: 1 <= K <= N.
fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard takes K/N such as 2/8, not `{s}`"))?;
    let num = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("--shard takes K/N with whole numbers, such as 2/8, not `{s}`"))
    };
    let (k, n) = (num(k)?, num(n)?);
    if k == 0 || k > n {
        return Err(format!("--shard {k}/{n}: K counts from 1 and is at most N"));
    }
    Ok((k, n))
}

fn stderr_style() -> (bool, usize) {
    let tty = std::io::stderr().is_terminal();
    let no_color = std::env::var_os("NO_COLOR").is_some();
    (tty && !no_color, 100)
}

fn read(path: &Path) -> Result<String, String> {
    crate::files::read_source(path).map_err(|e| format!("error: {e}\n"))
}

/// What `relay run`, `plot` and `check` do with a script: check it, or run it with `o`.
enum Action<'a> {
    Check,
    Run(&'a RunOptions),
}

fn run_file(file: &Path, action: Action<'_>, style: Style) -> Outcome {
    let text = match read(file) {
        Ok(text) => text,
        Err(e) => {
            return Outcome {
                stdout: String::new(),
                stderr: e,
                code: 1,
            };
        }
    };
    let name = file.display().to_string();
    let src = Source {
        path: Some(file),
        ..Source::text(&name, &text)
    };
    match action {
        Action::Check => present::checked(&driver::check(&src), style),
        Action::Run(o) => present::outcome(&driver::run(&src, o), style),
    }
}

/// A sweep as the command line gives it.
struct SweepArgs<'a> {
    file: &'a Path,
    spec: SweepSpec,
    csv: Option<&'a Path>,
    svg: Option<&'a Path>,
}

/// Values solved at a time: enough to keep both cores busy, few enough to stay small.
const SWEEP_CHUNK: usize = 4096;

/// Most rows an SVG plot of a sweep draws (it holds them in memory).
const SWEEP_SVG_MAX_ROWS: usize = 100_000;

/// Runs a sweep, streaming its rows to `stdout` (or to `--csv`, then only a summary).
fn run_sweep(a: &SweepArgs<'_>, stdout: &mut dyn std::io::Write, style: Style) -> Outcome {
    let err = |m: String| present::failed(&driver::Failure::Plain(m), Style::default());
    let file = a.file;
    let text = match read(file) {
        Ok(t) => t,
        Err(e) => {
            return Outcome {
                stdout: String::new(),
                stderr: e,
                code: 1,
            };
        }
    };
    let name = file.display().to_string();
    let src = Source {
        path: Some(file),
        ..Source::text(&name, &text)
    };
    let sw = match driver::sweep(&src, &a.spec) {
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
            return Outcome {
                stdout: String::new(),
                stderr: format!(
                    "note: the plot shows the first {} of {rows_done} rows\n",
                    kept.len()
                ),
                code: 0,
            };
        }
    }
    Outcome::default()
}

/// `relay test`: the report on stdout, JUnit XML on request; exit 1 if any script failed
/// or there was nothing to test.
fn run_tests(paths: &[PathBuf], o: &driver::TestOptions, junit: Option<&Path>) -> Outcome {
    let err = |m: String| present::failed(&driver::Failure::Plain(m), Style::default());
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
        let scripts: Vec<PathBuf> = results.iter().map(|r| r.path.clone()).collect();
        let written = crate::files::check_output(path, &scripts).and_then(|()| {
            crate::files::write_whole(path, &driver::test_report::junit(&results))
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
        });
        if let Err(e) = written {
            return err(e);
        }
    }
    let failed = results.iter().any(|r| r.verdict == driver::Verdict::Failed);
    Outcome {
        stdout: driver::test_report::text(&results),
        stderr: String::new(),
        code: i32::from(failed),
    }
}

/// `relay fmt`: formats each file (in place, whole), or checks that it is formatted.
fn run_fmt(files: &[PathBuf], check: bool) -> Outcome {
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
    Outcome {
        stdout,
        stderr,
        code,
    }
}

/// A write to stdout that failed: a closed pipe ends quietly, anything else is an error.
fn closed_or(e: std::io::Error) -> Outcome {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Outcome {
            stdout: String::new(),
            stderr: String::new(),
            code: 0,
        }
    } else {
        Outcome {
            stdout: String::new(),
            stderr: format!("error: cannot write to standard output: {e}\n"),
            code: 1,
        }
    }
}

/// Prints an outcome; a closed stdout or stderr is a quiet end, never a panic.
pub fn emit(o: &Outcome) -> i32 {
    use std::io::Write;
    let out = std::io::stdout().lock().write_all(o.stdout.as_bytes());
    let out = out.and_then(|()| std::io::stdout().lock().flush());
    // A closed stderr cannot be reported anywhere: ignore it.
    let _ = std::io::stderr().lock().write_all(o.stderr.as_bytes());
    match out {
        Ok(()) => o.code,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => o.code,
        Err(_) => 1.max(o.code),
    }
}

/// Runs the command line; returns the exit code.
pub fn main_with(cli: Cli) -> i32 {
    let (color, width) = stderr_style();
    let style = Style {
        color,
        width,
        ..Style::default()
    };
    let outcome = match cli.command.unwrap_or(Command::Repl) {
        Command::Repl => return crate::repl::line::run(),
        Command::Lsp => return crate::lsp::run(),
        Command::Run {
            file,
            json,
            full,
            out,
            rrd,
            spawn,
            connect,
            oem,
            czml,
            sample_step,
        } => {
            let progress = std::io::stderr().is_terminal();
            let mut rerun: Vec<RerunSink> = rrd.into_iter().map(RerunSink::File).collect();
            if spawn {
                rerun.push(RerunSink::Spawn);
            }
            rerun.extend(connect.map(RerunSink::Connect));
            let o = RunOptions {
                out,
                progress,
                rerun,
                plot_dir: None,
                oem_dir: oem,
                czml,
                sample_step_s: sample_step.unwrap_or(0.0),
            };
            run_file(
                &file,
                Action::Run(&o),
                Style {
                    json,
                    full,
                    ..style
                },
            )
        }
        Command::Plot { file, out } => {
            let o = RunOptions {
                plot_dir: Some(out),
                ..RunOptions::default()
            };
            run_file(&file, Action::Run(&o), style)
        }
        Command::Check { file } => run_file(&file, Action::Check, style),
        Command::Sweep {
            file,
            op,
            vary,
            from,
            to,
            step,
            csv,
            shard,
            svg,
        } => {
            let Some(vary) = Vary::parse(&vary) else {
                return emit(&present::failed(
                    &driver::Failure::Plain(format!(
                        "--vary is one of {}",
                        Vary::words().join(", ")
                    )),
                    style,
                ));
            };
            let args = SweepArgs {
                file: &file,
                spec: SweepSpec {
                    op,
                    vary,
                    from,
                    to,
                    step,
                    shard: shard.unwrap_or((1, 1)),
                },
                csv: csv.as_deref(),
                svg: svg.as_deref(),
            };
            run_sweep(&args, &mut std::io::stdout().lock(), style)
        }
        Command::Test {
            paths,
            bless,
            rtol,
            atol,
            filter,
            junit,
            jobs,
        } => run_tests(
            &paths,
            &driver::TestOptions {
                rtol,
                atol,
                bless,
                filter,
                jobs: jobs.map_or(0, usize::from),
            },
            junit.as_deref(),
        ),
        Command::Merge { files, out } => {
            if let Some(o) = &out
                && let Err(e) = crate::files::check_output(o, &files)
            {
                return emit(&Outcome {
                    stdout: String::new(),
                    stderr: format!("error: {e}\n"),
                    code: 1,
                });
            }
            let texts: Result<Vec<(String, String)>, String> = files
                .iter()
                .map(|f| {
                    crate::files::read_text(f, crate::files::MAX_CSV_BYTES)
                        .map(|t| (f.display().to_string(), t))
                        .map_err(|e| format!("error: {e}\n"))
                })
                .collect();
            match texts.and_then(|t| sweep::merge(&t).map_err(|e| format!("error: {e}\n"))) {
                Ok(csv) => match out {
                    Some(o) => match crate::files::write_whole(&o, &csv) {
                        Ok(()) => Outcome {
                            stdout: String::new(),
                            stderr: String::new(),
                            code: 0,
                        },
                        Err(e) => Outcome {
                            stdout: String::new(),
                            stderr: format!("error: cannot write `{}`: {e}\n", o.display()),
                            code: 1,
                        },
                    },
                    None => Outcome {
                        stdout: csv,
                        stderr: String::new(),
                        code: 0,
                    },
                },
                Err(e) => Outcome {
                    stdout: String::new(),
                    stderr: e,
                    code: 1,
                },
            }
        }
        Command::Fmt { files, check } => run_fmt(&files, check),
        Command::Import { stations, mission } => {
            let st = read(&stations);
            let mi = mission.as_deref().map(read).transpose();
            let (sn, mn) = (
                stations.display().to_string(),
                mission.as_ref().map(|m| m.display().to_string()),
            );
            match (st, mi) {
                (Ok(st), Ok(mi)) => {
                    let mission_file = mn.as_deref().zip(mi.as_deref());
                    match crate::legacy::import((&sn, &st), mission_file) {
                        Ok(script) => Outcome {
                            stdout: script,
                            stderr: String::new(),
                            code: 0,
                        },
                        Err(problems) => Outcome {
                            stdout: String::new(),
                            stderr: problems.iter().map(|p| format!("error: {p}\n")).collect(),
                            code: 1,
                        },
                    }
                }
                (Err(e), _) | (_, Err(e)) => Outcome {
                    stdout: String::new(),
                    stderr: e,
                    code: 1,
                },
            }
        }
    };
    emit(&outcome)
}
