//! The REPL's `:`-commands and helpers, each word declared once as an enum (its
//! completion, did-you-mean and help come from it), and what each does to the session.

use super::{Reply, Session};
use crate::driver::{RerunSink, RunOptions};
use crate::files::write_whole;
use crate::lang::check::{ReportKind, std_names};
use crate::lang::keyword::{Keyword, Statement};
use crate::lang::units::unit_names;
use std::path::{Path, PathBuf};

/// A `:`-command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `:help [topic]`
    Help,
    /// `:load FILE`
    Load,
    /// `:list`
    List,
    /// `:save FILE`
    Save,
    /// `:undo`
    Undo,
    /// `:reset`
    Reset,
    /// `:show NAME`
    Show,
    /// `:graph`
    Graph,
    /// `:json`
    Json,
    /// `:rerun PATH`
    Rerun,
    /// `:plot DIR`
    Plot,
    /// `:test`
    Test,
    /// `:quit` (also `:q`, `:exit`)
    Quit,
}

crate::lang::keyword::keyword!(Command, "command",
    Command::Help => "help", ":help [topic]   this help (topics: statements, commands, units, reports, helpers)";
    Command::Load => "load", ":load FILE      add a script's statements";
    Command::List => "list", ":list           the program as .relay text";
    Command::Save => "save", ":save FILE      write the program, then the last `simulate` and the reports asked for,\n                so the file reproduces the session (whole: temp file, then rename)";
    Command::Undo => "undo", ":undo           drop the last accepted input";
    Command::Reset => "reset", ":reset          start over";
    Command::Show => "show", ":show NAME      a station, payload or binding";
    Command::Graph => "graph", ":graph          the event graph: events, dependencies, cycles";
    Command::Json => "json", ":json           solve and print the JSON result";
    Command::Rerun => "rerun", ":rerun PATH     solve and write a Rerun recording (.rrd)";
    Command::Plot => "plot", ":plot DIR       solve and write the SVG figures";
    Command::Test => "test", ":test           solve and check the session's `expect` statements";
    Command::Quit => "quit", ":quit           leave (or Ctrl-D)";
);

impl Command {
    /// The command `name` names (with the short spellings of `:quit`).
    fn named(name: &str) -> Option<Self> {
        match name {
            "q" | "exit" => Some(Command::Quit),
            _ => Self::parse(name),
        }
    }

    /// Whether its argument is a path (one word, or quoted).
    fn takes_path(self) -> bool {
        matches!(
            self,
            Command::Save | Command::Load | Command::Rerun | Command::Plot
        )
    }

    /// Whether it needs an argument.
    fn needs_argument(self) -> bool {
        self.takes_path() || self == Command::Show
    }

    /// Every command as typed: `:help`, `:load`, ...
    pub fn typed() -> Vec<String> {
        Self::ALL.iter().map(|c| format!(":{}", c.word())).collect()
    }
}

/// A word the REPL evaluates besides statements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Helper {
    /// `hohmann S1 S2`
    Hohmann,
    /// `period S1`
    Period,
}

crate::lang::keyword::keyword!(Helper, "helper",
    Helper::Hohmann => "hohmann", "`hohmann S1 S2` (tof, phasing wait, burns)";
    Helper::Period => "period", "`period S1`";
);

/// A topic of `:help`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HelpTopic {
    /// The statements.
    Statements,
    /// The `:`-commands.
    Commands,
    /// The units.
    Units,
    /// The reports.
    Reports,
    /// The helpers.
    Helpers,
}

crate::lang::keyword::keyword!(HelpTopic, "help topic",
    HelpTopic::Statements => "statements", "the statements and the standard modules";
    HelpTopic::Commands => "commands", "the `:`-commands";
    HelpTopic::Units => "units", "the units numbers take";
    HelpTopic::Reports => "reports", "the reports";
    HelpTopic::Helpers => "helpers", "hohmann, period and expressions";
);

