//! Checking: resolves names, units and ranges, validates the plan, and builds the
//! `Scenario`. Every problem of every file becomes a diagnostic; one run reports them all.

use super::diag::{Problem, SourceFile, did_you_mean, line_col, source_file};
use super::syntax::{self, BinOp, Expr, Field, Ident, Span, Stmt, TimingAst, UseTarget, Value};
use super::units::{Dim, parse_unit, unit_names};
use crate::astro::{self, Branch, EARTH_RADIUS_KM, Elements, SpacingStrategy};
use crate::engine::scenario::GravityModel;
use crate::engine::{
    ArcRule, Operation, PayloadSpec, Scenario, StationSpec, Timing, TrafficMode, TrafficSpec,
    generate_traffic,
};
use crate::lang::code::Code;
use crate::optimize::{Method, Objective, OptimizeSpec};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A value with its dimension, in km, s, kg, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    /// Value in base units.
    pub value: f64,
    /// Dimension.
    pub dim: Dim,
}

/// The reports a script asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportKind {
    /// Per event impact table.
    Impact,
    /// Per station initial and final elements.
    Stations,
    /// The three costs.
    Costs,
    /// Iterations and residuals.
    Convergence,
    /// The timeline.
    Events,
    /// What each throw of the two-body plan would miss under J2.
    Drift,
}

/// Report names as written.
pub const REPORTS: &[(&str, ReportKind)] = &[
    ("impact", ReportKind::Impact),
    ("stations", ReportKind::Stations),
    ("costs", ReportKind::Costs),
    ("convergence", ReportKind::Convergence),
    ("events", ReportKind::Events),
    ("drift", ReportKind::Drift),
];

/// The fields of a `station` block.
pub const STATION_FIELDS: &[&str] = &["a", "e", "i", "raan", "argp", "nu", "u", "mass"];
/// The fields of a `network` block.
pub const NETWORK_FIELDS: &[&str] = &[
    "spacing", "first", "last", "count", "dv", "mass", "u", "i", "raan",
];
/// The fields of a `payload` block.
pub const PAYLOAD_FIELDS: &[&str] = &["mass", "at"];
/// The fields of a `traffic` block.
pub const TRAFFIC_FIELDS: &[&str] = &[
    "raise", "descend", "mass", "from", "to", "via", "up", "down",
];
/// The fields of an `optimize` block.
pub const OPTIMIZE_FIELDS: &[&str] = &[
    "method",
    "population",
    "generations",
    "stall",
    "margin",
    "tof_range",
    "seed",
    "evaluations",
    "free",
];
/// The statements with a block, and their fields.
pub const BLOCK_FIELDS: &[(&str, &[&str])] = &[
    ("station", STATION_FIELDS),
    ("network", NETWORK_FIELDS),
    ("payload", PAYLOAD_FIELDS),
    ("traffic", TRAFFIC_FIELDS),
    ("optimize", OPTIMIZE_FIELDS),
];

/// The largest semi-major axis of a station, km (ten times the Moon's distance and more).
pub const MAX_A_KM: f64 = 1e7;

/// The largest J2 a script may set (the Earth's is 1.08e-3; Jupiter's 1.47e-2).
pub const MAX_J2: f64 = 0.1;

/// The largest gravitational parameter, km^3/s^2 (the Sun's is 1.327e11).
pub const MAX_MU_KM3_S2: f64 = 1e12;

/// The largest coupling tolerance, km.
pub const MAX_TOLERANCE_KM: f64 = 1000.0;

/// The largest count a script may write (`count`, `raise`, `revs`, `evaluations`, ...).
pub const MAX_COUNT: u64 = 1_000_000;

/// The largest seed: every whole number up to 2^53 is exact in a script's arithmetic.
pub const MAX_SEED: u64 = 1 << 53;

/// The most operations (throws) one mission may have, traffic included: about 600 bytes
/// each while solving, so the limit keeps a run well under a gigabyte.
pub const MAX_OPERATIONS: usize = 1_000_000;

/// Where an operation was written, for warnings after the solve.
#[derive(Debug, Clone)]
pub struct Origin {
    /// File.
    pub src: SourceFile,
    /// Span.
    pub span: Span,
}

/// A checked program: the scenario and what to do with it.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// The mission.
    pub scenario: Scenario,
    /// Whether `simulate` was written.
    pub simulate: bool,
    /// Reports asked for, in order.
    pub reports: Vec<ReportKind>,
    /// Where each payload's operations were written (or the traffic statement).
    pub op_origins: Vec<Vec<Origin>>,
    /// `let` bindings.
    pub lets: HashMap<String, Quantity>,
    /// The `optimize` statement, if any, and where it was written.
    pub optimize: Option<(OptimizeSpec, Origin)>,
    /// Every file on disk the program was read from (`use`d files and stdlib overrides).
    pub inputs: Vec<PathBuf>,
}

/// A standard module's text, and the file it came from when `RELAY_STDLIB` supplied it.
pub type StdModule = (String, Option<PathBuf>);

/// Reads the text of imported files.
pub trait Loader {
    /// Text of `use std/NAME`: `Ok(None)` if there is no such module, `Err` if the
    /// standard library itself cannot be read.
    fn std(&self, name: &str) -> Result<Option<StdModule>, String>;
    /// Text of a file on disk.
    fn file(&self, path: &Path) -> Result<String, String>;
}

/// The standard library shipped inside the binary (overridable by `RELAY_STDLIB`).
pub struct FsLoader;

const STDLIB: &[(&str, &str)] = &[
    ("earth", include_str!("../../stdlib/earth.relay")),
    ("thesis", include_str!("../../stdlib/thesis.relay")),
];

/// Names of the standard library modules.
pub fn std_names() -> Vec<&'static str> {
    STDLIB.iter().map(|(n, _)| *n).collect()
}

impl Loader for FsLoader {
    fn std(&self, name: &str) -> Result<Option<StdModule>, String> {
        if let Some(dir) = std::env::var_os("RELAY_STDLIB").filter(|d| !d.is_empty()) {
            let dir = PathBuf::from(dir);
            if !dir.is_dir() {
                return Err(format!(
                    "RELAY_STDLIB is `{}`, which is not a folder",
                    dir.display()
                ));
            }
            let path = dir.join(format!("{name}.relay"));
            if path.exists() {
                let text = crate::files::read_source(&path)?;
                return Ok(Some((text, Some(path))));
            }
        }
        Ok(STDLIB
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| (t.to_string(), None)))
    }

    fn file(&self, path: &Path) -> Result<String, String> {
        crate::files::read_source(path)
    }
}

