//! `correct` (when each payload burns, where it aims, how its burns err) and
//! `navigation` (what every body, or one station or payload, knows of its state).

use super::dispersion::MAX_SPEED_SIGMA_KM_S;
use super::*;
use crate::engine::dispersion::Correction;
use crate::engine::uncertainty::{Aim, Navigation};

/// The most correction burns one flight may have.
pub const MAX_CORRECTIONS: usize = 10;
/// The largest 1-sigma position knowledge error, km.
const MAX_POSITION_SIGMA_KM: f64 = 100.0;
/// The largest magnitude error of a burn, a ratio.
const MAX_MAGNITUDE: f64 = 0.5;
/// The largest pointing error of a burn, rad.
const MAX_POINTING_RAD: f64 = 0.5;

impl Checker<'_> {
    pub(super) fn correct_stmt(&mut self, fields: &[BlockField], span: Span) {
        let map = self.fields("correct", fields, &block_fields("correct"));
        let at = match map.get("at") {
            Some(f) => self.correction_shares(f),
            None => Some(Vec::new()),
        };
        let before = match map.get("before") {
            Some(f) => self.correction_lead_times(f),
            None => Some(Vec::new()),
        };
        if let (Some(a), Some(b)) = (&at, &before)
            && a.len() + b.len() > MAX_CORRECTIONS
        {
            let p = err(
                &self.src,
                Code::Range,
                span,
                format!(
                    "a flight has at most {MAX_CORRECTIONS} corrections, not {}",
                    a.len() + b.len()
                ),
                "too many burns",
            )
            .with_help("keep the burns that matter: one mid-flight, one just before the catch");
            self.problems.push(p);
            return;
        }
        let aim = match map.get("aim") {
            None => Some(Aim::Plan),
            Some(f) => self.push(self.keyword::<Aim>(&f.value)),
        };
        let error = match map.get("error") {
            None => Some((0.0, 0.0, 0.0)),
            Some(f) => self.execution_error(&f.value),
        };
        if !map.contains_key("at") && !map.contains_key("before") {
            let p = err(&self.src, Code::Missing, span, "a correction needs `at` or `before`", "no burns")
                .with_help("write `at: 50 %` (a share of each flight), `before: 300 s` (that long before each catch), or both");
            self.problems.push(p);
            return;
        }

        if let (Some(at), Some(before_s), Some(aim), Some((error_km_s, magnitude, pointing_rad))) =
            (at, before, aim, error)
        {
            let c = Correction {
                at,
                before_s,
                aim,
                error_km_s,
                magnitude,
                pointing_rad,
                per_throw: None,
            };
            self.dispersion.correction = Some((c, self.origin(span)));
        }
    }

    /// `at`: the shares of each flight, strictly inside it and in order.
    pub(super) fn correction_shares(&mut self, f: &BlockField) -> Option<Vec<f64>> {
        let items = self.one_or_list(f, "write `at: 50 %` or `at: [50 %, 95 %]`")?;
        let mut out = Vec::new();
        for e in items {
            let x = self.push(self.quantity(e, Dim::NONE, "at"))?;
            if !(x > 0.0 && x < 1.0) {
                let p = err(
                    &self.src,
                    Code::Range,
                    e.span(),
                    format!(
                        "a correction is made during the flight: {} % is not",
                        x * 100.0
                    ),
                    "not within the flight",
                )
                .with_help(
                    "a share of the flight strictly between 0 % and 100 %, such as `at: 50 %`",
                );
                self.problems.push(p);
                return None;
            }
            if out.last().is_some_and(|&prev| x <= prev) {
                let p = err(
                    &self.src,
                    Code::Range,
                    e.span(),
                    "the corrections must be in order, each later than the one before",
                    "not after the previous",
                )
                .with_help("list the shares in increasing order: `at: [30 %, 80 %]`");
                self.problems.push(p);
                return None;
            }
            out.push(x);
        }
        Some(out)
    }

    /// `before`: positive lead times, the earliest burn (the longest lead) first.
    fn correction_lead_times(&mut self, f: &BlockField) -> Option<Vec<f64>> {
        let items = self.one_or_list(f, "write `before: 300 s` or `before: [1 h, 300 s]`")?;
        let mut out: Vec<f64> = Vec::new();
        for e in items {
            let x = self.bounded_positive(
                e,
                Dim::TIME,
                "a correction's lead time",
                (1e9, "1e9 s"),
                "how long before the catch the burn is made: write e.g. `before: 300 s`",
            )?;
            if out.last().is_some_and(|&prev| x >= prev) {
                let p = err(
                    &self.src,
                    Code::Range,
                    e.span(),
                    "the lead times must be in order, the earliest burn first",
                    "not shorter than the previous",
                )
                .with_help("list the longest lead first: `before: [1 h, 300 s]`");
                self.problems.push(p);
                return None;
            }
            out.push(x);
        }
        Some(out)
    }

    /// One expression or a list of 1 to [`MAX_CORRECTIONS`].
    fn one_or_list<'a>(&mut self, f: &'a BlockField, help: &str) -> Option<Vec<&'a Expr>> {
        let items: Vec<&Expr> = match &f.value {
            Value::List(items, _) => items.iter().collect(),
            v => vec![self.push(self.expr_of(v))?],
        };
        if items.is_empty() || items.len() > MAX_CORRECTIONS {
            let p = err(
                &self.src,
                Code::Range,
                f.value.span(),
                format!(
                    "a flight has 1 to {MAX_CORRECTIONS} corrections, not {}",
                    items.len()
                ),
                "out of range",
            )
            .with_help(help.to_string());
            self.problems.push(p);
            return None;
        }
        Some(items)
    }

    /// `optimize corrections { pickup: 99 %, burns: 2 }`.
    pub(super) fn optimize_corrections(&mut self, fields: &[BlockField], span: Span) {
        if let Some(first) = &self.program.correction_search_written {
            let p = err(
                &self.src,
                Code::Duplicate,
                span,
                "a second `optimize corrections`",
                "written again",
            )
            .with_help(format!("keep one (the first is in {})", first.src.name()));
            self.problems.push(p);
            return;
        }
        self.program.correction_search_written = Some(self.origin(span));
        let map = self.fields("corrections", fields, &block_fields("corrections"));
        let pickup = self
            .required(&map, "pickup", "`optimize corrections`", span, "99 %")
            .and_then(|f| {
                let e = self.push(self.expr_of(&f.value))?;
                let x = self.push(self.quantity(e, Dim::NONE, "pickup"))?;
                if !(x > 0.0 && x < 1.0) {
                    let p = err(
                        &self.src,
                        Code::Range,
                        f.value.span(),
                        "a pickup goal is a share strictly between 0 % and 100 %",
                        "out of range",
                    )
                    .with_help("write e.g. `pickup: 99 %`");
                    self.problems.push(p);
                    return None;
                }
                Some(x)
            });
        let max = crate::engine::dispersion::search::MAX_BURNS;
        let burns = match map.get("burns") {
            None => Some(2),
            Some(f) => {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|e| self.count_up_to(e, "burns", max as u64));
                match self.push(r) {
                    Some(0) => {
                        let p = err(
                            &self.src,
                            Code::Range,
                            f.value.span(),
                            "a flight needs at least one burn",
                            "none",
                        )
                        .with_help(format!("write `burns: 1` to `burns: {max}`"));
                        self.problems.push(p);
                        None
                    }
                    n => n,
                }
            }
        };
        if let (Some(pickup), Some(max_burns)) = (pickup, burns) {
            let s = crate::engine::dispersion::search::SearchSpec { pickup, max_burns };
            self.program.correction_search = Some((s, self.origin(span)));
        }
    }

    /// A burn's execution error: a speed per axis, or `{ magnitude, fixed, pointing }`
    /// (fixed km/s per axis, magnitude a ratio, pointing rad).
    fn execution_error(&mut self, v: &Value) -> Option<(f64, f64, f64)> {
        let max_speed = (MAX_SPEED_SIGMA_KM_S, "100 m/s");
        let Value::Block(fields, span) = v else {
            let e = self.push(self.expr_of(v))?;
            return Some((self.sigma(e, Dim::SPEED, "error", max_speed)?, 0.0, 0.0));
        };
        let map = self.fields("error", fields, &block_fields("error"));
        if map.is_empty() {
            let p = err(
                &self.src,
                Code::Missing,
                *span,
                "an execution error needs `magnitude`, `fixed` or `pointing`",
                "no errors given",
            )
            .with_help("write `error: { magnitude: 0.1 %, fixed: 0.05 mm/s, pointing: 1 mrad }`");
            self.problems.push(p);
            return None;
        }
        let fixed = self.optional_sigma(&map, "fixed", Dim::SPEED, max_speed);
        let magnitude = self.optional_sigma(&map, "magnitude", Dim::NONE, (MAX_MAGNITUDE, "50 %"));
        let pointing =
            self.optional_sigma(&map, "pointing", Dim::ANGLE, (MAX_POINTING_RAD, "0.5 rad"));
        Some((fixed?, magnitude?, pointing?))
    }

    /// Field `name` of `map`, a 1-sigma error of `dim` at most `max`: 0 when not written.
    pub(super) fn optional_sigma(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        name: &str,
        dim: Dim,
        max: (f64, &str),
    ) -> Option<f64> {
        match map.get(name) {
            None => Some(0.0),
            Some(f) => {
                let e = self.push(self.expr_of(&f.value))?;
                self.sigma(e, dim, name, max)
            }
        }
    }

    /// The fields of a body's knowledge (`navigation { ... }` or a station's or payload's
    /// `navigation:`).
    fn navigation_fields(&mut self, fields: &[BlockField], at: Span) -> Option<Navigation> {
        let map = self.fields("navigation", fields, &block_fields("navigation"));
        if map.is_empty() {
            let p = err(
                &self.src,
                Code::Missing,
                at,
                "a navigation needs `position` or `velocity`",
                "no errors given",
            )
            .with_help("write `navigation { position: 0.5 m, velocity: 0.5 mm/s }` (GPS in LEO)");
            self.problems.push(p);
            return None;
        }
        let position = self.optional_sigma(
            &map,
            "position",
            Dim::LENGTH,
            (MAX_POSITION_SIGMA_KM, "100 km"),
        );
        let velocity = self.optional_sigma(
            &map,
            "velocity",
            Dim::SPEED,
            (MAX_SPEED_SIGMA_KM_S, "100 m/s"),
        );
        Some(Navigation {
            position_km: position?,
            velocity_km_s: velocity?,
        })
    }

    pub(super) fn navigation_stmt(&mut self, fields: &[BlockField], span: Span) {
        let nav = self.navigation_fields(fields, span);
        if let Some(first) = &self.dispersion.navigation_written {
            let p = err(&self.src, Code::Duplicate, span, "a second `navigation`", "written again")
                .with_help(format!("a mission has one `navigation` (the first is in {}); give a station or payload its own with `navigation: {{ ... }}` in its block", first.src.name()));
            self.problems.push(p);
            return;
        }
        self.dispersion.navigation_written = Some(self.origin(span));
        if let Some(n) = nav {
            self.dispersion.navigation = Some((n, self.origin(span)));
        }
    }

    /// A station's or payload's own `navigation:`.
    pub(super) fn own_navigation(
        &mut self,
        id: &Ident,
        map: &HashMap<&str, &BlockField>,
        payload: bool,
    ) {
        let Some(f) = map.get("navigation") else {
            return;
        };
        let example = "navigation: { position: 0.5 m, velocity: 0.5 mm/s }";
        let Some(fields) = self.block_of(&f.value, "a navigation", example) else {
            return;
        };
        let Some(n) = self.navigation_fields(fields, f.value.span()) else {
            return;
        };
        let entry = (id.name.clone(), n, self.origin(f.name.span));
        if payload {
            self.dispersion.payload_navigation.push(entry);
        } else {
            self.dispersion.station_navigation.push(entry);
        }
    }
}
