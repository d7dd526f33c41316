//! The `relay` command: run, check and import scripts.

use crate::astro::EARTH_RADIUS_KM;
use crate::engine::{EngineError, EventKind, Solution, estimate, solve};
use crate::lang::check::{Origin, Program, ReportKind, check_text};
use crate::lang::diag::{Problem, render, source_file};
use crate::lang::syntax::Span;
use crate::optimize::sweep::{self, Vary};
use crate::report;
use clap::{Parser, Subcommand};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
        #[arg(long, value_enum)]
        vary: VaryArg,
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
    /// Join the CSV files of sweep shards into one (on stdout, or --out).
    Merge {
        /// The shards' CSV files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Convert the thesis tool's input files into a .relay script (printed on stdout).
    Import {
        /// The stations file (RelayStationsInput.txt format).
        stations: PathBuf,
        /// A mission file (MissionInputFile.txt, Mission00 or Mission01 format).
        mission: Option<PathBuf>,
    },
}

/// `--step`: a positive, finite number.
fn positive_step(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        Ok(_) => Err("the step must be a positive number such as 0.05".into()),
        Err(_) => Err(format!("`{s}` is not a number")),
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

/// What a sweep varies.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum VaryArg {
    /// Transfer arc angle (by shifting the departure).
    Arc,
    /// Time of flight.
    Tof,
    /// Both matched.
    Both,
}

/// What a run printed and how it ended.
pub struct Outcome {
    /// Text for stdout.
    pub stdout: String,
    /// Text for stderr.
    pub stderr: String,
    /// Exit code: 0 success, 1 diagnostics or a failed mission.
    pub code: i32,
}

fn stderr_style() -> (bool, usize) {
    let tty = std::io::stderr().is_terminal();
    let no_color = std::env::var_os("NO_COLOR").is_some();
    (tty && !no_color, 100)
}

fn read(path: &Path) -> Result<String, String> {
    crate::files::read_source(path).map_err(|e| format!("error: {e}\n"))
}

/// Where the engine error points in the script.
fn engine_problem(prog: &Program, e: &EngineError) -> Problem {
    let scn = &prog.scenario;
    let origin = |payload: &str, op: usize| -> Option<Origin> {
        let p = scn.payloads.iter().position(|x| x.name == payload)?;
        prog.op_origins.get(p)?.get(op.checked_sub(1)?).cloned()
    };
    let found = match e {
        EngineError::NotOnStation { payload, op, .. }
        | EngineError::TargetIsOrigin { payload, op, .. }
        | EngineError::NonPositiveTof { payload, op, .. }
        | EngineError::NegativeWait { payload, op, .. }
        | EngineError::Estimate { payload, op, .. }
        | EngineError::Transfer { payload, op, .. } => origin(payload, *op),
        _ => prog.op_origins.iter().flatten().next().cloned(),
    };
    let (src, span) = match found {
        Some(o) => (o.src, o.span),
        None => (source_file("mission", ""), Span::default()),
    };
    let help = match e {
        EngineError::NoConvergence { .. } => {
            "raise `set max_iterations`, loosen `set tolerance`, or move the crossing transfers apart in time"
        }
        EngineError::Transfer {
            source: crate::astro::AstroError::ShootingFailed { .. },
            ..
        } => {
            "under J2 the target may lie out of the payload's plane, which a 180 deg arc cannot reach: change the wait or shorten the tof so the arc is not a half revolution"
        }
        EngineError::Transfer { .. } => {
            "change this transfer's wait or time of flight (or its revs)"
        }
        _ => "change the plan so that every transfer is possible",
    };
    Problem::error(
        "relay::mission",
        &src,
        span,
        format!("the mission failed: {e}"),
        "this transfer",
    )
    .with_help(help)
}