/// Where a name was defined, and through which top-level `use` it came in.
#[derive(Debug, Clone)]
struct DefSite {
    at: Origin,
    via: Option<Origin>,
}

#[derive(Clone)]
struct PendingTraffic {
    index: usize,
    spec: TrafficSpec,
    origin: Origin,
}

/// The checker's state; statements can be fed one by one (the REPL does).
#[derive(Clone)]
pub struct Checker<'l> {
    loader: &'l dyn Loader,
    /// The program so far.
    pub program: Program,
    station_spans: HashMap<String, Origin>,
    payload_spans: HashMap<String, Origin>,
    /// Where every station, payload and `let` name was defined.
    defs: HashMap<String, DefSite>,
    /// Station and payload indices by name (for payloads, before traffic is inserted).
    station_ids: HashMap<String, usize>,
    payload_ids: HashMap<String, usize>,
    /// The `use` statements being followed, outermost first.
    use_stack: Vec<Origin>,
    /// Modules already loaded (`std/NAME` or a canonical path): each is loaded once.
    loaded: std::collections::HashSet<String>,
    payload_at: Vec<usize>,
    traffic: Vec<PendingTraffic>,
    import_stack: Vec<PathBuf>,
    /// Payload names an `optimize` frees, resolved once traffic is generated.
    free_names: Vec<(Ident, SourceFile)>,
    /// Problems found so far.
    pub problems: Vec<Problem>,
    /// Warnings found while evaluating (which borrows the checker immutably).
    lints: std::cell::RefCell<Vec<Problem>>,
}

fn err(
    src: &SourceFile,
    code: Code,
    span: Span,
    msg: impl Into<String>,
    label: impl Into<String>,
) -> Problem {
    Problem::error(code, src, span, msg, label)
}

