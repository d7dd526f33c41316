//! Checking: resolves names, units and ranges, validates the plan, and builds the
//! `Scenario`. Every problem of every file becomes a diagnostic; one run reports them all.

use super::diag::{Problem, SourceFile, line_col, source_file};
use super::keyword::did_you_mean;
use super::syntax::{
    self, BinOp, BlockField, Expr, Ident, Span, Stmt, TimingAst, UseTarget, Value,
};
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

use super::keyword::{Keyword, Spacing};

mod correct;
mod dispersion;
mod epoch;
mod eval;
mod expect;
mod forces;
mod imports;
mod loader;
mod maintenance;
mod names;
mod network;
mod optimize;
mod overrides;
mod plan;
mod settings;
pub(super) mod tether;
mod traffic;

pub use loader::{FsLoader, Loader, StdModule, std_names, std_text};

/// A value with its dimension, in km, s, kg, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    /// Value in base units.
    pub value: f64,
    /// Dimension.
    pub dim: Dim,
}

pub use crate::lang::keyword::ReportKind;
pub use expect::{DEFAULT_RTOL, Expectation, SnapshotTolerance, Subject};

pub use crate::lang::keyword::{BLOCKS, block_fields};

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

/// The largest seed: 2^53 - 1, since a larger number written in a script may be rounded
/// (2^53 + 1 reads as 2^53), and a seed must be the one written.
pub const MAX_SEED: u64 = (1 << 53) - 1;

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
    /// A repeated traffic (with its maintenance), and where it was written.
    pub campaign: Option<(crate::engine::maintenance::campaign::CampaignSpec, Origin)>,
    /// Where the campaign's `maintain` was written, if it has one.
    pub maintain_origin: Option<Origin>,
    /// After an `optimize OBJECTIVE, time`: the front found, by mission time.
    pub front: Vec<crate::optimize::nsga2::FrontPoint>,
    /// Every traffic and the payloads it made (indices into the scenario's payloads).
    pub traffic: Vec<(TrafficSpec, std::ops::Range<usize>)>,
    /// What the solved mission must show.
    pub expectations: Vec<Expectation>,
    /// `set snapshot`: the tolerances of `relay test`'s snapshot.
    pub snapshot: Option<SnapshotTolerance>,
    /// Where the `dispersion` and the `limit pickup` were written.
    pub dispersion_origins: (Option<Origin>, Option<Origin>),
    /// Where each station was declared, in the scenario's order.
    pub station_origins: Vec<Option<Origin>>,
    /// Where each payload was declared (a traffic's, where the traffic was written).
    pub payload_origins: Vec<Option<Origin>>,
    /// `set drift_plan`: the model of the plan `report drift` flies under the mission's.
    pub drift_plan: GravityModel,
    /// `optimize corrections { pickup: 99 % }`: each flight's correction times to choose,
    /// and where it was written.
    pub correction_search: Option<(crate::engine::dispersion::search::SearchSpec, Origin)>,
    /// Where the first `optimize corrections` was written (also one refused).
    pub correction_search_written: Option<Origin>,
}

