//! Lambert's problem by Izzo's method (Celestial Mechanics 2015), single and multiple
//! revolutions, with the orbit plane taken from a reference normal near and at 180 deg.
//!
//! Written here rather than taken from a crate because the engine needs what the crates
//! do not offer: a transfer plane fixed by the payload's angular momentum, which keeps
//! Hohmann-like (exactly 180 deg) transfers well defined, and typed errors for every
//! impossible input. The `lambert_izzo` crate serves as an independent check in tests.

use super::{AstroError, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Below this value of sin(transfer angle) the plane through r1 and r2 is taken from the
/// reference normal: the miss this can cause at r2 is below 2e-10 |r2|.
const DEGENERATE_SIN: f64 = 1e-10;
const MAX_ITERATIONS: u32 = 50;

/// Which way around the transfer plane the payload goes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ArcDirection {
    /// Same sense as the reference angular momentum `h` (need not be unit length).
    Prograde(Vec3),
    /// Opposite sense to the reference angular momentum.
    Retrograde(Vec3),
    /// Transfer angle <= 180 deg in whichever sense that gives; at exactly 180 deg the
    /// plane is taken from `plane` if given.
    Short {
        /// Optional reference normal used only when r1 and r2 are opposite.
        plane: Option<Vec3>,
    },
}

/// Which of the two multi-revolution solutions to take (ignored for zero revolutions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Branch {
    /// Izzo's left branch: the longer-period solution.
    #[default]
    Left,
    /// Izzo's right branch: the shorter-period solution.
    Right,
}

/// One Lambert problem: reach `r2_km` from `r1_km` in `tof_s` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambertProblem {
    /// Departure position, km.
    pub r1_km: Vec3,
    /// Arrival position, km.
    pub r2_km: Vec3,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// Sense of motion.
    pub direction: ArcDirection,
    /// Full revolutions before arrival.
    pub revs: u32,
    /// Branch for `revs > 0`.
    pub branch: Branch,
}

/// The velocities at both ends of a Lambert arc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambertSolution {
    /// Departure velocity, km/s.
    pub v1_km_s: Vec3,
    /// Arrival velocity, km/s.
    pub v2_km_s: Vec3,
    /// Transfer angle in [0, 2 pi) about the direction of motion, rad.
    pub transfer_angle_rad: f64,
    /// Householder iterations used.
    pub iterations: u32,
}

/// The dimensionless problem after the geometry is fixed.
struct Reduced {
    lambda: f64,
    t: f64,
}

/// Solves Lambert's problem to machine precision.
pub fn solve_lambert(p: &LambertProblem) -> Result<LambertSolution, AstroError> {
    let mu = p.mu_km3_s2;
    if !(p.tof_s > 0.0) || !p.tof_s.is_finite() {
        return Err(AstroError::NonPositiveTof { tof_s: p.tof_s });
    }
    if !(mu > 0.0) || !mu.is_finite() {
        return Err(AstroError::InvalidInput("mu must be positive"));
    }
    let r1n = p.r1_km.norm();
    let r2n = p.r2_km.norm();
    if !(r1n > 0.0 && r2n > 0.0 && r1n.is_finite() && r2n.is_finite()) {
        return Err(AstroError::InvalidInput(
            "positions must be finite and non-zero",
        ));
    }
    let ir1 = p.r1_km / r1n;
    let ir2 = p.r2_km / r2n;
    let cross = p.r1_km.cross(&p.r2_km);
    let sin_theta = cross.norm() / (r1n * r2n);
    let c = (p.r2_km - p.r1_km).norm();
    let s = 0.5 * (r1n + r2n + c);
    let ih = transfer_normal(&ir1, &ir2, &cross, sin_theta, &p.direction)?;
    let going_long = cross.dot(&ih) < 0.0;
    // lambda = sqrt(r1 r2) cos(theta/2) / s, with |cos(theta/2)| = |ir1 + ir2| / 2 (no
    // cancellation near 180 deg, where lambda -> 0).
    let lambda_abs = ((r1n * r2n).sqrt() / s * 0.5 * (ir1 + ir2).norm()).min(1.0);
    let lambda = if going_long { -lambda_abs } else { lambda_abs };
    let t = (2.0 * mu / (s * s * s)).sqrt() * p.tof_s;
    let red = Reduced { lambda, t };
    let (x, iterations) = solve_x(&red, p.revs, p.branch, p.tof_s)?;
    let it1 = ih.cross(&ir1).normalize();
    let it2 = ih.cross(&ir2).normalize();
    let gamma = (mu * s / 2.0).sqrt();
    let rho = (r1n - r2n) / c;
    let sigma = (1.0 - rho * rho).max(0.0).sqrt();
    let y = (1.0 - lambda * lambda + lambda * lambda * x * x).sqrt();
    let vr1 = gamma * ((lambda * y - x) - rho * (lambda * y + x)) / r1n;
    let vr2 = -gamma * ((lambda * y - x) + rho * (lambda * y + x)) / r2n;
    let vt = gamma * sigma * (y + lambda * x);
    let v1 = ir1 * vr1 + it1 * (vt / r1n);
    let v2 = ir2 * vr2 + it2 * (vt / r2n);
    if !v1.iter().chain(v2.iter()).all(|c| c.is_finite()) {
        return Err(AstroError::NoConvergence {
            what: "Lambert solver",
            iterations,
        });
    }
    let short = theta_short(&ir1, &ir2);
    let theta = if going_long { 2.0 * PI - short } else { short };
    Ok(LambertSolution {
        v1_km_s: v1,
        v2_km_s: v2,
        transfer_angle_rad: theta,
        iterations,
    })
}

