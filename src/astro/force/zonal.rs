//! The zonal harmonics J2 to J8: EGM2008's coefficients and the field's acceleration and
//! potential, by the recurrence of the Legendre polynomials' derivatives.

use num_dual::DualNum;

/// The highest degree relay models.
pub const MAX_DEGREE: usize = 8;

/// A zonal field: mu, and mu J_n R^n for n = 2 ..= degree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZonalField {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// mu J_n R^n (km^(n+3)/s^2) at index n; 0 and 1 unused.
    pub c: [f64; MAX_DEGREE + 1],
    /// The highest degree present (2 ..= 8).
    pub degree: usize,
}

/// (2m - 1)/(m - 1) and m/(m - 1) for m = 2 ..= 9 (indices 0 and 1 unused): the constant
/// factors of the Legendre derivatives' recurrence, here and in the zonal series.
pub const RECURRENCE: [(f64, f64); MAX_DEGREE + 2] = {
    let mut t = [(0.0, 0.0); MAX_DEGREE + 2];
    let mut m = 2;
    while m < MAX_DEGREE + 2 {
        let mf = m as f64;
        t[m] = ((2.0 * mf - 1.0) / (mf - 1.0), mf / (mf - 1.0));
        m += 1;
    }
    t
};

/// The Earth's unnormalised zonal coefficients J_n at index n (n = 2 ..= 8): J2 is relay's
/// (EGM-96/WGS-84, as under `set gravity j2`), J3 to J8 EGM2008's.
pub const EARTH_ZONALS: [f64; MAX_DEGREE + 1] = [
    0.0,
    0.0,
    1.082_626_68e-3,
    -2.532_410_518_567_72e-6,
    -1.619_897_599_916_97e-6,
    -2.277_535_907_308_36e-7,
    5.406_665_762_838_13e-7,
    -3.523_609_052_589_17e-7,
    -2.047_980_885_909_90e-7,
];

/// mu J_n R^n at index n, km^(n+3)/s^2: the coefficients [`acceleration`] takes.
pub fn scaled(mu_km3_s2: f64, radius_km: f64, j: &[f64; MAX_DEGREE + 1]) -> [f64; MAX_DEGREE + 1] {
    std::array::from_fn(|n| mu_km3_s2 * j[n] * radius_km.powi(n as i32))
}

/// The acceleration of the zonal terms 2 ..= `degree` beyond the point mass, km/s^2, with
/// `c` from [`scaled`]: (x F, y F, z F + G) with W_m = P'_m(z/r) / r^(m+2),
/// F = sum c_n W_{n+1} and G = -sum c_n W_n, the W by
/// r^2 W_m = ((2m-1) z W_{m-1} - m W_{m-2}) / (m-1) from W_0 = 0, W_1 = r^-3.
pub fn acceleration<D: DualNum<Primitive = f64> + Copy>(
    c: &[f64; MAX_DEGREE + 1],
    degree: usize,
    r: &[D; 3],
    inv_r2: D,
    inv_r3: D,
) -> [D; 3] {
    // With zq = z / r^2: W_m = a_m zq W_{m-1} - b_m W_{m-2} / r^2, a_m = (2m-1)/(m-1) and
    // b_m = m/(m-1) constants, so each degree waits on two multiply-adds only.
    let zq = r[2] * inv_r2;
    let mut w_prev2 = D::from(0.0);
    let mut w_prev = inv_r3;
    let (mut f, mut g) = (D::from(0.0), D::from(0.0));
    for m in 2..=degree + 1 {
        let (am, bm) = RECURRENCE[m];
        let w = zq * w_prev * am - w_prev2 * inv_r2 * bm;
        if m <= degree {
            g -= w * c[m];
        }
        if m >= 3 {
            f += w * c[m - 1];
        }
        w_prev2 = w_prev;
        w_prev = w;
    }
    [r[0] * f, r[1] * f, r[2] * f + g]
}

