//! `expect`: what a solved mission must show, each quantity named by its words, its value
//! in the quantity's dimension; and `set snapshot`, the tolerances of `relay test`'s
//! snapshot. Names are resolved once the whole script is read (traffic makes payloads).

use super::*;
use crate::lang::keyword::{CostKind, EventValue, Keyword, Measure, OrbitValue};
use crate::lang::syntax::{Compare, ExpectAst};

/// The quantity an expectation measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Subject {
    /// A cost of thesis 6.4.
    Cost(CostKind),
    /// The largest miss at arrival, km.
    Miss,
    /// The largest closing speed at a tether's tip, km/s.
    Closing,
    /// The fastest throw or catch, km/s.
    Vrel,
    /// The time of the last event, s.
    MissionTime,
    /// The payloads delivered.
    Delivered,
    /// The network's propellant (maintenance and final restore), kg.
    Propellant,
    /// The largest drift of the two-body plan under J2, km.
    Drift,
    /// An element of a station's orbit, after the mission or at t = 0.
    Station {
        /// Its index.
        station: usize,
        /// Which element.
        value: OrbitValue,
        /// At t = 0 rather than after the mission.
        initial: bool,
    },
    /// A value of a payload's N-th operation (its throw and its catch).
    Event {
        /// The payload's index.
        payload: usize,
        /// Which operation of the payload, from 1.
        n: usize,
        /// Which value.
        value: EventValue,
    },
    /// An element of a payload's orbit at the mission's end.
    Payload {
        /// Its index.
        payload: usize,
        /// Which element.
        value: OrbitValue,
    },
    /// The delta-v that restores a station's design orbit.
    Restore {
        /// Its index.
        station: usize,
    },
    /// The mission's pickup probability (with `dispersion`): with its corrections, or
    /// open loop.
    Pickup {
        /// Without the corrections.
        open_loop: bool,
        /// The least likely catch's, not the mission's.
        worst: bool,
    },
    /// The largest mean correction delta-v of a flight (with `correct`).
    Correction,
}

impl Subject {
    /// The dimension of the quantity.
    pub fn dim(self) -> Dim {
        let energy = Dim::SPEED.times(Dim::SPEED);
        match self {
            Subject::Cost(CostKind::Energy) => energy,
            Subject::Cost(CostKind::Eccentricity) | Subject::Delivered | Subject::Pickup { .. } => {
                Dim::NONE
            }
            Subject::Cost(CostKind::Apsis) | Subject::Miss | Subject::Drift => Dim::LENGTH,
            Subject::Vrel | Subject::Closing | Subject::Correction => Dim::SPEED,
            Subject::MissionTime => Dim::TIME,
            Subject::Propellant => Dim::MASS,
            Subject::Station { value, .. } => match value {
                OrbitValue::A | OrbitValue::Rp | OrbitValue::Ra => Dim::LENGTH,
                OrbitValue::E => Dim::NONE,
                OrbitValue::Xi => energy,
            },
            Subject::Event { value, .. } => match value {
                EventValue::Time | EventValue::Tof | EventValue::Arrival => Dim::TIME,
                EventValue::Vrel
                | EventValue::CatchVrel
                | EventValue::TipSpeed
                | EventValue::TipSpeedAfter => Dim::SPEED,
                EventValue::A
                | EventValue::CatchA
                | EventValue::Arm
                | EventValue::ArmAfter
                | EventValue::Rp
                | EventValue::Ra => Dim::LENGTH,
                EventValue::Accel | EventValue::AccelAfter => Dim::ACCEL,
            },
            Subject::Payload { value, .. } => match value {
                OrbitValue::A | OrbitValue::Rp | OrbitValue::Ra => Dim::LENGTH,
                OrbitValue::E => Dim::NONE,
                OrbitValue::Xi => energy,
            },
            Subject::Restore { .. } => Dim::SPEED,
        }
    }
}