impl<'l> Checker<'l> {
    /// A checker with an empty program.
    pub fn new(loader: &'l dyn Loader) -> Self {
        Self {
            loader,
            program: Program::default(),
            station_spans: HashMap::new(),
            payload_spans: HashMap::new(),
            defs: HashMap::new(),
            station_ids: HashMap::new(),
            payload_ids: HashMap::new(),
            use_stack: Vec::new(),
            loaded: std::collections::HashSet::new(),
            payload_at: Vec::new(),
            traffic: Vec::new(),
            import_stack: Vec::new(),
            free_names: Vec::new(),
            problems: Vec::new(),
            lints: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// Parses and checks a whole file (imports included).
    pub fn check_file(&mut self, name: &str, text: &str, path: Option<&Path>) {
        let src = source_file(name, text);
        let (stmts, syntax_errors) = syntax::parse(text);
        for e in syntax_errors {
            self.problems.push(
                err(
                    &src,
                    Code::Syntax,
                    e.span,
                    format!("syntax error: {}", e.message),
                    e.message.clone(),
                )
                .with_help(e.help.clone().unwrap_or_else(syntax::statement_help)),
            );
        }
        let dir = path.and_then(|p| p.parent()).map(Path::to_path_buf);
        if let Some(p) = path {
            let canon = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
            self.loaded.insert(canon.display().to_string());
            if !self.program.inputs.contains(&canon) {
                self.program.inputs.push(canon.clone());
            }
            self.import_stack.push(canon);
        }
        for st in &stmts {
            self.statement(&src, &st.stmt, st.span, dir.as_deref());
            let lints = std::mem::take(&mut *self.lints.borrow_mut());
            self.problems.extend(lints);
        }
        if path.is_some() {
            self.import_stack.pop();
        }
    }

    /// Finishes the program: generates traffic and returns it, or all problems found.
    pub fn finish(mut self) -> Result<(Program, Vec<Problem>), Vec<Problem>> {
        self.generate_traffic();
        self.resolve_free();
        let ops: usize = self
            .program
            .scenario
            .payloads
            .iter()
            .map(|p| p.ops.len())
            .sum();
        if ops > MAX_OPERATIONS
            && let Some(o) = self.program.op_origins.iter().flatten().nth(MAX_OPERATIONS)
        {
            let p = err(
                &o.src,
                Code::Limit,
                o.span,
                format!("the mission has {ops} operations, over relay's limit of {MAX_OPERATIONS}"),
                "over the limit from here",
            )
            .with_help("split the plan into several missions");
            self.problems.push(p);
        }
        if self.problems.iter().any(Problem::is_error) {
            Err(self.problems)
        } else {
            Ok((self.program, self.problems))
        }
    }

    fn resolve_free(&mut self) {
        if self.free_names.is_empty() {
            return;
        }
        let names = std::mem::take(&mut self.free_names);
        let mut ids = Vec::new();
        for (id, src) in &names {
            if let Some(k) = self.push(self.payload_id(src, id)) {
                ids.push(k);
            }
        }
        if let Some((spec, _)) = self.program.optimize.as_mut() {
            spec.free = Some(ids);
        }
    }

    fn generate_traffic(&mut self) {
        for t in std::mem::take(&mut self.traffic).into_iter().rev() {
            match generate_traffic(&self.program.scenario, &t.spec) {
                Ok(payloads) => {
                    for (k, p) in payloads.into_iter().enumerate() {
                        let origins = vec![t.origin.clone(); p.ops.len()];
                        self.program.op_origins.insert(t.index + k, origins);
                        self.program.scenario.payloads.insert(t.index + k, p);
                    }
                }
                Err(e) => self.problems.push(
                    err(
                        &t.origin.src,
                        Code::Traffic,
                        t.origin.span,
                        format!("cannot generate this traffic: {e}"),
                        "this traffic",
                    )
                    .with_help("the two end stations must differ and have different periods"),
                ),
            }
        }
    }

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
                None => Err(self.unknown(
                    src,
                    id,
                    "quantity",
                    self.program.lets.keys().map(String::as_str),
                )),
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
                    acc = self.binary(src, op, acc, b, span, rhs.span())?;
                }
                Ok(acc)
            }
        }
    }

    /// One arithmetic step, with units checked and overflow named.
    fn binary(
        &self,
        src: &SourceFile,
        op: BinOp,
        a: Quantity,
        b: Quantity,
        span: Span,
        rhs_span: Span,
    ) -> Result<Quantity, Problem> {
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

    fn unknown<'a>(
        &self,
        src: &SourceFile,
        id: &Ident,
        what: &str,
        candidates: impl IntoIterator<Item = &'a str>,
    ) -> Problem {
        // A suggestion looks at most this many names, and a list shows at most 20: a
        // huge script with many errors stays fast and its messages short.
        const LOOK: usize = 5000;
        let c: Vec<&str> = candidates.into_iter().take(LOOK + 1).collect();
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
    fn quantity(&self, src: &SourceFile, e: &Expr, dim: Dim, what: &str) -> Result<f64, Problem> {
        let q = self.eval(src, e).map_err(|p| unit_help_for(p, dim, what))?;
        if q.dim != dim {
            let (name, example) = dim.describe();
            let found = if q.dim == Dim::NONE {
                "a number without a unit".to_string()
            } else {
                q.dim.to_string()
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

    fn count(&self, src: &SourceFile, e: &Expr, what: &str) -> Result<usize, Problem> {
        self.count_up_to(src, e, what, MAX_COUNT)
    }

    /// A whole number in `0..=max`; the message names the limit.
    fn count_up_to(
        &self,
        src: &SourceFile,
        e: &Expr,
        what: &str,
        max: u64,
    ) -> Result<usize, Problem> {
        let v = self.quantity(src, e, Dim::NONE, what)?;
        if v < 0.0 || v.fract() != 0.0 {
            return Err(err(
                src,
                Code::Range,
                e.span(),
                format!("{what} must be a whole number >= 0, got {v}"),
                "not a count",
            )
            .with_help("write a whole number such as 2"));
        }
        if v > max as f64 {
            return Err(err(
                src,
                Code::Limit,
                e.span(),
                format!("{what} is {v:e}, over relay's limit of {max}"),
                "too large",
            )
            .with_help(format!("write a whole number up to {max}")));
        }
        Ok(v as usize)
    }

    fn word<'a>(
        &self,
        src: &SourceFile,
        v: &'a Value,
        what: &str,
        choices: &[&str],
    ) -> Result<&'a str, Problem> {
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

    fn station_ref(&self, src: &SourceFile, v: &Value) -> Result<usize, Problem> {
        match v {
            Value::Expr(Expr::Name(id)) => self.station_id(src, id),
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

    fn payload_id(&self, src: &SourceFile, id: &Ident) -> Result<usize, Problem> {
        let payloads = &self.program.scenario.payloads;
        let found = match self.payload_ids.get(&id.name) {
            Some(&k) if payloads.get(k).is_some_and(|p| p.name == id.name) => Some(k),
            // Traffic inserts payloads, so the index may be stale: search.
            _ => payloads.iter().position(|p| p.name == id.name),
        };
        found.ok_or_else(|| {
            self.unknown(src, id, "payload", payloads.iter().map(|p| p.name.as_str()))
        })
    }

    fn station_id(&self, src: &SourceFile, id: &Ident) -> Result<usize, Problem> {
        self.station_ids.get(&id.name).copied().ok_or_else(|| {
            self.unknown(
                src,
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

    fn expr_of<'a>(&self, src: &SourceFile, v: &'a Value) -> Result<&'a Expr, Problem> {
        match v {
            Value::Expr(e) => Ok(e),
            Value::List(_, s) => {
                Err(
                    err(src, Code::Value, *s, "a list is not allowed here", "list")
                        .with_help("lists are for per-station fields of `network`"),
                )
            }
        }
    }

    /// Checks field names against the accepted ones and duplicates.
    fn fields<'a>(
        &mut self,
        src: &SourceFile,
        kind: &str,
        fields: &'a [Field],
        accepted: &[&str],
    ) -> HashMap<&'a str, &'a Field> {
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

    fn required<'a>(
        &mut self,
        src: &SourceFile,
        map: &HashMap<&str, &'a Field>,
        name: &str,
        kind: &str,
        at: Span,
        example: &str,
    ) -> Option<&'a Field> {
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
    #[allow(clippy::too_many_arguments)]
    fn required_positive(
        &mut self,
        src: &SourceFile,
        map: &HashMap<&str, &Field>,
        name: &str,
        kind: &str,
        at: Span,
        example: &str,
        dim: Dim,
    ) -> Option<f64> {
        let f = self.required(src, map, name, kind, at, example)?;
        let e = self.push(self.expr_of(src, &f.value))?;
        self.positive(src, e, dim, name)
    }

    fn push<T>(&mut self, r: Result<T, Problem>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(p) => {
                self.problems.push(p);
                None
            }
        }
    }

    /// Records a new station (or payload) name; reports it if the name is taken.
    fn register_name(&mut self, src: &SourceFile, id: &Ident, station: bool) -> bool {
        let taken =
            self.station_spans.contains_key(&id.name) || self.payload_spans.contains_key(&id.name);
        if taken {
            let p = self.duplicate(
                src,
                id,
                format!("`{}` is already defined", id.name),
                "defined again here",
                "stations and payloads need distinct names",
            );
            self.problems.push(p);
            return false;
        }
        self.define(src, id);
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

    /// Every defined name (stations, payloads, `let`s).
    pub fn defined_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.defs.keys().cloned().collect();
        v.sort();
        v
    }

    /// Records where a name is defined.
    fn define(&mut self, src: &SourceFile, id: &Ident) {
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
    fn duplicate(
        &self,
        src: &SourceFile,
        id: &Ident,
        message: String,
        label: &str,
        help: &str,
    ) -> Problem {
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
            (_, Some(w)) => p.with_help(format!("the first definition is at {w}; {help}")),
            _ => p.with_help(help),
        }
    }

    /// Checks one statement and adds it to the program.
    pub fn statement(&mut self, src: &SourceFile, stmt: &Stmt, span: Span, dir: Option<&Path>) {
        match stmt {
            Stmt::Use(target) => self.use_stmt(src, target, span, dir),
            Stmt::Let(id, e) => {
                if let Some(q) = self.push(self.eval(src, e)) {
                    if self.program.lets.contains_key(&id.name) {
                        let p = self.duplicate(
                            src,
                            id,
                            format!("`{}` is already bound", id.name),
                            "bound again",
                            "choose another name",
                        );
                        self.problems.push(p);
                    } else {
                        self.define(src, id);
                        self.program.lets.insert(id.name.clone(), q);
                    }
                }
            }
            Stmt::Set(id, v) => self.set_stmt(src, id, v),
            Stmt::Station(id, fields) => self.station_stmt(src, id, fields, span),
            Stmt::Network(id, fields) => self.network_stmt(src, id, fields, span),
            Stmt::Payload(id, fields) => self.payload_stmt(src, id, fields, span),
            Stmt::Eject {
                payload,
                from,
                to,
                after,
                tof,
                options,
            } => self.eject_stmt(
                src,
                span,
                payload,
                from.as_ref(),
                to,
                after.as_ref(),
                tof.as_ref(),
                options,
            ),
            Stmt::Traffic(mode, fields) => self.traffic_stmt(src, mode, fields, span),
            Stmt::Limit(id, e) => {
                if id.name != "vrel" {
                    self.problems.push(
                        err(
                            src,
                            Code::Value,
                            id.span,
                            format!("cannot limit `{}`", id.name),
                            "unknown limit",
                        )
                        .with_help("write `limit vrel 0.7 km/s`"),
                    );
                } else if let Some(v) = self.push(self.quantity(src, e, Dim::SPEED, "limit vrel")) {
                    if v > 0.0 {
                        self.program.scenario.settings.vrel_limit_km_s = Some(v);
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                e.span(),
                                "the v_rel limit must be positive",
                                "not positive",
                            )
                            .with_help("write e.g. `limit vrel 0.7 km/s`"),
                        );
                    }
                }
            }
            Stmt::Simulate => self.program.simulate = true,
            Stmt::Optimize(objective, fields) => self.optimize_stmt(src, objective, fields, span),
            Stmt::Report(items) => {
                for id in items {
                    match REPORTS.iter().find(|(n, _)| *n == id.name) {
                        Some((_, k)) => self.program.reports.push(*k),
                        None => self.problems.push(self.unknown(
                            src,
                            id,
                            "report",
                            REPORTS.iter().map(|r| r.0),
                        )),
                    }
                }
            }
        }
    }

    fn use_stmt(&mut self, src: &SourceFile, target: &UseTarget, span: Span, dir: Option<&Path>) {
        match target {
            UseTarget::Std(name) => match self.loader.std(name) {
                Ok(Some((text, file))) => {
                    if !self.loaded.insert(format!("std/{name}")) {
                        return;
                    }
                    if let Some(f) = file {
                        self.program.inputs.push(f);
                    }
                    self.follow_use(src, span, |c| c.check_file(&format!("std/{name}"), &text, None));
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
                    Ok(text) => self.follow_use(src, span, |c| {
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
    fn follow_use(&mut self, src: &SourceFile, span: Span, f: impl FnOnce(&mut Self)) {
        self.use_stack.push(Origin {
            src: src.clone(),
            span,
        });
        f(self);
        self.use_stack.pop();
    }

    fn set_stmt(&mut self, src: &SourceFile, id: &Ident, v: &Value) {
        const SETTINGS: &[&str] = &[
            "arc",
            "tolerance",
            "mu",
            "max_iterations",
            "gravity",
            "j2",
            "body_radius",
        ];
        match id.name.as_str() {
            "gravity" => {
                if let Some(w) = self.push(self.word(src, v, "gravity model", &["two_body", "j2"]))
                {
                    self.program.scenario.settings.gravity = if w == "j2" {
                        GravityModel::J2
                    } else {
                        GravityModel::TwoBody
                    };
                }
            }
            "j2" => {
                let r = self
                    .expr_of(src, v)
                    .and_then(|e| self.quantity(src, e, Dim::NONE, "j2"));
                if let Some(x) = self.push(r) {
                    if (0.0..=MAX_J2).contains(&x) {
                        self.program.scenario.settings.j2 = x;
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!("j2 must be in [0, {MAX_J2}], got {x:e}"),
                                "out of range",
                            )
                            .with_help("the Earth's J2 is 1.08262668e-3 (`j2_earth` in std/earth); 0 turns the J2 term off"),
                        );
                    }
                }
            }
            "body_radius" => {
                let r = self
                    .expr_of(src, v)
                    .and_then(|e| self.quantity(src, e, Dim::LENGTH, "body_radius"));
                if let Some(x) = self.push(r) {
                    if x > 0.0 && x <= MAX_A_KM {
                        self.program.scenario.settings.body_radius_km = x;
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!("body_radius must be positive and at most {MAX_A_KM:e} km, got {x} km"),
                                "out of range",
                            )
                            .with_help("the Earth's equatorial radius is 6378.137 km (`earth_radius` in std/earth)"),
                        );
                    }
                }
            }
            "arc" => {
                if let Some(w) = self.push(self.word(src, v, "arc rule", &["prograde", "short"])) {
                    self.program.scenario.settings.arc = if w == "short" {
                        ArcRule::Short
                    } else {
                        ArcRule::Prograde
                    };
                }
            }
            "tolerance" | "mu" => {
                let (dim, what) = if id.name == "mu" {
                    (Dim::MU, "mu")
                } else {
                    (Dim::LENGTH, "tolerance")
                };
                let r = self
                    .expr_of(src, v)
                    .and_then(|e| self.quantity(src, e, dim, what));
                let max = if id.name == "mu" {
                    MAX_MU_KM3_S2
                } else {
                    MAX_TOLERANCE_KM
                };
                if let Some(x) = self.push(r) {
                    if x > max {
                        let unit = if id.name == "mu" { "km^3/s^2" } else { "km" };
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!(
                                    "{what} = {x:e} {unit} is over relay's limit of {max:e} {unit}"
                                ),
                                "too large",
                            )
                            .with_help(if id.name == "mu" {
                                "the Earth's mu is 398600.4418 km^3/s^2 (`use std/earth`)"
                            } else {
                                "the coupling tolerance is a miss distance, such as `1 mm`"
                            }),
                        );
                    } else if x > 0.0 {
                        if id.name == "mu" {
                            self.program.scenario.settings.mu_km3_s2 = x;
                        } else {
                            self.program.scenario.settings.tolerance_km = x;
                        }
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!("{what} must be positive"),
                                "not positive",
                            )
                            .with_help("use a value greater than zero"),
                        );
                    }
                }
            }
            "max_iterations" => {
                let r = self
                    .expr_of(src, v)
                    .and_then(|e| self.count(src, e, "max_iterations"));
                if let Some(n) = self.push(r) {
                    if n >= 1 {
                        self.program.scenario.settings.max_iterations = n as u32;
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                "max_iterations must be at least 1",
                                "zero",
                            )
                            .with_help("write e.g. `set max_iterations 50`"),
                        );
                    }
                }
            }
            _ => self
                .problems
                .push(self.unknown(src, id, "setting", SETTINGS.iter().copied())),
        }
    }

    fn angle(&mut self, src: &SourceFile, map: &HashMap<&str, &Field>, name: &str) -> Option<f64> {
        let f = map.get(name)?;
        let r = self
            .expr_of(src, &f.value)
            .and_then(|e| self.quantity(src, e, Dim::ANGLE, name));
        self.push(r)
    }

    fn positive(&mut self, src: &SourceFile, e: &Expr, dim: Dim, what: &str) -> Option<f64> {
        let v = self.push(self.quantity(src, e, dim, what))?;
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

    fn station_stmt(&mut self, src: &SourceFile, id: &Ident, fields: &[Field], span: Span) {
        let map = self.fields(src, "station", fields, STATION_FIELDS);
        let a = self
            .required(src, &map, "a", "a station", id.span, "8946.5 km")
            .and_then(|f| {
                let r = self
                    .expr_of(src, &f.value)
                    .and_then(|e| self.quantity(src, e, Dim::LENGTH, "a"));
                self.push(r).map(|v| (v, f.value.span()))
            });
        let mass = self.required_positive(
            src,
            &map,
            "mass",
            "a station",
            id.span,
            "1000 kg",
            Dim::MASS,
        );
        let e = match map.get("e") {
            Some(f) => {
                let r = self
                    .expr_of(src, &f.value)
                    .and_then(|x| self.quantity(src, x, Dim::NONE, "e"));
                match self.push(r) {
                    Some(e) if (0.0..1.0).contains(&e) => Some(e),
                    Some(_) => {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                f.value.span(),
                                "a station's eccentricity must be in [0, 1)",
                                "not a closed orbit",
                            )
                            .with_help("stations are on elliptic or circular orbits: 0 <= e < 1"),
                        );
                        None
                    }
                    None => None,
                }
            }
            None => Some(0.0),
        };
        let i = self.angle(src, &map, "i").unwrap_or(0.0);
        let raan = self.angle(src, &map, "raan").unwrap_or(0.0);
        let argp = self.angle(src, &map, "argp");
        let nu = self.angle(src, &map, "nu");
        let u = self.angle(src, &map, "u");
        if let (Some(uf), Some(e)) = (map.get("u"), e)
            && e > 0.0
        {
            self.problems.push(
                err(
                    src,
                    Code::Field,
                    uf.name.span,
                    "`u` is for circular orbits",
                    "argument of latitude",
                )
                .with_help("for e > 0 give `argp` and `nu`"),
            );
        }
        if let (Some(uf), true) = (map.get("u"), argp.is_some() || nu.is_some()) {
            self.problems.push(
                err(
                    src,
                    Code::Field,
                    uf.name.span,
                    "give either `u` or `argp` and `nu`, not both",
                    "u with argp/nu",
                )
                .with_help("u = argp + nu: keep one form"),
            );
        }
        let Some((a, a_span)) = a else { return };
        if a < EARTH_RADIUS_KM {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    a_span,
                    format!("a = {a} km is below the Earth's radius ({EARTH_RADIUS_KM} km)"),
                    "inside the Earth",
                )
                .with_help("a station orbits above 6378.137 km"),
            );
            return;
        }
        let (Some(mass), Some(e)) = (mass, e) else {
            return;
        };
        if e > 0.0 && a * (1.0 - e) < EARTH_RADIUS_KM {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    span,
                    "this orbit's periapsis is inside the Earth",
                    "periapsis too low",
                )
                .with_help("raise a or lower e so that a (1 - e) > 6378.137 km"),
            );
            return;
        }
        let elements = Elements {
            a_km: a,
            e,
            i_rad: i,
            raan_rad: raan,
            argp_rad: argp.unwrap_or(0.0),
            nu_rad: u.or(nu).unwrap_or(0.0),
        };
        self.add_station(src, id, mass, elements);
    }

    fn add_station(&mut self, src: &SourceFile, id: &Ident, mass_kg: f64, elements: Elements) {
        if !(elements.a_km <= MAX_A_KM) {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    id.span,
                    format!(
                        "station {} would have a = {:e} km, beyond relay's limit of {MAX_A_KM:e} km",
                        id.name, elements.a_km
                    ),
                    "orbit too large",
                )
                .with_help("the Earth's sphere of influence ends near 0.93 million km: give a smaller a"),
            );
            return;
        }
        if !self.register_name(src, id, true) {
            return;
        }
        self.station_ids
            .insert(id.name.clone(), self.program.scenario.stations.len());
        self.program.scenario.stations.push(StationSpec {
            name: id.name.clone(),
            mass_kg,
            elements,
        });
    }

    /// A per-station field of `network`: one value for all, or a list of `count`.
    fn per_station(
        &mut self,
        src: &SourceFile,
        f: &Field,
        count: usize,
        dim: Dim,
    ) -> Option<Vec<f64>> {
        match &f.value {
            Value::Expr(e) => self
                .push(self.quantity(src, e, dim, &f.name.name))
                .map(|v| vec![v; count]),
            Value::List(items, span) => {
                if items.len() != count {
                    self.problems.push(
                        err(
                            src,
                            Code::Value,
                            *span,
                            format!("{} values for {count} stations", items.len()),
                            "wrong length",
                        )
                        .with_help(format!("give one value, or a list of {count}")),
                    );
                    return None;
                }
                let vals: Vec<Option<f64>> = items
                    .iter()
                    .map(|e| self.push(self.quantity(src, e, dim, &f.name.name)))
                    .collect();
                vals.into_iter().collect()
            }
        }
    }

    fn network_stmt(&mut self, src: &SourceFile, id: &Ident, fields: &[Field], span: Span) {
        let map = self.fields(src, "network", fields, NETWORK_FIELDS);
        let Some(sf) = self.required(src, &map, "spacing", "a network", id.span, "dv") else {
            return;
        };
        let Some(kind) =
            self.push(self.word(src, &sf.value, "spacing", &["radius", "energy", "dv"]))
        else {
            return;
        };
        let count = self
            .required(src, &map, "count", "a network", id.span, "5")
            .and_then(|f| {
                let r = self
                    .expr_of(src, &f.value)
                    .and_then(|e| self.count(src, e, "count"));
                self.push(r)
            });
        let length = |this: &mut Self, name: &str, example: &str| {
            this.required_positive(
                src,
                &map,
                name,
                "this network",
                id.span,
                example,
                Dim::LENGTH,
            )
        };
        let first = length(self, "first", "8946.5 km");
        let strategy = match kind {
            "dv" => {
                let dv = self.required_positive(
                    src,
                    &map,
                    "dv",
                    "a dv network",
                    id.span,
                    "0.5 km/s",
                    Dim::SPEED,
                );
                match (first, dv) {
                    (Some(first_km), Some(dv_km_s)) => {
                        Some(SpacingStrategy::EqualDepartureDv { first_km, dv_km_s })
                    }
                    _ => None,
                }
            }
            _ => {
                let last = length(self, "last", "44782.5 km");
                match (first, last) {
                    (Some(first_km), Some(last_km)) if kind == "radius" => {
                        Some(SpacingStrategy::EqualRadius { first_km, last_km })
                    }
                    (Some(first_km), Some(last_km)) => {
                        Some(SpacingStrategy::EqualEnergy { first_km, last_km })
                    }
                    _ => None,
                }
            }
        };
        let Some(count) = count else { return };
        let mass_f = self.required(src, &map, "mass", "a network", id.span, "1000 kg");
        let masses = mass_f.and_then(|f| self.per_station(src, f, count, Dim::MASS));
        let us = match map.get("u") {
            Some(f) => self.per_station(src, f, count, Dim::ANGLE),
            None => Some(vec![0.0; count]),
        };
        let i = self.angle(src, &map, "i").unwrap_or(0.0);
        let raan = self.angle(src, &map, "raan").unwrap_or(0.0);
        let (Some(strategy), Some(masses), Some(us)) = (strategy, masses, us) else {
            return;
        };
        if let Some(m) = masses.iter().find(|m| **m <= 0.0) {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    mass_f.map_or(span, |f| f.value.span()),
                    format!("station mass must be positive, got {m} kg"),
                    "not positive",
                )
                .with_help("use masses above zero"),
            );
            return;
        }
        match astro::space_stations(strategy, count, self.program.scenario.settings.mu_km3_s2) {
            Ok(radii) => {
                if radii[0] < EARTH_RADIUS_KM {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            span,
                            "the first station is inside the Earth",
                            "too low",
                        )
                        .with_help("start above 6378.137 km"),
                    );
                    return;
                }
                for (k, a) in radii.iter().enumerate() {
                    let name = Ident {
                        name: format!("{}{}", id.name, k + 1),
                        span: id.span,
                    };
                    self.add_station(
                        src,
                        &name,
                        masses[k],
                        Elements::circular(*a, us[k], i, raan),
                    );
                }
            }
            Err(e) => self.problems.push(
                err(
                    src,
                    Code::Range,
                    span,
                    format!("cannot space this network: {e}"),
                    "this network",
                )
                .with_help("check the radii (increasing) and the design delta-v"),
            ),
        }
    }

    fn payload_stmt(&mut self, src: &SourceFile, id: &Ident, fields: &[Field], _span: Span) {
        let map = self.fields(src, "payload", fields, PAYLOAD_FIELDS);
        let mass =
            self.required_positive(src, &map, "mass", "a payload", id.span, "10 kg", Dim::MASS);
        let at = self
            .required(src, &map, "at", "a payload", id.span, "S1")
            .and_then(|f| self.push(self.station_ref(src, &f.value)));
        let (Some(mass_kg), Some(at)) = (mass, at) else {
            return;
        };
        let station = &self.program.scenario.stations[at];
        if station.mass_kg <= mass_kg {
            let p = err(
                src,
                Code::Plan,
                map["mass"].value.span(),
                format!(
                    "payload {} ({mass_kg} kg) is not lighter than its station {} ({} kg)",
                    id.name, station.name, station.mass_kg
                ),
                "too heavy",
            )
            .with_help(
                "a station throws and catches payloads much lighter than itself: lower `mass`",
            );
            self.problems.push(p);
            return;
        }
        if !self.register_name(src, id, false) {
            return;
        }
        self.payload_ids
            .insert(id.name.clone(), self.program.scenario.payloads.len());
        self.program.scenario.payloads.push(PayloadSpec {
            name: id.name.clone(),
            mass_kg,
            at,
            ops: vec![],
        });
        self.program.op_origins.push(vec![]);
        self.payload_at.push(at);
    }

    fn timing(
        &mut self,
        src: &SourceFile,
        t: &TimingAst,
        what: &str,
        strictly_positive: bool,
    ) -> Option<Timing> {
        match t {
            TimingAst::Hohmann(_) => Some(Timing::Hohmann),
            TimingAst::Expr(e) => {
                let v = self.push(self.quantity(src, e, Dim::TIME, what))?;
                if v < 0.0 || (strictly_positive && v == 0.0) {
                    let bound = if strictly_positive {
                        "positive"
                    } else {
                        "zero or more"
                    };
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            e.span(),
                            format!("{what} must be {bound}, got {v} s"),
                            "out of range",
                        )
                        .with_help(format!("write a {what} that is {bound}, or `hohmann`")),
                    );
                    return None;
                }
                Some(Timing::Seconds(v))
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn eject_stmt(
        &mut self,
        src: &SourceFile,
        span: Span,
        payload: &Ident,
        from: Option<&Ident>,
        to: &Ident,
        after: Option<&TimingAst>,
        tof: Option<&TimingAst>,
        options: &[Field],
    ) {
        let p = self.push(self.payload_id(src, payload));
        let target = self.push(self.station_id(src, to));
        let from_id = from.and_then(|f| self.push(self.station_id(src, f)).map(|s| (s, f)));
        let wait = match after {
            Some(t) => self.timing(src, t, "wait", false),
            None => {
                self.problems.push(err(src, Code::Missing, span, "this ejection does not say when", "no `after`").with_help("add `after 1000 s` (or `after hohmann`), or write `hohmann` for both wait and tof"));
                None
            }
        };
        let tof_t = match tof {
            Some(t) => self.timing(src, t, "time of flight", true),
            None if after.is_some() => {
                self.problems.push(
                    err(
                        src,
                        Code::Missing,
                        span,
                        "this ejection has no time of flight",
                        "no `tof`",
                    )
                    .with_help("add `tof 3500 s` or `tof hohmann`"),
                );
                None
            }
            None => None,
        };
        let mut op_fields = (0u32, Branch::Left, None);
        let map = self.fields(src, "ejection option", options, &["revs", "branch", "arc"]);
        if let Some(f) = map.get("revs") {
            let r = self
                .expr_of(src, &f.value)
                .and_then(|e| self.count(src, e, "revs"));
            op_fields.0 = self.push(r).unwrap_or(0) as u32;
        }
        if let Some(f) = map.get("branch")
            && let Some(w) = self.push(self.word(src, &f.value, "branch", &["left", "right"]))
        {
            op_fields.1 = if w == "right" {
                Branch::Right
            } else {
                Branch::Left
            };
        }
        if let Some(f) = map.get("arc")
            && let Some(w) = self.push(self.word(src, &f.value, "arc rule", &["prograde", "short"]))
        {
            op_fields.2 = Some(if w == "short" {
                ArcRule::Short
            } else {
                ArcRule::Prograde
            });
        }
        let (Some(p), Some(target)) = (p, target) else {
            return;
        };
        let at = self.payload_at[p];
        let st = |s: usize| self.program.scenario.stations[s].name.clone();
        if let Some((f, fid)) = from_id
            && f != at
        {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    fid.span,
                    format!("{} is on {} here, not on {}", payload.name, st(at), st(f)),
                    "not where the payload is",
                )
                .with_help(format!("write `from {}` or drop `from`", st(at))),
            );
            return;
        }
        if target == at {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    to.span,
                    format!("{} is already on {}", payload.name, st(at)),
                    "target is the origin",
                )
                .with_help("eject it to another station"),
            );
            return;
        }
        let (Some(wait), Some(tof)) = (wait, tof_t) else {
            return;
        };
        let (revs, branch, arc) = op_fields;
        self.program.scenario.payloads[p].ops.push(Operation {
            from: from_id.map(|(f, _)| f),
            target,
            wait,
            tof,
            arc,
            revs,
            branch,
        });
        self.program.op_origins[p].push(Origin {
            src: src.clone(),
            span,
        });
        self.payload_at[p] = target;
    }

    fn optimize_stmt(&mut self, src: &SourceFile, objective: &Ident, fields: &[Field], span: Span) {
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
        let obj = match objective.name.as_str() {
            "energy" => Some(Objective::Energy),
            "eccentricity" => Some(Objective::Eccentricity),
            "apsis" => Some(Objective::Apsis),
            _ => {
                self.problems.push(self.unknown(
                    src,
                    objective,
                    "objective",
                    ["energy", "eccentricity", "apsis"],
                ));
                None
            }
        };
        let map = self.fields(src, "optimize", fields, OPTIMIZE_FIELDS);
        let mut spec = OptimizeSpec::default();
        if let Some(f) = map.get("method")
            && let Some(w) = self.push(self.word(src, &f.value, "method", &["ga", "cmaes", "de"]))
        {
            spec.method = match w {
                "ga" => Method::Ga,
                "de" => Method::De,
                _ => Method::Cmaes,
            };
        }
        let count = |this: &mut Self, name: &str, min: usize| -> Option<usize> {
            let f = map.get(name)?;
            let max = if name == "seed" { MAX_SEED } else { MAX_COUNT };
            let r = this
                .expr_of(src, &f.value)
                .and_then(|e| this.count_up_to(src, e, name, max));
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
        for (name, slot, max) in [
            ("margin", &mut spec.margin, 0.5),
            ("tof_range", &mut spec.tof_range, 0.9),
        ] {
            if let Some(f) = map.get(name) {
                let r = self
                    .expr_of(src, &f.value)
                    .and_then(|e| self.quantity(src, e, Dim::NONE, name));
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

    fn traffic_stmt(&mut self, src: &SourceFile, mode: &Ident, fields: &[Field], span: Span) {
        let mode_v = match mode.name.as_str() {
            "staggered" => Some(TrafficMode::Staggered),
            "simultaneous" => Some(TrafficMode::Simultaneous),
            _ => {
                self.problems.push(self.unknown(
                    src,
                    mode,
                    "traffic mode",
                    ["staggered", "simultaneous"],
                ));
                None
            }
        };
        let map = self.fields(src, "traffic", fields, TRAFFIC_FIELDS);
        let count = |this: &mut Self, name: &str| {
            this.required(src, &map, name, "traffic", mode.span, "1")
                .and_then(|f| {
                    let r = this
                        .expr_of(src, &f.value)
                        .and_then(|e| this.count(src, e, name));
                    this.push(r)
                })
        };
        let raise = count(self, "raise");
        let descend = count(self, "descend");
        let mass =
            self.required_positive(src, &map, "mass", "traffic", mode.span, "10 kg", Dim::MASS);
        let from = self
            .required(src, &map, "from", "traffic", mode.span, "S1")
            .and_then(|f| self.push(self.station_ref(src, &f.value)));
        let to = self
            .required(src, &map, "to", "traffic", mode.span, "S5")
            .and_then(|f| self.push(self.station_ref(src, &f.value)));
        let prefix = |name: &str, default: &str| match map.get(name).map(|f| &f.value) {
            Some(Value::Expr(Expr::Str(s, _))) => s.clone(),
            Some(Value::Expr(Expr::Name(i))) => i.name.clone(),
            _ => default.to_string(),
        };
        let (up, down) = (prefix("up", "U"), prefix("down", "D"));
        let via = match map.get("via").map(|f| &f.value) {
            None => Some(None),
            Some(Value::List(items, _)) => {
                let ids: Vec<Option<usize>> = items
                    .iter()
                    .map(|e| match e {
                        Expr::Name(id) => self.push(self.station_id(src, id)),
                        other => {
                            self.problems.push(
                                err(
                                    src,
                                    Code::Value,
                                    other.span(),
                                    "expected a station name",
                                    "not a station",
                                )
                                .with_help("write `via: [S2, S3, S4]`"),
                            );
                            None
                        }
                    })
                    .collect();
                ids.into_iter().collect::<Option<Vec<usize>>>().map(Some)
            }
            Some(v) => self.push(self.station_ref(src, v)).map(|s| Some(vec![s])),
        };
        let (Some(mode_v), Some(raise), Some(descend), Some(mass_kg), Some(from), Some(to)) =
            (mode_v, raise, descend, mass, from, to)
        else {
            return;
        };
        let Some(via) = via else { return };
        if let (Some(v), Some(Value::List(items, _))) = (&via, map.get("via").map(|f| &f.value)) {
            for (k, &s) in v.iter().enumerate() {
                if v[..k].contains(&s) {
                    let name = &self.program.scenario.stations[s].name;
                    self.problems.push(
                        err(
                            src,
                            Code::Plan,
                            items[k].span(),
                            format!("`via` lists {name} twice"),
                            "again",
                        )
                        .with_help("name each station between the ends once, in route order"),
                    );
                    return;
                }
            }
        }
        if let Some(v) = &via
            && v.iter().any(|&s| s == from || s == to)
        {
            let f = map["via"];
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    f.value.span(),
                    "`via` lists an end station",
                    "end station in via",
                )
                .with_help("`via` names only the stations between `from` and `to`"),
            );
            return;
        }
        if from == to {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    span,
                    "traffic needs two different end stations",
                    "from = to",
                )
                .with_help("set `from` to the lowest and `to` to the highest station"),
            );
            return;
        }
        let stations = &self.program.scenario.stations;
        let hops = via
            .as_ref()
            .map_or(stations.len().saturating_sub(1), |v| v.len() + 1);
        let ops = (raise + descend).saturating_mul(hops.max(1));
        if ops > MAX_OPERATIONS {
            self.problems.push(
                err(
                    src,
                    Code::Limit,
                    span,
                    format!(
                        "this traffic makes up to {ops} operations, over relay's limit of {MAX_OPERATIONS} per mission"
                    ),
                    "too much traffic",
                )
                .with_help("send fewer payloads (`raise`, `descend`), or split the traffic into several missions"),
            );
            return;
        }
        let route: Vec<usize> = std::iter::once(from)
            .chain(via.iter().flatten().copied())
            .chain(std::iter::once(to))
            .collect();
        if let Some(&s) = route.iter().find(|&&s| stations[s].mass_kg <= mass_kg) {
            let st = &stations[s];
            let f = map["mass"];
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    f.value.span(),
                    format!(
                        "the payloads ({mass_kg} kg) are not lighter than station {} ({} kg)",
                        st.name, st.mass_kg
                    ),
                    "too heavy",
                )
                .with_help(
                    "a station throws and catches payloads much lighter than itself: lower `mass`",
                ),
            );
            return;
        }
        if stations[from].elements.a_km > stations[to].elements.a_km {
            self.problems.push(
                Problem::warning(
                    Code::Plan,
                    src,
                    span,
                    format!(
                        "`from` ({}) is above `to` ({}): the `raise` payloads descend and the `descend` payloads rise",
                        stations[from].name, stations[to].name
                    ),
                    "reversed ends",
                )
                .with_help("set `from` to the lower station and `to` to the higher one"),
            );
        }
        for k in 0..raise.max(descend) {
            for (n, pre) in [(raise, &up), (descend, &down)] {
                let name = format!("{pre}{}", k + 1);
                if k < n
                    && (self.station_spans.contains_key(&name)
                        || self.payload_spans.contains_key(&name))
                {
                    self.problems.push(
                        err(
                            src,
                            Code::Duplicate,
                            span,
                            format!("traffic would define `{name}`, which exists"),
                            "name clash",
                        )
                        .with_help("set `up:` and `down:` to other name prefixes"),
                    );
                    return;
                }
            }
        }
        let origin = Origin {
            src: src.clone(),
            span,
        };
        for (n, pre) in [(raise, &up), (descend, &down)] {
            for k in 0..n {
                self.payload_spans
                    .insert(format!("{pre}{}", k + 1), origin.clone());
            }
        }
        let spec = TrafficSpec {
            mode: mode_v,
            raise,
            descend,
            mass_kg,
            from,
            to,
            raise_prefix: up,
            descend_prefix: down,
            via,
        };
        self.traffic.push(PendingTraffic {
            index: self.program.scenario.payloads.len(),
            spec,
            origin,
        });
    }
}

