//! The `relay` command: clap's arguments turned into driver calls (run, plot, check,
//! sweep), and the commands of their own (merge, fmt, import, lsp, repl); prints through
//! `emit`, where a closed pipe is a quiet end.

use crate::driver::present::{self, Printout, Style};
use crate::driver::{self, RerunSink, RunOptions, SampleOptions, SweepSpec};
use crate::lang::keyword::Keyword;
use crate::optimize::sweep::{self, Vary};
use clap::{Parser, Subcommand};

mod commands;
use commands::{Action, SweepArgs, read, run_file, run_fmt, run_sweep, run_tests};
use std::io::IsTerminal;
use std::path::PathBuf;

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
    // `--oem` and `--czml` together share one `--sample-step`.
    #[command(group = clap::ArgGroup::new("export").multiple(true))]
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
        /// Fly the mission this many times with sampled throw errors (a Monte Carlo of the
        /// script's `dispersion`).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        samples: Option<u64>,
        /// The Monte Carlo's seed: the same seed, the same samples, on any number of threads.
        #[arg(long, value_name = "S", default_value_t = 1, requires = "samples")]
        seed: u64,
        /// Fly only samples K, K+N, K+2N, ... of the Monte Carlo (K from 1).
        #[arg(long, value_name = "K/N", value_parser = parse_shard, requires = "samples")]
        shard: Option<(usize, usize)>,
        /// Write every sample's every catch as one row of a table (.parquet or .csv).
        #[arg(long, value_name = "FILE", requires = "samples")]
        samples_out: Option<PathBuf>,
    },
    /// Solve a script and write its figures as SVG: trajectories, per-station stairs, v_rel.
    Plot {
        /// The .relay script.
        file: PathBuf,
        /// Folder for the SVG files.
        #[arg(long, default_value = "plots")]
        out: PathBuf,
        /// Also fly a Monte Carlo of the `dispersion` with this many samples, for the
        /// histograms of the misses.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        samples: Option<u64>,
        /// The Monte Carlo's seed.
        #[arg(long, value_name = "S", default_value_t = 1, requires = "samples")]
        seed: u64,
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
    /// against its snapshot (NAME.snapshot.json beside it).
    Test {
        /// Files or folders (default: the current folder).
        paths: Vec<PathBuf>,
        /// Write the snapshots from this run (whole; prints which changed).
        #[arg(long)]
        bless: bool,
        /// Relative tolerance of the snapshots' numbers (default 1e-9; a script's own
        /// `set snapshot` wins).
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
    /// Join the CSV files of sweep shards, or the JSON of Monte Carlo shards, into one
    /// (on stdout, or --out).
    Merge {
        /// The shards' CSV files (`relay sweep --shard --csv`) or JSON files (`relay run
        /// --json --samples N --shard K/N`).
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

/// Prints an outcome; a closed stdout or stderr is a quiet end, never a panic.
pub fn emit(o: &Printout) -> i32 {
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
            samples,
            seed,
            shard,
            samples_out,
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
                samples: samples.map(|n| SampleOptions {
                    samples: n as usize,
                    seed,
                    shard,
                }),
                samples_out,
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
        Command::Plot {
            file,
            out,
            samples,
            seed,
        } => {
            let o = RunOptions {
                plot_dir: Some(out),
                progress: std::io::stderr().is_terminal(),
                samples: samples.map(|n| SampleOptions {
                    samples: n as usize,
                    seed,
                    shard: None,
                }),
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
                return emit(&Printout {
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
            let is_json = |f: &PathBuf| f.extension().is_some_and(|e| e == "json");
            let (json, csv) = (
                files.iter().filter(|f| is_json(f)).count(),
                files.iter().filter(|f| !is_json(f)).count(),
            );
            if json > 0 && csv > 0 {
                // One kind of shard a merge: name the odd one out.
                let odd = files
                    .iter()
                    .find(|f| is_json(f) != is_json(&files[0]))
                    .map_or(String::new(), |f| f.display().to_string());
                return emit(&Printout {
                    stdout: String::new(),
                    stderr: format!(
                        "error: `{odd}` is not a shard of the kind of `{}`: merge Monte Carlo shards (`.json`, from `relay run --json --samples N --shard K/N`) or sweep shards (`.csv`, from `relay sweep --csv`), not both at once\n",
                        files[0].display()
                    ),
                    code: 2,
                });
            }
            let joined = texts.and_then(|t| {
                if json > 0 {
                    driver::merge_monte_carlo(&t).map(|v| {
                        format!("{}\n", serde_json::to_string_pretty(&v).unwrap_or_default())
                    })
                } else {
                    sweep::merge(&t).map(|csv| csv.to_string())
                }
                .map_err(|e| format!("error: {e}\n"))
            });
            match joined {
                Ok(csv) => match out {
                    Some(o) => match crate::files::write_whole(&o, &csv) {
                        Ok(()) => Printout {
                            stdout: String::new(),
                            stderr: String::new(),
                            code: 0,
                        },
                        Err(e) => Printout {
                            stdout: String::new(),
                            stderr: format!("error: cannot write `{}`: {e}\n", o.display()),
                            code: 1,
                        },
                    },
                    None => Printout {
                        stdout: csv,
                        stderr: String::new(),
                        code: 0,
                    },
                },
                Err(e) => Printout {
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
                        Ok(script) => Printout {
                            stdout: script,
                            stderr: String::new(),
                            code: 0,
                        },
                        Err(problems) => Printout {
                            stdout: String::new(),
                            stderr: problems.iter().map(|p| format!("error: {p}\n")).collect(),
                            code: 1,
                        },
                    }
                }
                (Err(e), _) | (_, Err(e)) => Printout {
                    stdout: String::new(),
                    stderr: e,
                    code: 1,
                },
            }
        }
    };
    emit(&outcome)
}