/// One `expect`, checked.
#[derive(Debug, Clone)]
pub struct Expectation {
    /// What it measures.
    pub subject: Subject,
    /// Its words as written (`station S1 a`).
    pub words: String,
    /// The comparison.
    pub compare: Compare,
    /// The value, in km, s, kg (and their products).
    pub value: f64,
    /// The tolerance of `=`, in the same units.
    pub within: Option<f64>,
    /// The unit its value was written in and that unit's factor to relay's (`m`, 1e-3),
    /// when it was written as a number with a unit: messages show numbers in it.
    pub written_unit: Option<(String, f64)>,
    /// Where it was written.
    pub origin: Origin,
}

impl Expectation {
    /// Whether `got` meets it.
    pub fn holds(&self, got: f64) -> bool {
        let v = self.value;
        match self.compare {
            Compare::Less => got < v,
            Compare::AtMost => got <= v,
            Compare::Greater => got > v,
            Compare::AtLeast => got >= v,
            Compare::Equal => (got - v).abs() <= self.within.unwrap_or(0.0),
        }
    }
}

/// The relative tolerance of a snapshot's numbers unless the script or the command says.
pub const DEFAULT_RTOL: f64 = 1e-9;

/// The tolerances `relay test` compares a script's snapshot with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapshotTolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, in the quantity's own units.
    pub atol: f64,
}

/// The unit a value was written in, with its factor, when it is one number with a unit.
fn written_unit(e: &Expr) -> Option<(String, f64)> {
    match e {
        Expr::Quantity {
            unit: Some((u, _)), ..
        } => crate::lang::units::parse_unit(u)
            .ok()
            .map(|(factor, _)| (u.clone(), factor)),
        _ => None,
    }
}

/// An `expect` waiting for the whole script (its names may be made by a traffic).
#[derive(Clone)]
pub(super) struct PendingExpect {
    ast: ExpectAst,
    origin: Origin,
    value: f64,
    within: Option<f64>,
}

