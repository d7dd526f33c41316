//! Names: lookups of stations and payloads, block fields, definitions and duplicates.

use super::*;

impl Checker<'_> {
    pub(super) fn station_ref(&self, v: &Value) -> Result<usize, Problem> {
        let src = &self.src.clone();
        match v {
            Value::Expr(Expr::Name(id)) => self.station_id(id),
            other => Err(err(
                src,
                Code::Value,
                other.span(),
                "expected a station name",
                "not a station",
            )
            .with_help("write the name of a declared station, such as S1")),
        }
    }

    pub(super) fn payload_id(&self, id: &Ident) -> Result<usize, Problem> {
        let payloads = &self.program.scenario.payloads;
        let found = match self.payload_ids.get(&id.name) {
            Some(&k) if payloads.get(k).is_some_and(|p| p.name == id.name) => Some(k),
            // Traffic inserts payloads, so the index may be stale: search.
            _ => payloads.iter().position(|p| p.name == id.name),
        };
        found.ok_or_else(|| self.unknown(id, "payload", payloads.iter().map(|p| p.name.as_str())))
    }

    /// The stations of a list such as `field: [S2, S3]`: every name resolved, each
    /// problem reported (the help shows `field`); None if any entry failed.
    pub(super) fn station_list(&mut self, items: &[Expr], field: &str) -> Option<Vec<usize>> {
        let src = &self.src.clone();
        let ids: Vec<Option<usize>> = items
            .iter()
            .map(|e| match e {
                Expr::Name(id) => self.push(self.station_id(id)),
                other => {
                    self.problems.push(
                        err(
                            src,
                            Code::Value,
                            other.span(),
                            "expected a station name",
                            "not a station",
                        )
                        .with_help(format!("write `{field}: [S2, S3, S4]`")),
                    );
                    None
                }
            })
            .collect();
        ids.into_iter().collect()
    }

    pub(super) fn station_id(&self, id: &Ident) -> Result<usize, Problem> {
        self.station_ids.get(&id.name).copied().ok_or_else(|| {
            self.unknown(
                id,
                "station",
                self.program
                    .scenario
                    .stations
                    .iter()
                    .map(|s| s.name.as_str()),
            )
        })
    }

    /// Checks field names against the accepted ones and duplicates.
    pub(super) fn fields<'a>(
        &mut self,
        kind: &str,
        fields: &'a [BlockField],
        accepted: &[&str],
    ) -> HashMap<&'a str, &'a BlockField> {
        let src = &self.src.clone();
        let mut map = HashMap::new();
        for f in fields {
            let n = f.name.name.as_str();
            if !accepted.contains(&n) {
                let help = match did_you_mean(n, accepted.iter().copied()) {
                    Some(s) => {
                        format!("did you mean `{s}`? {kind} fields: {}", accepted.join(", "))
                    }
                    None => format!("{kind} fields: {}", accepted.join(", ")),
                };
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        f.name.span,
                        format!("unknown {kind} field `{n}`"),
                        "unknown field",
                    )
                    .with_help(help),
                );
            } else if map.insert(n, f).is_some() {
                self.problems.push(
                    err(
                        src,
                        Code::Duplicate,
                        f.name.span,
                        format!("field `{n}` given twice"),
                        "second time",
                    )
                    .with_help("keep one of them"),
                );
            }
        }
        map
    }

    pub(super) fn required<'a>(
        &mut self,
        map: &HashMap<&str, &'a BlockField>,
        name: &str,
        kind: &str,
        at: Span,
        example: &str,
    ) -> Option<&'a BlockField> {
        let src = &self.src.clone();
        let f = map.get(name).copied();
        if f.is_none() {
            self.problems.push(
                err(
                    src,
                    Code::Missing,
                    at,
                    format!("{kind} needs `{name}`"),
                    format!("no `{name}` here"),
                )
                .with_help(format!("add `{name}: {example}`")),
            );
        }
        f
    }

    /// A required field holding a positive quantity of dimension `dim`.
    pub(super) fn required_positive(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        name: &str,
        kind: &str,
        at: Span,
        example: &str,
        dim: Dim,
    ) -> Option<f64> {
        let f = self.required(map, name, kind, at, example)?;
        let e = self.push(self.expr_of(&f.value))?;
        self.positive(e, dim, name)
    }

    pub(super) fn push<T>(&mut self, r: Result<T, Problem>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(p) => {
                self.problems.push(p);
                None
            }
        }
    }

    /// Records a new station (or payload) name; reports it if the name is taken.
    pub(super) fn register_name(&mut self, id: &Ident, station: bool) -> bool {
        let src = &self.src.clone();
        let taken =
            self.station_spans.contains_key(&id.name) || self.payload_spans.contains_key(&id.name);
        if taken {
            let p = self.duplicate(
                id,
                format!("`{}` is already defined", id.name),
                "defined again here",
                "stations and payloads need distinct names",
            );
            self.problems.push(p);
            return false;
        }
        self.define(id);
        let spans = if station {
            &mut self.station_spans
        } else {
            &mut self.payload_spans
        };
        spans.insert(
            id.name.clone(),
            Origin {
                src: src.clone(),
                span: id.span,
            },
        );
        true
    }

    /// Where `name` (a station, payload or `let`) is defined: the file's name and the span.
    pub fn definition(&self, name: &str) -> Option<(String, Span)> {
        self.defs
            .get(name)
            .map(|d| (d.at.src.name().to_string(), d.at.span))
    }

    /// The text of the file that defines `name`.
    pub fn source_of(&self, name: &str) -> Option<String> {
        self.defs.get(name).map(|d| d.at.src.inner().to_string())
    }

    /// Every defined name (stations, payloads, `let`s).
    pub fn defined_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.defs.keys().cloned().collect();
        v.sort();
        v
    }

    /// Records where a name is defined.
    pub(super) fn define(&mut self, id: &Ident) {
        let src = &self.src.clone();
        let site = DefSite {
            at: Origin {
                src: src.clone(),
                span: id.span,
            },
            via: self.use_stack.first().cloned(),
        };
        self.defs.insert(id.name.clone(), site);
    }

    /// The diagnostic for a name defined twice. When the definitions came in through two
    /// `use` statements of one file, it points at both of them.
    pub(super) fn duplicate(
        &self,
        id: &Ident,
        message: String,
        label: &str,
        help: &str,
    ) -> Problem {
        let src = &self.src.clone();
        let first = self.defs.get(&id.name);
        let now_via = self.use_stack.first();
        let where_first = first.map(|d| {
            let (line, _) = line_col(&d.at.src, d.at.span.start);
            format!("{}:{line}", d.at.src.name())
        });
        if let (Some(f), Some(now)) = (first, now_via)
            && let Some(fv) = &f.via
            && fv.src.name() == now.src.name()
            && fv.span != now.span
        {
            let (line, _) = line_col(src, id.span.start);
            return err(
                &now.src,
                Code::Duplicate,
                now.span,
                format!(
                    "{message}: two imports define it ({} and {}:{line})",
                    where_first.unwrap_or_default(),
                    src.name()
                ),
                "imports it again",
            )
            .with_label(fv.span, "imports the first definition")
            .with_help(format!("{help}, or import only one of these files"));
        }
        let p = err(src, Code::Duplicate, id.span, message, label);
        match (first, where_first) {
            (Some(f), _) if f.at.src.name() == src.name() => p
                .with_label(f.at.span, "first defined here")
                .with_help(help),
            (Some(f), Some(w)) => p.with_help(format!(
                "the first definition is at {w}, which a `use` brings in; {help}: give this one another name, or change it in {} (in the REPL: `:undo` the `use`, edit the file, then `use` it again)",
                f.at.src.name()
            )),
            (_, Some(w)) => p.with_help(format!("the first definition is at {w}; {help}")),
            _ => p.with_help(help),
        }
    }
}
