//! `report dispersion`: each catch's 1-sigma miss, pickup probability and correction, and
//! what the Monte Carlo saw.

use super::{clipped, table};
use crate::engine::Scenario;
use crate::engine::dispersion::agreement::compare;
use crate::engine::dispersion::{DispersionReport, MonteCarlo};
use std::fmt::Write;

/// A number with at most six decimals, without trailing zeros (0.1, not 0.09999999999999999).
/// A number to six decimals (trailing zeros dropped), or in exponent form when that would
/// show it as 0 or with more than six digits before the point.
fn num(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
        return format!("{x:.4e}");
    }
    let s = format!("{x:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A duration in ms below a second, in s from a second on.
fn duration(t_s: f64) -> String {
    if t_s >= 1.0 {
        format!("{} s", num(t_s))
    } else {
        format!("{} ms", num(t_s * 1e3))
    }
}

/// A fraction with its interval, in per cent: `12.50 [11.90, 13.10] %`.
fn percent_in(p: f64, interval: [f64; 2]) -> String {
    let shown = percent(p);
    format!(
        "{} [{:.2}, {:.2}] %",
        shown.trim_end_matches(" %"),
        100.0 * interval[0],
        100.0 * interval[1]
    )
}

fn percent(p: f64) -> String {
    if (0.99995..1.0).contains(&p) {
        ">99.99 %".into()
    } else {
        format!("{:.2} %", 100.0 * p)
    }
}

fn rsw_m(v: &[f64; 3]) -> String {
    format!("{:.2} {:.2} {:.2}", v[0] * 1e3, v[1] * 1e3, v[2] * 1e3)
}

fn rsw_mm_s(v: &[f64; 3]) -> String {
    format!("{:.3} {:.3} {:.3}", v[0] * 1e6, v[1] * 1e6, v[2] * 1e6)
}

/// What the corrections are: when, where they aim, how they err, what the bodies know.
fn corrections_line(scn: &Scenario, d: &DispersionReport) -> String {
    let Some(c) = &d.spec.correction else {
        return String::new();
    };
    let mut when = Vec::new();
    if c.per_throw.is_some() {
        when.push("at each flight's own times (chosen by `optimize corrections`, below)".into());
    } else if !c.at.is_empty() {
        let at: Vec<String> =
            c.at.iter()
                .map(|f| format!("{} %", num(f * 100.0)))
                .collect();
        when.push(format!("at {} of each flight", at.join(", ")));
    }
    if !c.before_s.is_empty() && c.per_throw.is_none() {
        let b: Vec<String> = c.before_s.iter().map(|&t| duration(t)).collect();
        when.push(format!("{} before each catch", b.join(", ")));
    }
    // Flights with their own times (`correct_at`).
    let own: Vec<String> = scn
        .payloads
        .iter()
        .flat_map(|p| {
            p.ops.iter().enumerate().filter_map(move |(k, op)| {
                let at = op.correct_at.as_ref()?;
                let at: Vec<String> = at.iter().map(|f| format!("{} %", num(f * 100.0))).collect();
                Some(format!("{} {} at {}", p.name, k + 1, at.join(", ")))
            })
        })
        .collect();
    let own = if c.per_throw.is_none() && !own.is_empty() {
        format!(" (flights with their own: {})", own.join("; "))
    } else {
        String::new()
    };
    let aim = match c.aim {
        crate::engine::uncertainty::Aim::Plan => "aimed at the planned catch point",
        crate::engine::uncertainty::Aim::Station => "aimed at the tracked catcher",
    };
    let mut error = format!("execution error {} mm/s per axis", num(c.error_km_s * 1e6));
    if c.magnitude > 0.0 {
        let _ = write!(
            error,
            ", {} % of the burn along it",
            num(c.magnitude * 100.0)
        );
    }
    if c.pointing_rad > 0.0 {
        let _ = write!(error, ", pointing {} mrad", num(c.pointing_rad * 1e3));
    }
    let knowledge = match &d.spec.navigation {
        Some(n) => format!(
            "; navigation {} m and {} mm/s per axis{}",
            num(n.position_km * 1e3),
            num(n.velocity_km_s * 1e6),
            if d.spec.station_navigation.is_empty() && d.spec.payload_navigation.is_empty() {
                ""
            } else {
                " (some bodies have their own)"
            }
        ),
        None if d.spec.has_navigation() => "; some bodies' navigation has errors".into(),
        None => "; every state known exactly".into(),
    };
    format!(
        "corrections {}{own}, {aim}, {error}{knowledge}",
        when.join(" and ")
    )
}

/// The text of `report dispersion`.
pub fn dispersion(
    scn: &Scenario,
    d: &DispersionReport,
    mc: Option<&MonteCarlo>,
    full: bool,
) -> String {
    let e = &d.spec.errors;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "errors (1 sigma): throw {} mm/s (R S W), release {}{}; catch within {} m and {} m/s{}{}",
        e.velocity_km_s.map(|x| num(x * 1e6)).join(" "),
        duration(e.release_s),
        spin_state(e),
        num(d.spec.envelope.radius_km * 1e3),
        num(d.spec.envelope.speed_km_s * 1e3),
        if scn.stations.iter().any(|s| s.tether.is_some()) {
            " (a tether within its grapple's)"
        } else {
            ""
        },
        if d.spec.station_errors.is_empty() && d.spec.station_envelopes.is_empty() {
            ""
        } else {
            " (some stations have their own)"
        }
    );
    let name = |s: usize| scn.stations[s].name.as_str();
    let rows: Vec<Vec<String>> = d
        .throws
        .iter()
        .map(|t| {
            vec![
                scn.payloads[t.throw.payload].name.clone(),
                (t.throw.op + 1).to_string(),
                format!("{} -> {}", name(t.throw.from), name(t.throw.to)),
                format!("{:.1}", t.throw.time_s),
                format!("{:.1}", t.throw.tof_s),
                rsw_m(&t.miss_sigma_km),
                rsw_mm_s(&t.speed_sigma_km_s),
                percent(t.pickup),
            ]
        })
        .collect();
    out.push_str(&clipped(
        &[
            "payload",
            "op",
            "throw",
            "time [s]",
            "tof [s]",
            "miss 1-sigma R S W [m]",
            "speed 1-sigma R S W [mm/s]",
            "pickup",
        ],
        rows,
        full,
    ));
    if d.throws.is_empty() {
        // Nothing dispersed ends in a catch: say so rather than let 100 % stand alone.
        let _ = writeln!(
            out,
            "no throw ends in a catch: a free payload's own orbit is taken as known exactly, and a toss no catch ends disperses only its tether"
        );
    }
    let _ = writeln!(out, "mission pickup (open loop): {}", percent(d.pickup));
    if d.spec.correction.is_some() {
        let _ = writeln!(out, "\n{}:", corrections_line(scn, d));
        let rows: Vec<Vec<String>> = d
            .throws
            .iter()
            .filter_map(|t| {
                let c = t.correction.as_ref()?;
                Some(vec![
                    scn.payloads[t.throw.payload].name.clone(),
                    (t.throw.op + 1).to_string(),
                    format!("{:.4}", c.dv_mean_km_s * 1e3),
                    format!("{:.4}", c.dv_p99_km_s * 1e3),
                    rsw_m(&c.miss_sigma_km),
                    rsw_mm_s(&c.speed_sigma_km_s),
                    percent(c.pickup),
                ])
            })
            .collect();
        out.push_str(&clipped(
            &[
                "payload",
                "op",
                "dv mean [m/s]",
                "dv p99 [m/s]",
                "miss 1-sigma R S W [m]",
                "speed 1-sigma R S W [mm/s]",
                "pickup",
            ],
            rows,
            full,
        ));
        let total: f64 = d
            .throws
            .iter()
            .filter_map(|t| t.correction.as_ref())
            .map(|c| c.dv_mean_km_s)
            .sum();
        let _ = writeln!(
            out,
            "mission pickup (corrected): {}; the corrections' mean delta-v together: {:.4} m/s (`report ledger` has their propellant)",
            percent(d.pickup_corrected.unwrap_or(0.0)),
            total * 1e3
        );
    }
    out.push_str(&cycles(d, mc, full));
    if let Some(mc) = mc {
        out.push_str(&monte_carlo(scn, d, mc));
    }
    out
}

