//! Diagnostics after a solve: where an engine error points in the script, and the
//! warnings of a solved mission (v_rel, arcs and stations through the Earth, campaigns).

use crate::astro::EARTH_RADIUS_KM;
use crate::engine::{EngineError, EventKind, Solution, StationSpec};
use crate::lang::check::{Origin, Program};
use crate::lang::code::Code;
use crate::lang::diag::{Problem, source_file};
use crate::lang::syntax::Span;

/// Where the engine error points in the script.
pub(crate) fn engine_problem(prog: &Program, e: &EngineError) -> Problem {
    // The engine names the payload by its index; the program knows where each of its
    // operations was written.
    let origin = |index: &Option<usize>, op: usize| -> Option<Origin> {
        prog.op_origins
            .get((*index)?)?
            .get(op.checked_sub(1)?)
            .cloned()
    };
    let found = match e {
        EngineError::NotOnStation { index, op, .. }
        | EngineError::TargetIsOrigin { index, op, .. }
        | EngineError::NonPositiveTof { index, op, .. }
        | EngineError::NegativeWait { index, op, .. }
        | EngineError::Estimate { index, op, .. }
        | EngineError::AtPassed { index, op, .. }
        | EngineError::VrelUnreachable { index, op, .. }
        | EngineError::MissionTooLong { index, op, .. }
        | EngineError::Tip { index, op, .. }
        | EngineError::Transfer { index, op, .. } => origin(index, *op),
        EngineError::Fell { kind, index, .. } => {
            let declared = if *kind == "station" {
                &prog.station_origins
            } else {
                &prog.payload_origins
            };
            declared.get(*index).cloned().flatten()
        }
        _ => prog.op_origins.iter().flatten().next().cloned(),
    };
    let (src, span) = match found {
        Some(o) => (o.src, o.span),
        None => (source_file("mission", ""), Span::default()),
    };
    let help = match e {
        EngineError::Tip { help, .. } => help.as_str(),
        EngineError::NoConvergence { .. } => {
            "raise `set max_iterations`, loosen `set tolerance`, or move the crossing transfers apart in time"
        }
        EngineError::Transfer {
            source: crate::astro::AstroError::ShootingFailed { .. },
            ..
        } => {
            "the J2 shooting did not converge: if the arc is close to a half revolution (180 deg), the target may lie out of the payload's plane, which such an arc cannot reach (change the wait or the tof); otherwise loosen `set tolerance`, or shorten the time of flight"
        }
        EngineError::Transfer { .. } => {
            "change this transfer's wait or time of flight (or its revs)"
        }
        EngineError::AtPassed { .. } => {
            "eject it at a later epoch, or shorten the waits and times of flight before it"
        }
        EngineError::VrelUnreachable { .. } => {
            "ask for a v_rel within the range given, or change the wait so the target is elsewhere"
        }
        EngineError::MissionTooLong { .. } => {
            "shorten the waits and times of flight, or split the mission into shorter scripts"
        }
        EngineError::Fell { .. } => {
            "raise its orbit, give it a smaller ballistic coefficient (`ballistic`), or end the mission sooner"
        }
        _ => "change the plan so that every transfer is possible",
    };
    let label = match e {
        EngineError::Fell { .. } => "declared here",
        EngineError::Tip { .. } => "this event at the tip",
        _ => "this transfer",
    };
    Problem::error(
        Code::Mission,
        &src,
        span,
        format!("the mission failed: {e}"),
        label,
    )
    .with_help(help)
}

/// Warnings after a solve: v_rel over the limit, arcs through the Earth, and stations
/// driven into the Earth or onto an escape orbit (each station once of each, at the first
/// event that did it).
pub(crate) fn warnings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let mut out = station_warnings(prog, sol);
    out.extend(transfer_warnings(prog, sol));
    out.extend(super::tether_warnings::tether_warnings(prog, sol));
    if let Some((_, o)) = &prog.campaign {
        out.extend(campaign_warnings(&prog.scenario, sol, o));
    }
    out
}

/// "throw" or "catch".
fn exchange_word(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Ejection => "throw",
        EventKind::Attachment => "catch",
    }
}

