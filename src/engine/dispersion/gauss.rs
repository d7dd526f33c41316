//! Probabilities of Gaussian vectors, computed by quadrature (never by sampling): the
//! chance that a 3-vector falls in a ball, that a 6-vector's two halves both do (a catch),
//! and the mean and quantiles of a 3-vector's length (a correction burn).

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};
use std::f64::consts::{FRAC_PI_2, PI, SQRT_2};
use std::sync::OnceLock;

/// Half-width of the window, in standard deviations, outside which a Gaussian's mass
/// (2.6e-12) is left out of the quadrature.
const WINDOW_SIGMA: f64 = 7.0;

/// Gauss-Legendre nodes per panel; a panel spans at most `PANEL_SIGMA` deviations, where
/// 8 nodes integrate a Gaussian to about 1e-8, and a probability comes out within 1e-6
/// (the tests hold it to 1e-5; it is reported to 1e-4).
pub(super) const NODES: usize = 8;

/// Gauss-Hermite nodes, for a Gaussian far narrower than its chord (the inner integral
/// is then smooth over many deviations, and 12 nodes are exact to round-off).
const HERMITE_NODES: usize = 12;

/// A chord at least this many deviations from the mean on both sides is integrated by
/// Gauss-Hermite quadrature.
const HERMITE_CLEARANCE: f64 = 20.0;
const PANEL_SIGMA: f64 = 2.5;
const MAX_PANELS: usize = 8;

/// Below this probability of leaving a ball (a chi-square tail bound), the ball is certain.
const CERTAIN: f64 = 1e-12;

/// The standard normal CDF.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * crate::astro::erf::erfc(-x / SQRT_2)
}

/// The CDF of the chi distribution with 3 degrees of freedom (the length of a standard
/// normal 3-vector).
pub fn chi3_cdf(t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    crate::astro::erf::erf(t / SQRT_2) - (2.0 / PI).sqrt() * t * (-0.5 * t * t).exp()
}

/// The Gauss-Legendre nodes and weights on [-1, 1], computed once by Newton's method on
/// the Legendre recurrence (a few lines; no quadrature crate is in this project's tree).
pub(super) fn legendre() -> &'static [(f64, f64)] {
    static NODES_WEIGHTS: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    NODES_WEIGHTS.get_or_init(|| {
        let n = NODES;
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 1.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let kf = k as f64;
                        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let step = p1 / dp;
                    x -= step;
                    if step.abs() < 1e-16 {
                        break;
                    }
                }
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    })
}

/// The Gauss-Hermite nodes and weights for the standard normal density (probabilists':
/// the sum of w f(x) approximates E f(z)), by Golub and Welsch's eigenvalue method.
fn hermite() -> &'static [(f64, f64)] {
    static NODES_WEIGHTS: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    NODES_WEIGHTS.get_or_init(|| {
        let n = HERMITE_NODES;
        // The Jacobi matrix of the probabilists' Hermite polynomials: off-diagonal sqrt(k).
        let jacobi = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i + 1 == j || j + 1 == i {
                (i.max(j) as f64).sqrt()
            } else {
                0.0
            }
        });
        let eig = SymmetricEigen::new(jacobi);
        let mut nodes: Vec<(f64, f64)> = (0..n)
            .map(|k| (eig.eigenvalues[k], eig.eigenvectors[(0, k)].powi(2)))
            .collect();
        nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        nodes
    })
}

