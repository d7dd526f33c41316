//! Taylor-series integration of the J2 equations of motion (and, in `zonal.rs`, of J2 to
//! J8 with whatever forces an `Extra` adds: drag and the Moon and Sun): the series by
//! automatic differentiation (recurrences on the series of each intermediate), Jorba and
//! Zou's step.
//!
//! Written here because no Rust crate offers a Taylor integrator (heyoka, the reference
//! implementation, is C++ with an LLVM JIT). For the smooth, nearly circular orbits of a
//! relay network a series of order 19 steps more than a radian of orbit at a time, where
//! DOP853 needs some fifty steps of twelve evaluations per orbit; that is what makes one J2
//! propagation cost about what a Kepler solve does.
//!
//! The series of the acceleration -x g, -y g, -z g_z is built from r2 = x^2 + y^2 + z^2 and
//! its powers r^-3, r^-5, r^-7: g = mu r^-3 + k (r^-5 - 5 z^2 r^-7) and g_z = g + 2 k r^-5,
//! with k = 1.5 J2 mu R^2.
//!
//! Each order waits on the one before (its newest coefficients feed the next order's
//! products), so the cost is the length of that chain more than the count of
//! multiplications: every product sums its older terms first and adds the term with the
//! newest coefficient last, which took a 20,000 s propagation from 16 to 12 us.

use super::dop853::IntegrationError;

mod lanes;
pub(crate) mod mid;
mod zonal;
#[cfg(target_arch = "x86_64")]
pub(crate) use lanes::Avx;
#[cfg(test)]
pub(crate) use lanes::portable;
pub(crate) use lanes::{Lanes, Portable, dot, dot2, madd3, sums};
pub(crate) use mid::Mid;
pub(crate) use zonal::Cut;
pub use zonal::{MAX_DEGREE, RECURRENCE, ZonalField};

/// The highest order used (at tolerances down to about 1e-16).
pub const MAX_ORDER: usize = 23;

/// The order for a relative tolerance `tol`: ceil(-ln(tol) / 2) + 5. Jorba and Zou's rule
/// (+ 1) keeps the step near the series' radius of convergence; relay's orbits are nearly
/// circular, their series converge far beyond it, and four more orders lengthen the steps
/// more than they cost. Measured in instructions at 1e-12 over 20,000 s: order 19 takes
/// 15 % fewer than order 15 on a circular orbit at 8946.5 km, and 7 % fewer on an orbit of
/// e = 0.2 at 51.6 deg (orders 17 and 21 are in between).
pub fn order_for(tol: f64) -> usize {
    let p = (-tol.ln() / 2.0).ceil() as isize + 5;
    p.clamp(8, MAX_ORDER as isize) as usize
}

/// The coefficients of the field: mu (km^3/s^2) and k = 1.5 J2 mu R^2 (km^5/s^2).
#[derive(Debug, Clone, Copy)]
pub struct J2Coefficients {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// 1.5 J2 mu R^2, km^5/s^2.
    pub k_km5_s2: f64,
}

/// The Taylor series of the state over one step: `c[i][n]` is the n-th coefficient of
/// component i (x, y, z, vx, vy, vz) in powers of the time since the step's start.
pub(crate) struct Series<const L: usize> {
    c: [[f64; L]; 6],
    order: usize,
}

/// What makes the series of a step: the J2 field's recurrences or the zonal ones.
trait Maker<const L: usize> {
    /// The series of order `order` (< L) of the motion from `y0` at mission time `t_s`,
    /// written to `out` (whose order it sets).
    fn series(&mut self, y0: &[f64; 6], t_s: f64, order: usize, out: &mut Series<L>);

    /// The step `h_s` (> 0, taken in the integration's direction) cut where the forces
    /// change their formula within it (an atmosphere's band, an ephemeris window).
    fn limit(&mut self, _sr: &Series<L>, h_s: f64) -> f64 {
        h_s
    }

    /// Whether a body at `y` has come down on the surface (where an atmosphere holds it).
    fn fallen(&self, _y: &[f64; 6]) -> bool {
        false
    }
}

