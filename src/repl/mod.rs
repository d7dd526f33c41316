//! The REPL's session: statements accumulate into a program, each checked at once; the
//! terminal front end (`line`) is separate so the session can be tested without one.

use crate::lang::code::Code;
pub mod line;

use crate::astro::{hohmann_arrival_dv_km_s, hohmann_departure_dv_km_s};
use crate::driver::{render_report, solve_program};
use crate::engine::{EventKind, build_graph, estimate, estimate::estimate_hop};
use crate::files::write_whole;
use crate::ide::{describe, fmt_number, format_quantity};
use crate::lang::check::{Checker, FsLoader, Program, REPORTS, std_names};
use crate::lang::diag::{Problem, render, source_file};
use crate::lang::syntax::{self, Expr, STATEMENT_KEYWORDS, Stmt};
use crate::lang::units::unit_names;
use crate::report;
use std::path::{Path, PathBuf};

static LOADER: FsLoader = FsLoader;

/// What one input produced.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Reply {
    /// Normal output.
    pub out: String,
    /// Diagnostics.
    pub err: String,
    /// The user asked to leave.
    pub quit: bool,
    /// The input was rejected or failed.
    pub failed: bool,
}

impl Reply {
    fn out(s: impl Into<String>) -> Self {
        Self {
            out: s.into(),
            ..Self::default()
        }
    }

    fn err(s: impl Into<String>) -> Self {
        Self {
            err: s.into(),
            failed: true,
            ..Self::default()
        }
    }
}

/// One accepted input of the session.
#[derive(Debug, Clone)]
struct Entry {
    text: String,
    path: Option<PathBuf>,
}

/// The `:`-commands.
pub const COMMANDS: &[&str] = &[
    ":help", ":load", ":list", ":save", ":undo", ":reset", ":show", ":graph", ":json", ":rerun",
    ":plot", ":quit",
];

/// Words the REPL understands besides statements.
pub const HELPERS: &[&str] = &["hohmann", "period"];

/// An interactive session.
pub struct Session {
    entries: Vec<Entry>,
    /// The `simulate` and the reports the session ran (report names in the order first
    /// asked), which `:save` writes after the statements so the file reproduces them.
    ran: Option<Vec<&'static str>>,
    checker: Checker<'static>,
    color: bool,
    width: usize,
}

impl Session {
    /// An empty session; `color` and `width` style the diagnostics.
    pub fn new(color: bool, width: usize) -> Self {
        Self {
            entries: Vec::new(),
            ran: None,
            checker: Checker::new(&LOADER),
            color,
            width,
        }
    }

    /// The program as `.relay` text.
    pub fn program_text(&self) -> String {
        let mut s = String::new();
        for e in &self.entries {
            s.push_str(e.text.trim_end());
            s.push('\n');
        }
        s
    }

    /// What `:save` writes: the program, then the session's last `simulate` and the
    /// reports it asked for (those the program's own text does not already run), so the
    /// file reproduces the session.
    pub fn saved_text(&self) -> String {
        let mut s = self.program_text();
        let Some(reports) = &self.ran else {
            return s;
        };
        let (stmts, _) = syntax::parse(&s);
        let mut simulated = false;
        let mut reported: Vec<&str> = Vec::new();
        for st in &stmts {
            match &st.stmt {
                Stmt::Simulate => simulated = true,
                Stmt::Report(ids) => reported.extend(ids.iter().map(|i| i.name.as_str())),
                _ => {}
            }
        }
        let new: Vec<&str> = reports
            .iter()
            .copied()
            .filter(|r| !reported.contains(r))
            .collect();
        let mut tail = String::new();
        if !simulated {
            tail.push_str("simulate\n");
        }
        if !new.is_empty() {
            tail.push_str(&format!("report {}\n", new.join(", ")));
        }
        if !tail.is_empty() {
            s.push('\n');
            s.push_str(&tail);
        }
        s
    }