/// Stations driven onto an escape orbit or through the Earth, each once of each.
fn station_warnings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let mut out = Vec::new();
    let scn = &prog.scenario;
    // Each station is warned once of each: an escape, and an orbit through the Earth (a
    // hyperbola whose periapsis is below the surface gets both).
    let mut escape_warned = vec![false; scn.stations.len()];
    let mut below_warned = vec![false; scn.stations.len()];
    for ev in &sol.events {
        let Some(o) = prog.op_origin(ev.event.payload, ev.event.op) else {
            continue;
        };
        let (st, after) = (&scn.stations[ev.event.station].name, &ev.after);
        let what = exchange_word(ev.event.kind);
        if !(after.e < 1.0) && !escape_warned[ev.event.station] {
            escape_warned[ev.event.station] = true;
            out.push(Problem::warning(
                Code::StationEscape,
                &o.src,
                o.span,
                format!(
                    "the {what} of {} drives station {st} onto an escape orbit (e = {:.4}): it leaves the Earth, so its ra is infinite",
                    scn.payloads[ev.event.payload].name, after.e
                ),
                "station escapes",
            )
            .with_help("the payload is too heavy or too fast for this station: lower its mass or bring the transfer closer to Hohmann"));
        }
        if after.rp_km < EARTH_RADIUS_KM && !below_warned[ev.event.station] {
            below_warned[ev.event.station] = true;
            out.push(Problem::warning(
                Code::StationBelowSurface,
                &o.src,
                o.span,
                format!(
                    "after the {what} of {}, station {st}'s orbit dips to rp = {:.1} km, below the Earth's surface",
                    scn.payloads[ev.event.payload].name, after.rp_km
                ),
                "station through the Earth",
            )
            .with_help("lighten the payload, raise the station, or change this transfer"));
        }
    }
    out
}

/// Throws and catches over the v_rel limit, catches that miss, arcs through the Earth.
fn transfer_warnings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let mut out = Vec::new();
    let scn = &prog.scenario;
    for ev in &sol.events {
        let Some(o) = prog.op_origin(ev.event.payload, ev.event.op) else {
            continue;
        };
        let name = &scn.payloads[ev.event.payload].name;
        let transfer = if ev.event.kind == EventKind::Ejection {
            format!(
                "{} -> {}",
                scn.stations[ev.event.station].name, scn.stations[ev.event.other].name
            )
        } else {
            format!(
                "{} -> {}",
                scn.stations[ev.event.other].name, scn.stations[ev.event.station].name
            )
        };
        if let Some(limit) = scn.settings.vrel_limit_km_s
            && ev.v_rel_km_s > limit
        {
            let what = exchange_word(ev.event.kind);
            out.push(
                Problem::warning(Code::VrelLimit, &o.src, o.span, format!("the {what} of {name} at {} needs v_rel = {:.4} km/s, over the limit of {limit} km/s", scn.stations[ev.event.station].name, ev.v_rel_km_s), "too fast")
                    .with_help("bring the transfer closer to Hohmann (wait and tof `hohmann`) or raise the limit")
                    .with_topic(transfer.clone()),
            );
        }
        // A catch at a tip is held to its grapple's envelope (`tip::check_limits`).
        if let Some(miss) = ev.miss_km
            && miss > scn.settings.tolerance_km
            && ev.event.tip.is_none()
        {
            out.push(
                Problem::warning(
                    Code::CatchMiss,
                    &o.src,
                    o.span,
                    format!(
                        "the catch of {name} at {} misses by {}, over the tolerance of {}",
                        scn.stations[ev.event.station].name,
                        length(miss),
                        length(scn.settings.tolerance_km)
                    ),
                    "missed",
                )
                .with_help("the arc is within a hair of half a revolution and the station has left the throw's plane (odd zonal terms, the Moon or the Sun): no throw in the plane reaches it; shorten or lengthen the tof a little")
                .with_topic(transfer.clone()),
            );
        }
        if let Some(r) = ev.arc_min_radius_km
            && r < EARTH_RADIUS_KM
        {
            out.push(
                Problem::warning(
                    Code::BelowSurface,
                    &o.src,
                    o.span,
                    format!("the arc of {name} dips to r = {r:.1} km, below the Earth's surface"),
                    "through the Earth",
                )
                .with_help("lengthen the time of flight or change the departure time")
                .with_topic(transfer.clone()),
            );
        }
    }
    out
}

