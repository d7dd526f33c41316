//! Taylor-series integration of the J2 equations of motion: the series by automatic
//! differentiation (recurrences on the series of each intermediate), Jorba and Zou's step.
//!
//! Written here because no Rust crate offers a Taylor integrator (heyoka, the reference
//! implementation, is C++ with an LLVM JIT). For the smooth, nearly circular orbits of a
//! relay network a series of order 15 or so steps about a radian of orbit at a time, where
//! DOP853 needs some fifty steps of twelve evaluations per orbit; that is what makes one J2
//! propagation cost about what a Kepler solve does.
//!
//! The series of the acceleration -x g, -y g, -z g_z is built from r2 = x^2 + y^2 + z^2 and
//! its powers r^-3, r^-5, r^-7: g = mu r^-3 + k (r^-5 - 5 z^2 r^-7) and g_z = g + 2 k r^-5,
//! with k = 1.5 J2 mu R^2.

use super::dop853::IntegrationError;

/// The highest order used (at tolerances down to about 1e-16).
pub const MAX_ORDER: usize = 20;
const LEN: usize = MAX_ORDER + 1;

/// The order for a relative tolerance `tol`: ceil(-ln(tol) / 2) + 1 (Jorba and Zou), so that
/// the step stays near the series' radius of convergence.
pub fn order_for(tol: f64) -> usize {
    let p = (-tol.ln() / 2.0).ceil() as isize + 1;
    p.clamp(8, MAX_ORDER as isize) as usize
}

/// The coefficients of the field: mu (km^3/s^2) and k = 1.5 J2 mu R^2 (km^5/s^2).
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// 1.5 J2 mu R^2, km^5/s^2.
    pub k_km5_s2: f64,
}

/// The Taylor series of the state over one step: `c[i][n]` is the n-th coefficient of
/// component i (x, y, z, vx, vy, vz) in powers of the time since the step's start.
struct Series {
    c: [[f64; LEN]; 6],
    order: usize,
}

impl Series {
    /// The state `h_s` after the series' origin (Horner).
    fn eval(&self, h_s: f64) -> [f64; 6] {
        std::array::from_fn(|i| {
            let c = &self.c[i];
            let mut acc = c[self.order];
            for n in (0..self.order).rev() {
                acc = acc * h_s + c[n];
            }
            acc
        })
    }
}

/// One Taylor series, kept both forwards and reversed, so that every Cauchy product
/// sum_j a_j b_{n-j} is a dot product of two contiguous slices (which vectorizes).
#[derive(Clone, Copy)]
struct Coefs {
    fwd: [f64; LEN],
    rev: [f64; LEN],
}

impl Coefs {
    const ZERO: Coefs = Coefs {
        fwd: [0.0; LEN],
        rev: [0.0; LEN],
    };

    fn set(&mut self, n: usize, v: f64) {
        self.fwd[n] = v;
        self.rev[MAX_ORDER - n] = v;
    }

    /// b_{n-j} for j in `from..=n`, as a slice in the order of j.
    fn reversed(&self, from: usize, n: usize) -> &[f64] {
        &self.rev[MAX_ORDER - n + from..]
    }
}

/// sum_j a_j b_j, four lanes at a time.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (ca, ra) = a.as_chunks::<4>();
    let (cb, rb) = b[..a.len()].as_chunks::<4>();
    let mut acc = [0.0; 4];
    for (x, y) in ca.iter().zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// The series of order `order` of the motion from `y0`.
