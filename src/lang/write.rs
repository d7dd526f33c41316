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
        // Only waits are absolute; `payloads` writes them with `at`.
        Timing::At(s) => format!("{s} s"),
    }
}

/// An epoch as a script writes it, to the nanosecond hifitime keeps.
fn epoch_text(e: crate::engine::epoch::MissionEpoch) -> String {
    crate::engine::epoch::text(e, 9)
}

fn arc(a: ArcRule) -> &'static str {
    crate::lang::keyword::Keyword::word(a)
}

/// The statements of `scn` (settings, stations, payloads, ejections), without `simulate`.
pub fn to_relay(scn: &Scenario) -> String {
    let mut s = network(scn);
    payloads(scn, &mut s);
    s
}

/// The statements of a campaign on the network of `scn`: its settings, stations, the
/// repeated traffic and `maintain`.
pub fn campaign_to_relay(
    scn: &Scenario,
    c: &crate::engine::maintenance::campaign::CampaignSpec,
) -> String {
    use crate::engine::maintenance::campaign::{CycleTraffic, Trigger};
    let mut s = network(scn);
    let name = |k: usize| scn.stations[k].name.as_str();
    match &c.traffic {
        CycleTraffic::Chain(t) => chain_traffic(scn, t, &mut s),
        CycleTraffic::Repeat(template) => {
            let one = Scenario {
                payloads: template.clone(),
                ..scn.clone()
            };
            payloads(&one, &mut s);
            s.push_str("traffic repeat {");
        }
    }
    let _ = writeln!(s, " every: {} s, cycles: {} }}", c.every_s, c.cycles);
    if let Some(m) = &c.maintain {
        let when = match m.trigger {
            Trigger::Never => "never".to_string(),
            Trigger::EveryCycle => "every_cycle".to_string(),
            Trigger::Deviation { threshold_km } => {
                format!("deviation, threshold: {threshold_km} km")
            }
        };
        let _ = write!(s, "maintain {{ when: {when}");
        if let Some(st) = &m.stations {
            let v: Vec<&str> = st.iter().map(|&k| name(k)).collect();
            let _ = write!(s, ", stations: [{}]", v.join(", "));
        }
        if m.burns == crate::engine::maintenance::campaign::BurnModel::Finite {
            s.push_str(", burns: finite");
            if let Some(t) = m.threshold_km {
                let _ = write!(s, ", threshold: {t} km");
            }
        }
        s.push_str(" }\n");
    }
    s
}

/// A chain traffic's statement, up to its period.
fn chain_traffic(scn: &Scenario, t: &crate::engine::TrafficSpec, s: &mut String) {
    use crate::lang::keyword::Keyword;
    let name = |k: usize| scn.stations[k].name.as_str();
    let _ = write!(
        s,
        "traffic {} {{ raise: {}, descend: {}, mass: {} kg, from: {}, to: {}, up: \"{}\", down: \"{}\"",
        t.mode.word(),
        t.raise,
        t.descend,
        t.mass_kg,
        name(t.from),
        name(t.to),
        t.raise_prefix,
        t.descend_prefix
    );
    if let Some(v) = t.vrel_km_s {
        let _ = write!(s, ", vrel: {v} km/s");
    }
    if let Some(via) = &t.via {
        let v: Vec<&str> = via.iter().map(|&k| name(k)).collect();
        let _ = write!(s, ", via: [{}]", v.join(", "));
    }
    s.push(',');
}

