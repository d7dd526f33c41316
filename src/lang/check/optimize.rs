//! `optimize`: the objective, the method and its fields.

use super::*;

impl Checker<'_> {
    pub(super) fn optimize_stmt(
        &mut self,
        objectives: &[Ident],
        fields: &[BlockField],
        span: Span,
    ) {
        let src = &self.src.clone();
        let objective = &objectives[0];
        if objective.name == "corrections" && objectives.len() == 1 {
            self.optimize_corrections(fields, span);
            return;
        }
        // A second objective may only be the mission time.
        let mut pareto_time = false;
        for extra in &objectives[1..] {
            if extra.name == "time" && !pareto_time && objective.name != "time" {
                pareto_time = true;
            } else if objective.name == "time" && objectives.len() == 2 {
                self.problems.push(
                    err(
                        src,
                        Code::Value,
                        objective.span,
                        "the mission time is the second objective of a Pareto run, not the first",
                        "written first",
                    )
                    .with_help(format!(
                        "write it second: `optimize {}, time {{ ... }}`",
                        crate::lang::diag::clip_name(&extra.name)
                    )),
                );
                return;
            } else {
                self.problems.push(
                    err(
                        src,
                        Code::Value,
                        extra.span,
                        format!("`{}` cannot be a second objective", extra.name),
                        "not a second objective",
                    )
                    .with_help(
                        "the second objective is the mission time: `optimize energy, time { ... }`",
                    ),
                );
                return;
            }
        }
        if self.program.optimize.is_some() {
            self.problems.push(
                err(
                    src,
                    Code::Duplicate,
                    span,
                    "a second `optimize`",
                    "only one optimize per program",
                )
                .with_help("keep one optimize statement"),
            );
            return;
        }
        let designing = objective.name == "network";
        let map = self.fields("optimize", fields, &block_fields("optimize"));
        let obj = if designing {
            match map.get("objective") {
                Some(f) => self.push(self.keyword::<Objective>(&f.value)),
                None => Some(Objective::Energy),
            }
        } else {
            self.push(self.keyword_name::<Objective>(objective))
        };
        let network = if designing {
            match self.network_fields(&map, objective.span) {
                Some(n) => Some(n),
                None => return,
            }
        } else {
            for name in ["vary", "range", "masses", "mass_range", "objective"] {
                if let Some(f) = map.get(name) {
                    self.problems.push(
                        err(
                            src,
                            Code::Field,
                            f.name.span,
                            format!("`{name}` is for `optimize network`"),
                            "not for this optimize",
                        )
                        .with_help(
                            "remove it, or write `optimize network { vary: [S2, S3], ... }`",
                        ),
                    );
                    return;
                }
            }
            None
        };
        let mut spec = OptimizeSpec::default();
        if let Some(f) = map.get("method")
            && let Some(m) = self.push(self.keyword::<Method>(&f.value))
        {
            spec.method = m;
        }
        let count = |this: &mut Self, name: &str, min: usize| -> Option<usize> {
            let f = map.get(name)?;
            let max = if name == "seed" { MAX_SEED } else { MAX_COUNT };
            let r = this
                .expr_of(&f.value)
                .and_then(|e| this.count_up_to(e, name, max));
            let n = this.push(r)?;
            if n < min {
                this.problems.push(
                    err(
                        src,
                        Code::Range,
                        f.value.span(),
                        format!("{name} must be at least {min}"),
                        "too small",
                    )
                    .with_help(format!("write {name}: {min} or more")),
                );
                return None;
            }
            Some(n)
        };
        spec.population = count(self, "population", 4);
        spec.generations = count(self, "generations", 1);
        spec.evaluations = count(self, "evaluations", 1);
        if let Some(n) = count(self, "stall", 1) {
            spec.stall = n;
        }
        if let Some(n) = count(self, "seed", 0) {
            spec.seed = n as u64;
        }
        let mut refine = crate::optimize::DEFAULT_REFINE;
        let has_refine = map.contains_key("refine");
        for (name, slot, max) in [
            ("margin", &mut spec.margin, 0.5),
            ("tof_range", &mut spec.tof_range, 0.9),
            ("refine", &mut refine, 0.9),
        ] {
            if let Some(f) = map.get(name) {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|e| self.quantity(e, Dim::NONE, name));
                if let Some(v) = self.push(r) {
                    if (0.0..=max).contains(&v) {
                        *slot = v;
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                f.value.span(),
                                format!("{name} must be between 0 and {} %", max * 100.0),
                                "out of range",
                            )
                            .with_help(format!("write it as a percentage, e.g. `{name}: 2 %`")),
                        );
                    }
                }
            }
        }
        if has_refine {
            spec.refine = Some(refine);
        }
        spec.pareto_time = pareto_time;
        if let Some(f) = map.get("max_time") {
            let r = self.expr_of(&f.value);
            if let Some(e) = self.push(r) {
                spec.max_time_s = self.positive(e, Dim::TIME, "max_time");
            }
        }
        if let Some(f) = map.get("free") {
            match &f.value {
                Value::List(items, _) => {
                    for e in items {
                        match e {
                            Expr::Name(id) => self.free_names.push((id.clone(), src.clone())),
                            other => self.problems.push(
                                err(
                                    src,
                                    Code::Value,
                                    other.span(),
                                    "expected a payload name",
                                    "not a payload",
                                )
                                .with_help("write `free: [A, B]`"),
                            ),
                        }
                    }
                }
                Value::Expr(Expr::Name(id)) => self.free_names.push((id.clone(), src.clone())),
                other => self.problems.push(
                    err(
                        src,
                        Code::Value,
                        other.span(),
                        "expected payload names",
                        "not a list of payloads",
                    )
                    .with_help("write `free: [A, B]`"),
                ),
            }
        }
        // Fields that a network design or a Pareto run does not read.
        let ignored: &[(&str, &str)] = if spec.network.is_some() || network.is_some() {
            &[(
                "max_time",
                "a network design has no time bound: remove `max_time`, or bound the plan with an `optimize energy { max_time: ... }` of its own",
            )]
        } else if pareto_time {
            &[
                (
                    "method",
                    "a Pareto run always uses NSGA-II: remove `method`",
                ),
                (
                    "refine",
                    "a Pareto run does not refine its front: remove `refine`",
                ),
            ]
        } else {
            &[]
        };
        for (name, help) in ignored {
            if let Some(f) = map.get(name) {
                self.problems.push(
                    Problem::warning(
                        Code::Ignored,
                        src,
                        f.name.span,
                        format!("`{name}` has no effect here"),
                        "ignored",
                    )
                    .with_help(*help),
                );
            }
        }
        spec.network = network;
        if let Some(objective) = obj {
            spec.objective = objective;
            self.program.optimize = Some((
                spec,
                Origin {
                    src: src.clone(),
                    span,
                },
            ));
        }
    }
}

