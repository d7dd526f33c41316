//! Import of the thesis tool's fixed-format input files into an equivalent .relay script.

use std::fmt::Write;

use crate::astro::EARTH_RADIUS_KM;
use crate::lang::check::{MAX_A_KM, MAX_COUNT};

/// One `label:` line and the value on the next line.
struct Pair {
    label: String,
    value: String,
    line: usize,
}

/// A legacy file being read: its pairs in order and every problem found, each with the
/// file's name and line.
struct Reader<'a> {
    name: &'a str,
    pairs: Vec<Pair>,
    problems: Vec<String>,
    end_line: usize,
}

impl<'a> Reader<'a> {
    fn new(name: &'a str, text: &str) -> Self {
        let mut pairs = Vec::new();
        let mut label: Option<String> = None;
        let mut end_line = 0;
        for (k, raw) in text.lines().enumerate() {
            end_line = k + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('%') || line.starts_with("---") {
                continue;
            }
            if let Some(l) = line.strip_suffix(':') {
                label = Some(l.to_lowercase());
            } else if let Some(l) = label.take() {
                pairs.push(Pair {
                    label: l,
                    value: line.to_string(),
                    line: k + 1,
                });
            }
        }
        Self {
            name,
            pairs,
            problems: Vec::new(),
            end_line,
        }
    }

    fn problem(&mut self, line: usize, msg: String) {
        self.problems.push(format!("{}:{line}: {msg}", self.name));
    }

    /// The value of pair `k`, which must be labelled `what`; NaN is kept (some fields are
    /// not applicable), any other text that is not a number is a problem.
    fn raw(&mut self, k: usize, what: &str) -> Option<(f64, usize)> {
        let Some(p) = self.pairs.get(k) else {
            let line = self.end_line;
            self.problem(line, format!("the file ends before `{what}`"));
            return None;
        };
        let (line, label, value) = (p.line, p.label.clone(), p.value.clone());
        if !label.contains(what) {
            self.problem(line, format!("expected `{what}`, found `{label}`"));
            return None;
        }
        if value.eq_ignore_ascii_case("nan") {
            return Some((f64::NAN, line));
        }
        match value.parse::<f64>() {
            Ok(v) if v.is_finite() => Some((v, line)),
            Ok(_) => {
                self.problem(line, format!("`{label}`: `{value}` is not a finite number"));
                None
            }
            Err(_) => {
                self.problem(line, format!("`{label}`: `{value}` is not a number"));
                None
            }
        }
    }

    /// A number that must be finite and satisfy `ok` (described by `range`).
    fn num(&mut self, k: usize, what: &str, range: &str, ok: impl Fn(f64) -> bool) -> Option<f64> {
        let (v, line) = self.raw(k, what)?;
        if !ok(v) {
            let shown = if v.is_nan() {
                "NaN".to_string()
            } else {
                v.to_string()
            };
            self.problem(line, format!("`{what}` is {shown}: it must be {range}"));
            return None;
        }
        Some(v)
    }

    /// An angle in degrees: finite, or NaN where `optional`.
    fn angle(&mut self, k: usize, what: &str, optional: bool) -> Option<f64> {
        if optional {
            self.num(k, what, "an angle in degrees or NaN", |v| {
                v.is_nan() || v.is_finite()
            })
        } else {
            self.num(k, what, "an angle in degrees", f64::is_finite)
        }
    }

    /// A whole number in `lo..=hi`.
    fn count(&mut self, k: usize, what: &str, lo: usize, hi: usize) -> Option<usize> {
        let range = format!("a whole number from {lo} to {hi}");
        self.num(k, what, &range, |v| {
            v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64
        })
        .map(|v| v as usize)
    }
}

/// The most stations, payloads or operations an imported file may declare.
const MAX_IMPORTED: usize = MAX_COUNT as usize;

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
    /// Line of the mass, for problems found later.
    line: usize,
}

fn read_stations(r: &mut Reader<'_>) -> Vec<LegacyStation> {
    let Some(n) = r.count(0, "number of stations", 1, MAX_IMPORTED) else {
        return vec![];
    };
    let mut out = Vec::new();
    for s in 0..n {
        let b = 1 + 9 * s;
        if b >= r.pairs.len() {
            let line = r.end_line;
            r.problem(
                line,
                format!("the file declares {n} stations but describes {s}"),
            );
            break;
        }
        let line = r.pairs[b].line;
        let mass = r.num(b, "mass of the station", "a positive mass in kg", |v| {
            v > 0.0
        });
        let kind = r.num(b + 1, "orbit type", "0 (elliptic) or 1 (circular)", |v| {
            v == 0.0 || v == 1.0
        });
        let circular = kind == Some(1.0);
        let u = r.angle(b + 2, "argument of latitude", !circular);
        let argp = r.angle(b + 3, "argument of periapsis", circular);
        let nu = r.angle(b + 4, "true anomaly", circular);
        let i = r.angle(b + 5, "inclination", false);
        let raan = r.angle(b + 6, "ascending node", true);
        let range = format!("a semi-major axis from {EARTH_RADIUS_KM} km to {MAX_A_KM:e} km");
        let a = r.num(b + 7, "semi-major axis", &range, |v| {
            (EARTH_RADIUS_KM..=MAX_A_KM).contains(&v)
        });
        let e = r.num(b + 8, "eccentricity", "in [0, 1) for a station", |v| {
            (0.0..1.0).contains(&v)
        });
        if let (Some(a), Some(e)) = (a, e)
            && a * (1.0 - e) < EARTH_RADIUS_KM
        {
            let l = r.pairs[b + 8].line;
            r.problem(
                l,
                format!(
                    "station {}: its periapsis a (1 - e) = {:.1} km is inside the Earth",
                    s + 1,
                    a * (1.0 - e)
                ),
            );
        }
        if let (
            Some(mass_kg),
            Some(_),
            Some(u_deg),
            Some(argp_deg),
            Some(nu_deg),
            Some(i_deg),
            Some(raan_deg),
            Some(a_km),
            Some(e),
        ) = (mass, kind, u, argp, nu, i, raan, a, e)
        {
            out.push(LegacyStation {
                mass_kg,
                circular,
                u_deg,
                argp_deg,
                nu_deg,
                i_deg,
                raan_deg: if raan_deg.is_nan() { 0.0 } else { raan_deg },
                a_km,
                e,
                line,
            });
        }
    }
    out
}

