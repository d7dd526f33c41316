//! Operations over time: restore costs against vis-viva by hand, the rocket equation, the
//! propellant ledger from the recorded velocities, and campaigns solved cycle by cycle
//! (against one solve of the same plan, and with maintenance over 50 cycles).

use super::common;

use relay::astro::manoeuvre::G0_M_S2;
use relay::astro::{EARTH_RADIUS_KM, MU_EARTH_THESIS_KM3_S2 as MU, state_to_elements};
use relay::engine::maintenance::campaign::{CampaignSpec, MaintainSpec, Trigger};
use relay::engine::maintenance::cycles::run_campaign;
use relay::engine::maintenance::restore::{ledger, restore};
use relay::engine::scenario::GravityModel;
use relay::engine::*;

const DAY_S: f64 = 86400.0;

fn campaign(cycles: usize, trigger: Option<Trigger>) -> CampaignSpec {
    CampaignSpec {
        traffic: relay::engine::maintenance::campaign::CycleTraffic::Chain(common::staggered(1)),
        every_s: 4.0 * DAY_S,
        cycles,
        maintain: trigger.map(|trigger| MaintainSpec {
            stations: None,
            trigger,
            burns: relay::engine::maintenance::campaign::BurnModel::Impulsive,
            threshold_km: None,
        }),
    }
}

/// Speed at r on the orbit of semi-major axis a (vis-viva).
fn vis_viva(r: f64, a: f64) -> f64 {
    (MU * (2.0 / r - 1.0 / a)).sqrt()
}

/// The cheaper of the two transfers from apses (rp, ra) to the circle of radius c:
/// first burn at rp (transfer rp..c), or at ra (transfer ra..c), by hand.
fn by_hand(rp: f64, ra: f64, c: f64) -> f64 {
    let a = (rp + ra) / 2.0;
    let via = |r1: f64| {
        let t = (r1 + c) / 2.0;
        (vis_viva(r1, t) - vis_viva(r1, a)).abs() + (vis_viva(c, c) - vis_viva(c, t)).abs()
    };
    via(rp).min(via(ra))
}

#[test]
fn val_restore_dv_is_the_cheaper_apse_to_apse_transfer_by_vis_viva() {
    let scn = estimate(&common::base_case()).unwrap();
    let sol = solve(&scn).unwrap();
    let r = restore(&scn, &sol).unwrap();
    let mut total = 0.0;
    for (s, row) in r.rows.iter().enumerate() {
        let f = &sol.stations[s].final_;
        let c = scn.stations[s].elements.a_km;
        let want = by_hand(f.rp_km, f.ra_km, c);
        let got = row.transfer.dv_km_s();
        assert!((got - want).abs() < 1e-12, "S{}: {got} vs {want}", s + 1);
        assert!(got > 1e-4, "the base case moves every station: {got}");
        total += want;
    }
    assert!((r.dv_km_s - total).abs() < 1e-12);
}

#[test]
fn val_restore_of_an_inclined_orbit_folds_the_plane_change_into_the_outer_burn() {
    // From (7000, 8000) km tilted 1 deg to the circle of 8000 km: the outer burn at 8000
    // km turns the plane; the inner one at 7000 km does not.
    let t = relay::astro::manoeuvre::cheapest_apse_transfer(
        (7000.0, 8000.0),
        (8000.0, 8000.0),
        1f64.to_radians(),
        MU,
    )
    .unwrap();
    let (v_b, v_a) = (vis_viva(8000.0, 7500.0), vis_viva(8000.0, 8000.0));
    let outer = (v_b * v_b + v_a * v_a - 2.0 * v_b * v_a * 1f64.to_radians().cos()).sqrt();
    // Burning first at 8000 km (the apoapsis) onto the circle: one burn does it all.
    assert!((t.dv_km_s() - outer).abs() < 1e-12, "{t:?} vs {outer}");
}

