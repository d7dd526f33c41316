//! Reports of maintenance: restore costs, the propellant ledger, campaign cycles and
//! maintenance burns.

use super::{clipped, table};
use crate::engine::maintenance::restore::{Ledger, Restore};
use crate::engine::{Scenario, Solution};
use std::fmt::Write;

/// Per station: how far it is from its design orbit and what the restore costs.
pub fn restore(scn: &Scenario, r: &Restore) -> String {
    let mut rows: Vec<Vec<String>> = r
        .rows
        .iter()
        .map(|x| {
            let t = &x.transfer;
            vec![
                scn.stations[x.station].name.clone(),
                format!("{:.1}", x.mass_kg),
                format!("{:.3}", x.deviation.da_km),
                format!("{:.3}", x.deviation.drp_km),
                format!("{:.3}", x.deviation.dra_km),
                format!("{:.4}", t.plane_change_rad.to_degrees()),
                match t.first {
                    crate::astro::manoeuvre::Apse::Periapsis => "periapsis".into(),
                    crate::astro::manoeuvre::Apse::Apoapsis => "apoapsis".into(),
                },
                format!("{:.3}", t.dv1_km_s * 1e3),
                format!("{:.3}", t.dv2_km_s * 1e3),
                format!("{:.3}", t.dv_km_s() * 1e3),
                if x.thruster.is_electrodynamic() {
                    "electrodynamic".to_string()
                } else {
                    format!("{:.0}", x.thruster.isp_s)
                },
                format!("{:.4}", x.propellant_kg),
                format!("{:.2}", x.burn_time_s / 3600.0),
            ]
        })
        .collect();
    let blank = String::new;
    rows.push(vec![
        "total".into(),
        blank(),
        blank(),
        blank(),
        blank(),
        blank(),
        blank(),
        blank(),
        blank(),
        format!("{:.3}", r.dv_km_s * 1e3),
        blank(),
        format!("{:.4}", r.propellant_kg),
        format!("{:.2}", r.burn_time_s / 3600.0),
    ]);
    let mut out = table(
        &[
            "station",
            "mass [kg]",
            "da [km]",
            "drp [km]",
            "dra [km]",
            "di [deg]",
            "first burn",
            "dv1 [m/s]",
            "dv2 [m/s]",
            "dv [m/s]",
            "isp [s]",
            "propellant [kg]",
            "thrusting [h]",
        ],
        &rows,
    );
    out.push_str(
        "apse-to-apse, the cheaper first burn; phase left free, any plane change at the larger radius\n",
    );
    out
}

/// The network's propellant against the payloads' own engines.
pub fn ledger(scn: &Scenario, l: &Ledger, full: bool) -> String {
    let rows = vec![
        vec![
            "payloads, own engines".into(),
            format!("{:.4}", l.payload_dv_km_s),
            format!("{:.0}", l.payload_isp_s),
            format!("{:.3}", l.payload_propellant_kg),
        ],
        vec![
            "network, restores".into(),
            format!("{:.4}", l.network_dv_km_s),
            "station".into(),
            format!("{:.3}", l.network_propellant_kg),
        ],
    ];
    let mut rows = rows;
    let corrections: (f64, f64) = l.payloads.iter().fold((0.0, 0.0), |a, r| {
        (a.0 + r.correction_dv_km_s, a.1 + r.correction_propellant_kg)
    });
    if corrections.0 > 0.0 {
        rows.push(vec![
            "payloads, corrections".into(),
            format!("{:.3e}", corrections.0),
            format!("{:.0}", l.payload_isp_s),
            format!("{:.3e}", corrections.1),
        ]);
    }
    let mut out = table(&["side", "dv [km/s]", "isp [s]", "propellant [kg]"], &rows);
    if corrections.0 > 0.0 {
        let _ = writeln!(
            out,
            "corrections: the payloads' mean correction delta-v ({:.4} m/s) at their own Isp: {:.3} % of the network's propellant",
            corrections.0 * 1e3,
            100.0 * corrections.1 / l.network_propellant_kg.max(f64::MIN_POSITIVE)
        );
    }
    if l.maintenance_propellant_kg > 0.0 {
        let _ = writeln!(
            out,
            "of the network's: {:.3} kg in maintenance burns, {:.3} kg to restore the final orbits",
            l.maintenance_propellant_kg,
            l.network_propellant_kg - l.maintenance_propellant_kg
        );
    }
    if l.ratio.is_finite() {
        let _ = writeln!(
            out,
            "ratio: the payloads would burn {:.1} times the network's propellant",
            l.ratio
        );
    } else {
        let _ = writeln!(out, "ratio: the network spends no propellant");
    }
    let per: Vec<Vec<String>> = l
        .payloads
        .iter()
        .map(|r| {
            vec![
                scn.payloads[r.payload].name.clone(),
                format!("{:.1}", r.mass_kg),
                format!("{:.4}", r.dv_km_s),
                format!("{:.3}", r.propellant_kg),
            ]
        })
        .collect();
    out.push_str(&clipped(
        &["payload", "mass [kg]", "dv [km/s]", "propellant [kg]"],
        per,
        full,
    ));
    if l.stations.iter().any(|u| u.thrust_s > 0.0) {
        out.push_str("the network's side, station by station:\n");
        out.push_str(&upkeep_table(scn, &l.stations));
    }
    if !l.spins.is_empty() {
        out.push_str(&spin_table(scn, &l.spins));
    }
    out
}

