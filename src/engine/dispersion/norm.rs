//! The length of a Gaussian 3-vector (a correction burn's delta-v): its mean, CDF and
//! quantiles, as averages over directions of the chi-3 distribution when its mean is
//! zero, and by quadrature of the ball's probability when it is not.

use super::gauss::{NODES, axes, ball_probability, legendre};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI, SQRT_2};
use std::sync::OnceLock;

/// The directions of the unit sphere as one octant's quadrature (in angles from the
/// narrowest axis, where sqrt(u' C u) is smooth even for a degenerate C): for each node
/// the width sqrt(u' C u) and the weight (the weights sum to 1).
struct Directions {
    nodes: [(f64, f64); NODES * NODES],
    /// The covariance's eigenvalues, smallest first.
    variances: [f64; 3],
}

/// The octant's nodes, tabulated once: for each, what sqrt(u' C u)^2 takes of each
/// eigenvalue (smallest first) and its weight. One panel of 8 x 8 nodes: the widths are
/// smooth over the octant, and the mean and quantiles come out within 1e-4 (tested
/// against sampling).
fn octant() -> &'static [([f64; 3], f64); NODES * NODES] {
    static TABLE: OnceLock<[([f64; 3], f64); NODES * NODES]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let half = 0.5 * FRAC_PI_2;
        let mut table = [([0.0; 3], 0.0); NODES * NODES];
        for (i, &(xt, wt)) in legendre().iter().enumerate() {
            let (st, ct) = (half * (1.0 + xt)).sin_cos();
            for (k, &(xp, wp)) in legendre().iter().enumerate() {
                let (sp, cp) = (half * (1.0 + xp)).sin_cos();
                table[i * NODES + k] = (
                    [ct * ct, cp * cp * st * st, sp * sp * st * st],
                    st * wt * wp * half * half / FRAC_PI_2,
                );
            }
        }
        table
    })
}

impl Directions {
    fn of(cov: &Matrix3<f64>) -> Self {
        let ax = axes(cov);
        let l = ax.sd.map(|s| s * s);
        let nodes = octant().map(|(f, weight)| {
            let w2 = l[0] * f[0] + l[1] * f[1] + l[2] * f[2];
            (w2.max(0.0).sqrt(), weight)
        });
        Self {
            nodes,
            variances: l,
        }
    }

    /// The average of f(width).
    fn average(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.nodes.iter().map(|&(w, q)| q * f(w)).sum()
    }

    /// P(|x| > d), the density of |x| at d and the density's derivative in d: the chi_3
    /// tail's average, taken as its own complement so that a far quantile keeps its digits.
    fn survival_pdf(&self, d: f64) -> (f64, f64, f64) {
        let c = (2.0 / PI).sqrt();
        self.nodes
            .iter()
            .fold((0.0, 0.0, 0.0), |(s, f, df), &(w, q)| {
                if w <= 0.0 {
                    return (s, f, df);
                }
                let t = d / w;
                if t > 7.0 {
                    return (s, f, df);
                }
                let e = (-0.5 * t * t).exp();
                (
                    s + q * (crate::astro::erf::erfc(t / SQRT_2) + c * t * e),
                    f + q * c * t * t * e / w,
                    df + q * c * t * (2.0 - t * t) * e / (w * w),
                )
            })
    }

    /// P(|x| <= d) and its derivative in d.
    #[cfg(test)]
    fn cdf_pdf(&self, d: f64) -> (f64, f64) {
        let c = (2.0 / PI).sqrt();
        self.nodes.iter().fold((0.0, 0.0), |(p, dp), &(w, q)| {
            if w <= 0.0 {
                return (p + q, dp);
            }
            let t = d / w;
            if t > 7.0 {
                // The chi_3 tail beyond 7 is 4e-11: the CDF is 1 and its slope 0.
                return (p + q, dp);
            }
            let e = (-0.5 * t * t).exp();
            (
                p + q * (crate::astro::erf::erf(t / SQRT_2) - c * t * e),
                dp + q * c * t * t * e / w,
            )
        })
    }
}

/// The mean and the `p` quantile (0 < p < 1) of |x| for x ~ N(0, cov), on one set of
/// directions. The mean is E[chi_3] times the average over directions u of sqrt(u' C u),
/// since x = |z| C^(1/2) u with |z| and u independent; the quantile solves the CDF, the
/// average of the chi_3 CDF at d / sqrt(u' C u), by Halley's method kept inside a bracket
/// that bisection shrinks when a step leaves it, to about 1e-9 relative.
pub fn norm_stats(cov: &Matrix3<f64>, p: f64) -> (f64, f64) {
    let dirs = Directions::of(cov);
    let mean = 2.0 * (2.0 / PI).sqrt() * dirs.average(|w| w);
    (mean, quantile_on(&dirs, p))
}

