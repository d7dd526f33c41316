//! The JSON object of a run, as typed serde structs: units in the key names, optional
//! parts left out when absent. `relay run --json`, the REPL's `:json` and the library all
//! produce it from these types.

use crate::engine::drift::DriftRow;
use crate::engine::{EventKind, OrbitSummary, Scenario, Solution};
use crate::lang::diag::Problem;
use serde::Serialize;

/// The `dispersion` object of `relay run --json`: each throw's miss, pickup probability and
/// correction, the mission's, and the Monte Carlo's, in metres and metres per second.
pub mod dispersion;
/// The JSON of maintenance: restore costs, the ledger, campaign cycles and restore burns.
pub mod maintenance;
/// The JSON of tethers: a tip event's arm and loads, and each payload at the mission's end.
pub mod tether;
pub use tether::{PayloadJson, TipJson};

/// One event.
#[derive(Debug, Clone, Serialize)]
pub struct EventJson {
    /// Position in time order, from 1.
    pub index: usize,
    /// `ejection`, `attachment` or `restore` (a station's maintenance burn).
    pub kind: &'static str,
    /// Time, s.
    pub time_s: f64,
    /// The calendar epoch of `time_s`, in the script's time scale (with `set epoch`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// Payload name (not for `restore`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload: Option<String>,
    /// Station where the event happens.
    pub station: String,
    /// Station the payload is thrown to (ejections), or this station (attachments).
    pub target: String,
    /// The station's position, km.
    pub r_km: [f64; 3],
    /// The station's velocity before the event, km/s.
    pub v_minus_km_s: [f64; 3],
    /// The station's velocity after the event, km/s.
    pub v_plus_km_s: [f64; 3],
    /// The station's a before, km.
    pub a_minus_km: f64,
    /// The station's a after, km.
    pub a_plus_km: f64,
    /// The station's e before.
    pub e_minus: f64,
    /// The station's e after.
    pub e_plus: f64,
    /// Relative speed of throw or catch, km/s (not for `restore`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_rel_km_s: Option<f64>,
    /// A restore burn: its delta-v, propellant and cycle.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub burn: Option<maintenance::BurnJson>,
    /// A finite restore's thrust arc: its start, end, thrust, direction and masses.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub arc: Option<maintenance::ArcJson>,
    /// The payload's delta-v (ejections), km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_v_km_s: Option<f64>,
    /// The arrival miss (attachments), km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub miss_km: Option<f64>,
    /// At a tether's tip: the arm, its loads and the payload at the tip.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tether: Option<TipJson>,
}

/// Orbit elements of a station at one time.
#[derive(Debug, Clone, Serialize)]
pub struct ElementsJson {
    /// Semi-major axis, km.
    pub a_km: f64,
    /// Eccentricity.
    pub e: f64,
    /// Specific energy, km^2/s^2.
    pub xi_km2_s2: f64,
    /// Periapsis radius, km.
    pub rp_km: f64,
    /// Apoapsis radius, km.
    pub ra_km: f64,
}

impl From<&OrbitSummary> for ElementsJson {
    fn from(s: &OrbitSummary) -> Self {
        Self {
            a_km: s.a_km,
            e: s.e,
            xi_km2_s2: s.xi_km2_s2,
            rp_km: s.rp_km,
            ra_km: s.ra_km,
        }
    }
}

/// A state vector.
#[derive(Debug, Clone, Serialize)]
pub struct StateJson {
    /// Position, km.
    pub r_km: [f64; 3],
    /// Velocity, km/s.
    pub v_km_s: [f64; 3],
}

/// One station's start and end.
#[derive(Debug, Clone, Serialize)]
pub struct StationJson {
    /// Station name.
    pub name: String,
    /// Elements at t = 0.
    pub initial: ElementsJson,
    /// Elements after its last event.
    #[serde(rename = "final")]
    pub final_: ElementsJson,
    /// State at the mission time.
    pub final_state: StateJson,
}

/// The network costs.
#[derive(Debug, Clone, Serialize)]
pub struct CostsJson {
    /// Energy cost, km^2/s^2.
    pub energy_km2_s2: f64,
    /// Eccentricity cost.
    pub eccentricity: f64,
    /// Apsis cost, km.
    pub apsis_km: f64,
}

/// How the coupled solve went.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergenceJson {
    /// Passes of the largest cyclic component.
    pub iterations: u32,
    /// Final largest residual, km.
    pub max_residual_km: f64,
    /// Largest arrival miss, km.
    pub max_miss_km: f64,
    /// Largest residual of each pass, km.
    pub residual_history_km: Vec<f64>,
}