/// The angle nodes of a whole chord, t in [-pi/2, pi/2] (or [0, pi/2] for `even`), on
/// `panels` panels: sin t, cos t and the weight, tabulated once for every panel count.
fn whole_chord_nodes(even: bool, panels: usize) -> &'static [(f64, f64, f64)] {
    static TABLES: OnceLock<Vec<Vec<(f64, f64, f64)>>> = OnceLock::new();
    let tables = TABLES.get_or_init(|| {
        (0..2 * (MAX_PANELS + 1))
            .map(|k| {
                let (half_only, n) = (k % 2 == 1, k / 2);
                let lo = if half_only { 0.0 } else { -FRAC_PI_2 };
                let mut nodes = Vec::new();
                if n > 0 {
                    let width = (FRAC_PI_2 - lo) / n as f64;
                    for p in 0..n {
                        let mid = lo + width * (p as f64 + 0.5);
                        for &(x, w) in legendre() {
                            let (s, c) = (mid + 0.5 * width * x).sin_cos();
                            nodes.push((s, c, w * 0.5 * width));
                        }
                    }
                }
                nodes
            })
            .collect()
    });
    &tables[2 * panels.min(MAX_PANELS) + usize::from(even)]
}

/// The integral of `f` over [a, b] by the Gauss-Legendre rule on `panels` equal panels.
fn integrate(a: f64, b: f64, panels: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    let width = (b - a) / panels as f64;
    let mut total = 0.0;
    for k in 0..panels {
        let (mid, half) = (a + width * (k as f64 + 0.5), 0.5 * width);
        total += legendre()
            .iter()
            .map(|&(x, w)| w * f(mid + half * x))
            .sum::<f64>()
            * half;
    }
    total
}

/// A covariance in its eigenbasis: standard deviations (largest last) and the rotation
/// whose columns are the axes.
pub(super) struct Axes {
    pub(super) sd: [f64; 3],
    pub(super) basis: Matrix3<f64>,
}

