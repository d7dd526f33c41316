//! One step of each recurrence the Taylor series are built from: a power of a series (the
//! r^-3 of every field, the third bodies' |d|^-3), a square root and an exponential (drag's
//! |r|, |v_r| and density). Each makes order n's coefficient from sums the caller has
//! already made of the older terms, so that those long sums overlap the order before.

/// Order `n` of w = a^p: n a_0 w_n = sum_{j=1..=n} ((p + 1) j - n) a_j w_{n-j}.
///
/// `sj` is sum j a_j w_{n-j} and `s0` sum a_j w_{n-j}, over the terms the caller summed;
/// `newest` is the part of ((p + 1) sj - n s0) it kept apart (the j = n term, made in this
/// order; 0 when it is in the sums); `scale` is 1 / (n a_0).
#[inline(always)]
pub(crate) fn power(p_plus_1: f64, n: f64, sj: f64, s0: f64, newest: f64, scale: f64) -> f64 {
    (p_plus_1 * sj - n * s0 + newest) * scale
}

/// Order n of s = sqrt(u): 2 s_0 s_n = u_n - sum_{j=1..n-1} s_j s_{n-j}; `half_inv_s0` is
/// 1 / (2 s_0).
#[inline(always)]
pub(crate) fn sqrt(u_n: f64, sum: f64, half_inv_s0: f64) -> f64 {
    (u_n - sum) * half_inv_s0
}

/// Order n of E = exp(q): n E_n = sum_{j=1..=n} j q_j E_{n-j}, the older terms in `sum`
/// and the one made in this order in `newest`; `inv_n` is 1 / n.
#[inline(always)]
pub(crate) fn exp(sum: f64, newest: f64, inv_n: f64) -> f64 {
    (sum + newest) * inv_n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Taylor coefficients of (a_0 + a_1 t)^p in closed form: a_0^p binom(p, n)
    /// (a_1 / a_0)^n.
    fn binomial_series(a0: f64, a1: f64, p: f64, order: usize) -> Vec<f64> {
        let mut c = vec![a0.powf(p)];
        for n in 1..=order {
            let nf = n as f64;
            c.push(c[n - 1] * (p - nf + 1.0) / nf * (a1 / a0));
        }
        c
    }

    #[test]
    fn the_power_step_gives_the_binomial_series() {
        let (a0, a1, order) = (4.0f64, 0.3, 20);
        for p in [-1.5, -2.5, 0.5, 3.0] {
            let a = [a0, a1];
            let mut w = vec![a0.powf(p)];
            for n in 1..=order {
                let (mut sj, mut s0) = (0.0, 0.0);
                for j in 1..=n.min(1) {
                    sj += j as f64 * a[j] * w[n - j];
                    s0 += a[j] * w[n - j];
                }
                let nf = n as f64;
                w.push(power(p + 1.0, nf, sj, s0, 0.0, 1.0 / (nf * a0)));
            }
            let want = binomial_series(a0, a1, p, order);
            for n in 0..=order {
                let tol = 1e-14 * want[n].abs().max(1e-300);
                assert!(
                    (w[n] - want[n]).abs() <= tol,
                    "p {p} n {n}: {} {}",
                    w[n],
                    want[n]
                );
            }
        }
    }

    #[test]
    fn the_square_root_step_gives_the_binomial_series() {
        let (u0, u1, order) = (9.0f64, 2.0, 20);
        let mut s = vec![u0.sqrt()];
        for n in 1..=order {
            let sum: f64 = (1..n).map(|j| s[j] * s[n - j]).sum();
            let u_n = if n == 1 { u1 } else { 0.0 };
            s.push(sqrt(u_n, sum, 0.5 / s[0]));
        }
        let want = binomial_series(u0, u1, 0.5, order);
        for n in 0..=order {
            assert!((s[n] - want[n]).abs() <= 1e-14 * want[n].abs(), "n {n}");
        }
    }

    #[test]
    fn the_exponential_step_gives_exp_of_a_line() {
        // exp(q0 + q1 t) = e^q0 sum (q1 t)^n / n!.
        let (q0, q1, order) = (0.7f64, -1.3, 20);
        let mut e = vec![q0.exp()];
        let mut want = vec![q0.exp()];
        for n in 1..=order {
            // Only q_1 is non-zero: its term, j = 1, is the newest of order 1 only.
            let (sum, newest) = if n == 1 {
                (0.0, q1 * e[0])
            } else {
                (q1 * e[n - 1], 0.0)
            };
            e.push(exp(sum, newest, 1.0 / n as f64));
            want.push(want[n - 1] * q1 / n as f64);
        }
        for n in 0..=order {
            assert!((e[n] - want[n]).abs() <= 1e-14 * want[n].abs(), "n {n}");
        }
    }
}
