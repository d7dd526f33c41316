//! The coupled-mission engine against the thesis's reference values (within the rounding
//! of its tables: a 0.3 km, e 3e-4, v_rel 3e-3 km/s, costs 5 %) and conservation laws.

use super::common;
use common::*;
use relay::astro::{self, MU_EARTH_THESIS_KM3_S2 as MU};
use relay::engine::*;

fn within(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, thesis {want}, tolerance {tol}"
    );
}

#[test]
fn val_appendix_mission_matches_thesis_figure_3() {
    // Thesis appendix, figure .3 (station impact report).
    let sol = solve(&appendix()).unwrap();
    assert_eq!(sol.events.len(), 4);
    let a = [27011.75, 35576.56, 35460.77, 44818.40];
    let v_rel = [3.1120, 2.4825, 1.8909, 2.0509];
    let e = [0.009462, 0.009547, 0.011407, 0.006841];
    for (k, ev) in sol.events.iter().enumerate() {
        within(
            ev.after.a_km,
            a[k],
            0.3,
            &format!("a after event {}", k + 1),
        );
        within(
            ev.v_rel_km_s,
            v_rel[k],
            3e-3,
            &format!("v_rel of event {}", k + 1),
        );
        within(ev.after.e, e[k], 3e-4, &format!("e after event {}", k + 1));
    }
    assert_eq!(sol.convergence.iterations, 1);
    assert!(
        sol.convergence.max_miss_km < 1e-6,
        "miss {}",
        sol.convergence.max_miss_km
    );
    within(sol.mission_time_s, 11000.0, 0.0, "mission time");
}

#[test]
fn val_section_5_3_mission_converges_with_short_arcs() {
    // Thesis 5.3: figures 5.11 and 5.12 (events 1 and 4) and the converged positions of
    // the code log (figure 5.6), which carry the thesis's integration error (its own two
    // printouts of event 4 differ by 4 km, and its event 1 sits 9 km from the analytic
    // circular position), hence 50 km there; the analytic position is checked exactly.
    let sol = solve(&section_5_3()).unwrap();
    assert_eq!(sol.events.len(), 10);
    let ev1 = &sol.events[0];
    assert_eq!(
        (
            ev1.event.kind,
            ev1.event.payload,
            ev1.event.station,
            ev1.event.time_s
        ),
        (EventKind::Ejection, 1, 1, 1800.0)
    );
    let (a2, u2) = (17913.0_f64, 45f64.to_radians());
    let th = u2 + (MU / a2.powi(3)).sqrt() * 1800.0;
    let exact = relay::astro::Vec3::new(a2 * th.cos(), a2 * th.sin(), 0.0);
    assert!((ev1.station_before.r_km - exact).norm() < 1e-8 * a2);
    within(ev1.after.a_km, 17883.58, 0.3, "a after event 1");
    within(ev1.after.e, 0.003174, 3e-4, "e after event 1");
    let ev4 = &sol.events[3];
    assert_eq!(
        (
            ev4.event.kind,
            ev4.event.payload,
            ev4.event.station,
            ev4.event.time_s
        ),
        (EventKind::Attachment, 1, 2, 23800.0)
    );
    within(ev4.after.a_km, 26807.73, 0.3, "a after event 4");
    within(ev4.after.e, 0.003499, 3e-4, "e after event 4");
    let log = [
        (23800.0, 2, [-13257.050571, -23371.363634]),
        (22500.0, 1, [16196.922053, 7703.766489]),
        (43000.0, 2, [20995.205491, 17150.637128]),
        (47500.0, 3, [17010.070060, -31530.299711]),
        (76300.0, 2, [20677.264946, -16298.473762]),
    ];
    for (t, s, r) in log {
        let ev = sol
            .events
            .iter()
            .find(|e| e.event.time_s == t && e.event.kind == EventKind::Attachment)
            .unwrap();
        assert_eq!(ev.event.station, s);
        let d = ((ev.station_before.r_km.x - r[0]).powi(2)
            + (ev.station_before.r_km.y - r[1]).powi(2))
        .sqrt();
        assert!(d < 50.0, "attachment at t={t}: {d} km from the thesis log");
    }
    assert!(
        sol.convergence.max_miss_km < 1e-6,
        "miss {}",
        sol.convergence.max_miss_km
    );
}

