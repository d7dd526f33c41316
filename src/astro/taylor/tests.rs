//! Tests of the Taylor integrator: circular orbits against their cosine series, J2's
//! acceleration and rate against closed forms, and round trips.

use super::j2::{Work, series};
use super::*;

/// The Earth's field: mu and 1.5 J2 mu R^2 of WGS-84's J2 and radius.
fn earth_j2() -> J2Coefficients {
    J2Coefficients {
        mu_km3_s2: 398600.4418,
        k_km5_s2: 1.5 * 1.08262668e-3 * 398600.4418 * 6378.137_f64.powi(2),
    }
}

fn kepler() -> J2Coefficients {
    J2Coefficients {
        mu_km3_s2: 398600.4418,
        k_km5_s2: 0.0,
    }
}

#[test]
fn a_circular_orbit_closes_after_one_period() {
    let f = kepler();
    let a: f64 = 8946.5;
    let v = (f.mu_km3_s2 / a).sqrt();
    let period = 2.0 * std::f64::consts::PI * (a.powi(3) / f.mu_km3_s2).sqrt();
    let out = integrate(&f, &[a, 0.0, 0.0, 0.0, v, 0.0], period, 1e-13).unwrap();
    assert!((out.y[0] - a).abs() < 1e-6, "{:?}", out.y);
    assert!(out.y[1].abs() < 1e-6, "{:?}", out.y);
    assert!((out.y[4] - v).abs() < 1e-9, "{:?}", out.y);
    // More than a radian per step at order 19 or so.
    assert!(out.steps < 12, "{} steps", out.steps);
}

#[test]
fn forward_then_back_returns_to_the_start() {
    let f = earth_j2();
    let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
    let there = integrate(&f, &y0, 30000.0, 1e-13).unwrap();
    let back = integrate(&f, &there.y, -30000.0, 1e-13).unwrap();
    for (got, want) in back.y.iter().zip(y0) {
        assert!((got - want).abs() < 1e-7, "{:?}", back.y);
    }
}

#[test]
fn the_series_of_a_circular_orbit_is_the_cosine_and_sine_series() {
    // x = a cos(n t), y = a sin(n t): x_k = a (-1)^(k/2) n^k / k! for even k, 0 odd.
    let f = kepler();
    let a: f64 = 7000.0;
    let nm = (f.mu_km3_s2 / a.powi(3)).sqrt();
    let sr = series(
        &mut Work::<20, 40>::new(),
        Portable,
        &f,
        &[a, 0.0, 0.0, 0.0, a * nm, 0.0],
        18,
    );
    let mut fact = 1.0;
    for k in 0..=18 {
        if k > 0 {
            fact *= k as f64;
        }
        let mag = a * nm.powi(k as i32) / fact;
        let (cx, sy) = match k % 4 {
            0 => (mag, 0.0),
            1 => (0.0, mag),
            2 => (-mag, 0.0),
            _ => (0.0, -mag),
        };
        // What each term adds over a radian of orbit (t = 1/n), against the radius.
        let unit = a * nm.powi(k as i32);
        assert!(
            (sr.c[0][k] - cx).abs() <= 1e-15 * unit,
            "x_{k}: {}",
            sr.c[0][k]
        );
        assert!(
            (sr.c[1][k] - sy).abs() <= 1e-15 * unit,
            "y_{k}: {}",
            sr.c[1][k]
        );
    }
}

#[test]
fn the_series_starts_with_the_j2_acceleration_and_its_rate() {
    // Against the closed form of the field, a(r) = -mu r / r^3 - k / r^5 (x (1 - 5 z^2/r^2),
    // y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)), and its rate along the motion d/dt a(r + v t)
    // at t = 0 (dual numbers), so that the velocity's series is v + a t + (G v) t^2 / 2.
    use num_dual::{Dual64, DualNum};
    let (mu, j2, radius): (f64, f64, f64) = (398600.4418, 1.08262668e-3, 6378.137);
    let f = J2Coefficients {
        mu_km3_s2: mu,
        k_km5_s2: 1.5 * j2 * mu * radius.powi(2),
    };
    let r = [5000.0, -3000.0, 4000.0];
    let v = [1.5, 5.0, -4.0];
    let closed = |p: [Dual64; 3]| -> [Dual64; 3] {
        let r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        let rn = r2.sqrt();
        let q = p[2] * p[2] / r2 * 5.0;
        let k5 = (r2 * r2 * rn).recip() * f.k_km5_s2;
        let m3 = (r2 * rn).recip() * mu;
        let one = Dual64::from_re(1.0);
        [
            -(p[0] * m3) - p[0] * (one - q) * k5,
            -(p[1] * m3) - p[1] * (one - q) * k5,
            -(p[2] * m3) - p[2] * (one * 3.0 - q) * k5,
        ]
    };
    let along = std::array::from_fn(|i| Dual64::new(r[i], v[i]));
    let a = closed(along);
    let norm = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    let (acc, jerk) = (a.map(|x| x.re), a.map(|x| x.eps));
    let sr = series(
        &mut Work::<16, 32>::new(),
        Portable,
        &f,
        &[r[0], r[1], r[2], v[0], v[1], v[2]],
        10,
    );
    for i in 0..3 {
        assert!(
            (sr.c[3 + i][1] - acc[i]).abs() <= 1e-15 * norm(acc),
            "a_{i}"
        );
        assert!(
            (sr.c[3 + i][2] - jerk[i] / 2.0).abs() <= 1e-13 * norm(jerk),
            "j_{i}"
        );
    }
}

