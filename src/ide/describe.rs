//! What a name of a script is: a station's elements, a payload's plan, a binding's value.

use crate::lang::check::{Program, Quantity};
use crate::lang::units::Dim;

/// A number as the REPL and hovers show it: six significant digits, no trailing zeros.
pub fn fmt_number(v: f64) -> String {
    let mag = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e9).contains(&mag) {
        let digits = mag.log10().floor() as i32 + 1;
        let decimals = (6 - digits).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.6e}")
    }
}

/// A quantity as the REPL echoes it and hovers show it, in km, s, kg, deg, km/s or base units.
pub fn format_quantity(q: Quantity) -> String {
    let (v, unit) = match q.dim {
        Dim::NONE => (q.value, String::new()),
        Dim::LENGTH => (q.value, " km".into()),
        Dim::TIME => (q.value, " s".into()),
        Dim::MASS => (q.value, " kg".into()),
        Dim::ANGLE => (q.value.to_degrees(), " deg".into()),
        Dim::SPEED => (q.value, " km/s".into()),
        Dim::MU => (q.value, " km^3/s^2".into()),
        other => (q.value, format!(" {other}")),
    };
    format!("{}{unit}", fmt_number(v))
}

/// A description of a station, payload or binding of `p`, if `name` is one: elements,
/// period and mass; mass and where it starts; value with its unit.
pub fn describe(p: &Program, name: &str) -> Option<String> {
    {
        let scn = &p.scenario;
        let mu = scn.settings.mu_km3_s2;
        if let Some(s) = scn.station_index(name) {
            let st = &scn.stations[s];
            let el = &st.elements;
            let on: Vec<&str> = scn
                .payloads
                .iter()
                .filter(|x| x.at == s)
                .map(|x| x.name.as_str())
                .collect();
            let mass_with: f64 = st.mass_kg
                + scn
                    .payloads
                    .iter()
                    .filter(|x| x.at == s)
                    .map(|x| x.mass_kg)
                    .sum::<f64>();
            return Some(format!(
                "station {name}\n  a = {} km, e = {}, i = {} deg, raan = {} deg, argp = {} deg, nu = {} deg (u = {} deg)\n  period = {} s ({} h)\n  mass = {} kg own, {} kg with payloads\n  payloads at t = 0: {}\n",
                fmt_number(el.a_km),
                fmt_number(el.e),
                fmt_number(el.i_rad.to_degrees()),
                fmt_number(el.raan_rad.to_degrees()),
                fmt_number(el.argp_rad.to_degrees()),
                fmt_number(el.nu_rad.to_degrees()),
                fmt_number(el.u_rad().to_degrees()),
                fmt_number(el.period_s(mu)),
                fmt_number(el.period_s(mu) / 3600.0),
                fmt_number(st.mass_kg),
                fmt_number(mass_with),
                if on.is_empty() {
                    "none".to_string()
                } else {
                    on.join(", ")
                },
            ));
        }
        if let Some(k) = scn.payloads.iter().position(|x| x.name == name) {
            let pl = &scn.payloads[k];
            let mut s = format!(
                "payload {name}\n  mass = {} kg, starts on {}\n",
                fmt_number(pl.mass_kg),
                scn.stations[pl.at].name
            );
            let t = |x: crate::engine::Timing| match x.seconds() {
                Some(v) => format!("{} s", fmt_number(v)),
                None => "hohmann".into(),
            };
            let mut at = pl.at;
            for (n, op) in pl.ops.iter().enumerate() {
                s.push_str(&format!(
                    "  {}. {} -> {} after {} tof {}\n",
                    n + 1,
                    scn.stations[at].name,
                    scn.stations[op.target].name,
                    t(op.wait),
                    t(op.tof)
                ));
                at = op.target;
            }
            if pl.ops.is_empty() {
                s.push_str("  no operations yet\n");
            }
            return Some(s);
        }
        p.lets
            .get(name)
            .map(|q| format!("{name} = {}\n", format_quantity(*q)))
    }
}
