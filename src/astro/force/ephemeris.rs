//! Where the Moon and the Sun are, in the mission frame (mean equator and equinox of
//! J2000, EME2000), from analytic series, interpolated for the integrator.
//!
//! The Sun is the IAU SOFA `epv00` (a VSOP2000 solution, within 11.2 km of DE405 over
//! 1900-2100), from the `sofars` crate. The Moon is ELP/MPP02 (Chapront and Francou,
//! fitted to DE405) from the `stem-branch` crate, which gives it only as a place in the
//! ecliptic of date: its precession in longitude (the crate's own series) and its nutation
//! in longitude (IAU 2000B) are taken off again, and the J2000 ecliptic is turned to the
//! equator by the obliquity of J2000. Measured against JPL's DE421 over 1950-2050: the
//! Moon within 1.2 km, the Sun within 10.6 km.
//!
//! Each series costs tens of microseconds, so the integrator reads Chebyshev
//! interpolants instead: each body's position over fixed windows of time (a day for the
//! Moon, eight for the Sun), fitted at 10 nodes when first needed and kept per thread.
//! The interpolation error (under a metre) is far below the series' own; a kilometre in
//! the Moon's place moves a LEO orbit by micrometres in a day.

use super::super::Vec3;
use std::cell::RefCell;
use std::collections::HashMap;

/// Seconds in a day.
const DAY_S: f64 = 86_400.0;
/// The astronomical unit, km (IAU 2012).
const AU_KM: f64 = 149_597_870.7;
/// Julian date of J2000 (TT).
const J2000_JD: f64 = 2_451_545.0;
/// Arcseconds to radians.
const ARCSEC: f64 = std::f64::consts::PI / 648_000.0;
/// The mean obliquity of the ecliptic at J2000 (IAU 2006), arcsec.
const OBLIQUITY_J2000_ARCSEC: f64 = 84_381.406;

/// A body whose position the force model needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// The Moon.
    Moon,
    /// The Sun.
    Sun,
}

impl Body {
    /// The width of one interpolation window, s.
    pub(crate) fn window_s(self) -> f64 {
        match self {
            Body::Moon => DAY_S,
            Body::Sun => 8.0 * DAY_S,
        }
    }
}

/// The span the series are used over: 1900-2100 (epv00's own: at most 100 Julian years
/// from J2000, so a window fitted up to its end never asks past it), TT seconds after J2000.
pub const SPAN_TT_S: (f64, f64) = (-36_524.5 * DAY_S, 36_525.0 * DAY_S);

/// The body's geocentric position from its series at `tt_s` (TT seconds after J2000), km;
/// None outside [`SPAN_TT_S`].
pub fn series_position_km(body: Body, tt_s: f64) -> Option<Vec3> {
    if !(SPAN_TT_S.0..=SPAN_TT_S.1).contains(&tt_s) {
        return None;
    }
    let jd = J2000_JD + tt_s / DAY_S;
    match body {
        Body::Sun => {
            let (helio, _) = sofars::eph::epv00(J2000_JD, tt_s / DAY_S)?;
            Some(-Vec3::new(helio[0][0], helio[0][1], helio[0][2]) * AU_KM)
        }
        Body::Moon => {
            let m = stem_branch::moon_position(jd);
            let t = tt_s / (DAY_S * 36_525.0);
            // The crate's precession in longitude and IAU 2000B's nutation, taken back.
            let p_a = 5028.796195 * t + 1.1054348 * t * t - 0.00007964 * t * t * t;
            let (dpsi, _) = sofars::pnp::nut00b(J2000_JD, tt_s / DAY_S);
            let lon = m.longitude_degrees.to_radians() - p_a * ARCSEC - dpsi;
            let lat = m.latitude_degrees.to_radians();
            let (x, y, z) = (
                m.distance_km * lat.cos() * lon.cos(),
                m.distance_km * lat.cos() * lon.sin(),
                m.distance_km * lat.sin(),
            );
            let (s, c) = (OBLIQUITY_J2000_ARCSEC * ARCSEC).sin_cos();
            Some(Vec3::new(x, c * y - s * z, s * y + c * z))
        }
    }
}

