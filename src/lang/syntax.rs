//! Parsing: pest pairs become a typed AST with byte spans; pest types stay in here.
//!
//! The text is cut into statements at lines that start with a statement keyword and each
//! piece is parsed on its own, so one run reports every syntax error, not only the first.

use crate::lang::keyword::{self, Keyword};
use pest::Parser;
use pest::iterators::Pair;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/relay.pest"]
struct RelayParser;

mod errors;
use errors::{nesting_error, to_syntax_error};

mod ast;
pub use ast::*;

impl Span {
    /// The span of a pair, without the blank space and comments that pest's implicit
    /// whitespace leaves at the end of a rule that ends in a repetition.
    fn of(p: &Pair<'_, Rule>, offset: usize) -> Self {
        let s = p.as_span();
        Span {
            start: s.start() + offset,
            end: s.start() + trimmed_len(p.as_str()) + offset,
        }
    }
}

/// The length of `text` without trailing blank space and trailing `#` comments.
fn trimmed_len(text: &str) -> usize {
    crate::lang::scan::code(text)
        .last()
        .map_or(text.trim_end().len(), |l| l.end)
}

/// A syntax error.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    /// Where.
    pub span: Span,
    /// What was expected.
    pub message: String,
    /// How to fix it, where the parser knows better than the general hint.
    pub help: Option<String>,
}

/// The general hint for a syntax error: what a statement starts with.
pub fn statement_help() -> String {
    let words = keyword::Statement::words();
    let (last, rest) = words.split_last().unwrap_or((&"", &[]));
    format!("statements start with {} or {last}", rest.join(", "))
}

/// Byte offsets where statements start: lines whose first word is a statement keyword.
fn chunk_starts(src: &str) -> Vec<usize> {
    let mut starts = vec![0];
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let word: String = trimmed
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let is_field = trimmed[word.len()..].trim_start().starts_with(':');
        if offset > 0 && keyword::Statement::parse(&word).is_some() && !is_field {
            starts.push(offset + (line.len() - trimmed.len()));
        }
        offset += line.len();
    }
    starts
}

/// The deepest nesting of `(`, `[` and `{` a statement may have. The parser descends
/// recursively, so this bound (checked before parsing) keeps its stack small.
pub const MAX_NESTING: usize = 32;

/// The most operands one sum or product may chain (`1 km + 1 km + ...`).
pub const MAX_OPERANDS: usize = 128;

/// The first sum or product of a parsed statement with more than [`MAX_OPERANDS`] operands.
fn operand_error(pairs: &pest::iterators::Pairs<'_, Rule>, offset: usize) -> Option<SyntaxError> {
    pairs.clone().flatten().find_map(|p| {
        if !matches!(p.as_rule(), Rule::expr | Rule::term) {
            return None;
        }
        let operands = p.clone().into_inner().count().div_ceil(2);
        (operands > MAX_OPERANDS).then(|| SyntaxError {
            span: Span::of(&p, offset),
            message: format!(
                "an expression of {operands} terms: relay's limit is {MAX_OPERANDS} per sum or product"
            ),
            help: Some("split it into parts with `let` and add the parts".into()),
        })
    })
}

/// Parses a whole script into statements, collecting every syntax error.
pub fn parse(src: &str) -> (Vec<Statement>, Vec<SyntaxError>) {
    let starts = chunk_starts(src);
    let mut stmts = Vec::new();
    let mut errors = Vec::new();
    for (k, &start) in starts.iter().enumerate() {
        let end = starts.get(k + 1).copied().unwrap_or(src.len());
        let chunk = &src[start..end];
        if let Some(e) = nesting_error(chunk, start) {
            errors.push(e);
            continue;
        }
        match RelayParser::parse(Rule::program, chunk) {
            Ok(pairs) => {
                if let Some(e) = operand_error(&pairs, start) {
                    errors.push(e);
                    continue;
                }
                let Some(program) = pairs.into_iter().next() else {
                    continue;
                };
                for p in program.into_inner() {
                    if p.as_rule() != Rule::EOI {
                        stmts.push(statement(p, start));
                    }
                }
            }
            Err(e) => {
                // Where the parser would have taken a new statement, the one before ended.
                let ended = matches!(&e.variant, pest::error::ErrorVariant::ParsingError { positives, .. }
                    if positives.contains(&Rule::EOI));
                let error = to_syntax_error(e, start, chunk);
                stmts.extend(standing_before(chunk, start, &error, ended));
                errors.push(error);
            }
        }
    }
    (stmts, errors)
}

