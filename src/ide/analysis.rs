//! A document checked once: its checker (names, definitions, the files it uses) and its
//! own problems, and what an editor asks of it: where a name is defined, where it is
//! used, the document's outline.

use crate::lang::check::{Checker, FsLoader};
use crate::lang::diag::Problem;
use crate::lang::scan::occurrences;
use crate::lang::syntax::{Span, Stmt};
use std::path::{Path, PathBuf};

static LOADER: FsLoader = FsLoader;

/// A document's analysis.
#[derive(Clone)]
pub struct Analysis {
    /// The name its diagnostics carry.
    pub name: String,
    /// The checker after reading it (traffic not yet generated).
    pub checker: Checker<'static>,
    /// The errors and warnings of the document itself (not of the files it uses).
    pub problems: Vec<Problem>,
}

/// Where a name is defined.
#[derive(Debug, Clone, PartialEq)]
pub enum Defined {
    /// In the document itself.
    Here(Span),
    /// In a file on disk it `use`s: the file's path and text.
    File(PathBuf, String, Span),
    /// In a built-in module (`use std/earth`): the module's name and text.
    Std(String, String, Span),
}

/// An occurrence of a name: in the document (`None`) or in a file it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Occurrence {
    /// The file and its text, when not the document.
    pub file: Option<(PathBuf, std::sync::Arc<String>)>,
    /// Where.
    pub span: Span,
}

/// What an outline entry is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    /// `station`
    Station,
    /// `network`
    Network,
    /// `payload`
    Payload,
    /// `let`
    Let,
}

/// One entry of a document's outline.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    /// The name.
    pub name: String,
    /// What it is.
    pub kind: SymbolKind,
    /// The whole statement.
    pub span: Span,
    /// The name in it.
    pub name_span: Span,
}

impl Analysis {
    /// Checks `text`, named `name` (at `path`, for its `use`s).
    pub fn new(name: &str, text: &str, path: Option<&Path>) -> Self {
        let mut checker = Checker::new(&LOADER);
        checker.check_file(name, text, path);
        let problems = checker
            .clone()
            .finish()
            .map_or_else(|p| p, |(_, w)| w)
            .into_iter()
            .filter(|p| p.src.name() == name)
            .collect();
        Self {
            name: name.to_string(),
            checker,
            problems,
        }
    }

    /// Where `word` is defined.
    pub fn definition(&self, word: &str) -> Option<Defined> {
        let (file, span) = self.checker.definition(word)?;
        if file == self.name {
            return Some(Defined::Here(span));
        }
        if let Some(module) = file.strip_prefix("std/")
            && !Path::new(&file).exists()
        {
            let text = self.checker.source_of(word)?;
            return Some(Defined::Std(module.to_string(), text, span));
        }
        // A `use`d file: its path is the diagnostic name the checker gave it.
        let path = Path::new(&file).canonicalize().ok()?;
        let text = crate::files::read_source(&path).ok()?;
        Some(Defined::File(path, text, span))
    }

    /// Every occurrence of `word` in `text` (the document, at `me`) and in the files it
    /// uses (directly or not, as read from disk); without the declaration unless
    /// `declaration`.
    pub fn references(
        &self,
        text: &str,
        me: Option<&Path>,
        word: &str,
        declaration: bool,
    ) -> Vec<Occurrence> {
        let skip = (!declaration)
            .then(|| self.checker.definition(word))
            .flatten();
        let keep = |file: &str, span: &Span| skip.as_ref() != Some(&(file.to_string(), *span));
        let spans = |t: &str| -> Vec<Span> {
            occurrences(t, word)
                .map(|(start, end)| Span { start, end })
                .collect()
        };
        let mut out: Vec<Occurrence> = spans(text)
            .into_iter()
            .filter(|s| keep(&self.name, s))
            .map(|span| Occurrence { file: None, span })
            .collect();
        let me = me.and_then(|p| p.canonicalize().ok());
        for path in &self.checker.program.inputs {
            if Some(path) == me.as_ref() {
                continue;
            }
            let Ok(other) = crate::files::read_source(path) else {
                continue;
            };
            let other = std::sync::Arc::new(other);
            let file = path.display().to_string();
            out.extend(
                spans(&other)
                    .into_iter()
                    .filter(|s| keep(&file, s))
                    .map(|span| Occurrence {
                        file: Some((path.clone(), other.clone())),
                        span,
                    }),
            );
        }
        out
    }
}

/// The stations, networks, payloads and `let`s of a document, as its outline.
pub fn outline(text: &str) -> Vec<Symbol> {
    let (stmts, _) = crate::lang::syntax::parse(text);
    stmts
        .iter()
        .filter_map(|st| {
            let (id, kind) = match &st.stmt {
                Stmt::Station(id, _) => (id, SymbolKind::Station),
                Stmt::Network(id, _) => (id, SymbolKind::Network),
                Stmt::Payload(id, _) => (id, SymbolKind::Payload),
                Stmt::Let(id, _) => (id, SymbolKind::Let),
                _ => return None,
            };
            Some(Symbol {
                name: id.name.clone(),
                kind,
                span: st.span,
                name_span: id.span,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "station S1 { a: 8000 km, mass: 1000 kg }\nstation S2 { a: 9000 km, mass: 1000 kg }\npayload P { mass: 10 kg, at: S1 } # S1\neject P to S2 after 10 s tof 3000 s\n";

    #[test]
    fn a_name_is_defined_here_and_used_outside_comments() {
        let a = Analysis::new("m.relay", TEXT, None);
        assert!(a.problems.is_empty(), "{:?}", a.problems);
        assert_eq!(
            a.definition("S1"),
            Some(Defined::Here(Span { start: 8, end: 10 }))
        );
        assert_eq!(a.definition("nothing"), None);
        let with = a.references(TEXT, None, "S1", true);
        let without = a.references(TEXT, None, "S1", false);
        assert_eq!((with.len(), without.len()), (2, 1));
        assert!(with.iter().all(|o| o.file.is_none()));
    }

    #[test]
    fn the_outline_names_every_definition() {
        let o = outline(TEXT);
        let kinds: Vec<_> = o.iter().map(|s| (s.name.as_str(), s.kind)).collect();
        assert_eq!(
            kinds,
            vec![
                ("S1", SymbolKind::Station),
                ("S2", SymbolKind::Station),
                ("P", SymbolKind::Payload)
            ]
        );
    }

    #[test]
    fn only_the_documents_own_problems_are_kept() {
        let a = Analysis::new("m.relay", "station S1 { a: 8000 qq, mass: 1 kg }\n", None);
        assert_eq!(a.problems.len(), 1);
        assert!(
            a.problems[0].message.contains("qq"),
            "{}",
            a.problems[0].message
        );
    }
}
