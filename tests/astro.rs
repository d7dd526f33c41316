//! Two-body layer against independent truth: analytic orbits, the `lambert_izzo` crate,
//! propagation, conservation laws and the thesis's design tables.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relay::astro::*;
use std::f64::consts::{PI, TAU};

const MU: f64 = MU_EARTH_THESIS_KM3_S2;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn random_elliptic(rng: &mut ChaCha8Rng) -> Elements {
    Elements {
        a_km: rng.random_range(7000.0..60000.0),
        e: rng.random_range(0.0..0.9),
        i_rad: rng.random_range(0.0..PI),
        raan_rad: rng.random_range(0.0..TAU),
        argp_rad: rng.random_range(0.0..TAU),
        nu_rad: rng.random_range(0.0..TAU),
    }
}

#[test]
fn val_kepler_full_period_returns_to_start() {
    // A Kepler orbit is periodic: after exactly one period T = 2 pi sqrt(a^3/mu) the state
    // repeats (Vallado, Fundamentals of Astrodynamics, sec. 2.3).
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..2000 {
        let el = random_elliptic(&mut rng);
        let s0 = elements_to_state(&el, MU).unwrap();
        let period = el.period_s(MU);
        for k in [1.0, 7.0, -3.0] {
            let s1 = propagate(&s0, k * period, MU).unwrap();
            assert!(
                (s1.r_km - s0.r_km).norm() < 1e-9 * s0.r_km.norm(),
                "{el:?} k={k}"
            );
            assert!(
                (s1.v_km_s - s0.v_km_s).norm() < 1e-9 * s0.v_km_s.norm(),
                "{el:?}"
            );
        }
    }
}

#[test]
fn val_kepler_circular_motion_is_analytic() {
    // A circular orbit moves at constant angular rate n = sqrt(mu/a^3).
    for &a in &[7000.0, 26869.5, 44782.5] {
        let n = (MU / (a * a * a)).sqrt();
        let s0 = State {
            r_km: Vec3::new(a, 0.0, 0.0),
            v_km_s: Vec3::new(0.0, (MU / a).sqrt(), 0.0),
        };
        for &t in &[1.0, 1000.0, 12345.6, 1.0e6, -5000.0] {
            let s = propagate(&s0, t, MU).unwrap();
            let th = n * t;
            let expect = Vec3::new(a * th.cos(), a * th.sin(), 0.0);
            assert!(
                (s.r_km - expect).norm() < 1e-9 * a,
                "a={a} t={t}: {}",
                (s.r_km - expect).norm()
            );
        }
    }
}

#[test]
fn val_kepler_conserves_energy_and_angular_momentum() {
    // Energy v^2/2 - mu/r and h = r x v are integrals of two-body motion.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for k in 0..4000 {
        let state = if k % 2 == 0 {
            elements_to_state(&random_elliptic(&mut rng), MU).unwrap()
        } else {
            // Escape orbits that pass above the Earth's surface (periapsis >= 6600 km).
            let e: f64 = rng.random_range(1.01..4.0);
            let rp: f64 = rng.random_range(6600.0..40000.0);
            let el = Elements {
                a_km: -rp / (e - 1.0),
                e,
                i_rad: rng.random_range(0.0..PI),
                raan_rad: rng.random_range(0.0..TAU),
                argp_rad: rng.random_range(0.0..TAU),
                nu_rad: rng.random_range(-1.0..1.0),
            };
            elements_to_state(&el, MU).unwrap()
        };
        let dt = rng.random_range(-2.0e5..2.0e5);
        let s1 = propagate(&state, dt, MU).unwrap();
        let e0 = kepler::specific_energy_km2_s2(&state, MU);
        let e1 = kepler::specific_energy_km2_s2(&s1, MU);
        let h0 = kepler::angular_momentum_km2_s(&state);
        let h1 = kepler::angular_momentum_km2_s(&s1);
        assert!(rel(e1, e0) < 1e-12, "energy {e0} -> {e1} (dt {dt})");
        assert!(
            (h1 - h0).norm() < 1e-12 * h0.norm(),
            "k={k} dt={dt} {state:?} h err {}",
            (h1 - h0).norm() / h0.norm()
        );
        // Going back recovers the start.
        let back = propagate(&s1, -dt, MU).unwrap();
        assert!((back.r_km - state.r_km).norm() < 1e-8 * state.r_km.norm());
    }
}