/// Chebyshev nodes per window.
pub(crate) const NODES: usize = 10;

/// One window's interpolant: Chebyshev coefficients of x, y, z; and, for the Taylor
/// integrator, the same polynomials in powers of the window's x in [-1, 1], with those
/// of the body's pull on the Earth's centre per unit mu, b / |b|^3 (km^-2).
#[derive(Debug, Clone, Copy)]
pub struct Window {
    c: [[f64; NODES]; 3],
    /// The power coefficients by degree: x, y, z, then the pull's three.
    powers: [[f64; 6]; NODES],
}

impl Window {
    fn fit(body: Body, start_s: f64) -> Window {
        let w = body.window_s();
        let n = NODES as f64;
        let mut values = [[0.0; NODES]; 3];
        let mut pulls = [[0.0; NODES]; 3];
        let mut theta = [0.0; NODES];
        for k in 0..NODES {
            theta[k] = std::f64::consts::PI * (k as f64 + 0.5) / n;
            let x = theta[k].cos();
            // Windows reach a little past the span's ends: the nearest covered date there.
            let t = (start_s + 0.5 * (x + 1.0) * w).clamp(SPAN_TT_S.0, SPAN_TT_S.1);
            let p = series_position_km(body, t).unwrap_or_default();
            let pull = p / p.norm().powi(3);
            for i in 0..3 {
                values[i][k] = p[i];
                pulls[i][k] = pull[i];
            }
        }
        let chebyshev = |values: &[[f64; NODES]; 3]| {
            let mut c = [[0.0; NODES]; 3];
            for i in 0..3 {
                for (j, cj) in c[i].iter_mut().enumerate() {
                    let s: f64 = (0..NODES)
                        .map(|k| values[i][k] * (j as f64 * theta[k]).cos())
                        .sum();
                    *cj = s * 2.0 / n;
                }
                c[i][0] *= 0.5;
            }
            c
        };
        let c = chebyshev(&values);
        let position = c.map(|ci| to_powers(&ci));
        let pull = chebyshev(&pulls).map(|ci| to_powers(&ci));
        Window {
            c,
            powers: std::array::from_fn(|j| {
                std::array::from_fn(|i| {
                    if i < 3 {
                        position[i][j]
                    } else {
                        pull[i - 3][j]
                    }
                })
            }),
        }
    }

    /// The Taylor coefficients in seconds after `x0` (of the window's [-1, 1], whose
    /// unit is `kappa` per second), by degree, of the position (km, the first three)
    /// and of the pull b / |b|^3 (km^-2, the last three): the window's polynomials
    /// shifted to `x0` by repeated synthetic division, then scaled. The six run side by
    /// side: six independent chains of products, where one after another each would
    /// wait on its own.
    #[inline(always)]
    pub(crate) fn taylor(&self, x0: f64, kappa: f64) -> [[f64; 6]; NODES] {
        let mut q = self.powers;
        for k in 0..NODES {
            for j in (k..NODES - 1).rev() {
                let next = q[j + 1];
                for (qi, ni) in q[j].iter_mut().zip(next) {
                    *qi += x0 * ni;
                }
            }
        }
        let mut scale = 1.0;
        for qj in q.iter_mut() {
            for qi in qj.iter_mut() {
                *qi *= scale;
            }
            scale *= kappa;
        }
        q
    }

    /// Clenshaw's sum at x in [-1, 1], the three components side by side.
    fn eval(&self, x: f64) -> Vec3 {
        let (mut b1, mut b2) = ([0.0; 3], [0.0; 3]);
        let x2 = 2.0 * x;
        for j in (1..NODES).rev() {
            for i in 0..3 {
                let b = x2 * b1[i] - b2[i] + self.c[i][j];
                b2[i] = b1[i];
                b1[i] = b;
            }
        }
        Vec3::new(
            x * b1[0] - b2[0] + self.c[0][0],
            x * b1[1] - b2[1] + self.c[1][0],
            x * b1[2] - b2[2] + self.c[2][0],
        )
    }
}