/// Settings and stations.
fn network(scn: &Scenario) -> String {
    let st = &scn.settings;
    let mut s = String::new();
    let _ = writeln!(s, "set mu {} km^3/s^2", st.mu_km3_s2);
    let _ = writeln!(s, "set arc {}", arc(st.arc));
    let _ = writeln!(s, "set tolerance {} km", st.tolerance_km);
    let _ = writeln!(s, "set max_iterations {}", st.max_iterations);
    if let Some(e) = st.epoch {
        let _ = writeln!(s, "set epoch {}", epoch_text(e));
    }
    if st.gravity != GravityModel::TwoBody || st.drag.is_some() || st.third_body.any() {
        match st.gravity {
            GravityModel::Zonal(n) => {
                let _ = writeln!(s, "set gravity zonal {n}");
            }
            GravityModel::J2 => s.push_str("set gravity j2\n"),
            GravityModel::TwoBody => {}
        }
        let _ = writeln!(s, "set j2 {}", st.j2);
        let _ = writeln!(s, "set body_radius {} km", st.body_radius_km);
        if let GravityModel::Zonal(_) = st.gravity {
            let zonal: Vec<String> = (3..=8)
                .map(|n| format!("j{n}: {:e}", st.zonals[n]))
                .collect();
            let _ = writeln!(s, "set zonal {{ {} }}", zonal.join(", "));
        }
    }
    match st.drag {
        Some(crate::astro::force::atmosphere::Atmosphere::Table) => {
            s.push_str("set drag exponential\n");
        }
        Some(crate::astro::force::atmosphere::Atmosphere::Layer {
            rho0_kg_m3,
            h0_km,
            scale_km,
        }) => {
            let _ = writeln!(
                s,
                "set drag exponential {{ rho0: {rho0_kg_m3:e} kg/m^3, h0: {h0_km} km, scale: {scale_km} km }}"
            );
        }
        None => {}
    }
    if st.ballistic_m2_kg > 0.0 {
        let _ = writeln!(s, "set ballistic {} m^2/kg", st.ballistic_m2_kg);
    }
    match (st.third_body.moon, st.third_body.sun) {
        (true, true) => s.push_str("set third_body moon, sun\n"),
        (true, false) => s.push_str("set third_body moon\n"),
        (false, true) => s.push_str("set third_body sun\n"),
        (false, false) => {}
    }
    if let Some(v) = st.vrel_limit_km_s {
        let _ = writeln!(s, "limit vrel {v} km/s");
    }
    let thruster = |t: &crate::engine::scenario::Thruster| {
        let mut out = match (t.electrodynamic_power_w, t.propellant_kg) {
            (Some(w), _) => format!(
                "{{ kind: electrodynamic, power: {w} W, efficiency: {} uN/W",
                t.thrust_n / w * 1e6
            ),
            (None, Some(kg)) => format!(
                "{{ isp: {} s, thrust: {} N, propellant: {kg} kg",
                t.isp_s, t.thrust_n
            ),
            (None, None) => format!("{{ isp: {} s, thrust: {} N", t.isp_s, t.thrust_n),
        };
        if let Some(d) = t.duty {
            let _ = write!(out, ", duty: {} %", d * 100.0);
        }
        out.push_str(" }");
        out
    };
    let _ = writeln!(s, "set thruster {}", thruster(&st.thruster));
    let _ = writeln!(s, "set payload_isp {} s", st.payload_isp_s);
    if let Some(m) = &st.material {
        let _ = writeln!(
            s,
            "set material {{ strength: {} Pa, density: {} kg/m^3, safety: {} }}",
            m.strength_pa, m.density_kg_m3, m.safety
        );
    }
    s.push('\n');
    for x in &scn.stations {
        let e = &x.elements;
        let _ = write!(
            s,
            "station {} {{ a: {} km, e: {}, i: {} rad, raan: {} rad, argp: {} rad, nu: {} rad, mass: {} kg",
            x.name, e.a_km, e.e, e.i_rad, e.raan_rad, e.argp_rad, e.nu_rad, x.mass_kg
        );
        if let Some(t) = &x.thruster {
            let _ = write!(s, ", thruster: {}", thruster(t));
        }
        if let Some(b) = x.ballistic_m2_kg {
            let _ = write!(s, ", ballistic: {b} m^2/kg");
        }
        if let Some(t) = &x.tether {
            let _ = write!(s, ", tether: {}", tether(t));
        }
        if let (Some(d), Some(k)) = (&scn.dispersion, scn.station_index(&x.name)) {
            if let Some((_, e)) = d.station_envelopes.iter().find(|(i, _)| *i == k) {
                let _ = write!(s, ", catch: {}", envelope(e));
            }
            if let Some((_, e)) = d.station_errors.iter().find(|(i, _)| *i == k) {
                let _ = write!(s, ", dispersion: {}", errors(e));
            }
            if let Some((_, n)) = d.station_navigation.iter().find(|(i, _)| *i == k) {
                let _ = write!(s, ", navigation: {}", navigation(n));
            }
        }
        s.push_str(" }\n");
    }
    s.push('\n');
    if let Some(d) = &scn.dispersion {
        let _ = writeln!(s, "dispersion {}", errors(&d.errors));
        let _ = writeln!(s, "set catch {}", envelope(&d.envelope));
        if let Some(n) = &d.navigation {
            let _ = writeln!(s, "navigation {}", navigation(n));
        }
        if let Some(c) = &d.correction {
            let _ = writeln!(s, "correct {}", correction(c));
        }
        if let Some(p) = d.pickup_limit {
            let _ = writeln!(s, "limit pickup {} %", p * 100.0);
        }
        s.push('\n');
    }
    s
}

