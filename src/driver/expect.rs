//! The expectations of a solved run, measured: each `expect`'s quantity taken from the
//! solution and its analyses, compared, and a failure turned into an error at its line.

use super::Run;
use crate::engine::EventKind;
use crate::lang::check::{Expectation, Subject};
use crate::lang::code::Code;
use crate::lang::diag::Problem;
use crate::lang::keyword::{CostKind, EventValue, OrbitValue};
use crate::lang::units::Dim;

pub use crate::json::ExpectationJson as Measured;

/// The unit a quantity of `dim` is shown in.
fn unit_of(dim: Dim) -> &'static str {
    match dim {
        Dim::LENGTH => "km",
        Dim::TIME => "s",
        Dim::MASS => "kg",
        Dim::SPEED => "km/s",
        Dim::NONE => "",
        _ => "km^2/s^2",
    }
}

/// Why an expectation written for the plan before an optimization is not measured.
const NOT_CHECKED: &str = "not checked: written before `optimize`, it describes the plan as written (write it after `optimize` to check the optimized plan)";

impl Run {
    /// The value of a subject in this run, or why there is none.
    pub fn measure(&self, s: Subject) -> Result<f64, String> {
        let sol = self.solution.as_ref().ok_or("the mission was not solved")?;
        Ok(match s {
            Subject::Cost(CostKind::Energy) => sol.costs.energy_km2_s2,
            Subject::Cost(CostKind::Eccentricity) => sol.costs.eccentricity,
            Subject::Cost(CostKind::Apsis) => sol.costs.apsis_km,
            Subject::Miss => sol.convergence.max_miss_km,
            Subject::Closing => {
                sol.events
                    .iter()
                    .filter_map(|r| r.tether?.closing_speed_m_s)
                    .fold(0.0, f64::max)
                    * 1e-3
            }
            Subject::Vrel => sol.max_v_rel_km_s(),
            Subject::MissionTime => sol.mission_time_s,
            Subject::Delivered => self.delivered() as f64,
            Subject::Propellant => {
                let l = self.ledger().ok_or("the mission was not solved")?;
                l.as_ref()
                    .map_err(|e| format!("cannot compute the propellant: {e}"))?
                    .network_propellant_kg
            }
            Subject::Drift => {
                let d = self
                    .drift()
                    .ok_or("the drift is computed for single missions, not for campaigns")?;
                let rows = d
                    .as_ref()
                    .map_err(|e| format!("cannot compute the drift: {e}"))?;
                rows.iter().map(|r| r.drift_km).fold(0.0, f64::max)
            }
            Subject::Station {
                station,
                value,
                initial,
            } => {
                let r = sol.stations.get(station).ok_or("no such station")?;
                let o = if initial { &r.initial } else { &r.final_ };
                match value {
                    OrbitValue::A => o.a_km,
                    OrbitValue::E => o.e,
                    OrbitValue::Rp => o.rp_km,
                    OrbitValue::Ra => o.ra_km,
                    OrbitValue::Xi => o.xi_km2_s2,
                }
            }
            Subject::Event { payload, n, value } => self.event_value(payload, n, value)?,
            Subject::Payload { payload, value } => {
                let (_, o) =
                    crate::engine::summary::payload_final(&self.program.scenario, sol, payload)
                        .map_err(|e| format!("cannot fly the payload to the mission's end: {e}"))?;
                match value {
                    OrbitValue::A => o.a_km,
                    OrbitValue::E => o.e,
                    OrbitValue::Rp => o.rp_km,
                    OrbitValue::Ra => o.ra_km,
                    OrbitValue::Xi => o.xi_km2_s2,
                }
            }
            Subject::Restore { station } => {
                let r = self.restore().ok_or("the mission was not solved")?;
                let r = r
                    .as_ref()
                    .map_err(|e| format!("cannot compute the restore: {e}"))?;
                r.rows
                    .iter()
                    .find(|row| row.station == station)
                    .map(|row| row.transfer.dv_km_s())
                    .ok_or("that station has no restore")?
            }
            Subject::Pickup { open_loop, worst } => {
                let d = self
                    .dispersion()
                    .ok_or("the pickup probability needs a `dispersion` in the script")?;
                let d = d
                    .as_ref()
                    .map_err(|e| format!("cannot compute the dispersion: {e}"))?;
                if worst {
                    d.throws
                        .iter()
                        .map(|t| match &t.correction {
                            Some(c) => c.pickup,
                            None => t.pickup,
                        })
                        .fold(1.0, f64::min)
                } else {
                    match d.pickup_corrected {
                        Some(p) if !open_loop => p,
                        _ => d.pickup,
                    }
                }
            }
            Subject::Correction => {
                let d = self
                    .dispersion()
                    .ok_or("a correction's delta-v needs a `dispersion` in the script")?;
                let d = d
                    .as_ref()
                    .map_err(|e| format!("cannot compute the dispersion: {e}"))?;
                d.throws
                    .iter()
                    .map(|t| t.correction.as_ref().map(|c| c.dv_mean_km_s))
                    .try_fold(0.0f64, |m, dv| dv.map(|dv| m.max(dv)))
                    .ok_or("the mission has no `correct`")?
            }
        })
    }