/// The whole statements of a chunk before its syntax error: they stand, so that only
/// the stray or unfinished text is an error. A statement on the error's own line is kept
/// only when it closed its block and the parser expected a new statement there (`ended`):
/// otherwise the error may be a misspelled or unfinished clause of it (`tfo`, `revs`
/// without its value), and keeping the statement would add errors about the clause.
fn standing_before(chunk: &str, offset: usize, error: &SyntaxError, ended: bool) -> Vec<Statement> {
    let Ok(pairs) = RelayParser::parse(Rule::program_head, chunk) else {
        return vec![];
    };
    if operand_error(&pairs, offset).is_some() {
        return vec![];
    }
    let error_at = error.span.start.saturating_sub(offset).min(chunk.len());
    let error_line = chunk[..error_at].rfind('\n').map_or(0, |i| i + 1);
    pairs
        .flat_map(|p| p.into_inner())
        .filter(|p| p.as_rule() != Rule::EOI)
        .filter(|p| {
            let end = Span::of(p, 0).end;
            end <= error_line || (ended && end <= error_at && chunk[..end].ends_with('}'))
        })
        .map(|p| statement(p, offset))
        .collect()
}

/// Parses a lone quantity expression (the REPL's `=> value` input).
pub fn parse_expr(src: &str) -> Result<Expr, SyntaxError> {
    if let Some(e) = nesting_error(src, 0) {
        return Err(e);
    }
    match RelayParser::parse(Rule::repl_expr, src) {
        Ok(pairs) => {
            if let Some(e) = operand_error(&pairs, 0) {
                return Err(e);
            }
            let e = pairs
                .into_iter()
                .next()
                .and_then(|top| top.into_inner().next())
                .ok_or_else(|| SyntaxError {
                    span: Span::default(),
                    message: "expected a value".into(),
                    help: None,
                })?;
            Ok(expr(e, 0))
        }
        Err(e) => Err(to_syntax_error(e, 0, src)),
    }
}

fn ident(p: Pair<'_, Rule>, off: usize) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: Span::of(&p, off),
    }
}

fn is_keyword(r: Rule) -> bool {
    matches!(
        r,
        Rule::kw_use
            | Rule::kw_let
            | Rule::kw_set
            | Rule::kw_station
            | Rule::kw_network
            | Rule::kw_payload
            | Rule::kw_eject
            | Rule::kw_catch
            | Rule::kw_with
            | Rule::kw_perigee
            | Rule::kw_phase
            | Rule::kw_from
            | Rule::kw_to
            | Rule::kw_after
            | Rule::kw_at
            | Rule::kw_tof
            | Rule::kw_traffic
            | Rule::kw_maintain
            | Rule::kw_dispersion
            | Rule::kw_correct
            | Rule::kw_navigation
            | Rule::kw_limit
            | Rule::kw_simulate
            | Rule::kw_report
            | Rule::kw_optimize
            | Rule::kw_expect
            | Rule::kw_within
            | Rule::eq
            | Rule::colon
    )
}

/// The inner pairs of `p` without keyword tokens.
fn inner(p: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    p.into_inner().filter(|q| !is_keyword(q.as_rule()))
}