#[test]
fn val_hyperbolic_kepler_matches_hyperbolic_anomaly() {
    // Independent closed form: for a hyperbola, mean anomaly M = e sinh H - H, and
    // r = a (1 - e cosh H) with a < 0 (Vallado sec. 2.2).
    let (a, e) = (-20000.0_f64, 1.8_f64);
    let el = Elements {
        a_km: a,
        e,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    };
    let s0 = elements_to_state(&el, MU).unwrap();
    let n = (MU / (-a).powi(3)).sqrt();
    for &h in &[0.3_f64, 1.0, 2.5, -1.5] {
        let t = (e * h.sinh() - h) / n;
        let s = propagate(&s0, t, MU).unwrap();
        let r_expect = a * (1.0 - e * h.cosh());
        assert!(rel(s.r_km.norm(), r_expect) < 1e-12, "H={h}");
    }
}

#[test]
fn val_elements_round_trip_all_shapes() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for k in 0..3000 {
        let mut el = random_elliptic(&mut rng);
        match k % 4 {
            0 => {}
            1 => el.e = 0.0,
            2 => el.i_rad = 0.0,
            _ => {
                el.e = 0.0;
                el.i_rad = 0.0;
            }
        }
        let s = elements_to_state(&el, MU).unwrap();
        let back = state_to_elements(&s, MU).unwrap();
        let s2 = elements_to_state(&back, MU).unwrap();
        assert!(
            (s2.r_km - s.r_km).norm() < 1e-8 * s.r_km.norm(),
            "{el:?} -> {back:?}"
        );
        assert!((s2.v_km_s - s.v_km_s).norm() < 1e-8 * s.v_km_s.norm());
        assert!(rel(back.a_km, el.a_km) < 1e-11);
        assert!((back.e - el.e).abs() < 1e-11);
        // The in-plane phase is what the estimator uses: u for circular, true longitude
        // for circular-equatorial orbits.
        match k % 4 {
            1 => assert!(ang(back.u_rad(), el.u_rad()) < 1e-10),
            3 => assert!(ang(back.true_longitude_rad(), el.true_longitude_rad()) < 1e-10),
            _ => {}
        }
    }
    // Circular equatorial: 45 deg of true longitude lands on the diagonal.
    let el = Elements::circular(8946.5, 45f64.to_radians(), 0.0, 0.0);
    let s = elements_to_state(&el, MU).unwrap();
    assert!((s.r_km.x - s.r_km.y).abs() < 1e-9 && s.r_km.z == 0.0);
    assert_eq!(
        state_to_elements(&s, MU).unwrap().shape(),
        OrbitShape::CircularEquatorial
    );
}

fn ang(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

fn izzo(r1: Vec3, r2: Vec3, tof: f64, long: bool, revs: u32) -> lambert_izzo::LambertSolutions {
    let input = lambert_izzo::LambertInput {
        r1: r1.into(),
        r2: r2.into(),
        tof,
        mu: MU,
        way: if long {
            lambert_izzo::TransferWay::Long
        } else {
            lambert_izzo::TransferWay::Short
        },
        revolutions: if revs == 0 {
            lambert_izzo::RevolutionBudget::SingleOnly
        } else {
            lambert_izzo::RevolutionBudget::try_up_to(revs).unwrap()
        },
    };
    lambert_izzo::lambert(&input).unwrap()
}

fn random_point(rng: &mut ChaCha8Rng) -> Vec3 {
    let r = rng.random_range(7000.0..50000.0);
    let z: f64 = rng.random_range(-1.0..1.0);
    let phi = rng.random_range(0.0..TAU);
    let s = (1.0 - z * z).sqrt();
    Vec3::new(r * s * phi.cos(), r * s * phi.sin(), r * z)
}

#[test]
fn val_lambert_matches_lambert_izzo_crate() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for k in 0..10_000 {
        let r1 = random_point(&mut rng);
        let r2 = random_point(&mut rng);
        let h = Vec3::z();
        let long = r1.cross(&r2).z < 0.0;
        let revs = if k % 5 == 0 {
            rng.random_range(1..4u32)
        } else {
            0
        };
        let a_scale = 0.5 * (r1.norm() + r2.norm());
        let period = TAU * (a_scale.powi(3) / MU).sqrt();
        let tof = rng.random_range(0.05..1.5) * period * (1.0 + revs as f64);
        let theirs = izzo(r1, r2, tof, long, revs);
        let candidates: Vec<(Branch, [f64; 3])> = if revs == 0 {
            vec![(Branch::Left, theirs.single.v1)]
        } else {
            match theirs.multi.iter().find(|p| p.n_revs.get() == revs) {
                Some(p) => vec![
                    (Branch::Left, p.long_period.v1),
                    (Branch::Right, p.short_period.v1),
                ],
                None => {
                    // Izzo says no such solution: so must we.
                    let ours = solve_lambert(&LambertProblem {
                        r1_km: r1,
                        r2_km: r2,
                        tof_s: tof,
                        mu_km3_s2: MU,
                        direction: ArcDirection::Prograde(h),
                        revs,
                        branch: Branch::Left,
                    });
                    assert!(
                        matches!(ours, Err(AstroError::NoSolutionForRevolutions { .. })),
                        "{ours:?}"
                    );
                    continue;
                }
            }
        };
        for (branch, v_theirs) in candidates {
            let ours = solve_lambert(&LambertProblem {
                r1_km: r1,
                r2_km: r2,
                tof_s: tof,
                mu_km3_s2: MU,
                direction: ArcDirection::Prograde(h),
                revs,
                branch,
            })
            .unwrap();
            let vt = Vec3::from(v_theirs);
            let err = (ours.v1_km_s - vt).norm() / vt.norm();
            worst = worst.max(err);
            compared += 1;
            assert!(err < 1e-10, "k={k} revs={revs} {branch:?}: rel err {err}");
        }
    }
    assert!(compared > 10_000);
    eprintln!("worst relative velocity difference vs lambert_izzo: {worst:e}");
}

