//! Exact two-body propagation: eccentric-anomaly difference for ellipses and universal
//! variables for hyperbolic and near-parabolic orbits, forward or backward in time.

use super::elements::State;
use super::{AstroError, Vec3};
use std::f64::consts::TAU;

/// Above this value of `alpha * r0` (= 2 - r0 v0^2 / mu) the orbit is treated with the
/// eccentric-anomaly form; below it (e close to 1 or open orbits) with universal variables.
const ELLIPTIC_ALPHA_R0: f64 = 1e-4;
const MAX_ITERATIONS: u32 = 60;

/// Propagates `state` by `dt_s` seconds (negative goes backward) along its Kepler orbit.
///
/// Elliptic motion is reduced modulo the period first, so many revolutions cost no
/// precision beyond that of the period itself.
pub fn propagate(state: &State, dt_s: f64, mu_km3_s2: f64) -> Result<State, AstroError> {
    if !dt_s.is_finite() {
        return Err(AstroError::InvalidInput("propagation time must be finite"));
    }
    if dt_s == 0.0 {
        return Ok(*state);
    }
    let r0v = &state.r_km;
    let v0v = &state.v_km_s;
    let r0 = r0v.norm();
    if !(r0 > 0.0) || !r0.is_finite() || !v0v.norm_squared().is_finite() {
        return Err(AstroError::InvalidInput(
            "state with zero or non-finite radius",
        ));
    }
    let sqrt_mu = mu_km3_s2.sqrt();
    let alpha = 2.0 / r0 - v0v.norm_squared() / mu_km3_s2;
    let sigma0 = r0v.dot(v0v) / sqrt_mu;
    let (f, g, fdot, gdot) = if alpha * r0 > ELLIPTIC_ALPHA_R0 {
        elliptic_fg(r0, sigma0, alpha, dt_s, sqrt_mu)?
    } else {
        universal_fg(r0, sigma0, alpha, dt_s, sqrt_mu)?
    };
    Ok(State {
        r_km: r0v * f + v0v * g,
        v_km_s: r0v * fdot + v0v * gdot,
    })
}

/// Lagrange coefficients from the eccentric-anomaly change `x` solving
/// `n dt = x - (e cos E0) sin x + (e sin E0)(1 - cos x)`.
fn elliptic_fg(
    r0: f64,
    sigma0: f64,
    alpha: f64,
    dt_s: f64,
    sqrt_mu: f64,
) -> Result<(f64, f64, f64, f64), AstroError> {
    let a = 1.0 / alpha;
    let sqrt_a = a.sqrt();
    let n = sqrt_mu / (a * sqrt_a);
    let ec = 1.0 - r0 * alpha;
    let es = sigma0 / sqrt_a;
    let m_full = n * dt_s;
    // Reduce modulo one revolution into [-pi, pi] (a truncating cast is far cheaper than
    // libm's round here, and exact for any realistic number of revolutions).
    let mut m = m_full - TAU * ((m_full / TAU) as i64 as f64);
    if m > std::f64::consts::PI {
        m -= TAU;
    } else if m < -std::f64::consts::PI {
        m += TAU;
    }
    // Halley's iteration from x = m (exact for a circle); if that is slow (high e), restart
    // from Danby's starter on the classical Kepler equation.
    let (_x, s, c) = match halley_delta_e(m, m, ec, es) {
        Some(v) => v,
        None => {
            let e0 = es.atan2(ec);
            let mean1 = e0 - es + m;
            let mean1_w = mean1 - TAU * (mean1 / TAU).round();
            let guess = mean1_w + 0.85 * ec.hypot(es) * mean1_w.sin().signum() - e0;
            let guess = guess - TAU * ((guess - m) / TAU).round();
            halley_delta_e(guess, m, ec, es).ok_or(AstroError::NoConvergence {
                what: "Kepler's equation",
                iterations: MAX_ITERATIONS,
            })?
        }
    };
    // 1 - cos x carries an absolute error of 1 ulp, which is what f and g need.
    let omc = 1.0 - c;
    let r = a * (1.0 - ec * c + es * s);
    let f = 1.0 - a / r0 * omc;
    let g = (a * sigma0 * omc + r0 * sqrt_a * s) / sqrt_mu;
    let fdot = -(sqrt_mu * sqrt_a) / (r * r0) * s;
    let gdot = 1.0 - a / r * omc;
    Ok((f, g, fdot, gdot))
}