/// The mean and the `p` quantile (0 < p < 1) of |x| for x ~ N(mean, cov). With a zero
/// mean, [`norm_stats`]; otherwise from the CDF P(|x| <= d), the ball's probability: the
/// mean as the integral of 1 - CDF (Gauss-Legendre over the window where the CDF moves),
/// the quantile by bisection to 1e-8 relative.
pub fn norm_stats_about(mean: &Vector3<f64>, cov: &Matrix3<f64>, p: f64) -> (f64, f64) {
    let m = mean.norm();
    let sd = cov.trace().max(0.0).sqrt();
    // A mean far inside the spread moves the length's statistics by (m / sd)^2: below
    // 1e-10 of them, the zero-mean averages are the answer.
    if m * m <= 1e-10 * sd * sd {
        return norm_stats(cov, p);
    }
    if sd <= 1e-12 * m {
        return (m, m);
    }
    // Below lo the CDF is 0 (the ball does not reach the Gaussian's window), above hi 1.
    let (lo, hi) = ((m - 8.0 * sd).max(0.0), m + 8.0 * sd);
    let cdf = |d: f64| ball_probability(mean, cov, d);
    let panels = (((hi - lo) / (0.5 * sd)).ceil() as usize).clamp(4, 64);
    let width = (hi - lo) / panels as f64;
    let mut tail = 0.0;
    for k in 0..panels {
        let c = lo + width * (k as f64 + 0.5);
        for &(x, w) in legendre() {
            tail += 0.5 * width * w * (1.0 - cdf(c + 0.5 * width * x));
        }
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..80 {
        let mid = 0.5 * (a + b);
        if cdf(mid) < p {
            a = mid;
        } else {
            b = mid;
        }
        if b - a <= 1e-8 * b {
            break;
        }
    }
    (lo + tail, 0.5 * (a + b))
}

/// The `p` quantile of |x| on `dirs`: Halley's method on the logarithm of the tail
/// P(|x| > d), which is close to a parabola in d (so the steps stay good far from the
/// answer), from the Wilson-Hilferty quantile of the chi-square distribution with the
/// length's first two moments; kept inside a bracket that bisection shrinks when a step
/// leaves it. Halley's steps shrink as their cubes: a step below 1e-3 of d leaves an
/// error of about 1e-9 of d, so the guess (within a few per cent) takes two evaluations.
fn quantile_on(dirs: &Directions, p: f64) -> f64 {
    let w_max = dirs.nodes.iter().map(|n| n.0).fold(0.0, f64::max);
    if w_max <= 0.0 {
        return 0.0;
    }
    // |x| <= w_max |z|: the chi_3 quantile bounds it above (|z| < 12 but for 1e-30).
    let (mut lo, mut hi) = (0.0, 12.0 * w_max);
    let target = (-p).ln_1p();
    let mut d = moment_guess(&dirs.variances, p)
        .filter(|d| *d > lo && *d < hi)
        .unwrap_or_else(|| 2.0 * dirs.average(|w| w));
    for _ in 0..100 {
        let (tail, density, slope) = dirs.survival_pdf(d);
        if tail > 1.0 - p {
            lo = d;
        } else {
            hi = d;
        }
        // g = ln(tail) - target, g' = -density / tail, g'' = -slope / tail - g'^2.
        let g = tail.ln() - target;
        let g1 = -density / tail;
        let g2 = -slope / tail - g1 * g1;
        let halley = d - 2.0 * g * g1 / (2.0 * g1 * g1 - g * g2);
        let stepped = tail > 0.0 && density > 0.0 && halley > lo && halley < hi;
        let next = if stepped { halley } else { 0.5 * (lo + hi) };
        // Only Halley's step leaves the cube of itself; a bisection's leaves half the
        // bracket, so it ends only when the bracket is tight.
        let done = if stepped { 1e-3 * d } else { 1e-9 * d };
        if (next - d).abs() <= done || hi - lo <= 1e-12 * hi {
            return next;
        }
        d = next;
    }
    d
}

/// A first guess of the `p` quantile of |x|, |x|^2 = sum of l_k z_k^2: the scaled
/// chi-square with the same mean and variance (Welch and Satterthwaite), its quantile by
/// Wilson and Hilferty's cube root (None for a zero covariance).
fn moment_guess(variances: &[f64; 3], p: f64) -> Option<f64> {
    let l = variances.map(|v| v.max(0.0));
    let (s1, s2) = (l.iter().sum::<f64>(), l.iter().map(|v| v * v).sum::<f64>());
    if !(s1 > 0.0) || !(s2 > 0.0) {
        return None;
    }
    let (scale, dof) = (s2 / s1, s1 * s1 / s2);
    let k = 2.0 / (9.0 * dof);
    let cube = 1.0 - k + normal_quantile_guess(p) * k.sqrt();
    let chi2 = dof * cube.max(0.0).powi(3);
    (chi2 > 0.0).then(|| (scale * chi2).sqrt())
}

/// The standard normal quantile to about 4.5e-4 (Abramowitz and Stegun 26.2.23): a
/// starting point, never an answer.
fn normal_quantile_guess(p: f64) -> f64 {
    let q = if p > 0.5 { 1.0 - p } else { p };
    let t = (-2.0 * q.max(1e-300).ln()).sqrt();
    let z = t
        - (2.515517 + 0.802853 * t + 0.010328 * t * t)
            / (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t);
    if p > 0.5 { z } else { -z }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::dispersion::gauss::chi3_cdf;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn norm_mean_and_quantile_agree_with_sampling() {
        let l = Matrix3::new(3.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.2, 0.1, 0.05);
        let cov = l * l.transpose();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut lengths: Vec<f64> = (0..400_000)
            .map(|_| {
                let z = Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng));
                (l * z).norm()
            })
            .collect();
        let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
        lengths.sort_by(f64::total_cmp);
        let p99 = lengths[(0.99 * lengths.len() as f64) as usize];
        let (got_mean, q) = norm_stats(&cov, 0.99);
        assert!(
            (got_mean - mean).abs() < 3e-3 * mean,
            "{} vs {mean}",
            got_mean
        );
        assert!((q - p99).abs() < 5e-3 * p99, "{q} vs {p99}");
        // A rank-one covariance is a half-normal length: mean sd sqrt(2 / pi), 99th
        // percentile sd z_0.995.
        let w = Vector3::new(0.3, -0.5, 0.81).normalize();
        let rank1 = w * w.transpose() * 4.0;
        let (mean1, q1) = norm_stats(&rank1, 0.99);
        assert!(
            (mean1 - 2.0 * (2.0 / PI).sqrt()).abs() < 1e-4 * mean1,
            "{mean1}"
        );
        assert!((q1 - 2.0 * 2.575_829_303_548_901).abs() < 1e-4 * q1, "{q1}");
        // The isotropic case is the chi_3 distribution exactly.
        let iso = Matrix3::identity() * 0.25;
        assert!((norm_stats(&iso, 0.5).0 - 0.5 * 2.0 * (2.0 / PI).sqrt()).abs() < 1e-9);
        assert!((Directions::of(&iso).cdf_pdf(1.0).0 - chi3_cdf(2.0)).abs() < 1e-9);
    }

    #[test]
    fn the_quantile_solves_the_cdf_from_its_moment_guess() {
        // Isotropic, flat, rank one and rank two, tilted: the quantile is where the CDF
        // (the directions' own, computed the other way, as 1 - tail) is p, to a millionth
        // of the tail, for a tail of 1e-2 and of 1e-6.
        let tilt = Matrix3::new(0.8, -0.6, 0.0, 0.6, 0.8, 0.0, 0.0, 0.0, 1.0);
        for diag in [
            [1.0, 1.0, 1.0],
            [1e-4, 1e-2, 1.0],
            [0.0, 0.0, 4.0],
            [0.0, 2.0, 3.0],
        ] {
            let cov = tilt * Matrix3::from_diagonal(&Vector3::from(diag)) * tilt.transpose();
            let dirs = Directions::of(&cov);
            for p in [0.99, 1.0 - 1e-6] {
                let q = quantile_on(&dirs, p);
                let (f, _) = dirs.cdf_pdf(q);
                assert!(
                    (f - p).abs() < 1e-6 * (1.0 - p),
                    "{diag:?} {p}: F({q}) = {f}"
                );
                let guess = moment_guess(&dirs.variances, p).unwrap();
                assert!((guess - q).abs() < 0.1 * q, "{diag:?} {p}: {guess} vs {q}");
            }
        }
        assert_eq!(quantile_on(&Directions::of(&Matrix3::zeros()), 0.99), 0.0);
        assert!((normal_quantile_guess(0.99) - 2.326_347_874).abs() < 5e-4);
        assert!((normal_quantile_guess(0.01) + 2.326_347_874).abs() < 5e-4);
    }

    #[test]
    fn the_length_of_a_shifted_gaussian_agrees_with_sampling() {
        let l = Matrix3::new(3.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.2, 0.1, 0.05);
        let cov = l * l.transpose();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for mean in [Vector3::new(2.0, -1.0, 0.5), Vector3::new(0.0, 0.0, 20.0)] {
            let mut lengths: Vec<f64> = (0..400_000)
                .map(|_| {
                    let z = Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng));
                    (mean + l * z).norm()
                })
                .collect();
            let m = lengths.iter().sum::<f64>() / lengths.len() as f64;
            lengths.sort_by(f64::total_cmp);
            let p99 = lengths[(0.99 * lengths.len() as f64) as usize];
            let (got, q) = norm_stats_about(&mean, &cov, 0.99);
            assert!((got - m).abs() < 3e-3 * m, "{mean:?}: {got} vs {m}");
            assert!((q - p99).abs() < 5e-3 * p99, "{mean:?}: {q} vs {p99}");
        }
        // A zero mean is the chi-3 average exactly; no spread is the mean's length.
        assert_eq!(
            norm_stats_about(&Vector3::zeros(), &cov, 0.99),
            norm_stats(&cov, 0.99)
        );
        let m = Vector3::new(3.0, 4.0, 0.0);
        assert_eq!(norm_stats_about(&m, &Matrix3::zeros(), 0.5), (5.0, 5.0));
    }
}