pub(super) fn axes(cov: &Matrix3<f64>) -> Axes {
    let sym = (cov + cov.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let sd = order.map(|k| eig.eigenvalues[k].max(0.0).sqrt());
    let basis = Matrix3::from_columns(&order.map(|k| eig.eigenvectors.column(k).into_owned()));
    Axes { sd, basis }
}

/// Density of N(m, sd^2) at x.
fn density(x: f64, m: f64, sd: f64) -> f64 {
    let z = (x - m) / sd;
    (-0.5 * z * z).exp() / (sd * (2.0 * PI).sqrt())
}

/// The integral over a chord |x| <= half_chord of N(m, sd^2) times `inner(x, rest)`,
/// where rest = sqrt(half_chord^2 - x^2) is the chord left for the next axis. A zero
/// deviation is a point mass at `m`. With `even` (m = 0 and an even `inner`) only the
/// half x >= 0 is integrated.
///
/// A Gaussian far inside its chord is integrated by Gauss-Hermite quadrature; otherwise
/// only the window m +- 7 sd, in angles x = half_chord sin t (which removes the
/// square-root behaviour of the next chord at the ends), on two or more panels of at most
/// 2 sd.
fn chord(
    m: f64,
    sd: f64,
    half_chord: f64,
    even: bool,
    mut inner: impl FnMut(f64, f64) -> f64,
) -> f64 {
    if half_chord <= 0.0 {
        return 0.0;
    }
    if sd <= 1e-300 || sd < 1e-14 * half_chord {
        return if m.abs() <= half_chord {
            inner(m, (half_chord * half_chord - m * m).sqrt())
        } else {
            0.0
        };
    }
    if m.abs() + HERMITE_CLEARANCE * sd <= half_chord {
        let rest = |x: f64| (half_chord * half_chord - x * x).sqrt();
        return if even {
            // Symmetric nodes: the positive ones, twice.
            hermite()
                .iter()
                .filter(|(z, _)| *z > 0.0)
                .map(|&(z, w)| 2.0 * w * inner(z * sd, rest(z * sd)))
                .sum()
        } else {
            hermite()
                .iter()
                .map(|&(z, w)| w * inner(m + z * sd, rest(m + z * sd)))
                .sum()
        };
    }
    let lo = if even {
        0.0
    } else {
        (m - WINDOW_SIGMA * sd).max(-half_chord)
    };
    let hi = (m + WINDOW_SIGMA * sd).min(half_chord);
    if hi <= lo {
        return 0.0;
    }
    let panels = (((hi - lo) / (PANEL_SIGMA * sd)).ceil() as usize).clamp(1, MAX_PANELS);
    if hi == half_chord && (lo == -half_chord || even) {
        // The whole chord (or its half): the angles' sines and cosines are tabulated.
        let total: f64 = whole_chord_nodes(even, panels)
            .iter()
            .map(|&(s, c, w)| {
                let x = half_chord * s;
                w * density(x, m, sd) * half_chord * c * inner(x, half_chord * c)
            })
            .sum();
        return if even { 2.0 * total } else { total };
    }
    let asin = |x: f64| (x / half_chord).clamp(-1.0, 1.0).asin();
    let total = integrate(asin(lo), asin(hi), panels, |t| {
        let (s, c) = t.sin_cos();
        let x = half_chord * s;
        density(x, m, sd) * half_chord * c * inner(x, half_chord * c)
    });
    if even { 2.0 * total } else { total }
}

/// P(|x| <= radius) for x ~ N(mean, cov) in three dimensions.
///
/// In the covariance's eigenbasis the ball stays a ball; its two narrower axes are
/// integrated by Gauss-Legendre quadrature (in angles, x = rho sin t, which removes the
/// square-root ends of each chord, and only where the Gaussian has mass), and the widest
/// one exactly, by the normal CDF.
pub fn ball_probability(mean: &Vector3<f64>, cov: &Matrix3<f64>, radius: f64) -> f64 {
    if !(radius > 0.0) {
        return 0.0;
    }
    // The largest variance is at most the trace: a ball certain by that bound needs no
    // eigenvectors.
    if mean.norm() == 0.0 && tail_bound(cov.trace().max(0.0).sqrt(), radius) < CERTAIN {
        return 1.0;
    }
    let ax = axes(cov);
    let m = ax.basis.transpose() * mean;
    if m.norm() == 0.0 && tail_bound(ax.sd[2], radius) < CERTAIN {
        return 1.0;
    }
    let [sd1, sd2, sd3] = ax.sd;
    let even = m.norm() == 0.0;
    let p = chord(m[0], sd1, radius, even, |_, rho1| {
        chord(m[1], sd2, rho1, even, |_, rho2| {
            if sd3 <= 1e-300 {
                f64::from(m[2].abs() <= rho2)
            } else if m[2] == 0.0 {
                crate::astro::erf::erf(rho2 / (sd3 * SQRT_2))
            } else {
                normal_cdf((rho2 - m[2]) / sd3) - normal_cdf((-rho2 - m[2]) / sd3)
            }
        })
    });
    p.clamp(0.0, 1.0)
}

/// P(|x| > radius) at most, for a zero-mean x whose largest deviation is `sd_max`.
fn tail_bound(sd_max: f64, radius: f64) -> f64 {
    if sd_max <= 0.0 {
        0.0
    } else {
        1.0 - chi3_cdf(radius / sd_max)
    }
}

/// P(|r| <= radius and |v| <= speed) for (r, v) ~ N(mean, cov): a catch's chance of
/// pickup, its miss centred on the plan's own (`mean`, position km then velocity km/s).
///
/// Where either event is certain to within 1e-9 (the common case: a catch mechanism's
/// speed envelope dwarfs the velocity errors), the other's probability is the answer.
/// Otherwise the velocity's probability conditioned on the position (a Gaussian of mean
/// m_v + K (r - m_r)) is integrated over the position ball.
pub fn pickup_probability(mean: &Vector6<f64>, cov: &Matrix6<f64>, radius: f64, speed: f64) -> f64 {
    let crr = cov.fixed_view::<3, 3>(0, 0).into_owned();
    let cvv = cov.fixed_view::<3, 3>(3, 3).into_owned();
    // A mean far inside the spread (the sub-millimetre miss of a converged plan) moves
    // the probability by (m / sd)^2: below 1e-10, the centred quadrature (half the work,
    // by symmetry) is the answer.
    let negligible = |m: Vector3<f64>, c: &Matrix3<f64>| {
        if m.norm_squared() <= 1e-10 * c.trace().max(0.0) {
            Vector3::zeros()
        } else {
            m
        }
    };
    let m_r = negligible(mean.fixed_rows::<3>(0).into_owned(), &crr);
    let m_v = negligible(mean.fixed_rows::<3>(3).into_owned(), &cvv);
    let pa = ball_probability(&m_r, &crr, radius);
    let pb = ball_probability(&m_v, &cvv, speed);
    // Frechet's bounds on P(A and B).
    let (lo, hi) = ((pa + pb - 1.0).max(0.0), pa.min(pb));
    if hi - lo < 1e-9 {
        return 0.5 * (lo + hi);
    }
    let cvr = cov.fixed_view::<3, 3>(3, 0).into_owned();
    let ax = axes(&crr);
    // The conditional mean K r and covariance of v given r, through the pseudo-inverse
    // of C_rr (a throw's position errors may span fewer than three axes).
    let scale = ax.sd[2].max(1e-300);
    let inv_sd2 = ax
        .sd
        .map(|s| if s > 1e-9 * scale { 1.0 / (s * s) } else { 0.0 });
    let crr_pinv =
        ax.basis * Matrix3::from_diagonal(&Vector3::from(inv_sd2)) * ax.basis.transpose();
    let k = cvr * crr_pinv;
    let cond = cvv - k * cvr.transpose();
    let [sd1, sd2, sd3] = ax.sd;
    let c = ax.basis.transpose() * m_r;
    let p = chord(c[0], sd1, radius, false, |x1, rho1| {
        chord(c[1], sd2, rho1, false, |x2, rho2| {
            chord(c[2], sd3, rho2, false, |x3, _| {
                let r = ax.basis * Vector3::new(x1, x2, x3);
                ball_probability(&(m_v + k * (r - m_r)), &cond, speed)
            })
        })
    });
    p.clamp(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    fn sample_cov(
        l: &Matrix3<f64>,
        n: usize,
        seed: u64,
        mut hit: impl FnMut(Vector3<f64>) -> bool,
    ) -> f64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut k = 0usize;
        for _ in 0..n {
            let z = Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng));
            if hit(l * z) {
                k += 1;
            }
        }
        k as f64 / n as f64
    }

    #[test]
    fn hermite_gives_the_normal_moments() {
        let moment = |k: i32| hermite().iter().map(|&(z, w)| w * z.powi(k)).sum::<f64>();
        for (k, exact) in [(0, 1.0), (2, 1.0), (4, 3.0), (6, 15.0), (8, 105.0)] {
            assert!(
                (moment(k) - exact).abs() < 1e-11 * exact,
                "{k}: {}",
                moment(k)
            );
        }
        assert!(moment(3).abs() < 1e-12);
    }

    #[test]
    fn a_narrow_gaussian_far_inside_its_ball() {
        // Hermite on the narrow axes: a 0.01-wide disc in a ball of 10, off centre.
        let cov = Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 25.0));
        let p = ball_probability(&Vector3::new(0.3, 0.0, 2.0), &cov, 10.0);
        let half = (100.0f64 - 0.09).sqrt();
        let exact = normal_cdf((half - 2.0) / 5.0) - normal_cdf((-half - 2.0) / 5.0);
        assert!((p - exact).abs() < 1e-6, "{p} vs {exact}");
    }

    #[test]
    fn legendre_integrates_polynomials_exactly() {
        let p = integrate(-1.0, 2.0, 1, |x| x.powi(7) - 3.0 * x * x + 1.0);
        let exact = (2f64.powi(8) - 1.0) / 8.0 - (8.0 + 1.0) + 3.0;
        assert!((p - exact).abs() < 1e-12, "{p} vs {exact}");
    }

    #[test]
    fn an_isotropic_ball_is_the_chi_square_cdf() {
        let cov = Matrix3::identity() * 4.0;
        for r in [0.5, 2.0, 5.0, 12.0] {
            let p = ball_probability(&Vector3::zeros(), &cov, r);
            let exact = chi3_cdf(r / 2.0);
            assert!((p - exact).abs() < 1e-5, "{r}: {p} vs {exact}");
        }
    }

    #[test]
    fn a_flat_ball_is_the_one_dimensional_interval() {
        // A rank-one covariance along x: P(|x| <= r) = 2 Phi(r / sd) - 1.
        let cov = Matrix3::from_diagonal(&Vector3::new(9.0, 0.0, 0.0));
        let p = ball_probability(&Vector3::zeros(), &cov, 2.0);
        assert!(
            (p - (2.0 * normal_cdf(2.0 / 3.0) - 1.0)).abs() < 1e-9,
            "{p}"
        );
        // Shifted off the centre by 1.5 along y: the chord is sqrt(4 - 2.25).
        let p = ball_probability(&Vector3::new(0.0, 1.5, 0.0), &cov, 2.0);
        let half = (4.0f64 - 2.25).sqrt();
        assert!(
            (p - (2.0 * normal_cdf(half / 3.0) - 1.0)).abs() < 1e-9,
            "{p}"
        );
    }

    #[test]
    fn anisotropic_balls_agree_with_sampling() {
        // A throw's miss: long along-track, narrow radially, tilted; with and without a mean.
        let l = Matrix3::new(60.0, 0.0, 0.0, 25.0, 4.0, 0.0, -3.0, 1.0, 0.7);
        let cov = l * l.transpose();
        for (mean, radius) in [
            (Vector3::zeros(), 10.0),
            (Vector3::zeros(), 60.0),
            (Vector3::new(5.0, -3.0, 1.0), 10.0),
        ] {
            let p = ball_probability(&mean, &cov, radius);
            let n = 400_000;
            let s = sample_cov(&l, n, 7, |x| (x + mean).norm() <= radius);
            let sigma = (s * (1.0 - s) / n as f64).sqrt();
            assert!(
                (p - s).abs() < 4.0 * sigma + 1e-4,
                "{p} vs {s} (+- {sigma})"
            );
        }
    }

    #[test]
    fn a_correlated_catch_agrees_with_sampling() {
        // Position and velocity errors correlated (as after a long flight), both balls
        // uncertain, so the full conditional integral is used.
        #[rustfmt::skip]
        let l = Matrix6::from_row_slice(&[
            8.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            3.0, 12.0, 0.0, 0.0, 0.0, 0.0,
            0.5, 0.2, 2.0, 0.0, 0.0, 0.0,
            0.6, -0.4, 0.0, 0.5, 0.0, 0.0,
            -0.2, 0.9, 0.1, 0.1, 0.4, 0.0,
            0.0, 0.1, 0.3, 0.0, 0.1, 0.3,
        ]);
        let cov = l * l.transpose();
        // Centred, and about a plan that itself misses (by 6 m and 0.3 m/s).
        let off = Vector6::new(4.0, -3.0, 3.0, 0.2, 0.1, -0.2);
        for (seed, mean) in [(3, Vector6::zeros()), (4, off)] {
            let p = pickup_probability(&mean, &cov, 10.0, 1.0);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = 400_000;
            let mut k = 0usize;
            for _ in 0..n {
                let z = Vector6::from_fn(|_, _| StandardNormal.sample(&mut rng));
                let x = mean + l * z;
                if x.fixed_rows::<3>(0).norm() <= 10.0 && x.fixed_rows::<3>(3).norm() <= 1.0 {
                    k += 1;
                }
            }
            let s = k as f64 / n as f64;
            let sigma = (s * (1.0 - s) / n as f64).sqrt();
            assert!(
                (p - s).abs() < 4.0 * sigma + 1e-4,
                "{mean:?}: {p} vs {s} (+- {sigma})"
            );
        }
        // A narrow catch far off its plan's miss is never made.
        let tight = Matrix6::identity() * 1e-6;
        let far = Vector6::new(0.0, 26.8e-3, 0.0, 0.0, 0.0, 0.0);
        assert!(pickup_probability(&far, &tight, 10e-3, 0.5e-3) < 1e-12);
    }
}