/// The unsigned angle between two unit vectors, robust at 0 and 180 deg.
fn theta_short(ir1: &Vec3, ir2: &Vec3) -> f64 {
    2.0 * (0.5 * (ir1 - ir2).norm()).atan2(0.5 * (ir1 + ir2).norm())
}

/// The unit normal of the transfer plane, oriented along the direction of motion.
fn transfer_normal(
    ir1: &Vec3,
    ir2: &Vec3,
    cross: &Vec3,
    sin_theta: f64,
    direction: &ArcDirection,
) -> Result<Vec3, AstroError> {
    let (reference, sense) = match direction {
        ArcDirection::Prograde(h) => (Some(*h), 1.0),
        ArcDirection::Retrograde(h) => (Some(*h), -1.0),
        ArcDirection::Short { plane } => {
            if sin_theta >= DEGENERATE_SIN {
                return Ok(cross.normalize());
            }
            (*plane, 1.0)
        }
    };
    if sin_theta < DEGENERATE_SIN && ir1.dot(ir2) > 0.0 {
        return Err(AstroError::CoincidentPoints);
    }
    let reference = match reference {
        Some(h) if h.norm() > 0.0 && h.iter().all(|c| c.is_finite()) => h.normalize() * sense,
        _ => return Err(AstroError::AntiparallelWithoutPlane),
    };
    if sin_theta >= DEGENERATE_SIN {
        let n = cross.normalize();
        return Ok(if n.dot(&reference) >= 0.0 { n } else { -n });
    }
    // Opposite points: the plane is the reference plane, made to contain r1.
    let in_plane = reference - ir1 * reference.dot(ir1);
    if in_plane.norm() < 1e-8 {
        return Err(AstroError::AntiparallelWithoutPlane);
    }
    Ok(in_plane.normalize())
}

/// Finds Izzo's variable x for the requested revolutions and branch.
fn solve_x(red: &Reduced, revs: u32, branch: Branch, tof_s: f64) -> Result<(f64, u32), AstroError> {
    let lambda = red.lambda;
    let t = red.t;
    if revs == 0 {
        let t00 = lambda.acos() + lambda * (1.0 - lambda * lambda).sqrt();
        let t1 = 2.0 / 3.0 * (1.0 - lambda.powi(3));
        let x0 = if t >= t00 {
            -(t - t00) / (t - t00 + 4.0)
        } else if t <= t1 {
            t1 * (t1 - t) / (0.4 * (1.0 - lambda.powi(5)) * t) + 1.0
        } else {
            (t / t00).powf(std::f64::consts::LN_2 / (t1 / t00).ln()) - 1.0
        };
        return householder(lambda, t, x0, 0);
    }
    let m = revs as f64;
    let t_min = min_tof(lambda, revs)?;
    if t < t_min {
        let scale = tof_s / t;
        return Err(AstroError::NoSolutionForRevolutions {
            revs,
            tof_s,
            min_tof_s: t_min * scale,
        });
    }
    let x0 = match branch {
        Branch::Left => {
            let tmp = ((m * PI + PI) / (8.0 * t)).powf(2.0 / 3.0);
            (tmp - 1.0) / (tmp + 1.0)
        }
        Branch::Right => {
            let tmp = ((8.0 * t) / (m * PI)).powf(2.0 / 3.0);
            (tmp - 1.0) / (tmp + 1.0)
        }
    };
    householder(lambda, t, x0, revs)
}