/// A Chebyshev series' coefficients in powers of x (T_{j+1} = 2 x T_j - T_{j-1}; at
/// degree 9 on [-1, 1] this loses about three digits, far below the fit's own error).
fn to_powers(c: &[f64; NODES]) -> [f64; NODES] {
    let mut out = [0.0; NODES];
    let (mut prev, mut cur) = ([0.0; NODES], [0.0; NODES]);
    cur[0] = 1.0;
    for (j, cj) in c.iter().enumerate() {
        for k in 0..NODES {
            out[k] += cj * cur[k];
        }
        // T_{j+1} = 2 x T_j - T_{j-1}, T_1 = x.
        let mut next = [0.0; NODES];
        for k in 0..NODES - 1 {
            next[k + 1] = if j == 0 { cur[k] } else { 2.0 * cur[k] };
        }
        if j > 0 {
            for k in 0..NODES {
                next[k] -= prev[k];
            }
        }
        prev = cur;
        cur = next;
    }
    out
}

/// The windows fitted so far on this thread (a bounded map: cleared when it grows past
/// a few years of windows).
#[derive(Default)]
struct Cache {
    windows: HashMap<(Body, i64), Window>,
}

const CACHE_LIMIT: usize = 4096;

thread_local! {
    static CACHE: RefCell<Cache> = RefCell::new(Cache::default());
}

/// A body's interpolants as one integration reads them: the window in use kept at hand,
/// others taken from the thread's cache.
#[derive(Debug, Clone, Copy)]
pub struct Reader {
    body: Body,
    /// 1 / the window's width, 1/s.
    per_s: f64,
    /// The window at hand: its start (TT s), its end, and its interpolant.
    window: Option<(f64, f64, Window)>,
}

impl Reader {
    /// A reader of `body`.
    pub fn new(body: Body) -> Self {
        Reader {
            body,
            per_s: 1.0 / body.window_s(),
            window: None,
        }
    }

    /// The body's geocentric position at `tt_s`, km.
    pub fn position_km(&mut self, tt_s: f64) -> Vec3 {
        if let Some((t0, t1, win)) = &self.window
            && (*t0..*t1).contains(&tt_s)
        {
            return win.eval(2.0 * (tt_s - t0) * self.per_s - 1.0);
        }
        let k = (tt_s * self.per_s).floor();
        let w = self.body.window_s();
        let win = window(self.body, k as i64);
        self.window = Some((k * w, (k + 1.0) * w, win));
        win.eval(2.0 * (tt_s - k * w) * self.per_s - 1.0)
    }
}

/// The Moon's and Sun's readers of one integration.
#[derive(Debug)]
pub struct Readers(RefCell<[Reader; 2]>);

impl Default for Readers {
    fn default() -> Self {
        Readers(RefCell::new([
            Reader::new(Body::Moon),
            Reader::new(Body::Sun),
        ]))
    }
}

impl Readers {
    /// The body's geocentric position at `tt_s`, km.
    pub fn position_km(&self, body: Body, tt_s: f64) -> Vec3 {
        let slot = match body {
            Body::Moon => 0,
            Body::Sun => 1,
        };
        self.0.borrow_mut()[slot].position_km(tt_s)
    }
}

/// Window `key` of `body` (it starts at `key` times the body's window width, TT s) from
/// the thread's cache (fitted when first needed).
pub(crate) fn window(body: Body, key: i64) -> Window {
    let w = body.window_s();
    CACHE.with(|cell| {
        let mut cache = cell.borrow_mut();
        if cache.windows.len() >= CACHE_LIMIT {
            cache.windows.clear();
        }
        *cache
            .windows
            .entry((body, key))
            .or_insert_with(|| Window::fit(body, key as f64 * w))
    })
}

