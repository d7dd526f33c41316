//! The state transition matrix of exact two-body motion in closed form: Goodyear's
//! universal functions and their derivatives, d(state at t0 + dt) / d(state at t0).

use super::AstroError;
use super::elements::State;
use nalgebra::{Matrix3, Matrix6, SMatrix};

const MAX_ITERATIONS: u32 = 60;

/// The 6 x 6 state transition matrix of Kepler motion from `state` over `dt_s` (either
/// sign): rows and columns are (r, v) in km and km/s.
///
/// The motion is r(t) = f r0 + g v0, v(t) = f' r0 + g' v0, where f, g, f', g' are
/// functions of the universal anomaly s and of three scalars of the initial state: r0,
/// sigma0 = r0 . v0 and beta = 2 mu / r0 - v0^2. s solves Kepler's equation
/// dt = r0 U1 + sigma0 U2 + mu U3, so its derivative follows from the implicit function
/// theorem; every derivative below is exact, and the matrix is exact to round-off.
pub fn kepler_stm(state: &State, dt_s: f64, mu_km3_s2: f64) -> Result<Matrix6<f64>, AstroError> {
    if !dt_s.is_finite() || !(mu_km3_s2 > 0.0) {
        return Err(AstroError::InvalidInput(
            "transition matrix over a non-finite time or with a non-positive mu",
        ));
    }
    if dt_s == 0.0 {
        return Ok(Matrix6::identity());
    }
    let mu = mu_km3_s2;
    let (r0v, v0v) = (&state.r_km, &state.v_km_s);
    let r0 = r0v.norm();
    if !(r0 > 0.0) || !r0.is_finite() || !v0v.norm_squared().is_finite() {
        return Err(AstroError::InvalidInput(
            "state with zero or non-finite radius",
        ));
    }
    let sigma0 = r0v.dot(v0v);
    let beta = 2.0 * mu / r0 - v0v.norm_squared();
    let s = solve_universal(r0, sigma0, beta, dt_s, mu)?;
    let u = universal(s, beta);

    // Derivatives with respect to the parameters p = (r0, sigma0, beta).
    // dU_n/ds = U_{n-1} (dU_0/ds = -beta U_1); dU_n/dbeta = (n U_{n+2} - s U_{n+1}) / 2.
    let du_ds = [-beta * u[1], u[0], u[1], u[2]];
    let du_db = |n: usize| (n as f64 * u[n + 2] - s * u[n + 1]) / 2.0;
    let r = r0 * u[0] + sigma0 * u[1] + mu * u[2];
    // Kepler's equation F(s, p) = 0: ds/dp = -(dF/dp) / (dF/ds), dF/ds = r.
    let df_dp = [
        u[1],
        u[2],
        r0 * du_db(1) + sigma0 * du_db(2) + mu * du_db(3),
    ];
    let ds: [f64; 3] = std::array::from_fn(|k| -df_dp[k] / r);
    // Total derivatives of U_0 .. U_3 with respect to p.
    let du: [[f64; 3]; 4] = std::array::from_fn(|n| {
        let mut d: [f64; 3] = std::array::from_fn(|k| du_ds[n] * ds[k]);
        d[2] += du_db(n);
        d
    });
    let e = |k: usize| -> [f64; 3] { std::array::from_fn(|j| if j == k { 1.0 } else { 0.0 }) };
    let comb = |terms: &[(f64, [f64; 3])]| -> [f64; 3] {
        std::array::from_fn(|k| terms.iter().map(|(c, d)| c * d[k]).sum())
    };
    let dr = comb(&[
        (u[0], e(0)),
        (u[1], e(1)),
        (r0, du[0]),
        (sigma0, du[1]),
        (mu, du[2]),
    ]);
    let f = 1.0 - mu * u[2] / r0;
    let g = r0 * u[1] + sigma0 * u[2];
    let fdot = -mu * u[1] / (r * r0);
    let gdot = 1.0 - mu * u[2] / r;
    let d_f = comb(&[(-mu / r0, du[2]), (mu * u[2] / (r0 * r0), e(0))]);
    let d_g = comb(&[(u[1], e(0)), (u[2], e(1)), (r0, du[1]), (sigma0, du[2])]);
    let d_fdot = comb(&[
        (-mu / (r * r0), du[1]),
        (mu * u[1] / (r * r * r0), dr),
        (mu * u[1] / (r * r0 * r0), e(0)),
    ]);
    let d_gdot = comb(&[(-mu / r, du[2]), (mu * u[2] / (r * r), dr)]);

    // dp/dx0, a 3 x 6 matrix: r0 = |r|, sigma0 = r . v, beta = 2 mu / |r| - v . v.
    let mut jp = SMatrix::<f64, 3, 6>::zeros();
    for i in 0..3 {
        jp[(0, i)] = r0v[i] / r0;
        jp[(1, i)] = v0v[i];
        jp[(1, 3 + i)] = r0v[i];
        jp[(2, i)] = -2.0 * mu * r0v[i] / (r0 * r0 * r0);
        jp[(2, 3 + i)] = -2.0 * v0v[i];
    }
    let grad =
        |d: [f64; 3]| -> SMatrix<f64, 1, 6> { nalgebra::RowVector3::new(d[0], d[1], d[2]) * jp };
    let (gf, gg, gfd, ggd) = (grad(d_f), grad(d_g), grad(d_fdot), grad(d_gdot));
    let mut phi = Matrix6::zeros();
    let id = Matrix3::identity();
    phi.fixed_view_mut::<3, 3>(0, 0).copy_from(&(id * f));
    phi.fixed_view_mut::<3, 3>(0, 3).copy_from(&(id * g));
    phi.fixed_view_mut::<3, 3>(3, 0).copy_from(&(id * fdot));
    phi.fixed_view_mut::<3, 3>(3, 3).copy_from(&(id * gdot));
    let top = r0v * gf + v0v * gg;
    let bottom = r0v * gfd + v0v * ggd;
    let mut upper = phi.fixed_view_mut::<3, 6>(0, 0);
    upper += top;
    let mut lower = phi.fixed_view_mut::<3, 6>(3, 0);
    lower += bottom;
    Ok(phi)
}