/// Forces added to the zonal field's series, order by order.
pub(crate) trait Extra<const L: usize, const Z: usize> {
    /// Readies the step from `y0` at mission time `t_s`.
    fn begin(&mut self, _y0: &[f64; 6], _t_s: f64) {}

    /// Sums what order `n` needs of the older terms, before the order's newest
    /// coefficients are made (so that the two overlap).
    fn prepare<I: Lanes>(&mut self, _lanes: I, _n: usize) {}

    /// The added acceleration's coefficient of order `n`, from the motion's series `x`
    /// (set to order `n`) and r^2's coefficient of order `n`.
    fn at(&mut self, n: usize, x: &[Mid<L, Z>; 6], r2n: f64) -> [f64; 3];

    /// The step `h_s` (> 0) cut where the added forces change their formula within it.
    fn limit(&mut self, _sr: &Series<L>, h_s: f64) -> f64 {
        h_s
    }

    /// Whether a body at `y` has come down on the surface.
    fn fallen(&self, _y: &[f64; 6]) -> bool {
        false
    }
}

/// No added force.
pub(crate) struct NoExtra;

impl<const L: usize, const Z: usize> Extra<L, Z> for NoExtra {
    #[inline(always)]
    fn at(&mut self, _n: usize, _x: &[Mid<L, Z>; 6], _r2n: f64) -> [f64; 3] {
        [0.0; 3]
    }
}

impl<const L: usize> Series<L> {
    /// The state `h_s` after the series' origin (Horner).
    pub(crate) fn eval(&self, h_s: f64) -> [f64; 6] {
        std::array::from_fn(|i| self.component(i, h_s))
    }

    /// Component `i` at `h_s` after the series' origin (Horner).
    fn component(&self, i: usize, h_s: f64) -> f64 {
        let c = &self.c[i];
        let mut acc = c[self.order];
        for n in (0..self.order).rev() {
            acc = acc * h_s + c[n];
        }
        acc
    }

    /// The order of the series.
    pub(crate) fn order(&self) -> usize {
        self.order
    }

    /// |r|^2 at `h_s` after the series' origin, km^2.
    pub(crate) fn radius2_km2(&self, h_s: f64) -> f64 {
        (0..3)
            .map(|i| self.component(i, h_s).powi(2))
            .fold(0.0, |a, b| a + b)
    }

    /// |r| at `h_s` after the series' origin, km.
    pub(crate) fn radius_km(&self, h_s: f64) -> f64 {
        self.radius2_km2(h_s).sqrt()
    }
}

/// One Taylor series of at most `L` coefficients, kept forwards and, zero-padded, in
/// reverse (`Z` = 2 L), so that every Cauchy product sum_j a_j b_{n-j} is one dot product
/// over whole groups of four: the reversed side is zero for j > n, whatever the forward
/// side holds there. That is also why the buffers can be reused from step to step
/// without clearing them (every stale entry meets a zero).
#[derive(Clone, Copy)]
pub(crate) struct Coefs<const L: usize, const Z: usize> {
    pub(crate) fwd: [f64; L],
    rev: [f64; Z],
}

impl<const L: usize, const Z: usize> Coefs<L, Z> {
    /// Where b_0 sits in `rev`.
    const C: usize = L - 1;
    pub(crate) const ZERO: Self = Coefs {
        fwd: [0.0; L],
        rev: [0.0; Z],
    };

    pub(crate) fn set(&mut self, n: usize, v: f64) {
        self.fwd[n] = v;
        self.rev[Self::C - n] = v;
    }

    /// [b_n, b_{n-1}, ..., b_0, 0, ...]: entry j is b_{n-j}.
    #[inline(always)]
    pub(crate) fn window(&self, n: usize) -> &[f64; L] {
        self.rev[Self::C - n..Self::C - n + L]
            .try_into()
            .expect("Z is 2 L")
    }
}

