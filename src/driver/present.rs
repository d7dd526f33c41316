//! How a run is shown: its text reports, its JSON, the `ok:` line of a check, the script
//! of a solved plan, and the `Printout` (stdout, stderr, exit code) a front end prints.

use super::{Checked, Failure, Optimization, Run};
use crate::engine::Scenario;
use crate::json::{self, RunJson};
use crate::lang::check::{Program, ReportKind};
use crate::lang::code::Code;
use crate::lang::diag::{Problem, render};
use crate::report;

/// What a run printed and how it ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Printout {
    /// Text for stdout.
    pub stdout: String,
    /// Text for stderr.
    pub stderr: String,
    /// Exit code: 0 success, 1 diagnostics or a failed mission.
    pub code: i32,
}

/// How to show a result.
#[derive(Debug, Clone, Copy, Default)]
pub struct Style {
    /// JSON on stdout instead of the reports.
    pub json: bool,
    /// Colour in diagnostics.
    pub color: bool,
    /// Width of diagnostics.
    pub width: usize,
    /// Every row of long tables.
    pub full: bool,
}

/// The outcome of a check: `ok: 2 stations, 1 payload, 1 operation` and the warnings.
pub fn checked(result: &Result<Checked, Failure>, s: Style) -> Printout {
    match result {
        Ok(c) => Printout {
            stdout: format!("ok: {}\n", summary(&c.program)),
            stderr: render(&c.notes, s.color, s.width),
            code: 0,
        },
        Err(f) => failed(f, s),
    }
}

/// What a checked program holds, in words.
fn summary(prog: &Program) -> String {
    let scn = &prog.scenario;
    let stations = counted(scn.stations.len(), "station");
    match &prog.campaign {
        Some((c, _)) => {
            use crate::engine::maintenance::campaign::CycleTraffic;
            let (per_cycle, ops) = match &c.traffic {
                CycleTraffic::Chain(t) => {
                    let hops = match &t.via {
                        Some(v) => v.len() + 1,
                        None => crate::engine::traffic::chain(scn, t.from, t.to)
                            .len()
                            .saturating_sub(1),
                    };
                    (t.raise + t.descend, (t.raise + t.descend) * hops)
                }
                CycleTraffic::Repeat(ps) => (ps.len(), ps.iter().map(|p| p.ops.len()).sum()),
            };
            format!(
                "{stations}, a campaign of {} of {} ({})",
                counted(c.cycles, "cycle"),
                counted(per_cycle, "payload"),
                counted(c.cycles * ops, "operation")
            )
        }
        None => {
            let ops = scn.operations();
            format!(
                "{stations}, {}, {}",
                counted(scn.payloads.len(), "payload"),
                counted(ops, "operation")
            )
        }
    }
}

/// The outcome of a run: its reports (or JSON) on stdout, its notes and what it wrote on
/// stderr.
pub fn outcome(result: &Result<Run, Failure>, s: Style) -> Printout {
    let run = match result {
        Ok(run) => run,
        Err(f) => return failed(f, s),
    };
    let mut stderr = render(&run.notes, s.color, s.width);
    for line in &run.wrote {
        stderr.push_str(line);
        stderr.push('\n');
    }
    let stdout = if run.solution.is_none() {
        let msg = "nothing to do: the script has no `simulate` (checked only)";
        if s.json {
            bare("checked", &run.notes, Some(msg.into())).text()
        } else {
            format!("{msg}\n")
        }
    } else if let Some((files, note)) = &run.figures {
        let list: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        let note = note.as_ref().map_or(String::new(), |n| format!("{n}\n"));
        format!("wrote {}\n{note}", list.join(", "))
    } else if s.json {
        json(run).text()
    } else {
        text(run, s.full)
    };
    // A run is a failure when an expectation does not hold (its error is among the notes).
    let code = i32::from(run.notes.iter().any(Problem::is_error));
    Printout {
        stdout,
        stderr,
        code,
    }
}

/// The outcome of a failure: diagnostics (or a plain error) on stderr, and with JSON an
/// `error` object on stdout.
pub fn failed(f: &Failure, s: Style) -> Printout {
    let stdout = match (s.json, f) {
        (false, _) => String::new(),
        (true, Failure::Problems(p)) => bare("error", p, None).text(),
        (true, Failure::Plain(m) | Failure::Usage(m)) => RunJson {
            diagnostics: vec![json::plain_error(Code::Output, m)],
            ..bare("error", &[], None)
        }
        .text(),
    };
    Printout {
        stdout,
        stderr: f.render(s.color, s.width),
        code: if matches!(f, Failure::Usage(_)) { 2 } else { 1 },
    }
}

