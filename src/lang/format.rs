//! `relay fmt`: the canonical layout of a `.relay` file, from its text, keeping every
//! comment, the blank-line groups and the number and unit spellings as written.
//!
//! The formatter works on the characters, not on the AST, so nothing the user wrote can
//! be lost: a line is split into runs of non-blank text (broken only at `{ } [ ] , : =`),
//! strings and a trailing comment. Runs are rejoined with single spaces and canonical
//! spacing around the structural marks; text within a run (`km/s`, `1e-5`, `-2`) is never
//! touched, and no token moves to another line, so the meaning cannot change. Runs of
//! consecutive one-line statements of the same kind are aligned as a table, field by
//! field, and trailing comments of consecutive lines share a column.

/// One piece of a line.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    /// Text without blanks or structural marks (or a whole string).
    Run(String),
    /// One of `{ } [ ] , : =`.
    Mark(char),
}

/// A line cut into pieces, with whether blank space came before each piece.
#[derive(Debug, Clone)]
struct Line {
    indent: usize,
    pieces: Vec<(Piece, bool)>,
    comment: Option<String>,
    /// Column of the comment in the source (for keeping the user's alignment).
    comment_col: usize,
}

const MARKS: &[char] = &['{', '}', '[', ']', ',', ':', '='];

fn cut(line: &str) -> Line {
    use crate::lang::scan::{Kind, scan};
    let indent = line.len() - line.trim_start().len();
    let mut pieces = Vec::new();
    let mut comment = None;
    let mut comment_col = 0;
    let mut run = String::new();
    let mut blank_before = false;
    let mut prev_end = 0;
    let flush = |run: &mut String, pieces: &mut Vec<(Piece, bool)>, blank: &mut bool| {
        if !run.is_empty() {
            pieces.push((Piece::Run(std::mem::take(run)), *blank));
            *blank = false;
        }
    };
    // An `expect`'s comparison is a piece of its own, spaced (`pickup>=40%` is
    // `pickup >= 40%`).
    let expect_line = line.trim_start().starts_with("expect");
    let is_comparison = |run: &str| matches!(run, "<" | ">" | "<=" | ">=");
    for lx in scan(line) {
        let gap = lx.start > prev_end;
        let joins_comparison = lx.kind == Kind::Mark('=') && !gap;
        if expect_line && is_comparison(&run) && !joins_comparison {
            flush(&mut run, &mut pieces, &mut blank_before);
            blank_before = true;
        }
        if gap {
            flush(&mut run, &mut pieces, &mut blank_before);
            blank_before = true;
        }
        prev_end = lx.end;
        let text = &line[lx.start..lx.end];
        match lx.kind {
            Kind::Comment => {
                flush(&mut run, &mut pieces, &mut blank_before);
                comment = Some(text.trim_end().to_string());
                comment_col = line[..lx.start].chars().count();
                break;
            }
            // The colons of an epoch's clock (`2031-03-20T12:00:00`) are part of its run.
            Kind::Mark(':')
                if in_clock(&run) && line[lx.end..].starts_with(|d: char| d.is_ascii_digit()) =>
            {
                run.push(':')
            }
            Kind::Mark(c @ ('<' | '>')) if expect_line => {
                flush(&mut run, &mut pieces, &mut blank_before);
                blank_before = true;
                run.push(c);
            }
            // `<=` and `>=` of an `expect` are one comparison, not a run and an `=`.
            Kind::Mark('=') if !gap && (run.ends_with('<') || run.ends_with('>')) => run.push('='),
            Kind::Mark(c) if MARKS.contains(&c) => {
                flush(&mut run, &mut pieces, &mut blank_before);
                pieces.push((Piece::Mark(c), blank_before));
                blank_before = false;
            }
            // Words, numbers, strings (whole) and other marks join the run.
            _ => run.push_str(text),
        }
    }
    flush(&mut run, &mut pieces, &mut blank_before);
    Line {
        indent,
        pieces,
        comment,
        comment_col,
    }
}

/// Whether `run` is an epoch up to its clock's hours or minutes (`2031-03-20T12`).
fn in_clock(run: &str) -> bool {
    let b = run.as_bytes();
    b.len() >= 13
        && b[4] == b'-'
        && b[7] == b'-'
        && b[10] == b'T'
        && b[..10]
            .iter()
            .enumerate()
            .all(|(k, c)| k == 4 || k == 7 || c.is_ascii_digit())
        && b[11..].iter().all(|c| c.is_ascii_digit() || *c == b':')
}

/// The pieces joined with canonical spacing.
fn join(pieces: &[(Piece, bool)]) -> String {
    let mut out = String::new();
    let mut prev: Option<&Piece> = None;
    for (p, blank) in pieces {
        let space = match (prev, p) {
            (None, _) => false,
            (_, Piece::Mark(',' | ':' | ']')) => false,
            (Some(Piece::Mark('[')), _) => false,
            (Some(Piece::Mark('{')), Piece::Mark('}')) => false,
            (_, Piece::Mark('{' | '}' | '=')) => true,
            (Some(Piece::Mark('{' | ',' | ':' | '=')), _) => true,
            (_, Piece::Mark('[')) => true,
            (Some(Piece::Mark(']' | '}')), _) => true,
            (Some(Piece::Run(_)), Piece::Run(_)) => *blank,
            _ => *blank,
        };
        if space {
            out.push(' ');
        }
        match p {
            Piece::Run(s) => out.push_str(s),
            Piece::Mark(c) => out.push(*c),
        }
        prev = Some(p);
    }
    out
}

