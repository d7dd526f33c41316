//! `report tether`: each tether station's catches and tosses, its arm, tip and loads, the
//! phasing between events, and its spin over time.

use crate::engine::{Scenario, Solution};

/// The table of every event at a tether's tip, then each tether's spin over time and
/// its make.
pub fn tether(scn: &Scenario, sol: &Solution) -> String {
    let tethers: Vec<usize> = (0..scn.stations.len())
        .filter(|&s| scn.stations[s].tether.is_some())
        .collect();
    if tethers.is_empty() {
        return "no station has a tether: give one `tether: { length: .., mass: .., centroid: .., grapple: .., spin: .. }`\n".into();
    }
    let mut out =
        String::from("Tethers: every catch and toss at a tip (arm and tip: before -> after)\n");
    let header = [
        "station",
        "event",
        "t (s)",
        "arm (m)",
        "tip (m/s)",
        "tip (g)",
        "tension (kN)",
        "phase (deg)",
        "rephase (deg)",
        "miss (m)",
        "closing (m/s)",
        "window (s)",
    ];
    let mut rows = Vec::new();
    for r in &sol.events {
        let Some(t) = &r.tether else { continue };
        let ev = &r.event;
        let what = match ev.kind {
            crate::engine::EventKind::Ejection => "toss",
            crate::engine::EventKind::Attachment => "catch",
        };
        let opt =
            |x: Option<f64>, digits: usize| x.map_or("-".to_string(), |v| format!("{v:.digits$}"));
        rows.push(vec![
            scn.stations[ev.station].name.clone(),
            format!("{what} {}", scn.payloads[ev.payload].name),
            format!("{:.3}", ev.time_s),
            format!("{:.1} -> {:.1}", t.arm_minus_km * 1e3, t.arm_plus_km * 1e3),
            format!(
                "{:.1} -> {:.1}",
                t.tip_speed_minus_km_s * 1e3,
                t.tip_speed_plus_km_s * 1e3
            ),
            format!("{:.3} -> {:.3}", t.accel_minus_g, t.accel_plus_g),
            format!("{:.2}", t.tension_n * 1e-3),
            format!("{:.2}", t.phase_deg),
            match (t.rephase_deg, t.rephase_rate_rad_s) {
                (Some(d), Some(w)) => format!("{d:.2} ({w:+.3e} rad/s)"),
                _ => "-".into(),
            },
            opt(t.miss_m, 3),
            opt(t.closing_speed_m_s, 4),
            t.window_s.map_or("-".into(), |w| format!("+-{w:.3}")),
        ]);
    }
    out.push_str(&super::table(&header, &rows));
    for &s in &tethers {
        out.push_str(&spin_line(scn, sol, s));
    }
    out.push_str("g = 9.80665 m/s^2; tension: a catch's doubled pull on the grapple and payload, a toss's steady pull before release; rephase: the phase the event needs against the free spin since the tether's previous event, and the rate change that would make it over the interval\n");
    out
}

/// A tether's make and its spin after each event: `T (100 km, 8274 kg): spin 0.015514
/// rad/s from t = 0, 0.015513 from 551.698 s, ...`.
fn spin_line(scn: &Scenario, sol: &Solution, s: usize) -> String {
    let st = &scn.stations[s];
    let t = st.tether.as_ref().expect("a tether station");
    let mut spins: Vec<(f64, f64)> = Vec::new();
    for r in sol.events.iter().filter(|r| r.event.station == s) {
        if let Some(tip) = &r.tether {
            if spins.is_empty() {
                spins.push((0.0, tip.spin_minus_rad_s));
            }
            spins.push((r.event.time_s, tip.spin_rad_s));
        }
    }
    let text: Vec<String> = spins
        .iter()
        .map(|(t_s, w)| format!("{w:.7} rad/s from t = {t_s:.3} s"))
        .collect();
    let limit = t
        .g_limit_g
        .map_or(String::new(), |g| format!(", g_limit {g} g"));
    format!(
        "{} ({} km, {} kg, grapple {} kg, {}{limit}): spin {}\n",
        st.name,
        t.make.length_km,
        t.make.tether_kg,
        t.make.grapple_kg,
        if t.prograde { "prograde" } else { "retrograde" },
        if text.is_empty() {
            "no event".to_string()
        } else {
            text.join(", ")
        }
    )
}