impl Checker<'_> {
    /// `vary: [S2, S3]`, `range: 30 %`, `masses: [S2]` and `mass_range: 30 %` of
    /// `optimize network`.
    fn network_fields(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        at: Span,
    ) -> Option<crate::optimize::network::NetworkSpec> {
        let src = &self.src.clone();
        let list = |this: &mut Self, name: &str| -> Option<Option<Vec<usize>>> {
            match map.get(name).map(|f| &f.value) {
                Some(Value::List(items, _)) if !items.is_empty() => {
                    let ids = this.station_list(items, name)?;
                    // A station listed twice would be two variables for one value.
                    for (k, id) in ids.iter().enumerate() {
                        if ids[..k].contains(id) {
                            this.problems.push(
                                err(
                                    src,
                                    Code::Value,
                                    items[k].span(),
                                    format!("`{name}` lists a station twice"),
                                    "already listed",
                                )
                                .with_help("list each station once"),
                            );
                            return None;
                        }
                    }
                    Some(Some(ids))
                }
                Some(v) => Some(Some(vec![this.push(this.station_ref(v))?])),
                None => Some(None),
            }
        };
        // Every field checked before any error returns, so all are reported at once.
        let vary = list(self, "vary");
        let masses = list(self, "masses");
        if vary == Some(None) && masses == Some(None) {
            self.problems.push(
                err(
                    src,
                    Code::Missing,
                    at,
                    "`optimize network` needs the stations to vary",
                    "no `vary`",
                )
                .with_help(
                    "add `vary: [S2, S3, S4]` (their semi-major axes are searched), \
                     or `masses: [S2, S3]` (their masses)",
                ),
            );
            return None;
        }
        let fraction = |this: &mut Self, name: &str, what: &str| -> Option<f64> {
            let Some(f) = map.get(name) else {
                return Some(crate::optimize::network::DEFAULT_RANGE);
            };
            let r = this
                .expr_of(&f.value)
                .and_then(|e| this.quantity(e, Dim::NONE, name));
            let x = this.push(r)?;
            if !(x > 0.0 && x <= 0.9) {
                this.problems.push(
                    err(
                        src,
                        Code::Range,
                        f.value.span(),
                        format!("{name} must be above 0 and at most 90 %"),
                        "out of range",
                    )
                    .with_help(format!(
                        "write it as a percentage of each {what}, e.g. `{name}: 30 %`"
                    )),
                );
                return None;
            }
            Some(x)
        };
        let range = fraction(self, "range", "a");
        let mass_range = fraction(self, "mass_range", "mass");
        Some(crate::optimize::network::NetworkSpec {
            vary: vary?.unwrap_or_default(),
            range: range?,
            masses: masses?.unwrap_or_default(),
            mass_range: mass_range?,
        })
    }
}
