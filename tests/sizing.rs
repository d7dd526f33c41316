//! `report sizing` against sums written here: each station's fastest v_rel read from the
//! run's own events, its rotation radius v^2 / (n g0), and the least tapered tether and
//! the cross-section from the material's numbers.

use crate::builder::Relay;

#[test]
fn val_sizing_follows_the_events_and_the_material() {
    let r = Relay::new()
        .args(&["run", "tests/missions/sizing.relay", "--json"])
        .run();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let g0 = 9.80665;
    let (strength, density, safety): (f64, f64, f64) = (3.0e9, 970.0, 2.0);
    let vc = (2.0 * strength / (safety * density)).sqrt();
    let rows = v["sizing"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    for row in rows {
        let name = row["station"].as_str().unwrap();
        // The fastest throw or catch at this station, from the events.
        let fastest = v["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["station"] == name)
            .map(|e| e["v_rel_km_s"].as_f64().unwrap() * 1e3)
            .fold(0.0, f64::max);
        let got = row["vrel_m_s"].as_f64().unwrap();
        assert!((got - fastest).abs() <= 1e-9 * fastest.max(1.0), "{name}");
        for (key, n) in [("radius_4g_m", 4.0), ("radius_5g_m", 5.0)] {
            let want = fastest * fastest / (n * g0);
            let r = row[key].as_f64().unwrap();
            assert!(
                (r - want).abs() <= 1e-9 * want.max(1.0),
                "{name} {key}: {r} {want}"
            );
        }
        if fastest == 0.0 {
            continue;
        }
        // Moravec, with erf from its Maclaurin series below 3 and from erfc's asymptotic
        // series above (the engine's comes from the C library).
        let vr = fastest / vc;
        let erf = if vr < 3.0 {
            let (mut term, mut sum, mut k) = (vr, vr, 0.0);
            while term.abs() > 1e-17 * sum.abs() {
                k += 1.0;
                term *= -vr * vr / k;
                sum += term / (2.0 * k + 1.0);
            }
            2.0 / std::f64::consts::PI.sqrt() * sum
        } else {
            let (mut term, mut sum) = (1.0, 1.0);
            for n in 1..8 {
                term *= -(2.0 * n as f64 - 1.0) / (2.0 * vr * vr);
                sum += term;
            }
            1.0 - (-vr * vr).exp() / (vr * std::f64::consts::PI.sqrt()) * sum
        };
        let least = 10.0 * std::f64::consts::PI.sqrt() * vr * (vr * vr).exp() * erf;
        if let Some(m) = row["least_tether_kg"].as_f64() {
            assert!((m - least).abs() <= 1e-9 * least, "{name}: {m} {least}");
        }
        let section_mm2 = safety * 2.0 * 10.0 * 4.0 * g0 / strength * 1e6;
        let s = row["cross_section_mm2"].as_f64().unwrap();
        assert!(
            (s - section_mm2).abs() <= 1e-12,
            "{name}: {s} {section_mm2}"
        );
    }
}
