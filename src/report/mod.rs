//! Reports of a solved mission: aligned text tables and the JSON object (the book, "JSON").

use crate::engine::{EventKind, Scenario, Solution};
use std::fmt::Write;

/// `report dispersion`: each catch's 1-sigma miss, pickup probability and correction, and what
/// the Monte Carlo saw.
pub mod dispersion;
/// Reports of maintenance: restore costs, the propellant ledger, campaign cycles and
/// maintenance burns.
pub mod maintenance;
/// The Pareto front of an optimization against mission time, as a table.
pub mod pareto;
/// `report sizing`: what machine each station's fastest throw or catch would need.
pub mod sizing;
/// `report tether`: each tether station's catches and tosses, its loads and phasing.
pub mod tether;

/// The rows a table shows unless the full table is asked for: the first ones and the last
/// few, with a note of what was left out.
pub const SHOWN_ROWS: usize = 40;
const SHOWN_TAIL: usize = 10;

/// `rows` as they are, or clipped to [`SHOWN_ROWS`] with a note (unless `full`).
pub(crate) fn clipped(header: &[&str], rows: Vec<Vec<String>>, full: bool) -> String {
    if full || rows.len() <= SHOWN_ROWS {
        return table(header, &rows);
    }
    let left = rows.len() - SHOWN_ROWS;
    let widths = column_widths(header, &rows);
    let mut out = table_head(header, &widths);
    out.push_str(&table_rows(&rows[..SHOWN_ROWS - SHOWN_TAIL], &widths));
    let _ = writeln!(
        out,
        "... {left} of {} rows left out (`relay run --full` shows them all; `--json` has them all)",
        rows.len()
    );
    out.push_str(&table_rows(&rows[rows.len() - SHOWN_TAIL..], &widths));
    out
}

pub(crate) fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let widths = column_widths(header, rows);
    let mut out = table_head(header, &widths);
    out.push_str(&table_rows(rows, &widths));
    out
}

fn column_widths(header: &[&str], rows: &[Vec<String>]) -> Vec<usize> {
    let mut widths: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for r in rows {
        for (k, c) in r.iter().enumerate() {
            widths[k] = widths[k].max(c.len());
        }
    }
    widths
}

fn table_line(out: &mut String, cells: &[String], widths: &[usize]) {
    let s: Vec<String> = cells
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let w = widths.get(k).copied().unwrap_or(0);
            if k == 0 {
                format!("{c:<w$}")
            } else {
                format!("{c:>w$}")
            }
        })
        .collect();
    let _ = writeln!(out, "{}", s.join("  ").trim_end());
}

fn table_head(header: &[&str], widths: &[usize]) -> String {
    let mut out = String::new();
    let h: Vec<String> = header.iter().map(|h| h.to_string()).collect();
    table_line(&mut out, &h, widths);
    let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
    table_line(&mut out, &rule, widths);
    out
}

fn table_rows(rows: &[Vec<String>], widths: &[usize]) -> String {
    let mut out = String::new();
    for r in rows {
        table_line(&mut out, r, widths);
    }
    out
}

fn v3(v: &crate::astro::Vec3, prec: usize) -> String {
    format!("[{:.p$}, {:.p$}, {:.p$}]", v.x, v.y, v.z, p = prec)
}

fn kind(k: EventKind) -> &'static str {
    match k {
        EventKind::Ejection => "ejection",
        EventKind::Attachment => "attachment",
    }
}