/// A length in the unit that suits it: `3.2 km`, `62.7 m`, `1.0 mm`.
fn length(km: f64) -> String {
    if km >= 1.0 {
        format!("{km:.3} km")
    } else if km >= 1e-3 {
        format!("{:.1} m", km * 1e3)
    } else {
        format!("{:.3} mm", km * 1e6)
    }
}

/// A station that burns most of itself: the cycle in which its spent propellant passed
/// half its mass.
fn burn_down(st: &StationSpec, s: usize, sol: &Solution, o: &Origin) -> Option<Problem> {
    let mut spent_kg = 0.0;
    let mut passed_half = None;
    let mut spending: Vec<(usize, f64)> = sol
        .burns
        .iter()
        .filter(|b| b.station == s)
        .map(|b| (b.cycle, b.propellant_kg))
        .chain(
            sol.restore_arcs
                .iter()
                .filter(|a| a.station == s)
                .map(|a| (a.cycle, a.propellant_kg())),
        )
        .collect();
    spending.sort_by_key(|x| x.0);
    for (cycle, kg) in spending {
        spent_kg += kg;
        if passed_half.is_none() && spent_kg > 0.5 * st.mass_kg {
            passed_half = Some(cycle);
        }
    }
    if let Some(cycle) = passed_half {
        return Some(
            Problem::warning(
                Code::Maintenance,
                &o.src,
                o.span,
                format!(
                    "station {} burns {spent_kg:.1} kg of propellant restoring its orbit, {:.0} % of its {} kg (more than half by cycle {}): what is left of it is light, and its later throws and catches move it far more",
                    st.name,
                    100.0 * spent_kg / st.mass_kg,
                    st.mass_kg,
                    cycle + 1
                ),
                "station burns down",
            )
            .with_help("give it a thruster of higher isp, a `propellant` tank that bounds what it may burn, or restore it less often"),
        );
    }
    None
}

/// Restores that ended farther from the reference than the threshold, over the cycles.
fn off_threshold(st: &StationSpec, s: usize, sol: &Solution, o: &Origin) -> Option<Problem> {
    let off: Vec<(usize, f64)> = sol
        .cycles
        .iter()
        .filter_map(|c| {
            c.off_threshold
                .iter()
                .find(|x| x.0 == s)
                .map(|x| (c.cycle + 1, x.1))
        })
        .collect();
    if let Some(worst) = off.iter().map(|x| x.1).reduce(f64::max) {
        let cycles: Vec<usize> = off.iter().map(|x| x.0).collect();
        return Some(
            Problem::warning(
                Code::Maintenance,
                &o.src,
                o.span,
                format!(
                    "station {}'s restores end farther from its reference orbit than the threshold in {} (at worst {worst:.3} km): under J2 two apse burns, aimed and corrected on the orbit's osculating apses, could not bring both back",
                    st.name,
                    in_cycles(&cycles)
                ),
                "restore off its threshold",
            )
            .with_help("raise the maintenance `threshold` above the deviation given, or restore `every_cycle`"),
        );
    }
    None
}