/// Each tether's spin upkeep: the restore to its design spin and the rephasings, their
/// energy and, with `spin_power`, their time.
fn spin_table(scn: &Scenario, spins: &[crate::engine::maintenance::spin::SpinUpkeep]) -> String {
    let time = |t: Option<f64>| t.map_or("-".into(), |t| format!("{t:.1}"));
    let rows: Vec<Vec<String>> = spins
        .iter()
        .map(|u| {
            vec![
                scn.stations[u.station].name.clone(),
                format!("{:.7}", u.design_spin_rad_s),
                format!("{:.7}", u.final_spin_rad_s),
                format!("{:.4e}", u.restore_energy_j),
                u.rephasings.to_string(),
                format!("{:.4e}", u.rephase_energy_j),
                u.power_w.map_or("-".into(), |p| format!("{p}")),
                time(u.restore_time_s),
                time(u.rephase_time_s),
            ]
        })
        .collect();
    let mut out = String::from("the tethers' spins (a motor's energy, none given back):\n");
    out.push_str(&table(
        &[
            "station",
            "spin0 [rad/s]",
            "spin [rad/s]",
            "restore [J]",
            "rephasings",
            "rephase [J]",
            "power [W]",
            "restore [s]",
            "rephase [s]",
        ],
        &rows,
    ));
    for u in spins {
        for e in &u.too_slow {
            let _ = writeln!(
                out,
                "{}: the rephasing before event {} takes longer than its interval at {} W",
                scn.stations[u.station].name,
                e + 1,
                u.power_w.unwrap_or(0.0)
            );
        }
    }
    out
}

