//! The driver: one path from text to a checked program, to a solved or optimized result,
//! to its outputs (reports, JSON, scripts, figures, recordings). The command line and the
//! REPL are front ends over it; neither knows the other.

use crate::engine::{EngineError, Solution, estimate, solve};
use crate::json::{self, RunJson};
use crate::lang::check::{Origin, Program, ReportKind};
use crate::lang::code::Code;
use crate::lang::diag::{Problem, render};
use crate::report;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod outputs;
mod warnings;

pub use outputs::record;
use outputs::{check_outputs, write_front};
pub(crate) use warnings::{engine_problem, warnings};

/// What a run printed and how it ended.
pub struct Outcome {
    /// Text for stdout.
    pub stdout: String,
    /// Text for stderr.
    pub stderr: String,
    /// Exit code: 0 success, 1 diagnostics or a failed mission.
    pub code: i32,
}

/// One report of a solved program, with its `== title` line; long tables are clipped
/// unless `full`.
pub fn render_report(kind: ReportKind, prog: &Program, sol: &Solution, full: bool) -> String {
    let scn = &prog.scenario;
    let (title, body) = match kind {
        ReportKind::Impact => ("impact", report::impact(scn, sol, full)),
        ReportKind::Stations => ("stations", report::stations(scn, sol)),
        ReportKind::Costs => ("costs", report::costs(sol)),
        ReportKind::Convergence => ("convergence", report::convergence(scn, sol, full)),
        ReportKind::Events => ("events", report::events(scn, sol, full)),
        ReportKind::Drift => (
            "drift",
            if prog.campaign.is_some() {
                "the drift is computed for single missions, not for campaigns\n".into()
            } else {
                match crate::engine::drift::drift(scn) {
                    Ok(rows) => report::drift(scn, &rows, full),
                    Err(e) => format!("cannot compute the drift: {e}\n"),
                }
            },
        ),
        ReportKind::Restore => (
            "restore",
            match crate::engine::restore::restore(scn, sol) {
                Ok(r) => report::operations::restore(scn, &r),
                Err(e) => format!("cannot compute the restore: {e}\n"),
            },
        ),
        ReportKind::Ledger => (
            "ledger",
            match crate::engine::restore::restore(scn, sol) {
                Ok(r) => {
                    let maintenance = crate::engine::campaign::maintenance_totals(sol);
                    let l = crate::engine::restore::ledger(scn, sol, &r, maintenance);
                    report::operations::ledger(scn, &l, full)
                }
                Err(e) => format!("cannot compute the ledger: {e}\n"),
            },
        ),
        ReportKind::Campaign => ("campaign", report::operations::campaign(scn, sol, full)),
        ReportKind::Pareto => (
            "pareto",
            report::pareto::pareto(
                &prog.front,
                prog.optimize
                    .as_ref()
                    .map_or("energy", |o| o.0.objective.name()),
                full,
            ),
        ),
    };
    format!("== {title}\n{body}")
}