#[test]
fn val_propellant_and_thrusting_time_follow_the_rocket_equation() {
    let mut scn = estimate(&common::base_case()).unwrap();
    scn.stations[4].thruster = Some(relay::engine::scenario::Thruster {
        isp_s: 1600.0,
        thrust_n: 0.08,
        propellant_kg: None,
        electrodynamic_power_w: None,
        duty: None,
    });
    let sol = solve(&scn).unwrap();
    let r = restore(&scn, &sol).unwrap();
    for row in &r.rows {
        let (isp, f) = if row.station == 4 {
            (1600.0, 0.08)
        } else {
            (3000.0, 0.5)
        };
        let dv_m_s = row.transfer.dv_km_s() * 1e3;
        let m = row.mass_kg * (1.0 - (-dv_m_s / (G0_M_S2 * isp)).exp());
        assert!((row.propellant_kg - m).abs() < 1e-12, "{row:?}");
        // Mass flow F / (g0 Isp).
        let t = m / (f / (G0_M_S2 * isp));
        assert!((row.burn_time_s - t).abs() < 1e-6 * t.max(1.0), "{row:?}");
    }
    // The hosts of the two payloads end with a payload each (10 kg): 1000 kg.
    assert_eq!(r.rows[0].mass_kg, 1000.0);
    assert_eq!(r.rows[4].mass_kg, 1000.0);
}

#[test]
fn val_ledger_sums_each_payloads_velocity_changes_from_the_recorded_velocities() {
    let scn = estimate(&common::base_case()).unwrap();
    let sol = solve(&scn).unwrap();
    let r = restore(&scn, &sol).unwrap();
    let l = ledger(&scn, &sol, &r, (0.0, 0.0));
    let ve = G0_M_S2 * 300.0 / 1e3;
    let mut payload_prop = 0.0;
    for (p, row) in l.payloads.iter().enumerate() {
        let dv: f64 = sol
            .events
            .iter()
            .filter(|e| e.event.payload == p)
            .map(|e| match e.event.kind {
                EventKind::Ejection => (e.payload_v_after_km_s - e.station_before.v_km_s).norm(),
                EventKind::Attachment => (e.station_after.v_km_s - e.payload_v_before_km_s).norm(),
            })
            .sum();
        assert!((row.dv_km_s - dv).abs() < 1e-12, "{row:?} vs {dv}");
        // Eight throws and catches of about 0.5 km/s each.
        assert!(dv > 3.0 && dv < 5.0, "{dv}");
        let m = 10.0 * ((dv / ve).exp() - 1.0);
        assert!((row.propellant_kg - m).abs() < 1e-9);
        payload_prop += m;
    }
    assert!((l.payload_propellant_kg - payload_prop).abs() < 1e-9);
    assert!((l.ratio - payload_prop / r.propellant_kg).abs() < 1e-9 * l.ratio);
    assert!(l.ratio > 10.0, "the network is far cheaper: {}", l.ratio);
}

#[test]
fn val_cycle_by_cycle_agrees_with_one_solve_of_the_same_plan() {
    let base = common::base_case();
    let c = run_campaign(&base, &campaign(3, None)).unwrap();
    // The campaign's plan (payloads boarding at their cycle's start, leaving at its end)
    // solved all at once by the event-graph solver.
    let whole = solve(&c.scenario).unwrap();
    assert_eq!(whole.events.len(), c.solution.events.len());
    for (a, b) in whole.events.iter().zip(&c.solution.events) {
        assert_eq!(
            (a.event.payload, a.event.op, a.event.kind),
            (b.event.payload, b.event.op, b.event.kind)
        );
        assert!((a.event.time_s - b.event.time_s).abs() < 1e-6);
        let dv = (a.station_after.v_km_s - b.station_after.v_km_s).norm();
        assert!(dv < 1e-9, "{dv} km/s at t = {}", a.event.time_s);
    }
    let end = c.solution.mission_time_s;
    for s in 0..base.stations.len() {
        let got = c.solution.station_state_at(s, end).unwrap();
        let want = whole.station_state_at(s, end).unwrap();
        let miss = (got.r_km - want.r_km).norm();
        // Within the coupling tolerance (1 mm) of the two solves.
        assert!(miss < base.settings.tolerance_km, "S{}: {miss} km", s + 1);
    }
}