    /// The checker of the session's statements so far.
    pub fn checker(&self) -> &Checker<'static> {
        &self.checker
    }

    /// Names defined so far (stations, payloads, lets), for completion.
    pub fn names(&self) -> Vec<String> {
        let p = &self.checker.program;
        let mut v: Vec<String> = p.scenario.stations.iter().map(|s| s.name.clone()).collect();
        v.extend(p.scenario.payloads.iter().map(|s| s.name.clone()));
        v.extend(p.lets.keys().cloned());
        v.sort();
        v
    }

    fn render(&self, problems: &[Problem]) -> String {
        render(problems, self.color, self.width)
    }

    /// Handles one input (a statement, an expression, a name or a `:`-command).
    pub fn handle(&mut self, input: &str) -> Reply {
        let text = input.trim();
        if text.is_empty() || text.starts_with('#') {
            return Reply::default();
        }
        if let Some(cmd) = text.strip_prefix(':') {
            return self.command(cmd.trim());
        }
        let first: String = text
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if HELPERS.contains(&first.as_str()) {
            return self.helper(text);
        }
        if STATEMENT_KEYWORDS.contains(&first.as_str()) {
            return self.statements(input);
        }
        self.expression(text)
    }

    fn statements(&mut self, input: &str) -> Reply {
        let (stmts, syntax_errors) = syntax::parse(input);
        let runs: Vec<&Stmt> = stmts
            .iter()
            .map(|s| &s.stmt)
            .filter(|s| matches!(s, Stmt::Simulate | Stmt::Report(_)))
            .collect();
        if syntax_errors.is_empty() && !runs.is_empty() && runs.len() == stmts.len() {
            return self.run(&runs);
        }
        self.add(input.to_string(), None, "<repl>")
    }

    /// Checks `text` against the session; keeps it only if it has no errors.
    fn add(&mut self, text: String, path: Option<PathBuf>, name: &str) -> Reply {
        let mut c = self.checker.clone();
        c.problems.clear();
        c.check_file(name, &text, path.as_deref());
        let mut problems = std::mem::take(&mut c.problems);
        let failed = problems.iter().any(Problem::is_error);
        problems.retain(|p| !p.quiet);
        if failed {
            return Reply::err(self.render(&problems));
        }
        self.checker = c;
        self.entries.push(Entry { text, path });
        Reply {
            err: self.render(&problems),
            ..Reply::default()
        }
    }

    fn rebuild(&mut self) {
        let mut c = Checker::new(&LOADER);
        for e in &self.entries {
            let name = e
                .path
                .as_ref()
                .map_or("<repl>".to_string(), |p| p.display().to_string());
            c.check_file(&name, &e.text, e.path.as_deref());
        }
        c.problems.clear();
        self.checker = c;
    }

    /// The current program, finished (traffic generated) and solved.
    fn solved(&self) -> Result<(Program, crate::engine::Solution, Vec<Problem>), String> {
        let (mut prog, mut notes) = self.checker.clone().finish().map_err(|p| self.render(&p))?;
        match solve_program(&mut prog) {
            Ok((sol, w)) => {
                notes.extend(w);
                Ok((prog, sol, notes))
            }
            Err(p) => Err(self.render(&[p])),
        }
    }

    fn run(&mut self, runs: &[&Stmt]) -> Reply {
        let mut kinds = Vec::new();
        for r in runs {
            if let Stmt::Report(items) = r {
                for id in items {
                    match REPORTS.iter().find(|(n, _)| *n == id.name) {
                        Some((_, k)) => kinds.push(*k),
                        None => {
                            let names: Vec<&str> = REPORTS.iter().map(|r| r.0).collect();
                            return Reply::err(format!(
                                "unknown report `{}`: choose one of {}\n",
                                id.name,
                                names.join(", ")
                            ));
                        }
                    }
                }
            }
        }
        match self.solved() {
            Ok((prog, sol, notes)) => {
                let ran = self.ran.get_or_insert_with(Vec::new);
                for k in &kinds {
                    if let Some((name, _)) = REPORTS.iter().find(|(_, r)| r == k)
                        && !ran.contains(name)
                    {
                        ran.push(name);
                    }
                }
                let out = if kinds.is_empty() {
                    format!(
                        "solved: {} events, mission time {:.2} s\n{}",
                        sol.events.len(),
                        sol.mission_time_s,
                        report::costs(&sol)
                    )
                } else {
                    kinds
                        .iter()
                        .map(|k| render_report(*k, &prog, &sol, true))
                        .collect::<Vec<_>>()
                        .join("\n")
                };
                Reply {
                    out,
                    err: self.render(&notes),
                    ..Reply::default()
                }
            }
            Err(e) => Reply::err(e),
        }
    }

    fn expression(&mut self, text: &str) -> Reply {
        let expr = match syntax::parse_expr(text) {
            Ok(e) => e,
            Err(e) => {
                let src = source_file("<repl>", text);
                let p = Problem::error(
                    Code::Syntax,
                    &src,
                    e.span,
                    format!("syntax error: {}", e.message),
                    e.message,
                )
                .with_help(e.help.unwrap_or_else(|| {
                    "type a statement, a quantity such as `5 km / 2 s`, a name, or :help".into()
                }));
                return Reply::err(self.render(&[p]));
            }
        };
        if let Expr::Name(id) = &expr
            && let Some(shown) = self.show(&id.name)
        {
            return Reply::out(shown);
        }
        let src = source_file("<repl>", text);
        match self.checker.eval(&src, &expr) {
            Ok(q) => Reply::out(format!("=> {}\n", format_quantity(q))),
            Err(p) => Reply::err(self.render(&[p])),
        }
    }

    /// A description of a station, payload or binding, if `name` is one.
    pub fn show(&self, name: &str) -> Option<String> {
        describe(&self.checker.program, name)
    }
}

