//! The thesis's scenarios built directly as engine input (shared by tests and benches).
#![allow(dead_code)]

use relay::astro::Elements;
use relay::engine::*;

pub fn network(radii_km: &[f64], u_deg: &[f64], masses_kg: &[f64]) -> Vec<StationSpec> {
    radii_km
        .iter()
        .enumerate()
        .map(|(k, &a)| StationSpec {
            name: format!("S{}", k + 1),
            mass_kg: masses_kg[k],
            elements: Elements::circular(a, u_deg[k].to_radians(), 0.0, 0.0),
            thruster: None,
            ballistic_m2_kg: None,
            tether: None,
        })
        .collect()
}

pub const EQUISPACED_KM: [f64; 5] = [8946.5, 17913.0, 26869.5, 35826.0, 44782.5];
pub const EQUAL_DV_KM: [f64; 5] = [8946.5, 12239.0, 17719.0, 27828.0, 49653.0];
pub const U_DEG: [f64; 5] = [45.0, 45.0, 45.0, 45.0, 60.0];

/// The base case's traffic: `per_end` payloads of 10 kg up S1 -> S5 and as many down,
/// staggered.
pub fn staggered(per_end: usize) -> TrafficSpec {
    TrafficSpec {
        mode: TrafficMode::Staggered,
        raise: per_end,
        descend: per_end,
        mass_kg: 10.0,
        from: 0,
        to: 4,
        raise_prefix: "U".into(),
        descend_prefix: "D".into(),
        via: None,
        vrel_km_s: None,
    }
}

pub fn op(target: usize, wait_s: f64, tof_s: f64) -> Operation {
    Operation::new(target, Timing::Seconds(wait_s), Timing::Seconds(tof_s))
}

/// Thesis appendix ("trivial single payload case"), 3 -> 4 -> 5.
pub fn appendix() -> Scenario {
    Scenario {
        settings: Settings::default(),
        stations: network(
            &EQUISPACED_KM,
            &U_DEG,
            &[1000.0, 1000.0, 990.0, 1000.0, 1000.0],
        ),
        payloads: vec![PayloadSpec {
            name: "P".into(),
            mass_kg: 10.0,
            at: 2,
            ops: vec![op(3, 1000.0, 3500.0), op(4, 2000.0, 4500.0)],
            board_s: 0.0,
            leave_s: None,
            ballistic_m2_kg: None,
            orbit: None,
        }],
        dispersion: None,
    }
}

/// Thesis section 5.3: two payloads, arbitrary times, short arcs.
pub fn section_5_3() -> Scenario {
    Scenario {
        settings: Settings {
            arc: ArcRule::Short,
            ..Settings::default()
        },
        stations: network(
            &EQUISPACED_KM,
            &U_DEG,
            &[990.0, 990.0, 1000.0, 1000.0, 1000.0],
        ),
        payloads: vec![
            PayloadSpec {
                name: "A".into(),
                mass_kg: 10.0,
                at: 0,
                ops: vec![op(1, 2500.0, 20000.0), op(2, 3500.0, 17000.0)],
                board_s: 0.0,
                leave_s: None,
                ballistic_m2_kg: None,
                orbit: None,
            },
            PayloadSpec {
                name: "B".into(),
                mass_kg: 10.0,
                at: 1,
                ops: vec![
                    op(2, 1800.0, 22000.0),
                    op(3, 2700.0, 21000.0),
                    op(2, 3800.0, 25000.0),
                ],
                board_s: 0.0,
                leave_s: None,
                ballistic_m2_kg: None,
                orbit: None,
            },
        ],
        dispersion: None,
    }
}

/// The equal-delta-v network of thesis section 6.4 with `per_end` payloads hosted at each end.
pub fn base_network(per_end: usize, mode: TrafficMode, payload_kg: f64) -> Scenario {
    let host = 1000.0 - per_end as f64 * payload_kg;
    let mut scn = Scenario {
        settings: Settings::default(),
        stations: network(&EQUAL_DV_KM, &U_DEG, &[host, 1000.0, 1000.0, 1000.0, host]),
        payloads: vec![],
        dispersion: None,
    };
    let spec = TrafficSpec {
        mode,
        raise: per_end,
        descend: per_end,
        mass_kg: payload_kg,
        from: 0,
        to: 4,
        raise_prefix: "U".into(),
        descend_prefix: "D".into(),
        via: None,
        vrel_km_s: None,
    };
    scn.payloads = generate_traffic(&scn, &spec).unwrap();
    scn
}

/// Thesis section 6.4 estimated base case: one payload up, one down, staggered.
pub fn base_case() -> Scenario {
    base_network(1, TrafficMode::Staggered, 10.0)
}
