//! The REPL's session: statements accumulate into a program, each checked at once; the
//! terminal front end (`line`) is separate so the session can be tested without one.

mod commands;
/// The terminal front end of the REPL: rustyline with history, completion, hints and multi-line
/// input; plain line reading when stdin is not a terminal.
pub mod line;

pub use commands::{Command, HelpTopic, Helper};

use crate::driver::{self, Run, RunOptions};
use crate::ide::{describe, format_quantity};
use crate::lang::check::{Checker, FsLoader, ReportKind};
use crate::lang::code::Code;
use crate::lang::diag::{Problem, render, source_file};
use crate::lang::keyword::{Keyword, Statement};
use crate::lang::syntax::{self, Expr, Stmt};
use std::path::PathBuf;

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
        // What the program runs already, with the files it `use`s: their `simulate` and
        // reports are not written again.
        let (stmts, _) = syntax::parse(&s);
        let program = &self.checker.program;
        let mut simulated = program.simulate;
        let mut reported: Vec<&str> = program.reports.iter().map(|r| r.word()).collect();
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
        if let Some(h) = Helper::parse(&first) {
            return self.helper(h, text);
        }
        if Statement::parse(&first).is_some() {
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
        // The session solves its plan as written: an `optimize` it kept would be ignored
        // by `simulate`, `report` and `:json`, so it is refused and named for `relay run`.
        if let Some(opt) = stmts.iter().find(|s| matches!(s.stmt, Stmt::Optimize(..))) {
            let src = source_file("<repl>", input);
            let p = Problem::error(
                Code::Optimize,
                &src,
                opt.span,
                "the REPL solves the plan as written and does not optimize",
                "not run here",
            )
            .with_help("save the session with `:save FILE`, add the `optimize` there and run it with `relay run FILE` (its `--out OPT.relay` writes the optimized plan, which `:load` brings back)");
            return Reply::err(self.render(&[p]));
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

    /// The current program, finished (traffic generated), solved as a script that says
    /// `simulate` (its `optimize`, which the session checks but does not run, left out),
    /// and `o`'s outputs written.
    fn solved(&self, o: &RunOptions) -> Result<Run, String> {
        let (mut prog, notes) = self.checker.clone().finish().map_err(|p| self.render(&p))?;
        prog.simulate = true;
        prog.optimize = None;
        driver::run_checked(prog, notes, None, o).map_err(|f| f.render(self.color, self.width))
    }

    fn run(&mut self, runs: &[&Stmt]) -> Reply {
        let mut kinds = Vec::new();
        for r in runs {
            if let Stmt::Report(items) = r {
                for id in items {
                    match ReportKind::parse(&id.name) {
                        Some(k) => kinds.push(k),
                        None => {
                            return Reply::err(format!(
                                "unknown report `{}`: choose one of {}\n",
                                id.name,
                                ReportKind::words().join(", ")
                            ));
                        }
                    }
                }
            }
        }
        let run = match self.solved(&RunOptions::default()) {
            Ok(run) => run,
            Err(e) => return Reply::err(e),
        };
        let Some(sol) = &run.solution else {
            return Reply::err("nothing was solved\n");
        };
        let ran = self.ran.get_or_insert_with(Vec::new);
        for k in &kinds {
            if !ran.contains(&k.word()) {
                ran.push(k.word());
            }
        }
        let out = if kinds.is_empty() {
            format!(
                "solved: {} events, mission time {:.2} s\n{}",
                sol.events.len(),
                sol.mission_time_s,
                driver::present::costs(&run)
            )
        } else {
            kinds
                .iter()
                .map(|k| driver::render_report(*k, &run, true))
                .collect::<Vec<_>>()
                .join("\n")
        };
        Reply {
            out,
            err: self.render(&run.notes),
            ..Reply::default()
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