/// Goodyear's universal functions U_0 .. U_5 of the anomaly `s` for beta = 2 mu / r - v^2:
/// U_n = s^n c_n(beta s^2), with the Stumpff functions c_n.
fn universal(s: f64, beta: f64) -> [f64; 6] {
    let z = beta * s * s;
    let c = stumpff_c(z);
    let mut u = [0.0; 6];
    let mut p = 1.0;
    for n in 0..6 {
        u[n] = p * c[n];
        p *= s;
    }
    u
}

/// The Stumpff functions c_0 .. c_5 of z: a series near zero, closed forms and the
/// recurrence c_{n+2} = (1/n! - c_n) / z elsewhere.
fn stumpff_c(z: f64) -> [f64; 6] {
    if z.abs() < 0.5 {
        let mut c = [0.0; 6];
        for (n, cn) in c.iter_mut().enumerate() {
            // sum over k of (-z)^k / (n + 2k)!
            let mut term = 1.0 / factorial(n);
            let mut k = 0.0;
            for _ in 0..20 {
                *cn += term;
                let m = n as f64 + 2.0 * k;
                term *= -z / ((m + 1.0) * (m + 2.0));
                k += 1.0;
            }
        }
        return c;
    }
    let (c0, c1) = if z > 0.0 {
        let w = z.sqrt();
        (w.cos(), w.sin() / w)
    } else {
        let w = (-z).sqrt();
        (w.cosh(), w.sinh() / w)
    };
    let c2 = (1.0 - c0) / z;
    let c3 = (1.0 - c1) / z;
    let c4 = (0.5 - c2) / z;
    let c5 = (1.0 / 6.0 - c3) / z;
    [c0, c1, c2, c3, c4, c5]
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// The universal anomaly s after `dt_s`, by Laguerre's iteration on
/// F(s) = r0 U1 + sigma0 U2 + mu U3 - dt (F' = r > 0, so F is monotonic).
fn solve_universal(r0: f64, sigma0: f64, beta: f64, dt_s: f64, mu: f64) -> Result<f64, AstroError> {
    // Start from the mean anomaly on an ellipse (dE = sqrt(beta) s), from dt / r0 otherwise.
    let mut s = if beta > 0.0 {
        let n = beta * beta.sqrt() / mu;
        n * dt_s / beta.sqrt()
    } else {
        dt_s / r0
    };
    let lag: f64 = 5.0;
    for _ in 0..MAX_ITERATIONS {
        let u = universal(s, beta);
        let f = r0 * u[1] + sigma0 * u[2] + mu * u[3] - dt_s;
        let d1 = r0 * u[0] + sigma0 * u[1] + mu * u[2];
        let d2 = sigma0 * u[0] + (mu - beta * r0) * u[1];
        let disc = ((lag - 1.0).powi(2) * d1 * d1 - lag * (lag - 1.0) * f * d2)
            .abs()
            .sqrt();
        let step = -lag * f / (d1 + d1.signum() * disc);
        s += step;
        if !s.is_finite() {
            break;
        }
        if step.abs() <= 1e-13 * s.abs().max(1e-300) {
            return Ok(s);
        }
    }
    Err(AstroError::NoConvergence {
        what: "the universal Kepler equation of the transition matrix",
        iterations: MAX_ITERATIONS,
    })
}

/// The rotation from the inertial frame into the RSW frame of `state` (R = r / |r|,
/// W = h / |h|, S = W x R): rows R, S, W.
pub fn rsw_rotation(state: &State) -> Matrix3<f64> {
    let r_hat = state.r_km.normalize();
    let w_hat = state.r_km.cross(&state.v_km_s).normalize();
    let s_hat = w_hat.cross(&r_hat);
    Matrix3::from_rows(&[r_hat.transpose(), s_hat.transpose(), w_hat.transpose()])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::astro::Vec3;
    use crate::astro::kepler::propagate;

    const MU: f64 = 398_600.441_8;

    fn fd_stm(s: &State, dt: f64) -> Matrix6<f64> {
        let mut phi = Matrix6::zeros();
        for j in 0..6 {
            let h = if j < 3 { 1e-4 } else { 1e-7 };
            let mut plus = *s;
            let mut minus = *s;
            if j < 3 {
                plus.r_km[j] += h;
                minus.r_km[j] -= h;
            } else {
                plus.v_km_s[j - 3] += h;
                minus.v_km_s[j - 3] -= h;
            }
            let a = propagate(&plus, dt, MU).unwrap();
            let b = propagate(&minus, dt, MU).unwrap();
            for i in 0..3 {
                phi[(i, j)] = (a.r_km[i] - b.r_km[i]) / (2.0 * h);
                phi[(3 + i, j)] = (a.v_km_s[i] - b.v_km_s[i]) / (2.0 * h);
            }
        }
        phi
    }

    fn check_against_fd(s: State, dt: f64) {
        let phi = kepler_stm(&s, dt, MU).unwrap();
        let fd = fd_stm(&s, dt);
        // Compare block by block, relative to each block's size.
        for (i0, j0) in [(0, 0), (0, 3), (3, 0), (3, 3)] {
            let a = phi.fixed_view::<3, 3>(i0, j0);
            let b = fd.fixed_view::<3, 3>(i0, j0);
            let err = (a - b).norm() / b.norm().max(1e-12);
            assert!(err < 2e-6, "block ({i0},{j0}) off by {err:e} for dt {dt}");
        }
    }

    #[test]
    fn matches_finite_differences_of_exact_propagation() {
        let ellipse = State {
            r_km: Vec3::new(7000.0, -1200.0, 300.0),
            v_km_s: Vec3::new(1.1, 7.3, 1.9),
        };
        for dt in [60.0, 3000.0, -4000.0, 20_000.0, 250_000.0] {
            check_against_fd(ellipse, dt);
        }
        let hyperbola = State {
            r_km: Vec3::new(8000.0, 0.0, 0.0),
            v_km_s: Vec3::new(0.5, 11.0, 0.7),
        };
        for dt in [500.0, 20_000.0, -3000.0] {
            check_against_fd(hyperbola, dt);
        }
        let eccentric = State {
            r_km: Vec3::new(6700.0, 0.0, 0.0),
            v_km_s: Vec3::new(0.0, 10.6, 0.4),
        };
        check_against_fd(eccentric, 150_000.0);
    }

    #[test]
    fn matches_clohessy_wiltshire_on_a_circular_orbit() {
        let a = 8946.5;
        let n = (MU / (a * a * a)).sqrt();
        let vc = (MU / a).sqrt();
        let s0 = State {
            r_km: Vec3::new(a, 0.0, 0.0),
            v_km_s: Vec3::new(0.0, vc, 0.0),
        };
        for t in [500.0, 5000.0, 20_000.0] {
            let phi = kepler_stm(&s0, t, MU).unwrap();
            let s1 = propagate(&s0, t, MU).unwrap();
            // Into the rotating RSW frame: dx_rot = R dx, dv_rot = R (dv - w x dx).
            let to_rot = |st: &State| -> Matrix6<f64> {
                let rot = rsw_rotation(st);
                let w = st.r_km.cross(&st.v_km_s) / st.r_km.norm_squared();
                let wx = w.cross_matrix();
                let mut m = Matrix6::zeros();
                m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
                m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
                m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rot * wx));
                m
            };
            let rot_phi = to_rot(&s1) * phi * to_rot(&s0).try_inverse().unwrap();
            let (sn, cn) = (n * t).sin_cos();
            #[rustfmt::skip]
            let cw = Matrix6::from_row_slice(&[
                4.0 - 3.0 * cn, 0.0, 0.0, sn / n, 2.0 * (1.0 - cn) / n, 0.0,
                6.0 * (sn - n * t), 1.0, 0.0, -2.0 * (1.0 - cn) / n, (4.0 * sn - 3.0 * n * t) / n, 0.0,
                0.0, 0.0, cn, 0.0, 0.0, sn / n,
                3.0 * n * sn, 0.0, 0.0, cn, 2.0 * sn, 0.0,
                -6.0 * n * (1.0 - cn), 0.0, 0.0, -2.0 * sn, 4.0 * cn - 3.0, 0.0,
                0.0, 0.0, -n * sn, 0.0, 0.0, cn,
            ]);
            let err = (rot_phi - cw).abs().max();
            assert!(
                err < 1e-9 * cw.abs().max(),
                "CW differs by {err:e} at t = {t}"
            );
        }
    }

    #[test]
    fn a_full_period_of_a_circle_is_the_secular_drift_alone() {
        // After one period every element returns, except the along-track drift that a
        // change of energy makes: d(s)/d(v_s) = -3 T (the CW term 4 sin - 3 n t at 2 pi).
        let a = 12_000.0;
        let vc = (MU / a).sqrt();
        let period = std::f64::consts::TAU * (a * a * a / MU).sqrt();
        let s0 = State {
            r_km: Vec3::new(a, 0.0, 0.0),
            v_km_s: Vec3::new(0.0, vc, 0.0),
        };
        let phi = kepler_stm(&s0, period, MU).unwrap();
        assert!((phi[(1, 4)] + 3.0 * period).abs() < 1e-6 * period);
        assert!((phi[(0, 0)] - 1.0).abs() < 1e-9);
        assert!((phi[(2, 2)] - 1.0).abs() < 1e-9);
    }

    #[test]
    fn refuses_what_is_not_a_state() {
        let bad = State {
            r_km: Vec3::zeros(),
            v_km_s: Vec3::new(0.0, 1.0, 0.0),
        };
        assert!(kepler_stm(&bad, 10.0, MU).is_err());
        assert!(kepler_stm(&bad, f64::NAN, MU).is_err());
    }
}