/// Warnings of a campaign's maintenance: restores deferred, burns far from impulsive, and
/// transfer orbits below the surface (each station once per kind).
fn campaign_warnings(scn: &crate::engine::Scenario, sol: &Solution, o: &Origin) -> Vec<Problem> {
    let mut out = Vec::new();
    let mut long: Vec<(&str, f64, f64)> = Vec::new();
    for (s, st) in scn.stations.iter().enumerate() {
        let deferred: Vec<usize> = sol
            .cycles
            .iter()
            .filter(|c| c.deferred.contains(&s))
            .map(|c| c.cycle + 1)
            .collect();
        if !deferred.is_empty() {
            out.push(
                Problem::warning(
                    Code::Maintenance,
                    &o.src,
                    o.span,
                    format!(
                        "station {}'s restore did not fit its quiet window in {}: it waited for a later cycle",
                        st.name,
                        in_cycles(&deferred)
                    ),
                    "window too short",
                )
                .with_help("lengthen `every`, so that the window after each cycle's traffic holds both burns"),
            );
        }
        out.extend(burn_down(st, s, sol, o));
        let burns: Vec<&crate::engine::maintenance::campaign::Burn> =
            sol.burns.iter().filter(|b| b.station == s).collect();
        let longest = burns.iter().map(|b| b.burn_time_s).fold(0.0, f64::max);
        let coast = burns
            .windows(2)
            .filter(|w| !w[0].second && w[1].second)
            .map(|w| w[1].time_s - w[0].time_s)
            .fold(f64::INFINITY, f64::min);
        if longest > 0.5 * coast {
            long.push((st.name.as_str(), longest, coast));
        }
        out.extend(off_threshold(st, s, sol, o));
        if let Some(b) = burns.iter().find(|b| b.orbit_after.rp_km < EARTH_RADIUS_KM) {
            out.push(
                Problem::warning(
                    Code::Maintenance,
                    &o.src,
                    o.span,
                    format!(
                        "a restore of station {} passes through the Earth (rp = {:.1} km at t = {:.0} s)",
                        st.name, b.orbit_after.rp_km, b.time_s
                    ),
                    "restore through the Earth",
                )
                .with_help("restore the station before it drifts this far (`when: deviation` with a smaller threshold)"),
            );
        }
    }
    if let Some(&(name, longest, coast)) = long
        .iter()
        .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)))
    {
        let names: Vec<&str> = long.iter().map(|l| l.0).collect();
        out.push(
            Problem::warning(
                Code::Maintenance,
                &o.src,
                o.span,
                format!(
                    "the restore burns of {} are long against the coast between them (at worst {name}: {:.1} h of thrusting, {:.1} h apart): impulsive burns idealise them",
                    names.join(", "),
                    longest / 3600.0,
                    coast / 3600.0
                ),
                "long burns",
            )
            .with_help("give the stations more thrust (`thruster: { thrust: ... }`); a real thruster spreads each burn over several orbits at a similar delta-v"),
        );
    }
    out
}

/// `3 cycles (1, 2, 5)`, or `1 cycle (4)`.
fn in_cycles(cycles: &[usize]) -> String {
    let list: Vec<String> = cycles.iter().map(usize::to_string).collect();
    format!(
        "{} cycle{} ({})",
        cycles.len(),
        if cycles.len() == 1 { "" } else { "s" },
        list.join(", ")
    )
}