#[test]
fn val_lambert_arc_reaches_r2_by_propagation() {
    // Propagating (r1, v1) for tof with the exact Kepler propagator must land on r2.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for k in 0..12_000 {
        let r1 = random_point(&mut rng);
        let h = if k % 3 == 0 {
            Vec3::z()
        } else {
            random_point(&mut rng).normalize()
        };
        let r2 = match k % 4 {
            // Within 1e-6 rad of 180 deg, or exactly 180 deg (plane from h).
            0 => {
                let n = (h - r1.normalize() * h.dot(&r1.normalize())).normalize();
                let rot = nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(n),
                    PI + rng.random_range(-1e-6..1e-6),
                );
                rot * r1 * rng.random_range(0.3..3.0)
            }
            1 => -r1 * rng.random_range(0.3..3.0),
            _ => random_point(&mut rng),
        };
        let revs = if k % 7 == 0 {
            rng.random_range(1..3u32)
        } else {
            0
        };
        let a_scale = 0.5 * (r1.norm() + r2.norm());
        let period = TAU * (a_scale.powi(3) / MU).sqrt();
        let tof = rng.random_range(0.1..1.5) * period * (1.0 + revs as f64);
        for branch in [Branch::Left, Branch::Right] {
            let direction = if k % 2 == 0 {
                ArcDirection::Prograde(h)
            } else {
                ArcDirection::Retrograde(h)
            };
            let p = LambertProblem {
                r1_km: r1,
                r2_km: r2,
                tof_s: tof,
                mu_km3_s2: MU,
                direction,
                revs,
                branch,
            };
            let sol = match solve_lambert(&p) {
                Ok(s) => s,
                Err(AstroError::NoSolutionForRevolutions { .. }) if revs > 0 => continue,
                Err(e) => panic!("k={k}: {e} for {p:?}"),
            };
            let s1 = State {
                r_km: r1,
                v_km_s: sol.v1_km_s,
            };
            let end = propagate(&s1, tof, MU).unwrap();
            let miss = (end.r_km - r2).norm() / r2.norm();
            worst = worst.max(miss);
            assert!(miss < 1e-9, "k={k} revs={revs} miss {miss:e} for {p:?}");
            assert!((end.v_km_s - sol.v2_km_s).norm() < 1e-8 * sol.v2_km_s.norm());
            // Sense of motion as requested.
            let hh = r1.cross(&sol.v1_km_s).dot(&h);
            match direction {
                ArcDirection::Prograde(_) => assert!(hh > 0.0),
                _ => assert!(hh < 0.0),
            }
            if revs == 0 {
                break;
            }
        }
    }
    eprintln!("worst relative miss at r2: {worst:e}");
}