/// A campaign's pickups cycle by cycle, linear and sampled ("" for a single mission).
fn cycles(d: &DispersionReport, mc: Option<&MonteCarlo>, full: bool) -> String {
    if d.cycles.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\na campaign: every cycle's throws dispersed, the stations' drift carried into the next cycle, the restores flown as planned (not planned again from each sample's orbits)\n",
    );
    let sampled = |cycle: usize| {
        mc.and_then(|m| m.cycles.iter().find(|c| c.cycle == cycle))
            .map_or("-".to_string(), |c| percent_in(c.pickup, c.pickup_interval))
    };
    let rows: Vec<Vec<String>> = d
        .cycles
        .iter()
        .map(|c| {
            vec![
                (c.cycle + 1).to_string(),
                c.throws.to_string(),
                percent(c.pickup),
                c.pickup_corrected.map_or("-".into(), percent),
                sampled(c.cycle),
            ]
        })
        .collect();
    out.push_str(&clipped(
        &[
            "cycle",
            "throws",
            "pickup (open loop)",
            "pickup (corrected)",
            "Monte Carlo [95 % interval]",
        ],
        rows,
        full,
    ));
    let worst = d
        .cycles
        .iter()
        .map(|c| (c.pickup_corrected.unwrap_or(c.pickup), c.cycle))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((p, cycle)) = worst {
        let _ = writeln!(
            out,
            "worst cycle: {} ({}); over the campaign: {}",
            cycle + 1,
            percent(p),
            percent(d.pickup_corrected.unwrap_or(d.pickup))
        );
    }
    out
}

