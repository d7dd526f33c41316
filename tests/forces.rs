//! The force models beyond J2: each term against its closed form, the secular rates of J3
//! and of drag against first-order theory, a station's ballistic coefficient with what it
//! carries, and the LEO example's catches under the full model.

use relay::astro::force::ForceModel;
use relay::astro::force::atmosphere::Atmosphere;
use relay::astro::force::ephemeris::{Body, position_km};
use relay::astro::force::zonal::{EARTH_ZONALS, MAX_DEGREE, scaled};
use relay::astro::gravity::Gravity;
use relay::astro::{Elements, State, Vec3, elements_to_state, state_to_elements};

const MU: f64 = 398_600.441_8;
const R: f64 = 6378.137;
/// 2031-03-20T12:00:00 TT.
const EPOCH_TT_S: f64 = 11_401.0 * 86_400.0;

fn model(degree: usize, zonal: [f64; MAX_DEGREE + 1]) -> ForceModel {
    ForceModel {
        mu_km3_s2: MU,
        radius_km: R,
        zonal,
        degree,
        drag: None,
        ballistic_m2_kg: 0.0,
        moon: false,
        sun: false,
        epoch_tt_s: EPOCH_TT_S,
        rtol: 1e-12,
    }
}

fn accel(m: &ForceModel, r: Vec3, v: Vec3, t_s: f64) -> Vec3 {
    let c = scaled(m.mu_km3_s2, m.radius_km, &m.zonal);
    let eph = relay::astro::force::ephemeris::Readers::default();
    let a = m.acceleration(&c, &[r.x, r.y, r.z], &[v.x, v.y, v.z], t_s, &eph);
    Vec3::new(a[0], a[1], a[2])
}

fn state(a_km: f64, e: f64, i_deg: f64, argp_deg: f64) -> State {
    let el = Elements {
        a_km,
        e,
        i_rad: i_deg.to_radians(),
        raan_rad: 0.3,
        argp_rad: argp_deg.to_radians(),
        nu_rad: 0.0,
    };
    elements_to_state(&el, MU).unwrap()
}

#[test]
fn val_drag_and_third_bodies_are_their_closed_forms() {
    let r = Vec3::new(5000.0, -3000.0, 3500.0);
    let v = Vec3::new(4.0, 5.5, -2.0);
    // Without the central body (mu = 0), the model is the term alone.
    let base = ForceModel {
        mu_km3_s2: 0.0,
        ..model(0, EARTH_ZONALS)
    };
    // Drag: -1/2 rho B |v_r| v_r, v_r = v - w x r, in the layer rho0 exp(-(h - h0)/H).
    let layer = Atmosphere::Layer {
        rho0_kg_m3: 3.725e-12,
        h0_km: 400.0,
        scale_km: 58.515,
    };
    let dragged = ForceModel {
        drag: Some(layer),
        ballistic_m2_kg: 0.022,
        ..base
    };
    let h = r.norm() - R;
    let rho = 3.725e-12 * (-(h - 400.0) / 58.515_f64).exp();
    let vr = v - Vec3::new(0.0, 0.0, 7.292115e-5).cross(&r);
    let want = -0.5 * rho * 0.022 * 1e3 * vr.norm() * vr;
    let got = accel(&dragged, r, v, 0.0);
    assert!(
        (got - want).norm() <= 1e-12 * want.norm(),
        "{got} vs {want}"
    );
    // The Moon and Sun: mu_b ((r_b - r)/|r_b - r|^3 - r_b/|r_b|^3).
    for (body, mu_b, moon) in [
        (Body::Moon, 4902.800066, true),
        (Body::Sun, 1.32712440018e11, false),
    ] {
        let pulled = ForceModel {
            moon,
            sun: !moon,
            ..base
        };
        let t = 12_345.0;
        let b = position_km(body, EPOCH_TT_S + t);
        let d = b - r;
        let want = mu_b * (d / d.norm().powi(3) - b / b.norm().powi(3));
        let got = accel(&pulled, r, v, t);
        // The Sun's two terms differ by 1e-4 of their size: rounding is 1e-12 of it.
        assert!(
            (got - want).norm() <= 1e-10 * want.norm(),
            "{body:?}: {got} vs {want}"
        );
    }
}

/// The mean of the osculating eccentricity over one orbit from `s` at `t0_s`.
fn mean_e(g: &Gravity, s: &State, t0_s: f64) -> (f64, State) {
    let el = state_to_elements(s, MU).unwrap();
    let period = el.period_s(MU);
    let n = 64;
    let mut sum = 0.0;
    let mut now = *s;
    for k in 0..n {
        sum += state_to_elements(&now, MU).unwrap().e;
        now = g
            .propagate(&now, t0_s + k as f64 * period / n as f64, period / n as f64)
            .unwrap();
    }
    (sum / n as f64, now)
}

