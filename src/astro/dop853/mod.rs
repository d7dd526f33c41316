//! DOP853: the explicit Runge-Kutta pair 8(5,3) of Dormand and Prince with Hairer's step
//! control and 7th-order dense output, for autonomous systems of fixed size.
//!
//! Written here rather than taken from a crate: the crates that offer DOP853 work on
//! heap vectors behind a generic system trait and store output as they go, while relay
//! integrates millions of short arcs of 6 (or 42, with the state transition matrix)
//! numbers, where a fixed-size stack state and no allocation per call decide the speed.
//! The method and its coefficients are Hairer's (`coefficients.rs`); the tests check the
//! coefficients' order conditions and the method's 8th-order convergence.

mod coefficients;

#[cfg(test)]
use coefficients::C;
use coefficients::{A, B, BHH, D4, D5, D6, D7, ER};

/// Relative and absolute tolerances of the local error, per component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (in the units of each component).
    pub atol: f64,
}

/// Why an integration stopped.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The work was interrupted (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
    /// The step budget ran out.
    #[error("the integrator took more than {steps} steps (at t = {t_s:.3} s)")]
    TooManySteps {
        /// Steps taken.
        steps: usize,
        /// Time reached, s.
        t_s: f64,
    },
    /// The step size fell below what the time's precision resolves.
    #[error(
        "the integrator's step became too small at t = {t_s:.3} s (a collision with the body?)"
    )]
    StepTooSmall {
        /// Time reached, s.
        t_s: f64,
    },
    /// The state stopped being finite.
    #[error("the integrated state is not finite at t = {t_s:.3} s")]
    NotFinite {
        /// Time reached, s.
        t_s: f64,
    },
    /// The body reached the surface (drag brought it down).
    #[error("the body fell to the Earth's surface {t_s:.3} s into the arc (drag brought it down)")]
    Fell {
        /// Time reached, s.
        t_s: f64,
    },
}

/// A right-hand side y' = f(y) of N components.
pub trait System<const N: usize> {
    /// Writes f(y) into `dy`.
    fn rhs(&self, y: &[f64; N], dy: &mut [f64; N]);

    /// How many leading components the step control watches (all by default; the state
    /// alone when the rest are variational equations, which need no more accuracy than
    /// the state's steps give them).
    fn controlled(&self) -> usize {
        N
    }
}

/// One accepted step with its dense-output polynomial (7th order in the step).
#[derive(Debug, Clone, PartialEq)]
pub struct DenseStep<const N: usize> {
    /// Time at the start of the step, s.
    pub t0_s: f64,
    /// Step, s (negative when integrating backwards).
    pub h_s: f64,
    cont: [[f64; N]; 8],
}

impl<const N: usize> DenseStep<N> {
    /// The interpolated state at `t_s` (within the step).
    pub fn eval(&self, t_s: f64) -> [f64; N] {
        let th = ((t_s - self.t0_s) / self.h_s).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let c = &self.cont;
        std::array::from_fn(|i| {
            c[0][i]
                + th * (c[1][i]
                    + th1
                        * (c[2][i]
                            + th * (c[3][i]
                                + th1
                                    * (c[4][i] + th * (c[5][i] + th1 * (c[6][i] + th * c[7][i]))))))
        })
    }

    /// Time at the end of the step, s.
    pub fn t1_s(&self) -> f64 {
        self.t0_s + self.h_s
    }
}

/// What an integration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integration<const N: usize> {
    /// The state at the end.
    pub y: [f64; N],
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of the right-hand side.
    pub evaluations: usize,
}

/// The largest number of steps one integration may take.
pub const MAX_STEPS: usize = 2_000_000;

// Hairer's default step-size control for DOP853.
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.333;
const FAC_MAX: f64 = 6.0;

