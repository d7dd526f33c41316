//! `use`: the standard library and files, each loaded once, cycles reported.

use super::*;

impl Checker<'_> {
    pub(super) fn use_stmt(&mut self, target: &UseTarget, span: Span, dir: Option<&Path>) {
        let src = &self.src.clone();
        match target {
            UseTarget::Std(name) => match self.loader.std(name) {
                Ok(Some((text, file))) => {
                    if !self.loaded.insert(format!("std/{name}")) {
                        return;
                    }
                    if let Some(f) = file {
                        self.program.inputs.push(f);
                    }
                    self.follow_use(span, |c| c.check_file(&format!("std/{name}"), &text, None));
                }
                Err(e) => self.problems.push(
                    err(src, Code::Import, span, format!("cannot load `std/{name}`: {e}"), "here")
                        .with_help("set RELAY_STDLIB to a folder of .relay modules, or unset it to use the built-in library"),
                ),
                Ok(None) => {
                    let names = std_names();
                    let help = match did_you_mean(name, names.iter().copied()) {
                        Some(s) => format!("did you mean `std/{s}`?"),
                        None => format!(
                            "the standard library has: {}",
                            names
                                .iter()
                                .map(|n| format!("std/{n}"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    };
                    self.problems.push(
                        err(
                            src,
                            Code::Import,
                            span,
                            format!("no standard module `std/{name}`"),
                            "not in the standard library",
                        )
                        .with_help(help),
                    );
                }
            },
            UseTarget::Path(p) => {
                let path = dir.map_or_else(|| PathBuf::from(p), |d| d.join(p));
                if crate::files::names_stdin(Path::new(p)) {
                    self.problems.push(
                        err(
                            src,
                            Code::Import,
                            span,
                            "standard input cannot be imported",
                            "standard input",
                        )
                        .with_help(
                            "`use` a file by its path; to run a script from a pipe, give the whole script as `relay run -`",
                        ),
                    );
                    return;
                }
                let canon = path.canonicalize().unwrap_or_else(|_| path.clone());
                if self.import_stack.contains(&canon) {
                    let chain: Vec<String> = self
                        .import_stack
                        .iter()
                        .chain(std::iter::once(&canon))
                        .map(|p| {
                            p.file_name().map_or_else(
                                || p.display().to_string(),
                                |n| n.to_string_lossy().into_owned(),
                            )
                        })
                        .collect();
                    self.problems.push(
                        err(
                            src,
                            Code::Import,
                            span,
                            "import cycle",
                            "imports a file that imports this one",
                        )
                        .with_help(format!("the chain is {}", chain.join(" -> "))),
                    );
                    return;
                }
                if self.loaded.contains(&canon.display().to_string()) {
                    return;
                }
                match self.loader.file(&path) {
                    Ok(text) => self.follow_use(span, |c| {
                        c.check_file(&path.display().to_string(), &text, Some(&path));
                    }),
                    Err(e) => self.problems.push(
                        err(src, Code::Import, span, e, "here")
                            .with_help("paths are relative to the importing file"),
                    ),
                }
            }
        }
    }

    /// Checks an imported file with its `use` statement on the stack.
    pub(super) fn follow_use(&mut self, span: Span, f: impl FnOnce(&mut Self)) {
        let src = &self.src.clone();
        self.use_stack.push(Origin {
            src: src.clone(),
            span,
        });
        f(self);
        self.use_stack.pop();
    }
}