///
fn series(f: &Field, y0: &[f64; 6], order: usize) -> Series {
    let mut x = [Coefs::ZERO; 6];
    for (i, xi) in x.iter_mut().enumerate() {
        xi.set(0, y0[i]);
    }
    let mut r2 = [0.0; LEN];
    // j r2_j, for the power recurrences.
    let mut jr2 = [0.0; LEN];
    let mut z2 = [0.0; LEN];
    // r^-3, r^-5 and r^-7 as powers of r2, so that all three follow from r2 at once.
    let mut w = [Coefs::ZERO; 3];
    let mut g = Coefs::ZERO;
    let mut gz = Coefs::ZERO;
    for n in 0..order {
        let (xx, yy, zz) = squares(&x, n);
        r2[n] = xx + yy + zz;
        z2[n] = zz;
        jr2[n] = n as f64 * r2[n];
        if n == 0 {
            let inv_r2 = 1.0 / r2[0];
            let w3 = inv_r2 * inv_r2.sqrt();
            w[0].set(0, w3);
            w[1].set(0, w3 * inv_r2);
            w[2].set(0, w3 * inv_r2 * inv_r2);
        } else {
            let p = powers(&r2, &jr2, &w, n);
            for (wk, pk) in w.iter_mut().zip(p) {
                wk.set(n, pk);
            }
        }
        // g = mu r^-3 + k (r^-5 - 5 z^2 r^-7), g_z = g + 2 k r^-5.
        let s = dot(&z2[..=n], w[2].reversed(0, n));
        let w5 = w[1].fwd[n];
        let gn = f.mu_km3_s2 * w[0].fwd[n] + f.k_km5_s2 * (w5 - 5.0 * s);
        g.set(n, gn);
        gz.set(n, gn + 2.0 * f.k_km5_s2 * w5);
        let a = accelerations(&x, &g, &gz, n);
        let inv = 1.0 / (n + 1) as f64;
        for i in 0..3 {
            let v = x[i + 3].fwd[n] * inv;
            x[i].set(n + 1, v);
            x[i + 3].set(n + 1, -a[i] * inv);
        }
    }
    Series {
        c: std::array::from_fn(|i| x[i].fwd),
        order,
    }
}

/// The n-th coefficients of x^2, y^2 and z^2.
#[inline(always)]
fn squares(x: &[Coefs; 6], n: usize) -> (f64, f64, f64) {
    let m = n + 1;
    (
        dot(&x[0].fwd[..m], x[0].reversed(0, n)),
        dot(&x[1].fwd[..m], x[1].reversed(0, n)),
        dot(&x[2].fwd[..m], x[2].reversed(0, n)),
    )
}

/// The n-th coefficients (n >= 1) of r2^alpha for alpha = -3/2, -5/2, -7/2, from
/// n r2_0 w_n = sum_{j=1..=n} ((alpha + 1) j - n) r2_j w_{n-j}.
#[inline(always)]
fn powers(r2: &[f64; LEN], jr2: &[f64; LEN], w: &[Coefs; 3], n: usize) -> [f64; 3] {
    let nf = n as f64;
    let scale = 1.0 / (nf * r2[0]);
    std::array::from_fn(|k| {
        let alpha1 = -0.5 - k as f64;
        let tail = w[k].reversed(1, n);
        (alpha1 * dot(&jr2[1..=n], tail) - nf * dot(&r2[1..=n], tail)) * scale
    })
}

/// The n-th coefficients of x g, y g and z g_z.
#[inline(always)]
fn accelerations(x: &[Coefs; 6], g: &Coefs, gz: &Coefs, n: usize) -> [f64; 3] {
    let m = n + 1;
    [
        dot(&x[0].fwd[..m], g.reversed(0, n)),
        dot(&x[1].fwd[..m], g.reversed(0, n)),
        dot(&x[2].fwd[..m], gz.reversed(0, n)),
    ]
}

/// The largest step for which the last two terms of the series stay below the tolerance
/// (Jorba and Zou's first step control), relative to the size of position and velocity.
fn step_size(sr: &Series, tol: f64) -> f64 {
    let p = sr.order;
    let size = |range: std::ops::Range<usize>, n: usize| {
        range.map(|i| sr.c[i][n].abs()).fold(0.0_f64, f64::max)
    };
    let (scale_r, scale_v) = (1.0 + size(0..3, 0), 1.0 + size(3..6, 0));
    let mut h = f64::INFINITY;
    for n in [p - 1, p] {
        let rel = (size(0..3, n) / scale_r).max(size(3..6, n) / scale_v);
        if rel > 0.0 {
            h = h.min((tol / rel).powf(1.0 / n as f64));
        }
    }
    h
}

/// What an integration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The state at the end.
    pub y: [f64; 6],
    /// Steps taken.
    pub steps: usize,
}

/// The largest number of steps one integration may take.
pub const MAX_STEPS: usize = 2_000_000;