impl Session {
    fn helper(&self, text: &str) -> Reply {
        let words: Vec<&str> = text.split_whitespace().collect();
        let scn = &self.checker.program.scenario;
        let mu = scn.settings.mu_km3_s2;
        let station = |w: &str| {
            scn.station_index(w)
                .ok_or_else(|| format!("unknown station `{w}`\n"))
        };
        let result = match words.as_slice() {
            ["period", s] => station(s).map(|s| {
                let el = &scn.stations[s].elements;
                format!("=> {} s\n", fmt_number(el.period_s(mu)))
            }),
            ["hohmann", a, b] => station(a).and_then(|a| station(b).map(|b| (a, b))).and_then(|(a, b)| {
                if a == b {
                    return Err("the two stations must differ\n".to_string());
                }
                let (ra, rb) = (scn.stations[a].elements.a_km, scn.stations[b].elements.a_km);
                let (wait, tof) = estimate_hop(scn, a, b, 0.0, crate::engine::Timing::Hohmann, crate::engine::Timing::Hohmann)
                    .map_err(|e| format!("{e}\n"))?;
                Ok(format!(
                    "=> tof {} s, wait from t = 0 {} s, departure dv {} km/s, arrival dv {} km/s\n",
                    fmt_number(tof),
                    fmt_number(wait),
                    fmt_number(hohmann_departure_dv_km_s(ra, rb, mu)),
                    fmt_number(hohmann_arrival_dv_km_s(ra, rb, mu))
                ))
            }),
            _ => Err("helpers: `hohmann S1 S2` (tof, phasing wait, burns), `period S1`\n".to_string()),
        };
        match result {
            Ok(s) => Reply::out(s),
            Err(e) => Reply::err(e),
        }
    }