/// Halley's iteration on the eccentric-anomaly difference form of Kepler's equation.
/// Returns x with its sine and cosine, or None if it has not converged in 12 steps.
///
/// The sine and cosine of x = x0 + d come from those of x0 and short Taylor series in d
/// while |d| < 0.3, so a propagation costs one libm `sin_cos` in the common case.
fn halley_delta_e(x0: f64, m: f64, ec: f64, es: f64) -> Option<(f64, f64, f64)> {
    let (s0, c0) = x0.sin_cos();
    let mut d = 0.0f64;
    let (mut s, mut c) = (s0, c0);
    for k in 0..12 {
        if k > 0 {
            let (sd, cd) = if d.abs() < 0.3 {
                small_sin_cos(d)
            } else {
                d.sin_cos()
            };
            s = s0 * cd + c0 * sd;
            c = c0 * cd - s0 * sd;
        }
        let x = x0 + d;
        let fx = x - ec * s + es * (1.0 - c) - m;
        let d1 = 1.0 - ec * c + es * s;
        let d2 = ec * s + es * c;
        let dx = -fx * d1 / (d1 * d1 - 0.5 * fx * d2);
        d += dx;
        // Cubic convergence: after a step of 1e-6 the error is ~1e-18 (times a constant
        // that stays below ~40 for e <= 0.9), and the sine and cosine at the new x follow
        // from a second-order update (error dx^3 / 6 < 2e-19).
        if dx.abs() <= 1e-6 {
            let h = 0.5 * dx * dx;
            return Some((x0 + d, s + c * dx - s * h, c - s * dx - c * h));
        }
    }
    None
}

/// sin and cos of |d| < 0.3 by Taylor series (truncation below 1e-19).
#[inline]
fn small_sin_cos(d: f64) -> (f64, f64) {
    const S: [f64; 7] = [
        1.0,
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
    ];
    const C: [f64; 8] = [
        1.0,
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
    ];
    let d2 = d * d;
    let sin = d * S.iter().rev().fold(0.0f64, |acc, k| acc * d2 + k);
    let cos = C.iter().rev().fold(0.0f64, |acc, k| acc * d2 + k);
    (sin, cos)
}

/// Stumpff functions c2(psi), c3(psi), by series near zero and closed forms elsewhere.
pub(crate) fn stumpff(psi: f64) -> (f64, f64) {
    if psi.abs() < 0.1 {
        let (mut c2, mut c3) = (0.0, 0.0);
        let mut t2 = 0.5; // (-psi)^k / (2k+2)!
        let mut t3 = 1.0 / 6.0; // (-psi)^k / (2k+3)!
        for k in 0..12 {
            c2 += t2;
            c3 += t3;
            let kf = k as f64;
            t2 *= -psi / ((2.0 * kf + 3.0) * (2.0 * kf + 4.0));
            t3 *= -psi / ((2.0 * kf + 4.0) * (2.0 * kf + 5.0));
        }
        (c2, c3)
    } else if psi > 0.0 {
        let s = psi.sqrt();
        let h = (0.5 * s).sin();
        (2.0 * h * h / psi, (s - s.sin()) / (s * psi))
    } else {
        let s = (-psi).sqrt();
        let h = (0.5 * s).sinh();
        (2.0 * h * h / -psi, (s.sinh() - s) / (s * -psi))
    }
}