/// A failed unit, re-helped with only the units of the dimension the field needs.
fn unit_help_for(mut p: Problem, dim: Dim, what: &str) -> Problem {
    if p.code != Code::Unit {
        return p;
    }
    let text = p
        .src
        .inner()
        .get(p.span.start..p.span.end)
        .unwrap_or("")
        .to_string();
    let fitting: Vec<&str> = unit_names()
        .into_iter()
        .filter(|u| parse_unit(u).is_ok_and(|(_, d)| d == dim))
        .collect();
    if fitting.is_empty() {
        return p;
    }
    let (name, _) = dim.describe();
    p.help = Some(match did_you_mean(&text, fitting.iter().copied()) {
        Some(s) => format!(
            "did you mean `{s}`? {what} needs {name}: {}",
            fitting.join(", ")
        ),
        None => format!("{what} needs {name}: {}", fitting.join(", ")),
    });
    p
}

/// Whether `name` is spelled like a unit (`s`, `km`, `kg`, ...).
fn is_unit_word(name: &str) -> bool {
    unit_names().contains(&name)
}

/// Parses and checks a script file with the file-system loader.
pub fn check_text(
    name: &str,
    text: &str,
    path: Option<&Path>,
) -> Result<(Program, Vec<Problem>), Vec<Problem>> {
    let loader = FsLoader;
    let mut c = Checker::new(&loader);
    c.check_file(name, text, path);
    c.finish()
}
