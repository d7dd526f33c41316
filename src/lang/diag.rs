//! Diagnostics: every problem in a script as a miette report with span, label and help.

use super::code::Code;
use super::syntax::Span;
use miette::{LabeledSpan, NamedSource, Severity, SourceCode};
use std::fmt;
use std::sync::Arc;

/// A source file as diagnostics show it.
pub type SourceFile = Arc<SourceText>;

/// Makes a [`SourceFile`] from a name and its text.
pub fn source_file(name: &str, text: &str) -> SourceFile {
    Arc::new(SourceText(NamedSource::new(
        name,
        Arc::new(text.to_string()),
    )))
}

/// A named source whose diagnostics give columns in characters, as editors and the LSP
/// count them (miette's own count is in bytes: `é😀` would add 4 to every column after).
#[derive(Debug)]
pub struct SourceText(NamedSource<Arc<String>>);

impl SourceText {
    /// The file's name as diagnostics show it.
    pub fn name(&self) -> &str {
        self.0.name()
    }

    /// The file's text.
    pub fn inner(&self) -> &Arc<String> {
        self.0.inner()
    }
}

impl SourceCode for SourceText {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let contents = self
            .0
            .read_span(span, context_lines_before, context_lines_after)?;
        let start = contents.span().offset();
        let text = self.inner().as_str();
        let column = text.get(..start).map_or(contents.column(), |before| {
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            before[line_start..].chars().count()
        });
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name().to_string(),
            contents.data(),
            *contents.span(),
            contents.line(),
            column,
            contents.line_count(),
        )))
    }
}

/// One problem found in a script (an error, or a warning after `simulate`).
#[derive(Debug, Clone)]
pub struct Problem {
    /// Error or warning.
    pub severity: Severity,
    /// A stable code such as `relay::unknown_name`.
    pub code: Code,
    /// The headline.
    pub message: String,
    /// What the span is.
    pub label: String,
    /// How to fix it.
    pub help: Option<String>,
    /// Where.
    pub span: Span,
    /// In which file.
    pub src: SourceFile,
    /// More labelled places in the same file.
    extra: Vec<(Span, String)>,
    /// What a warning is about (a transfer such as `S4 -> S5`), for grouping many alike.
    pub topic: Option<String>,
    /// A consequence of another problem (a reference to a name whose declaration had an
    /// error): it keeps the check failing but is never shown, so one mistake gives one
    /// diagnostic.
    pub quiet: bool,
}