/// Warnings after a solve: v_rel over the limit, arcs through the Earth, and stations
/// driven into the Earth or onto an escape orbit (each station once, at the first event
/// that did it).
fn warnings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let mut out = Vec::new();
    let scn = &prog.scenario;
    let mut station_warned = vec![false; scn.stations.len()];
    for ev in &sol.events {
        let Some(o) = prog.op_origins.get(ev.payload).and_then(|v| v.get(ev.op)) else {
            continue;
        };
        let (st, after) = (&scn.stations[ev.station].name, &ev.after);
        if station_warned[ev.station] {
            continue;
        }
        let what = if ev.kind == EventKind::Ejection {
            "throw"
        } else {
            "catch"
        };
        let p = if !(after.e < 1.0) {
            Problem::warning(
                "relay::station_escape",
                &o.src,
                o.span,
                format!(
                    "the {what} of {} drives station {st} onto an escape orbit (e = {:.4}): it leaves the Earth, so its ra is infinite",
                    scn.payloads[ev.payload].name, after.e
                ),
                "station escapes",
            )
            .with_help("the payload is too heavy or too fast for this station: lower its mass or bring the transfer closer to Hohmann")
        } else if after.rp_km < EARTH_RADIUS_KM {
            Problem::warning(
                "relay::station_below_surface",
                &o.src,
                o.span,
                format!(
                    "after the {what} of {}, station {st}'s orbit dips to rp = {:.1} km, below the Earth's surface",
                    scn.payloads[ev.payload].name, after.rp_km
                ),
                "station through the Earth",
            )
            .with_help("lighten the payload, raise the station, or change this transfer")
        } else {
            continue;
        };
        station_warned[ev.station] = true;
        out.push(p);
    }
    for ev in &sol.events {
        let Some(o) = prog.op_origins.get(ev.payload).and_then(|v| v.get(ev.op)) else {
            continue;
        };
        let name = &scn.payloads[ev.payload].name;
        if let Some(limit) = scn.settings.vrel_limit_km_s
            && ev.v_rel_km_s > limit
        {
            let what = if ev.kind == EventKind::Ejection {
                "throw"
            } else {
                "catch"
            };
            out.push(
                Problem::warning("relay::vrel_limit", &o.src, o.span, format!("the {what} of {name} at {} needs v_rel = {:.4} km/s, over the limit of {limit} km/s", scn.stations[ev.station].name, ev.v_rel_km_s), "too fast")
                    .with_help("bring the transfer closer to Hohmann (wait and tof `hohmann`) or raise the limit"),
            );
        }
        if let Some(r) = ev.arc_min_radius_km
            && r < EARTH_RADIUS_KM
        {
            out.push(
                Problem::warning(
                    "relay::below_surface",
                    &o.src,
                    o.span,
                    format!("the arc of {name} dips to r = {r:.1} km, below the Earth's surface"),
                    "through the Earth",
                )
                .with_help("lengthen the time of flight or change the departure time"),
            );
        }
    }
    out
}

/// One report of a solved program, with its `== title` line.
pub fn render_report(kind: ReportKind, prog: &Program, sol: &Solution) -> String {
    let scn = &prog.scenario;
    let (title, body) = match kind {
        ReportKind::Impact => ("impact", report::impact(scn, sol)),
        ReportKind::Stations => ("stations", report::stations(scn, sol)),
        ReportKind::Costs => ("costs", report::costs(sol)),
        ReportKind::Convergence => ("convergence", report::convergence(scn, sol)),
        ReportKind::Events => ("events", report::events(scn, sol)),
        ReportKind::Drift => (
            "drift",
            match crate::engine::drift::drift(scn) {
                Ok(rows) => report::drift(scn, &rows),
                Err(e) => format!("cannot compute the drift: {e}\n"),
            },
        ),
    };
    format!("== {title}\n{body}")
}

fn render_reports(prog: &Program, sol: &Solution) -> String {
    prog.reports
        .iter()
        .map(|r| render_report(*r, prog, sol))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Estimates and solves a checked program (its scenario becomes the resolved one);
/// returns the solution with its warnings, or the failure as a diagnostic.
pub fn solve_program(prog: &mut Program) -> Result<(Solution, Vec<Problem>), Problem> {
    let solved = estimate(&prog.scenario).and_then(|resolved| {
        prog.scenario = resolved;
        solve(&prog.scenario)
    });
    match solved {
        Ok(sol) => {
            let w = warnings(prog, &sol);
            Ok((sol, w))
        }
        Err(e) => Err(engine_problem(prog, &e)),
    }
}

/// How `run_script` runs.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Solve (false: check only).
    pub execute: bool,
    /// Print JSON instead of the reports.
    pub json: bool,
    /// Colour in diagnostics.
    pub color: bool,
    /// Width of diagnostics.
    pub width: usize,
    /// Write the solved (optimized) plan as a script here.
    pub out: Option<PathBuf>,
    /// Show a progress bar for long optimizations.
    pub progress: bool,
    /// Rerun recordings to make of the solution.
    pub rerun: Vec<RerunSink>,
    /// Write SVG figures of the solution into this folder.
    pub plot_dir: Option<PathBuf>,
}