    /// The payloads that reached their last station: in a campaign, the cycles' count;
    /// otherwise every payload whose last operation ended in a catch.
    fn delivered(&self) -> usize {
        let Some(sol) = &self.solution else { return 0 };
        if !sol.cycles.is_empty() {
            return sol.cycles.iter().map(|c| c.delivered).sum();
        }
        let scn = &self.program.scenario;
        scn.payloads
            .iter()
            .enumerate()
            .filter(|(k, p)| {
                !p.ops.is_empty()
                    && sol.events.iter().any(|e| {
                        e.event.kind == EventKind::Attachment
                            && e.event.payload == *k
                            && e.event.op + 1 == p.ops.len()
                    })
            })
            .count()
    }

    /// A value of payload `payload`'s `n`-th operation (from 1): its throw and catch.
    fn event_value(&self, payload: usize, n: usize, value: EventValue) -> Result<f64, String> {
        let sol = self.solution.as_ref().ok_or("the mission was not solved")?;
        let pl = &self.program.scenario.payloads[payload];
        let of = |kind: EventKind| {
            sol.events
                .iter()
                .find(|e| e.event.payload == payload && e.event.op + 1 == n && e.event.kind == kind)
                .ok_or_else(|| {
                    if n > pl.ops.len() {
                        let ops =
                            super::present::counted_as(pl.ops.len(), "operation", "operations");
                        format!("payload {} has {ops}, not {n}", pl.name)
                    } else {
                        format!("operation {n} of payload {} was not flown", pl.name)
                    }
                })
        };
        // A catch or toss at a tip is one event: the operation's own.
        let tip = sol
            .events
            .iter()
            .find(|e| e.event.payload == payload && e.event.op + 1 == n && e.event.tip.is_some());
        if let Some(r) = tip {
            let t = r.tether.as_ref().ok_or("the event has no tether record")?;
            let g = crate::astro::tether::gravities_km_s2(1.0);
            return Ok(match value {
                EventValue::Time | EventValue::Arrival => r.event.time_s,
                EventValue::Vrel | EventValue::CatchVrel => r.v_rel_km_s,
                EventValue::A | EventValue::CatchA => r.after.a_km,
                EventValue::Tof => r.event.tof_s,
                EventValue::Arm => t.arm_minus_km,
                EventValue::ArmAfter => t.arm_plus_km,
                EventValue::TipSpeed => t.tip_speed_minus_km_s,
                EventValue::TipSpeedAfter => t.tip_speed_plus_km_s,
                EventValue::Accel => t.accel_minus_g * g,
                EventValue::AccelAfter => t.accel_plus_g * g,
                EventValue::Rp => r.after.rp_km,
                EventValue::Ra => r.after.ra_km,
            });
        }
        let throw = of(EventKind::Ejection)?;
        let catch = || of(EventKind::Attachment);
        let tip_only = || {
            format!(
                "operation {n} of payload {} is not at a tether's tip",
                pl.name
            )
        };
        Ok(match value {
            EventValue::Arm
            | EventValue::ArmAfter
            | EventValue::TipSpeed
            | EventValue::TipSpeedAfter
            | EventValue::Accel
            | EventValue::AccelAfter => return Err(tip_only()),
            EventValue::Rp => throw.after.rp_km,
            EventValue::Ra => throw.after.ra_km,
            EventValue::Time => throw.event.time_s,
            EventValue::Vrel => throw.v_rel_km_s,
            EventValue::A => throw.after.a_km,
            EventValue::Tof => catch()?.event.time_s - throw.event.time_s,
            EventValue::Arrival => catch()?.event.time_s,
            EventValue::CatchVrel => catch()?.v_rel_km_s,
            EventValue::CatchA => catch()?.after.a_km,
        })
    }

