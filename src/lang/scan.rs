//! The one scanner of a script's words, numbers, strings, comments and marks, for the
//! places that must read half-typed text the grammar rejects: the formatter, the
//! parser's recovery, the editor queries and the REPL's open-brace check.
//!
//! Written by hand: it never fails (every byte belongs to some lexeme or to blank space),
//! which a grammar-driven lexer does not give on text that does not parse.

/// What a lexeme is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A name or keyword: a letter or `_`, then letters, digits and `_`.
    Word,
    /// A digit, then letters, digits and `.` (`8946.5`, `1e`; a sign is a mark).
    Number,
    /// `"..."`, to its closing quote or the end of its line.
    Str,
    /// `#` to the end of its line.
    Comment,
    /// Any other character.
    Mark(char),
}

/// One lexeme: its kind and byte range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lexeme {
    /// What it is.
    pub kind: Kind,
    /// First byte.
    pub start: usize,
    /// One past its last byte.
    pub end: usize,
}

/// Whether `c` continues a word.
pub fn is_word(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The lexemes of `text`, in order; blank space between them is skipped.
pub fn scan(text: &str) -> impl Iterator<Item = Lexeme> + '_ {
    let mut chars = text.char_indices().peekable();
    std::iter::from_fn(move || {
        let (start, c) = loop {
            let (i, c) = chars.next()?;
            if !c.is_whitespace() {
                break (i, c);
            }
        };
        let mut end = start + c.len_utf8();
        let mut take = |chars: &mut std::iter::Peekable<std::str::CharIndices<'_>>,
                        more: &dyn Fn(char) -> bool| {
            while let Some((j, d)) = chars.next_if(|&(_, d)| more(d)) {
                end = j + d.len_utf8();
            }
        };
        let kind = match c {
            '#' => {
                take(&mut chars, &|d| d != '\n');
                Kind::Comment
            }
            '"' => {
                take(&mut chars, &|d| d != '"' && d != '\n');
                if let Some((j, d)) = chars.next_if(|&(_, d)| d == '"') {
                    end = j + d.len_utf8();
                }
                Kind::Str
            }
            c if c.is_ascii_digit() => {
                take(&mut chars, &|d| d.is_ascii_alphanumeric() || d == '.');
                Kind::Number
            }
            c if is_word(c) => {
                take(&mut chars, &is_word);
                Kind::Word
            }
            c => Kind::Mark(c),
        };
        Some(Lexeme { kind, start, end })
    })
}

/// The lexemes of `text` that are code: comments left out.
pub fn code(text: &str) -> impl Iterator<Item = Lexeme> + '_ {
    scan(text).filter(|l| l.kind != Kind::Comment)
}

/// The brackets of `text` outside strings and comments, with their offsets.
pub fn brackets(text: &str) -> impl Iterator<Item = (usize, char)> + '_ {
    scan(text).filter_map(|l| match l.kind {
        Kind::Mark(c @ ('(' | '[' | '{' | ')' | ']' | '}')) => Some((l.start, c)),
        _ => None,
    })
}

/// Every occurrence of the word `name` outside strings and comments.
pub fn occurrences<'a>(text: &'a str, name: &'a str) -> impl Iterator<Item = (usize, usize)> + 'a {
    scan(text)
        .filter(move |l| l.kind == Kind::Word && &text[l.start..l.end] == name)
        .map(|l| (l.start, l.end))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<(Kind, &str)> {
        scan(text)
            .map(|l| (l.kind, &text[l.start..l.end]))
            .collect()
    }

    #[test]
    fn every_kind_with_its_text() {
        assert_eq!(
            kinds("station S1 { a: 8946.5 km } # a \"note\"\nuse \"f.relay\""),
            vec![
                (Kind::Word, "station"),
                (Kind::Word, "S1"),
                (Kind::Mark('{'), "{"),
                (Kind::Word, "a"),
                (Kind::Mark(':'), ":"),
                (Kind::Number, "8946.5"),
                (Kind::Word, "km"),
                (Kind::Mark('}'), "}"),
                (Kind::Comment, "# a \"note\""),
                (Kind::Word, "use"),
                (Kind::Str, "\"f.relay\""),
            ]
        );
    }

    #[test]
    fn an_open_string_ends_at_its_line_and_marks_in_it_do_not_count() {
        assert_eq!(
            kinds("use \"a { b\nx }"),
            vec![
                (Kind::Word, "use"),
                (Kind::Str, "\"a { b"),
                (Kind::Word, "x"),
                (Kind::Mark('}'), "}"),
            ]
        );
        assert_eq!(brackets("a { \"}\" # }\n}").count(), 2);
    }

    #[test]
    fn a_sign_and_non_ascii_are_marks_and_nothing_is_lost() {
        let text = "1e-5 km/s é\t\"x";
        assert_eq!(
            kinds(text),
            vec![
                (Kind::Number, "1e"),
                (Kind::Mark('-'), "-"),
                (Kind::Number, "5"),
                (Kind::Word, "km"),
                (Kind::Mark('/'), "/"),
                (Kind::Word, "s"),
                (Kind::Mark('é'), "é"),
                (Kind::Str, "\"x"),
            ]
        );
        // Every non-blank byte is in exactly one lexeme.
        let covered: usize = scan(text).map(|l| l.end - l.start).sum();
        let blank: usize = text.chars().filter(|c| c.is_whitespace()).count();
        assert_eq!(covered + blank, text.len());
    }

    #[test]
    fn occurrences_are_whole_words_outside_strings_and_comments() {
        let text = "S1 S10 \"S1\" S1 # S1";
        let found: Vec<_> = occurrences(text, "S1").collect();
        assert_eq!(found, vec![(0, 2), (12, 14)]);
    }
}