/// The zonal terms' potential energy per unit mass, mu/r sum J_n (R/r)^n P_n(z/r), km^2/s^2
/// (what the point mass's -mu/r is added to).
pub fn potential_km2_s2(
    mu_km3_s2: f64,
    radius_km: f64,
    j: &[f64; MAX_DEGREE + 1],
    degree: usize,
    r: &[f64; 3],
) -> f64 {
    let rn = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    let u = r[2] / rn;
    let (mut p_prev, mut p) = (1.0, u);
    let mut sum = 0.0;
    for (n, jn) in j.iter().enumerate().take(degree + 1).skip(2) {
        let nf = n as f64;
        let next = ((2.0 * nf - 1.0) * u * p - (nf - 1.0) * p_prev) / nf;
        p_prev = p;
        p = next;
        sum += jn * (radius_km / rn).powi(n as i32) * p;
    }
    mu_km3_s2 / rn * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    const MU: f64 = 398_600.441_8;
    const R: f64 = 6378.137;

    /// The potential's gradient by central differences of the closed form
    /// -mu/r sum J_n (R/r)^n P_n(z/r) (Legendre polynomials written out), as an
    /// independent check of the recurrence.
    fn gradient_of_closed_form(n: usize, r: [f64; 3]) -> [f64; 3] {
        let p = |u: f64| -> f64 {
            match n {
                2 => (3.0 * u * u - 1.0) / 2.0,
                3 => (5.0 * u.powi(3) - 3.0 * u) / 2.0,
                4 => (35.0 * u.powi(4) - 30.0 * u * u + 3.0) / 8.0,
                5 => (63.0 * u.powi(5) - 70.0 * u.powi(3) + 15.0 * u) / 8.0,
                6 => (231.0 * u.powi(6) - 315.0 * u.powi(4) + 105.0 * u * u - 5.0) / 16.0,
                7 => (429.0 * u.powi(7) - 693.0 * u.powi(5) + 315.0 * u.powi(3) - 35.0 * u) / 16.0,
                8 => {
                    (6435.0 * u.powi(8) - 12012.0 * u.powi(6) + 6930.0 * u.powi(4) - 1260.0 * u * u
                        + 35.0)
                        / 128.0
                }
                _ => unreachable!(),
            }
        };
        // The zonal part of the potential V (a = grad V): -mu/r J_n (R/r)^n P_n.
        let v = |x: [f64; 3]| {
            let rn = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            -MU / rn * EARTH_ZONALS[n] * (R / rn).powi(n as i32) * p(x[2] / rn)
        };
        std::array::from_fn(|i| {
            let h = 1e-3;
            let (mut a, mut b) = (r, r);
            a[i] += h;
            b[i] -= h;
            (v(a) - v(b)) / (2.0 * h)
        })
    }

    #[test]
    fn each_term_is_the_gradient_of_its_potential() {
        let points = [
            [7000.0, 0.0, 0.0],
            [5000.0, -3000.0, 4000.0],
            [-2000.0, 1500.0, -6500.0],
            [8946.5, 100.0, 3000.0],
        ];
        for n in 2..=MAX_DEGREE {
            let mut only = [0.0; MAX_DEGREE + 1];
            only[n] = EARTH_ZONALS[n];
            for r in points {
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let got = acceleration(
                    &scaled(MU, R, &only),
                    n,
                    &r,
                    1.0 / r2,
                    1.0 / (r2 * r2.sqrt()),
                );
                let want = gradient_of_closed_form(n, r);
                let size = want.iter().map(|x: &f64| x.abs()).fold(0.0, f64::max);
                for i in 0..3 {
                    assert!(
                        (got[i] - want[i]).abs() <= 1e-7 * size,
                        "J{n} at {r:?}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_potential_is_the_closed_form() {
        let r = [5000.0, -3000.0, 4000.0];
        let rn: f64 = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let u = r[2] / rn;
        let p2 = (3.0 * u * u - 1.0) / 2.0;
        let p3 = (5.0 * u.powi(3) - 3.0 * u) / 2.0;
        let want = MU / rn
            * (EARTH_ZONALS[2] * (R / rn).powi(2) * p2 + EARTH_ZONALS[3] * (R / rn).powi(3) * p3);
        let got = potential_km2_s2(MU, R, &EARTH_ZONALS, 3, &r);
        assert!((got - want).abs() < 1e-14 * want.abs());
    }
}