    /// Whether expectation `x` was written for the plan before this run's optimization:
    /// every one but those written after the `optimize` statement, in its file. Those
    /// describe the script as written and are not checked against the optimized plan.
    pub fn written_before_optimizing(&self, x: &Expectation) -> bool {
        match (&self.optimization, &self.program.optimize) {
            (Some(_), Some((_, o))) => {
                !(x.origin.src.name() == o.src.name() && x.origin.span.start > o.span.start)
            }
            _ => false,
        }
    }

    /// Every expectation of the program, measured (those written for the plan before an
    /// optimization are reported as not checked, and hold).
    pub fn expectations(&self) -> Vec<Measured> {
        self.program
            .expectations
            .iter()
            .map(|x| {
                let got = if self.written_before_optimizing(x) {
                    Err(NOT_CHECKED.to_string())
                } else {
                    self.measure(x.subject)
                };
                let skipped = got.as_ref().is_err_and(|e| e == NOT_CHECKED);
                let (line, _) = crate::lang::diag::line_col(&x.origin.src, x.origin.span.start);
                // A pickup is written and shown in per cent.
                let (scale, unit) = match x.subject {
                    Subject::Pickup { .. } => (100.0, "%"),
                    s => (1.0, unit_of(s.dim())),
                };
                Measured {
                    quantity: x.words.clone(),
                    compare: x.compare.symbol(),
                    expected: x.value * scale,
                    within: x.within.map(|w| w * scale),
                    got: got.as_ref().ok().map(|g| g * scale),
                    unit,
                    passed: skipped || got.as_ref().is_ok_and(|g| x.holds(*g)),
                    reason: got.err(),
                    line,
                    // A pickup is shown in per cent already.
                    written_unit: match x.subject {
                        Subject::Pickup { .. } => None,
                        _ => x.written_unit.clone(),
                    },
                }
            })
            .collect()
    }
}

/// A warning at the `optimize` when the expectations written before it are left
/// unchecked.
pub(super) fn unchecked(run: &Run) -> Option<Problem> {
    let (_, o) = run.program.optimize.as_ref()?;
    let n = run
        .program
        .expectations
        .iter()
        .filter(|x| run.written_before_optimizing(x))
        .count();
    (n > 0).then(|| {
        Problem::warning(
            Code::Ignored,
            &o.src,
            o.span,
            format!(
                "{} written before this `optimize` {} not checked: {} the plan as written, not the optimized one",
                crate::driver::present::counted_as(n, "expectation", "expectations"),
                if n == 1 { "is" } else { "are" },
                if n == 1 { "it describes" } else { "they describe" }
            ),
            "optimized",
        )
        .with_help("write an `expect` after `optimize` to check the optimized plan")
    })
}

/// The errors of the expectations that do not hold, at their lines.
pub(super) fn failures(run: &Run) -> Vec<Problem> {
    run.program
        .expectations
        .iter()
        .zip(run.expectations())
        .filter(|(_, m)| !m.passed)
        .map(|(x, m)| failure(x, &m))
        .collect()
}

