//! Finite-burn restores: a thrust arc against an independent fixed-step integration of the
//! same law, the mass against the rocket equation, restores that end within their aim
//! under two-body and J2 gravity, tethers (no propellant, thrust = efficiency x power),
//! long burns split over passages, and restores that outlast their window.

use super::common;

use relay::astro::gravity::Gravity;
use relay::astro::j2::J2Field;
use relay::astro::manoeuvre::G0_M_S2;
use relay::astro::thrust::{Direction, ThrustLaw, fly};
use relay::astro::{MU_EARTH_THESIS_KM3_S2 as MU, State, Vec3, state_to_elements};
use relay::engine::maintenance::campaign::{
    BurnModel, Campaign, CampaignSpec, MaintainSpec, Trigger,
};
use relay::engine::maintenance::cycles::run_campaign;
use relay::engine::scenario::{GravityModel, Thruster};

const DAY_S: f64 = 86400.0;

fn campaign(cycles: usize, trigger: Trigger, threshold_km: Option<f64>) -> CampaignSpec {
    CampaignSpec {
        traffic: relay::engine::maintenance::campaign::CycleTraffic::Chain(common::staggered(1)),
        every_s: 4.0 * DAY_S,
        cycles,
        maintain: Some(MaintainSpec {
            stations: None,
            trigger,
            burns: BurnModel::Finite,
            threshold_km,
        }),
    }
}

fn tether(power_w: f64) -> Thruster {
    Thruster {
        isp_s: 0.0,
        thrust_n: 33.5e-6 * power_w,
        propellant_kg: None,
        electrodynamic_power_w: Some(power_w),
        duty: None,
    }
}

/// The acceleration of a point mass plus J2, written out here, km/s^2.
fn gravity(r: &Vec3, j2: Option<&J2Field>) -> Vec3 {
    let rn = r.norm();
    let mut a = -MU * r / rn.powi(3);
    if let Some(f) = j2 {
        let k = 1.5 * f.j2 * MU * f.radius_km * f.radius_km / rn.powi(5);
        let z2 = 5.0 * r.z * r.z / (rn * rn);
        a += Vec3::new(
            -k * r.x * (1.0 - z2),
            -k * r.y * (1.0 - z2),
            -k * r.z * (3.0 - z2),
        );
    }
    a
}

/// Classical Runge-Kutta 4 with a fixed step on (r, v, m): the same thrust law, integrated
/// independently of relay's integrator.
fn rk4(s: &State, m0: f64, law: &ThrustLaw, dt_s: f64, j2: Option<&J2Field>) -> (State, f64) {
    type Y = (Vec3, Vec3, f64);
    let f = |y: &Y| -> Y {
        let thrust = law.direction.sign() * law.thrust_n * 1e-3 / y.2 * y.1.normalize();
        (y.1, gravity(&y.0, j2) + thrust, -law.mdot_kg_s)
    };
    let n = (dt_s / 0.25).ceil() as usize;
    let h = dt_s / n as f64;
    let mut y: Y = (s.r_km, s.v_km_s, m0);
    let add = |y: &Y, k: &Y, c: f64| (y.0 + k.0 * c, y.1 + k.1 * c, y.2 + k.2 * c);
    for _ in 0..n {
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, h / 2.0));
        let k3 = f(&add(&y, &k2, h / 2.0));
        let k4 = f(&add(&y, &k3, h));
        y = (
            y.0 + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0),
            y.1 + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0),
            y.2 + (k1.2 + k2.2 * 2.0 + k3.2 * 2.0 + k4.2) * (h / 6.0),
        );
    }
    (
        State {
            r_km: y.0,
            v_km_s: y.1,
        },
        y.2,
    )
}

fn inclined(r_km: f64) -> State {
    let v = (MU / r_km).sqrt();
    let i = 0.5_f64;
    State {
        r_km: Vec3::new(r_km, 0.0, 0.0),
        v_km_s: Vec3::new(0.0, v * i.cos(), v * i.sin()),
    }
}