/// A campaign cycle by cycle.
pub fn campaign(scn: &Scenario, sol: &Solution, full: bool) -> String {
    if sol.cycles.is_empty() {
        return "not a campaign: give a traffic `every:` and `cycles:` to repeat it\n".into();
    }
    let day = 86400.0;
    let mut delivered = 0;
    let finite = !sol.restore_arcs.is_empty();
    let names = |v: &[usize]| {
        v.iter()
            .map(|&s| scn.stations[s].name.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    };
    // Tethers: each cycle's thrusting time and the spin motors' energy.
    let spins = crate::engine::maintenance::spin::spin_upkeep(scn, sol);
    let tethered = !spins.is_empty();
    let rows: Vec<Vec<String>> = sol
        .cycles
        .iter()
        .map(|c| {
            delivered += c.delivered;
            let mut row = vec![
                (c.cycle + 1).to_string(),
                format!("{:.2}", c.start_s / day),
                format!("{:.2}", c.traffic_end_s / day),
                delivered.to_string(),
                format!("{:.4e}", c.energy_cost_km2_s2),
                format!("{:.3}", c.max_deviation_km),
                format!("{:.3}", c.end_deviation_km),
                format!("{:.3}", c.restore_dv_km_s * 1e3),
                format!("{:.4}", c.propellant_kg),
            ];
            if finite || tethered {
                row.push(format!("{:.2}", c.thrust_s / 3600.0));
            }
            if tethered {
                let j: f64 = spins
                    .iter()
                    .filter_map(|u| u.cycle_energy_j.get(c.cycle))
                    .sum();
                row.push(format!("{:.1}", j / 1e3));
            }
            row.push(names(if finite { &c.paused } else { &c.deferred }));
            row
        })
        .collect();
    let mut head = vec![
        "cycle",
        "start [day]",
        "traffic end [day]",
        "delivered",
        "energy cost [km2/s2]",
        "max dev [km]",
        "end dev [km]",
        "restore dv [m/s]",
        "propellant [kg]",
    ];
    if finite || tethered {
        head.push("thrust [h]");
    }
    if tethered {
        head.push("spin [kJ]");
    }
    head.push(if finite { "paused" } else { "deferred" });
    let mut out = clipped(&head, rows, full);
    let (dv, prop) = crate::engine::maintenance::campaign::maintenance_totals(sol);
    if finite {
        let up = crate::engine::maintenance::restore::upkeep(sol);
        let thrust_h: f64 = up.iter().map(|u| u.thrust_s).sum::<f64>() / 3600.0;
        let kwh: f64 = up.iter().map(|u| u.energy_kwh).sum();
        let paused: usize = up.iter().map(|u| u.paused).sum();
        let _ = writeln!(
            out,
            "{} cycles, {delivered} payloads delivered, {} restore thrust arcs: {thrust_h:.2} h of thrust, {:.3} m/s, {:.4} kg of propellant{}",
            sol.cycles.len(),
            sol.restore_arcs.len(),
            dv * 1e3,
            prop,
            if kwh > 0.0 {
                format!(", {kwh:.1} kWh")
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            out,
            "restores still thrusting when the next cycle began: {paused} (their thrust pauses for the cycle's traffic, which is planned from the orbit as the thrust left it; they are planned again after it)"
        );
        out.push_str(&upkeep_table(scn, &up));
    } else {
        let up = crate::engine::maintenance::restore::upkeep(sol);
        let thrust_h: f64 = up.iter().map(|u| u.thrust_s).sum::<f64>() / 3600.0;
        let kwh: f64 = up.iter().map(|u| u.energy_kwh).sum();
        let _ = writeln!(
            out,
            "{} cycles, {delivered} payloads delivered, {} maintenance burns: {:.3} m/s, {:.4} kg of propellant{}",
            sol.cycles.len(),
            sol.burns.len(),
            dv * 1e3,
            prop,
            if kwh > 0.0 {
                format!(", {thrust_h:.2} h of thrust, {kwh:.1} kWh")
            } else {
                String::new()
            }
        );
    }
    out.push_str("max dev: the largest deviation of a, rp or ra before maintenance; end dev: at the cycle's end\n");
    if tethered {
        out.push_str("spin: the tethers' motors, putting each cycle's spin back and rephasing the arms within it (none given back)\n");
    }
    out
}

/// Every maintenance burn.
pub fn burns(scn: &Scenario, sol: &Solution, full: bool) -> String {
    let rows: Vec<Vec<String>> = sol
        .burns
        .iter()
        .map(|b| {
            vec![
                format!("{:.2}", b.time_s),
                (b.cycle + 1).to_string(),
                scn.stations[b.station].name.clone(),
                if b.second { "2" } else { "1" }.into(),
                format!("{:.3}", b.orbit_before.rp_km),
                format!("{:.3}", b.orbit_before.ra_km),
                format!("{:.3}", b.orbit_after.rp_km),
                format!("{:.3}", b.orbit_after.ra_km),
                format!("{:.4}", b.dv_km_s * 1e3),
                format!("{:.5}", b.propellant_kg),
                format!("{:.2}", b.burn_time_s / 3600.0),
            ]
        })
        .collect();
    clipped(
        &[
            "t [s]",
            "cycle",
            "station",
            "burn",
            "rp- [km]",
            "ra- [km]",
            "rp+ [km]",
            "ra+ [km]",
            "dv [m/s]",
            "propellant [kg]",
            "thrusting [h]",
        ],
        rows,
        full,
    )
}

/// Each station's maintenance over a campaign.
fn upkeep_table(
    scn: &Scenario,
    up: &[crate::engine::maintenance::restore::StationUpkeep],
) -> String {
    let rows: Vec<Vec<String>> = up
        .iter()
        .map(|u| {
            vec![
                scn.stations[u.station].name.clone(),
                u.restores.to_string(),
                format!("{:.2}", u.thrust_s / 3600.0),
                format!("{:.2}", u.longest_s / 3600.0),
                format!("{:.4}", u.propellant_kg),
                format!("{:.2}", u.energy_kwh),
                u.paused.to_string(),
            ]
        })
        .collect();
    table(
        &[
            "station",
            "restores",
            "thrust [h]",
            "longest restore [h]",
            "propellant [kg]",
            "energy [kWh]",
            "paused",
        ],
        &rows,
    )
}

/// Every thrust arc of the finite restores.
pub fn arcs(scn: &Scenario, sol: &Solution, full: bool) -> String {
    let rows: Vec<Vec<String>> = sol
        .restore_arcs
        .iter()
        .map(|a| {
            vec![
                format!("{:.2}", a.start_s),
                format!("{:.2}", a.duration_s() / 3600.0),
                (a.cycle + 1).to_string(),
                scn.stations[a.station].name.clone(),
                format!("{}.{}", a.burn, a.passage),
                a.law.direction.name().to_string(),
                format!("{:.4}", a.law.thrust_n),
                format!("{:.3}", a.orbit_after.rp_km),
                format!("{:.3}", a.orbit_after.ra_km),
                format!("{:.4}", a.dv_km_s * 1e3),
                format!("{:.3}", a.mass_before_kg),
                format!("{:.3}", a.mass_after_kg),
                if a.paused { "paused" } else { "" }.to_string(),
            ]
        })
        .collect();
    clipped(
        &[
            "start [s]",
            "thrust [h]",
            "cycle",
            "station",
            "burn.pass",
            "direction",
            "F [N]",
            "rp+ [km]",
            "ra+ [km]",
            "dv [m/s]",
            "mass- [kg]",
            "mass+ [kg]",
            "",
        ],
        rows,
        full,
    )
}