/// Integrates the motion from `y0` (km, km/s) over `duration_s` (either sign), each step's
/// truncation held below `tol` relative to the size of position and velocity.
pub fn integrate(
    f: &Field,
    y0: &[f64; 6],
    duration_s: f64,
    tol: f64,
) -> Result<Outcome, IntegrationError> {
    let mut out = Outcome { y: *y0, steps: 0 };
    if !duration_s.is_finite() || y0.iter().any(|v| !v.is_finite()) {
        return Err(IntegrationError::NotFinite { t_s: 0.0 });
    }
    let order = order_for(tol);
    let dir = duration_s.signum();
    let mut t = 0.0;
    while (duration_s - t) * dir > 0.0 {
        if out.steps >= MAX_STEPS {
            return Err(IntegrationError::TooManySteps {
                steps: out.steps,
                t_s: t,
            });
        }
        let sr = series(f, &out.y, order);
        let h = step_size(&sr, tol);
        if h.is_nan() {
            return Err(IntegrationError::NotFinite { t_s: t });
        }
        let remaining = (duration_s - t).abs();
        let h = h.min(remaining);
        if h <= 16.0 * f64::EPSILON * t.abs().max(duration_s.abs() * 1e-3) && h < remaining {
            return Err(IntegrationError::StepTooSmall { t_s: t });
        }
        let y = sr.eval(dir * h);
        if y.iter().any(|v| !v.is_finite()) {
            return Err(IntegrationError::NotFinite { t_s: t });
        }
        out.y = y;
        out.steps += 1;
        t = if h == remaining {
            duration_s
        } else {
            t + dir * h
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kepler() -> Field {
        Field {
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
        // About a radian per step at order 16.
        assert!(out.steps < 12, "{} steps", out.steps);
    }

    #[test]
    fn forward_then_back_returns_to_the_start() {
        let f = Field {
            mu_km3_s2: 398600.4418,
            k_km5_s2: 1.5 * 1.08262668e-3 * 398600.4418 * 6378.137_f64.powi(2),
        };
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
        let sr = series(&f, &[a, 0.0, 0.0, 0.0, a * nm, 0.0], 18);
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
        // Against the closed forms of the field: a(r) and its gradient G(r), so that the
        // velocity's series is v + a t + (G v) t^2 / 2 + ...
        let field = super::super::j2::J2Field {
            mu_km3_s2: 398600.4418,
            j2: 1.08262668e-3,
            radius_km: 6378.137,
            rtol: 1e-12,
        };
        let f = Field {
            mu_km3_s2: field.mu_km3_s2,
            k_km5_s2: 1.5 * field.j2 * field.mu_km3_s2 * field.radius_km.powi(2),
        };
        let r = super::super::Vec3::new(5000.0, -3000.0, 4000.0);
        let v = super::super::Vec3::new(1.5, 5.0, -4.0);
        let sr = series(&f, &[r.x, r.y, r.z, v.x, v.y, v.z], 10);
        let acc = field.acceleration(&r);
        let jerk = field.gradient(&r) * v;
        for i in 0..3 {
            assert!(
                (sr.c[3 + i][1] - acc[i]).abs() <= 1e-15 * acc.norm(),
                "a_{i}"
            );
            assert!(
                (sr.c[3 + i][2] - jerk[i] / 2.0).abs() <= 1e-13 * jerk.norm(),
                "j_{i}"
            );
        }
    }

    #[test]
    fn the_order_grows_as_the_tolerance_tightens() {
        assert_eq!(order_for(1e-12), 15);
        assert_eq!(order_for(1e-16), 20);
        assert_eq!(order_for(1e-3), 8);
    }

    #[test]
    fn bad_starts_are_errors_not_nan() {
        let f = kepler();
        assert!(integrate(&f, &[0.0; 6], 100.0, 1e-12).is_err());
        assert!(integrate(&f, &[f64::NAN; 6], 100.0, 1e-12).is_err());
        assert!(integrate(&f, &[7000.0, 0.0, 0.0, 0.0, 7.0, 0.0], f64::INFINITY, 1e-12).is_err());
    }
}

#[cfg(test)]
mod cost {
    use super::*;

    /// The benchmark's propagation, for instruction counts under callgrind:
    /// `valgrind --tool=callgrind <lib test binary> --ignored --exact astro::taylor::cost::propagations`.
    #[test]
    #[ignore]
    fn propagations() {
        let f = Field {
            mu_km3_s2: 398600.4418,
            k_km5_s2: 1.5 * 1.08262668e-3 * 398600.4418 * 6378.137_f64.powi(2),
        };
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