#[test]
fn val_section_6_4_base_case() {
    // Thesis 6.4: Table 7 (v_rel 0.43-0.54 km/s), station tables, costs.
    let sol = simulate(&base_case()).unwrap();
    assert_eq!(sol.events.len(), 16);
    for ev in &sol.events {
        assert!(
            ev.v_rel_km_s > 0.42 && ev.v_rel_km_s < 0.55,
            "v_rel {}",
            ev.v_rel_km_s
        );
    }
    let final_a = [8946.37, 12238.94, 17718.43, 27829.61, 49657.04];
    for (s, want) in final_a.iter().enumerate() {
        within(
            sol.stations[s].final_.a_km,
            *want,
            0.3,
            &format!("final a of S{}", s + 1),
        );
    }
    let c = sol.costs;
    within(c.energy_km2_s2, 7.2202e-4, 0.05 * 7.2202e-4, "energy cost");
    within(c.eccentricity, 0.01114, 0.05 * 0.01114, "eccentricity cost");
    within(c.apsis_km, 536.85, 0.05 * 536.85, "apsis cost");
    assert!(sol.convergence.max_miss_km < 1e-3);
}

#[test]
fn val_four_payload_missions_thesis_table_17() {
    // Thesis 6.4 (end) and Table 17: staggered 0.00406 km^2/s^2, 0.01413, 443.48 km and
    // 339204 s; simultaneous 0.00438, 0.02178, 874.20 km and 249206 s. The costs match
    // to 1.5 %; the simultaneous mission time to 6 s; the staggered one comes out 180 s
    // (0.05 %) shorter than the thesis prints, with the same schedule otherwise (its
    // costs agree to 4 digits), hence the wider bound there.
    let cases = [
        (
            TrafficMode::Staggered,
            339204.0,
            200.0,
            [0.00406, 0.01413, 443.48],
        ),
        (
            TrafficMode::Simultaneous,
            249206.0,
            10.0,
            [0.00438, 0.02178, 874.20],
        ),
    ];
    for (mode, time_s, time_tol, costs) in cases {
        let sol = simulate(&base_network(2, mode, 10.0)).unwrap();
        within(
            sol.mission_time_s,
            time_s,
            time_tol,
            &format!("{mode:?} mission time"),
        );
        let c = sol.costs;
        within(
            c.energy_km2_s2,
            costs[0],
            0.05 * costs[0],
            &format!("{mode:?} energy cost"),
        );
        within(
            c.eccentricity,
            costs[1],
            0.05 * costs[1],
            &format!("{mode:?} eccentricity cost"),
        );
        within(
            c.apsis_km,
            costs[2],
            0.05 * costs[2],
            &format!("{mode:?} apsis cost"),
        );
        assert_eq!(sol.events.len(), 32);
        assert!(
            sol.convergence.max_miss_km < 1e-6,
            "{mode:?} miss {}",
            sol.convergence.max_miss_km
        );
    }
}

#[test]
fn val_estimator_mission_3_to_5() {
    // Thesis 4.2: Hohmann tofs of Table 2, and waits that put the arrival 180 deg from the
    // departure. The first hop meets an unperturbed station, so its Lambert arc must be an
    // exact half-ellipse; the second leaves a station perturbed by the first catch.
    let mut scn = appendix();
    scn.payloads[0].ops = vec![
        Operation::new(3, Timing::Hohmann, Timing::Hohmann),
        Operation::new(4, Timing::Hohmann, Timing::Hohmann),
    ];
    let est = estimate(&scn).unwrap();
    let ops = &est.payloads[0].ops;
    within(
        ops[0].tof.seconds().unwrap(),
        27618.0,
        1.0,
        "first tof (Table 2)",
    );
    within(
        ops[1].tof.seconds().unwrap(),
        40263.0,
        1.0,
        "second tof (Table 2)",
    );
    let synodic = |a1: f64, a2: f64| {
        let n = |a: f64| (MU / (a * a * a)).sqrt();
        std::f64::consts::TAU / (n(a1) - n(a2)).abs()
    };
    assert!(ops[0].wait.seconds().unwrap() < synodic(26869.5, 35826.0));
    assert!(ops[1].wait.seconds().unwrap() < synodic(35826.0, 44782.5));
    let sol = solve(&est).unwrap();
    let pi = std::f64::consts::PI;
    let angles: Vec<f64> = sol
        .events
        .iter()
        .filter_map(|e| e.transfer_angle_rad)
        .collect();
    assert!((angles[0] - pi).abs() < 1e-9, "first arc {}", angles[0]);
    assert!((angles[1] - pi).abs() < 3e-2, "second arc {}", angles[1]);
    // A Hohmann departure costs what thesis eq. 16 says (10 kg barely moves the station).
    let dv = sol.events[0].delta_v_km_s.unwrap();
    within(
        dv,
        relay::astro::hohmann_departure_dv_km_s(26869.5, 35826.0, MU),
        2e-3,
        "departure dv",
    );
}

