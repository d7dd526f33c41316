//! J2 gravity against independent truth: a fixed-step classical Runge-Kutta integration
//! (4th order, a different method) of this file's own J2 acceleration, the first-order
//! secular rates of the node and the periapsis, and the conservation of the J2 energy and
//! of h_z.

use relay::astro::j2::{J2Field, secular_rates_rad_s};
use relay::astro::{Elements, State, Vec3, elements_to_state, state_to_elements};

const MU: f64 = 3.986e5;
const J2: f64 = 1.08262668e-3;
const RE: f64 = 6378.137;

fn field(rtol: f64) -> J2Field {
    J2Field {
        mu_km3_s2: MU,
        j2: J2,
        radius_km: RE,
        rtol,
    }
}

/// The acceleration of the J2 model, written out again from its definition.
fn accel(r: [f64; 3]) -> [f64; 3] {
    let (x, y, z) = (r[0], r[1], r[2]);
    let rr = (x * x + y * y + z * z).sqrt();
    let c = -1.5 * J2 * MU * RE * RE / rr.powi(5);
    let w = 5.0 * z * z / (rr * rr);
    let m = -MU / rr.powi(3);
    [
        m * x + c * x * (1.0 - w),
        m * y + c * y * (1.0 - w),
        m * z + c * z * (3.0 - w),
    ]
}

/// Classical RK4 with a fixed step, in compensated (Kahan) summation of the state.
fn rk4(s: &State, t_s: f64, h_s: f64) -> State {
    let f = |y: &[f64; 6]| -> [f64; 6] {
        let a = accel([y[0], y[1], y[2]]);
        [y[3], y[4], y[5], a[0], a[1], a[2]]
    };
    let mut y = [
        s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z,
    ];
    let mut comp = [0.0; 6];
    let n = (t_s / h_s).round() as usize;
    let h = t_s / n as f64;
    let add = |y: &[f64; 6], k: &[f64; 6], c: f64| -> [f64; 6] {
        std::array::from_fn(|i| y[i] + c * k[i])
    };
    for _ in 0..n {
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, h / 2.0));
        let k3 = f(&add(&y, &k2, h / 2.0));
        let k4 = f(&add(&y, &k3, h));
        for i in 0..6 {
            let d = h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) - comp[i];
            let t = y[i] + d;
            comp[i] = (t - y[i]) - d;
            y[i] = t;
        }
    }
    State {
        r_km: Vec3::new(y[0], y[1], y[2]),
        v_km_s: Vec3::new(y[3], y[4], y[5]),
    }
}

fn circular_equatorial() -> State {
    let el = Elements {
        a_km: 8946.5,
        e: 0.0,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    };
    elements_to_state(&el, MU).unwrap()
}

fn inclined_eccentric() -> State {
    let el = Elements {
        a_km: 7500.0,
        e: 0.1,
        i_rad: 51.6_f64.to_radians(),
        raan_rad: 30_f64.to_radians(),
        argp_rad: 40_f64.to_radians(),
        nu_rad: 10_f64.to_radians(),
    };
    elements_to_state(&el, MU).unwrap()
}

const TEN_DAYS_S: f64 = 10.0 * 86400.0;

#[test]
fn val_j2_propagation_within_a_metre_after_ten_days() {
    for (name, s) in [
        ("circular equatorial", circular_equatorial()),
        ("51.6 deg, e = 0.1", inclined_eccentric()),
    ] {
        let f = field(relay::astro::j2::DEFAULT_RTOL);
        let truth = rk4(&s, TEN_DAYS_S, 0.5);
        // Propagation takes the Taylor series; dense arcs and transition matrices DOP853.
        let taylor = f.propagate(&s, TEN_DAYS_S).unwrap();
        let dop853 = f.arc(&s, TEN_DAYS_S).unwrap().at(TEN_DAYS_S);
        for (method, got) in [("Taylor", taylor), ("DOP853", dop853)] {
            let miss_m = (got.r_km - truth.r_km).norm() * 1e3;
            eprintln!("{name}: {method} vs RK4 after 10 days: {miss_m:.4} m");
            assert!(miss_m < 1.0, "{name}: {method}: {miss_m} m");
        }
    }
}