/// One throw's drift under J2.
#[derive(Debug, Clone, Serialize)]
pub struct DriftJson {
    /// Payload name.
    pub payload: String,
    /// Operation number, from 1.
    pub op: usize,
    /// Station thrown from.
    pub from: String,
    /// Station aimed at.
    pub to: String,
    /// Departure, s.
    pub time_s: f64,
    /// The departure's calendar epoch (with `set epoch`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Miss at the planned arrival, km.
    pub drift_km: f64,
}

/// What an optimization did.
#[derive(Debug, Clone, Serialize)]
pub struct OptimizationJson {
    /// The objective's name.
    pub objective: &'static str,
    /// The method's name.
    pub method: &'static str,
    /// The seed.
    pub seed: u64,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Of those, spent by the local refinement.
    pub refine_evaluations: usize,
    /// The refinement's method ("gauss-newton hopping" or "nelder-mead"), null without one.
    pub refinement: Option<&'static str>,
    /// The best cost the global method reached, before the refinement.
    pub cost_global: f64,
    /// Cost of the estimated plan.
    pub cost_before: f64,
    /// Cost of the optimized plan.
    pub cost_after: f64,
    /// Wall time, s.
    pub elapsed_s: f64,
}

/// A diagnostic.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticJson {
    /// `error` or `warning`.
    pub severity: &'static str,
    /// Its code, such as `relay::unknown_name`.
    pub code: &'static str,
    /// The headline.
    pub message: String,
    /// What the span is.
    pub label: String,
    /// How to fix it.
    pub help: Option<String>,
    /// The file.
    pub file: String,
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
    /// Byte span in the file.
    pub span: SpanJson,
}

/// A byte span.
#[derive(Debug, Clone, Serialize)]
pub struct SpanJson {
    /// First byte.
    pub start: usize,
    /// One past the last.
    pub end: usize,
}

/// A solved mission.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionJson {
    /// Every event in time order.
    pub events: Vec<EventJson>,
    /// Every station.
    pub stations: Vec<StationJson>,
    /// Every payload at the mission's end.
    pub payloads: Vec<PayloadJson>,
    /// The costs.
    pub costs: CostsJson,
    /// The convergence record.
    pub convergence: ConvergenceJson,
    /// Time of the last event, s.
    pub mission_time_s: f64,
    /// The epoch of t = 0 (with `set epoch`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// The epoch of the last event (with `set epoch`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_epoch: Option<String>,
}

/// The whole object `relay run --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct RunJson {
    /// `ok`, `failed` (an `expect` does not hold), `checked` (no `simulate`) or `error`.
    pub status: &'static str,
    /// Warnings (and errors, when the status is `error`).
    pub diagnostics: Vec<DiagnosticJson>,
    /// Why nothing was solved (status `checked`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The solution.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub solution: Option<SolutionJson>,
    /// Every throw's drift under J2, when asked for or under J2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drift: Option<Vec<DriftJson>>,
    /// The optimization, with `optimize`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimization: Option<OptimizationJson>,
    /// What restoring every station would cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restore: Option<maintenance::RestoreJson>,
    /// The network's propellant against the payloads' own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ledger: Option<maintenance::LedgerJson>,
    /// A campaign's cycles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub campaign: Option<maintenance::CampaignJson>,
    /// The Pareto front of an `optimize OBJECTIVE, time`, by mission time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<ParetoJson>>,
    /// Every `expect` of the script, measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expectations: Option<Vec<ExpectationJson>>,
    /// The throws' dispersion, with `dispersion`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<dispersion::DispersionJson>,
    /// With `report sizing`: what machine each station's exchanges need.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sizing: Option<Vec<SizingJson>>,
}

/// One station's sizing.
#[derive(Debug, Clone, Serialize)]
pub struct SizingJson {
    /// The station.
    pub station: String,
    /// Its fastest throw or catch relative to it, m/s.
    pub vrel_m_s: f64,
    /// The heaviest payload it throws or catches, kg.
    pub payload_kg: f64,
    /// The rotation radius at 4 g, m.
    pub radius_4g_m: f64,
    /// The rotation radius at 5 g, m.
    pub radius_5g_m: f64,
    /// With `set material`: a tapered tether's least mass, kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub least_tether_kg: Option<f64>,
    /// With `set material`: the cross-section at the tip at 4 g, mm^2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_section_mm2: Option<f64>,
    /// A tether station with a `g_limit`: the radius that limit needs, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_at_g_limit_m: Option<f64>,
    /// Its own arm at the fastest exchange, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_m: Option<f64>,
    /// With its material: the least tether mass at the fastest exchange, kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub least_own_tether_kg: Option<f64>,
}

