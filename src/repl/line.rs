//! The terminal front end of the REPL: rustyline with history, completion, hints and
//! multi-line input; plain line reading when stdin is not a terminal.

use super::{Command, Helper as ReplWord, Session};
use crate::lang::check::Checker;
use crate::lang::keyword::Keyword;
use rustyline::completion::{Completer, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::Highlighter;
use rustyline::hint::{Hinter, HistoryHinter};
use rustyline::history::{DefaultHistory, History};
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Editor, Helper};
use std::cell::RefCell;
use std::io::{BufRead, IsTerminal, Read, Write};
use std::path::PathBuf;
use std::rc::Rc;

/// How many `{` are still open in `text` (comments and strings skipped).
pub fn open_braces(text: &str) -> i64 {
    crate::lang::scan::brackets(text)
        .map(|(_, c)| match c {
            '{' => 1,
            '}' => -1,
            _ => 0,
        })
        .sum()
}

/// Completion, hints and the open-brace validator.
pub struct RelayHelper {
    /// The session's checker as of its last input: the names completion offers.
    checker: Rc<RefCell<Checker<'static>>>,
    hinter: HistoryHinter,
}

impl RelayHelper {
    /// The words that may follow the line up to `pos`, best first: `:`-commands, or the
    /// editor's completions for the place (the same as the language server's), with the
    /// REPL's helpers at the start of a line.
    fn words(&self, line: &str, pos: usize, word: &str) -> Vec<String> {
        if word.starts_with(':') {
            return Command::typed();
        }
        let mut w: Vec<String> = crate::ide::complete(line, pos, &self.checker.borrow())
            .into_iter()
            .map(|c| c.label)
            .collect();
        if line[..pos].trim_start() == word {
            w.extend(ReplWord::words().into_iter().map(String::from));
        }
        w
    }
}

impl Completer for RelayHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let start = line[..pos]
            .rfind(|c: char| {
                !(c.is_ascii_alphanumeric() || c == '_' || c == ':' || c == '/' || c == '^')
            })
            .map_or(0, |i| i + 1);
        let word = &line[start..pos];
        if word.is_empty() {
            return Ok((pos, vec![]));
        }
        let mut seen = std::collections::HashSet::new();
        let hits: Vec<Pair> = self
            .words(line, pos, word)
            .into_iter()
            .filter(|w| w.starts_with(word) && w != word && seen.insert(w.clone()))
            .map(|w| Pair {
                display: w.clone(),
                replacement: w,
            })
            .collect();
        Ok((start, hits))
    }
}

impl Hinter for RelayHelper {
    type Hint = String;

    fn hint(&self, line: &str, pos: usize, ctx: &Context<'_>) -> Option<String> {
        // A hint longer than a line of the terminal is no hint: it would be redrawn on
        // every keystroke.
        self.hinter
            .hint(line, pos, ctx)
            .filter(|h| shown_as_hint(h))
    }
}

impl Highlighter for RelayHelper {}

impl Validator for RelayHelper {
    fn validate(&self, ctx: &mut ValidationContext) -> rustyline::Result<ValidationResult> {
        Ok(if open_braces(ctx.input()) > 0 {
            ValidationResult::Incomplete
        } else {
            ValidationResult::Valid(None)
        })
    }
}

impl Helper for RelayHelper {}

/// The longest line kept in the history, bytes: a pasted script belongs in a file.
pub const MAX_HISTORY_LINE_BYTES: usize = 4096;

/// The longest hint shown, bytes.
const MAX_HINT_BYTES: usize = 200;

/// Whether a line is kept in the history.
fn kept_in_history(line: &str) -> bool {
    !line.trim().is_empty() && line.len() <= MAX_HISTORY_LINE_BYTES
}

/// Whether a hint from the history is shown.
fn shown_as_hint(hint: &str) -> bool {
    hint.len() <= MAX_HINT_BYTES && !hint.contains('\n')
}

/// The history file: `$XDG_STATE_HOME/relay/history`, else `~/.local/state/relay/history`.
pub fn history_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_STATE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state")))?;
    Some(base.join("relay").join("history"))
}