/// Depth change of brackets over a line's pieces.
fn depth_change(pieces: &[(Piece, bool)]) -> i64 {
    pieces
        .iter()
        .map(|(p, _)| match p {
            Piece::Mark('{' | '[') => 1,
            Piece::Mark('}' | ']') => -1,
            _ => 0,
        })
        .sum()
}

/// The cells of a one-line statement with a block: the part up to `{`, then each field
/// with its comma. None if the line is not of that shape.
fn cells(pieces: &[(Piece, bool)]) -> Option<Vec<String>> {
    let open = pieces.iter().position(|(p, _)| *p == Piece::Mark('{'))?;
    let last = pieces.last()?;
    if last.0 != Piece::Mark('}') || depth_change(pieces) != 0 {
        return None;
    }
    let mut out = vec![join(&pieces[..open])];
    let mut depth = 0;
    let mut start = open + 1;
    let inner = &pieces[..pieces.len() - 1];
    for (k, (p, _)) in inner.iter().enumerate().skip(open + 1) {
        match p {
            Piece::Mark('{' | '[') => depth += 1,
            Piece::Mark('}' | ']') => depth -= 1,
            Piece::Mark(',') if depth == 0 => {
                out.push(join(&inner[start..=k]));
                start = k + 1;
            }
            _ => {}
        }
    }
    if start < inner.len() {
        out.push(join(&inner[start..]));
    }
    Some(out)
}

/// The first word of a line (its statement keyword), if any.
fn keyword(pieces: &[(Piece, bool)]) -> Option<&str> {
    match pieces.first() {
        Some((Piece::Run(s), _)) => Some(s.as_str()),
        _ => None,
    }
}

/// Formats a whole file. A file whose first line ends in CRLF keeps CRLF line endings.
pub fn format(text: &str) -> String {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let formatted = format_lf(text);
    let crlf = text.find('\n').is_some_and(|i| text[..i].ends_with('\r'));
    if crlf {
        formatted.replace('\n', "\r\n")
    } else {
        formatted
    }
}

/// [`format`] with LF line endings.
fn format_lf(text: &str) -> String {
    if text.len() <= GROUP_BYTES {
        return format_group(text);
    }
    // A long text is formatted a group at a time, split at blank lines outside every
    // block: tables and comment columns never cross a blank line, so the result is the
    // same, and the memory stays near the text's own size.
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut push = |group: &str| {
        let f = format_group(group);
        if !f.is_empty() {
            if !out.is_empty() {
                out.push('\n');
            }
            out.push_str(&f);
        }
    };
    let (mut start, mut offset, mut depth) = (0, 0, 0i64);
    for line in text.split_inclusive('\n') {
        let body = line.trim_end_matches(['\n', '\r']);
        if body.trim().is_empty() && depth == 0 && offset - start >= GROUP_BYTES {
            push(&text[start..offset]);
            start = offset;
        }
        depth = (depth + depth_change(&cut(body).pieces)).max(0);
        offset += line.len();
    }
    push(&text[start..]);
    out
}

/// Texts longer than this are formatted in groups, bytes.
const GROUP_BYTES: usize = 256 * 1024;

