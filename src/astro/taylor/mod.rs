//! The Taylor-series integrator: Jorba and Zou's step over series made by automatic
//! differentiation (recurrences on the series of each intermediate), for the J2 field
//! here and for J2 to J8 with whatever forces an `Extra` adds (drag, the Moon and Sun) in
//! `force/zonal_series.rs`.
//!
//! Written here because no Rust crate offers a Taylor integrator (heyoka, the reference
//! implementation, is C++ with an LLVM JIT). For the smooth, nearly circular orbits of a
//! relay network a series of order 19 steps more than a radian of orbit at a time, where
//! DOP853 needs some fifty steps of twelve evaluations per orbit; that is what makes one J2
//! propagation cost about what a Kepler solve does.
//!
//! The rooms: `j2.rs` the J2 field's series; `recurrence.rs` one step of each recurrence
//! (a power, a square root, an exponential); `lanes.rs` the dot products every Cauchy
//! product comes down to, on SSE2 or AVX; `mid.rs` products summed over their middle
//! terms, for the zonal series and the forces added to it.

use super::dop853::IntegrationError;

mod j2;
mod lanes;
/// Series whose products are summed over their middle terms, for the zonal series and the
/// forces added to it.
pub(crate) mod mid;
/// One step of each recurrence the Taylor series are built from.
pub(crate) mod recurrence;
pub use j2::J2Coefficients;
use j2::J2Maker;
#[cfg(target_arch = "x86_64")]
pub(crate) use lanes::Avx;
#[cfg(test)]
pub(crate) use lanes::portable;
pub(crate) use lanes::{Lanes, Portable, dot, dot2, madd3, sums};
pub(crate) use mid::Mid;

/// Evaluates `body` with the coefficient slots `L` (a multiple of four above `order`) and
/// the reversed buffers' length `Z` = 2 L that order `order` needs: the one place the
/// orders meet the buffer sizes.
macro_rules! with_slots {
    ($order:expr, $l:ident, $z:ident => $body:expr) => {
        match $order {
            0..=15 => {
                const $l: usize = 16;
                const $z: usize = 32;
                $body
            }
            16..=19 => {
                const $l: usize = 20;
                const $z: usize = 40;
                $body
            }
            _ => {
                const $l: usize = 24;
                const $z: usize = 48;
                $body
            }
        }
    };
}
pub(crate) use with_slots;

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

/// The Taylor series of the state over one step: `c[i][n]` is the n-th coefficient of
/// component i (x, y, z, vx, vy, vz) in powers of the time since the step's start.
pub(crate) struct Series<const L: usize> {
    pub(crate) c: [[f64; L]; 6],
    pub(crate) order: usize,
}

/// What makes the series of a step: the J2 field's recurrences or the zonal ones.
pub(crate) trait Maker<const L: usize> {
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
    with_slots!(order, L, Z => {
        let mut maker = J2Maker::<L, Z>::new(f);
        let done = run(&mut maker, 0.0, y0, duration_s, tol, order);
        if done.is_ok() {
            maker.work.give_back();
        }
        done
    })
}

pub(crate) fn check_start(y0: &[f64; 6], duration_s: f64) -> Result<(), IntegrationError> {
    if !duration_s.is_finite() || y0.iter().any(|v| !v.is_finite()) {
        return Err(IntegrationError::NotFinite { t_s: 0.0 });
    }
    Ok(())
}

/// Integrates with the series of `maker`, at most `L` coefficients each, from mission
/// time `t0_s`.
pub(crate) fn run<const L: usize>(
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