/// The series of every intermediate, reused from step to step.
struct Work<const L: usize, const Z: usize> {
    x: [Coefs<L, Z>; 6],
    /// r2 = x^2 + y^2 + z^2 without its constant term, j r2_j (for the power
    /// recurrences), and z^2.
    r2_tail: [f64; L],
    jr2: [f64; L],
    z2: [f64; L],
    /// r^-3, r^-5 and r^-7: the first as a power of r2, the others by division by r2.
    w: [Coefs<L, Z>; 3],
    g: Coefs<L, Z>,
    gz: Coefs<L, Z>,
}

impl<const L: usize, const Z: usize> Work<L, Z> {
    fn new() -> Box<Self> {
        const { assert!(L.is_multiple_of(4) && Z >= 2 * L) };
        Box::new(Work {
            x: [Coefs::ZERO; 6],
            r2_tail: [0.0; L],
            jr2: [0.0; L],
            z2: [0.0; L],
            w: [Coefs::ZERO; 3],
            g: Coefs::ZERO,
            gz: Coefs::ZERO,
        })
    }
}

/// The J2 series' work space and field, and the AVX lanes where the processor has them.
struct J2Maker<'a, const L: usize, const Z: usize> {
    work: Box<Work<L, Z>>,
    field: &'a J2Coefficients,
    #[cfg(target_arch = "x86_64")]
    avx: Option<Avx>,
}

impl<'a, const L: usize, const Z: usize> J2Maker<'a, L, Z> {
    fn new(field: &'a J2Coefficients) -> Self {
        J2Maker {
            work: Work::new(),
            field,
            #[cfg(target_arch = "x86_64")]
            avx: Avx::detect(),
        }
    }
}

impl<const L: usize, const Z: usize> Maker<L> for J2Maker<'_, L, Z> {
    #[inline(always)]
    fn series(&mut self, y0: &[f64; 6], _t_s: f64, order: usize, out: &mut Series<L>) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = self.avx {
            // SAFETY: `avx` proves that the processor has AVX.
            *out = unsafe { series_avx(&mut self.work, avx, self.field, y0, order) };
            return;
        }
        *out = series(&mut self.work, Portable, self.field, y0, order);
    }
}

/// [`series`] on AVX lanes, compiled with AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
fn series_avx<const L: usize, const Z: usize>(
    work: &mut Work<L, Z>,
    lanes: Avx,
    f: &J2Coefficients,
    y0: &[f64; 6],
    order: usize,
) -> Series<L> {
    series(work, lanes, f, y0, order)
}

