//! Snapshots of runs: the JSON of a run without what changes from run to run (wall time),
//! and the comparison of two, number by number within a tolerance, every string exactly,
//! each difference named by its path (`stations.S1.final.a_km`).

use serde_json::Value;

/// How closely numbers must agree: |got - expected| <= atol + rtol |expected|.
use crate::lang::check::SnapshotTolerance;

/// One difference between a snapshot and a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// Where: `stations.S1.final.a_km`, `events[3].time_s`.
    pub path: String,
    /// What the snapshot holds.
    pub expected: String,
    /// What the run gave.
    pub got: String,
    /// For numbers: the difference and the tolerance.
    pub detail: Option<String>,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: expected {}, got {}",
            self.path, self.expected, self.got
        )?;
        if let Some(d) = &self.detail {
            write!(f, " ({d})")?;
        }
        Ok(())
    }
}

/// The snapshot of a run's JSON: every key but the wall times.
pub fn of(mut run_json: Value) -> Value {
    strip_volatile(&mut run_json);
    run_json
}

/// Removes the keys whose values differ from run to run of the same script.
fn strip_volatile(v: &mut Value) {
    match v {
        Value::Object(map) => {
            map.remove("elapsed_s");
            map.values_mut().for_each(strip_volatile);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_volatile),
        _ => {}
    }
}

/// Every difference of `got` from `expected`, keys in sorted order.
pub fn compare(expected: &Value, got: &Value, tol: SnapshotTolerance) -> Vec<Difference> {
    let mut out = Vec::new();
    walk(expected, got, tol, &mut String::new(), &mut out);
    out
}

/// A short form of a value for a message.
fn short(v: &Value) -> String {
    match v {
        Value::Object(m) => format!("an object of {} keys", m.len()),
        Value::Array(a) => format!("a list of {}", a.len()),
        other => {
            let s = other.to_string();
            if s.chars().count() > 60 {
                format!("{}...", s.chars().take(57).collect::<String>())
            } else {
                s
            }
        }
    }
}

/// The field the items of a list are named by in a path: `name`, `station` or `payload`,
/// the first that every item has, different in each; none when no field does.
fn naming_field(items: &[Value]) -> Option<&'static str> {
    ["name", "station", "payload"].into_iter().find(|f| {
        let names: Vec<&str> = items
            .iter()
            .filter_map(|i| i.get(*f).and_then(Value::as_str))
            .filter(|n| !n.is_empty() && !n.contains(['.', '[']))
            .collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        names.len() == items.len() && unique.len() == names.len()
    })
}

/// The name an item of a list goes by in a path: its naming field's value, else its index.
fn item_key(item: &Value, k: usize, field: Option<&str>) -> String {
    match field.and_then(|f| item.get(f)).and_then(Value::as_str) {
        Some(n) => format!(".{n}"),
        None => format!("[{k}]"),
    }
}

fn walk(
    e: &Value,
    g: &Value,
    tol: SnapshotTolerance,
    path: &mut String,
    out: &mut Vec<Difference>,
) {
    let here = |path: &str| {
        if path.is_empty() {
            "(the whole result)".to_string()
        } else {
            path.trim_start_matches('.').to_string()
        }
    };
    let differ = |out: &mut Vec<Difference>, path: &str, detail: Option<String>| {
        out.push(Difference {
            path: here(path),
            expected: short(e),
            got: short(g),
            detail,
        })
    };
    match (e, g) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            let allowed = tol.atol + tol.rtol * a.abs();
            let d = (b - a).abs();
            if !(d <= allowed) {
                differ(
                    out,
                    path,
                    Some(format!("difference {d:.3e}, tolerance {allowed:.3e}")),
                );
            }
        }
        (Value::Object(a), Value::Object(b)) => walk_object(a, b, tol, path, out),
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                differ(
                    out,
                    path,
                    Some(format!("{} items, now {}", a.len(), b.len())),
                );
            }
            let field = naming_field(a);
            for (k, (va, vb)) in a.iter().zip(b).enumerate() {
                let len = path.len();
                path.push_str(&item_key(va, k, field));
                walk(va, vb, tol, path, out);
                path.truncate(len);
            }
        }
        (a, b) if a == b => {}
        _ => differ(out, path, None),
    }
}

/// The keys of two objects: each in both compared, each in one only a difference.
fn walk_object(
    a: &serde_json::Map<String, Value>,
    b: &serde_json::Map<String, Value>,
    tol: SnapshotTolerance,
    path: &mut String,
    out: &mut Vec<Difference>,
) {
    let named = |p: &str| p.trim_start_matches('.').to_string();
    for (k, va) in a {
        let len = path.len();
        path.push('.');
        path.push_str(k);
        match b.get(k) {
            Some(vb) => walk(va, vb, tol, path, out),
            None => out.push(Difference {
                path: named(path),
                expected: short(va),
                got: "nothing (the key is gone)".into(),
                detail: None,
            }),
        }
        path.truncate(len);
    }
    for (k, vb) in b.iter().filter(|(k, _)| !a.contains_key(*k)) {
        out.push(Difference {
            path: named(&format!("{path}.{k}")),
            expected: "nothing (a new key)".into(),
            got: short(vb),
            detail: None,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const TOL: SnapshotTolerance = SnapshotTolerance {
        rtol: 1e-9,
        atol: 0.0,
    };

    #[test]
    fn numbers_within_the_tolerance_agree_and_others_are_named_by_path() {
        let e = json!({"stations": [{"name": "S1", "final": {"a_km": 8946.37}}], "events": [{"time_s": 10.0}]});
        let same = json!({"stations": [{"name": "S1", "final": {"a_km": 8946.37 * (1.0 + 1e-12)}}], "events": [{"time_s": 10.0}]});
        assert!(compare(&e, &same, TOL).is_empty());
        let moved = json!({"stations": [{"name": "S1", "final": {"a_km": 8946.5}}], "events": [{"time_s": 11.0}]});
        let d = compare(&e, &moved, TOL);
        // Keys in their sorted order (the order of a snapshot's file).
        let paths: Vec<&str> = d.iter().map(|x| x.path.as_str()).collect();
        assert_eq!(paths, vec!["events[0].time_s", "stations.S1.final.a_km"]);
        assert!(
            d[1].to_string().contains("expected 8946.37, got 8946.5"),
            "{}",
            d[1]
        );
    }

    #[test]
    fn strings_keys_and_lengths_must_match() {
        let e = json!({"status": "ok", "a": [1, 2], "gone": 1});
        let g = json!({"status": "failed", "a": [1], "new": 2});
        let d = compare(&e, &g, TOL);
        let text: Vec<String> = d.iter().map(|x| x.to_string()).collect();
        assert_eq!(d.len(), 4, "{text:#?}");
        assert!(
            text.iter()
                .any(|t| t.starts_with("status: expected \"ok\", got \"failed\"")),
            "{text:#?}"
        );
        assert!(text.iter().any(|t| t.contains("2 items, now 1")));
        assert!(text.iter().any(|t| t.starts_with("gone:")));
        assert!(text.iter().any(|t| t.starts_with("new:")));
    }

    #[test]
    fn a_nan_never_agrees_and_wall_times_are_not_kept() {
        let d = compare(&json!({"x": 1.0}), &json!({"x": null}), TOL);
        assert_eq!(d.len(), 1);
        let s = of(json!({"optimization": {"elapsed_s": 3.2, "seed": 1}}));
        assert_eq!(s, json!({"optimization": {"seed": 1}}));
    }
}