/// Per-event station impact (thesis figure 5.11, as one table).
pub fn impact(scn: &Scenario, sol: &Solution, full: bool) -> String {
    let rows: Vec<Vec<String>> = sol
        .events
        .iter()
        .enumerate()
        .map(|(k, e)| {
            vec![
                (k + 1).to_string(),
                format!("{:.2}", e.event.time_s),
                kind(e.event.kind).into(),
                scn.payloads[e.event.payload].name.clone(),
                scn.stations[e.event.station].name.clone(),
                v3(&e.station_before.r_km, 2),
                v3(&e.station_before.v_km_s, 4),
                v3(&e.station_after.v_km_s, 4),
                format!("{:.2}", e.before.a_km),
                format!("{:.2}", e.after.a_km),
                format!("{:.6}", e.before.e),
                format!("{:.6}", e.after.e),
                format!("{:.4}", e.v_rel_km_s),
            ]
        })
        .collect();
    clipped(
        &[
            "#",
            "t [s]",
            "kind",
            "payload",
            "station",
            "r [km]",
            "v- [km/s]",
            "v+ [km/s]",
            "a- [km]",
            "a+ [km]",
            "e-",
            "e+",
            "v_rel [km/s]",
        ],
        rows,
        full,
    )
}

/// Initial and final elements per station (thesis section 6.4 tables).
pub fn stations(scn: &Scenario, sol: &Solution) -> String {
    let mut rows = Vec::new();
    for (s, r) in sol.stations.iter().enumerate() {
        rows.push(vec![
            scn.stations[s].name.clone(),
            format!("{:.2}", r.initial.a_km),
            format!("{:.2}", r.final_.a_km),
            format!("{:.6}", r.initial.e),
            format!("{:.6}", r.final_.e),
            format!("{:.5}", r.initial.xi_km2_s2),
            format!("{:.5}", r.final_.xi_km2_s2),
            format!("{:.2}", r.initial.rp_km),
            format!("{:.2}", r.final_.rp_km),
            format!("{:.2}", r.initial.ra_km),
            format!("{:.2}", r.final_.ra_km),
        ]);
    }
    table(
        &[
            "station",
            "a0 [km]",
            "a [km]",
            "e0",
            "e",
            "xi0 [km2/s2]",
            "xi [km2/s2]",
            "rp0 [km]",
            "rp [km]",
            "ra0 [km]",
            "ra [km]",
        ],
        &rows,
    )
}

/// The three costs of thesis 6.4.
pub fn costs(sol: &Solution) -> String {
    let c = &sol.costs;
    table(
        &["cost", "value"],
        &[
            vec!["energy [km2/s2]".into(), format!("{:.5e}", c.energy_km2_s2)],
            vec!["eccentricity".into(), format!("{:.5e}", c.eccentricity)],
            vec!["apsis [km]".into(), format!("{:.3}", c.apsis_km)],
            vec![
                "max v_rel [km/s]".into(),
                format!("{:.4}", sol.max_v_rel_km_s()),
            ],
            vec![
                "mission time [s]".into(),
                format!("{:.2}", sol.mission_time_s),
            ],
        ],
    )
}

/// Iterations, residual per iteration, and the miss of every arrival.
pub fn convergence(scn: &Scenario, sol: &Solution, full: bool) -> String {
    let c = &sol.convergence;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "iterations: {}  cyclic components: {}  max residual: {:.3e} km  max miss: {:.3e} km",
        c.iterations, c.cyclic_components, c.max_residual_km, c.max_miss_km
    );
    if !c.residual_history_km.is_empty() {
        let rows: Vec<Vec<String>> = c
            .residual_history_km
            .iter()
            .enumerate()
            .map(|(k, r)| vec![(k + 1).to_string(), format!("{r:.3e}")])
            .collect();
        out.push_str(&table(&["iteration", "residual [km]"], &rows));
    }
    let rows: Vec<Vec<String>> = sol
        .events
        .iter()
        .filter(|e| e.event.kind == EventKind::Attachment)
        .map(|e| {
            vec![
                scn.payloads[e.event.payload].name.clone(),
                format!(
                    "{} -> {}",
                    scn.stations[e.event.other].name, scn.stations[e.event.station].name
                ),
                format!("{:.2}", e.event.time_s),
                format!("{:.3e}", e.miss_km.unwrap_or(0.0)),
            ]
        })
        .collect();
    out.push_str(&clipped(
        &["payload", "transfer", "arrival [s]", "miss [km]"],
        rows,
        full,
    ));
    out
}