impl Problem {
    /// An error.
    pub fn error(
        code: Code,
        src: &SourceFile,
        span: Span,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> Self {
        Self {
            severity: Severity::Error,
            code,
            message: clip_words(message.into()),
            label: clip_words(label.into()),
            help: None,
            span,
            src: src.clone(),
            topic: None,
            extra: Vec::new(),
            quiet: false,
        }
    }

    /// A warning.
    pub fn warning(
        code: Code,
        src: &SourceFile,
        span: Span,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> Self {
        Self {
            severity: Severity::Warning,
            ..Self::error(code, src, span, message, label)
        }
    }

    /// Sets what the warning is about, so that many alike are grouped in the text.
    pub fn with_topic(mut self, topic: impl Into<String>) -> Self {
        self.topic = Some(topic.into());
        self
    }

    /// Adds a second labelled place in the same file.
    pub fn with_label(mut self, span: Span, label: impl Into<String>) -> Self {
        self.extra.push((span, clip_words(label.into())));
        self
    }

    /// The labelled places besides the main one.
    pub fn extra(&self) -> &[(Span, String)] {
        &self.extra
    }

    /// Adds a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(clip_words(help.into()));
        self
    }

    /// Marks the problem as a consequence of another one, not shown.
    pub fn quieted(mut self) -> Self {
        self.quiet = true;
        self
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The longest word (a name, a number) a diagnostic's text shows whole, in characters.
const MAX_WORD_CHARS: usize = 64;

/// `name` as a message shows it: a very long one cut to its start, with its length.
pub fn clip_name(name: &str) -> String {
    let n = name.chars().count();
    if n <= MAX_WORD_CHARS {
        return name.to_string();
    }
    let head: String = name.chars().take(MAX_WORD_CHARS - 16).collect();
    format!("{head}… ({n} characters)")
}

/// Numbers of more characters than this are shown in exponent form (`1e300`).
const MAX_NUMBER_CHARS: usize = 24;

/// A word shown otherwise: a long number in exponent form, a long name clipped.
fn reshape(w: &str) -> Option<String> {
    if w.len() > MAX_NUMBER_CHARS
        && let Ok(v) = w.parse::<f64>()
    {
        return Some(format!("{v:e}"));
    }
    (w.len() > MAX_WORD_CHARS && w.chars().count() > MAX_WORD_CHARS).then(|| clip_name(w))
}

/// `text` with every word longer than [`MAX_WORD_CHARS`] clipped by [`clip_name`] and
/// every long number in exponent form, so that a huge name or number written in a script
/// is never echoed whole.
fn clip_words(text: String) -> String {
    let long = |w: &str| reshape(w).is_some();
    if !text
        .split(|c: char| c.is_whitespace() || c == '`')
        .any(long)
    {
        return text;
    }
    let mut out = String::with_capacity(MAX_WORD_CHARS * 4);
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match reshape(word) {
            Some(r) => out.push_str(&r),
            None => out.push_str(word),
        }
        word.clear();
    };
    for c in text.chars() {
        if c.is_whitespace() || c == '`' {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Problem {}

impl miette::Diagnostic for Problem {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code.as_str()))
    }

    fn severity(&self) -> Option<Severity> {
        Some(self.severity)
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&*self.src)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let at = |s: Span| miette::SourceSpan::new(s.start.into(), s.len());
        let primary = LabeledSpan::new_primary_with_span(Some(self.label.clone()), at(self.span));
        let extra = self
            .extra()
            .iter()
            .map(move |(s, l)| LabeledSpan::new_with_span(Some(l.clone()), at(*s)));
        Some(Box::new(std::iter::once(primary).chain(extra)))
    }
}

/// The most diagnostics one run prints; the rest are counted.
pub const MAX_SHOWN: usize = 50;

/// The longest stretch of a source line a diagnostic quotes; longer lines are clipped
/// around the span.
const MAX_QUOTED_CHARS: usize = 160;

/// The 1-based line and column (in characters) of a byte offset.
pub fn line_col(src: &SourceFile, offset: usize) -> (usize, usize) {
    let text = src.inner().as_str();
    let offset = floor_char(text, offset.min(text.len()));
    let before = &text[..offset];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// `i` moved back to the nearest character boundary of `text`.
pub(crate) fn floor_char(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The problem with its source cut down to the lines it quotes, each clipped to a window
/// around the span, so a huge file or a very long line is never printed whole (and
/// rendering stays fast). Line numbers stay those of the file.
fn clipped(p: &Problem) -> Problem {
    let text = p.src.inner().as_str();
    let lo = floor_char(text, p.span.start.min(text.len()));
    let hi = floor_char(text, p.span.end.min(text.len()).max(lo));
    let mut places: Vec<(usize, usize)> = vec![(lo, hi)];
    places.extend(p.extra().iter().map(|(s, _)| {
        let a = floor_char(text, s.start.min(text.len()));
        (a, floor_char(text, s.end.min(text.len()).max(a)))
    }));
    let window_lo = places.iter().map(|x| x.0).min().unwrap_or(0);
    let window_hi = places.iter().map(|x| x.1).max().unwrap_or(0);
    // Whole lines from one before the first place to one after the last.
    let line_start = |i: usize| text[..i].rfind('\n').map_or(0, |k| k + 1);
    let line_end = |i: usize| text[i..].find('\n').map_or(text.len(), |k| i + k);
    let mut from = line_start(window_lo);
    if from > 0 {
        from = line_start(from - 1);
    }
    let mut to = line_end(window_hi);
    if to < text.len() {
        to = line_end(to + 1);
    }
    let long_line = text[from..to]
        .lines()
        .any(|l| l.chars().count() > MAX_QUOTED_CHARS);
    if text.len() <= 64 * 1024 && !long_line {
        return p.clone();
    }
    let first_line = text[..from].bytes().filter(|&b| b == b'\n').count();
    // Rebuild the quoted lines, clipping long ones around the span, and map the spans.
    let mut out = String::new();
    let mut shifts: Vec<(usize, usize, isize)> = Vec::new(); // (orig_lo, orig_hi, delta)
    let mut pos = from;
    for line in text[from..to].split_inclusive('\n') {
        let l_end = pos + line.len();
        let body = line.trim_end_matches('\n');
        let (keep_lo, keep_hi) = if body.chars().count() > MAX_QUOTED_CHARS {
            let centre = places
                .iter()
                .find(|(a, _)| *a >= pos && *a <= l_end)
                .map_or(pos, |x| x.0);
            let a = floor_char(text, centre.saturating_sub(MAX_QUOTED_CHARS / 2).max(pos));
            let b = floor_char(text, (a + MAX_QUOTED_CHARS).min(pos + body.len()));
            (a, b)
        } else {
            (pos, pos + body.len())
        };
        if keep_lo > pos {
            out.push_str("… ");
        }
        shifts.push((keep_lo, keep_hi, out.len() as isize - keep_lo as isize));
        out.push_str(&text[keep_lo..keep_hi]);
        if keep_hi < pos + body.len() {
            out.push_str(" …");
        }
        if line.ends_with('\n') {
            out.push('\n');
        }
        pos = l_end;
    }
    let remap = |i: usize| -> usize {
        for &(a, b, d) in &shifts {
            if i >= a && i <= b {
                return (i as isize + d) as usize;
            }
        }
        shifts
            .iter()
            .rev()
            .find(|x| x.1 < i)
            .map_or(0, |x| (x.1 as isize + x.2) as usize)
    };
    let padded = format!("{}{out}", "\n".repeat(first_line));
    let pad = first_line;
    let span = |s: Span| {
        let a = remap(s.start.max(from)) + pad;
        let b = remap(s.end.min(to).max(s.start.max(from))) + pad;
        Span {
            start: a,
            end: b.max(a),
        }
    };
    let mut q = p.clone();
    q.span = span(p.span);
    let moved: Vec<(Span, String)> = p
        .extra()
        .iter()
        .map(|(s, l)| (span(*s), l.clone()))
        .collect();
    q.extra = moved;
    q.src = source_file(p.src.name(), &padded);
    q
}

/// How many warnings of one kind with a topic are shown in full before the rest are
/// summarized.
pub const GROUP_SHOWN: usize = 3;

/// `problems` with the warnings of each kind that have a topic cut to the first
/// [`GROUP_SHOWN`], followed by one warning that counts the rest by topic.
pub fn grouped(problems: &[Problem]) -> Vec<Problem> {
    let mut seen: Vec<(Code, usize)> = Vec::new();
    let mut out = Vec::new();
    let mut rest: Vec<(Code, Vec<&Problem>)> = Vec::new();
    for p in problems {
        if p.is_error() || p.topic.is_none() {
            out.push(p.clone());
            continue;
        }
        let k = match seen.iter().position(|(c, _)| *c == p.code) {
            Some(k) => k,
            None => {
                seen.push((p.code, 0));
                seen.len() - 1
            }
        };
        seen[k].1 += 1;
        if seen[k].1 <= GROUP_SHOWN {
            out.push(p.clone());
        } else {
            match rest.iter_mut().find(|(c, _)| *c == p.code) {
                Some((_, v)) => v.push(p),
                None => rest.push((p.code, vec![p])),
            }
        }
    }
    for (_, left) in rest {
        let mut counts: Vec<(String, usize)> = Vec::new();
        for p in &left {
            let t = p.topic.clone().unwrap_or_default();
            match counts.iter_mut().find(|(x, _)| *x == t) {
                Some((_, n)) => *n += 1,
                None => counts.push((t, 1)),
            }
        }
        counts.sort_by_key(|c| std::cmp::Reverse(c.1));
        let shown: Vec<String> = counts
            .iter()
            .take(8)
            .map(|(t, n)| format!("{t}: {n}"))
            .collect();
        let more = if counts.len() > 8 {
            format!(", and {} more", counts.len() - 8)
        } else {
            String::new()
        };
        let first = left[0];
        // A topic is a transfer (`S4 -> S5`) or a station.
        let by = if counts.iter().all(|(t, _)| t.contains("->")) {
            "transfer"
        } else {
            "station"
        };
        let mut p = Problem::warning(
            first.code,
            &first.src,
            first.span,
            format!(
                "{} more warnings like the ones above, by {by}: {}{more}",
                left.len(),
                shown.join(", ")
            ),
            format!("and {} more", left.len()),
        );
        p.help = Some(format!(
            "{} (`--json` lists every warning)",
            first.help.clone().unwrap_or_default()
        ));
        out.push(p);
    }
    out
}

/// Renders problems as text: with colour and unicode on a terminal, plain otherwise. Many
/// warnings alike are [`grouped`]; at most [`MAX_SHOWN`] are shown, then a count of the rest.
pub fn render(problems: &[Problem], color: bool, width: usize) -> String {
    let problems = &grouped(problems);
    let theme = if color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let handler = miette::GraphicalReportHandler::new_themed(theme).with_width(width);
    let mut out = String::new();
    for p in problems.iter().take(MAX_SHOWN) {
        let _ = handler.render_report(&mut out, &clipped(p));
    }
    if problems.len() > MAX_SHOWN {
        let rest = &problems[MAX_SHOWN..];
        let errors = rest.iter().filter(|p| p.is_error()).count();
        let warnings = rest.len() - errors;
        let mut parts = Vec::new();
        if errors > 0 {
            parts.push(format!(
                "{errors} more error{}",
                if errors == 1 { "" } else { "s" }
            ));
        }
        if warnings > 0 {
            parts.push(format!(
                "{warnings} more warning{}",
                if warnings == 1 { "" } else { "s" }
            ));
        }
        out.push_str(&format!(
            "... and {} not shown (relay shows the first {MAX_SHOWN}; `--json` lists them all)\n",
            parts.join(" and ")
        ));
    }
    out
}