/// Where a Rerun recording goes (also without the `rerun` feature, to report it).
#[derive(Debug, Clone)]
pub enum RerunSink {
    /// An .rrd file.
    File(PathBuf),
    /// A viewer started now.
    Spawn,
    /// A running viewer.
    Connect(String),
}

/// Sends the solution to the Rerun sinks.
pub fn record(sinks: &[RerunSink], prog: &Program, sol: &Solution) -> Result<(), String> {
    #[cfg(feature = "rerun")]
    {
        use crate::viz::recording::{Sink, log, open};
        for s in sinks {
            // Rerun writes its own file: into a scratch file, then placed by our rules.
            let (sink, place) = match s {
                RerunSink::File(p) => {
                    let scratch = crate::files::scratch_for(p);
                    (Sink::File(scratch.clone()), Some((scratch, p)))
                }
                RerunSink::Spawn => (Sink::Spawn, None),
                RerunSink::Connect(u) => (Sink::Connect(u.clone()), None),
            };
            let logged = open(&prog.scenario, &sink).and_then(|rec| {
                log(
                    &rec,
                    &prog.scenario,
                    sol,
                    &report::convergence(&prog.scenario, sol),
                )
            });
            if let Some((scratch, target)) = place {
                if let Err(e) = logged {
                    let _ = std::fs::remove_file(&scratch);
                    return Err(e);
                }
                crate::files::place(&scratch, target)
                    .map_err(|e| format!("cannot write `{}`: {e}", target.display()))?;
            } else {
                logged?;
            }
        }
        Ok(())
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = (prog, sol);
        if sinks.is_empty() {
            Ok(())
        } else {
            Err("this relay was built without the `rerun` feature".into())
        }
    }
}

fn fail(notes: &[Problem], o: &RunOptions) -> Outcome {
    Outcome {
        stdout: if o.json {
            json_text(&serde_json::json!({
                "status": "error",
                "diagnostics": crate::lang::diag::to_json(notes),
            }))
        } else {
            String::new()
        },
        stderr: render(notes, o.color, o.width),
        code: 1,
    }
}

/// A failure that is not about a place in the script (an output path, a viewer).
fn fail_plain(message: String, o: &RunOptions) -> Outcome {
    Outcome {
        stdout: if o.json {
            json_text(&serde_json::json!({
                "status": "error",
                "diagnostics": [{ "severity": "error", "code": "relay::output", "message": message }],
            }))
        } else {
            String::new()
        },
        stderr: format!("error: {message}\n"),
        code: 1,
    }
}

fn json_text(v: &serde_json::Value) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

/// Checks every output path of a run before any work: writable, not a folder, not an input.
fn check_outputs(o: &RunOptions, inputs: &[PathBuf]) -> Result<(), String> {
    if let Some(out) = &o.out {
        crate::files::check_output(out, inputs)?;
    }
    for sink in &o.rerun {
        if let RerunSink::File(p) = sink {
            crate::files::check_output(p, inputs)?;
        }
    }
    if let Some(dir) = &o.plot_dir {
        crate::files::check_output_dir(dir, &["trajectory.svg", "vrel.svg"], inputs)?;
        for i in inputs {
            if crate::files::identity(i).parent() == Some(crate::files::identity(dir).as_path())
                && i.extension().is_some_and(|e| e == "svg")
            {
                return Err(format!(
                    "refusing to write figures into `{}`: it holds `{}`, an input of this run",
                    dir.display(),
                    i.display()
                ));
            }
        }
    }
    Ok(())
}