/// Diagnostics as the JSON list `--json` carries (`[]` when none).
pub fn diagnostics_json(problems: &[Problem]) -> String {
    serde_json::to_string(&json::diagnostics(problems)).unwrap_or_else(|_| "[]".into())
}

/// The pretty JSON of a run's solution alone (the REPL's `:json`).
pub fn solution_json(run: &Run) -> Option<String> {
    let sol = run.solution.as_ref()?;
    serde_json::to_string_pretty(&json::solution(&run.program.scenario, sol)).ok()
}

/// The costs table of a run's solution (what a run without reports prints).
pub fn costs(run: &Run) -> String {
    run.solution.as_ref().map(report::costs).unwrap_or_default()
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
        expectations: None,
        dispersion: None,
        sizing: None,
    }
}

/// The JSON of a solved run; drift only when a report asks for it or under J2.
pub fn json(run: &Run) -> RunJson {
    let Some(sol) = &run.solution else {
        return bare("checked", &run.notes, None);
    };
    let prog = &run.program;
    let scn = &prog.scenario;
    let wants_drift = prog.reports.contains(&ReportKind::Drift)
        || scn.settings.gravity == crate::engine::scenario::GravityModel::J2;
    // Restore and ledger are absent only when a station cannot be restored (an escape
    // orbit), which the warnings already say.
    let expectations = run.expectations();
    RunJson {
        status: if expectations.iter().all(|m| m.passed) {
            "ok"
        } else {
            "failed"
        },
        diagnostics: json::diagnostics(&run.notes),
        message: None,
        solution: Some(json::solution(scn, sol)),
        drift: wants_drift
            .then(|| run.drift())
            .flatten()
            .and_then(|d| d.as_ref().ok())
            .map(|rows| json::drift(scn, rows)),
        optimization: run.optimization.as_ref().map(summary_json),
        restore: run
            .restore()
            .and_then(|r| r.as_ref().ok())
            .map(|r| json::maintenance::restore(scn, r)),
        ledger: run
            .ledger()
            .and_then(|l| l.as_ref().ok())
            .map(|l| json::maintenance::ledger(scn, l)),
        campaign: json::maintenance::campaign(scn, sol),
        pareto: json::pareto(&prog.front),
        expectations: (!expectations.is_empty()).then_some(expectations),
        dispersion: run.dispersion().and_then(|d| d.as_ref().ok()).map(|d| {
            let mut j = json::dispersion::dispersion(scn, d, run.monte_carlo.as_ref());
            j.correction_search = run.correction_search.clone();
            j
        }),
        sizing: prog
            .reports
            .contains(&ReportKind::Sizing)
            .then(|| json::sizing(scn, &crate::engine::sizing::sizing(scn, sol))),
    }
}

/// The one serializable summary of an optimization.
fn summary_json(o: &Optimization) -> json::OptimizationJson {
    json::OptimizationJson {
        objective: o.objective.name(),
        method: o.outcome.method_name(),
        seed: o.outcome.seed,
        evaluations: o.outcome.evaluations,
        refine_evaluations: o.outcome.refine_evaluations,
        refinement: o.outcome.refinement,
        cost_global: o.outcome.cost_global,
        cost_before: o.outcome.cost_before,
        cost_after: o.outcome.cost_after,
        elapsed_s: o.elapsed_s,
    }
}

/// The text of a solved run: the optimization, then the reports asked for (the costs
/// when none was).
pub fn text(run: &Run, full: bool) -> String {
    let prog = &run.program;
    let mut parts = Vec::new();
    if let Some(opt) = &run.optimization {
        parts.push(optimization_report(opt, run));
        if !prog.front.is_empty() && !prog.reports.contains(&ReportKind::Pareto) {
            parts.push(render_report(ReportKind::Pareto, run, full));
        }
    }
    if prog.reports.is_empty() && run.optimization.is_none() {
        parts.extend(run.solution.as_ref().map(report::costs));
    } else {
        parts.extend(prog.reports.iter().map(|k| render_report(*k, run, full)));
    }
    parts.join("\n")
}