/// Integrates y' = f(y) from `y0` over `duration_s` (either sign). With `dense`, every
/// accepted step's interpolant is pushed there (three more evaluations per step).
pub fn integrate<const N: usize, S: System<N>>(
    sys: &S,
    y0: &[f64; N],
    duration_s: f64,
    tol: StepTolerance,
    mut dense: Option<&mut Vec<DenseStep<N>>>,
) -> Result<Integration<N>, IntegrationError> {
    let mut y = *y0;
    let mut out = Integration {
        y,
        steps: 0,
        rejected: 0,
        evaluations: 0,
    };
    if duration_s == 0.0 {
        return Ok(out);
    }
    if !duration_s.is_finite() {
        return Err(IntegrationError::NotFinite { t_s: 0.0 });
    }
    let dir = duration_s.signum();
    let mut k = [[0.0; N]; 16];
    sys.rhs(&y, &mut k[0]);
    out.evaluations += 1;
    let mut h = initial_step(sys, &y, &k[0], duration_s, tol, &mut out.evaluations);
    let mut t = 0.0;
    let mut last_rejected = false;
    let mut ynew = [0.0; N];
    loop {
        // A stop is looked for every 16 steps (its flag is a thread-local read).
        if (out.steps + out.rejected).is_multiple_of(16) && crate::astro::interrupt::requested() {
            return Err(IntegrationError::Interrupted);
        }
        if out.steps + out.rejected >= MAX_STEPS {
            return Err(IntegrationError::TooManySteps {
                steps: out.steps + out.rejected,
                t_s: t,
            });
        }
        let last = (t + h - duration_s) * dir >= 0.0;
        if last {
            h = duration_s - t;
        }
        if h.abs() <= 16.0 * f64::EPSILON * t.abs().max(duration_s.abs() * 1e-3) {
            return Err(IntegrationError::StepTooSmall { t_s: t });
        }
        let err = stages(sys, &y, h, &mut k, &mut ynew, tol);
        out.evaluations += 11;
        if !err.is_finite() || ynew.iter().any(|v| !v.is_finite()) {
            // Treat as a failed step: shrink hard; give up if the state itself is bad.
            if y.iter().any(|v| !v.is_finite()) {
                return Err(IntegrationError::NotFinite { t_s: t });
            }
            h *= 0.1;
            out.rejected += 1;
            last_rejected = true;
            continue;
        }
        let fac11 = err.powf(0.125);
        if err <= 1.0 {
            // Accepted: f(y_new) is the next step's first stage.
            let mut f_new = [0.0; N];
            sys.rhs(&ynew, &mut f_new);
            out.evaluations += 1;
            if let Some(d) = dense.as_deref_mut() {
                k[12] = f_new;
                d.push(dense_step(sys, &y, &ynew, t, h, &mut k));
                out.evaluations += 3;
            }
            y = ynew;
            k[0] = f_new;
            t += h;
            out.steps += 1;
            if last {
                out.y = y;
                return Ok(out);
            }
            let mut fac = (fac11 / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            if last_rejected {
                fac = fac.max(1.0);
            }
            h /= fac;
            last_rejected = false;
        } else {
            h /= (fac11 / SAFE).min(1.0 / FAC_MIN);
            out.rejected += 1;
            last_rejected = true;
        }
    }
}

/// Stage `s`: k[s] = f(y + h sum_j a_sj k[j]), components innermost so they vectorize.
#[inline(always)]
fn stage<const N: usize, S: System<N>>(
    sys: &S,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 16],
    s: usize,
) {
    let mut tmp = *y;
    for &(j, a) in A[s] {
        let c = h * a;
        for i in 0..N {
            tmp[i] += c * k[j][i];
        }
    }
    sys.rhs(&tmp, &mut k[s]);
}

/// The twelve stages of one step from `y` (k[0] = f(y) given); writes the 8th-order
/// solution and returns Hairer's scaled error norm.
fn stages<const N: usize, S: System<N>>(
    sys: &S,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 16],
    ynew: &mut [f64; N],
    tol: StepTolerance,
) -> f64 {
    for s in 1..12 {
        stage(sys, y, h, k, s);
    }
    let mut b = [0.0; N];
    for &(j, w) in B {
        for i in 0..N {
            b[i] += w * k[j][i];
        }
    }
    let m = sys.controlled().min(N);
    let mut e5 = [0.0; N];
    for &(j, w) in ER {
        for i in 0..m {
            e5[i] += w * k[j][i];
        }
    }
    let mut err = 0.0;
    let mut err2 = 0.0;
    for i in 0..N {
        ynew[i] = y[i] + h * b[i];
    }
    for i in 0..m {
        let sk = tol.atol + tol.rtol * y[i].abs().max(ynew[i].abs());
        let e3 = b[i] - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
        err2 += (e3 / sk) * (e3 / sk);
        err += (e5[i] / sk) * (e5[i] / sk);
    }
    let mut deno = err + 0.01 * err2;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err * (1.0 / (m as f64 * deno)).sqrt()
}

/// The dense-output polynomial of an accepted step (k[12] = f(y_new) given).
fn dense_step<const N: usize, S: System<N>>(
    sys: &S,
    y: &[f64; N],
    ynew: &[f64; N],
    t0_s: f64,
    h: f64,
    k: &mut [[f64; N]; 16],
) -> DenseStep<N> {
    for s in 13..16 {
        stage(sys, y, h, k, s);
    }
    let mut cont = [[0.0; N]; 8];
    for i in 0..N {
        let ydiff = ynew[i] - y[i];
        let bspl = h * k[0][i] - ydiff;
        cont[0][i] = y[i];
        cont[1][i] = ydiff;
        cont[2][i] = bspl;
        cont[3][i] = ydiff - h * k[12][i] - bspl;
        for (r, d) in [D4, D5, D6, D7].iter().enumerate() {
            let mut acc = 0.0;
            for &(j, w) in *d {
                acc += w * k[j][i];
            }
            cont[4 + r][i] = h * acc;
        }
    }
    DenseStep { t0_s, h_s: h, cont }
}