/// Lagrange coefficients by the universal variable chi, Laguerre-Conway iteration.
fn universal_fg(
    r0: f64,
    sigma0: f64,
    alpha: f64,
    dt_s: f64,
    sqrt_mu: f64,
) -> Result<(f64, f64, f64, f64), AstroError> {
    let target = sqrt_mu * dt_s;
    let mut chi = if alpha < 0.0 {
        let a = 1.0 / alpha;
        let sign = dt_s.signum();
        let num = -2.0 * sqrt_mu * sqrt_mu * alpha * dt_s;
        let den = sigma0 * sqrt_mu + sign * (-sqrt_mu * sqrt_mu * a).sqrt() * (1.0 - r0 * alpha);
        let guess = sign * (-a).sqrt() * (num / den).ln();
        if guess.is_finite() {
            guess
        } else {
            target / r0
        }
    } else {
        target / r0
    };
    let lag_n: f64 = 5.0;
    let mut converged = false;
    for _ in 0..MAX_ITERATIONS {
        let chi2 = chi * chi;
        let psi = alpha * chi2;
        let (c2, c3) = stumpff(psi);
        let t = sigma0 * chi2 * c2 + (1.0 - alpha * r0) * chi2 * chi * c3 + r0 * chi;
        let r = chi2 * c2 + sigma0 * chi * (1.0 - psi * c3) + r0 * (1.0 - psi * c2);
        let dr = sigma0 * (1.0 - psi * c2) + (1.0 - alpha * r0) * chi * (1.0 - psi * c3);
        let fx = t - target;
        let disc = ((lag_n - 1.0).powi(2) * r * r - lag_n * (lag_n - 1.0) * fx * dr)
            .abs()
            .sqrt();
        let dx = -lag_n * fx / (r + r.signum() * disc);
        chi += dx;
        // Laguerre-Conway converges cubically: a relative step of 1e-9 leaves < 1 ulp.
        if dx.abs() <= 1e-9 * chi.abs().max(1.0) {
            converged = true;
            break;
        }
    }
    if !converged || !chi.is_finite() {
        return Err(AstroError::NoConvergence {
            what: "universal Kepler equation",
            iterations: MAX_ITERATIONS,
        });
    }
    let chi2 = chi * chi;
    let psi = alpha * chi2;
    let (c2, c3) = stumpff(psi);
    let r = chi2 * c2 + sigma0 * chi * (1.0 - psi * c3) + r0 * (1.0 - psi * c2);
    let f = 1.0 - chi2 * c2 / r0;
    let g = dt_s - chi2 * chi * c3 / sqrt_mu;
    let fdot = sqrt_mu / (r * r0) * chi * (psi * c3 - 1.0);
    let gdot = 1.0 - chi2 * c2 / r;
    Ok((f, g, fdot, gdot))
}

/// Specific energy v^2/2 - mu/r of a state, km^2/s^2.
pub fn specific_energy_km2_s2(state: &State, mu_km3_s2: f64) -> f64 {
    0.5 * state.v_km_s.norm_squared() - mu_km3_s2 / state.r_km.norm()
}

/// Specific angular momentum r x v of a state, km^2/s.
pub fn angular_momentum_km2_s(state: &State) -> Vec3 {
    state.r_km.cross(&state.v_km_s)
}

/// The mean anomaly of a closed orbit's elements, in [0, 2 pi), rad.
pub fn mean_anomaly_rad(el: &super::elements::Elements) -> f64 {
    let (s, c) = el.nu_rad.sin_cos();
    let ecc_anom = ((1.0 - el.e * el.e).sqrt() * s).atan2(el.e + c);
    (ecc_anom - el.e * ecc_anom.sin()).rem_euclid(TAU)
}

/// The time from a closed orbit's elements to its next periapsis passage, in [0, P), s.
pub fn time_to_periapsis_s(el: &super::elements::Elements, mu_km3_s2: f64) -> f64 {
    let n = (mu_km3_s2 / el.a_km.powi(3)).sqrt();
    ((TAU - mean_anomaly_rad(el)) % TAU) / n
}

/// The smallest distance from the centre reached on the arc that starts at `state` and
/// lasts `tof_s` seconds (the periapsis if the arc passes it), km.
pub fn min_radius_on_arc_km(state: &State, tof_s: f64, mu_km3_s2: f64) -> Result<f64, AstroError> {
    let end = propagate(state, tof_s, mu_km3_s2)?;
    let ends = state.r_km.norm().min(end.r_km.norm());
    let el = super::elements::state_to_elements(state, mu_km3_s2)?;
    let passes_periapsis = if el.e < 1.0 {
        mean_anomaly_rad(&el) + tof_s * (mu_km3_s2 / el.a_km.powi(3)).sqrt() >= TAU
    } else {
        // Before periapsis the radial velocity is negative; the arc passes it if the
        // radial velocity at the end is positive.
        state.r_km.dot(&state.v_km_s) < 0.0 && end.r_km.dot(&end.v_km_s) > 0.0
    };
    Ok(if passes_periapsis {
        ends.min(el.rp_km())
    } else {
        ends
    })
}