/// The body's geocentric position at `tt_s` (TT seconds after J2000), km, from the
/// interpolants (callers keep `tt_s` within [`SPAN_TT_S`]).
pub fn position_km(body: Body, tt_s: f64) -> Vec3 {
    Reader::new(body).position_km(tt_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolants_follow_the_series() {
        for body in [Body::Moon, Body::Sun] {
            for i in 0..40 {
                let t = -3.0e8 + i as f64 * 1.37e7 + 12_345.6;
                let (a, b) = (position_km(body, t), series_position_km(body, t).unwrap());
                assert!((a - b).norm() < 1e-3, "{body:?} at {t}: {}", (a - b).norm());
            }
        }
    }

    #[test]
    fn the_bodies_are_where_de421_puts_them() {
        // JPL DE421 (read with jplephem), geocentric ICRF, km, at TT days after J2000.
        let cases: [(f64, [f64; 3], [f64; 3]); 8] = [
            (
                -18262.5,
                [186511.675, 312836.789, 164402.439],
                [27334093.6, -132596409.9, -57505195.1],
            ),
            (
                -9000.25,
                [177640.695, 315348.232, 135781.114],
                [94586555.7, 108135033.0, 46889983.4],
            ),
            (
                -1234.75,
                [-339058.549, 211651.416, 65377.826],
                [-119816589.6, 85096544.6, 36894114.3],
            ),
            (
                0.0,
                [-291608.385, -266716.833, -76102.487],
                [26499033.6, -132757417.4, -57556718.4],
            ),
            (
                3652.5,
                [-81376.434, 319318.186, 143383.797],
                [26331886.6, -132783019.5, -57564916.1],
            ),
            (
                9131.125,
                [121298.208, -319434.137, -173138.269],
                [25764905.7, -132886132.6, -57604856.7],
            ),
            (
                14610.0,
                [-210912.455, 303895.930, 162151.997],
                [25840032.6, -132868652.4, -57591248.9],
            ),
            (
                18262.5,
                [359580.599, 98050.668, 66910.924],
                [25672815.0, -132903322.9, -57602711.9],
            ),
        ];
        for (day, moon, sun) in cases {
            let t = day * DAY_S;
            let m = (position_km(Body::Moon, t) - Vec3::from(moon)).norm();
            let s = (position_km(Body::Sun, t) - Vec3::from(sun)).norm();
            // The bounds are 10 km and 1000 km; the series do better.
            assert!(m < 2.0, "Moon at day {day}: {m} km");
            assert!(s < 15.0, "Sun at day {day}: {s} km");
        }
    }

    #[test]
    fn the_taylor_coefficients_are_the_window_polynomials_around_a_time() {
        for body in [Body::Moon, Body::Sun] {
            let w = body.window_s();
            let key = 2400;
            let win = window(body, key);
            let t0 = key as f64 * w + 0.3 * w;
            let kappa = 2.0 / w;
            let coefs = win.taylor(2.0 * (t0 - key as f64 * w) / w - 1.0, kappa);
            let sum = |i: usize, tau: f64| coefs.iter().rev().fold(0.0, |acc, c| acc * tau + c[i]);
            for tau in [-3000.0, 0.0, 1200.0, 9000.0] {
                let want = win.eval(2.0 * (t0 + tau - key as f64 * w) / w - 1.0);
                let b = series_position_km(body, t0 + tau).unwrap();
                for i in 0..3 {
                    let got = sum(i, tau);
                    assert!((got - want[i]).abs() < 1e-11 * want.norm(), "{body:?} {i}");
                    let g = sum(i + 3, tau);
                    let gw = b[i] / b.norm().powi(3);
                    assert!(
                        (g - gw).abs() < 1e-7 * (1.0 / b.norm_squared()),
                        "{body:?} pull {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn outside_1900_to_2100_there_is_no_position() {
        assert!(series_position_km(Body::Sun, -37_000.0 * DAY_S).is_none());
        assert!(series_position_km(Body::Moon, 37_000.0 * DAY_S).is_none());
    }
}