/// A progress bar on stderr that appears once a search has run for a second.
fn progress_bar(budget: usize) -> Box<dyn FnMut(usize, f64) + Send> {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(budget as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} evaluations, best {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let mut shown = false;
    Box::new(move |done, best| {
        if !shown && start.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_position(done as u64);
        bar.set_message(format!("{best:.5e}"));
        if done >= budget {
            bar.finish_and_clear();
        }
    })
}

/// What an optimization did, for the reports and the JSON.
struct Optimized {
    outcome: crate::optimize::Outcome,
    objective: crate::optimize::Objective,
    elapsed_s: f64,
}

fn optimization_report(o: &Optimized, prog: &Program, sol: &Solution) -> String {
    let r = &o.outcome;
    let change = 100.0 * (r.cost_after / r.cost_before - 1.0);
    let limit = prog
        .scenario
        .settings
        .vrel_limit_km_s
        .map_or(String::new(), |l| format!(" (limit {l} km/s)"));
    format!(
        "== optimization\nobjective    {}\nmethod       {}\nseed         {}\nevaluations  {}\nbefore       {:.5e}\nafter        {:.5e} ({change:+.1} %)\nmax v_rel    {:.4} km/s{limit}\nelapsed      {:.3} s\n\n== optimized plan\n{}\n{}",
        o.objective.name(),
        r.method.name(),
        r.seed,
        r.evaluations,
        r.cost_before,
        r.cost_after,
        sol.max_v_rel_km_s(),
        o.elapsed_s,
        plan_lines(&prog.scenario),
        render_report(ReportKind::Stations, prog, sol),
    )
}

/// The `eject` lines of a resolved scenario.
fn plan_lines(scn: &crate::engine::Scenario) -> String {
    crate::lang::write::to_relay(scn)
        .lines()
        .filter(|l| l.starts_with("eject"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Checks (and with `execute`, optimizes and solves) a script; for tests and the binary.
pub fn run_script(name: &str, text: &str, path: Option<&Path>, o: &RunOptions) -> Outcome {
    let (mut prog, mut notes) = match check_text(name, text, path) {
        Ok(v) => v,
        Err(problems) => return fail(&problems, o),
    };
    if !o.execute {
        let scn = &prog.scenario;
        let ops: usize = scn.payloads.iter().map(|p| p.ops.len()).sum();
        let msg = format!(
            "ok: {} stations, {} payloads, {} operations\n",
            scn.stations.len(),
            scn.payloads.len(),
            ops
        );
        return Outcome {
            stdout: msg,
            stderr: render(&notes, o.color, o.width),
            code: 0,
        };
    }
    let mut inputs = prog.inputs.clone();
    inputs.extend(path.map(Path::to_path_buf));
    if let Err(e) = check_outputs(o, &inputs) {
        return fail_plain(e, o);
    }
    let wants_solution = o.out.is_some() || !o.rerun.is_empty() || o.plot_dir.is_some();
    if !prog.simulate && !wants_solution && prog.reports.is_empty() && prog.optimize.is_none() {
        let msg = "nothing to do: the script has no `simulate` (checked only)";
        return Outcome {
            stdout: if o.json {
                json_text(&serde_json::json!({
                    "status": "checked",
                    "message": msg,
                    "diagnostics": crate::lang::diag::to_json(&notes),
                }))
            } else {
                format!("{msg}\n")
            },
            stderr: render(&notes, o.color, o.width),
            code: 0,
        };
    }
    let mut optimized = None;
    if let Some((spec, origin)) = prog.optimize.clone() {
        let estimated = match estimate(&prog.scenario) {
            Ok(s) => s,
            Err(e) => return fail(&[engine_problem(&prog, &e)], o),
        };
        let budget = spec
            .evaluations
            .unwrap_or(if spec.method == crate::optimize::Method::Ga {
                625
            } else {
                3000
            });
        let progress = o.progress.then(|| progress_bar(budget));
        let start = Instant::now();
        match crate::optimize::optimize(&estimated, &spec, progress) {
            Ok((outcome, best)) => {
                prog.scenario = best;
                optimized = Some(Optimized {
                    outcome,
                    objective: spec.objective,
                    elapsed_s: start.elapsed().as_secs_f64(),
                });
            }
            Err(e) => {
                let p = Problem::error(
                    "relay::optimize",
                    &origin.src,
                    origin.span,
                    format!("cannot optimize: {e}"),
                    "this optimization",
                )
                .with_help(
                    "widen `margin` or `tof_range`, raise `limit vrel`, or free other payloads",
                );
                return fail(&[p], o);
            }
        }
    }
    let (sol, w) = match solve_program(&mut prog) {
        Ok(v) => v,
        Err(p) => {
            notes.push(p);
            return fail(&notes, o);
        }
    };
    notes.extend(w);
    if let Err(e) = record(&o.rerun, &prog, &sol) {
        return fail_plain(format!("rerun: {e}"), o);
    }
    if let Some(dir) = &o.plot_dir {
        match crate::viz::plot::write_all(&prog.scenario, &sol, dir) {
            Ok(files) => {
                let list: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
                return Outcome {
                    stdout: format!(
                        "wrote {}\n{}",
                        list.join(", "),
                        if prog.scenario.stations.len() > crate::viz::plot::MAX_STATION_FIGURES {
                            format!(
                                "note: per-station figures for the first {} of {} stations; the trajectory and v_rel figures show them all\n",
                                crate::viz::plot::MAX_STATION_FIGURES,
                                prog.scenario.stations.len()
                            )
                        } else {
                            String::new()
                        }
                    ),
                    stderr: render(&notes, o.color, o.width),
                    code: 0,
                };
            }
            Err(e) => return fail_plain(format!("plot: {e}"), o),
        }
    }
    if let Some(out) = &o.out {
        let mut script = String::from("# The plan relay solved");
        if let Some(opt) = &optimized {
            script.push_str(&format!(
                ", optimized for {} ({} seed {}, {} evaluations): {:.6e} -> {:.6e}",
                opt.objective.name(),
                opt.outcome.method.name(),
                opt.outcome.seed,
                opt.outcome.evaluations,
                opt.outcome.cost_before,
                opt.outcome.cost_after
            ));
        }
        script.push_str(".\n");
        script.push_str(&crate::lang::write::to_relay(&prog.scenario));
        script.push_str("\nsimulate\nreport costs, stations\n");
        if let Err(e) = crate::files::write_whole(out, &script) {
            return fail_plain(format!("cannot write `{}`: {e}", out.display()), o);
        }
    }
    let stdout = if o.json {
        let mut j = report::json(&prog.scenario, &sol);
        j["status"] = "ok".into();
        let wants_drift = prog.reports.contains(&ReportKind::Drift)
            || prog.scenario.settings.gravity == crate::engine::scenario::GravityModel::J2;
        if wants_drift && let Ok(rows) = crate::engine::drift::drift(&prog.scenario) {
            j["drift"] = report::drift_json(&prog.scenario, &rows);
        }
        j["diagnostics"] = crate::lang::diag::to_json(&notes);
        if let Some(opt) = &optimized {
            j["optimization"] = serde_json::json!({
                "objective": opt.objective.name(),
                "method": opt.outcome.method.name(),
                "seed": opt.outcome.seed,
                "evaluations": opt.outcome.evaluations,
                "cost_before": opt.outcome.cost_before,
                "cost_after": opt.outcome.cost_after,
                "elapsed_s": opt.elapsed_s,
            });
        }
        json_text(&j)
    } else {
        let mut parts = Vec::new();
        if let Some(opt) = &optimized {
            parts.push(optimization_report(opt, &prog, &sol));
        }
        if prog.reports.is_empty() && optimized.is_none() {
            parts.push(report::costs(&sol));
        } else if !prog.reports.is_empty() {
            parts.push(render_reports(&prog, &sol));
        }
        parts.join("\n")
    };
    Outcome {
        stdout,
        stderr: render(&notes, o.color, o.width),
        code: 0,
    }
}

fn run_file(file: &Path, o: &RunOptions) -> Outcome {
    match read(file) {
        Ok(text) => run_script(&file.display().to_string(), &text, Some(file), o),
        Err(e) => Outcome {
            stdout: String::new(),
            stderr: e,
            code: 1,
        },
    }
}

/// A sweep as the command line gives it.
struct SweepArgs<'a> {
    file: &'a Path,
    op: &'a str,
    vary: Vary,
    range: (f64, f64, f64),
    csv: Option<&'a Path>,
    svg: Option<&'a Path>,
    shard: Option<(usize, usize)>,
}

/// Values solved at a time: enough to keep both cores busy, few enough to stay small.
const SWEEP_CHUNK: usize = 4096;

/// Most rows an SVG plot of a sweep draws (it holds them in memory).
const SWEEP_SVG_MAX_ROWS: usize = 100_000;

/// Runs a sweep, streaming its rows to `stdout` (or to `--csv`, then only a summary).
fn run_sweep(
    a: &SweepArgs<'_>,
    stdout: &mut dyn std::io::Write,
    color: bool,
    width: usize,
) -> Outcome {
    let err = |m: String| Outcome {
        stdout: String::new(),
        stderr: format!("error: {m}\n"),
        code: 1,
    };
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
    let (prog, _) = match check_text(&file.display().to_string(), &text, Some(file)) {
        Ok(v) => v,
        Err(p) => {
            return Outcome {
                stdout: String::new(),
                stderr: render(&p, color, width),
                code: 1,
            };
        }
    };
    let mut inputs = prog.inputs.clone();
    inputs.push(file.to_path_buf());
    for out in [a.csv, a.svg].into_iter().flatten() {
        if let Err(e) = crate::files::check_output(out, &inputs) {
            return err(e);
        }
    }
    let (from, to, step) = a.range;
    let op = a.op;
    let scn = &prog.scenario;
    let (name, n) = match op.split_once(':') {
        Some((p, n)) => match n.parse::<usize>() {
            Ok(n) if n >= 1 => (p, n),
            Ok(_) => return err(format!("--op {op}: the operation number counts from 1")),
            Err(_) => {
                return err(format!(
                    "--op {op}: `{n}` is not an operation number (1, 2, ... up to the payload's count)"
                ));
            }
        },
        None => (op, 1),
    };
    let Some(p) = scn.payloads.iter().position(|x| x.name == name) else {
        let names: Vec<&str> = scn.payloads.iter().map(|x| x.name.as_str()).collect();
        return err(format!(
            "no payload `{name}` in {} (payloads: {})",
            file.display(),
            names.join(", ")
        ));
    };
    let count = scn.payloads[p].ops.len();
    if n > count {
        return err(format!(
            "--op {op}: payload {name} has {count} operation{}, so N is at most {count}",
            if count == 1 { "" } else { "s" }
        ));
    }
    let range = match sweep::value_range(from, to, step, a.shard.unwrap_or((1, 1))) {
        Ok(v) => v,
        Err(e) => return err(e),
    };
    let estimated = match estimate(scn) {
        Ok(s) => s,
        Err(e) => return err(e.to_string()),
    };
    let sweeper = match sweep::Sweeper::new(&estimated, p, n - 1, a.vary) {
        Ok(s) => s,
        Err(e) => return err(e.to_string()),
    };
    let mut csv = match a.csv {
        Some(path) => match crate::files::OutputFile::create(path) {
            Ok(mut f) => {
                let id = sweep::identity(&file.display().to_string(), &text, op, a.vary, &range);
                let head = format!(
                    "{}\n{}\n",
                    sweep::identity_line(&id, range.shard),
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
    let mut values = range.iter().peekable();
    while values.peek().is_some() {
        let chunk: Vec<(usize, f64)> = values.by_ref().take(SWEEP_CHUNK).collect();
        let rows = match sweeper.rows(&chunk) {
            Ok(r) => r,
            Err(e) => return err(e.to_string()),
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
        let what = match a.vary {
            Vary::Arc => "Transfer arc",
            Vary::Tof => "Time of flight",
            Vary::Both => "Arc and time of flight",
        };
        let title = format!("{what} of {op} as a fraction of its planned value");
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
    Outcome {
        stdout: String::new(),
        stderr: String::new(),
        code: 0,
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
    let outcome = match cli.command.unwrap_or(Command::Repl) {
        Command::Repl => return crate::repl::line::run(),
        Command::Run {
            file,
            json,
            out,
            rrd,
            spawn,
            connect,
        } => {
            let progress = std::io::stderr().is_terminal();
            let mut rerun: Vec<RerunSink> = rrd.into_iter().map(RerunSink::File).collect();
            if spawn {
                rerun.push(RerunSink::Spawn);
            }
            rerun.extend(connect.map(RerunSink::Connect));
            run_file(
                &file,
                &RunOptions {
                    execute: true,
                    json,
                    color,
                    width,
                    out,
                    progress,
                    rerun,
                    plot_dir: None,
                },
            )
        }
        Command::Plot { file, out } => run_file(
            &file,
            &RunOptions {
                execute: true,
                color,
                width,
                plot_dir: Some(out),
                ..RunOptions::default()
            },
        ),
        Command::Check { file } => run_file(
            &file,
            &RunOptions {
                color,
                width,
                ..RunOptions::default()
            },
        ),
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
            let vary = match vary {
                VaryArg::Arc => Vary::Arc,
                VaryArg::Tof => Vary::Tof,
                VaryArg::Both => Vary::Both,
            };
            let args = SweepArgs {
                file: &file,
                op: &op,
                vary,
                range: (from, to, step),
                csv: csv.as_deref(),
                svg: svg.as_deref(),
                shard,
            };
            run_sweep(&args, &mut std::io::stdout().lock(), color, width)
        }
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