/// The `sizing` rows of a run.
pub fn sizing(scn: &Scenario, rows: &[crate::engine::sizing::StationSizing]) -> Vec<SizingJson> {
    rows.iter()
        .map(|r| SizingJson {
            station: scn.stations[r.station].name.clone(),
            vrel_m_s: r.vrel_km_s * 1e3,
            payload_kg: r.payload_kg,
            radius_4g_m: r.radius_km[0] * 1e3,
            radius_5g_m: r.radius_km[1] * 1e3,
            // JSON has no infinity: a mass past f64 is left out.
            least_tether_kg: r.least_tether_kg.filter(|m| m.is_finite()),
            cross_section_mm2: r.cross_section_m2.map(|s| s * 1e6),
            radius_at_g_limit_m: r.tether.map(|t| t.radius_km * 1e3),
            arm_m: r.tether.map(|t| t.arm_km * 1e3),
            least_own_tether_kg: r
                .tether
                .and_then(|t| t.least_tether_kg)
                .filter(|m| m.is_finite()),
        })
        .collect()
}

/// One expectation and what the run showed.
#[derive(Debug, Clone, Serialize)]
pub struct ExpectationJson {
    /// The quantity's words (`station S1 a`).
    pub quantity: String,
    /// The comparison (`<`, `<=`, `>`, `>=`, `=`).
    pub compare: &'static str,
    /// The value compared with, in `unit`.
    pub expected: f64,
    /// The tolerance of `=`, in `unit`.
    pub within: Option<f64>,
    /// What the run gave, in `unit` (absent when it could not be measured).
    pub got: Option<f64>,
    /// The unit of the three numbers (km, s, kg, km/s, km^2/s^2, % for a pickup, or none).
    pub unit: &'static str,
    /// Whether it holds.
    pub passed: bool,
    /// Why it could not be measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The line it was written on (1-based).
    pub line: usize,
    /// The unit the script wrote the value in and its factor to `unit` (messages show the
    /// numbers in it; the JSON keeps `unit`).
    #[serde(skip)]
    pub written_unit: Option<(String, f64)>,
}

/// One plan of a Pareto front.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoJson {
    /// Its number, from 1, in order of mission time.
    pub point: usize,
    /// Mission time, s.
    pub mission_time_s: f64,
    /// The objective's cost (the `optimization` object names the objective).
    pub cost: f64,
    /// Largest v_rel, km/s.
    pub max_v_rel_km_s: f64,
}

/// The front part.
pub fn pareto(front: &[crate::optimize::nsga2::FrontPoint]) -> Option<Vec<ParetoJson>> {
    (!front.is_empty()).then(|| {
        front
            .iter()
            .enumerate()
            .map(|(k, p)| ParetoJson {
                point: k + 1,
                mission_time_s: p.mission_time_s,
                cost: p.cost,
                max_v_rel_km_s: p.max_v_rel_km_s,
            })
            .collect()
    })
}

impl RunJson {
    /// Pretty JSON text with a final newline.
    pub fn text(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }
}

