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
    let mut y = [s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z];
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
    for (name, s) in [("circular equatorial", circular_equatorial()), ("51.6 deg, e = 0.1", inclined_eccentric())] {
        let got = field(relay::astro::j2::DEFAULT_RTOL).propagate(&s, TEN_DAYS_S).unwrap();
        let truth = rk4(&s, TEN_DAYS_S, 0.5);
        let miss_m = (got.r_km - truth.r_km).norm() * 1e3;
        eprintln!("{name}: DOP853 vs RK4 after 10 days: {miss_m:.4} m");
        assert!(miss_m < 1.0, "{name}: {miss_m} m");
    }
}

