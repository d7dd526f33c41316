//! Where a place in a script stands: the statement it is in, the words before it in that
//! statement, and the block it is inside.

use crate::lang::keyword::{Keyword, Statement};

/// One word or mark of a statement (comments and strings are skipped).
#[derive(Debug, Clone, PartialEq)]
pub enum Token<'a> {
    /// A name or keyword.
    Word(&'a str),
    /// A number.
    Number,
    /// Any other character: `{`, `:`, `,`, `[`, ...
    Mark(char),
}

/// The words before a place, in its statement.
#[derive(Debug)]
pub struct Place<'a> {
    /// The statement's tokens before the place (the word being typed excluded).
    pub before: Vec<Token<'a>>,
    /// The word being typed, up to the place.
    pub partial: &'a str,
}

impl<'a> Place<'a> {
    /// The place at byte `at` of `text`.
    pub fn at(text: &'a str, at: usize) -> Self {
        let at = floor(text, at.min(text.len()));
        let start = statement_start(text, at);
        let head = &text[start..at];
        let partial_len = head
            .chars()
            .rev()
            .take_while(|c| is_word(*c))
            .map(char::len_utf8)
            .sum::<usize>();
        let (body, partial) = head.split_at(head.len() - partial_len);
        Place {
            before: tokens(body),
            partial,
        }
    }

    /// The statement's keyword, if one was written.
    pub fn statement(&self) -> Option<Statement> {
        match self.before.first() {
            Some(Token::Word(w)) => Statement::parse(w),
            _ => None,
        }
    }

    /// The last token before the word being typed.
    pub fn last(&self) -> Option<&Token<'a>> {
        self.before.last()
    }

    /// The last word before the place.
    pub fn last_word(&self) -> Option<&'a str> {
        self.before.iter().rev().find_map(|t| match t {
            Token::Word(w) => Some(*w),
            _ => None,
        })
    }

    /// The innermost open `{` block: the word that names it (`station`, or the field or
    /// setting it is the value of: `thruster`), and whether a `[` list is open in it.
    pub fn block(&self) -> Option<(&'a str, bool)> {
        let mut open: Vec<(usize, char)> = Vec::new();
        for (i, t) in self.before.iter().enumerate() {
            match t {
                Token::Mark(c @ ('{' | '[' | '(')) => open.push((i, *c)),
                Token::Mark('}' | ']' | ')') => {
                    open.pop();
                }
                _ => {}
            }
        }
        let in_list = open.last().is_some_and(|(_, c)| *c == '[');
        let (brace, _) = open.iter().rev().find(|(_, c)| *c == '{')?;
        // `station S1 {`, `set thruster {`, `thruster: {`, `maintain {`: the word that
        // names the block is the statement keyword, unless a field or setting holds it.
        let name = match self.before[..*brace] {
            [.., Token::Word(w), Token::Mark(':')] => w,
            [Token::Word("set"), Token::Word(w)] => w,
            [Token::Word(k), ..] => k,
            _ => return None,
        };
        Some((name, in_list))
    }

    /// The field whose value is being typed inside a block (`at` in `{ at: S`, and
    /// `stations` in `{ stations: [S1, S`).
    pub fn field(&self) -> Option<&'a str> {
        // Each open bracket, and for a `{`, the field whose value follows.
        let mut frames: Vec<(char, Option<&'a str>)> = Vec::new();
        for (i, t) in self.before.iter().enumerate() {
            match t {
                Token::Mark('{') => frames.push(('{', None)),
                Token::Mark(c @ ('[' | '(')) => frames.push((*c, None)),
                Token::Mark('}' | ']' | ')') => {
                    frames.pop();
                }
                Token::Mark(',') => {
                    if let Some(f) = frames.last_mut().filter(|f| f.0 == '{') {
                        f.1 = None;
                    }
                }
                Token::Mark(':') => {
                    if let (Some(f), Some(Token::Word(w))) = (
                        frames.last_mut().filter(|f| f.0 == '{'),
                        i.checked_sub(1).map(|k| &self.before[k]),
                    ) {
                        f.1 = Some(w);
                    }
                }
                _ => {}
            }
        }
        frames.iter().rev().find(|f| f.0 == '{').and_then(|f| f.1)
    }
}

fn floor(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

pub use crate::lang::scan::is_word;

/// The start of the line whose first word is the statement keyword before `at` (the
/// parser's own rule for where statements start), or 0.
fn statement_start(text: &str, at: usize) -> usize {
    let mut end = at;
    loop {
        let line = text[..end].rfind('\n').map_or(0, |i| i + 1);
        let trimmed = text[line..].trim_start_matches([' ', '\t']);
        let word: &str = &trimmed[..trimmed.find(|c| !is_word(c)).unwrap_or(trimmed.len())];
        let is_field = trimmed[word.len()..].trim_start().starts_with(':');
        if (Statement::parse(word).is_some() && !is_field) || line == 0 {
            return line;
        }
        end = line - 1;
    }
}

/// The tokens of `text`, strings and comments skipped.
fn tokens(text: &str) -> Vec<Token<'_>> {
    use crate::lang::scan::{Kind, scan};
    scan(text)
        .filter_map(|l| match l.kind {
            Kind::Word => Some(Token::Word(&text[l.start..l.end])),
            Kind::Number => Some(Token::Number),
            Kind::Mark(c) => Some(Token::Mark(c)),
            Kind::Str | Kind::Comment => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_know_their_statement_block_and_field() {
        let text = "station S1 { a: 1 km }\neject A to ";
        let p = Place::at(text, text.len());
        assert_eq!(p.statement(), Some(Statement::Eject));
        assert_eq!(p.last_word(), Some("to"));
        let text = "station S1 {\n  a: 1 km,\n  thruster: { isp: 3 s, th";
        let p = Place::at(text, text.len());
        assert_eq!(p.partial, "th");
        assert_eq!(p.block(), Some(("thruster", false)));
        let text = "maintain { stations: [S1, ";
        let p = Place::at(text, text.len());
        assert_eq!(p.block(), Some(("maintain", true)));
        assert_eq!(p.field(), Some("stations"));
        let text = "payload A { mass: 1 kg, at: S";
        let p = Place::at(text, text.len());
        assert_eq!(p.field(), Some("at"));
        let text = "payload A { mass: 1 kg, ";
        assert_eq!(Place::at(text, text.len()).field(), None);
        // A comment holding `{` is no block.
        let text = "report # {\n";
        assert_eq!(Place::at(text, text.len()).block(), None);
    }
}