/// A number with its unit, to ten significant digits (trailing zeros dropped), or to a
/// tenth of `within` when that is finer.
fn shown_to(v: f64, unit: &str, within: Option<f64>) -> String {
    let digits = |v: f64| {
        if v == 0.0 {
            1
        } else {
            v.abs().log10().floor() as i32 + 1
        }
    };
    let decimals = match within {
        Some(w) if w > 0.0 => (1 - w.log10().floor() as i32).max(10 - digits(v)),
        _ => 10 - digits(v),
    };
    let n = if !v.is_finite() {
        format!("{v}")
    } else if v != 0.0 && !(1e-4..1e12).contains(&v.abs()) {
        let s = format!("{v:.9e}");
        match s.split_once('e') {
            Some((m, x)) if m.contains('.') => {
                format!("{}e{x}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    } else {
        let s = format!("{v:.prec$}", prec = decimals.clamp(0, 17) as usize);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if unit.is_empty() {
        n
    } else {
        format!("{n} {unit}")
    }
}

/// A number the script wrote, read back through a unit's factor: rounded to 12
/// significant digits.
fn as_written(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// A number as the script can write it: its shortest exact form.
fn shown(v: f64, unit: &str) -> String {
    let n = if v == 0.0 || (1e-4..1e12).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    };
    if unit.is_empty() {
        n
    } else {
        format!("{n} {unit}")
    }
}

impl Measured {
    /// Its numbers as messages show them: in the unit the script wrote the value in (`18 m`,
    /// `0.1 %`), else in relay's: (expected, within, got, unit).
    fn in_written_unit(&self) -> (f64, Option<f64>, Option<f64>, &str) {
        match &self.written_unit {
            // What the script wrote comes back through its unit's factor within a rounding:
            // twelve digits give its own number again (`18 m`, not 18.000000000000004 m).
            Some((u, f)) if *f > 0.0 => (
                as_written(self.expected / f),
                self.within.map(|w| as_written(w / f)),
                self.got.map(|g| g / f),
                u.as_str(),
            ),
            _ => (self.expected, self.within, self.got, self.unit),
        }
    }

    /// `expect station S1 a = 8946.37 km within 0.01 km: got 8932.988 km`.
    pub fn line(&self) -> String {
        let (expected, within, got, unit) = self.in_written_unit();
        let within_text = within.map_or(String::new(), |w| format!(" within {}", shown(w, unit)));
        let got = match (got, &self.reason) {
            (Some(g), _) => format!("got {}", shown_to(g, unit, within)),
            (None, r) => r.clone().unwrap_or_else(|| "no value".into()),
        };
        format!(
            "expect {} {} {}{within_text}: {got}",
            self.quantity,
            self.compare,
            shown(expected, unit)
        )
    }
}

fn failure(x: &Expectation, m: &Measured) -> Problem {
    let (expected, within, got, unit) = m.in_written_unit();
    let wanted = match within {
        Some(w) => format!(
            "{} {} within {}",
            m.compare,
            shown(expected, unit),
            shown(w, unit)
        ),
        None => format!("{} {}", m.compare, shown(expected, unit)),
    };
    let (message, label) = match (&got, &m.reason) {
        (Some(g), _) => (
            format!(
                "expectation failed: {} is {}, not {wanted}",
                m.quantity,
                shown_to(*g, unit, within)
            ),
            format!("got {}", shown_to(*g, unit, within)),
        ),
        (None, r) => (
            format!(
                "expectation failed: {} cannot be measured: {}",
                m.quantity,
                r.as_deref().unwrap_or("no value")
            ),
            "not measured".to_string(),
        ),
    };
    let help = match got {
        Some(g) if m.compare == "=" => format!(
            "it is off by {}; if the new value is right, write it here (or widen `within`)",
            shown_to((g - expected).abs(), unit, within)
        ),
        Some(_) => "if the mission changed on purpose, change the expectation; otherwise find what changed the result".to_string(),
        None => format!("`expect {}` needs a mission that has it", m.quantity),
    };
    Problem::error(Code::Expect, &x.origin.src, x.origin.span, message, label).with_help(help)
}
