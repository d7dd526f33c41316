//! `report sizing`: what machine each station's fastest throw or catch would need.

use crate::engine::Scenario;
use crate::engine::sizing::StationSizing;

/// The table: per station its fastest v_rel, the heaviest payload, the rotation radius at
/// 4 g and 5 g, and with `set material` the least tether mass and the cross-section.
pub fn sizing(scn: &Scenario, rows: &[StationSizing]) -> String {
    let material = scn.settings.material.is_some();
    let mut out = String::from(
        "Sizing: the rotation radius each station's fastest exchange needs (R = v_rel^2 / a)\n",
    );
    out.push_str(&format!(
        "{:<10} {:>12} {:>12} {:>14} {:>14}",
        "station", "v_rel (m/s)", "payload (kg)", "R at 4 g (m)", "R at 5 g (m)"
    ));
    if material {
        out.push_str(&format!(
            " {:>17} {:>16}",
            "least tether (kg)", "section (mm^2)"
        ));
    }
    out.push('\n');
    for r in rows {
        let name = &scn.stations[r.station].name;
        if r.event.is_none() {
            out.push_str(&format!("{name:<10} no throw or catch\n"));
            continue;
        }
        out.push_str(&format!(
            "{name:<10} {:>12.3} {:>12.3} {:>14.3} {:>14.3}",
            r.vrel_km_s * 1e3,
            r.payload_kg,
            r.radius_km[0] * 1e3,
            r.radius_km[1] * 1e3,
        ));
        if let (Some(m), Some(s)) = (r.least_tether_kg, r.cross_section_m2) {
            out.push_str(&format!(" {:>17} {:>16.4}", mass(m), s * 1e6));
        }
        out.push('\n');
    }
    let tethers: Vec<_> = rows.iter().filter_map(|r| Some((r, r.tether?))).collect();
    if !tethers.is_empty() {
        out.push_str(&format!(
            "Tethers: the arm each fastest exchange needs at the tether's g_limit\n{:<10} {:>9} {:>14} {:>14} {:>15} {:>17} {:>12}\n",
            "station", "g_limit", "R needed (m)", "its arm (m)", "its tip (g)", "least tether (kg)", "tether (kg)"
        ));
        for (r, t) in tethers {
            let tip_g = if t.arm_km > 0.0 {
                r.vrel_km_s * r.vrel_km_s / t.arm_km / crate::astro::tether::gravities_km_s2(1.0)
            } else {
                0.0
            };
            out.push_str(&format!(
                "{:<10} {:>9} {:>14.3} {:>14.3} {:>15.3} {:>17} {:>12.3}\n",
                scn.stations[r.station].name,
                format!("{} g", short(t.g_limit_g)),
                t.radius_km * 1e3,
                t.arm_km * 1e3,
                tip_g,
                t.least_tether_kg.map_or("-".into(), mass),
                t.tether_kg
            ));
        }
    }
    if let Some(m) = &scn.settings.material {
        out.push_str(&format!(
            "material: {} GPa, {} kg/m^3, safety {}; V_c = {:.1} m/s (a tether's least mass grows as exp((v_rel / V_c)^2))\n",
            short(m.strength_pa * 1e-9),
            short(m.density_kg_m3),
            short(m.safety),
            m.characteristic_velocity_km_s() * 1e3
        ));
    }
    out.push_str("g = 9.80665 m/s^2 (the thesis's Table 3 took 9.81)\n");
    out
}

/// A mass that may be astronomically large: fixed below a million kg, else in exponent
/// form.
fn mass(kg: f64) -> String {
    if !kg.is_finite() {
        "unbounded".into()
    } else if kg < 1e6 {
        format!("{kg:.3}")
    } else {
        format!("{kg:.3e}")
    }
}

/// A setting as written: six decimals at most, trailing zeros dropped.
fn short(x: f64) -> String {
    let t = format!("{x:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    t.to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn masses_past_any_machine_stay_readable() {
        assert_eq!(super::mass(6964.2697), "6964.270");
        assert_eq!(super::mass(6.4808e29), "6.481e29");
        // exp(VR^2) overflows for a throw some 50 times V_c.
        assert_eq!(super::mass(f64::INFINITY), "unbounded");
    }
}
