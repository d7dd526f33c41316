//! The band check's scalar tools: a polynomial by Estrin's scheme, and a root's bracket
//! by regula falsi.

/// sum_k c_k t^k by Estrin's scheme: pairs, then pairs of pairs in t^2, t^4, ...: five
/// rounds of independent products where Horner's rule is one chain of 31 (the step's
/// band check evaluates |r|^2 a few times in a row, each waiting on the last).
pub(super) fn estrin(c: &[f64; 32], t: f64) -> f64 {
    let mut q: [f64; 16] = std::array::from_fn(|i| c[2 * i] + c[2 * i + 1] * t);
    let mut tk = t * t;
    let mut len = 16;
    while len > 1 {
        len /= 2;
        for i in 0..len {
            q[i] = q[2 * i] + q[2 * i + 1] * tk;
        }
        tk *= tk;
    }
    q[0]
}

/// The bracket [lo, hi] of a root of `f` (whose values at the ends, `f_lo` and `f_hi`,
/// differ in sign) shrunk to 1e-12 of `scale_s` by the Illinois variant of regula falsi
/// (superlinear, a handful of evaluations); `hi` keeps the sign of `f_hi`.
pub(super) fn illinois(
    f: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    mut f_lo: f64,
    mut f_hi: f64,
    scale_s: f64,
) -> (f64, f64) {
    let mut side = 0;
    for _ in 0..100 {
        if hi - lo <= 1e-12 * scale_s.max(1.0) {
            break;
        }
        let mut mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(mid > lo && mid < hi) {
            mid = 0.5 * (lo + hi);
        }
        let f_mid = f(mid);
        if f_mid == 0.0 || (f_mid > 0.0) == (f_hi > 0.0) {
            hi = mid;
            f_hi = f_mid;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        } else {
            lo = mid;
            f_lo = f_mid;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estrin_sums_every_term() {
        // (1 + t)^31 and (1 - t)^20 by their binomial coefficients, against powi.
        let binomial = |n: usize, sign: f64| -> [f64; 32] {
            let mut c = [0.0; 32];
            let mut b = 1.0;
            for (k, ck) in c.iter_mut().enumerate().take(n + 1) {
                *ck = b * sign.powi(k as i32);
                b = b * (n - k) as f64 / (k + 1) as f64;
            }
            c
        };
        for t in [-0.7_f64, -0.01, 0.0, 0.3, 1.1] {
            for (c, want) in [
                (binomial(31, 1.0), (1.0 + t).powi(31)),
                (binomial(20, -1.0), (1.0 - t).powi(20)),
            ] {
                // Within rounding of the terms' own size.
                let size: f64 = (0..32).map(|k| (c[k] * t.powi(k as i32)).abs()).sum();
                let got = estrin(&c, t);
                assert!((got - want).abs() <= 1e-14 * size, "{t}: {got} {want}");
            }
        }
    }
}