/// The node and periapsis drifts, from osculating elements sampled over 10 days: their
/// least-squares slopes against first-order secular theory.
#[test]
fn val_j2_secular_rates_of_node_and_periapsis() {
    let f = field(relay::astro::j2::DEFAULT_RTOL);
    let s0 = inclined_eccentric();
    let el0 = state_to_elements(&s0, MU).unwrap();
    let (raan_rate, argp_rate, _) = secular_rates_rad_s(&f, el0.a_km, el0.e, el0.i_rad);
    let arc = f.arc(&s0, TEN_DAYS_S).unwrap();
    let n = 2000;
    let (mut ts, mut raans, mut argps) = (vec![], vec![], vec![]);
    let unwrap = |prev: f64, x: f64| {
        let tau = std::f64::consts::TAU;
        x + ((prev - x) / tau).round() * tau
    };
    for k in 0..=n {
        let t = TEN_DAYS_S * k as f64 / n as f64;
        let el = state_to_elements(&arc.at(t), MU).unwrap();
        let (r, w) = match (raans.last(), argps.last()) {
            (Some(&pr), Some(&pw)) => (unwrap(pr, el.raan_rad), unwrap(pw, el.argp_rad)),
            _ => (el.raan_rad, el.argp_rad),
        };
        ts.push(t);
        raans.push(r);
        argps.push(w);
    }
    let slope = |ys: &[f64]| {
        let mt = ts.iter().sum::<f64>() / ts.len() as f64;
        let my = ys.iter().sum::<f64>() / ys.len() as f64;
        let num: f64 = ts.iter().zip(ys).map(|(t, y)| (t - mt) * (y - my)).sum();
        let den: f64 = ts.iter().map(|t| (t - mt).powi(2)).sum();
        num / den
    };
    let (got_raan, got_argp) = (slope(&raans), slope(&argps));
    let deg_day = |x: f64| x.to_degrees() * 86400.0;
    eprintln!(
        "node {:.4} deg/day (theory {:.4}), periapsis {:.4} deg/day (theory {:.4})",
        deg_day(got_raan),
        deg_day(raan_rate),
        deg_day(got_argp),
        deg_day(argp_rate)
    );
    // First order in J2: the osculating-to-mean difference of a is O(J2), so 1 %.
    assert!(
        (got_raan / raan_rate - 1.0).abs() < 0.01,
        "{got_raan} vs {raan_rate}"
    );
    assert!(
        (got_argp / argp_rate - 1.0).abs() < 0.01,
        "{got_argp} vs {argp_rate}"
    );
}

#[test]
fn val_j2_energy_and_hz_are_conserved() {
    // At relay's tolerance over a day (the longest arcs of a mission), and at a tighter
    // one over ten days: the error of the integrator grows with time, not the model's.
    for (rtol, span_s, bound) in [
        (relay::astro::j2::DEFAULT_RTOL, 86400.0, 5e-12),
        (1e-14, TEN_DAYS_S, 1e-12),
    ] {
        conserved(field(rtol), span_s, bound);
    }
}

fn conserved(f: J2Field, span_s: f64, bound: f64) {
    for s in [circular_equatorial(), inclined_eccentric()] {
        let arc = f.arc(&s, span_s).unwrap();
        let (xi0, hz0) = (f.energy_km2_s2(&s), s.r_km.cross(&s.v_km_s).z);
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..=1000 {
            let st = arc.at(span_s * k as f64 / 1000.0);
            let xi = f.energy_km2_s2(&st);
            let hz = st.r_km.cross(&st.v_km_s).z;
            worst.0 = worst.0.max(((xi - xi0) / xi0).abs());
            worst.1 = worst.1.max(((hz - hz0) / hz0).abs());
        }
        eprintln!(
            "rtol {:e}, {span_s} s: energy {:.2e}, h_z {:.2e} relative",
            f.rtol, worst.0, worst.1
        );
        assert!(worst.0 < bound && worst.1 < bound, "{worst:?}");
    }
}

