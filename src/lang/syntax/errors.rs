//! Syntax errors in the words of the language: what was expected, where an unfinished
//! statement stops and what it misses, and the nesting bound checked before parsing.

use super::{MAX_NESTING, Rule, Span, SyntaxError, trimmed_len};
use crate::lang::keyword::{Clause, EJECT_OPTIONS, Keyword};
use crate::lang::scan::brackets;

/// What a rule is, in the words of the language. Statement keywords all become
/// "a new statement", so a list of expectations stays short.
fn friendly(rule: &Rule) -> String {
    match rule {
        Rule::EOI => "the end of the file".into(),
        Rule::ident => "a name".into(),
        Rule::expr | Rule::term | Rule::factor | Rule::quantity | Rule::number | Rule::value => {
            "a value".into()
        }
        Rule::list => "a list `[...]`".into(),
        Rule::paren => "`(`".into(),
        Rule::neg => "`-`".into(),
        Rule::block => "`{`".into(),
        Rule::field => "a field `name: value`".into(),
        Rule::eq => "`=`".into(),
        Rule::colon => "`:`".into(),
        Rule::unit => "a unit".into(),
        Rule::hohmann => "`hohmann`".into(),
        Rule::after_clause | Rule::kw_after => "`after`".into(),
        Rule::at_clause | Rule::kw_at => "`at`".into(),
        Rule::epoch | Rule::date | Rule::clock => "an epoch such as 2031-03-20T12:00:00 UTC".into(),
        Rule::time_scale => "a time scale".into(),
        Rule::tof_clause | Rule::kw_tof => "`tof`".into(),
        Rule::from_clause | Rule::kw_from => "`from`".into(),
        Rule::kw_to => "`to`".into(),
        Rule::eject_option | Rule::option_name => one_of(
            &EJECT_OPTIONS
                .iter()
                .map(|o| format!("`{}`", o.word()))
                .collect::<Vec<_>>(),
        ),
        Rule::std_path => "`std/NAME`".into(),
        Rule::string => "a \"string\"".into(),
        Rule::add_op | Rule::mul_op => "an operator".into(),
        Rule::compare => "a comparison `<`, `<=`, `>`, `>=` or `=`".into(),
        Rule::subject_word => "the quantity's words".into(),
        Rule::kw_within => "`within`".into(),
        Rule::kw_with => "`with`".into(),
        Rule::tip_when => "`at perigee`, `at TIME` or `at EPOCH`".into(),
        Rule::perigee_at | Rule::kw_perigee => "`perigee`".into(),
        Rule::tip_phase | Rule::kw_phase | Rule::phase_word => {
            "a phase: `top`, `bottom` or `phase ANGLE`".into()
        }
        Rule::use_stmt
        | Rule::let_stmt
        | Rule::set_stmt
        | Rule::station_stmt
        | Rule::network_stmt
        | Rule::payload_stmt
        | Rule::eject_stmt
        | Rule::catch_stmt
        | Rule::traffic_stmt
        | Rule::maintain_stmt
        | Rule::limit_stmt
        | Rule::simulate_stmt
        | Rule::report_stmt
        | Rule::optimize_stmt
        | Rule::expect_stmt
        | Rule::dispersion_stmt
        | Rule::correct_stmt
        | Rule::navigation_stmt
        | Rule::kw_use
        | Rule::kw_let
        | Rule::kw_set
        | Rule::kw_station
        | Rule::kw_network
        | Rule::kw_payload
        | Rule::kw_eject
        | Rule::kw_catch
        | Rule::kw_traffic
        | Rule::kw_maintain
        | Rule::kw_limit
        | Rule::kw_simulate
        | Rule::kw_report
        | Rule::kw_optimize
        | Rule::kw_expect
        | Rule::kw_dispersion
        | Rule::kw_correct
        | Rule::kw_navigation
        | Rule::program
        | Rule::statement => "a new statement".into(),
        other => format!("{other:?}"),
    }
}