#[test]
fn val_a_thrust_arc_agrees_with_an_independent_fixed_step_integration() {
    let j2 = J2Field {
        mu_km3_s2: MU,
        j2: 1.08263e-3,
        radius_km: 6378.137,
        rtol: 1e-12,
    };
    let s = inclined(7000.0);
    for (grav, field) in [
        (Gravity::TwoBody { mu_km3_s2: MU }, None),
        (Gravity::J2(j2), Some(&j2)),
    ] {
        for direction in [Direction::Prograde, Direction::Retrograde] {
            // 20 N on 1000 kg at 300 s for an hour: 24 kg burnt, 70 m/s.
            let law = ThrustLaw {
                thrust_n: 20.0,
                mdot_kg_s: 20.0 / (G0_M_S2 * 300.0),
                direction,
            };
            let got = fly(&grav, &s, 1000.0, 0.0, 3600.0, &law).unwrap();
            let (want, m) = rk4(&s, 1000.0, &law, 3600.0, field);
            let dr = (got.state.r_km - want.r_km).norm();
            let dv = (got.state.v_km_s - want.v_km_s).norm();
            assert!(dr < 1e-5 && dv < 1e-8, "{direction:?}: {dr} km, {dv} km/s");
            assert!((got.mass_kg - m).abs() < 1e-9);
            // And the arc did something: its energy moved by tens of km^2/s^2 x 1e-2.
            let e = |x: &State| x.v_km_s.norm_squared() / 2.0 - MU / x.r_km.norm();
            assert!((e(&got.state) - e(&s)).abs() > 0.3);
        }
    }
}

#[test]
fn val_the_mass_and_speed_follow_the_rocket_equation() {
    // A short, strong burn: the speed gained along the thrust is g0 Isp ln(m0 / m1) (less
    // what gravity does in the same time, taken from the coast).
    let grav = Gravity::TwoBody { mu_km3_s2: MU };
    let s = inclined(7000.0);
    let (f_n, isp_s, t_s, m0) = (2000.0, 320.0, 20.0, 1000.0);
    let law = ThrustLaw {
        thrust_n: f_n,
        mdot_kg_s: f_n / (G0_M_S2 * isp_s),
        direction: Direction::Prograde,
    };
    let got = fly(&grav, &s, m0, 0.0, t_s, &law).unwrap();
    let m1 = m0 - f_n / (G0_M_S2 * isp_s) * t_s;
    assert!((got.mass_kg - m1).abs() < 1e-9, "{} vs {m1}", got.mass_kg);
    let coast = grav.propagate(&s, 0.0, t_s).unwrap();
    let gained = (got.state.v_km_s - coast.v_km_s).norm() * 1e3;
    let rocket = G0_M_S2 * isp_s * (m0 / m1).ln();
    assert!(
        (gained / rocket - 1.0).abs() < 1e-4,
        "{gained} vs {rocket} m/s"
    );
}

/// Every cycle's restores: finished (none paused) and within `aim_km` at the cycle's end.
fn assert_restored(c: &Campaign, aim_km: f64) {
    let sol = &c.solution;
    assert!(!sol.restore_arcs.is_empty());
    for cy in &sol.cycles {
        assert!(
            cy.paused.is_empty(),
            "cycle {}: {:?}",
            cy.cycle + 1,
            cy.paused
        );
        assert!(
            cy.end_deviation_km < aim_km,
            "cycle {}: {} km",
            cy.cycle + 1,
            cy.end_deviation_km
        );
        assert!(
            cy.max_deviation_km > 10.0 * aim_km,
            "there was a restore to make"
        );
    }
}

#[test]
fn val_finite_restores_end_within_their_aim_under_two_body_and_j2() {
    for gravity in [GravityModel::TwoBody, GravityModel::J2] {
        let mut base = common::base_case();
        base.settings.gravity = gravity;
        let c = run_campaign(&base, &campaign(3, Trigger::EveryCycle, None)).unwrap();
        assert_restored(&c, 1.0);
        // Each arc's end is its start flown by the independent integration.
        let j2 = base.settings.dynamics().j2_part();
        for a in c.solution.restore_arcs.iter().step_by(7) {
            let (want, m) = rk4(
                &a.start,
                a.mass_before_kg,
                &a.law,
                a.duration_s(),
                j2.as_ref(),
            );
            assert!((a.end.r_km - want.r_km).norm() < 1e-4, "{gravity:?}");
            assert!((a.mass_after_kg - m).abs() < 1e-7);
        }
        // Finite arcs cost more than impulses, not much more.
        let impulsive = {
            let mut spec = campaign(3, Trigger::EveryCycle, None);
            spec.maintain.as_mut().unwrap().burns = BurnModel::Impulsive;
            run_campaign(&base, &spec).unwrap()
        };
        let dv =
            |c: &Campaign| relay::engine::maintenance::campaign::maintenance_totals(&c.solution).0;
        let ratio = dv(&c) / dv(&impulsive);
        assert!((1.0..1.3).contains(&ratio), "{gravity:?}: {ratio}");
    }
}