    fn command(&mut self, cmd: &str) -> Reply {
        let (name, arg) = match cmd.split_once(char::is_whitespace) {
            Some((n, a)) => (n, a.trim()),
            None => (cmd, ""),
        };
        // A path is one word, or quoted: `:save "my mission.relay"`.
        let takes_path = matches!(name, "save" | "load" | "rerun" | "plot");
        let arg = match arg.strip_prefix('"').and_then(|a| a.strip_suffix('"')) {
            Some(quoted) if takes_path && !quoted.contains('"') => quoted,
            _ if takes_path && arg.split_whitespace().nth(1).is_some() => {
                return Reply::err(format!(
                    ":{name} takes one path; quote a path with spaces: :{name} \"my mission.relay\"\n"
                ));
            }
            _ => arg,
        };
        match name {
            "help" if !arg.is_empty() && !HELP_TOPICS.contains(&arg) => {
                let hint = crate::lang::diag::did_you_mean(arg, HELP_TOPICS.iter().copied())
                    .map_or(String::new(), |s| format!(" Did you mean `{s}`?"));
                Reply::err(format!(
                    "no help topic `{arg}`.{hint} Topics: {}\n",
                    HELP_TOPICS.join(", ")
                ))
            }
            "help" => Reply::out(help(arg)),
            "quit" | "q" | "exit" => Reply {
                quit: true,
                ..Reply::default()
            },
            "list" => Reply::out(self.program_text()),
            "undo" => {
                if self.entries.pop().is_some() {
                    self.rebuild();
                    Reply::out("undone\n")
                } else {
                    Reply::err("nothing to undo\n")
                }
            }
            "reset" => {
                self.entries.clear();
                self.ran = None;
                self.rebuild();
                Reply::out("session cleared\n")
            }
            "load" if !arg.is_empty() => {
                let path = PathBuf::from(arg);
                match crate::files::read_named_source(&path) {
                    Ok(text) => {
                        let before = self.entries.len();
                        let r = self.add(text, Some(path), arg);
                        if self.entries.len() > before {
                            Reply {
                                out: format!("loaded {arg}\n"),
                                ..r
                            }
                        } else {
                            r
                        }
                    }
                    Err(e) => Reply::err(format!("{e}\n")),
                }
            }
            "save" if !arg.is_empty() => match write_whole(Path::new(arg), &self.saved_text()) {
                Ok(()) => Reply::out(format!(
                    "saved {} lines to {arg}\n",
                    self.saved_text().lines().count()
                )),
                Err(e) => Reply::err(format!("cannot write `{arg}`: {e}\n")),
            },
            "show" if !arg.is_empty() => match self.show(arg) {
                Some(s) => Reply::out(s),
                None => Reply::err(format!("`{arg}` is not a station, payload or binding\n")),
            },
            "graph" => self.graph(),
            "rerun" | "plot" if !arg.is_empty() => match self.solved() {
                Ok((prog, sol, notes)) => {
                    let checked = if name == "rerun" {
                        crate::files::check_output(Path::new(arg), &prog.inputs)
                    } else {
                        crate::files::check_output_dir(Path::new(arg), &[], &prog.inputs)
                    };
                    if let Err(e) = checked {
                        return Reply::err(format!("{e}\n"));
                    }
                    let r = if name == "rerun" {
                        crate::driver::record(
                            &[crate::driver::RerunSink::File(PathBuf::from(arg))],
                            &prog,
                            &sol,
                        )
                        .map(|()| format!("recorded to {arg}\n"))
                    } else {
                        crate::viz::plot::write_all(&prog.scenario, &sol, None, Path::new(arg))
                            .map(|f| format!("wrote {} figures to {arg}\n", f.len()))
                    };
                    match r {
                        Ok(out) => Reply {
                            out,
                            err: self.render(&notes),
                            ..Reply::default()
                        },
                        Err(e) => Reply::err(format!("{e}\n")),
                    }
                }
                Err(e) => Reply::err(e),
            },
            "json" => match self.solved() {
                Ok((prog, sol, notes)) => Reply {
                    out: format!(
                        "{}\n",
                        serde_json::to_string_pretty(&crate::json::solution(&prog.scenario, &sol))
                            .unwrap_or_default()
                    ),
                    err: self.render(&notes),
                    ..Reply::default()
                },
                Err(e) => Reply::err(e),
            },
            "load" | "save" | "show" | "rerun" | "plot" => {
                Reply::err(format!(":{name} needs an argument (see :help commands)\n"))
            }
            _ => {
                let help = match crate::lang::diag::did_you_mean(
                    &format!(":{name}"),
                    COMMANDS.iter().copied(),
                ) {
                    Some(s) => format!(" did you mean `{s}`?"),
                    None => String::new(),
                };
                Reply::err(format!(
                    "unknown command `:{name}`.{help} Type :help for the list.\n"
                ))
            }
        }
    }