#[test]
fn val_fifty_maintained_cycles_stay_within_the_threshold_and_above_the_surface() {
    let base = common::base_case();
    let threshold_km = 5.0;
    let c = run_campaign(
        &base,
        &campaign(50, Some(Trigger::Deviation { threshold_km })),
    )
    .unwrap();
    let sol = &c.solution;
    assert_eq!(sol.cycles.len(), 50);
    assert_eq!(sol.events.len(), 50 * 16);
    for cy in &sol.cycles {
        // At the end of every cycle, from the merged trajectories, against the design.
        let t = cy.start_s + 4.0 * DAY_S;
        for s in 0..base.stations.len() {
            if cy.deferred.contains(&s) {
                continue;
            }
            let el = state_to_elements(&sol.station_state_at(s, t).unwrap(), MU).unwrap();
            let d = &base.stations[s].elements;
            let dev = (el.a_km - d.a_km)
                .abs()
                .max((el.rp_km() - d.rp_km()).abs())
                .max((el.ra_km() - d.ra_km()).abs());
            assert!(
                dev <= threshold_km,
                "cycle {}, S{}: {dev} km",
                cy.cycle + 1,
                s + 1
            );
        }
    }
    for e in &sol.events {
        if let Some(r) = e.arc_min_radius_km {
            assert!(r > EARTH_RADIUS_KM, "an arc dips to {r} km");
        }
        assert!(e.after.rp_km > EARTH_RADIUS_KM);
    }
    for b in &sol.burns {
        assert!(b.orbit_after.rp_km > EARTH_RADIUS_KM, "{b:?}");
        assert!(b.dv_km_s > 0.0 && b.propellant_kg > 0.0);
    }
    // Without maintenance the same traffic wrecks the network: compare the energy costs.
    let free = run_campaign(&base, &campaign(50, None)).unwrap();
    assert!(free.solution.costs.energy_km2_s2 > 1e-3);
    assert!(sol.costs.energy_km2_s2 < 1e-10, "{:?}", sol.costs);
}

#[test]
fn val_maintenance_under_j2_restores_the_energy() {
    let mut base = common::base_case();
    base.settings.gravity = GravityModel::J2;
    let c = run_campaign(&base, &campaign(3, Some(Trigger::EveryCycle))).unwrap();
    let free = run_campaign(&base, &campaign(3, None)).unwrap();
    for (m, f) in c.solution.cycles.iter().zip(&free.solution.cycles) {
        // The second burn restores the J2 energy of the design orbit exactly; the apses,
        // compared with the reference where it is at the station's place in its orbit,
        // come back to within a few kilometres (they were 2 to 25 km off).
        assert!(m.energy_cost_km2_s2 < 1e-9, "{m:?}");
        assert!(f.energy_cost_km2_s2 > 1e-4, "{f:?}");
        assert!(m.end_deviation_km < 5.0, "{m:?}");
    }
    for e in &c.solution.events {
        if let Some(miss) = e.miss_km {
            assert!(miss <= base.settings.tolerance_km, "{miss}");
        }
    }
}

#[test]
fn regress_overlapping_cycles_are_an_error() {
    let base = common::base_case();
    let mut spec = campaign(2, None);
    spec.every_s = DAY_S; // the base case's traffic takes 2.1 days
    match run_campaign(&base, &spec) {
        Err(EngineError::CycleOverlap { cycle: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn hostile_under_j2_a_deviation_trigger_ends_every_cycle_within_its_threshold() {
    let mut base = common::base_case();
    base.settings.gravity = GravityModel::J2;
    let spec = campaign(6, Some(Trigger::Deviation { threshold_km: 5.0 }));
    let c = run_campaign(&base, &spec).unwrap();
    for m in &c.solution.cycles {
        assert!(
            m.end_deviation_km <= 5.0 || !m.off_threshold.is_empty(),
            "{m:?}"
        );
        assert!(m.end_deviation_km <= 5.0, "{m:?}");
    }
}

#[test]
fn hostile_campaign_masses_follow_the_propellant_and_a_tank_runs_dry() {
    let base = common::base_case();
    let spec = campaign(4, Some(Trigger::EveryCycle));
    let c = run_campaign(&base, &spec).unwrap();
    // Each burn's station mass is the one before less the propellant burnt since.
    for s in 0..base.stations.len() {
        let burns: Vec<_> = c.solution.burns.iter().filter(|b| b.station == s).collect();
        for w in burns.windows(2) {
            if w[0].cycle == w[1].cycle {
                let want = w[0].mass_kg - w[0].propellant_kg;
                assert!(
                    (w[1].mass_kg - want).abs() < 1e-9,
                    "{:?} then {:?}",
                    w[0],
                    w[1]
                );
            } else {
                assert!(w[1].mass_kg < w[0].mass_kg, "{:?} then {:?}", w[0], w[1]);
            }
        }
    }
    // A tank smaller than the restores need: an error naming the station, not a warning.
    let mut small = base.clone();
    small.settings.thruster.propellant_kg = Some(1.0);
    let e = run_campaign(&small, &spec).unwrap_err().to_string();
    assert!(e.contains("runs dry"), "{e}");
    // A thruster too weak for a cycle: an error.
    let mut weak = base.clone();
    weak.settings.thruster.thrust_n = 1e-6;
    let e = run_campaign(&weak, &spec).unwrap_err().to_string();
    assert!(e.contains("longer than its quiet window"), "{e}");
}