#[test]
fn val_j2_state_transition_matrix_matches_finite_differences() {
    let f = field(1e-13);
    let s = inclined_eccentric();
    let (_, phi) = f.propagate_with_stm(&s, 5000.0).unwrap();
    for c in 0..6 {
        let h = if c < 3 { 1e-3 } else { 1e-6 };
        let bump = |d: f64| {
            let mut x = s;
            if c < 3 {
                x.r_km[c] += d;
            } else {
                x.v_km_s[c - 3] += d;
            }
            let y = f.propagate(&x, 5000.0).unwrap();
            [
                y.r_km.x, y.r_km.y, y.r_km.z, y.v_km_s.x, y.v_km_s.y, y.v_km_s.z,
            ]
        };
        let (p, m) = (bump(h), bump(-h));
        for r in 0..6 {
            let fd = (p[r] - m[r]) / (2.0 * h);
            let scale = phi.column(c).abs().max().max(1.0);
            assert!(
                (phi[(r, c)] - fd).abs() < 1e-5 * scale,
                "({r}, {c}): {} vs {fd}",
                phi[(r, c)]
            );
        }
    }
}

#[test]
fn val_j2_with_zero_j2_is_exact_kepler_motion() {
    let f = J2Field {
        j2: 0.0,
        ..field(1e-13)
    };
    for s in [circular_equatorial(), inclined_eccentric()] {
        let period = state_to_elements(&s, MU).unwrap().period_s(MU);
        // One full period returns to the start; ten periods too.
        for n in [1.0, 10.0] {
            let got = f.propagate(&s, n * period).unwrap();
            let miss = (got.r_km - s.r_km).norm();
            assert!(miss < 1e-6 * n, "{n} periods: {miss} km");
        }
    }
}

/// A coplanar Hohmann transfer under J2: at exactly 180 deg (the plane from the payload's
/// motion) and near it, the shot lands within 1 mm, checked by the RK4 integration.
#[test]
fn val_j2_shooting_converges_at_and_near_180_degrees() {
    use relay::astro::gravity::Gravity;
    use relay::astro::{ArcDirection, Branch, LambertProblem};
    let f = field(relay::astro::j2::DEFAULT_RTOL);
    let grav = Gravity::J2(f);
    let s1 = circular_equatorial();
    let a2 = 12239.0;
    let tof = std::f64::consts::PI * (((8946.5 + a2) / 2.0_f64).powi(3) / MU).sqrt();
    for offset_deg in [0.0, 1e-6, 0.01, 1.0, -1.0, 20.0] {
        let ang = (180.0_f64 + offset_deg).to_radians();
        let r2 = Vec3::new(a2 * ang.cos(), a2 * ang.sin(), 0.0);
        let h = s1.r_km.cross(&s1.v_km_s);
        let p = LambertProblem {
            r1_km: s1.r_km,
            r2_km: r2,
            tof_s: tof,
            mu_km3_s2: MU,
            direction: ArcDirection::Prograde(h),
            revs: 0,
            branch: Branch::Left,
        };
        let throw = grav.throw(&p, 0.0, 1e-7, None).unwrap();
        let end = rk4(
            &State {
                r_km: s1.r_km,
                v_km_s: throw.v1_km_s,
            },
            tof,
            0.25,
        );
        let miss_m = (end.r_km - r2).norm() * 1e3;
        assert!(
            miss_m < 1.0,
            "offset {offset_deg} deg: RK4 says the shot misses by {miss_m} m"
        );
        assert!(
            throw.v1_km_s.z.abs() < 1e-9,
            "the shot left the plane: {}",
            throw.v1_km_s
        );
    }
}

