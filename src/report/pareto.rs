//! The Pareto front of an optimization against mission time, as a table.

use super::clipped;
use crate::optimize::nsga2::FrontPoint;

/// One row per plan of the front, by mission time.
pub fn pareto(front: &[FrontPoint], objective: &str, full: bool) -> String {
    if front.is_empty() {
        return "no front: `optimize OBJECTIVE, time { ... }` searches one\n".into();
    }
    let rows: Vec<Vec<String>> = front
        .iter()
        .enumerate()
        .map(|(k, p)| {
            vec![
                (k + 1).to_string(),
                format!("{:.2}", p.mission_time_s),
                format!("{:.3}", p.mission_time_s / 3600.0),
                format!("{:.5e}", p.cost),
                format!("{:.4}", p.max_v_rel_km_s),
            ]
        })
        .collect();
    let head = format!("{objective} cost");
    let mut out = clipped(
        &[
            "point",
            "mission time [s]",
            "[h]",
            &head,
            "max v_rel [km/s]",
        ],
        rows,
        full,
    );
    out.push_str(&format!(
        "{} plans, none better than another in both {objective} and mission time\n",
        front.len()
    ));
    out
}