pub(crate) fn render_reports(prog: &Program, sol: &Solution, full: bool) -> String {
    prog.reports
        .iter()
        .map(|r| render_report(*r, prog, sol, full))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Estimates and solves a checked program (its scenario becomes the resolved one);
/// returns the solution with its warnings, or the failure as a diagnostic.
pub fn solve_program(prog: &mut Program) -> Result<(Solution, Vec<Problem>), Problem> {
    if let Some((spec, origin)) = prog.campaign.clone() {
        return match crate::engine::campaign::run_campaign(&prog.scenario, &spec) {
            Ok(c) => {
                prog.scenario = c.scenario;
                prog.op_origins = prog
                    .scenario
                    .payloads
                    .iter()
                    .map(|p| vec![origin.clone(); p.ops.len()])
                    .collect();
                let w = warnings(prog, &c.solution);
                Ok((c.solution, w))
            }
            Err(e) => {
                // A failure of the maintenance points at the `maintain` statement, with the
                // traffic it maintains as a second place.
                let of_maintenance = matches!(
                    &e,
                    EngineError::RunsDry { .. } | EngineError::BurnTooLong { .. }
                );
                let at = prog
                    .maintain_origin
                    .clone()
                    .filter(|m| of_maintenance && m.src.name() == origin.src.name());
                Err(campaign_problem(&e, &origin, at.as_ref()))
            }
        };
    }
    let solved = estimate(&prog.scenario)
        .and_then(|estimated| crate::engine::vrel::resolve_vrel(&estimated))
        .and_then(|resolved| {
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

/// The diagnostic of a campaign that failed: at the traffic, or at `maintain` (with the
/// traffic as a second label) when the maintenance failed.
fn campaign_problem(e: &EngineError, traffic: &Origin, maintain: Option<&Origin>) -> Problem {
    let p = match maintain {
        Some(m) => Problem::error(
            Code::Mission,
            &m.src,
            m.span,
            format!("the campaign failed: {e}"),
            "this maintenance",
        )
        .with_label(traffic.span, "of this campaign"),
        None => Problem::error(
            Code::Mission,
            &traffic.src,
            traffic.span,
            format!("the campaign failed: {e}"),
            "this campaign",
        ),
    };
    p    .with_help(match e {
                EngineError::CycleOverlap { .. } => {
                    "make `every` longer than one cycle's traffic, or send fewer payloads per cycle"
                }
                EngineError::RunsDry { .. } => {
                    "give the station more `propellant`, a thruster of higher isp, or restore it less often (a larger `threshold`)"
                }
                EngineError::BurnTooLong { .. } => {
                    "give the station a stronger thruster, or make `every` longer"
                }
                _ => "change the traffic, the period or the network so that every cycle solves",
    })
}

/// Reads a script file with the limits every front end applies (size, text, no device).
pub fn read_script(path: &Path) -> Result<String, String> {
    crate::files::read_source(path).map_err(|e| e.to_string())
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
    /// Print every row of long tables.
    pub full: bool,
    /// Write CCSDS OEM ephemerides into this folder.
    pub oem_dir: Option<PathBuf>,
    /// Write a CZML document here.
    pub czml: Option<PathBuf>,
    /// The sample step of the OEM and CZML, s (0: the default: 60 s, and for the CZML
    /// longer when the mission is long, see `export::czml::CZML_SAMPLES`).
    pub sample_step_s: f64,
    /// `let` constants given other values: name and expression (`0.6 km/s`).
    pub overrides: Vec<(String, String)>,
}

/// A solved run's program and solution, for front ends that keep them (Python).
pub struct Solved {
    /// The checked program, its scenario the resolved (optimized) one.
    pub program: Program,
    /// The solution.
    pub solution: Solution,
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

/// A run's JSON without a solution.
fn bare(status: &'static str, notes: &[Problem], message: Option<String>) -> RunJson {
    RunJson {
        status,
        diagnostics: json::diagnostics(notes),
        message,
        solution: None,
        drift: None,
        optimization: None,
        restore: None,
        ledger: None,
        campaign: None,
        pareto: None,
    }
}

pub(crate) fn fail(notes: &[Problem], o: &RunOptions) -> Outcome {
    Outcome {
        stdout: if o.json {
            bare("error", notes, None).text()
        } else {
            String::new()
        },
        stderr: render(notes, o.color, o.width),
        code: 1,
    }
}

/// A failure that is not about a place in the script (an output path, a viewer).
pub(crate) fn fail_plain(message: String, o: &RunOptions) -> Outcome {
    Outcome {
        stdout: if o.json {
            RunJson {
                diagnostics: vec![json::plain_error(Code::Output, &message)],
                ..bare("error", &[], None)
            }
            .text()
        } else {
            String::new()
        },
        stderr: format!("error: {message}\n"),
        code: 1,
    }
}

/// A spinner on stderr while a mission is solved under J2 (long arcs of many revolutions
/// are integrated for minutes), with the time it has taken.
fn solving_spinner(prog: &Program) -> indicatif::ProgressBar {
    let ops: usize = prog.scenario.payloads.iter().map(|p| p.ops.len()).sum();
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} solving {msg} under J2 ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.set_message(match &prog.campaign {
        Some((spec, _)) => format!("{} cycles", spec.cycles),
        None if ops == 1 => "1 throw".to_string(),
        None => format!("{ops} throws"),
    });
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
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
    /// Network design: each station's scripted a, km, and mass, kg.
    scripted: Option<Vec<(f64, f64)>>,
}

impl Optimized {
    /// The one serializable summary of an optimization.
    fn summary(&self) -> json::OptimizationJson {
        json::OptimizationJson {
            objective: self.objective.name(),
            method: self.outcome.method_name(),
            seed: self.outcome.seed,
            evaluations: self.outcome.evaluations,
            refine_evaluations: self.outcome.refine_evaluations,
            refinement: self.outcome.refinement,
            cost_global: self.outcome.cost_global,
            cost_before: self.outcome.cost_before,
            cost_after: self.outcome.cost_after,
            elapsed_s: self.elapsed_s,
        }
    }
}

fn optimization_report(o: &Optimized, prog: &Program, sol: &Solution) -> String {
    let r = &o.outcome;
    let change = 100.0 * (r.cost_after / r.cost_before - 1.0);
    let limit = prog
        .scenario
        .settings
        .vrel_limit_km_s
        .map_or(String::new(), |l| format!(" (limit {l} km/s)"));
    let refined = if r.refine_evaluations > 0 {
        format!(
            " ({} refining, {}, from {:.5e})",
            r.refine_evaluations,
            r.refinement.unwrap_or("local"),
            r.cost_global
        )
    } else {
        String::new()
    };
    format!(
        "== optimization\nobjective    {}\nmethod       {}\nseed         {}\nevaluations  {}{refined}\nbefore       {:.5e}\nafter        {:.5e} ({change:+.1} %)\nmax v_rel    {:.4} km/s{limit}\nelapsed      {:.3} s\n\n== optimized plan\n{}\n{}",
        o.objective.name(),
        r.method_name(),
        r.seed,
        r.evaluations,
        r.cost_before,
        r.cost_after,
        sol.max_v_rel_km_s(),
        o.elapsed_s,
        plan_lines(&prog.scenario),
        render_report(ReportKind::Stations, prog, sol, false),
    ) + &o
        .scripted
        .as_ref()
        .map_or(String::new(), |scripted| designed_network(prog, scripted))
}

/// The `== designed network` table: each station's scripted and designed a, and its masses
/// when any changed.
fn designed_network(prog: &Program, scripted: &[(f64, f64)]) -> String {
    let stations = &prog.scenario.stations;
    let masses = stations
        .iter()
        .zip(scripted)
        .any(|(st, &(_, m0))| st.mass_kg != m0);
    let mut t =
        String::from("\n== designed network\nstation  scripted a [km]  designed a [km]  change");
    if masses {
        t.push_str("  scripted m [kg]  designed m [kg]  change");
    }
    t.push('\n');
    for (st, &(a0, m0)) in stations.iter().zip(scripted) {
        t.push_str(&format!(
            "{:<7}  {:>15.3}  {:>15.3}  {:>+6.2} %",
            st.name,
            a0,
            st.elements.a_km,
            100.0 * (st.elements.a_km / a0 - 1.0)
        ));
        if masses {
            t.push_str(&format!(
                "  {:>15.3}  {:>15.3}  {:>+6.2} %",
                m0,
                st.mass_kg,
                100.0 * (st.mass_kg / m0 - 1.0)
            ));
        }
        t.push('\n');
    }
    t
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
    run_script_keeping(name, text, path, o, &mut None)
}

/// [`run_script`], also handing back the program and solution of a successful solve.
pub fn run_script_keeping(
    name: &str,
    text: &str,
    path: Option<&Path>,
    o: &RunOptions,
    keep: &mut Option<Solved>,
) -> Outcome {
    let checked = crate::lang::check::check_text_with(name, text, path, &o.overrides);
    let (mut prog, mut notes) = match checked {
        Ok(v) => v,
        Err(problems) => return fail(&problems, o),
    };
    if !o.execute {
        let scn = &prog.scenario;
        let ops: usize = scn.payloads.iter().map(|p| p.ops.len()).sum();
        let msg = match &prog.campaign {
            Some((c, _)) => {
                let hops = match &c.traffic.via {
                    Some(v) => v.len() + 1,
                    None => crate::engine::estimate::chain(scn, c.traffic.from, c.traffic.to)
                        .len()
                        .saturating_sub(1),
                };
                let per_cycle = c.traffic.raise + c.traffic.descend;
                format!(
                    "ok: {}, a campaign of {} of {} ({})\n",
                    counted(scn.stations.len(), "station"),
                    counted(c.cycles, "cycle"),
                    counted(per_cycle, "payload"),
                    counted(c.cycles * per_cycle * hops, "operation")
                )
            }
            None => format!(
                "ok: {}, {}, {}\n",
                counted(scn.stations.len(), "station"),
                counted(scn.payloads.len(), "payload"),
                counted(ops, "operation")
            ),
        };
        return Outcome {
            stdout: msg,
            stderr: render(&notes, o.color, o.width),
            code: 0,
        };
    }
    let mut inputs = prog.inputs.clone();
    inputs.extend(path.map(Path::to_path_buf));
    let front = prog.optimize.as_ref().is_some_and(|x| x.0.pareto_time);
    if let Err(e) = check_outputs(o, &inputs, front, &prog.scenario) {
        return fail_plain(e, o);
    }
    let wants_solution = o.out.is_some()
        || !o.rerun.is_empty()
        || o.plot_dir.is_some()
        || o.oem_dir.is_some()
        || o.czml.is_some();
    if !prog.simulate && !wants_solution && prog.reports.is_empty() && prog.optimize.is_none() {
        let msg = "nothing to do: the script has no `simulate` (checked only)";
        return Outcome {
            stdout: if o.json {
                bare("checked", &notes, Some(msg.into())).text()
            } else {
                format!("{msg}\n")
            },
            stderr: render(&notes, o.color, o.width),
            code: 0,
        };
    }
    let mut optimized = None;
    let mut front_plans: Vec<crate::engine::Scenario> = Vec::new();
    if let Some((spec, origin)) = prog.optimize.clone() {
        // Prescribed-v_rel throws start from their solved tofs.
        let estimated =
            match estimate(&prog.scenario).and_then(|e| crate::engine::vrel::resolve_vrel(&e)) {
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
        let searched = match &spec.network {
            Some(net) => {
                crate::optimize::network::design(&prog.scenario, &prog.traffic, net, &spec)
            }
            None => crate::optimize::optimize(&estimated, &spec, progress),
        };
        match searched {
            Ok((outcome, best)) => {
                let scripted: Vec<(f64, f64)> = prog
                    .scenario
                    .stations
                    .iter()
                    .map(|s| (s.elements.a_km, s.mass_kg))
                    .collect();
                prog.scenario = best;
                if spec.pareto_time {
                    prog.front = outcome.front.clone();
                    match crate::optimize::decode_front(&estimated, &spec, &prog.front) {
                        Ok(plans) => front_plans = plans,
                        Err(e) => return fail_plain(format!("cannot decode the front: {e}"), o),
                    }
                }
                optimized = Some(Optimized {
                    outcome,
                    objective: spec.objective,
                    elapsed_s: start.elapsed().as_secs_f64(),
                    scripted: spec.network.as_ref().map(|_| scripted.clone()),
                });
            }
            Err(e) => {
                let p = Problem::error(
                    Code::Optimize,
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
    let spinner = (o.progress
        && prog.scenario.settings.gravity == crate::engine::scenario::GravityModel::J2)
        .then(|| solving_spinner(&prog));
    let solved = solve_program(&mut prog);
    if let Some(s) = spinner {
        s.finish_and_clear();
    }
    let (sol, w) = match solved {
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
    let wrote = match export(o, &prog, &sol) {
        Ok(w) => w,
        Err(e) => return fail_plain(e, o),
    };
    if let Some(dir) = &o.plot_dir {
        // A maintained campaign is drawn beside the same campaign left alone.
        let unmaintained = match &prog.campaign {
            Some((spec, _))
                if spec
                    .maintain
                    .as_ref()
                    .is_some_and(|m| m.trigger != crate::engine::campaign::Trigger::Never) =>
            {
                let bare = crate::engine::campaign::CampaignSpec {
                    maintain: None,
                    ..spec.clone()
                };
                crate::engine::campaign::run_campaign(&prog.scenario, &bare)
                    .ok()
                    .map(|c| c.solution)
            }
            _ => None,
        };
        match crate::viz::plot::write_all(&prog.scenario, &sol, unmaintained.as_ref(), dir)
            .and_then(|mut files| {
                if !prog.front.is_empty() {
                    let what = prog
                        .optimize
                        .as_ref()
                        .map_or("energy", |x| x.0.objective.name());
                    let svg = crate::viz::pareto_plot::pareto_svg(&prog.front, what)?;
                    let path = dir.join("pareto.svg");
                    crate::files::write_whole(&path, &svg)
                        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
                    files.push(path);
                }
                Ok(files)
            }) {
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
    if let Some(dir) = o.out.as_ref().filter(|_| !front_plans.is_empty()) {
        if let Err(e) = write_front(dir, &prog, &front_plans) {
            return fail_plain(e, o);
        }
    } else if let Some(out) = &o.out {
        let mut script = String::from("# The plan relay solved");
        if let Some(opt) = &optimized {
            script.push_str(&format!(
                ", optimized for {} ({} seed {}, {} evaluations): {:.6e} -> {:.6e}",
                opt.objective.name(),
                opt.outcome.method_name(),
                opt.outcome.seed,
                opt.outcome.evaluations,
                opt.outcome.cost_before,
                opt.outcome.cost_after
            ));
        }
        script.push_str(".\n");
        match &prog.campaign {
            Some((spec, _)) => {
                script.push_str(&crate::lang::write::campaign_to_relay(&prog.scenario, spec))
            }
            None => script.push_str(&crate::lang::write::to_relay(&prog.scenario)),
        }
        script.push_str("\nsimulate\nreport costs, stations\n");
        if let Err(e) = crate::files::write_whole(out, &script) {
            return fail_plain(format!("cannot write `{}`: {e}", out.display()), o);
        }
    }
    let stdout = if o.json {
        let wants_drift = prog.campaign.is_none()
            && (prog.reports.contains(&ReportKind::Drift)
                || prog.scenario.settings.gravity == crate::engine::scenario::GravityModel::J2);
        let drift = wants_drift
            .then(|| crate::engine::drift::drift(&prog.scenario).ok())
            .flatten()
            .map(|rows| json::drift(&prog.scenario, &rows));
        // Absent only when a station cannot be restored (an escape orbit), which the
        // warnings already say.
        let rest = crate::engine::restore::restore(&prog.scenario, &sol).ok();
        RunJson {
            status: "ok",
            diagnostics: json::diagnostics(&notes),
            message: None,
            solution: Some(json::solution(&prog.scenario, &sol)),
            drift,
            optimization: optimized.as_ref().map(Optimized::summary),
            restore: rest
                .as_ref()
                .map(|r| json::operations::restore(&prog.scenario, r)),
            ledger: rest.as_ref().map(|r| {
                let m = crate::engine::campaign::maintenance_totals(&sol);
                json::operations::ledger(
                    &prog.scenario,
                    &crate::engine::restore::ledger(&prog.scenario, &sol, r, m),
                )
            }),
            campaign: json::operations::campaign(&prog.scenario, &sol),
            pareto: json::pareto(&prog.front),
        }
        .text()
    } else {
        let mut parts = Vec::new();
        if let Some(opt) = &optimized {
            parts.push(optimization_report(opt, &prog, &sol));
            if !prog.front.is_empty() && !prog.reports.contains(&ReportKind::Pareto) {
                parts.push(render_report(ReportKind::Pareto, &prog, &sol, o.full));
            }
        }
        if prog.reports.is_empty() && optimized.is_none() {
            parts.push(report::costs(&sol));
        } else if !prog.reports.is_empty() {
            parts.push(render_reports(&prog, &sol, o.full));
        }
        parts.join("\n")
    };
    let stderr = render(&notes, o.color, o.width) + &wrote;
    *keep = Some(Solved {
        program: prog,
        solution: sol,
    });
    Outcome {
        stdout,
        stderr,
        code: 0,
    }
}

/// Writes the OEM and CZML a run asks for; returns what it wrote, for stderr.
fn export(o: &RunOptions, prog: &Program, sol: &Solution) -> Result<String, String> {
    let oem_step_s = if o.sample_step_s > 0.0 {
        o.sample_step_s
    } else {
        crate::export::DEFAULT_STEP_S
    };
    let mut wrote = String::new();
    if let Some(dir) = &o.oem_dir {
        let files = crate::export::oem::write_oem(&prog.scenario, sol, dir, oem_step_s)
            .map_err(|e| format!("oem: {e}"))?;
        wrote.push_str(&format!(
            "wrote {} CCSDS OEM files into {}\n",
            files.len(),
            dir.display()
        ));
    }
    if let Some(path) = &o.czml {
        crate::export::czml::write_czml(&prog.scenario, sol, path, o.sample_step_s)
            .map_err(|e| format!("czml: {e}"))?;
        wrote.push_str(&format!("wrote {}\n", path.display()));
    }
    Ok(wrote)
}

/// `1 payload`, `2 payloads`.
fn counted(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