#[test]
fn val_j3_changes_the_eccentricity_at_its_first_order_rate() {
    // J3 alone (J2 = 0, so the periapsis stays put): de/dt = -3/2 n J3 (R/p)^3 sin i
    // (1 - 5/4 sin^2 i) (1 - e^2) cos(argp).
    let mut only = [0.0; MAX_DEGREE + 1];
    only[3] = EARTH_ZONALS[3];
    let g = Gravity::Model(model(3, only));
    let (a, e, i, argp) = (7000.0_f64, 0.01_f64, 45.0_f64, 30.0_f64);
    let s0 = state(a, e, i, argp);
    let days = 10.0;
    let (e0, _) = mean_e(&g, &s0, 0.0);
    let later = g.propagate(&s0, 0.0, days * 86_400.0).unwrap();
    let (e1, _) = mean_e(&g, &later, days * 86_400.0);
    let n = (MU / a.powi(3)).sqrt();
    let p = a * (1.0 - e * e);
    let si = i.to_radians().sin();
    let rate = -1.5
        * n
        * EARTH_ZONALS[3]
        * (R / p).powi(3)
        * si
        * (1.0 - 1.25 * si * si)
        * (1.0 - e * e)
        * argp.to_radians().cos();
    let want = rate * days * 86_400.0;
    let got = e1 - e0;
    assert!(
        (got - want).abs() <= 0.03 * want.abs(),
        "de = {got:e}, theory {want:e}"
    );
}

#[test]
fn val_drag_lowers_a_circular_orbit_at_its_first_order_rate() {
    // A point mass, an atmosphere of constant density turning with the Earth, an
    // equatorial circular orbit: da/dt = -rho B a^2 v (v - w a)^2 / mu.
    let rho = 3.725e-12;
    let b = 0.022;
    let g = Gravity::Model(ForceModel {
        drag: Some(Atmosphere::Layer {
            rho0_kg_m3: rho,
            h0_km: 400.0,
            scale_km: 1e12,
        }),
        ballistic_m2_kg: b,
        ..model(0, EARTH_ZONALS)
    });
    let a = R + 400.0;
    let s0 = state(a, 0.0, 0.0, 0.0);
    let day = 86_400.0;
    let s1 = g.propagate(&s0, 0.0, day).unwrap();
    let a1 = state_to_elements(&s1, MU).unwrap().a_km;
    let v = (MU / a).sqrt();
    let w = 7.292115e-5;
    let rate = -rho * b * 1e3 * a * a * v * (v - w * a).powi(2) / MU;
    let want = rate * day;
    assert!(
        ((a1 - a) - want).abs() <= 0.01 * want.abs(),
        "da = {} km, theory {want} km",
        a1 - a
    );
}

#[test]
fn val_a_station_flies_with_its_own_and_its_payloads_drag_over_their_mass() {
    // S1 (1000 kg, 0.01 m^2/kg) carries A (10 kg, 0.05 m^2/kg) until it throws it: Cd A of
    // 10 + 0.5 m^2 over 1010 kg, then its own 0.01 m^2/kg.
    let text = "set gravity zonal 4\nset drag exponential\n\
        station S1 { a: 6778.137 km, i: 51.6 deg, mass: 1000 kg, ballistic: 0.01 m^2/kg }\n\
        station S2 { a: 6978.137 km, i: 51.6 deg, u: 5.09 deg, mass: 1000 kg, ballistic: 0.01 m^2/kg }\n\
        payload A { mass: 10 kg, at: S1, ballistic: 0.05 m^2/kg }\n\
        eject A to S2 after 4500 s tof 2750 s\n";
    let (prog, _) = relay::lang::check::check_text("t.relay", text, None).unwrap();
    let sol = relay::engine::solve(&prog.scenario).unwrap();
    let carried = (0.01 * 1000.0 + 0.05 * 10.0) / 1010.0;
    let s1 = &sol.station_segments[0];
    assert!((s1[0].ballistic_m2_kg - carried).abs() < 1e-15);
    assert!((s1[1].ballistic_m2_kg - 0.01).abs() < 1e-15);
    assert!((sol.payload_arcs[0][0].ballistic_m2_kg - 0.05).abs() < 1e-15);
    // The catcher with A aboard: its own and A's.
    let s2 = &sol.station_segments[1];
    assert!((s2[1].ballistic_m2_kg - carried).abs() < 1e-15);
    // The station's state at the throw is its propagation with the carried coefficient,
    // which differs from its own alone by drag's difference.
    let g = sol.gravity;
    let throw = &sol.events[0];
    let with = g
        .with_ballistic(carried)
        .propagate(&s1[0].start, 0.0, throw.event.time_s)
        .unwrap();
    let alone = g
        .with_ballistic(0.01)
        .propagate(&s1[0].start, 0.0, throw.event.time_s)
        .unwrap();
    assert!((with.r_km - throw.station_before.r_km).norm() < 1e-9);
    assert!((alone.r_km - throw.station_before.r_km).norm() > 1e-4);
    // And the catch is made within the tolerance under the full model.
    assert!(sol.convergence.max_miss_km < 1e-6);
}