/// The timeline: when each payload waits, flies and arrives.
pub fn events(scn: &Scenario, sol: &Solution, full: bool) -> String {
    let mut rows = Vec::new();
    for (p, spec) in scn.payloads.iter().enumerate() {
        if spec.at_tips() {
            rows.extend(tip_rows(scn, sol, p, scn.settings.epoch.is_some()));
            continue;
        }
        let mut t = spec.board_s;
        for ev in sol
            .events
            .iter()
            .filter(|e| e.event.payload == p && e.event.kind == EventKind::Ejection)
        {
            let arr = ev.event.time_s + spec.ops[ev.event.op].tof.seconds().unwrap_or(0.0);
            let mut row = vec![
                spec.name.clone(),
                format!(
                    "{} -> {}",
                    scn.stations[ev.event.station].name, scn.stations[ev.event.other].name
                ),
                format!("{:.2}", t),
                format!("{:.2}", ev.event.time_s),
                format!("{:.2}", arr),
                format!("{:.2}", ev.event.time_s - t),
                format!("{:.2}", arr - ev.event.time_s),
                format!("{:.2}", ev.transfer_angle_rad.unwrap_or(0.0).to_degrees()),
            ];
            if let Some(e0) = scn.settings.epoch {
                for at_s in [ev.event.time_s, arr] {
                    let e = crate::engine::epoch::epoch_at(e0, at_s);
                    row.push(crate::engine::epoch::iso(e, e0.scale, 3));
                }
            }
            rows.push(row);
            t = arr;
        }
    }
    let mut head = vec![
        "payload".to_string(),
        "hop".into(),
        "attached [s]".into(),
        "leaves [s]".into(),
        "arrives [s]".into(),
        "wait [s]".into(),
        "tof [s]".into(),
        "arc [deg]".into(),
    ];
    if let Some(e0) = scn.settings.epoch {
        let scale = crate::engine::epoch::scale_name(e0.scale);
        head.push(format!("leaves [{scale}]"));
        head.push(format!("arrives [{scale}]"));
    }
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    let mut out = clipped(&head, rows, full);
    if let Some(e0) = scn.settings.epoch {
        out.push_str(&format!(
            "t = 0 s is {}\n",
            crate::engine::epoch::display(e0)
        ));
    }
    if !sol.burns.is_empty() {
        out.push_str("maintenance burns:\n");
        out.push_str(&maintenance::burns(scn, sol, full));
    }
    if !sol.restore_arcs.is_empty() {
        out.push_str("restore thrust arcs:\n");
        out.push_str(&maintenance::arcs(scn, sol, full));
    }
    out
}

/// The timeline's rows of payload `p`, caught and tossed at tethers' tips: a catch ends a
/// free flight (`free -> T`), a toss begins one (`T -> free`).
fn tip_rows(scn: &Scenario, sol: &Solution, p: usize, epochs: bool) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut caught_s = None;
    let dash = || "-".to_string();
    for r in sol.events.iter().filter(|r| r.event.payload == p) {
        let ev = &r.event;
        let st = &scn.stations[ev.station].name;
        let mut row = match ev.kind {
            EventKind::Attachment => {
                caught_s = Some(ev.time_s);
                vec![
                    scn.payloads[p].name.clone(),
                    format!("free -> {st} tip"),
                    dash(),
                    format!("{:.2}", ev.time_s - ev.tof_s),
                    format!("{:.2}", ev.time_s),
                    dash(),
                    format!("{:.2}", ev.tof_s),
                    dash(),
                ]
            }
            EventKind::Ejection => vec![
                scn.payloads[p].name.clone(),
                format!("{st} tip -> free"),
                caught_s.map_or_else(dash, |t| format!("{t:.2}")),
                format!("{:.2}", ev.time_s),
                dash(),
                caught_s.map_or_else(dash, |t| format!("{:.2}", ev.time_s - t)),
                dash(),
                dash(),
            ],
        };
        if epochs {
            row.extend([dash(), dash()]);
        }
        rows.push(row);
    }
    rows
}