/// The dispersion analysis's notes: a warning for a mission less likely to be caught
/// than its `limit pickup`, an error for an analysis that could not be made.
pub(crate) fn pickup(run: &super::Run) -> Vec<Problem> {
    let prog = &run.program;
    let Some(d) = run.dispersion() else {
        return Vec::new();
    };
    let (at, limit_at) = &prog.dispersion_origins;
    match d {
        // An analysis asked for and not made (a correction placed before its throw, a
        // flight that cannot be re-aimed) is an error: the run says nothing of its catches.
        Err(e) => at
            .iter()
            .map(|o| {
                Problem::error(
                    Code::Pickup,
                    &o.src,
                    o.span,
                    format!("the dispersion analysis failed: {e}"),
                    "not analysed",
                )
                .with_help("change the corrections' `at` or `before`, or the plan's transfers")
            })
            .collect(),
        Ok(d) => {
            let (Some(limit), Some(o)) = (
                prog.scenario
                    .dispersion
                    .as_ref()
                    .and_then(|s| s.pickup_limit),
                limit_at,
            ) else {
                return Vec::new();
            };
            let (p, which) = match d.pickup_corrected {
                Some(p) => (p, "with its corrections"),
                None => (d.pickup, "open loop"),
            };
            if p >= limit {
                return Vec::new();
            }
            let worst = d
                .throws
                .iter()
                .map(|t| (t, t.correction.as_ref().map_or(t.pickup, |c| c.pickup)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let detail = worst.map_or(String::new(), |(t, q)| {
                format!(
                    "; the least likely catch is {} at {} ({:.2} %)",
                    prog.scenario.payloads[t.throw.payload].name,
                    prog.scenario.stations[t.throw.to].name,
                    100.0 * q
                )
            });
            vec![Problem::warning(
                Code::Pickup,
                &o.src,
                o.span,
                format!("the mission is caught with a probability of {:.2} % ({which}), under the limit of {:.2} %{detail}", 100.0 * p, 100.0 * limit),
                "under the limit",
            )
            .with_help("add or move `correct` burns, tighten the throws' errors, or widen the catch envelope (`set catch`)")]
        }
    }
}

/// The catches where the Monte Carlo shows the linear analysis does not hold (its miss
/// sigmas more than 20 % off, or its pickup outside the sampled interval): one warning
/// naming them, at the `dispersion`.
pub(crate) fn linear_disagrees(run: &super::Run) -> Option<Problem> {
    let prog = &run.program;
    let (Some(Ok(d)), Some(mc)) = (run.dispersion(), run.monte_carlo.as_ref()) else {
        return None;
    };
    let at = prog.dispersion_origins.0.as_ref()?;
    let parted: Vec<String> = mc
        .throws
        .iter()
        .zip(&d.throws)
        .filter_map(|(s, lin)| {
            let g = crate::engine::dispersion::agreement::compare(lin, s, mc.samples)?;
            Some(format!(
                "{} op {} ({})",
                prog.scenario.payloads[s.throw.payload].name,
                s.throw.op + 1,
                g.describe()
            ))
        })
        .collect();
    let first = parted.first()?;
    Some(
        Problem::warning(
            Code::Pickup,
            &at.src,
            at.span,
            format!(
                "the linear analysis does not hold at {} catch{}: {first}{}",
                parted.len(),
                if parted.len() == 1 { "" } else { "es" },
                if parted.len() > 1 { "; ..." } else { "" }
            ),
            "linear model off",
        )
        .with_help("trust the Monte Carlo there (long flights or large errors make the misses nonlinear); `report dispersion` lists every such catch"),
    )
}

/// A release sigma not small against a throw's wait or flight (3 sigma over 1 % of either):
/// the analyses fly a late release as a shift of the throw along its arc, which for such a
/// sigma reaches back before the payload was caught or far into its flight.
pub(crate) fn release(run: &super::Run) -> Option<Problem> {
    let prog = &run.program;
    let (spec, sol) = (prog.scenario.dispersion.as_ref()?, run.solution.as_ref()?);
    let at = prog.dispersion_origins.0.as_ref()?;
    // Each catch's time by its (payload, op), for the waits and flights around a throw.
    let catches: std::collections::HashMap<(usize, usize), f64> = sol
        .events
        .iter()
        .filter(|e| e.event.kind == EventKind::Attachment)
        .map(|e| ((e.event.payload, e.event.op), e.event.time_s))
        .collect();
    let caught_at = |payload: usize, op: usize| -> f64 {
        op.checked_sub(1)
            .and_then(|prev| catches.get(&(payload, prev)).copied())
            .unwrap_or(0.0)
    };
    let worst = sol
        .events
        .iter()
        .filter(|e| e.event.kind == EventKind::Ejection)
        .filter_map(|e| {
            let sigma_s = spec.errors_of(e.event.station).release_s;
            let wait_s = e.event.time_s - caught_at(e.event.payload, e.event.op);
            let tof_s = catches.get(&(e.event.payload, e.event.op))? - e.event.time_s;
            let room_s = wait_s.min(tof_s);
            (sigma_s > 0.0 && 3.0 * sigma_s > 0.01 * room_s).then_some((e, sigma_s, room_s))
        })
        .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)))?;
    let (e, sigma_s, room_s) = worst;
    Some(
        Problem::warning(
            Code::Pickup,
            &at.src,
            at.span,
            format!(
                "a release sigma of {} s is not small against the {} s of wait or flight of {}'s throw {} (3 sigma is {:.0} % of it): the analyses fly a late release as a shift of the throw, which then reaches before its catch or deep into its flight",
                crate::astro::ms(sigma_s),
                crate::astro::ms(room_s),
                prog.scenario.payloads[e.event.payload].name,
                e.event.op + 1,
                300.0 * sigma_s / room_s
            ),
            "release too wide",
        )
        .with_help("keep 3 sigma of `release` within 1 % of every wait and flight: a smaller `release`, or longer waits"),
    )
}
