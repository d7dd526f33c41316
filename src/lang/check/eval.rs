//! Evaluation of quantities: arithmetic with units, dimensions, counts and words.

use super::*;

impl Checker<'_> {
    /// Evaluates an expression.
    pub fn eval(&self, src: &SourceFile, e: &Expr) -> Result<Quantity, Problem> {
        match e {
            Expr::Quantity { value, unit, span } => {
                if !value.is_finite() {
                    return Err(
                        err(src, Code::Number, *span, "number out of range", "too large")
                            .with_help("write a finite number, such as 3.986e5"),
                    );
                }
                match unit {
                    None => Ok(Quantity {
                        value: *value,
                        dim: Dim::NONE,
                    }),
                    Some((u, us)) => match parse_unit(u) {
                        Ok((f, _)) if !(value * f).is_finite() => Err(err(
                            src,
                            Code::Overflow,
                            *span,
                            format!("{value:e} {u} overflows in base units"),
                            "too large",
                        )
                        .with_help("the largest number relay holds is about 1.8e308 in base units (km, s, kg, rad)")),
                        Ok((f, dim)) => Ok(Quantity {
                            value: value * f,
                            dim,
                        }),
                        Err(msg) => {
                            let names = unit_names();
                            let help = match did_you_mean(u, names.iter().copied()) {
                                Some(s) => {
                                    format!("did you mean `{s}`? known units: {}", names.join(", "))
                                }
                                None => format!("known units: {}", names.join(", ")),
                            };
                            Err(err(src, Code::Unit, *us, msg, "not a unit").with_help(help))
                        }
                    },
                }
            }
            Expr::Name(id) => match self.program.lets.get(&id.name) {
                Some(q) => Ok(*q),
                None if is_unit_word(&id.name) => Err(err(
                    src,
                    Code::UnknownName,
                    id.span,
                    format!("`{}` here is a name, not a unit", id.name),
                    "a name, not a unit",
                )
                .with_help(format!(
                    "a unit follows its number without spaces around `/`: write e.g. `0.7 km/{}`",
                    id.name
                ))),
                None => {
                    Err(self.unknown(id, "quantity", self.program.lets.keys().map(String::as_str)))
                }
            },
            Expr::Str(_, span) => Err(err(
                src,
                Code::Type,
                *span,
                "a string is not a quantity",
                "string",
            )
            .with_help("write a number with a unit, such as `10 kg`")),
            Expr::Neg(inner, _) => {
                let q = self.eval(src, inner)?;
                Ok(Quantity {
                    value: -q.value,
                    ..q
                })
            }
            Expr::Bin { .. } => {
                // A chain `a + b + c ...` is a left spine: walk it in a loop, not by recursion.
                let mut spine = Vec::new();
                let mut left = e;
                while let Expr::Bin { op, lhs, rhs, span } = left {
                    spine.push((*op, &**rhs, *span));
                    left = lhs;
                }
                let mut acc = self.eval(src, left)?;
                for (op, rhs, span) in spine.into_iter().rev() {
                    let b = self.eval(src, rhs)?;
                    if let (BinOp::Div | BinOp::Mul, Expr::Name(id)) = (op, rhs)
                        && is_unit_word(&id.name)
                    {
                        self.lints.borrow_mut().push(
                            Problem::warning(
                                Code::SpacedUnit,
                                src,
                                id.span,
                                format!(
                                    "this uses the quantity `{}`, not the unit `{}`",
                                    id.name, id.name
                                ),
                                "the `let` binding, not a unit",
                            )
                            .with_help(format!(
                                "for the unit write it without spaces, such as `km/{}`; to keep the binding, rename it",
                                id.name
                            )),
                        );
                    }
                    acc = self.binary(op, acc, b, span, rhs.span())?;
                }
                Ok(acc)
            }
        }
    }

    /// One arithmetic step, with units checked and overflow named.
    pub(super) fn binary(
        &self,
        op: BinOp,
        a: Quantity,
        b: Quantity,
        span: Span,
        rhs_span: Span,
    ) -> Result<Quantity, Problem> {
        let src = &self.src.clone();
        let q = match op {
            BinOp::Add | BinOp::Sub => {
                if a.dim != b.dim {
                    return Err(err(
                        src,
                        Code::Dimension,
                        span,
                        format!("cannot add {} and {}", a.dim, b.dim),
                        "mismatched dimensions",
                    )
                    .with_help("both sides of + and - need the same kind of unit"));
                }
                let v = if op == BinOp::Add {
                    a.value + b.value
                } else {
                    a.value - b.value
                };
                Quantity {
                    value: v,
                    dim: a.dim,
                }
            }
            BinOp::Mul => Quantity {
                value: a.value * b.value,
                dim: a.dim.times(b.dim),
            },
            BinOp::Div => {
                if b.value == 0.0 {
                    return Err(err(src, Code::Number, rhs_span, "division by zero", "zero")
                        .with_help("divide by a non-zero quantity"));
                }
                Quantity {
                    value: a.value / b.value,
                    dim: a.dim.per(b.dim),
                }
            }
        };
        if !q.value.is_finite() {
            return Err(err(
                src,
                Code::Overflow,
                span,
                "this arithmetic overflows: the result is too large for a number",
                "overflows",
            )
            .with_help(
                "the largest number relay holds is about 1.8e308 in base units (km, s, kg, rad)",
            ));
        }
        Ok(q)
    }

    pub(super) fn unknown<'a>(
        &self,
        id: &Ident,
        what: &str,
        candidates: impl IntoIterator<Item = &'a str>,
    ) -> Problem {
        let src = &self.src.clone();
        let of_refused_network = || {
            let stem = id.name.trim_end_matches(|c: char| c.is_ascii_digit());
            stem.len() < id.name.len() && self.refused_networks.contains(stem)
        };
        if self.refused.contains(&id.name) || of_refused_network() {
            return err(
                src,
                Code::UnknownName,
                id.span,
                format!("{} was declared with an error", id.name),
                "declared with an error",
            )
            .quieted();
        }
        // A suggestion looks at most this many names, and a list shows at most 20: a
        // huge script with many errors stays fast and its messages short.
        const LOOK: usize = 5000;
        // In name order, so that the same script gives the same message on every run.
        let mut c: Vec<&str> = candidates.into_iter().take(LOOK + 1).collect();
        c.sort_unstable();
        let help = match did_you_mean(&id.name, c.iter().take(LOOK).copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None if c.is_empty() => {
                format!("no {what} is defined yet: declare it before this line")
            }
            None if c.len() > 20 => format!("defined: {}, ...", c[..20].join(", ")),
            None => format!("defined: {}", c.join(", ")),
        };
        err(
            src,
            Code::UnknownName,
            id.span,
            format!("unknown {what} `{}`", id.name),
            format!("not a defined {what}"),
        )
        .with_help(help)
    }

    /// Evaluates `e` and checks its dimension.
    pub(super) fn quantity(&self, e: &Expr, dim: Dim, what: &str) -> Result<f64, Problem> {
        let src = &self.src.clone();
        let q = self.eval(src, e).map_err(|p| unit_help_for(p, dim, what))?;
        if q.dim != dim {
            let (name, example) = dim.describe();
            let found = match e {
                _ if q.dim == Dim::NONE => "a number without a unit".to_string(),
                // One number with its unit: the unit as written, and what it is.
                Expr::Quantity {
                    unit: Some((u, _)), ..
                } => match q.dim.describe() {
                    ("a quantity", _) => format!("`{u}`"),
                    (kind, _) => format!("{kind} (`{u}`)"),
                },
                _ => q.dim.to_string(),
            };
            return Err(err(
                src,
                Code::Dimension,
                e.span(),
                format!("{what} needs {name}, found {found}"),
                format!("expected {name}"),
            )
            .with_help(if dim == Dim::NONE {
                format!("write a plain number without a unit, such as {example}")
            } else {
                format!("write it with a unit such as {example}")
            }));
        }
        Ok(q.value)
    }

    pub(super) fn count(&self, e: &Expr, what: &str) -> Result<usize, Problem> {
        self.count_up_to(e, what, MAX_COUNT)
    }

    /// A whole number in `0..=max`; the message names the limit.
    pub(super) fn count_up_to(&self, e: &Expr, what: &str, max: u64) -> Result<usize, Problem> {
        self.count_between(e, what, 0, max)
    }

    /// A whole number in `min..=max`; the messages name the bounds.
    pub(super) fn count_between(
        &self,
        e: &Expr,
        what: &str,
        min: u64,
        max: u64,
    ) -> Result<usize, Problem> {
        let src = &self.src.clone();
        let v = self.quantity(e, Dim::NONE, what)?;
        if v < min as f64 || v.fract() != 0.0 {
            return Err(err(
                src,
                Code::Range,
                e.span(),
                format!("{what} must be a whole number >= {min}, got {v}"),
                "not a count",
            )
            .with_help("write a whole number such as 2"));
        }
        if v > max as f64 {
            return Err(err(
                src,
                Code::Limit,
                e.span(),
                if v < 1e15 {
                    format!("{what} is {v}, over relay's limit of {max}")
                } else {
                    format!("{what} is {v:e}, over relay's limit of {max}")
                },
                "too large",
            )
            .with_help(format!("write a whole number up to {max}")));
        }
        Ok(v as usize)
    }

    /// One word of a keyword set, by its spelling.
    pub(super) fn keyword<K: Keyword>(&self, v: &Value) -> Result<K, Problem> {
        let src = &self.src.clone();
        let words = K::words();
        if let Value::Expr(Expr::Name(id)) = v
            && let Some(k) = K::renamed(&id.name)
        {
            return Ok(k);
        }
        let w = self.word(v, K::WHAT, &words)?;
        K::parse(w).ok_or_else(|| {
            err(
                src,
                Code::Value,
                v.span(),
                format!("not a {}", K::WHAT),
                "unknown choice",
            )
            .with_help(format!("choose one of: {}", words.join(", ")))
        })
    }

    /// A warning when `id` is an old spelling of a `K`: the new word, in the checker's
    /// problems.
    pub(super) fn warn_renamed<K: Keyword>(&mut self, id: &Ident) {
        let Some(now) = K::ALL
            .iter()
            .all(|k| k.word() != id.name)
            .then(|| K::renamed(&id.name))
            .flatten()
        else {
            return;
        };
        let src = self.src.clone();
        self.problems.push(
            Problem::warning(
                Code::Renamed,
                &src,
                id.span,
                format!("`{}` is now written `{}`", id.name, now.word()),
                "old spelling",
            )
            .with_help(format!(
                "write `{}`; the old spelling is still read as it",
                now.word()
            )),
        );
    }

    /// A keyword written as a name (`optimize energy`, `traffic staggered`).
    pub(super) fn keyword_name<K: Keyword>(&self, id: &Ident) -> Result<K, Problem> {
        K::parse(&id.name).ok_or_else(|| self.unknown(id, K::WHAT, K::words()))
    }

    pub(super) fn word<'a>(
        &self,
        v: &'a Value,
        what: &str,
        choices: &[&str],
    ) -> Result<&'a str, Problem> {
        let src = &self.src.clone();
        match v {
            Value::Expr(Expr::Name(id)) if choices.contains(&id.name.as_str()) => Ok(&id.name),
            Value::Expr(Expr::Name(id)) => Err(err(
                src,
                Code::Value,
                id.span,
                format!("`{}` is not a valid {what}", id.name),
                "unknown choice",
            )
            .with_help(match did_you_mean(&id.name, choices.iter().copied()) {
                Some(s) => format!("did you mean `{s}`? choose one of: {}", choices.join(", ")),
                None => format!("choose one of: {}", choices.join(", ")),
            })),
            other => Err(err(
                src,
                Code::Value,
                other.span(),
                format!("{what} must be one of: {}", choices.join(", ")),
                "expected a word",
            )
            .with_help(format!("write one of: {}", choices.join(", ")))),
        }
    }

    pub(super) fn expr_of<'a>(&self, v: &'a Value) -> Result<&'a Expr, Problem> {
        let src = &self.src.clone();
        match v {
            Value::Expr(e) => Ok(e),
            Value::List(_, s) => {
                Err(
                    err(src, Code::Value, *s, "a list is not allowed here", "list")
                        .with_help("lists are for per-station fields of `network`"),
                )
            }
            Value::Epoch(e) => Err(err(
                src,
                Code::Value,
                e.span,
                "an epoch is not allowed here",
                "epoch",
            )
            .with_help(
                "epochs are for `set epoch` and `eject ... at EPOCH`; durations are written `5 h`",
            )),
            Value::Block(_, s) => Err(err(
                src,
                Code::Value,
                *s,
                "a block `{ ... }` is not allowed here",
                "block",
            )
            .with_help("blocks are for `thruster: { isp: 3000 s, thrust: 0.5 N }`")),
        }
    }

    pub(super) fn positive(&mut self, e: &Expr, dim: Dim, what: &str) -> Option<f64> {
        let src = &self.src.clone();
        let v = self.push(self.quantity(e, dim, what))?;
        if v > 0.0 {
            Some(v)
        } else {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    e.span(),
                    format!("{what} must be positive"),
                    "not positive",
                )
                .with_help("use a value greater than zero"),
            );
            None
        }
    }

    pub(super) fn angle(&mut self, map: &HashMap<&str, &BlockField>, name: &str) -> Option<f64> {
        let f = map.get(name)?;
        let r = self
            .expr_of(&f.value)
            .and_then(|e| self.quantity(e, Dim::ANGLE, name));
        self.push(r)
    }
}