#[test]
fn the_order_grows_as_the_tolerance_tightens() {
    assert_eq!(order_for(1e-12), 19);
    assert_eq!(order_for(1e-16), 23);
    assert_eq!(order_for(1e-3), 9);
}

#[test]
fn bad_starts_are_errors_not_nan() {
    let f = kepler();
    assert!(integrate(&f, &[0.0; 6], 100.0, 1e-12).is_err());
    assert!(integrate(&f, &[f64::NAN; 6], 100.0, 1e-12).is_err());
    assert!(integrate(&f, &[7000.0, 0.0, 0.0, 0.0, 7.0, 0.0], f64::INFINITY, 1e-12).is_err());
}

#[cfg(test)]
mod cost {
    use super::super::*;
    use super::earth_j2;

    /// The benchmark's propagation, for instruction counts under callgrind:
    /// `valgrind --tool=callgrind <lib test binary> --ignored --exact astro::taylor::tests::cost::propagations`.
    #[test]
    #[ignore]
    fn propagations() {
        let f = earth_j2();
        let a: f64 = 8946.5;
        let y0 = [a, 0.0, 0.0, 0.0, (f.mu_km3_s2 / a).sqrt(), 0.0];
        let mut steps = 0;
        for _ in 0..1000 {
            steps = std::hint::black_box(
                integrate(&f, std::hint::black_box(&y0), 20000.0, 1e-12).unwrap(),
            )
            .steps;
        }
        println!("steps {steps}");
    }
}

#[test]
fn the_avx_lanes_give_the_portable_lanes_bits() {
    // The same sums in the same order, wider: J2, forwards and back, bit for bit (on a
    // processor without AVX both runs take the portable lanes; the zonal series' own test
    // is beside it, in `force/zonal_series.rs`).
    let j2 = earth_j2();
    let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
    for (dt, tol) in [(30000.0, 1e-13), (-20000.0, 1e-10), (50000.0, 1e-15)] {
        let run = || integrate(&j2, &y0, dt, tol).unwrap();
        let (wide, narrow) = (run(), portable(run));
        assert_eq!(wide.steps, narrow.steps);
        assert_eq!(
            wide.y.map(f64::to_bits),
            narrow.y.map(f64::to_bits),
            "{dt} {tol}"
        );
    }
}

/// A work space reused after an integration of a higher order (more coefficients written)
/// and after one that failed gives the same flight, bit for bit, as a fresh one.
#[test]
fn a_reused_work_space_flies_as_a_fresh_one() {
    let f = earth_j2();
    let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
    // Orders 20 and 23 share their slots' size.
    assert_eq!(order_for(1e-13), 20);
    assert_eq!(order_for(1e-16), 23);
    let fresh = std::thread::spawn(move || integrate(&f, &y0, 30000.0, 1e-13).unwrap())
        .join()
        .unwrap();
    let reused = std::thread::spawn(move || {
        integrate(&f, &[7100.0, -50.0, 900.0, 1.0, 7.0, -2.0], 20000.0, 1e-16).unwrap();
        // Straight down into the Earth: it falls, and its space is not kept.
        assert!(integrate(&f, &[6500.0, 0.0, 0.0, -9.0, 0.1, 0.0], 3000.0, 1e-16).is_err());
        integrate(&f, &y0, 30000.0, 1e-13).unwrap()
    })
    .join()
    .unwrap();
    assert_eq!(fresh.steps, reused.steps);
    assert_eq!(fresh.y.map(f64::to_bits), reused.y.map(f64::to_bits));
}