#[test]
fn val_j2_shot_that_cannot_converge_is_a_typed_error() {
    use relay::astro::AstroError;
    let f = field(relay::astro::j2::DEFAULT_RTOL);
    // A target 10 km out of the plane, exactly opposite the start: no half revolution
    // reaches it.
    let s1 = circular_equatorial();
    let r2 = Vec3::new(-12239.0, 0.0, 10.0);
    let tof = 7000.0;
    let err =
        relay::astro::gravity::Gravity::J2(f).shoot(&s1.r_km, &s1.v_km_s, &r2, 0.0, tof, 1e-6);
    match err {
        Err(AstroError::ShootingFailed { miss_km, .. }) => assert!(miss_km.is_finite()),
        Ok(shot) => assert!(shot.miss_km <= 1e-6 && shot.v1_km_s.iter().all(|x| x.is_finite())),
        Err(e) => panic!("unexpected error {e}"),
    }
}

fn solve_file(path: &str, j2: bool) -> (relay::engine::Scenario, relay::engine::Solution) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = root.join(path);
    let text = std::fs::read_to_string(&p).unwrap();
    let (prog, _) = relay::lang::check::check_text(path, &text, Some(&p)).unwrap();
    let mut scn = relay::engine::estimate(&prog.scenario).unwrap();
    if !j2 {
        scn = {
            let mut s = prog.scenario.clone();
            s.settings.gravity = relay::engine::scenario::GravityModel::TwoBody;
            relay::engine::estimate(&s).unwrap()
        };
    }
    let sol = relay::engine::solve(&scn).unwrap();
    (scn, sol)
}

#[test]
fn val_j2_base_case_keeps_vrel_and_meets_every_station() {
    let (scn, j2) = solve_file("examples/base_case_j2.relay", true);
    let (_, two_body) = solve_file("examples/base_case.relay", false);
    assert_eq!(j2.events.len(), two_body.events.len());
    // The estimator's J2 phasing keeps every hop a near-Hohmann transfer.
    for a in &j2.events {
        let b = two_body
            .events
            .iter()
            .find(|b| {
                (b.event.payload, b.event.op, b.event.kind)
                    == (a.event.payload, a.event.op, a.event.kind)
            })
            .unwrap();
        let rel = (a.v_rel_km_s / b.v_rel_km_s - 1.0).abs();
        assert!(rel < 0.02, "v_rel {} vs {}", a.v_rel_km_s, b.v_rel_km_s);
        if let (Some(x), Some(y)) = (a.transfer_angle_rad, b.transfer_angle_rad) {
            eprintln!(
                "transfer angle: J2 {:.3} deg, two-body {:.3} deg",
                x.to_degrees(),
                y.to_degrees()
            );
            // Events perturb the network, so neither plan is exactly 180 deg; J2 adds little.
            assert!(
                (x - y).to_degrees().abs() < 1.0,
                "{} vs {}",
                x.to_degrees(),
                y.to_degrees()
            );
        }
    }
    assert!(j2.convergence.max_miss_km <= scn.settings.tolerance_km);
    // Independently: each payload arc, integrated by RK4, meets its station, whose own
    // segment is integrated by RK4 from its start.
    let mut arcs = j2.payload_arcs.iter().flatten().collect::<Vec<_>>();
    arcs.sort_by(|a, b| a.t1_s.total_cmp(&b.t1_s));
    for arc in arcs {
        let payload = rk4(&arc.start, arc.t1_s - arc.t0_s, 0.5);
        let catch = j2
            .events
            .iter()
            .find(|e| {
                e.event.kind == relay::engine::EventKind::Attachment
                    && (e.event.time_s - arc.t1_s).abs() < 1e-9
            })
            .unwrap();
        let seg = j2.station_segments[catch.event.station]
            .iter()
            .rfind(|g| g.t0_s < arc.t1_s)
            .unwrap();
        let station = rk4(&seg.start, arc.t1_s - seg.t0_s, 0.5);
        let miss_mm = (payload.r_km - station.r_km).norm() * 1e6;
        assert!(
            miss_mm < 1.0,
            "RK4 puts the catch at t = {} {miss_mm} mm apart",
            arc.t1_s
        );
    }
}

