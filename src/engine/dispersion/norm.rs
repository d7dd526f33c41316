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
/// mean, [`norm_stats`]; otherwise from the CDF F(d) = P(|x| <= d), the ball's
/// probability, on the window where it moves ([`moving_window`]): the mean as d_lo plus
/// the integral of 1 - F by Gauss-Legendre over the window, the quantile by the Illinois
/// method to 1e-10 relative. Each F is a two-dimensional quadrature, so the count of them
/// is the cost: some 160 where a fixed window of the trace's deviation took 300 to 540.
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
    let cdf = |d: f64| ball_probability(mean, cov, d);
    let w = moving_window(mean, cov, &cdf);
    // Below its lower edge the length never falls; at the edge F may rise as a square
    // root (a mean across a needle's narrow axes: |x| = sqrt(x1^2 + c^2)), and near 0 it
    // bends on the scale of the narrow axes. So the edge is found (to a millionth of the
    // window), and the first panel above it is cut geometrically towards it, by
    // quarters, eight times: on each cut piece the root is smooth.
    let (edge, f_edge) = lower_edge(&cdf, (w.lo, w.f_lo), w.hi);
    let panels = (((w.hi - edge) / (PANEL_SPREADS * w.spread)).ceil() as usize).clamp(8, 64);
    let width = (w.hi - edge) / panels as f64;
    let mut tail = 0.0;
    let mut panel = |a: f64, b: f64| {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        for &(x, wt) in legendre() {
            tail += h * wt * (1.0 - cdf(c + h * x));
        }
    };
    let mut b = width;
    for _ in 0..8 {
        panel(edge + 0.25 * b, edge + b);
        b *= 0.25;
    }
    panel(edge, edge + b);
    for k in 1..panels {
        let a = edge + width * k as f64;
        panel(a, a + width);
    }
    (
        edge + tail,
        illinois(&cdf, p, (edge, f_edge), (w.hi, w.f_hi)),
    )
}

/// The lower edge of a length's distribution: the d, within a millionth of `[lo, hi]`
/// above `lo` (where F is within 1e-13 of 0), below which F stays within 1e-13 of 0;
/// with F there. By bisection.
fn lower_edge(cdf: &impl Fn(f64) -> f64, (lo, f_lo): (f64, f64), hi: f64) -> (f64, f64) {
    let (mut a, mut f_a, mut b) = (lo, f_lo, hi);
    while b - a > 1e-6 * (hi - lo) {
        let mid = 0.5 * (a + b);
        let f = cdf(mid);
        if f <= 1e-13 {
            (a, f_a) = (mid, f);
        } else {
            b = mid;
        }
    }
    (a, f_a)
}

/// The window's panels span this many of the length's estimated deviations, where 8
/// nodes integrate a smooth step to well below 1e-8.
const PANEL_SPREADS: f64 = 2.5;

/// Where the CDF of a length moves from 0 to 1 (within 1e-13 of each), its values at the
/// ends, and the length's estimated deviation.
struct Window {
    lo: f64,
    hi: f64,
    f_lo: f64,
    f_hi: f64,
    spread: f64,
}

/// The window where F moves: about the root mean square length, by ten of its deviation
/// estimated from the moments of |x|^2 (E = m'm + tr C, Var = 4 m'Cm + 2 tr C^2), widened
/// until F is within 1e-13 of 0 and 1 at its ends, inside [m - 8 sd, m + 8 sd] (sd the
/// trace's, where F is 0 and 1 to double precision).
fn moving_window(mean: &Vector3<f64>, cov: &Matrix3<f64>, cdf: &impl Fn(f64) -> f64) -> Window {
    let (m, sd) = (mean.norm(), cov.trace().max(0.0).sqrt());
    let (outer_lo, outer_hi) = ((m - 8.0 * sd).max(0.0), m + 8.0 * sd);
    let rms = (mean.norm_squared() + cov.trace()).max(0.0).sqrt();
    let var2 = 4.0 * mean.dot(&(cov * mean)) + 2.0 * (cov * cov).trace();
    let spread = (var2.max(0.0).sqrt() / (2.0 * rms)).clamp(1e-6 * sd, sd);
    let (mut lo, mut hi) = (
        (rms - 10.0 * spread).max(outer_lo),
        (rms + 10.0 * spread).min(outer_hi),
    );
    let mut f_lo = if lo > 0.0 { cdf(lo) } else { 0.0 };
    while lo > outer_lo && f_lo > 1e-13 {
        lo = (lo - (hi - lo)).max(outer_lo);
        f_lo = if lo > 0.0 { cdf(lo) } else { 0.0 };
    }
    let mut f_hi = cdf(hi);
    while hi < outer_hi && f_hi < 1.0 - 1e-13 {
        hi = (hi + (hi - lo)).min(outer_hi);
        f_hi = cdf(hi);
    }
    Window {
        lo,
        hi,
        f_lo,
        f_hi,
        spread,
    }
}