/// A body's navigation as a block, in relay's own units.
fn navigation(n: &crate::engine::uncertainty::Navigation) -> String {
    format!(
        "{{ position: {:e} km, velocity: {:e} km/s }}",
        n.position_km, n.velocity_km_s
    )
}

/// The corrections as a block: when, where they aim, how they err.
fn correction(c: &crate::engine::dispersion::Correction) -> String {
    use crate::lang::keyword::Keyword;
    let mut fields = Vec::new();
    if !c.at.is_empty() {
        let at: Vec<String> = c.at.iter().map(|f| format!("{} %", f * 100.0)).collect();
        fields.push(format!("at: [{}]", at.join(", ")));
    }
    if !c.before_s.is_empty() {
        let b: Vec<String> = c.before_s.iter().map(|t| format!("{t:e} s")).collect();
        fields.push(format!("before: [{}]", b.join(", ")));
    }
    fields.push(format!("aim: {}", c.aim.word()));
    if c.magnitude == 0.0 && c.pointing_rad == 0.0 {
        fields.push(format!("error: {:e} km/s", c.error_km_s));
    } else {
        fields.push(format!(
            "error: {{ magnitude: {} %, fixed: {:e} km/s, pointing: {:e} rad }}",
            c.magnitude * 100.0,
            c.error_km_s,
            c.pointing_rad
        ));
    }
    format!("{{ {} }}", fields.join(", "))
}

/// A throw's errors as a block: `{ throw: [..], release: .. }`.
fn errors(e: &crate::engine::dispersion::ThrowErrors) -> String {
    // In relay's own units, so that the numbers read back are the ones written.
    let v = e.velocity_km_s.map(|x| format!("{x:e} km/s"));
    let mut out = format!("{{ throw: [{}], release: {:e} s", v.join(", "), e.release_s);
    match e.spin_rad_s {
        Some(w) => out.push_str(&format!(", spin: {w:e} rad/s")),
        None if e.spin_ratio != 0.0 => out.push_str(&format!(", spin: {:e}", e.spin_ratio)),
        None => {}
    }
    if e.phase_rad != 0.0 {
        out.push_str(&format!(", phase: {:e} rad", e.phase_rad));
    }
    if e.arm_km != 0.0 {
        out.push_str(&format!(", arm: {:e} km", e.arm_km));
    }
    out + " }"
}

/// A tether as a block, in relay's own units.
fn tether(t: &crate::engine::tether::TetherSpec) -> String {
    use crate::engine::tether::Spin;
    let m = &t.make;
    let spin = match t.spin {
        Spin::RateRadS(w) => format!("spin: {w} rad/s"),
        Spin::TipSpeedKmS(v) => format!("tip_speed: {v} km/s"),
        Spin::Auto => "spin: auto".into(),
        // A solved `spin: auto`: the rate as solved, so the plan flies without solving it.
        Spin::AutoRadS(w) => format!("spin: {w} rad/s"),
    };
    let mut out = format!(
        "{{ length: {} km, mass: {} kg, centroid: {} km, grapple: {} kg, {spin}, sense: {}",
        m.length_km,
        m.tether_kg,
        m.centroid_km,
        m.grapple_kg,
        if t.prograde { "prograde" } else { "retrograde" }
    );
    if let Some(g) = t.g_limit_g {
        let _ = write!(out, ", g_limit: {g} g");
    }
    if let Some(w) = t.spin_power_w {
        let _ = write!(out, ", spin_power: {w} W");
    }
    if let Some(mat) = &t.material {
        let _ = write!(
            out,
            ", material: {{ strength: {} Pa, density: {} kg/m^3, safety: {} }}",
            mat.strength_pa, mat.density_kg_m3, mat.safety
        );
    }
    let _ = write!(out, ", catch: {} }}", envelope(&t.catch));
    out
}