/// [`format`] of a text in one piece.
fn format_group(text: &str) -> String {
    let lines: Vec<Line> = text.lines().map(cut).collect();
    // Code of each line, with indentation: top-level lines start at column 0, lines
    // inside brackets keep the user's indentation (at least 4 spaces).
    let mut code: Vec<String> = Vec::with_capacity(lines.len());
    let mut depth_before: Vec<i64> = Vec::with_capacity(lines.len());
    let mut depth = 0i64;
    for l in &lines {
        depth_before.push(depth);
        let starts_closed = matches!(l.pieces.first(), Some((Piece::Mark('}' | ']'), _)));
        let body = join(&l.pieces);
        let indent = if depth > 0 && !body.is_empty() {
            let want = if starts_closed && depth == 1 { 0 } else { 4 };
            " ".repeat(l.indent.max(want).min(80))
        } else {
            String::new()
        };
        code.push(format!("{indent}{body}"));
        depth = (depth + depth_change(&l.pieces)).max(0);
    }
    // Tables: consecutive one-line block statements of the same keyword and the same
    // fields in the same order.
    let signature = |c: &[String]| -> Vec<String> {
        c.iter()
            .skip(1)
            .map(|f| f.split(':').next().unwrap_or("").trim().to_string())
            .collect()
    };
    let mut k = 0;
    while k < lines.len() {
        let kw = keyword(&lines[k].pieces).map(str::to_string);
        let first = cells(&lines[k].pieces).map(|c| signature(&c));
        let mut end = k;
        let mut table = Vec::new();
        while end < lines.len()
            && kw.is_some()
            && keyword(&lines[end].pieces) == kw.as_deref()
            && !code[end].starts_with(' ')
            && let Some(c) = cells(&lines[end].pieces)
            && Some(signature(&c)) == first
        {
            table.push(c);
            end += 1;
        }
        if table.len() >= 2 {
            let cols = table.iter().map(Vec::len).max().unwrap_or(0);
            let mut widths = vec![0usize; cols];
            for row in &table {
                for (c, cell) in row.iter().enumerate() {
                    if c + 1 < row.len() {
                        widths[c] = widths[c].max(cell.chars().count());
                    }
                }
            }
            for (r, row) in table.iter().enumerate() {
                let mut s = String::new();
                for (c, cell) in row.iter().enumerate() {
                    s.push_str(cell);
                    if c + 1 < row.len() {
                        let pad = widths[c] - cell.chars().count();
                        s.push_str(&" ".repeat(pad + 1));
                        if c == 0 {
                            s.push_str("{ ");
                        }
                    }
                }
                if row.len() == 1 {
                    s.push_str(" {");
                }
                s.push_str(" }");
                code[k + r] = s;
            }
            k = end;
        } else {
            k += 1;
        }
    }
    // Trailing comments: consecutive lines with code and a comment share a column, the
    // user's if it still clears every line's code, else two spaces past the longest.
    let mut out_lines: Vec<String> = Vec::with_capacity(lines.len());
    let mut k = 0;
    while k < lines.len() {
        let trailing = |j: usize| lines[j].comment.is_some() && !code[j].trim().is_empty();
        if !trailing(k) {
            let line = match &lines[k].comment {
                Some(c) => {
                    let indent = if code[k].is_empty() && depth_before[k] > 0 {
                        " ".repeat(lines[k].indent.max(4))
                    } else {
                        String::new()
                    };
                    format!("{indent}{c}")
                }
                None => code[k].clone(),
            };
            out_lines.push(line);
            k += 1;
            continue;
        }
        let mut end = k;
        while end < lines.len() && trailing(end) {
            end += 1;
        }
        let widest = (k..end).map(|j| code[j].chars().count()).max().unwrap_or(0);
        let asked = (k..end).map(|j| lines[j].comment_col).max().unwrap_or(0);
        let col = if asked >= widest + 2 {
            asked
        } else {
            widest + 2
        };
        for j in k..end {
            let pad = col - code[j].chars().count();
            out_lines.push(format!(
                "{}{}{}",
                code[j],
                " ".repeat(pad),
                lines[j].comment.as_deref().unwrap_or("")
            ));
        }
        k = end;
    }
    // Blank lines: groups kept, runs collapsed to one, none at the ends.
    let mut out = String::new();
    let mut blank = false;
    for l in out_lines {
        let l = l.trim_end().to_string();
        if l.is_empty() {
            blank = !out.is_empty();
            continue;
        }
        if blank {
            out.push('\n');
            blank = false;
        }
        out.push_str(&l);
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::format;

    #[test]
    fn regress_spacing_tables_and_comments() {
        let text = "use std/earth\n\n\n\nstation S1 {a:8946.5 km,u: 45 deg , mass :990 kg}   # one\nstation S22 { a: 17913 km, u: 45 deg, mass: 990 kg }  # two\nlet x=2 * (r1+ 1 km)\nlimit vrel 0.7 km / s\n";
        let got = format(text);
        let want = "use std/earth\n\nstation S1  { a: 8946.5 km, u: 45 deg, mass: 990 kg }  # one\nstation S22 { a: 17913 km,  u: 45 deg, mass: 990 kg }  # two\nlet x = 2 * (r1+ 1 km)\nlimit vrel 0.7 km / s\n";
        assert_eq!(got, want);
        assert_eq!(format(&got), got, "idempotent");
    }

    #[test]
    fn epochs_keep_their_clock() {
        let text = "set epoch   2031-03-20T12:00:00.5   UTC\neject A to S2 at 2031-03-20T13:00 TDB tof 5 h\npayload A {mass:1 kg,at:S1}\n";
        let want = "set epoch 2031-03-20T12:00:00.5 UTC\neject A to S2 at 2031-03-20T13:00 TDB tof 5 h\npayload A { mass: 1 kg, at: S1 }\n";
        assert_eq!(format(text), want);
    }

    #[test]
    fn a_long_text_formats_as_one_piece_would() {
        let block = "station S1 {a:8946.5 km,u: 45 deg , mass :990 kg}   # one\nstation S22 { a: 17913 km, u: 45 deg, mass: 990 kg }  # two\n\n\nnetwork V {\n  spacing: dv,   # inside\n\n  first: 7000 km }\n# a note\n\n";
        let text = block.repeat(super::GROUP_BYTES / block.len() * 3);
        assert!(text.len() > 2 * super::GROUP_BYTES);
        assert_eq!(format(&text), super::format_group(&text));
    }
}