/// What stands at byte `at` of `text`: a word, a character, or the end.
fn found_at(text: &str, at: usize) -> String {
    let rest = text.get(at..).unwrap_or("");
    let rest = rest.trim_start_matches([' ', '\t', '\r']);
    match rest.chars().next() {
        None => "the end of the file".into(),
        Some('\n') => "the end of the line".into(),
        Some(c) if c.is_ascii_alphanumeric() || c == '_' => {
            let w: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.')
                .collect();
            format!("`{w}`")
        }
        Some(c) => format!("`{c}`"),
    }
}

/// "a, b or c".
fn one_of(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

pub(super) fn to_syntax_error(
    e: pest::error::Error<Rule>,
    offset: usize,
    chunk: &str,
) -> SyntaxError {
    let chunk_len = chunk.len();
    let (mut start, end) = match e.location {
        pest::error::InputLocation::Pos(p) => (p, (p + 1).min(chunk_len.max(p))),
        pest::error::InputLocation::Span((s, t)) => (s, t),
    };
    let mut help = None;
    let message = match &e.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => {
            let mut names: Vec<String> = positives.iter().map(friendly).collect();
            names.sort();
            names.dedup();
            // The new statement and the end of the file go last: they are the fallbacks.
            for tail in ["a new statement", "the end of the file"] {
                if let Some(k) = names.iter().position(|n| n == tail) {
                    let t = names.remove(k);
                    names.push(t);
                }
            }
            // Point at the unexpected text itself, past any blank space.
            let skipped = chunk.get(start..).map_or(0, |r| {
                r.len() - r.trim_start_matches([' ', '\t', '\r']).len()
            });
            start += skipped;
            if let Some(unfinished) = unfinished(chunk, start, offset, &names) {
                return unfinished;
            }
            let found = found_at(chunk, start);
            let non_ascii = chunk
                .get(start..)
                .and_then(|r| r.chars().next())
                .filter(|c| !c.is_ascii());
            if let Some(c) = non_ascii {
                help = Some(format!(
                    "names and units use ASCII letters, digits and `_`; `{c}` is not one of them"
                ));
            } else if let Some(word) = found.strip_prefix('`').and_then(|w| w.strip_suffix('`'))
                && names
                    .iter()
                    .any(|n| n.contains("`tof`") || n.contains("`revs`"))
                && let Some(s) = crate::lang::keyword::did_you_mean(word, Clause::words())
            {
                help = Some(format!("did you mean `{s}`?"));
            }
            if help.is_none() && names.iter().any(|n| n == "`=`") {
                help = Some(
                    "a binding is written `let NAME = VALUE`, such as `let r1 = 8946.5 km`".into(),
                );
            } else if help.is_none() && names.iter().any(|n| n == "`:`") {
                help = Some("a field is written `name: value`, such as `a: 8946.5 km`".into());
            } else if help.is_none() && names.iter().any(|n| n == "`to`") {
                help = Some(
                    "an ejection is written `eject P to S2 ...` (or `eject P from S1 to S2 ...`)"
                        .into(),
                );
            }
            if names.is_empty() {
                format!("unexpected {found}")
            } else if names == ["an operator"] {
                help = Some("fields are separated by commas".into());
                format!("unexpected {found}: expected `,`, `}}` or an operator")
            } else {
                format!("unexpected {found}: expected {}", one_of(&names))
            }
        }
        pest::error::ErrorVariant::CustomError { message } => message.clone(),
    };
    let width = chunk.get(start..).map_or(1, |r| {
        let word = r
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(r.len());
        if word > 0 {
            word
        } else {
            r.chars().next().map_or(1, char::len_utf8)
        }
    });
    SyntaxError {
        span: Span {
            start: start + offset,
            end: (start + width)
                .max(end.max(start))
                .min(chunk_len.max(start))
                + offset,
        },
        message,
        help,
    }
}