/// One report of a solved run, with its `== title` line; long tables are clipped unless
/// `full`.
pub fn render_report(kind: ReportKind, run: &Run, full: bool) -> String {
    use crate::lang::keyword::Keyword;
    let (prog, Some(sol)) = (&run.program, &run.solution) else {
        return String::new();
    };
    let scn = &prog.scenario;
    let failed = |what: &str, e: &String| format!("cannot compute the {what}: {e}\n");
    let body = match kind {
        ReportKind::Impact => report::impact(scn, sol, full),
        ReportKind::Stations => report::stations(scn, sol),
        ReportKind::Costs => report::costs(sol),
        ReportKind::Convergence => report::convergence(scn, sol, full),
        ReportKind::Events => report::events(scn, sol, full),
        ReportKind::Drift => match run.drift() {
            None => "the drift is computed for single missions, not for campaigns\n".into(),
            Some(Ok(rows)) => report::drift(scn, rows, run.program.drift_plan, full),
            Some(Err(e)) => failed("drift", e),
        },
        ReportKind::Restore => match run.restore() {
            Some(Ok(r)) => report::maintenance::restore(scn, r),
            Some(Err(e)) => failed("restore", e),
            None => String::new(),
        },
        ReportKind::Ledger => match run.ledger() {
            Some(Ok(l)) => report::maintenance::ledger(scn, l, full),
            Some(Err(e)) => failed("ledger", e),
            None => String::new(),
        },
        ReportKind::Campaign => report::maintenance::campaign(scn, sol, full),
        ReportKind::Dispersion => match run.dispersion() {
            None => {
                "no `dispersion` in the script: add `dispersion { throw: 1 mm/s, release: 1 ms }`\n"
                    .into()
            }
            Some(Ok(d)) => {
                let mut text =
                    report::dispersion::dispersion(scn, d, run.monte_carlo.as_ref(), full);
                if let Some(s) = &run.correction_search {
                    text.push_str(&report::dispersion::search(scn, s));
                }
                text
            }
            Some(Err(e)) => failed("dispersion", e),
        },
        ReportKind::Sizing => report::sizing::sizing(scn, &crate::engine::sizing::sizing(scn, sol)),
        ReportKind::Tether => report::tether::tether(scn, sol),
        ReportKind::Pareto => report::pareto::pareto(
            &prog.front,
            prog.optimize
                .as_ref()
                .map_or("energy", |o| o.0.objective.name()),
            full,
        ),
    };
    format!("== {}\n{body}", kind.word())
}

fn optimization_report(o: &Optimization, run: &Run) -> String {
    let prog = &run.program;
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
    let max_v_rel = run.solution.as_ref().map_or(0.0, |s| s.max_v_rel_km_s());
    format!(
        "== optimization\nobjective    {}\nmethod       {}\nseed         {}\nevaluations  {}{refined}\nbefore       {:.5e}\nafter        {:.5e} ({change:+.1} %)\nmax v_rel    {max_v_rel:.4} km/s{limit}\nelapsed      {:.3} s\n\n== optimized plan\n{}\n{}",
        o.objective.name(),
        r.method_name(),
        r.seed,
        r.evaluations,
        r.cost_before,
        r.cost_after,
        o.elapsed_s,
        plan_lines(&prog.scenario),
        render_report(ReportKind::Stations, run, false),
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
fn plan_lines(scn: &Scenario) -> String {
    crate::lang::write::to_relay(scn)
        .lines()
        .filter(|l| l.starts_with("eject"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The script `--out` writes: the plan solved (optimized), which reproduces it.
pub(super) fn solved_script(run: &Run) -> String {
    let prog = &run.program;
    let mut script = String::from("# The plan relay solved");
    if let Some(opt) = &run.optimization {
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
    // What the script held it to, as written.
    if let Some(g) = &prog.snapshot {
        script.push_str(&format!(
            "set snapshot {{ rtol: {:e}, atol: {:e} }}\n",
            g.rtol, g.atol
        ));
    }
    for x in &prog.expectations {
        let text = x
            .origin
            .src
            .inner()
            .get(x.origin.span.start..x.origin.span.end);
        if let Some(t) = text {
            script.push_str(t.trim_end());
            script.push('\n');
        }
    }
    use crate::lang::keyword::Keyword;
    let mut reports = vec!["costs", "stations"];
    for r in &prog.reports {
        if !reports.contains(&r.word()) {
            reports.push(r.word());
        }
    }
    script.push_str(&format!("\nsimulate\nreport {}\n", reports.join(", ")));
    script
}

/// `1 payload`, `2 payloads`.
fn counted(n: usize, noun: &str) -> String {
    counted_as(n, noun, &format!("{noun}s"))
}

/// `1 quantity`, `2 quantities`: a count with its noun's singular or plural.
pub(super) fn counted_as(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}