/// Runs the REPL on the terminal (or on piped stdin); returns the exit code.
pub fn run() -> i32 {
    if !std::io::stdin().is_terminal() {
        return run_piped();
    }
    let color = std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let mut session = Session::new(color, 100);
    let checker = Rc::new(RefCell::new(session.checker().clone()));
    let mut rl: Editor<RelayHelper, DefaultHistory> = match Editor::new() {
        Ok(rl) => rl,
        Err(e) => {
            eprintln!("error: cannot start the line editor: {e}");
            return 1;
        }
    };
    rl.set_helper(Some(RelayHelper {
        checker: checker.clone(),
        hinter: HistoryHinter::new(),
    }));
    let history = history_path();
    if let Some(h) = &history {
        let _ = rl.load_history(h);
        // Lines over the cap from an older history are dropped too.
        let kept: Vec<String> = rl
            .history()
            .iter()
            .filter(|l| kept_in_history(l))
            .cloned()
            .collect();
        if kept.len() != rl.history().len() {
            let _ = rl.clear_history();
            for l in kept {
                let _ = rl.add_history_entry(l);
            }
        }
    }
    println!(
        "relay {} — :help for help, Ctrl-D to leave",
        env!("CARGO_PKG_VERSION")
    );
    catch_ctrl_c();
    loop {
        match rl.readline("relay> ") {
            Ok(line) => {
                if kept_in_history(&line) {
                    let _ = rl.add_history_entry(line.as_str());
                }
                crate::driver::interrupt::clear();
                let mut reply = session.handle(&line);
                if crate::driver::interrupt::requested() {
                    // Ctrl-C during a solve, a Monte Carlo or `:test`: the work stopped,
                    // and what it would have printed is dropped; the session is as it was.
                    crate::driver::interrupt::clear();
                    reply = super::Reply {
                        err: "interrupted: the session is as it was before this input\n".into(),
                        failed: true,
                        ..super::Reply::default()
                    };
                }
                let mut out = std::io::stdout().lock();
                if out
                    .write_all(reply.out.as_bytes())
                    .and_then(|()| out.flush())
                    .is_err()
                {
                    break;
                }
                drop(out);
                let _ = std::io::stderr().lock().write_all(reply.err.as_bytes());
                *checker.borrow_mut() = session.checker().clone();
                if reply.quit {
                    break;
                }
            }
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => break,
            Err(e) => {
                eprintln!("error: {e}");
                break;
            }
        }
        if let Some(h) = &history {
            if let Some(dir) = h.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            let _ = rl.save_history(h);
        }
    }
    0
}

/// Ctrl-C while the session works (the terminal is not in the line editor's raw mode
/// then, so it is a SIGINT) asks the work to stop instead of ending the process; at the
/// prompt the line editor reads it as a key.
fn catch_ctrl_c() {
    extern "C" fn on_sigint(_: libc::c_int) {
        crate::driver::interrupt::request();
    }
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe; the
    // sigaction struct is zeroed and then filled as sigaction(2) documents.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGINT, &action, std::ptr::null_mut());
    }
}

/// Reads statements from stdin without prompts or colour; exits 1 if any input failed.
/// Input that is not UTF-8 is reported with its line and ends the session; an input of
/// more than [`crate::files::MAX_SOURCE_BYTES`] is refused.
fn run_piped() -> i32 {
    let mut session = Session::new(false, 100);
    let mut pending = String::new();
    let mut depth = 0i64;
    let mut failed = false;
    let mut stdin = std::io::stdin().lock();
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    let cap = crate::files::MAX_SOURCE_BYTES;
    let say = |reply: &super::Reply| -> bool {
        let mut out = std::io::stdout().lock();
        let ok = out
            .write_all(reply.out.as_bytes())
            .and_then(|()| out.flush())
            .is_ok();
        let _ = std::io::stderr().lock().write_all(reply.err.as_bytes());
        ok
    };
    loop {
        buf.clear();
        let read = (&mut stdin).take(cap + 1).read_until(b'\n', &mut buf);
        match read {
            Ok(0) => break,
            Ok(_) => {}
            Err(e) => {
                eprintln!("error: cannot read standard input: {e}");
                return 1;
            }
        }
        line_no += 1;
        if buf.len() as u64 > cap || (pending.len() + buf.len()) as u64 > cap {
            eprintln!(
                "error: line {line_no}: the input is larger than relay's limit of {} MiB",
                cap / (1024 * 1024)
            );
            return 1;
        }
        let line = match std::str::from_utf8(&buf) {
            Ok(l) => l,
            Err(e) => {
                let col = buf[..e.valid_up_to()].len() + 1;
                eprintln!(
                    "error: line {line_no}, column {col}: the input is not UTF-8 text; nothing after it was read"
                );
                return 1;
            }
        };
        let line = if line_no == 1 {
            line.strip_prefix('\u{feff}').unwrap_or(line)
        } else {
            line
        };
        pending.push_str(line);
        if !line.ends_with('\n') {
            pending.push('\n');
        }
        // Counted line by line: a `{` open for many lines stays linear.
        depth += open_braces(line);
        if depth > 0 {
            continue;
        }
        depth = 0;
        let reply = session.handle(&pending);
        pending.clear();
        failed |= reply.failed;
        if !say(&reply) {
            return i32::from(failed);
        }
        if reply.quit {
            return i32::from(failed);
        }
    }
    if !pending.trim().is_empty() {
        let reply = session.handle(&pending);
        failed |= reply.failed;
        say(&reply);
    }
    i32::from(failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_huge_lines_are_neither_kept_nor_hinted() {
        let huge = "station S1 { a: 8946.5 km } ".repeat(10_000);
        assert!(!kept_in_history(&huge));
        assert!(!shown_as_hint(&huge));
        assert!(kept_in_history("simulate"));
        assert!(shown_as_hint(" costs"));
        assert!(!kept_in_history("   "));
    }
}
