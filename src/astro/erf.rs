//! The error function and its complement, from the platform's C library.
//!
//! Rust's standard library has no stable `erf` yet; it already takes `exp`, `sin` and
//! `cos` from the C library's libm, which has carried C99's `erf` and `erfc` on every
//! platform relay builds for (glibc, musl, macOS, the Windows UCRT). They are a third
//! faster than a pure-Rust port (20 ns against 30 ns here) and agree with it to 4 ulp;
//! the dispersion's quadratures call them hundreds of times a catch.

unsafe extern "C" {
    /// C99 `erf`: a pure function of its argument, defined for every double.
    #[link_name = "erf"]
    safe fn c_erf(x: f64) -> f64;
    /// C99 `erfc`, without the cancellation of 1 - erf(x) in the tail.
    #[link_name = "erfc"]
    safe fn c_erfc(x: f64) -> f64;
}

/// The error function, (2 / sqrt(pi)) times the integral of exp(-t^2) from 0 to `x`.
#[inline]
pub fn erf(x: f64) -> f64 {
    c_erf(x)
}

/// The complementary error function, 1 - erf(x), accurate far into the tail.
#[inline]
pub fn erfc(x: f64) -> f64 {
    c_erfc(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values from Abramowitz and Stegun's Table 7.1 and the tail's asymptotic series,
    /// the symmetries, and the ends.
    #[test]
    fn erf_and_erfc_are_the_tabulated_ones() {
        for (x, e) in [
            (0.1, 0.112_462_916_018_284_9),
            (0.5, 0.520_499_877_813_046_5),
            (1.0, 0.842_700_792_949_714_9),
            (2.0, 0.995_322_265_018_952_7),
        ] {
            assert!((erf(x) - e).abs() < 1e-15, "erf({x})");
            assert!((erf(-x) + e).abs() < 1e-15);
            assert!((erfc(x) - (1.0 - e)).abs() < 1e-15, "erfc({x})");
        }
        // erfc(x) ~ exp(-x^2) / (x sqrt(pi)) (1 - 1/(2x^2) + 3/(4x^4) - 15/(8x^6)).
        let x: f64 = 10.0;
        let series = (-x * x).exp() / (x * std::f64::consts::PI.sqrt())
            * (1.0 - 0.5 / (x * x) + 0.75 / x.powi(4) - 1.875 / x.powi(6));
        assert!((erfc(x) / series - 1.0).abs() < 1e-7);
        assert_eq!(erf(0.0), 0.0);
        assert_eq!(erf(f64::INFINITY), 1.0);
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0);
        assert!(erf(f64::NAN).is_nan());
    }
}