    fn graph(&self) -> Reply {
        let (prog, _) = match self.checker.clone().finish() {
            Ok(v) => v,
            Err(p) => return Reply::err(self.render(&p)),
        };
        let g = match estimate(&prog.scenario).and_then(|s| build_graph(&s).map(|g| (s, g))) {
            Ok(v) => v,
            Err(e) => return Reply::err(format!("{e}\n")),
        };
        let (scn, g) = g;
        let mut out = format!(
            "{} events, {} components, {} cyclic\n",
            g.events.len(),
            g.components.len(),
            g.cyclic_components()
        );
        for (k, ev) in g.events.iter().enumerate() {
            let what = match ev.kind {
                EventKind::Ejection => format!(
                    "{} leaves {} for {}",
                    scn.payloads[ev.payload].name,
                    scn.stations[ev.station].name,
                    scn.stations[ev.other].name
                ),
                EventKind::Attachment => format!(
                    "{} reaches {}",
                    scn.payloads[ev.payload].name, scn.stations[ev.station].name
                ),
            };
            let mut deps = Vec::new();
            if let Some(p) = ev.prev_at_station {
                deps.push(p + 1);
            }
            match ev.kind {
                EventKind::Attachment => deps.push(ev.partner + 1),
                EventKind::Ejection => {
                    if let Some(p) = g.target_dependency(k) {
                        deps.push(p + 1);
                    }
                }
            }
            deps.sort_unstable();
            deps.dedup();
            let deps: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
            out.push_str(&format!(
                "  {:>3}  t = {:>12} s  {what}  (needs {})\n",
                k + 1,
                fmt_number(ev.time_s),
                if deps.is_empty() {
                    "nothing".into()
                } else {
                    deps.join(", ")
                }
            ));
        }
        for c in g.components.iter().filter(|c| c.cyclic) {
            let ids: Vec<String> = c.events.iter().map(|e| (e + 1).to_string()).collect();
            out.push_str(&format!(
                "  cycle: events {} (iterated to the tolerance)\n",
                ids.join(", ")
            ));
        }
        Reply::out(out)
    }
}

/// The topics of `:help`.
const HELP_TOPICS: &[&str] = &["statements", "commands", "units", "reports", "helpers"];

fn help(topic: &str) -> String {
    match topic {
        "commands" => ":help [topic]   this help (topics: statements, commands, units, reports, helpers)\n\
:load FILE      add a script's statements\n:list           the program as .relay text\n:save FILE      write the program, then the last `simulate` and the reports asked for,\n                so the file reproduces the session (whole: temp file, then rename)\n\
:undo           drop the last accepted input\n:reset          start over\n:show NAME      a station, payload or binding\n\
:graph          the event graph: events, dependencies, cycles\n:json           solve and print the JSON result\n\
:rerun PATH     solve and write a Rerun recording (.rrd)\n:plot DIR       solve and write the SVG figures\n:quit           leave (or Ctrl-D)\n".into(),
        "units" => format!("units: {}\nEvery physical number needs one, e.g. `8946.5 km`, `45 deg`, `0.5 km/s`.\n", unit_names().join(", ")),
        "reports" => format!("report {}\n`simulate` solves the program; `report NAME` solves it and prints the table.\n", REPORTS.iter().map(|r| r.0).collect::<Vec<_>>().join(" | ")),
        "helpers" => "hohmann S1 S2   Hohmann tof, phasing wait from t = 0, departure and arrival burns\nperiod S1       a station's period\n5 km / 2 s      any quantity expression is evaluated: => 2.5 km/s\nS1              typing a name shows it\n".into(),
        "statements" => format!("statements: {}\nstandard modules: {}\nExample: station S1 {{ a: 8946.5 km, u: 45 deg, mass: 990 kg }}\n", STATEMENT_KEYWORDS.join(", "), std_names().iter().map(|n| format!("std/{n}")).collect::<Vec<_>>().join(", ")),
        _ => "Type statements one at a time; each is checked at once and kept only if it is correct.\n\
A `{` left open continues on the next line. Names show what they are; quantities are evaluated.\n\
Topics: :help statements | commands | units | reports | helpers\n".into(),
    }
}