#[test]
fn val_lambert_hohmann_is_exact_half_ellipse() {
    // A 180 deg transfer in the time of a Hohmann half-ellipse is the Hohmann ellipse:
    // departure speed sqrt(mu/r1) + dv (thesis eq. 16).
    let (r1, r2) = (26869.5, 35826.0);
    let tof = hohmann_tof_s(r1, r2, MU);
    let sol = solve_lambert(&LambertProblem {
        r1_km: Vec3::new(r1, 0.0, 0.0),
        r2_km: Vec3::new(-r2, 0.0, 0.0),
        tof_s: tof,
        mu_km3_s2: MU,
        direction: ArcDirection::Prograde(Vec3::z()),
        revs: 0,
        branch: Branch::Left,
    })
    .unwrap();
    let expect = (MU / r1).sqrt() + hohmann_departure_dv_km_s(r1, r2, MU);
    assert!(
        rel(sol.v1_km_s.y, expect) < 1e-12,
        "{} vs {expect}",
        sol.v1_km_s.y
    );
    assert!(sol.v1_km_s.x.abs() < 1e-12);
}

#[test]
fn val_lambert_impossible_inputs_are_typed_errors() {
    let base = LambertProblem {
        r1_km: Vec3::new(8000.0, 0.0, 0.0),
        r2_km: Vec3::new(0.0, 9000.0, 0.0),
        tof_s: 3000.0,
        mu_km3_s2: MU,
        direction: ArcDirection::Short { plane: None },
        revs: 0,
        branch: Branch::Left,
    };
    for tof in [0.0, -5.0, f64::NAN] {
        let e = solve_lambert(&LambertProblem { tof_s: tof, ..base });
        assert!(matches!(e, Err(AstroError::NonPositiveTof { .. })), "{e:?}");
    }
    let e = solve_lambert(&LambertProblem {
        r2_km: base.r1_km * 1.5,
        ..base
    });
    assert_eq!(e, Err(AstroError::CoincidentPoints));
    let e = solve_lambert(&LambertProblem {
        r2_km: -base.r1_km,
        ..base
    });
    assert_eq!(e, Err(AstroError::AntiparallelWithoutPlane));
    let e = solve_lambert(&LambertProblem { revs: 3, ..base });
    assert!(
        matches!(e, Err(AstroError::NoSolutionForRevolutions { revs: 3, .. })),
        "{e:?}"
    );
    let e = solve_lambert(&LambertProblem {
        r1_km: Vec3::zeros(),
        ..base
    });
    assert!(matches!(e, Err(AstroError::InvalidInput(_))));
}

#[test]
fn val_hohmann_tofs_thesis_table_2() {
    // Thesis Table 2: 3 -> 4 takes 27618 s, 4 -> 5 takes 40263 s (rounded to 1 s).
    assert!((hohmann_tof_s(26869.5, 35826.0, MU) - 27618.0).abs() < 1.0);
    assert!((hohmann_tof_s(35826.0, 44782.5, MU) - 40263.0).abs() < 1.0);
}