impl Session {
    pub(super) fn helper(&self, _h: Helper, text: &str) -> Reply {
        let words: Vec<&str> = text.split_whitespace().collect();
        let scn = &self.checker.program.scenario;
        let result = match words.as_slice() {
            ["period", s] => crate::ide::period(scn, s),
            ["hohmann", a, b] => crate::ide::hohmann(scn, a, b),
            _ => Err(format!(
                "helpers: {}",
                Helper::ALL
                    .iter()
                    .map(|h| h.help())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        };
        match result {
            Ok(s) => Reply::out(format!("=> {s}\n")),
            Err(e) => Reply::err(format!("{e}\n")),
        }
    }

    pub(super) fn command(&mut self, cmd: &str) -> Reply {
        let (name, arg) = match cmd.split_once(char::is_whitespace) {
            Some((n, a)) => (n, a.trim()),
            None => (cmd, ""),
        };
        let Some(command) = Command::named(name) else {
            let help = crate::lang::keyword::did_you_mean(
                &format!(":{name}"),
                Command::typed().iter().map(String::as_str),
            )
            .map_or(String::new(), |s| format!(" did you mean `{s}`?"));
            return Reply::err(format!(
                "unknown command `:{name}`.{help} Type :help for the list.\n"
            ));
        };
        // A path is one word, or quoted: `:save "my mission.relay"`.
        let arg = match arg.strip_prefix('"').and_then(|a| a.strip_suffix('"')) {
            Some(quoted) if command.takes_path() && !quoted.contains('"') => quoted,
            _ if command.takes_path() && arg.split_whitespace().nth(1).is_some() => {
                return Reply::err(format!(
                    ":{name} takes one path; quote a path with spaces: :{name} \"my mission.relay\"\n"
                ));
            }
            _ => arg,
        };
        if arg.is_empty() && command.needs_argument() {
            return Reply::err(format!(":{name} needs an argument (see :help commands)\n"));
        }
        match command {
            Command::Help if arg.is_empty() => Reply::out(help(None)),
            Command::Help => match HelpTopic::parse(arg) {
                Some(t) => Reply::out(help(Some(t))),
                None => {
                    let hint = crate::lang::keyword::did_you_mean(arg, HelpTopic::words())
                        .map_or(String::new(), |s| format!(" Did you mean `{s}`?"));
                    Reply::err(format!(
                        "no help topic `{arg}`.{hint} Topics: {}\n",
                        HelpTopic::words().join(", ")
                    ))
                }
            },
            Command::Quit => Reply {
                quit: true,
                ..Reply::default()
            },
            Command::List => Reply::out(self.program_text()),
            Command::Undo => {
                if self.entries.pop().is_some() {
                    self.rebuild();
                    Reply::out("undone\n")
                } else {
                    Reply::err("nothing to undo\n")
                }
            }
            Command::Reset => {
                self.entries.clear();
                self.ran = None;
                self.rebuild();
                Reply::out("session cleared\n")
            }
            Command::Load => self.load(arg),
            Command::Save => {
                let text = self.saved_text();
                match write_whole(Path::new(arg), &text) {
                    Ok(()) => {
                        Reply::out(format!("saved {} lines to {arg}\n", text.lines().count()))
                    }
                    Err(e) => Reply::err(format!("cannot write `{arg}`: {e}\n")),
                }
            }
            Command::Show => match self.show(arg) {
                Some(s) => Reply::out(s),
                None => Reply::err(format!("`{arg}` is not a station, payload or binding\n")),
            },
            Command::Graph => self.graph(),
            Command::Test => self.test(),
            Command::Rerun | Command::Plot | Command::Json => self.solve_to(command, arg),
        }
    }

    /// `:load FILE`: the file's statements join the session if they check.
    fn load(&mut self, arg: &str) -> Reply {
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

    /// `:test`: solves the session and shows each expectation, held or not.
    fn test(&mut self) -> Reply {
        let run = match self.solved(&RunOptions::default()) {
            Ok(run) => run,
            Err(e) => return Reply::err(e),
        };
        let measured = run.expectations();
        if measured.is_empty() {
            return Reply::err(
                "no `expect` in the session: write one, such as `expect vrel <= 0.7 km/s`\n",
            );
        }
        let mut out = String::new();
        for m in &measured {
            let verdict = if m.passed { "ok    " } else { "FAILED" };
            out.push_str(&format!("{verdict}  {}\n", m.line()));
        }
        let failed = measured.iter().filter(|m| !m.passed).count();
        out.push_str(&format!(
            "{} held, {failed} failed\n",
            measured.len() - failed
        ));
        Reply {
            out,
            failed: failed > 0,
            ..Reply::default()
        }
    }

    /// `:json`, `:rerun PATH`, `:plot DIR`: solves the session and shows or writes it.
    fn solve_to(&mut self, command: Command, arg: &str) -> Reply {
        let o = match command {
            Command::Rerun => RunOptions {
                rerun: vec![RerunSink::File(PathBuf::from(arg))],
                ..RunOptions::default()
            },
            Command::Plot => RunOptions {
                plot_dir: Some(PathBuf::from(arg)),
                ..RunOptions::default()
            },
            _ => RunOptions::default(),
        };
        let run = match self.solved(&o) {
            Ok(run) => run,
            Err(e) => return Reply::err(e),
        };
        let out = match (command, &run.solution, &run.figures) {
            (Command::Rerun, _, _) => format!("recorded to {arg}\n"),
            (Command::Plot, _, Some((files, _))) => {
                format!("wrote {} figures to {arg}\n", files.len())
            }
            (_, Some(_), _) => format!(
                "{}\n",
                crate::driver::present::solution_json(&run).unwrap_or_default()
            ),
            _ => return Reply::err("nothing was solved\n"),
        };
        Reply {
            out,
            err: self.render(&run.notes),
            ..Reply::default()
        }
    }

    fn graph(&self) -> Reply {
        let (prog, _) = match self.checker.clone().finish() {
            Ok(v) => v,
            Err(p) => return Reply::err(self.render(&p)),
        };
        match crate::ide::event_graph(&prog.scenario) {
            Ok(text) => Reply::out(text),
            Err(e) => Reply::err(format!("{e}\n")),
        }
    }
}

fn help(topic: Option<HelpTopic>) -> String {
    let words = |w: Vec<&str>, sep: &str| w.join(sep);
    match topic {
        Some(HelpTopic::Commands) => Command::ALL
            .iter()
            .map(|c| format!("{}\n", c.help()))
            .collect(),
        Some(HelpTopic::Units) => format!(
            "units: {}\nEvery physical number needs one, e.g. `8946.5 km`, `45 deg`, `0.5 km/s`.\n",
            unit_names().join(", ")
        ),
        Some(HelpTopic::Reports) => format!(
            "report {}\n`simulate` solves the program; `report NAME` solves it and prints the table.\n",
            words(ReportKind::words(), " | ")
        ),
        Some(HelpTopic::Helpers) => "hohmann S1 S2   Hohmann tof, phasing wait from t = 0, departure and arrival burns\nperiod S1       a station's period\n5 km / 2 s      any quantity expression is evaluated: => 2.5 km/s\nS1              typing a name shows it\n".into(),
        Some(HelpTopic::Statements) => format!(
            "statements: {}\nstandard modules: {}\nExample: station S1 {{ a: 8946.5 km, u: 45 deg, mass: 990 kg }}\n",
            words(Statement::words(), ", "),
            std_names()
                .iter()
                .map(|n| format!("std/{n}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        None => format!(
            "Type statements one at a time; each is checked at once and kept only if it is correct.\n\
A `{{` left open continues on the next line. Names show what they are; quantities are evaluated.\n\
Topics: :help {}\n",
            words(HelpTopic::words(), " | ")
        ),
    }
}