/// The smallest dimensionless time of flight that allows `revs` revolutions.
fn min_tof(lambda: f64, revs: u32) -> Result<f64, AstroError> {
    let mut x = 0.0;
    let mut t_min = tof_of_x(lambda, x, revs);
    for _ in 0..MAX_ITERATIONS {
        let (d1, d2, d3) = tof_derivatives(lambda, x, t_min);
        if d1 == 0.0 {
            return Ok(t_min);
        }
        let x_new = x - d1 * d2 / (d2 * d2 - d1 * d3 / 2.0);
        let step = (x_new - x).abs();
        x = x_new;
        t_min = tof_of_x(lambda, x, revs);
        if step < 1e-13 {
            return Ok(t_min);
        }
    }
    Err(AstroError::NoConvergence {
        what: "Lambert minimum-time search",
        iterations: MAX_ITERATIONS,
    })
}

/// Householder's fourth-order iteration on T(x) = t.
fn householder(lambda: f64, t: f64, mut x: f64, revs: u32) -> Result<(f64, u32), AstroError> {
    for it in 1..=MAX_ITERATIONS {
        let tof = tof_of_x(lambda, x, revs);
        let (d1, d2, d3) = tof_derivatives(lambda, x, tof);
        let delta = tof - t;
        let d1sq = d1 * d1;
        let x_new = x - delta * (d1sq - delta * d2 / 2.0)
            / (d1 * (d1sq - delta * d2) + d3 * delta * delta / 6.0);
        if !x_new.is_finite() {
            break;
        }
        let step = (x_new - x).abs();
        x = x_new;
        // Fourth-order convergence: a step of 1e-11 leaves an error far below 1 ulp.
        if step < 1e-11 {
            return Ok((x, it));
        }
    }
    Err(AstroError::NoConvergence {
        what: "Lambert solver",
        iterations: MAX_ITERATIONS,
    })
}

/// First three derivatives of T with respect to x (Izzo eq. 22).
fn tof_derivatives(lambda: f64, x: f64, t: f64) -> (f64, f64, f64) {
    let l2 = lambda * lambda;
    let l3 = l2 * lambda;
    let umx2 = 1.0 - x * x;
    let y = (1.0 - l2 * umx2).sqrt();
    let y2 = y * y;
    let y3 = y2 * y;
    let d1 = (3.0 * t * x - 2.0 + 2.0 * l3 * x / y) / umx2;
    let d2 = (3.0 * t + 5.0 * x * d1 + 2.0 * (1.0 - l2) * l3 / y3) / umx2;
    let d3 = (7.0 * x * d2 + 8.0 * d1 - 6.0 * (1.0 - l2) * l2 * l3 * x / (y3 * y2)) / umx2;
    (d1, d2, d3)
}

/// Dimensionless time of flight T(x) for `revs` revolutions: Battin's series near the
/// parabola, Lagrange's form close to it, Lancaster's form elsewhere.
fn tof_of_x(lambda: f64, x: f64, revs: u32) -> f64 {
    let m = revs as f64;
    let dist = (x - 1.0).abs();
    if dist < 0.2 && dist > 0.01 {
        let a = 1.0 / (1.0 - x * x);
        return if a > 0.0 {
            let alfa = 2.0 * x.acos();
            let mut beta = 2.0 * (lambda * lambda / a).sqrt().asin();
            if lambda < 0.0 {
                beta = -beta;
            }
            a * a.sqrt() * ((alfa - alfa.sin()) - (beta - beta.sin()) + 2.0 * PI * m) / 2.0
        } else {
            let alfa = 2.0 * x.acosh();
            let mut beta = 2.0 * (-lambda * lambda / a).sqrt().asinh();
            if lambda < 0.0 {
                beta = -beta;
            }
            -a * (-a).sqrt() * ((beta - beta.sinh()) - (alfa - alfa.sinh())) / 2.0
        };
    }
    let k = lambda * lambda;
    let e = x * x - 1.0;
    let rho = e.abs();
    let z = (1.0 + k * e).sqrt();
    if dist < 0.01 {
        let eta = z - lambda * x;
        let s1 = 0.5 * (1.0 - lambda - x * eta);
        let q = 4.0 / 3.0 * hypergeometric_f(s1);
        return (eta.powi(3) * q + 4.0 * lambda * eta) / 2.0 + m * PI / rho.powf(1.5);
    }
    let y = rho.sqrt();
    let g = x * z - lambda * e;
    let d = if e < 0.0 {
        m * PI + g.clamp(-1.0, 1.0).acos()
    } else {
        let f = y * (z - lambda * x);
        (f + g).ln()
    };
    (x - lambda * z - d / y) / e
}

/// The hypergeometric function 2F1(3, 1; 5/2; z) by its series (|z| small here).
fn hypergeometric_f(z: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    for j in 0..200 {
        let jf = j as f64;
        term *= (3.0 + jf) * (1.0 + jf) / (2.5 + jf) * z / (jf + 1.0);
        sum += term;
        if term.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    sum
}