impl Program {
    /// Where operation `op` (from 0) of payload `payload` was written.
    pub fn op_origin(&self, payload: usize, op: usize) -> Option<&Origin> {
        self.op_origins.get(payload)?.get(op)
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
    /// The file whose statements are being checked.
    src: SourceFile,
    /// Warnings found while evaluating (which borrows the checker immutably).
    lints: std::cell::RefCell<Vec<Problem>>,
    /// A repeated traffic, until `finish`.
    campaign: Option<maintenance::PendingCampaign>,
    /// The `expect`s, resolved once every payload exists.
    expects: Vec<expect::PendingExpect>,
    /// The `maintain` statement, until `finish`.
    maintain: Option<(crate::engine::maintenance::campaign::MaintainSpec, Origin)>,
    /// Whether a traffic was given `every` or `cycles` (even if it was refused).
    campaign_written: bool,
    /// Where the first `correct_at` of an ejection was written (it needs a `correct`).
    correct_at: Option<Origin>,
    /// Ejections `at` an epoch, resolved once the mission epoch is known.
    pending_at: Vec<epoch::PendingAt>,
    /// The epoch of the `at` being checked, between `timing` and `eject_stmt`.
    at_epoch: Option<crate::engine::epoch::MissionEpoch>,
    /// Whether a `set epoch` was written (even if it was refused).
    epoch_written: bool,
    /// Stations, payloads and `let`s whose declaration had an error: a reference to one is
    /// not a second diagnostic.
    refused: std::collections::HashSet<String>,
    /// Networks declared with an error: their stations' names (`S` gives S1, S2, ...).
    refused_networks: std::collections::HashSet<String>,
    /// `set j2` and `set body_radius` in this file, warned about if gravity is not J2.
    j2_only: Vec<(SourceFile, Span, &'static str)>,
    /// Where `set drag`, `set third_body` and the first ballistic coefficient were written.
    drag_origin: Option<Origin>,
    third_body_origin: Option<Origin>,
    ballistic_origin: Option<Origin>,
    /// `let` constants given other values by the caller, and whether each was used.
    overrides: Vec<overrides::Override>,
    /// The dispersion statements, until `finish`.
    dispersion: dispersion::PendingDispersion,
    /// Tether stations without a `catch:` of their own, given `set catch`'s in `finish`.
    tether_default_catch: Vec<usize>,
    /// Tether stations with `spin: auto`, and where it was written, held in `finish` to
    /// a throw aimed at their tips.
    tether_auto: Vec<(usize, Span, SourceFile)>,
    /// Stations an `eject` names, as thrower or target (even one refused).
    ejects_at: std::collections::HashSet<usize>,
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
            src: source_file("<none>", ""),
            campaign: None,
            expects: Vec::new(),
            maintain: None,
            campaign_written: false,
            correct_at: None,
            pending_at: Vec::new(),
            at_epoch: None,
            epoch_written: false,
            j2_only: Vec::new(),
            drag_origin: None,
            third_body_origin: None,
            ballistic_origin: None,
            refused: std::collections::HashSet::new(),
            refused_networks: std::collections::HashSet::new(),
            overrides: Vec::new(),
            dispersion: Default::default(),
            tether_default_catch: Vec::new(),
            tether_auto: Vec::new(),
            ejects_at: std::collections::HashSet::new(),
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
        // The file being checked is the context of every statement in it (a `use`
        // checks its file in its own context, then this one is restored).
        let outer = std::mem::replace(&mut self.src, src);
        for st in &stmts {
            self.statement(&st.stmt, st.span, dir.as_deref());
            let lints = std::mem::take(&mut *self.lints.borrow_mut());
            self.problems.extend(lints);
        }
        self.src = outer;
        if path.is_some() {
            self.import_stack.pop();
        }
    }

    /// Finishes the program: generates traffic and returns it, or all problems found.
    pub fn finish(mut self) -> Result<(Program, Vec<Problem>), Vec<Problem>> {
        self.resolve_at();
        self.check_j2_settings();
        self.check_force_settings();
        self.generate_traffic();
        self.finish_campaign();
        self.finish_tethers();
        self.finish_dispersion();
        self.resolve_expectations();
        self.resolve_free();
        let p = &mut self.program;
        p.station_origins = p
            .scenario
            .stations
            .iter()
            .map(|s| self.station_spans.get(&s.name).cloned())
            .collect();
        p.payload_origins = (0..p.scenario.payloads.len())
            .map(|i| {
                self.payload_spans
                    .get(&p.scenario.payloads[i].name)
                    .cloned()
                    .or_else(|| p.op_origins.get(i)?.first().cloned())
            })
            .collect();
        let ops = self.program.scenario.operations();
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
        // A repeated mission's payloads are its cycles' plan: the campaign flies them.
        if let Some((c, _)) = self.program.campaign.as_mut()
            && let crate::engine::maintenance::campaign::CycleTraffic::Repeat(t) = &mut c.traffic
        {
            *t = std::mem::take(&mut self.program.scenario.payloads);
        }
        let failed = self.problems.iter().any(Problem::is_error);
        self.problems.retain(|p| !p.quiet);
        if failed {
            Err(self.problems)
        } else {
            Ok((self.program, self.problems))
        }
    }

    /// Checks one statement and adds it to the program.
    pub fn statement(&mut self, stmt: &Stmt, span: Span, dir: Option<&Path>) {
        let before = self.problems.len();
        self.statement_inner(stmt, span, dir);
        // A declaration refused for an error still names something: references to it are
        // not diagnostics of their own.
        let declared = match stmt {
            Stmt::Station(id, _) => Some((id, self.station_ids.contains_key(&id.name))),
            Stmt::Payload(id, _) => Some((id, self.payload_ids.contains_key(&id.name))),
            Stmt::Let(id, _) => Some((id, self.program.lets.contains_key(&id.name))),
            _ => None,
        };
        let failed = self.problems[before..].iter().any(Problem::is_error);
        if let Some((id, false)) = declared
            && failed
        {
            self.refused.insert(id.name.clone());
        }
        // A network refused for an error names its stations NAME1, NAME2, ... all the same.
        if let Stmt::Network(id, _) = stmt
            && failed
            && !self.station_ids.contains_key(&format!("{}1", id.name))
        {
            self.refused_networks.insert(id.name.clone());
        }
    }

    fn statement_inner(&mut self, stmt: &Stmt, span: Span, dir: Option<&Path>) {
        let src = &self.src.clone();
        match stmt {
            Stmt::Use(target) => self.use_stmt(target, span, dir),
            Stmt::Let(id, e) => {
                let q = self.push(self.eval(src, e));
                if let Some(q) = q.and_then(|q| self.overridden(id, q)) {
                    if self.program.lets.contains_key(&id.name) {
                        let p = self.duplicate(
                            id,
                            format!("`{}` is already bound", id.name),
                            "bound again",
                            "choose another name",
                        );
                        self.problems.push(p);
                    } else {
                        self.define(id);
                        self.program.lets.insert(id.name.clone(), q);
                    }
                }
            }
            Stmt::Set(id, v, tail) => self.set_stmt(id, v, tail),
            Stmt::Station(id, fields) => self.station_stmt(id, fields, span),
            Stmt::Network(id, fields) => self.network_stmt(id, fields, span),
            Stmt::Payload(id, fields) => self.payload_stmt(id, fields, span),
            Stmt::Eject {
                payload,
                from,
                to,
                after,
                tof,
                options,
            } => self.eject_stmt(
                span,
                payload,
                from.as_ref(),
                to,
                (after.as_ref(), tof.as_ref()),
                options,
            ),
            Stmt::Toss {
                payload,
                from,
                when,
            } => self.toss_stmt(span, payload, from.as_ref(), when),
            Stmt::Catch {
                payload,
                station,
                when,
            } => self.catch_stmt(span, payload, station, when),
            Stmt::Traffic(mode, fields) => self.traffic_stmt(mode, fields, span),
            Stmt::Maintain(fields, at) => self.maintain_stmt(fields, *at),
            Stmt::Dispersion(fields, at) => self.dispersion_stmt(fields, *at),
            Stmt::Correct(fields, at) => self.correct_stmt(fields, *at),
            Stmt::Navigation(fields, at) => self.navigation_stmt(fields, *at),
            Stmt::Limit(id, e) if id.name == "pickup" => self.limit_pickup(e),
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
                        .with_help("write `limit vrel 0.7 km/s` or `limit pickup 99 %`"),
                    );
                } else if let Some(v) = self.push(self.quantity(e, Dim::SPEED, "limit vrel")) {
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
            Stmt::Expect(e) => self.expect_stmt(e, span),
            Stmt::Optimize(objectives, fields) => self.optimize_stmt(objectives, fields, span),
            Stmt::Report(items) => {
                for id in items {
                    match ReportKind::parse(&id.name) {
                        Some(k) => self.program.reports.push(k),
                        None => self
                            .problems
                            .push(self.unknown(id, "report", ReportKind::words())),
                    }
                }
            }
        }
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
    check_text_with(name, text, path, &[])
}

/// [`check_text`] with some `let` constants given other values: each override is a name
/// and an expression (`("spacing", "0.6 km/s")`), which must keep the constant's unit.
pub fn check_text_with(
    name: &str,
    text: &str,
    path: Option<&Path>,
    overrides: &[(String, String)],
) -> Result<(Program, Vec<Problem>), Vec<Problem>> {
    let loader = FsLoader;
    let mut c = Checker::new(&loader);
    c.set_overrides(overrides)?;
    c.check_file(name, text, path);
    c.unused_overrides();
    c.finish()
}

#[cfg(test)]
mod tests;