#[test]
fn val_a_tether_burns_no_propellant_and_thrusts_for_m_dv_over_f() {
    let mut base = common::base_case();
    let power_w = 10e3;
    base.settings.thruster = tether(power_w);
    let c = run_campaign(&base, &campaign(2, Trigger::EveryCycle, Some(0.5))).unwrap();
    assert_restored(&c, 0.5);
    let sol = &c.solution;
    for a in &sol.restore_arcs {
        assert_eq!(a.mass_after_kg, a.mass_before_kg);
        assert_eq!(a.law.thrust_n, 33.5e-6 * power_w);
        assert_eq!(a.law.mdot_kg_s, 0.0);
        assert!((a.energy_kwh - power_w * a.duration_s() / 3.6e6).abs() < 1e-9);
    }
    // The thrusting time is what m dv / F gives for the impulsive restores, plus the
    // losses of arcs a third of an orbit long.
    let mut spec = campaign(2, Trigger::EveryCycle, None);
    spec.maintain.as_mut().unwrap().burns = BurnModel::Impulsive;
    let imp = run_campaign(&base, &spec).unwrap();
    let thrust_s: f64 = sol.restore_arcs.iter().map(|a| a.duration_s()).sum();
    let impulsive_s: f64 = imp.solution.burns.iter().map(|b| b.burn_time_s).sum();
    let by_hand: f64 = imp
        .solution
        .burns
        .iter()
        .map(|b| b.mass_kg * b.dv_km_s * 1e3 / (33.5e-6 * power_w))
        .sum();
    assert!((impulsive_s / by_hand - 1.0).abs() < 1e-12);
    assert!(
        (1.0..1.3).contains(&(thrust_s / impulsive_s)),
        "{thrust_s} vs {impulsive_s}"
    );
    assert_eq!(
        relay::engine::maintenance::campaign::maintenance_totals(sol).1,
        0.0
    );
}

#[test]
fn val_a_long_burn_is_split_over_successive_passages_of_its_apse() {
    let mut base = common::base_case();
    base.settings.thruster = tether(3e3);
    let c = run_campaign(&base, &campaign(1, Trigger::EveryCycle, None)).unwrap();
    let sol = &c.solution;
    let mut split = 0;
    for s in 0..base.stations.len() {
        let arcs: Vec<_> = sol.restore_arcs.iter().filter(|a| a.station == s).collect();
        for pair in arcs.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let period = {
                let el = state_to_elements(&a.end, MU).unwrap();
                el.period_s(MU)
            };
            assert!(
                a.duration_s() <= period / 3.0 * 1.0001,
                "a third of an orbit at most"
            );
            if a.burn == b.burn && !b.paused {
                // The next passage of the same apse: one orbit later, centre to centre.
                split += 1;
                let gap = (b.start_s + b.end_s) / 2.0 - (a.start_s + a.end_s) / 2.0;
                assert!((gap / period - 1.0).abs() < 0.02, "{gap} s vs {period} s");
                assert_eq!(b.passage, a.passage + 1);
            }
        }
    }
    assert!(split > 5, "long burns were split: {split}");
}

#[test]
fn val_a_restore_that_outlasts_its_window_pauses_and_is_planned_again() {
    let mut base = common::base_case();
    // 500 W: restores of days, longer than the quiet windows.
    base.settings.thruster = tether(500.0);
    let c = run_campaign(&base, &campaign(3, Trigger::EveryCycle, Some(2.0))).unwrap();
    let sol = &c.solution;
    let paused: Vec<_> = sol.restore_arcs.iter().filter(|a| a.paused).collect();
    assert!(!paused.is_empty());
    for a in &paused {
        // Cut where the next cycle begins, and the station's next restore after it.
        let next_start = (a.cycle + 1) as f64 * 4.0 * DAY_S;
        assert!(
            (a.end_s - next_start).abs() < 1e-6,
            "{} vs {next_start}",
            a.end_s
        );
        assert!(sol.cycles[a.cycle].paused.contains(&a.station));
        if a.cycle + 1 < sol.cycles.len() {
            assert!(
                sol.restore_arcs
                    .iter()
                    .any(|b| b.station == a.station && b.cycle == a.cycle + 1)
            );
        }
    }
    // No arc thrusts through a cycle's traffic: every arc lies in a quiet window.
    for a in &sol.restore_arcs {
        let cy = &sol.cycles[a.cycle];
        assert!(a.start_s >= cy.start_s && a.end_s <= cy.start_s + 4.0 * DAY_S + 1e-6);
        assert!(
            !sol.events.iter().any(|e| e.event.station == a.station
                && e.event.time_s > a.start_s
                && e.event.time_s < a.end_s),
            "an event during a thrust arc"
        );
    }
    // Every payload was still delivered, each cycle planned from the orbits as they were.
    assert_eq!(sol.cycles.iter().map(|c| c.delivered).sum::<usize>(), 6);
    assert!(sol.convergence.max_miss_km < 1e-3);
}
