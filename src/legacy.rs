//! Import of the thesis tool's fixed-format input files into an equivalent .relay script.

use std::fmt::Write;

/// The `label: value` pairs of a legacy file, in order.
fn pairs(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut label: Option<String> = None;
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with('%') || line.starts_with("---") {
            continue;
        }
        if let Some(l) = line.strip_suffix(':') {
            label = Some(l.to_lowercase());
        } else if let Some(l) = label.take() {
            out.push((l, line.to_string()));
        }
    }
    out
}

fn num(pairs: &[(String, String)], k: usize, what: &str) -> Result<f64, String> {
    let (label, value) = pairs
        .get(k)
        .ok_or_else(|| format!("the file ends before `{what}`"))?;
    if !label.contains(what) {
        return Err(format!("expected `{what}`, found `{label}`"));
    }
    if value.eq_ignore_ascii_case("nan") {
        return Ok(f64::NAN);
    }
    value
        .parse::<f64>()
        .map_err(|_| format!("`{label}`: `{value}` is not a number"))
}

struct LegacyStation {
    mass_kg: f64,
    circular: bool,
    u_deg: f64,
    argp_deg: f64,
    nu_deg: f64,
    i_deg: f64,
    raan_deg: f64,
    a_km: f64,
    e: f64,
}

fn read_stations(text: &str) -> Result<Vec<LegacyStation>, String> {
    let p = pairs(text);
    let n = num(&p, 0, "number of stations")? as usize;
    let mut out = Vec::new();
    for s in 0..n {
        let b = 1 + 9 * s;
        out.push(LegacyStation {
            mass_kg: num(&p, b, "mass of the station")?,
            circular: num(&p, b + 1, "orbit type")? == 1.0,
            u_deg: num(&p, b + 2, "argument of latitude")?,
            argp_deg: num(&p, b + 3, "argument of periapsis")?,
            nu_deg: num(&p, b + 4, "true anomaly")?,
            i_deg: num(&p, b + 5, "inclination")?,
            raan_deg: num(&p, b + 6, "ascending node")?,
            a_km: num(&p, b + 7, "semi-major axis")?,
            e: num(&p, b + 8, "eccentricity")?,
        });
    }
    Ok(out)
}

struct LegacyPayload {
    mass_kg: f64,
    at: usize,
    /// (wait, tof, target); None times are estimated.
    ops: Vec<(Option<f64>, Option<f64>, usize)>,
}

fn read_mission(text: &str) -> Result<Vec<LegacyPayload>, String> {
    let p = pairs(text);
    let first = p.first().map(|x| x.0.clone()).unwrap_or_default();
    if first.contains("number of payloads") {
        let n = num(&p, 0, "number of payloads")? as usize;
        let mut k = 1;
        let mut out = Vec::new();
        for _ in 0..n {
            let mass_kg = num(&p, k, "mass of the payload")?;
            let at = num(&p, k + 1, "initial station")? as usize;
            let nops = num(&p, k + 2, "number of operations")? as usize;
            k += 3;
            let mut ops = Vec::new();
            for _ in 0..nops {
                ops.push((
                    Some(num(&p, k, "waiting time")?),
                    Some(num(&p, k + 1, "time of flight")?),
                    num(&p, k + 2, "target station")? as usize,
                ));
                k += 3;
            }
            out.push(LegacyPayload { mass_kg, at, ops });
        }
        return Ok(out);
    }
    // Mission00 / Mission01: one payload hopping station by station.
    let mass_kg = num(&p, 0, "payload mass")?;
    let at = num(&p, 1, "initial station number")? as usize;
    let last = num(&p, 2, "final station number")? as usize;
    let mut ops = Vec::new();
    let mut k = 3;
    let mut s = at;
    while s != last {
        let next = if last > s { s + 1 } else { s - 1 };
        if p.len() > k {
            ops.push((
                Some(num(&p, k, "waiting time")?),
                Some(num(&p, k + 1, "time of flight")?),
                next,
            ));
            k += 2;
        } else {
            ops.push((None, None, next));
        }
        s = next;
    }
    Ok(vec![LegacyPayload { mass_kg, at, ops }])
}

/// Converts a stations file (and optionally a mission file) into a .relay script. The
/// thesis tool counted the payloads that start on a station in its mass; the script
/// declares each station without them.
pub fn import(stations_txt: &str, mission_txt: Option<&str>) -> Result<String, String> {
    let stations = read_stations(stations_txt).map_err(|e| format!("stations file: {e}"))?;
    let payloads = match mission_txt {
        Some(m) => read_mission(m).map_err(|e| format!("mission file: {e}"))?,
        None => vec![],
    };
    let n = stations.len();
    let mut hosted = vec![0.0; n];
    for p in &payloads {
        if p.at == 0 || p.at > n || p.ops.iter().any(|o| o.2 == 0 || o.2 > n) {
            return Err(format!("mission file: a station number is outside 1..{n}"));
        }
        hosted[p.at - 1] += p.mass_kg;
    }
    let mut out = String::from("# Imported from the thesis tool's input files.\nuse std/earth\n\n");
    for (k, s) in stations.iter().enumerate() {
        let mass = s.mass_kg - hosted[k];
        let note = if hosted[k] > 0.0 {
            format!(
                "   # {} kg in the file, less {} kg of payload on board",
                s.mass_kg, hosted[k]
            )
        } else {
            String::new()
        };
        let tilt = if s.i_deg != 0.0 {
            format!(", i: {} deg, raan: {} deg", s.i_deg, s.raan_deg)
        } else {
            String::new()
        };
        if s.circular {
            let _ = writeln!(
                out,
                "station S{} {{ a: {} km, u: {} deg{tilt}, mass: {mass} kg }}{note}",
                k + 1,
                s.a_km,
                s.u_deg
            );
        } else {
            let _ = writeln!(
                out,
                "station S{} {{ a: {} km, e: {}, argp: {} deg, nu: {} deg{tilt}, mass: {mass} kg }}{note}",
                k + 1,
                s.a_km,
                s.e,
                s.argp_deg,
                s.nu_deg
            );
        }
    }
    if !payloads.is_empty() {
        out.push('\n');
    }
    let name = |k: usize| {
        if payloads.len() == 1 {
            "P".to_string()
        } else {
            format!("P{}", k + 1)
        }
    };
    for (k, p) in payloads.iter().enumerate() {
        let _ = writeln!(
            out,
            "payload {} {{ mass: {} kg, at: S{} }}",
            name(k),
            p.mass_kg,
            p.at
        );
    }
    for (k, p) in payloads.iter().enumerate() {
        for (w, t, target) in &p.ops {
            match (w, t) {
                (Some(w), Some(t)) => {
                    let _ = writeln!(out, "eject {} to S{target} after {w} s tof {t} s", name(k));
                }
                _ => {
                    let _ = writeln!(out, "eject {} to S{target} hohmann", name(k));
                }
            }
        }
    }
    out.push_str("\nsimulate\nreport impact, stations, costs\n");
    Ok(out)
}
