//! Writing a `Scenario` back as a `.relay` script that reproduces it exactly (numbers in
//! Rust's shortest round-trip form, angles in rad, so no digit is lost).

use crate::astro::Branch;
use crate::engine::scenario::GravityModel;
use crate::engine::{ArcRule, Scenario, Timing};
use std::fmt::Write;

fn timing(t: Timing) -> String {
    match t {
        Timing::Seconds(s) => format!("{s} s"),
        Timing::Hohmann => "hohmann".into(),
    }
}

fn arc(a: ArcRule) -> &'static str {
    crate::lang::keyword::Keyword::word(a)
}

/// The statements of `scn` (settings, stations, payloads, ejections), without `simulate`.
pub fn to_relay(scn: &Scenario) -> String {
    let st = &scn.settings;
    let mut s = String::new();
    let _ = writeln!(s, "set mu {} km^3/s^2", st.mu_km3_s2);
    let _ = writeln!(s, "set arc {}", arc(st.arc));
    let _ = writeln!(s, "set tolerance {} km", st.tolerance_km);
    let _ = writeln!(s, "set max_iterations {}", st.max_iterations);
    if st.gravity == GravityModel::J2 {
        let _ = writeln!(s, "set gravity j2");
        let _ = writeln!(s, "set j2 {}", st.j2);
        let _ = writeln!(s, "set body_radius {} km", st.body_radius_km);
    }
    if let Some(v) = st.vrel_limit_km_s {
        let _ = writeln!(s, "limit vrel {v} km/s");
    }
    s.push('\n');
    for x in &scn.stations {
        let e = &x.elements;
        let _ = writeln!(
            s,
            "station {} {{ a: {} km, e: {}, i: {} rad, raan: {} rad, argp: {} rad, nu: {} rad, mass: {} kg }}",
            x.name, e.a_km, e.e, e.i_rad, e.raan_rad, e.argp_rad, e.nu_rad, x.mass_kg
        );
    }
    s.push('\n');
    for p in &scn.payloads {
        let _ = writeln!(
            s,
            "payload {} {{ mass: {} kg, at: {} }}",
            p.name, p.mass_kg, scn.stations[p.at].name
        );
    }
    for p in &scn.payloads {
        for op in &p.ops {
            let _ = write!(s, "eject {} to {} ", p.name, scn.stations[op.target].name);
            match (op.wait, op.tof) {
                (Timing::Hohmann, Timing::Hohmann) => s.push_str("hohmann"),
                (w, t) => {
                    let _ = write!(s, "after {} tof {}", timing(w), timing(t));
                }
            }
            if op.revs > 0 {
                let _ = write!(s, " revs {}", op.revs);
            }
            if op.branch == Branch::Right {
                s.push_str(" branch right");
            }
            if let Some(a) = op.arc {
                let _ = write!(s, " arc {}", arc(a));
            }
            s.push('\n');
        }
    }
    s
}
