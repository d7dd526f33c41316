//! What the REPL's helpers answer about a script's plan: a station's period, a Hohmann
//! hop's tof, wait and burns, and the event graph with what each event needs.

use super::fmt_number;
use crate::astro::{hohmann_arrival_dv_km_s, hohmann_departure_dv_km_s};
use crate::engine::{EventKind, Scenario, Timing, build_graph, estimate, estimate::estimate_hop};

fn station(scn: &Scenario, w: &str) -> Result<usize, String> {
    scn.station_index(w)
        .ok_or_else(|| format!("unknown station `{w}`"))
}

/// A station's period: `5 s`.
pub fn period(scn: &Scenario, name: &str) -> Result<String, String> {
    let s = station(scn, name)?;
    let el = &scn.stations[s].elements;
    Ok(format!(
        "{} s",
        fmt_number(el.period_s(scn.settings.mu_km3_s2))
    ))
}

/// The Hohmann hop from `a` to `b` leaving after t = 0: its tof, the phasing wait and the
/// two burns.
pub fn hohmann(scn: &Scenario, a: &str, b: &str) -> Result<String, String> {
    let (a, b) = (station(scn, a)?, station(scn, b)?);
    if a == b {
        return Err("the two stations must differ".into());
    }
    let mu = scn.settings.mu_km3_s2;
    let (ra, rb) = (scn.stations[a].elements.a_km, scn.stations[b].elements.a_km);
    let (wait, tof) = estimate_hop(scn, a, b, 0.0, Timing::Hohmann, Timing::Hohmann)
        .map_err(|e| e.to_string())?;
    Ok(format!(
        "tof {} s, wait from t = 0 {} s, departure dv {} km/s, arrival dv {} km/s",
        fmt_number(tof),
        fmt_number(wait),
        fmt_number(hohmann_departure_dv_km_s(ra, rb, mu)),
        fmt_number(hohmann_arrival_dv_km_s(ra, rb, mu))
    ))
}

/// The event graph of a checked scenario, estimated: every event with its time and what
/// it needs, and the cycles iterated to the tolerance.
pub fn event_graph(scenario: &Scenario) -> Result<String, String> {
    let (scn, g) = estimate(scenario)
        .and_then(|s| build_graph(&s).map(|g| (s, g)))
        .map_err(|e| e.to_string())?;
    let mut out = format!(
        "{} events, {} components, {} cyclic\n",
        g.events.len(),
        g.components.len(),
        g.cyclic_components()
    );
    for (k, ev) in g.events.iter().enumerate() {
        let what = match ev.kind {
            EventKind::Ejection => format!(
                "{} leaves {} for {}",
                scn.payloads[ev.payload].name,
                scn.stations[ev.station].name,
                scn.stations[ev.other].name
            ),
            EventKind::Attachment => format!(
                "{} reaches {}",
                scn.payloads[ev.payload].name, scn.stations[ev.station].name
            ),
        };
        let mut deps = Vec::new();
        if let Some(p) = ev.prev_at_station {
            deps.push(p + 1);
        }
        match ev.kind {
            EventKind::Attachment => deps.push(ev.partner + 1),
            EventKind::Ejection => {
                if let Some(p) = g.target_dependency(k) {
                    deps.push(p + 1);
                }
            }
        }
        deps.sort_unstable();
        deps.dedup();
        let deps: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
        out.push_str(&format!(
            "  {:>3}  t = {:>12} s  {what}  (needs {})\n",
            k + 1,
            fmt_number(ev.time_s),
            if deps.is_empty() {
                "nothing".into()
            } else {
                deps.join(", ")
            }
        ));
    }
    for c in g.components.iter().filter(|c| c.cyclic) {
        let ids: Vec<String> = g.members(c).iter().map(|e| (e + 1).to_string()).collect();
        out.push_str(&format!(
            "  cycle: events {} (iterated to the tolerance)\n",
            ids.join(", ")
        ));
    }
    Ok(out)
}