fn monte_carlo(scn: &Scenario, d: &DispersionReport, mc: &MonteCarlo) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\nMonte Carlo: {} samples, seed {}: every throw{} perturbed, later throws re-aimed from the states reached",
        mc.samples,
        mc.seed,
        if d.spec.correction.is_some() {
            " and correction"
        } else {
            ""
        }
    );
    let rows: Vec<Vec<String>> = mc
        .throws
        .iter()
        .zip(&d.throws)
        .map(|(s, lin)| {
            let linear = lin.correction.as_ref().map_or(lin.pickup, |c| c.pickup);
            let holds = compare(lin, s, mc.samples).is_none();
            vec![
                scn.payloads[s.throw.payload].name.clone(),
                (s.throw.op + 1).to_string(),
                rsw_m(&s.miss_sigma_km),
                percent_in(s.pickup, s.pickup_interval),
                percent(linear),
                if holds { "yes" } else { "NO" }.to_string(),
            ]
        })
        .collect();
    out.push_str(&table(
        &[
            "payload",
            "op",
            "miss 1-sigma R S W [m]",
            "pickup [95 % interval]",
            "linear",
            "linear holds",
        ],
        &rows,
    ));
    for (s, lin) in mc.throws.iter().zip(&d.throws) {
        if let Some(g) = compare(lin, s, mc.samples) {
            let _ = writeln!(
                out,
                "{} op {}: the linear model does not hold: {} (trust the samples)",
                scn.payloads[s.throw.payload].name,
                s.throw.op + 1,
                g.describe()
            );
        }
    }
    let _ = writeln!(
        out,
        "mission success: {}",
        percent_in(mc.pickup, mc.pickup_interval)
    );
    if mc.failed > 0 {
        let _ = writeln!(
            out,
            "{} of {} samples could not be flown to the end (their catches count as missed){}",
            mc.failed,
            mc.samples,
            mc.first_failure
                .as_ref()
                .map_or(String::new(), |(i, why)| format!(
                    "; the first, sample {i}: {why}"
                ))
        );
    }
    let e = &mc.energy;
    let _ = writeln!(
        out,
        "energy cost: plan {:.5e}, samples mean {:.5e} +- {:.2e}, 5/50/95 % {:.5e} {:.5e} {:.5e} km^2/s^2",
        e.nominal, e.mean, e.std, e.percentiles[0], e.percentiles[1], e.percentiles[2]
    );
    out
}

/// What `optimize corrections` chose: each flight's burns and their cost, against where
/// the search began.
pub fn search(scn: &Scenario, s: &crate::engine::dispersion::search::SearchResult) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\noptimize corrections: pickup goal {}, at most {} burn{} a flight; {} ({} linear analyses)",
        percent(s.spec.pickup),
        s.spec.max_burns,
        if s.spec.max_burns == 1 { "" } else { "s" },
        if s.met {
            "met"
        } else {
            "NOT met: the best found is below the goal"
        },
        s.evaluations
    );
    let rows: Vec<Vec<String>> = s
        .flights
        .iter()
        .map(|f| {
            let at: Vec<String> =
                f.at.iter()
                    .map(|x| format!("{} %", num(x * 100.0)))
                    .collect();
            vec![
                scn.payloads[f.throw.payload].name.clone(),
                (f.throw.op + 1).to_string(),
                at.join(", "),
                format!("{:.4}", f.dv_mean_km_s * 1e3),
                percent(f.pickup),
            ]
        })
        .collect();
    out.push_str(&table(
        &["payload", "op", "burns at", "dv mean [m/s]", "pickup"],
        &rows,
    ));
    let _ = writeln!(
        out,
        "mission pickup {} for {:.4} m/s of corrections in all (the written schedule: {} for {:.4} m/s)",
        percent(s.pickup),
        s.dv_mean_km_s * 1e3,
        percent(s.start.0),
        s.start.1 * 1e3
    );
    out
}

/// A toss's spin-state errors at a tether's tip, for the errors' line ("" without).
fn spin_state(e: &crate::engine::dispersion::ThrowErrors) -> String {
    if !e.has_spin_state() {
        return String::new();
    }
    let spin = match e.spin_rad_s {
        Some(w) => format!("{w:.3e} rad/s"),
        None => format!("{:e} of its rate", e.spin_ratio),
    };
    format!(
        "; at a tip spin {spin}, phase {} mrad, arm {} m",
        num(e.phase_rad * 1e3),
        num(e.arm_km * 1e3)
    )
}