fn arr(v: &crate::astro::Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The solution part of the JSON.
pub fn solution(scn: &Scenario, sol: &Solution) -> SolutionJson {
    let mut events: Vec<EventJson> = sol
        .events
        .iter()
        .map(|e| EventJson {
            index: 0,
            kind: match e.event.kind {
                EventKind::Ejection => "ejection",
                EventKind::Attachment => "attachment",
            },
            time_s: e.event.time_s,
            epoch: None,
            payload: Some(scn.payloads[e.event.payload].name.clone()),
            station: scn.stations[e.event.station].name.clone(),
            target: scn.stations[if e.event.kind == EventKind::Ejection {
                e.event.other
            } else {
                e.event.station
            }]
            .name
            .clone(),
            r_km: arr(&e.station_before.r_km),
            v_minus_km_s: arr(&e.station_before.v_km_s),
            v_plus_km_s: arr(&e.station_after.v_km_s),
            a_minus_km: e.before.a_km,
            a_plus_km: e.after.a_km,
            e_minus: e.before.e,
            e_plus: e.after.e,
            v_rel_km_s: Some(e.v_rel_km_s),
            burn: None,
            arc: None,
            delta_v_km_s: e.delta_v_km_s,
            miss_km: e.miss_km,
            tether: e.tether.as_ref().map(TipJson::from),
        })
        .collect();
    events.extend(sol.burns.iter().map(|b| maintenance::burn_event(scn, b)));
    events.extend(
        sol.restore_arcs
            .iter()
            .map(|a| maintenance::arc_event(scn, a)),
    );
    if !sol.burns.is_empty() || !sol.restore_arcs.is_empty() {
        events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    }
    for (k, e) in events.iter_mut().enumerate() {
        e.index = k + 1;
        e.epoch = crate::engine::epoch::label(scn.settings.epoch, e.time_s, 9);
    }
    let stations = sol
        .stations
        .iter()
        .enumerate()
        .map(|(s, r)| StationJson {
            name: scn.stations[s].name.clone(),
            initial: (&r.initial).into(),
            final_: (&r.final_).into(),
            final_state: StateJson {
                r_km: arr(&r.final_state.r_km),
                v_km_s: arr(&r.final_state.v_km_s),
            },
        })
        .collect();
    let payloads = (0..scn.payloads.len())
        .filter_map(|p| {
            let (state, orbit) = crate::engine::summary::payload_final(scn, sol, p).ok()?;
            Some(PayloadJson {
                name: scn.payloads[p].name.clone(),
                final_: (&orbit).into(),
                final_state: StateJson {
                    r_km: arr(&state.r_km),
                    v_km_s: arr(&state.v_km_s),
                },
            })
        })
        .collect();
    let c = &sol.convergence;
    SolutionJson {
        events,
        stations,
        payloads,
        costs: CostsJson {
            energy_km2_s2: sol.costs.energy_km2_s2,
            eccentricity: sol.costs.eccentricity,
            apsis_km: sol.costs.apsis_km,
        },
        convergence: ConvergenceJson {
            iterations: c.iterations,
            max_residual_km: c.max_residual_km,
            max_miss_km: c.max_miss_km,
            residual_history_km: c.residual_history_km.clone(),
        },
        mission_time_s: sol.mission_time_s,
        epoch: crate::engine::epoch::label(scn.settings.epoch, 0.0, 9),
        end_epoch: crate::engine::epoch::label(scn.settings.epoch, sol.mission_time_s, 9),
    }
}

/// The drift rows.
pub fn drift(scn: &Scenario, rows: &[DriftRow]) -> Vec<DriftJson> {
    rows.iter()
        .map(|r| DriftJson {
            payload: scn.payloads[r.throw.payload].name.clone(),
            op: r.throw.op + 1,
            from: scn.stations[r.throw.from].name.clone(),
            to: scn.stations[r.throw.to].name.clone(),
            time_s: r.throw.time_s,
            epoch: crate::engine::epoch::label(scn.settings.epoch, r.throw.time_s, 9),
            tof_s: r.throw.tof_s,
            drift_km: r.drift_km,
        })
        .collect()
}

/// Diagnostics, with lines and columns (computed once per file, so many stay linear).
pub fn diagnostics(problems: &[Problem]) -> Vec<DiagnosticJson> {
    let mut tables: Vec<(crate::lang::diag::SourceFile, Vec<usize>)> = Vec::new();
    problems
        .iter()
        .map(|p| {
            let k = match tables
                .iter()
                .position(|(s, _)| std::sync::Arc::ptr_eq(s, &p.src))
            {
                Some(k) => k,
                None => {
                    let text = p.src.inner().as_str();
                    let starts = std::iter::once(0)
                        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                        .collect();
                    tables.push((p.src.clone(), starts));
                    tables.len() - 1
                }
            };
            let text = p.src.inner().as_str();
            let at = crate::lang::diag::floor_char(text, p.span.start.min(text.len()));
            let starts = &tables[k].1;
            let line = starts.partition_point(|&s| s <= at);
            let column = text[starts[line - 1]..at].chars().count() + 1;
            DiagnosticJson {
                severity: if p.is_error() { "error" } else { "warning" },
                code: p.code.as_str(),
                message: p.message.clone(),
                label: p.label.clone(),
                help: p.help.clone(),
                file: p.src.name().to_string(),
                line,
                column,
                span: SpanJson {
                    start: p.span.start,
                    end: p.span.end,
                },
            }
        })
        .collect()
}

/// A diagnostic that is not about a place in a script (an output path, a viewer).
pub fn plain_error(code: crate::lang::code::Code, message: &str) -> DiagnosticJson {
    DiagnosticJson {
        severity: "error",
        code: code.as_str(),
        message: message.to_string(),
        label: String::new(),
        help: None,
        file: String::new(),
        line: 0,
        column: 0,
        span: SpanJson { start: 0, end: 0 },
    }
}