#[test]
fn val_spacing_thesis_tables_4_and_6() {
    // Table 4: energy-equispaced 8946.5 .. 44782.5 km (thesis rounds to whole km).
    let r = space_stations(
        SpacingStrategy::EqualEnergy {
            first_km: 8946.5,
            last_km: 44782.5,
        },
        5,
        MU,
    )
    .unwrap();
    for (got, want) in r.iter().zip([8946.5, 11184.0, 14914.0, 22376.0, 44783.0]) {
        assert!((got - want).abs() < 1.0, "{got} vs {want}");
    }
    // Table 6: equal departure delta-v 0.5 km/s from 8946.5 km.
    let r = space_stations(
        SpacingStrategy::EqualDepartureDv {
            first_km: 8946.5,
            dv_km_s: 0.5,
        },
        5,
        MU,
    )
    .unwrap();
    for (got, want) in r.iter().zip([8946.5, 12239.0, 17719.0, 27828.0, 49653.0]) {
        assert!((got - want).abs() < 1.0, "{got} vs {want}");
    }
    for w in r.windows(2) {
        assert!(rel(hohmann_departure_dv_km_s(w[0], w[1], MU), 0.5) < 1e-12);
    }
    let r = space_stations(
        SpacingStrategy::EqualRadius {
            first_km: 8946.5,
            last_km: 44782.5,
        },
        5,
        MU,
    )
    .unwrap();
    // Equal steps of (44782.5 - 8946.5) / 4 = 8959 km. (The thesis's own "equispaced"
    // network, 8946.5, 17913, 26869.5, ..., is k * 8956.5 km but for its first station.)
    for (got, want) in r.iter().zip([8946.5, 17905.5, 26864.5, 35823.5, 44782.5]) {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    assert!(
        space_stations(
            SpacingStrategy::EqualDepartureDv {
                first_km: 8946.5,
                dv_km_s: 4.0
            },
            5,
            MU
        )
        .is_err()
    );
}

#[test]
fn val_phasing_wait_gives_180_deg_at_arrival() {
    // After the wait, A's phase at departure and B's phase at arrival differ by 180 deg,
    // and no smaller non-negative wait does that (it is below one synodic period).
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..1000 {
        let a1: f64 = rng.random_range(7000.0..50000.0);
        let a2 = rng.random_range(7000.0..50000.0);
        if (a1 - a2).abs() < 100.0 {
            continue;
        }
        let (na, nb) = (mean_motion_rad_s(a1, MU), mean_motion_rad_s(a2, MU));
        let (tha, thb) = (rng.random_range(0.0..TAU), rng.random_range(0.0..TAU));
        let tof = hohmann_tof_s(a1, a2, MU);
        let w = phasing_wait_s(tha, na, thb, nb, tof).unwrap();
        assert!(w >= 0.0 && w < synodic_period_s(na, nb).unwrap());
        let dep = tha + na * w;
        let arr = thb + nb * (w + tof);
        assert!(ang(arr - dep, PI) < 1e-9, "{}", ang(arr - dep, PI));
    }
    assert!(phasing_wait_s(0.0, 1e-3, 0.0, 1e-3, 100.0).is_err());
}

#[test]
fn val_hohmann_burns_match_vis_viva() {
    // Vis-viva on the transfer ellipse a_t = (r1 + r2) / 2: v = sqrt(mu (2/r - 1/a_t)).
    for (r1, r2) in [(8946.5, 12239.0), (26869.5, 35826.0), (49653.0, 27828.0)] {
        let a_t = 0.5 * (r1 + r2);
        let v_t = |r: f64| (MU * (2.0 / r - 1.0 / a_t)).sqrt();
        let dep = v_t(r1) - (MU / r1).sqrt();
        let arr = (MU / r2).sqrt() - v_t(r2);
        assert!(rel(hohmann_departure_dv_km_s(r1, r2, MU), dep) < 1e-12);
        assert!(rel(hohmann_arrival_dv_km_s(r1, r2, MU), arr) < 1e-12);
    }
}

#[test]
fn val_min_radius_on_arc() {
    // An ellipse with rp = 7000 km, ra = 21000 km, starting at apoapsis: half a period
    // later it is at periapsis, a quarter period in it has not reached it.
    let (rp, ra) = (7000.0, 21000.0);
    let el = Elements {
        a_km: 0.5 * (rp + ra),
        e: (ra - rp) / (ra + rp),
        i_rad: 0.2,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: PI,
    };
    let s0 = elements_to_state(&el, MU).unwrap();
    let period = el.period_s(MU);
    let full = kepler::min_radius_on_arc_km(&s0, 0.6 * period, MU).unwrap();
    assert!(rel(full, rp) < 1e-12, "{full}");
    let part = kepler::min_radius_on_arc_km(&s0, 0.25 * period, MU).unwrap();
    let end = propagate(&s0, 0.25 * period, MU).unwrap().r_km.norm();
    assert!(rel(part, end) < 1e-12 && part > rp);
}

#[test]
fn val_an_orbit_s_shape_from_its_state_is_its_written_size_and_shape() {
    // Written elements (elliptic, circular, equatorial, and one hyperbola) flown to a
    // state: the shape read back is the written a and e, the very numbers the full
    // elements give, with no angles; a state on a line through the centre has none.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut written: Vec<Elements> = (0..50).map(|_| random_elliptic(&mut rng)).collect();
    written[1].e = 0.0;
    written[2].i_rad = 0.0;
    written.push(Elements {
        a_km: -20000.0,
        e: 1.4,
        i_rad: 0.3,
        raan_rad: 1.0,
        argp_rad: 2.0,
        nu_rad: 0.4,
    });
    for el in written {
        let s = elements_to_state(&el, MU).unwrap();
        let shape = state_to_shape(&s, MU).unwrap();
        let full = state_to_elements(&s, MU).unwrap();
        assert!(rel(shape.a_km, el.a_km) < 1e-11, "{el:?} -> {shape:?}");
        assert!((shape.e - el.e).abs() < 1e-11, "{el:?} -> {shape:?}");
        assert_eq!((shape.a_km, shape.e), (full.a_km, full.e));
        assert_eq!(
            [shape.i_rad, shape.raan_rad, shape.argp_rad, shape.nu_rad],
            [0.0; 4]
        );
    }
    let line = State {
        r_km: Vec3::new(7000.0, 0.0, 0.0),
        v_km_s: Vec3::new(3.0, 0.0, 0.0),
    };
    assert!(state_to_shape(&line, MU).is_err());
}