/// The drift of every throw of the plan made under `plan`, flown under the mission's model
/// (J2 for a two-body mission).
pub fn drift(
    scn: &Scenario,
    rows: &[crate::engine::drift::DriftRow],
    plan: crate::engine::scenario::GravityModel,
    full: bool,
) -> String {
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                scn.payloads[r.throw.payload].name.clone(),
                format!("{}", r.throw.op + 1),
                format!(
                    "{} -> {}",
                    scn.stations[r.throw.from].name, scn.stations[r.throw.to].name
                ),
                format!("{:.2}", r.throw.time_s),
                format!("{:.2}", r.throw.tof_s),
                format!("{:.3}", r.drift_km),
            ]
        })
        .collect();
    let worst = rows.iter().map(|r| r.drift_km).fold(0.0, f64::max);
    let mut out = clipped(
        &[
            "payload",
            "op",
            "transfer",
            "departure [s]",
            "tof [s]",
            "drift [km]",
        ],
        body,
        full,
    );
    let planned = scn.settings.with_only_gravity(plan).model_name();
    let flown = if scn.settings.dynamics().is_kepler() {
        scn.settings
            .with_only_gravity(crate::engine::scenario::GravityModel::J2)
            .model_name()
    } else {
        scn.settings.model_name()
    };
    if plan == crate::engine::scenario::GravityModel::TwoBody && flown == "J2" {
        let _ = writeln!(
            out,
            "largest: {worst:.3} km (J2 = {:e}, R = {} km): what the two-body plan misses in orbit",
            scn.settings.j2, scn.settings.body_radius_km
        );
    } else {
        let _ = writeln!(
            out,
            "largest: {worst:.3} km: what the {planned} plan misses under {flown}"
        );
    }
    out
}

const SWEEP_HEADER: &[&str] = &[
    "fraction",
    "wait [s]",
    "tof [s]",
    "arc [deg]",
    "origin da [km]",
    "da/a [%]",
    "de",
    "target da [km]",
    "da/a [%]",
    "de",
    "eject dv [km/s]",
    "catch v_rel [km/s]",
    "status",
];

/// Prints a sweep chunk by chunk: the first chunk sets the column widths and the header.
#[derive(Debug, Default)]
pub struct SweepPrinter {
    widths: Option<Vec<usize>>,
}

impl SweepPrinter {
    /// The text of the next rows (with the header before the first ones).
    pub fn chunk(&mut self, rows: &[crate::optimize::sweep::SweepRow]) -> String {
        let body = sweep_cells(rows);
        match &self.widths {
            Some(w) => table_rows(&body, w),
            None => {
                let w = column_widths(SWEEP_HEADER, &body);
                let mut out = table_head(SWEEP_HEADER, &w);
                out.push_str(&table_rows(&body, &w));
                self.widths = Some(w);
                out
            }
        }
    }
}

fn sweep_cells(rows: &[crate::optimize::sweep::SweepRow]) -> Vec<Vec<String>> {
    let f = |v: f64, p: usize| {
        if v.is_finite() {
            format!("{v:.p$}")
        } else {
            "-".into()
        }
    };
    rows.iter()
        .map(|r| {
            vec![
                f(r.value, 3),
                f(r.wait_s, 1),
                f(r.tof_s, 1),
                f(r.arc_deg, 2),
                f(r.origin_da_km, 3),
                f(100.0 * r.origin_da_rel, 4),
                f(r.origin_de, 6),
                f(r.target_da_km, 3),
                f(100.0 * r.target_da_rel, 4),
                f(r.target_de, 6),
                f(r.ejection_dv_km_s, 4),
                f(r.attachment_v_rel_km_s, 4),
                r.status.clone(),
            ]
        })
        .collect()
}