/// A catch or toss at a tip: `catch P with T at perigee 2 phase 3.14 rad`.
fn tip_line(
    scn: &Scenario,
    p: &crate::engine::PayloadSpec,
    op: &crate::engine::Operation,
    tip: &crate::engine::tether::TipOp,
) -> String {
    use crate::engine::tether::{Phase, TipKind, TipTime};
    let st = &scn.stations[op.target].name;
    let head = match tip.kind {
        TipKind::Catch => format!("catch {} with {st}", p.name),
        TipKind::Toss => format!("eject {} from {st}", p.name),
    };
    let when = match tip.when {
        TipTime::Perigee(n) => format!("perigee {n}"),
        TipTime::At(t) => format!("{t} s"),
    };
    let phase = match tip.phase {
        Phase::Top => "top".to_string(),
        Phase::Bottom => "bottom".to_string(),
        Phase::AngleRad(a) => format!("phase {a} rad"),
    };
    format!("{head} at {when} {phase}\n")
}

/// A catch envelope as a block.
fn envelope(e: &crate::engine::dispersion::Envelope) -> String {
    format!(
        "{{ radius: {:e} km, speed: {:e} km/s }}",
        e.radius_km, e.speed_km_s
    )
}

/// Payloads and their ejections.
fn payloads(scn: &Scenario, s: &mut String) {
    for (k, p) in scn.payloads.iter().enumerate() {
        let mut ballistic = p
            .ballistic_m2_kg
            .map_or(String::new(), |b| format!(", ballistic: {b} m^2/kg"));
        if let Some(d) = &scn.dispersion
            && let Some((_, n)) = d.payload_navigation.iter().find(|(i, _)| *i == k)
        {
            let _ = write!(ballistic, ", navigation: {}", navigation(n));
        }
        match &p.orbit {
            Some(e) => {
                let _ = writeln!(
                    s,
                    "payload {} {{ mass: {} kg, orbit: {{ a: {} km, e: {}, i: {} rad, raan: {} rad, argp: {} rad, nu: {} rad }}{ballistic} }}",
                    p.name, p.mass_kg, e.a_km, e.e, e.i_rad, e.raan_rad, e.argp_rad, e.nu_rad
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "payload {} {{ mass: {} kg, at: {}{ballistic} }}",
                    p.name, p.mass_kg, scn.stations[p.at].name
                );
            }
        }
    }
    for p in &scn.payloads {
        for op in &p.ops {
            if let Some(tip) = &op.tip {
                s.push_str(&tip_line(scn, p, op, tip));
                continue;
            }
            let _ = write!(s, "eject {} to {} ", p.name, scn.stations[op.target].name);
            match (op.wait, op.tof) {
                (Timing::Hohmann, Timing::Hohmann) => s.push_str("hohmann"),
                (Timing::At(at_s), t) => {
                    let e0 = scn
                        .settings
                        .epoch
                        .unwrap_or_else(crate::engine::epoch::default_epoch);
                    let e = crate::engine::epoch::epoch_at(e0, at_s);
                    let _ = write!(s, "at {} tof {}", epoch_text(e), timing(t));
                }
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
            if let Some(at) = &op.correct_at {
                // Plain shares, so that the numbers read back are the ones written.
                let at: Vec<String> = at.iter().map(|f| format!("{f}")).collect();
                let _ = write!(s, " correct_at [{}]", at.join(", "));
            }
            if let Some(h) = &op.hop {
                if let Some(r) = h.release_rad {
                    let _ = write!(s, " release_phase {r} rad");
                }
                if let Some(r) = h.catch_rad {
                    let _ = write!(s, " catch_phase {r} rad");
                }
            }
            s.push('\n');
        }
    }
}