fn statement(p: Pair<'_, Rule>, off: usize) -> Statement {
    let span = Span::of(&p, off);
    let rule = p.as_rule();
    let mut inner = inner(p);
    let stmt = match rule {
        Rule::use_stmt => {
            let t = inner.next().expect("use target");
            match t.as_rule() {
                Rule::std_path => Stmt::Use(UseTarget::Std(t.as_str()[4..].to_string())),
                _ => Stmt::Use(UseTarget::Path(string_text(t))),
            }
        }
        Rule::let_stmt => {
            let name = ident(inner.next().expect("name"), off);
            Stmt::Let(name, expr(inner.next().expect("expr"), off))
        }
        Rule::set_stmt => {
            let name = ident(inner.next().expect("name"), off);
            let first = value(inner.next().expect("value"), off);
            // The tail: values after commas, or one argument (a block or a number).
            let tail = inner
                .next()
                .map(|t| {
                    t.into_inner()
                        .map(|p| match p.as_rule() {
                            Rule::value => value(p, off),
                            Rule::block => {
                                let span = Span::of(&p, off);
                                Value::Block(block(p, off), span)
                            }
                            _ => Value::Expr(expr(p, off)),
                        })
                        .collect()
                })
                .unwrap_or_default();
            Stmt::Set(name, first, tail)
        }
        Rule::station_stmt | Rule::network_stmt | Rule::payload_stmt | Rule::traffic_stmt => {
            let name = ident(inner.next().expect("name"), off);
            let fields = block(inner.next().expect("block"), off);
            match rule {
                Rule::station_stmt => Stmt::Station(name, fields),
                Rule::network_stmt => Stmt::Network(name, fields),
                Rule::payload_stmt => Stmt::Payload(name, fields),
                _ => Stmt::Traffic(name, fields),
            }
        }
        Rule::catch_stmt => {
            let payload = ident(inner.next().expect("payload"), off);
            let station = ident(inner.next().expect("station"), off);
            let when = tip_when(inner.next().expect("when"), off);
            Stmt::Catch {
                payload,
                station,
                when,
            }
        }
        Rule::eject_stmt => {
            let payload = ident(inner.next().expect("payload"), off);
            let (mut from, mut to, mut after, mut tof, mut options) =
                (None, None, None, None, Vec::new());
            let mut when = None;
            for q in inner {
                match q.as_rule() {
                    Rule::tip_when => when = Some(tip_when(q, off)),
                    Rule::from_clause => {
                        from = Some(ident(self::inner(q).next().expect("station"), off))
                    }
                    Rule::ident => to = Some(ident(q, off)),
                    Rule::hohmann => {
                        let s = Span::of(&q, off);
                        after = Some(TimingAst::Hohmann(s));
                        tof = Some(TimingAst::Hohmann(s));
                    }
                    Rule::after_clause => after = Some(timing(q, off)),
                    Rule::at_clause => {
                        after = Some(TimingAst::At(Box::new(epoch(
                            self::inner(q).next().expect("epoch"),
                            off,
                        ))))
                    }
                    Rule::tof_clause => tof = Some(timing(q, off)),
                    Rule::eject_option => {
                        let mut it = q.into_inner();
                        let name = ident(it.next().expect("option name"), off);
                        let v = value(it.next().expect("option value"), off);
                        options.push(BlockField { name, value: v });
                    }
                    _ => {}
                }
            }
            if let Some(when) = when {
                return Statement {
                    stmt: Stmt::Toss {
                        payload,
                        from,
                        when,
                    },
                    span,
                };
            }
            Stmt::Eject {
                payload,
                from,
                to: to.expect("target"),
                after,
                tof,
                options,
            }
        }
        Rule::maintain_stmt => Stmt::Maintain(block(inner.next().expect("block"), off), span),
        Rule::dispersion_stmt => Stmt::Dispersion(block(inner.next().expect("block"), off), span),
        Rule::correct_stmt => Stmt::Correct(block(inner.next().expect("block"), off), span),
        Rule::navigation_stmt => Stmt::Navigation(block(inner.next().expect("block"), off), span),
        Rule::limit_stmt => {
            let name = ident(inner.next().expect("name"), off);
            Stmt::Limit(name, expr(inner.next().expect("expr"), off))
        }
        Rule::expect_stmt => {
            let (mut subject, mut compare, mut value, mut within) = (Vec::new(), None, None, None);
            for q in inner {
                match q.as_rule() {
                    Rule::subject_word => subject.push(ident(q, off)),
                    Rule::compare => {
                        let c = match q.as_str() {
                            "<" => Compare::Less,
                            "<=" => Compare::AtMost,
                            ">" => Compare::Greater,
                            ">=" => Compare::AtLeast,
                            _ => Compare::Equal,
                        };
                        compare = Some((c, Span::of(&q, off)));
                    }
                    _ if value.is_none() => value = Some(expr(q, off)),
                    _ => within = Some(expr(q, off)),
                }
            }
            Stmt::Expect(ExpectAst {
                subject,
                compare: compare.expect("comparison"),
                value: value.expect("value"),
                within,
            })
        }
        Rule::simulate_stmt => Stmt::Simulate,
        Rule::report_stmt => Stmt::Report(inner.map(|q| ident(q, off)).collect()),
        Rule::optimize_stmt => {
            let (mut names, mut fields) = (Vec::new(), Vec::new());
            for q in inner {
                match q.as_rule() {
                    Rule::ident => names.push(ident(q, off)),
                    _ => fields = block(q, off),
                }
            }
            Stmt::Optimize(names, fields)
        }
        other => unreachable!("not a statement rule: {other:?}"),
    };
    Statement { stmt, span }
}