/// The d where the increasing `cdf` is `p`, between `(a, F(a))` and `(b, F(b))`: the
/// Illinois method (regula falsi that halves the stale end's value), which keeps the
/// bracket and converges superlinearly; bisection where the bracket does not hold p.
fn illinois(
    cdf: &impl Fn(f64) -> f64,
    p: f64,
    (mut a, fa): (f64, f64),
    (mut b, fb): (f64, f64),
) -> f64 {
    let (mut ga, mut gb) = (fa - p, fb - p);
    if !(ga < 0.0 && gb > 0.0) {
        return if ga >= 0.0 { a } else { b };
    }
    let mut side = 0i8;
    for _ in 0..200 {
        let x = if gb - ga > 0.0 {
            (b - gb * (b - a) / (gb - ga)).clamp(a, b)
        } else {
            0.5 * (a + b)
        };
        let gx = cdf(x) - p;
        if gx == 0.0 {
            return x;
        }
        if gx < 0.0 {
            a = x;
            ga = gx;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = x;
            gb = gx;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
        if (b - a) <= 1e-10 * b {
            return 0.5 * (a + b);
        }
    }
    0.5 * (a + b)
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

    /// The mean and quantile of a shifted Gaussian's length against a brute-force
    /// reference: the integral of 1 - F from its lower edge (bisected to 1e-12) to
    /// m + 8 sd on panels of a fiftieth of sd (the first halved sixteen times towards the
    /// edge), and bisection to the last digits; over shapes from round to
    /// needle-thin, means from a thousandth of the spread to a hundred times it, and
    /// to 1e-5 (F itself is good to about 1e-6, its quadrature changing its panels with
    /// d, and the two sample its error apart over windows of many deviations; a fixed
    /// window of the trace's deviation misses the needles' means by up to 2.5e-4).
    #[test]
    fn the_shifted_length_agrees_with_a_brute_force_quadrature() {
        let reference = |mean: &Vector3<f64>, cov: &Matrix3<f64>, p: f64| {
            let (m, sd) = (mean.norm(), cov.trace().sqrt());
            let cdf = |d: f64| ball_probability(mean, cov, d);
            let (mut lo, hi) = ((m - 8.0 * sd).max(0.0), m + 8.0 * sd);
            // Its own lower edge, to 1e-12 of the window, and panels graded at it.
            let mut up = hi;
            for _ in 0..60 {
                let mid = 0.5 * (lo + up);
                if cdf(mid) <= 1e-13 {
                    lo = mid
                } else {
                    up = mid
                }
            }
            let panels = ((hi - lo) / (0.02 * sd)).ceil() as usize;
            let width = (hi - lo) / panels as f64;
            let mut tail = 0.0;
            let mut panel = |a: f64, b: f64| {
                for &(x, w) in legendre() {
                    tail += 0.5 * (b - a) * w * (1.0 - cdf(0.5 * (a + b) + 0.5 * (b - a) * x));
                }
            };
            let mut b = width;
            for _ in 0..16 {
                panel(lo + 0.5 * b, lo + b);
                b *= 0.5;
            }
            panel(lo, lo + b);
            for k in 1..panels {
                panel(lo + width * k as f64, lo + width * (k + 1) as f64);
            }
            let (mut a, mut b) = (lo, hi);
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if cdf(mid) < p { a = mid } else { b = mid }
            }
            (lo + tail, 0.5 * (a + b))
        };
        let shapes: [Matrix3<f64>; 3] = [
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.0)),
            Matrix3::from_diagonal(&Vector3::new(4.0, 1e-2, 1e-6)),
            {
                let l = Matrix3::new(3.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.2, 0.1, 0.05);
                l * l.transpose()
            },
        ];
        let dirs = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.1, 0.7, -0.7).normalize(),
        ];
        for cov in shapes {
            let sd = cov.trace().sqrt();
            for dir in dirs {
                for scale in [1e-3, 0.3, 3.0, 100.0] {
                    let mean = dir * scale * sd;
                    let (got_m, got_q) = norm_stats_about(&mean, &cov, 0.99);
                    let (want_m, want_q) = reference(&mean, &cov, 0.99);
                    assert!(
                        (got_m - want_m).abs() < 1e-5 * want_m,
                        "{mean:?} {cov:?}: {got_m} vs {want_m}"
                    );
                    assert!(
                        (got_q - want_q).abs() < 1e-5 * want_q,
                        "{mean:?} {cov:?}: {got_q} vs {want_q}"
                    );
                }
            }
        }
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
