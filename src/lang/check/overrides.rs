//! Overrides: `let` constants given other values by the caller (the Python package's
//! `relay.run(path, spacing="0.6 km/s")`), checked for their unit like any expression.

use super::*;

/// One override: its name, its own source text `NAME = EXPR`, and its parsed value.
#[derive(Clone)]
pub(super) struct Override {
    name: String,
    src: SourceFile,
    expr: Expr,
    used: bool,
}

impl Checker<'_> {
    /// Parses the overrides; a syntax error in one is reported in its own text.
    pub(super) fn set_overrides(&mut self, given: &[(String, String)]) -> Result<(), Vec<Problem>> {
        let mut problems = Vec::new();
        for (name, value) in given {
            // The override's own text, so that a diagnostic points into it.
            let prefix = format!("{name} = ");
            let text = format!("{prefix}{value}");
            let src = source_file(&format!("<override {name}>"), &text);
            match syntax::parse_expr(value) {
                Ok(expr) => self.overrides.push(Override {
                    name: name.clone(),
                    src,
                    expr: shift(expr, prefix.len()),
                    used: false,
                }),
                Err(e) => problems.push(
                    err(
                        &src,
                        Code::Syntax,
                        Span {
                            start: prefix.len() + e.span.start,
                            end: prefix.len() + e.span.end.max(e.span.start + 1),
                        },
                        format!("the override of `{name}` is not a value: {}", e.message),
                        "here",
                    )
                    .with_help("write a number with its unit, such as \"0.6 km/s\" or \"12\""),
                ),
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }

    /// The value of `let id` given the script's value `scripted`: an override's, if one
    /// names it (and has the same unit).
    pub(super) fn overridden(&mut self, id: &Ident, scripted: Quantity) -> Option<Quantity> {
        let Some(k) = self.overrides.iter().position(|o| o.name == id.name) else {
            return Some(scripted);
        };
        self.overrides[k].used = true;
        let o = self.overrides[k].clone();
        let q = self.push(self.eval(&o.src, &o.expr))?;
        if q.dim != scripted.dim {
            let p = err(
                &o.src,
                Code::Dimension,
                o.expr.span(),
                format!(
                    "`{}` is {} in the script, but the override is {}",
                    id.name, scripted.dim, q.dim
                ),
                "wrong unit",
            )
            .with_help(format!(
                "give {} such as {}",
                scripted.dim.describe().0,
                scripted.dim.describe().1
            ));
            self.problems.push(p);
            return None;
        }
        Some(q)
    }

    /// An override that names no `let` of the script is an error.
    pub(super) fn unused_overrides(&mut self) {
        let mut names: Vec<String> = self.program.lets.keys().cloned().collect();
        names.sort();
        for o in self.overrides.iter().filter(|o| !o.used) {
            let p = err(
                &o.src,
                Code::UnknownName,
                Span {
                    start: 0,
                    end: o.name.len(),
                },
                format!("the script has no `let {}` to override", o.name),
                "not a constant of the script",
            )
            .with_help(
                match did_you_mean(&o.name, names.iter().map(String::as_str)) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None if names.is_empty() => {
                        "the script has no `let` constants to override".into()
                    }
                    None => {
                        let shown: Vec<String> =
                            names.iter().take(20).map(|n| format!("`{n}`")).collect();
                        format!(
                            "overrides replace `let` constants; the script's are: {}",
                            shown.join(", ")
                        )
                    }
                },
            );
            self.problems.push(p);
        }
    }
}

/// `e` with every span moved `by` bytes right.
fn shift(e: Expr, by: usize) -> Expr {
    let mv = |s: Span| Span {
        start: s.start + by,
        end: s.end + by,
    };
    match e {
        Expr::Quantity { value, unit, span } => Expr::Quantity {
            value,
            unit: unit.map(|(u, s)| (u, mv(s))),
            span: mv(span),
        },
        Expr::Name(id) => Expr::Name(Ident {
            name: id.name,
            span: mv(id.span),
        }),
        Expr::Str(t, s) => Expr::Str(t, mv(s)),
        Expr::Neg(x, s) => Expr::Neg(Box::new(shift(*x, by)), mv(s)),
        Expr::Bin { op, lhs, rhs, span } => Expr::Bin {
            op,
            lhs: Box::new(shift(*lhs, by)),
            rhs: Box::new(shift(*rhs, by)),
            span: mv(span),
        },
    }
}