#[test]
fn val_the_leo_example_catches_within_the_tolerance_under_the_full_model() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = root.join("examples/leo_drag.relay");
    let text = std::fs::read_to_string(&p).unwrap();
    let (prog, _) = relay::lang::check::check_text("leo_drag.relay", &text, Some(&p)).unwrap();
    let g = prog.scenario.settings.dynamics();
    let m = g.model().expect("a force model");
    assert!(m.drag.is_some() && m.moon && m.sun && m.degree == 6);
    let sol = relay::engine::solve(&prog.scenario).unwrap();
    assert!(
        sol.convergence.max_miss_km < 1e-6,
        "{}",
        sol.convergence.max_miss_km
    );
    // Each catch: the payload flown from its throw under the full model with its own drag
    // meets the catcher there.
    for ev in sol.events.iter().filter(|e| e.miss_km.is_some()) {
        let arc = sol.payload_arcs[ev.event.payload]
            .iter()
            .find(|a| (a.t1_s - ev.event.time_s).abs() < 1e-9)
            .unwrap();
        let at = arc.state_at(&g, ev.event.time_s).unwrap();
        assert!((at.r_km - ev.station_before.r_km).norm() < 1e-6);
    }
}

#[test]
fn regress_j2_and_zonal_2_are_the_same_model() {
    let j2 = "set gravity j2\nstation S1 { a: 8000 km, mass: 1000 kg }\n";
    let z2 = "set gravity zonal 2\nstation S1 { a: 8000 km, mass: 1000 kg }\n";
    let (a, _) = relay::lang::check::check_text("a.relay", j2, None).unwrap();
    let (b, _) = relay::lang::check::check_text("b.relay", z2, None).unwrap();
    assert_eq!(
        a.scenario.settings.dynamics(),
        b.scenario.settings.dynamics()
    );
}

/// The README's table: how far each term moves a circular orbit over 20,000 s.
/// `cargo test --release --test suite forces::terms_by_altitude -- --ignored --nocapture`
#[test]
#[ignore]
fn terms_by_altitude() {
    let cases = [
        ("400 km, 0 deg", R + 400.0, 0.0),
        ("400 km, 51.6 deg", R + 400.0, 51.6),
        ("800 km, 51.6 deg", R + 800.0, 51.6),
        ("8946.5 km, 0 deg", 8946.5, 0.0),
        ("8946.5 km, 51.6 deg", 8946.5, 51.6),
        ("20000 km, 0 deg", 20_000.0, 0.0),
        ("42164 km, 0 deg", 42_164.0, 0.0),
    ];
    for (name, a, i) in cases {
        let s0 = state(a, 0.0, i, 0.0);
        let end = |m: &ForceModel| {
            Gravity::Model(*m)
                .propagate(&s0, 0.0, 20_000.0)
                .unwrap()
                .r_km
        };
        let j2 = model(2, EARTH_ZONALS);
        let base = end(&j2);
        let mut dragged = j2;
        dragged.drag = Some(Atmosphere::Table);
        dragged.ballistic_m2_kg = 0.022;
        let mut twice = dragged;
        twice.ballistic_m2_kg = 0.044;
        let mut moon = j2;
        moon.moon = true;
        let mut sun = j2;
        sun.sun = true;
        println!(
            "{name}: J3-J6 {:.1} m, J7-J8 {:.2} m, drag(0.022) {:.1} m, drag 0.044 vs 0.022 {:.1} m, Moon {:.1} m, Sun {:.1} m",
            (end(&model(6, EARTH_ZONALS)) - base).norm() * 1e3,
            (end(&model(8, EARTH_ZONALS)) - end(&model(6, EARTH_ZONALS))).norm() * 1e3,
            (end(&dragged) - base).norm() * 1e3,
            (end(&twice) - end(&dragged)).norm() * 1e3,
            (end(&moon) - base).norm() * 1e3,
            (end(&sun) - base).norm() * 1e3,
        );
    }
}