impl Checker<'_> {
    /// Checks the comparison and the value's and tolerance's numbers now; the quantity's
    /// names wait for [`Checker::resolve_expectations`].
    pub(super) fn expect_stmt(&mut self, e: &ExpectAst, span: Span) {
        let src = &self.src.clone();
        // The quantity's dimension is known from its words alone, except for names.
        let Some(dim) = self.push(self.subject_dim(e)) else {
            return;
        };
        let value = self.push(self.quantity(&e.value, dim, "this expectation"));
        let within = match (&e.within, e.compare.0) {
            (None, Compare::Equal) => {
                self.problems.push(
                    err(
                        src,
                        Code::Value,
                        e.compare.1,
                        "`=` needs a tolerance",
                        "equal within what?",
                    )
                    .with_help("write `= 8946.37 km within 0.01 km`, or compare with <, <=, >, >="),
                );
                return;
            }
            (Some(w), Compare::Equal) => match self.push(self.quantity(w, dim, "the tolerance")) {
                Some(t) if t >= 0.0 => Some(t),
                Some(_) => {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            w.span(),
                            "the tolerance is negative",
                            "negative",
                        )
                        .with_help("write a tolerance of zero or more, such as `within 0.01 km`"),
                    );
                    return;
                }
                None => return,
            },
            (Some(w), _) => {
                self.problems.push(
                    err(
                        src,
                        Code::Value,
                        w.span(),
                        "`within` belongs to `=`",
                        "a tolerance of an inequality",
                    )
                    .with_help("write `within` after `=` only; `<`, `<=`, `>`, `>=` need none"),
                );
                return;
            }
            (None, _) => None,
        };
        let Some(value) = value else { return };
        self.program.simulate = true;
        self.expects.push(PendingExpect {
            ast: e.clone(),
            origin: Origin {
                src: src.clone(),
                span,
            },
            value,
            within,
        });
    }

    /// The dimension the words of an expectation name (names not yet resolved).
    fn subject_dim(&self, e: &ExpectAst) -> Result<Dim, Problem> {
        let probe = |c: &Self| c.subject(e, &mut |_| Ok(0), &mut |_| Ok(0));
        probe(self).map(Subject::dim)
    }

    /// Resolves every expectation's names, now that every payload exists.
    pub(super) fn resolve_expectations(&mut self) {
        for p in std::mem::take(&mut self.expects) {
            self.src = p.origin.src.clone();
            let resolved = {
                let stations = |id: &Ident| self.station_id(id);
                let payloads = |id: &Ident| self.payload_id(id);
                self.subject(&p.ast, &mut { stations }, &mut { payloads })
            };
            if let Some(subject) = self.push(resolved) {
                if !self.in_range(subject, &p) {
                    continue;
                }
                let words: Vec<&str> = p.ast.subject.iter().map(|w| w.name.as_str()).collect();
                self.program.expectations.push(Expectation {
                    subject,
                    words: words.join(" "),
                    compare: p.ast.compare.0,
                    value: p.value,
                    within: p.within,
                    written_unit: written_unit(&p.ast.value),
                    origin: p.origin,
                });
            }
        }
    }

    /// Whether an expectation can tell anything: one no run can meet (a pickup over
    /// 100 %) is an error, one every run meets (`pickup <= 100 %`, `miss >= 0 km`) a
    /// warning.
    fn in_range(&mut self, subject: Subject, p: &PendingExpect) -> bool {
        let (lo, hi) = match subject {
            Subject::Pickup { .. } => (0.0, 1.0),
            Subject::Cost(_)
            | Subject::Miss
            | Subject::Closing
            | Subject::Correction
            | Subject::Vrel
            | Subject::MissionTime
            | Subject::Delivered
            | Subject::Propellant
            | Subject::Drift => (0.0, f64::INFINITY),
            _ => return true,
        };
        let v = p.value;
        let (never, always) = match p.ast.compare.0 {
            Compare::Less => (v <= lo, v > hi),
            Compare::AtMost => (v < lo, v >= hi),
            Compare::Greater => (v >= hi, v < lo),
            Compare::AtLeast => (v > hi, v <= lo),
            Compare::Equal => {
                let w = p.within.unwrap_or(0.0);
                (v + w < lo || v - w > hi, v - w <= lo && v + w >= hi)
            }
        };
        let range = if hi.is_finite() {
            "between 0 and 100 %"
        } else {
            "zero or more"
        };
        let at = p.ast.value.span();
        if never {
            self.problems.push(
                err(
                    &p.origin.src,
                    Code::Range,
                    at,
                    format!("no run can meet this expectation: the quantity is {range}"),
                    "out of range",
                )
                .with_help(format!("compare with a value {range}")),
            );
            return false;
        }
        if always {
            self.problems.push(
                Problem::warning(
                    Code::Range,
                    &p.origin.src,
                    at,
                    format!("this expectation holds for every run: the quantity is always {range}"),
                    "always holds",
                )
                .with_help("compare with a value that a wrong run would break"),
            );
        }
        true
    }

    /// The subject the words name, with stations and payloads looked up by the two
    /// functions given.
    fn subject(
        &self,
        e: &ExpectAst,
        station: &mut dyn FnMut(&Ident) -> Result<usize, Problem>,
        payload: &mut dyn FnMut(&Ident) -> Result<usize, Problem>,
    ) -> Result<Subject, Problem> {
        let src = &self.src.clone();
        let words = &e.subject;
        let first = &words[0];
        let measure = Measure::parse(&first.name)
            .ok_or_else(|| self.unknown(first, "quantity", Measure::words()))?;
        // The word after `k`, or the diagnostic that names what must follow.
        let need = |k: usize, what: &str, example: &str| -> Result<&Ident, Problem> {
            words.get(k).ok_or_else(|| {
                let last = &words[k - 1];
                err(
                    src,
                    Code::Value,
                    last.span,
                    format!(
                        "`{}` needs {what}",
                        words[..k]
                            .iter()
                            .map(|w| w.name.as_str())
                            .collect::<Vec<_>>()
                            .join(" ")
                    ),
                    format!("{what} after this"),
                )
                .with_help(format!("write `expect {example}`"))
            })
        };
        fn word<K: Keyword>(c: &Checker<'_>, id: &Ident) -> Result<K, Problem> {
            K::parse(&id.name).ok_or_else(|| c.unknown(id, K::WHAT, K::words()))
        }
        let (subject, used) = match measure {
            Measure::Cost => {
                let k =
                    word::<CostKind>(self, need(1, "which cost", "cost energy < 1e-3 km^2/s^2")?)?;
                (Subject::Cost(k), 2)
            }
            Measure::Miss => (Subject::Miss, 1),
            Measure::Closing => (Subject::Closing, 1),
            Measure::Vrel => (Subject::Vrel, 1),
            Measure::MissionTime => (Subject::MissionTime, 1),
            Measure::Delivered => (Subject::Delivered, 1),
            Measure::Propellant => (Subject::Propellant, 1),
            Measure::Drift => (Subject::Drift, 1),
            Measure::Pickup => {
                let open_loop = words.get(1).is_some_and(|w| w.name == "open_loop");
                let worst = words.get(1).is_some_and(|w| w.name == "worst");
                let used = 1 + usize::from(open_loop || worst);
                (Subject::Pickup { open_loop, worst }, used)
            }
            Measure::Correction => (Subject::Correction, 1),
            Measure::Station => {
                let s = station(need(
                    1,
                    "a station",
                    "station S1 a = 8946.37 km within 0.01 km",
                )?)?;
                let v = word::<OrbitValue>(
                    self,
                    need(2, "an element", "station S1 a = 8946.37 km within 0.01 km")?,
                )?;
                let initial = words.get(3).is_some_and(|w| w.name == "initial");
                let fin = words.get(3).is_some_and(|w| w.name == "final");
                (
                    Subject::Station {
                        station: s,
                        value: v,
                        initial,
                    },
                    if initial || fin { 4 } else { 3 },
                )
            }
            Measure::Payload => {
                let example = "payload P ra = 42164 km within 1 km";
                let p = payload(need(1, "a payload", example)?)?;
                let v = word::<OrbitValue>(self, need(2, "an element", example)?)?;
                (
                    Subject::Payload {
                        payload: p,
                        value: v,
                    },
                    3,
                )
            }
            Measure::Restore => {
                let s = station(need(1, "a station", "restore T = 240 m/s within 1 m/s")?)?;
                (Subject::Restore { station: s }, 2)
            }
            Measure::Event => {
                let example = "event P 2 time = 5000 s within 1 s";
                let p = payload(need(1, "a payload", example)?)?;
                let nw = need(2, "the operation's number", example)?;
                let n = nw
                    .name
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| {
                        err(
                            src,
                            Code::Value,
                            nw.span,
                            format!("`{}` is not an operation number", nw.name),
                            "expected 1, 2, ...",
                        )
                        .with_help(format!(
                            "write `expect {example}`: the payload's operations (its `eject`s) count from 1"
                        ))
                    })?;
                let v = word::<EventValue>(self, need(3, "what of the operation", example)?)?;
                (
                    Subject::Event {
                        payload: p,
                        n,
                        value: v,
                    },
                    4,
                )
            }
        };
        if let Some(extra) = words.get(used) {
            return Err(err(
                src,
                Code::Value,
                extra.span,
                format!("unexpected `{}` in the quantity", extra.name),
                "not part of it",
            )
            .with_help(measure.help()));
        }
        Ok(subject)
    }

    /// `set snapshot { rtol: 1e-6, atol: 1e-12 }`.
    pub(super) fn set_snapshot(&mut self, v: &Value) {
        let src = &self.src.clone();
        let Value::Block(fields, _) = v else {
            self.problems.push(
                err(
                    src,
                    Code::Value,
                    v.span(),
                    "the snapshot tolerances are a block",
                    "expected `{ ... }`",
                )
                .with_help(
                    "write `set snapshot { rtol: 1e-6 }` (and `atol:`, in the quantities' own units)",
                ),
            );
            return;
        };
        let map = self.fields("snapshot", fields, &block_fields("snapshot"));
        let mut g = SnapshotTolerance {
            rtol: DEFAULT_RTOL,
            atol: 0.0,
        };
        for (name, slot) in [("rtol", &mut g.rtol), ("atol", &mut g.atol)] {
            if let Some(f) = map.get(name)
                && let Value::Expr(e) = &f.value
                && let Some(x) = self.push(self.quantity(e, Dim::NONE, name))
            {
                if x >= 0.0 && x.is_finite() {
                    *slot = x;
                } else {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            e.span(),
                            format!("{name} must be zero or more"),
                            "out of range",
                        )
                        .with_help("write e.g. `rtol: 1e-6`"),
                    );
                }
            }
        }
        self.program.snapshot = Some(g);
    }
}