/// A statement that stops short: the error is at the end of its text (only blank space
/// and comments follow). It is reported at the statement's last word, on its line,
/// naming what is missing, rather than at the next statement as "the end of the file".
fn unfinished(chunk: &str, at: usize, offset: usize, names: &[String]) -> Option<SyntaxError> {
    let end = trimmed_len(chunk);
    if at < end {
        return None;
    }
    let keyword = chunk
        .split(|c: char| !crate::lang::scan::is_word(c))
        .find(|w| !w.is_empty())?;
    let statement =
        <crate::lang::keyword::Statement as crate::lang::keyword::Keyword>::parse(keyword)?;
    let word_start = chunk[..end]
        .char_indices()
        .rev()
        .take_while(|(_, c)| crate::lang::scan::is_word(*c))
        .last()
        .map(|(i, _)| i);
    let last_start = word_start.unwrap_or_else(|| {
        chunk[..end]
            .char_indices()
            .next_back()
            .map_or(0, |(i, _)| i)
    });
    let last = &chunk[last_start..end];
    let what = missing_after(keyword, last, &chunk[..end]).unwrap_or_else(|| one_of(names));
    Some(SyntaxError {
        span: Span {
            start: offset + last_start,
            end: offset + end,
        },
        message: format!("unfinished `{keyword}`: expected {what}"),
        help: Some(
            <crate::lang::keyword::Statement as crate::lang::keyword::Keyword>::help(statement)
                .into(),
        ),
    })
}

/// What must follow `last`, the final word of an unfinished statement `keyword`.
fn missing_after(keyword: &str, last: &str, text: &str) -> Option<String> {
    let after = |what: &str| Some(format!("{what} after `{last}`"));
    match last {
        "to" | "from" => after("a station name"),
        "eject" => after("a payload name"),
        "station" | "network" | "payload" => Some(format!("the {last}'s name")),
        "let" => after("a name"),
        "=" | ":" => after("a value"),
        "set" => after("a setting name"),
        "report" => after("a report name"),
        "optimize" => after("an objective"),
        "," if keyword == "report" => after("a report name"),
        "," if keyword == "optimize" => after("an objective"),
        "traffic" => after("`staggered` or `simultaneous`"),
        "maintain" => after("`{`"),
        "limit" => after("`vrel`"),
        "after" | "tof" => after("a time (such as 2500 s) or `hohmann`"),
        "at" => after("an epoch (such as 2031-03-20T12:00:00 UTC)"),
        _ if EJECT_OPTIONS.iter().any(|o| o.word() == last) => after("a value"),
        "use" => after("`std/NAME` or a \"file.relay\""),
        _ => unclosed(text).map(|c| format!("`{c}` to close the `{}`", opening(c))),
    }
}

/// The closing bracket the text still owes, if any (strings and comments skipped).
fn unclosed(text: &str) -> Option<char> {
    let mut open = Vec::new();
    for (_, c) in brackets(text) {
        match c {
            '(' => open.push(')'),
            '[' => open.push(']'),
            '{' => open.push('}'),
            _ => {
                open.pop();
            }
        }
    }
    open.pop()
}

fn opening(close: char) -> char {
    match close {
        ')' => '(',
        ']' => '[',
        _ => '{',
    }
}

/// The first bracket deeper than [`MAX_NESTING`] (comments and strings skipped).
pub(super) fn nesting_error(chunk: &str, offset: usize) -> Option<SyntaxError> {
    let mut depth = 0usize;
    for (i, c) in brackets(chunk) {
        if matches!(c, ')' | ']' | '}') {
            depth = depth.saturating_sub(1);
            continue;
        }
        depth += 1;
        if depth > MAX_NESTING {
            return Some(SyntaxError {
                span: Span {
                    start: offset + i,
                    end: offset + i + 1,
                },
                message: format!("brackets nested more than {MAX_NESTING} deep (relay's limit)"),
                help: Some("name the inner parts with `let` and use the names".into()),
            });
        }
    }
    None
}