/// The series of order `order` (< L) of the motion from `y0`, on the vector `lanes`.
#[inline(always)]
fn series<const L: usize, const Z: usize, I: Lanes>(
    work: &mut Work<L, Z>,
    lanes: I,
    f: &J2Coefficients,
    y0: &[f64; 6],
    order: usize,
) -> Series<L> {
    let Work {
        x,
        r2_tail,
        jr2,
        z2,
        w,
        g,
        gz,
    } = work;
    for (i, xi) in x.iter_mut().enumerate() {
        xi.set(0, y0[i]);
    }
    let (mut r2_0, mut inv_r2_0) = (0.0, 0.0);
    for n in 0..order {
        // Terms j > n are zero on one side or the other: sum the groups of four up to n.
        let m = n / 4 + 1;
        // Each product whose newest factor is made in this order is summed first over the
        // older terms, with the new coefficient's slot zeroed, and the newest term added
        // last: the long sums then wait on nothing made in this order.
        g.set(n, 0.0);
        gz.set(n, 0.0);
        w[1].set(n, 0.0);
        w[2].set(n, 0.0);
        let (ax_old, ay_old) = dot2(lanes, &x[0].fwd, &x[1].fwd, g.window(n), m);
        let az_old = dot(lanes, &x[2].fwd, gz.window(n), m);
        // (No closure here: one would be compiled apart, without the lanes' AVX.)
        let (xx, yy, zz) = (
            dot(lanes, &x[0].fwd, x[0].window(n), m),
            dot(lanes, &x[1].fwd, x[1].window(n), m),
            dot(lanes, &x[2].fwd, x[2].window(n), m),
        );
        let r2n = xx + yy + zz;
        z2[n] = zz;
        // z^2 r^-7 over its older terms.
        let sz_old;
        if n == 0 {
            r2_0 = r2n;
            inv_r2_0 = 1.0 / r2n;
            let w3 = inv_r2_0 * inv_r2_0.sqrt();
            w[0].set(0, w3);
            w[1].set(0, w3 * inv_r2_0);
            w[2].set(0, w3 * inv_r2_0 * inv_r2_0);
            sz_old = 0.0;
        } else {
            r2_tail[n] = r2n;
            jr2[n] = n as f64 * r2n;
            // r^-3 by the power rule, n r2_0 w_n = sum_{j=1..=n} (-j/2 - n) r2_j w_{n-j};
            // then r^-5 and r^-7 by division, r2 w_{k+1} = w_k, one sum each:
            // w_{k+1,n} = (w_{k,n} - sum_{j=1..=n} r2_j w_{k+1,n-j}) / r2_0.
            let nf = n as f64;
            let (sj, s0) = dot2(lanes, jr2, r2_tail, w[0].window(n), m);
            let s5 = dot(lanes, r2_tail, w[1].window(n), m);
            let s7;
            (s7, sz_old) = dot2(lanes, r2_tail, z2, w[2].window(n), m);
            let w3 = (-0.5 * sj - nf * s0) * (1.0 / (nf * r2_0));
            w[0].set(n, w3);
            let w5 = (w3 - s5) * inv_r2_0;
            w[1].set(n, w5);
            w[2].set(n, (w5 - s7) * inv_r2_0);
        }
        // g = mu r^-3 + k (r^-5 - 5 z^2 r^-7), g_z = g + 2 k r^-5.
        let s = sz_old + z2[0] * w[2].fwd[n];
        let w5 = w[1].fwd[n];
        let gn = f.mu_km3_s2 * w[0].fwd[n] + f.k_km5_s2 * (w5 - 5.0 * s);
        let gzn = gn + 2.0 * f.k_km5_s2 * w5;
        g.set(n, gn);
        gz.set(n, gzn);
        let a = [
            ax_old + x[0].fwd[0] * gn,
            ay_old + x[1].fwd[0] * gn,
            az_old + x[2].fwd[0] * gzn,
        ];
        let inv = 1.0 / (n + 1) as f64;
        for i in 0..3 {
            let v = x[i + 3].fwd[n] * inv;
            x[i].set(n + 1, v);
            x[i + 3].set(n + 1, -a[i] * inv);
        }
    }
    Series {
        c: std::array::from_fn(|i| x[i].fwd),
        order,
    }
}

/// The largest step for which the last two terms of the series stay below the tolerance
/// (Jorba and Zou's first step control), relative to the size of position and velocity.
fn step_size<const L: usize>(sr: &Series<L>, tol: f64) -> f64 {
    let p = sr.order;
    let size = |range: std::ops::Range<usize>, n: usize| {
        range.map(|i| sr.c[i][n].abs()).fold(0.0_f64, f64::max)
    };
    let (scale_r, scale_v) = (1.0 + size(0..3, 0), 1.0 + size(3..6, 0));
    let mut h = f64::INFINITY;
    for n in [p - 1, p] {
        let rel = (size(0..3, n) / scale_r).max(size(3..6, n) / scale_v);
        if rel > 0.0 {
            h = h.min((tol / rel).powf(1.0 / n as f64));
        }
    }
    h
}

/// What an integration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorRun {
    /// The state at the end.
    pub y: [f64; 6],
    /// Steps taken.
    pub steps: usize,
}

/// The largest number of steps one integration may take.
pub const MAX_STEPS: usize = 2_000_000;