struct LegacyPayload {
    mass_kg: f64,
    at: usize,
    /// (wait, tof, target); None times are estimated.
    ops: Vec<(Option<f64>, Option<f64>, usize)>,
}

fn read_mission(r: &mut Reader<'_>, n_stations: usize) -> Vec<LegacyPayload> {
    let first = r.pairs.first().map(|x| x.label.clone()).unwrap_or_default();
    let station = |r: &mut Reader<'_>, k: usize, what: &str| r.count(k, what, 1, n_stations.max(1));
    let wait = |r: &mut Reader<'_>, k: usize| {
        r.num(k, "waiting time", "a time in s, 0 or more", |v| v >= 0.0)
    };
    let tof = |r: &mut Reader<'_>, k: usize| {
        r.num(k, "time of flight", "a positive time in s", |v| v > 0.0)
    };
    let mass = |r: &mut Reader<'_>, k: usize, what: &str| {
        r.num(k, what, "a positive mass in kg", |v| v > 0.0)
    };
    if first.contains("number of payloads") {
        let Some(n) = r.count(0, "number of payloads", 0, MAX_IMPORTED) else {
            return vec![];
        };
        let mut k = 1;
        let mut out = Vec::new();
        for _ in 0..n {
            if k >= r.pairs.len() {
                let line = r.end_line;
                r.problem(
                    line,
                    format!("the file declares {n} payloads but describes {}", out.len()),
                );
                break;
            }
            let mass_kg = mass(r, k, "mass of the payload");
            let at = station(r, k + 1, "initial station");
            let Some(nops) = r.count(k + 2, "number of operations", 0, MAX_IMPORTED) else {
                break;
            };
            k += 3;
            let mut ops = Vec::new();
            for _ in 0..nops {
                let w = wait(r, k);
                let t = tof(r, k + 1);
                let target = station(r, k + 2, "target station");
                if let Some(target) = target {
                    ops.push((w, t, target));
                }
                k += 3;
            }
            if let (Some(mass_kg), Some(at)) = (mass_kg, at) {
                out.push(LegacyPayload { mass_kg, at, ops });
            }
        }
        return out;
    }
    // Mission00 / Mission01: one payload hopping station by station.
    let mass_kg = mass(r, 0, "payload mass");
    let at = station(r, 1, "initial station number");
    let last = station(r, 2, "final station number");
    let (Some(mass_kg), Some(at), Some(last)) = (mass_kg, at, last) else {
        return vec![];
    };
    let mut ops = Vec::new();
    let mut k = 3;
    let mut s = at;
    while s != last {
        let next = if last > s { s + 1 } else { s - 1 };
        if r.pairs.len() > k {
            let w = wait(r, k);
            let t = tof(r, k + 1);
            ops.push((w, t, next));
            k += 2;
        } else {
            ops.push((None, None, next));
        }
        s = next;
    }
    vec![LegacyPayload { mass_kg, at, ops }]
}

/// Converts a stations file (and optionally a mission file), each given as (name, text),
/// into a .relay script. Every value is checked with the checker's ranges, and every
/// problem is returned with its file and line. The thesis tool counted the payloads that
/// start on a station in its mass; the script declares each station without them.
pub fn import(
    stations_file: (&str, &str),
    mission_file: Option<(&str, &str)>,
) -> Result<String, Vec<String>> {
    let mut sr = Reader::new(stations_file.0, stations_file.1);
    let stations = read_stations(&mut sr);
    let mut problems = std::mem::take(&mut sr.problems);
    let payloads = match mission_file {
        Some((name, text)) => {
            let mut mr = Reader::new(name, text);
            let p = read_mission(&mut mr, stations.len());
            problems.append(&mut mr.problems);
            p
        }
        None => vec![],
    };
    let n = stations.len();
    let mut hosted = vec![0.0; n];
    let mut heaviest = vec![0.0_f64; n];
    for p in &payloads {
        if let Some(h) = hosted.get_mut(p.at - 1) {
            *h += p.mass_kg;
            heaviest[p.at - 1] = heaviest[p.at - 1].max(p.mass_kg);
        }
    }
    for (k, s) in stations.iter().enumerate() {
        let own = s.mass_kg - hosted[k];
        if hosted[k] > 0.0 && own <= heaviest[k] {
            problems.push(format!(
                "{}:{}: station {} weighs {} kg with {} kg of payloads on board, so it is not heavier than its payloads",
                stations_file.0, s.line, k + 1, s.mass_kg, hosted[k]
            ));
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut out = String::from("# Imported from the thesis tool's input files.\nuse std/earth\n\n");
    for (k, s) in stations.iter().enumerate() {
        let mass = s.mass_kg - hosted[k];
        let (u_deg, argp_deg, nu_deg) = (s.u_deg, s.argp_deg, s.nu_deg);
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
                u_deg
            );
        } else {
            let _ = writeln!(
                out,
                "station S{} {{ a: {} km, e: {}, argp: {} deg, nu: {} deg{tilt}, mass: {mass} kg }}{note}",
                k + 1,
                s.a_km,
                s.e,
                argp_deg,
                nu_deg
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