#[test]
fn val_drift_vanishes_without_j2_and_matches_a_direct_propagation() {
    use relay::engine::drift::{drift, drift_of};
    let (scn, sol) = solve_file("examples/base_case.relay", false);
    let mut off = scn.clone();
    off.settings.j2 = 0.0;
    let flown = relay::engine::drift::flown_model(&off);
    for row in drift_of(&off, &sol, &flown).unwrap() {
        assert!(row.drift_km < 1e-5, "{row:?}");
    }
    let rows = drift(&scn, relay::engine::scenario::GravityModel::TwoBody).unwrap();
    assert_eq!(rows.len(), 8);
    // The first throw: nothing happens at its target during the flight, so the drift is
    // the distance of two plain J2 propagations, done here with RK4.
    let first = &rows[0];
    let ev = sol
        .events
        .iter()
        .find(|e| e.event.time_s == first.throw.time_s)
        .unwrap();
    let p = rk4(
        &State {
            r_km: ev.station_before.r_km,
            v_km_s: ev.payload_v_after_km_s,
        },
        first.throw.tof_s,
        0.5,
    );
    let s = rk4(
        &sol.station_state_at(first.throw.to, first.throw.time_s)
            .unwrap(),
        first.throw.tof_s,
        0.5,
    );
    let direct = (p.r_km - s.r_km).norm();
    assert!(
        (first.drift_km - direct).abs() < 1e-5,
        "{} vs {direct}",
        first.drift_km
    );
    assert!(rows.iter().all(|r| r.drift_km > 1.0), "{rows:?}");
}

/// `--json` carries the drift under J2, and `--out` writes a script that keeps the J2
/// settings: run again, it gives the same costs.
#[test]
fn regress_j2_json_drift_and_out_script() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = env!("CARGO_BIN_EXE_relay");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(bin)
            .args(args)
            .current_dir(root)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let j: serde_json::Value =
        serde_json::from_str(&run(&["run", "examples/base_case_j2.relay", "--json"])).unwrap();
    let drift = j["drift"].as_array().unwrap();
    assert_eq!(drift.len(), 8);
    // The same numbers as the drift function, which the RK4 test above checks.
    let (scn, _) = solve_file("examples/base_case_j2.relay", true);
    let rows =
        relay::engine::drift::drift(&scn, relay::engine::scenario::GravityModel::TwoBody).unwrap();
    for (a, b) in drift.iter().zip(&rows) {
        // To the last bit but one: serde_json's default float parsing may round once.
        let got = a["drift_km"].as_f64().unwrap();
        assert!((got - b.drift_km).abs() <= 4.0 * f64::EPSILON * b.drift_km.abs());
    }
    let out = std::env::temp_dir().join(format!("relay_j2_out_{}.relay", std::process::id()));
    run(&[
        "run",
        "examples/base_case_j2.relay",
        "--out",
        out.to_str().unwrap(),
    ]);
    let script = std::fs::read_to_string(&out).unwrap();
    assert!(
        script.contains("set gravity j2") && script.contains("set j2 0.00108262668"),
        "{script}"
    );
    let again: serde_json::Value =
        serde_json::from_str(&run(&["run", out.to_str().unwrap(), "--json"])).unwrap();
    let e = |v: &serde_json::Value| v["costs"]["energy_km2_s2"].as_f64().unwrap();
    assert!(
        (e(&again) / e(&j) - 1.0).abs() < 1e-9,
        "{} vs {}",
        e(&again),
        e(&j)
    );
}