/// Two payloads crossing between S1 and S2 at overlapping times: each ejection's target
/// depends on the other's recoil.
fn crossing() -> Scenario {
    let mut scn = appendix();
    scn.stations = network(
        &EQUISPACED_KM,
        &U_DEG,
        &[990.0, 900.0, 1000.0, 1000.0, 1000.0],
    );
    scn.payloads = vec![
        PayloadSpec {
            name: "A".into(),
            mass_kg: 10.0,
            at: 0,
            ops: vec![op(1, 100.0, 20000.0)],
            board_s: 0.0,
            leave_s: None,
            ballistic_m2_kg: None,
            orbit: None,
        },
        PayloadSpec {
            name: "B".into(),
            mass_kg: 100.0,
            at: 1,
            ops: vec![op(0, 1000.0, 20000.0), op(2, 500.0, 15000.0)],
            board_s: 0.0,
            leave_s: None,
            ballistic_m2_kg: None,
            orbit: None,
        },
    ];
    scn
}

#[test]
fn val_cyclic_mission_converges_and_meets_its_stations() {
    let scn = crossing();
    let g = build_graph(&scn).unwrap();
    assert_eq!(g.cyclic_components(), 1);
    let sol = solve(&scn).unwrap();
    assert!(sol.convergence.iterations > 1);
    assert!(sol.convergence.max_residual_km <= scn.settings.tolerance_km);
    // Independent check of each arrival: propagate the payload's departure state with the
    // Kepler propagator and compare with where the station is.
    let mut checked = 0;
    for ev in sol
        .events
        .iter()
        .filter(|e| e.event.kind == EventKind::Ejection)
    {
        let arr = sol
            .events
            .iter()
            .find(|a| {
                a.event.kind == EventKind::Attachment
                    && a.event.payload == ev.event.payload
                    && a.event.op == ev.event.op
            })
            .unwrap();
        let dep = relay::astro::State {
            r_km: ev.station_before.r_km,
            v_km_s: ev.payload_v_after_km_s,
        };
        let end = astro::propagate(&dep, arr.event.time_s - ev.event.time_s, MU).unwrap();
        let miss = (end.r_km - arr.station_before.r_km).norm();
        assert!(
            miss < 1e-6,
            "payload {} misses its station by {miss} km",
            ev.event.payload
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
    // The trajectory record agrees with every event's state.
    for ev in &sol.events {
        let st = sol
            .station_state_at(ev.event.station, ev.event.time_s - 1.0)
            .unwrap();
        let st = astro::propagate(&st, 1.0, MU).unwrap();
        assert!(
            (st.r_km - ev.station_before.r_km).norm() < 1e-8,
            "t={}",
            ev.event.time_s
        );
    }
    // The residuals fall pass after pass.
    let h = &sol.convergence.residual_history_km;
    assert!(h.windows(2).all(|w| w[1] < w[0]), "{h:?}");
}

#[test]
fn val_acyclic_missions_solve_in_one_pass() {
    for scn in [appendix(), section_5_3()] {
        let g = build_graph(&scn).unwrap();
        assert_eq!(g.cyclic_components(), 0);
        let sol = solve(&scn).unwrap();
        assert_eq!(sol.convergence.iterations, 1);
        assert!(sol.convergence.residual_history_km.is_empty());
    }
}

fn all_scenarios() -> Vec<Scenario> {
    vec![
        appendix(),
        section_5_3(),
        estimate(&base_case()).unwrap(),
        estimate(&base_network(2, TrafficMode::Simultaneous, 10.0)).unwrap(),
        crossing(),
    ]
}

#[test]
fn val_linear_momentum_conserved_through_every_event() {
    for scn in all_scenarios() {
        let sol = solve(&scn).unwrap();
        for ev in &sol.events {
            let mp = ev.payload_mass_kg;
            let (before, after) = match ev.event.kind {
                EventKind::Ejection => (
                    ev.station_before.v_km_s * ev.event.station_mass_before_kg,
                    ev.station_after.v_km_s * ev.event.station_mass_after_kg
                        + ev.payload_v_after_km_s * mp,
                ),
                EventKind::Attachment => (
                    ev.station_before.v_km_s * ev.event.station_mass_before_kg
                        + ev.payload_v_before_km_s * mp,
                    ev.station_after.v_km_s * ev.event.station_mass_after_kg,
                ),
            };
            assert!(
                (after - before).norm() <= 1e-12 * before.norm(),
                "{:e}",
                (after - before).norm() / before.norm()
            );
            // Mass is conserved too.
            let m_in = ev.event.station_mass_before_kg
                + if ev.event.kind == EventKind::Attachment {
                    mp
                } else {
                    0.0
                };
            let m_out = ev.event.station_mass_after_kg
                + if ev.event.kind == EventKind::Ejection {
                    mp
                } else {
                    0.0
                };
            assert_eq!(m_in, m_out);
        }
    }
}

#[test]
fn val_stations_keep_energy_and_angular_momentum_between_events() {
    for scn in all_scenarios() {
        let sol = solve(&scn).unwrap();
        for s in 0..scn.stations.len() {
            let evs: Vec<_> = sol.events.iter().filter(|e| e.event.station == s).collect();
            for w in evs.windows(2) {
                let (a, b) = (&w[0].station_after, &w[1].station_before);
                let ea = astro::kepler::specific_energy_km2_s2(a, MU);
                let eb = astro::kepler::specific_energy_km2_s2(b, MU);
                assert!((ea - eb).abs() <= 1e-12 * ea.abs());
                let ha = a.r_km.cross(&a.v_km_s);
                let hb = b.r_km.cross(&b.v_km_s);
                assert!((ha - hb).norm() <= 1e-12 * ha.norm());
            }
        }
    }
}

#[test]
fn regress_engine_errors_are_typed() {
    let mut scn = appendix();
    scn.payloads[0].ops[1].from = Some(0);
    assert!(matches!(
        solve(&scn),
        Err(EngineError::NotOnStation { op: 2, .. })
    ));
    let mut scn = appendix();
    scn.payloads[0].ops[1].target = 3;
    assert!(matches!(
        solve(&scn),
        Err(EngineError::TargetIsOrigin { op: 2, .. })
    ));
    let mut scn = appendix();
    scn.payloads[0].ops[0].tof = Timing::Seconds(0.0);
    assert!(matches!(
        solve(&scn),
        Err(EngineError::NonPositiveTof { op: 1, .. })
    ));
    let mut scn = appendix();
    scn.payloads[0].ops[0].wait = Timing::Seconds(-1.0);
    assert!(matches!(
        solve(&scn),
        Err(EngineError::NegativeWait { op: 1, .. })
    ));
    let mut scn = appendix();
    scn.payloads[0].ops[0].revs = 4;
    let err = solve(&scn).unwrap_err();
    assert!(
        matches!(
            err,
            EngineError::Transfer {
                op: 1,
                source: relay::astro::AstroError::NoSolutionForRevolutions { .. },
                ..
            }
        ),
        "{err}"
    );
    let mut scn = crossing();
    scn.settings.max_iterations = 2;
    scn.settings.tolerance_km = 1e-12;
    match solve(&scn) {
        Err(EngineError::NoConvergence {
            events,
            iterations: 2,
            ..
        }) => {
            assert!(
                events.iter().any(|e| e.contains("A leaves S1")),
                "{events:?}"
            );
            assert!(
                events.iter().any(|e| e.contains("B leaves S2")),
                "{events:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut scn = appendix();
    scn.settings.mu_km3_s2 = -1.0;
    assert!(matches!(solve(&scn), Err(EngineError::Settings(_))));
}