/// Integrates the motion from `y0` (km, km/s) over `duration_s` (either sign), each step's
/// truncation held below `tol` relative to the size of position and velocity.
pub fn integrate(
    f: &J2Coefficients,
    y0: &[f64; 6],
    duration_s: f64,
    tol: f64,
) -> Result<TaylorRun, IntegrationError> {
    check_start(y0, duration_s)?;
    let order = order_for(tol);
    match order {
        0..=15 => run(
            &mut J2Maker::<16, 32>::new(f),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
        16..=19 => run(
            &mut J2Maker::<20, 40>::new(f),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
        _ => run(
            &mut J2Maker::<24, 48>::new(f),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
    }
}

/// Coefficient slots of the integrations with added forces (every order to [`MAX_ORDER`]).
pub(crate) const LX: usize = 24;
/// Their reversed buffers' length.
pub(crate) const ZX: usize = 2 * LX;

/// [`integrate_zonal`] with the forces `extra` adds, from mission time `t0_s`.
pub(crate) fn integrate_zonal_with<E: Extra<LX, ZX>>(
    f: &ZonalField,
    extra: E,
    t0_s: f64,
    y0: &[f64; 6],
    duration_s: f64,
    tol: f64,
) -> Result<TaylorRun, IntegrationError> {
    check_start(y0, duration_s)?;
    run(
        &mut zonal::Work::<LX, ZX, E>::with_extra(f, extra, tol),
        t0_s,
        y0,
        duration_s,
        tol,
        order_for(tol),
    )
}

/// [`integrate`] under the zonal field of degree 3 to 8.
pub fn integrate_zonal(
    f: &ZonalField,
    y0: &[f64; 6],
    duration_s: f64,
    tol: f64,
) -> Result<TaylorRun, IntegrationError> {
    check_start(y0, duration_s)?;
    let order = order_for(tol);
    match order {
        0..=15 => run(
            &mut zonal::Work::<16, 32>::new(f, tol),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
        16..=19 => run(
            &mut zonal::Work::<20, 40>::new(f, tol),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
        _ => run(
            &mut zonal::Work::<24, 48>::new(f, tol),
            0.0,
            y0,
            duration_s,
            tol,
            order,
        ),
    }
}

fn check_start(y0: &[f64; 6], duration_s: f64) -> Result<(), IntegrationError> {
    if !duration_s.is_finite() || y0.iter().any(|v| !v.is_finite()) {
        return Err(IntegrationError::NotFinite { t_s: 0.0 });
    }
    Ok(())
}

/// Integrates with the series of `maker`, at most `L` coefficients each, from mission
/// time `t0_s`.
fn run<const L: usize>(
    maker: &mut impl Maker<L>,
    t0_s: f64,
    y0: &[f64; 6],
    duration_s: f64,
    tol: f64,
    order: usize,
) -> Result<TaylorRun, IntegrationError> {
    let mut out = TaylorRun { y: *y0, steps: 0 };
    let mut sr = Series {
        c: [[0.0; L]; 6],
        order,
    };
    let dir = duration_s.signum();
    let mut t = 0.0;
    while (duration_s - t) * dir > 0.0 {
        // A stop is looked for every 16 steps (its flag is a thread-local read).
        if out.steps.is_multiple_of(16) && crate::astro::interrupt::requested() {
            return Err(IntegrationError::Interrupted);
        }
        if out.steps >= MAX_STEPS {
            return Err(IntegrationError::TooManySteps {
                steps: out.steps,
                t_s: t,
            });
        }
        maker.series(&out.y, t0_s + t, order, &mut sr);
        let h = step_size(&sr, tol);
        if h.is_nan() {
            return Err(IntegrationError::NotFinite { t_s: t });
        }
        let remaining = (duration_s - t).abs();
        let h = maker.limit(&sr, h.min(remaining));
        if h <= 16.0 * f64::EPSILON * t.abs().max(duration_s.abs() * 1e-3) && h < remaining {
            return Err(IntegrationError::StepTooSmall { t_s: t });
        }
        let y = sr.eval(dir * h);
        if y.iter().any(|v| !v.is_finite()) {
            return Err(IntegrationError::NotFinite { t_s: t });
        }
        if maker.fallen(&y) {
            return Err(IntegrationError::Fell { t_s: t + dir * h });
        }
        out.y = y;
        out.steps += 1;
        t = if h == remaining {
            duration_s
        } else {
            t + dir * h
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