fn tip_when(p: Pair<'_, Rule>, off: usize) -> TipWhenAst {
    let span = Span::of(&p, off);
    let mut it = inner(p);
    let t = it.next().expect("tip time");
    let time = match t.as_rule() {
        Rule::perigee_at => {
            let s = Span::of(&t, off);
            let n = inner(t).next().map(|q| Expr::Quantity {
                value: q.as_str().parse().unwrap_or(f64::NAN),
                unit: None,
                span: Span::of(&q, off),
            });
            TipTimeAst::Perigee(n, s)
        }
        Rule::epoch => TipTimeAst::At(Box::new(epoch(t, off))),
        _ => TipTimeAst::Expr(expr(t, off)),
    };
    let phase = it.next().map(|ph| {
        let q = inner(ph).next().expect("phase");
        match q.as_rule() {
            Rule::phase_word => PhaseAst::Word(ident(q, off)),
            _ => PhaseAst::Angle(expr(q, off)),
        }
    });
    TipWhenAst { time, phase, span }
}

fn timing(p: Pair<'_, Rule>, off: usize) -> TimingAst {
    let q = inner(p).next().expect("timing");
    match q.as_rule() {
        Rule::hohmann => TimingAst::Hohmann(Span::of(&q, off)),
        _ => TimingAst::Expr(expr(q, off)),
    }
}

fn block(p: Pair<'_, Rule>, off: usize) -> Vec<BlockField> {
    p.into_inner()
        .map(|f| {
            let mut it = inner(f);
            let name = ident(it.next().expect("field name"), off);
            BlockField {
                name,
                value: value(it.next().expect("field value"), off),
            }
        })
        .collect()
}

fn value(p: Pair<'_, Rule>, off: usize) -> Value {
    let q = p.into_inner().next().expect("value");
    match q.as_rule() {
        Rule::list => {
            let span = Span::of(&q, off);
            Value::List(q.into_inner().map(|e| expr(e, off)).collect(), span)
        }
        Rule::block => {
            let span = Span::of(&q, off);
            Value::Block(block(q, off), span)
        }
        Rule::epoch => Value::Epoch(Box::new(epoch(q, off))),
        _ => Value::Expr(expr(q, off)),
    }
}

fn epoch(p: Pair<'_, Rule>, off: usize) -> EpochAst {
    let span = Span::of(&p, off);
    let mut e = EpochAst {
        date: String::new(),
        clock: None,
        scale: None,
        span,
    };
    for q in p.into_inner() {
        match q.as_rule() {
            Rule::date => e.date = q.as_str().to_string(),
            Rule::clock => e.clock = Some(q.as_str().to_string()),
            Rule::time_scale => e.scale = Some(ident(q, off)),
            _ => {}
        }
    }
    e
}

fn string_text(p: Pair<'_, Rule>) -> String {
    p.into_inner()
        .next()
        .map(|i| i.as_str().to_string())
        .unwrap_or_default()
}

fn expr(p: Pair<'_, Rule>, off: usize) -> Expr {
    let span = Span::of(&p, off);
    match p.as_rule() {
        Rule::expr | Rule::term => {
            let mut it = p.into_inner();
            let mut lhs = expr(it.next().expect("operand"), off);
            while let Some(op) = it.next() {
                let op = match op.as_str() {
                    "+" => BinOp::Add,
                    "-" => BinOp::Sub,
                    "*" => BinOp::Mul,
                    _ => BinOp::Div,
                };
                let rhs = expr(it.next().expect("operand"), off);
                let s = Span {
                    start: lhs.span().start,
                    end: rhs.span().end,
                };
                lhs = Expr::Bin {
                    op,
                    lhs: Box::new(lhs),
                    rhs: Box::new(rhs),
                    span: s,
                };
            }
            lhs
        }
        Rule::factor => {
            let mut it = p.into_inner();
            let first = it.next().expect("factor");
            if first.as_rule() == Rule::neg {
                Expr::Neg(Box::new(expr(it.next().expect("operand"), off)), span)
            } else {
                expr(first, off)
            }
        }
        Rule::paren => expr(p.into_inner().next().expect("inner"), off),
        Rule::quantity => {
            let mut it = p.into_inner();
            let num = it.next().expect("number");
            let value = num.as_str().parse::<f64>().unwrap_or(f64::NAN);
            let unit = it
                .next()
                .map(|u| (u.as_str().to_string(), Span::of(&u, off)));
            Expr::Quantity { value, unit, span }
        }
        Rule::ident => Expr::Name(ident(p, off)),
        Rule::string => Expr::Str(string_text(p), span),
        other => unreachable!("not an expression rule: {other:?}"),
    }
}