/// Hairer's starting step: from the sizes of y, f(y) and an estimate of y''.
fn initial_step<const N: usize, S: System<N>>(
    sys: &S,
    y: &[f64; N],
    f0: &[f64; N],
    duration_s: f64,
    tol: StepTolerance,
    evaluations: &mut usize,
) -> f64 {
    let dir = duration_s.signum();
    let (mut dnf, mut dny) = (0.0, 0.0);
    let m = sys.controlled().min(N);
    for i in 0..m {
        let sk = tol.atol + tol.rtol * y[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(duration_s.abs());
    let y1: [f64; N] = std::array::from_fn(|i| y[i] + dir * h * f0[i]);
    let mut f1 = [0.0; N];
    sys.rhs(&y1, &mut f1);
    *evaluations += 1;
    let mut der2 = 0.0;
    for i in 0..m {
        let sk = tol.atol + tol.rtol * y[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (1e-6_f64).max(h * 1e-3)
    } else {
        (0.01 / der12).powf(1.0 / 8.0)
    };
    dir * (100.0 * h).min(h1).min(duration_s.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonic oscillator y'' = -y.
    struct Oscillator;
    impl System<2> for Oscillator {
        fn rhs(&self, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    #[test]
    fn val_coefficients_meet_the_order_conditions() {
        // Row sums of A are the nodes C, and the weights integrate t^(p-1) exactly to p = 8.
        for s in 1..16 {
            if s == 12 {
                continue;
            }
            let row: f64 = A[s].iter().map(|x| x.1).sum();
            assert!((row - C[s]).abs() < 1e-13, "stage {s}: {row} != {}", C[s]);
        }
        for p in 1..=8 {
            let q: f64 = B.iter().map(|&(j, b)| b * C[j].powi(p - 1)).sum();
            assert!((q - 1.0 / p as f64).abs() < 1e-14, "order {p}: {q}");
        }
        // sum b_i a_ij c_j = 1/6 (a third-order tree).
        let t: f64 = B
            .iter()
            .map(|&(i, b)| b * A[i].iter().map(|&(j, a)| a * C[j]).sum::<f64>())
            .sum();
        assert!((t - 1.0 / 6.0).abs() < 1e-14, "{t}");
    }

    #[test]
    fn val_converges_at_eighth_order() {
        // Fixed steps (tolerance loose enough never to reject, steps forced by the span):
        // halving the step divides the error by about 2^8.
        let err = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [1.0, 0.0];
            let tol = StepTolerance {
                rtol: 1e3,
                atol: 1e3,
            };
            for _ in 0..n {
                y = integrate(&Oscillator, &y, h, tol, None).unwrap().y;
            }
            ((y[0] - 1.0_f64.cos()).powi(2) + (y[1] + 1.0_f64.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (err(4), err(8));
        let order = (e1 / e2).log2();
        assert!(
            (7.5..9.0).contains(&order),
            "observed order {order}: {e1} {e2}"
        );
    }

    #[test]
    fn val_tolerance_drives_the_error_and_dense_output_interpolates() {
        let t_end = 20.0;
        let exact = |t: f64| [t.cos(), -t.sin()];
        for tol in [1e-6, 1e-10, 1e-13] {
            let mut dense = Vec::new();
            let tolerance = StepTolerance {
                rtol: tol,
                atol: tol,
            };
            let out =
                integrate(&Oscillator, &[1.0, 0.0], t_end, tolerance, Some(&mut dense)).unwrap();
            let e = exact(t_end);
            let err = (out.y[0] - e[0]).abs().max((out.y[1] - e[1]).abs());
            assert!(err < 100.0 * tol, "tol {tol}: error {err}");
            // The interpolant between the steps is as good as the steps.
            for s in &dense {
                let tm = s.t0_s + 0.37 * s.h_s;
                let y = s.eval(tm);
                let e = exact(tm);
                assert!((y[0] - e[0]).abs() < 1000.0 * tol, "{tm}");
            }
            assert_eq!(dense.len(), out.steps);
        }
        // Backwards in time too.
        let tol = StepTolerance {
            rtol: 1e-12,
            atol: 1e-12,
        };
        let out = integrate(&Oscillator, &[1.0, 0.0], -3.0, tol, None).unwrap();
        assert!((out.y[0] - 3.0_f64.cos()).abs() < 1e-10);
        assert!((out.y[1] - 3.0_f64.sin()).abs() < 1e-10);
    }
}
