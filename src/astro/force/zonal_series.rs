//! The Taylor series of motion under the zonal harmonics J2 to J8, and its integration
//! (with whatever forces an `Extra` adds), by the recurrence of the
//! derivatives of the Legendre polynomials.
//!
//! With u = z / r and W_m = P'_m(u) / r^(m+2), the field's acceleration is
//! a = -mu r / r^3 + (x F, y F, z F + G) with F = mu sum_n J_n R^n W_{n+1} and
//! G = -mu sum_n J_n R^n W_n, and (m - 1) P'_m = (2m - 1) u P'_{m-1} - m P'_{m-2} gives
//! r^2 W_m = ((2m - 1) z W_{m-1} - m W_{m-2}) / (m - 1), from W_0 = 0 and W_1 = r^-3.
//! Each W_m costs one division by r^2 and one product with z; both sums run over the
//! older terms alone (one pass, `dot2`), so within an order only a short chain of scalars
//! waits on the newest coefficients. The degrees above 2, a thousandth of J2, are left
//! out of a step's last orders once they stop mattering there (`Cut`): on the equator at
//! 8946.5 km, the last eight of nineteen.

use super::zonal::{MAX_DEGREE, RECURRENCE, ZonalField};
use crate::astro::dop853::IntegrationError;
use crate::astro::taylor::mid::{self, Mid};
use crate::astro::taylor::recurrence;
use crate::astro::taylor::{
    Extra, Lanes, Maker, NoExtra, Portable, Series, TaylorRun, check_start, dot, dot2, madd3,
    order_for, run, sums, with_slots,
};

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
        &mut Work::<LX, ZX, E>::with_extra(f, extra, tol),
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
    with_slots!(order, L, Z => run(&mut Work::<L, Z>::new(f, tol), 0.0, y0, duration_s, tol, order))
}

/// The series of every intermediate, reused from step to step, with the forces `E` adds.
pub(crate) struct Work<const L: usize, const Z: usize, E = NoExtra> {
    f: ZonalField,
    pub(super) extra: E,
    /// The integration's relative tolerance, and the last step's length (0 before the
    /// first), s: what decides where the degrees above 2 are cut off.
    tol: f64,
    last_h_s: f64,
    /// The AVX lanes, where the processor has them.
    #[cfg(target_arch = "x86_64")]
    avx: Option<crate::astro::taylor::Avx>,
    x: [Mid<L, Z>; 6],
    /// r^2 without its constant term, and j r2_j (for the power recurrence), `Z` slots
    /// (read as a forward side from the first on).
    r2_tail: [f64; Z],
    jr2: [f64; Z],
    /// W_0 ..= W_{degree + 1} (W_0 stays zero).
    w: [Mid<L, Z>; MAX_DEGREE + 2],
    g: Mid<L, Z>,
}

impl<const L: usize, const Z: usize> Work<L, Z> {
    pub(crate) fn new(f: &ZonalField, tol: f64) -> Box<Self> {
        Work::with_extra(f, NoExtra, tol)
    }
}

impl<const L: usize, const Z: usize, E> Work<L, Z, E> {
    pub(crate) fn with_extra(f: &ZonalField, extra: E, tol: f64) -> Box<Self> {
        const { assert!(L.is_multiple_of(4) && Z >= 2 * L) };
        Box::new(Work {
            f: *f,
            extra,
            tol,
            last_h_s: 0.0,
            #[cfg(target_arch = "x86_64")]
            avx: crate::astro::taylor::Avx::detect(),
            x: [Mid::ZERO; 6],
            r2_tail: [0.0; Z],
            jr2: [0.0; Z],
            w: [Mid::ZERO; MAX_DEGREE + 2],
            g: Mid::ZERO,
        })
    }
}

impl<const L: usize, const Z: usize, E: Extra<L, Z>> Maker<L> for Box<Work<L, Z, E>> {
    #[inline(always)]
    fn series(&mut self, y0: &[f64; 6], t_s: f64, order: usize, out: &mut Series<L>) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = self.avx {
            // SAFETY: `avx` proves that the processor has AVX.
            return unsafe { series_avx(self, avx, y0, t_s, order, out) };
        }
        series_portable(self, y0, t_s, order, out)
    }

    fn limit(&mut self, sr: &Series<L>, h_s: f64) -> f64 {
        self.last_h_s = h_s;
        self.extra.limit(sr, h_s)
    }

    fn fallen(&self, y: &[f64; 6]) -> bool {
        self.extra.fallen(y)
    }
}

/// Where a weak part of the acceleration stops mattering within a step: once two orders
/// in a row add less than a third of the tolerance to the velocity over a step as long
/// as the last, its remaining orders are left out. The series falls by a factor of four
/// or so from order to order, so what is left out is about a tenth of the tolerance, a
/// tenth of the error the step's own truncation is allowed.
#[derive(Default)]
pub(crate) struct Cut {
    /// A third of the tolerance times the velocity's scale (1 + its largest component),
    /// km/s, and the last step's length, s (0: no cut).
    bound: f64,
    h_s: f64,
    /// h^(n+1) for the order n at hand.
    h_pow: f64,
    quiet: usize,
    done: bool,
}

impl Cut {
    /// A cut for the step from `y0` after one of `last_h_s` (0, before the first: none;
    /// so is [`Cut::default`]).
    pub(crate) fn new(tol: f64, last_h_s: f64, y0: &[f64; 6]) -> Self {
        let scale_v = 1.0 + y0[3].abs().max(y0[4].abs()).max(y0[5].abs());
        Cut {
            bound: 0.3 * tol * scale_v,
            h_s: last_h_s,
            h_pow: last_h_s,
            quiet: 0,
            done: false,
        }
    }

    /// Whether the part is left out from here on.
    #[inline(always)]
    pub(crate) fn done(&self) -> bool {
        self.done
    }

    /// Whether the part is left out from the order after `n` on, given its acceleration's
    /// coefficient of order `n` (largest component `size`, km/s^(n+2)); called for each
    /// order in turn until it says so.
    #[inline(always)]
    pub(crate) fn negligible(&mut self, size: f64) -> bool {
        if self.done || self.h_s <= 0.0 {
            return self.done;
        }
        if size * self.h_pow <= self.bound {
            self.quiet += 1;
            self.done = self.quiet >= 2;
        } else {
            self.quiet = 0;
        }
        self.h_pow *= self.h_s;
        self.done
    }
}

/// [`series`] on the portable lanes.
#[inline(never)]
fn series_portable<const L: usize, const Z: usize, E: Extra<L, Z>>(
    work: &mut Work<L, Z, E>,
    y0: &[f64; 6],
    t_s: f64,
    order: usize,
    out: &mut Series<L>,
) {
    series(work, Portable, y0, t_s, order, out)
}

/// [`series`] on AVX lanes, compiled with AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
fn series_avx<const L: usize, const Z: usize, E: Extra<L, Z>>(
    work: &mut Work<L, Z, E>,
    lanes: crate::astro::taylor::Avx,
    y0: &[f64; 6],
    t_s: f64,
    order: usize,
    out: &mut Series<L>,
) {
    series(work, lanes, y0, t_s, order, out)
}

/// The series of order `order` (< L) of the motion from `y0` at mission time `t_s`, the
/// zonal field's acceleration and what `work.extra` adds, order by order, on the vector
/// `lanes`, written to `out`.
#[inline(always)]
fn series<const L: usize, const Z: usize, E: Extra<L, Z>, I: Lanes>(
    work: &mut Work<L, Z, E>,
    lanes: I,
    y0: &[f64; 6],
    t_s: f64,
    order: usize,
    out: &mut Series<L>,
) {
    work.extra.begin(y0, t_s);
    let Work {
        f,
        extra,
        tol,
        last_h_s,
        #[cfg(target_arch = "x86_64")]
            avx: _,
        x,
        r2_tail,
        jr2,
        w,
        g,
    } = work;
    // The highest W of the order: W_3 alone (what J2 needs) once the degrees above 2
    // are cut off.
    let mut top = f.degree + 1;
    let mut high = Cut::new(*tol, *last_h_s, y0);
    let r_inf = y0[0].abs().max(y0[1].abs()).max(y0[2].abs());
    for (i, xi) in x.iter_mut().enumerate() {
        xi.set(0, y0[i]);
    }
    let (mut r2_0, mut inv_r2_0) = (0.0, 0.0);
    // Per W_m: the sum over older terms of r2 W_m, and of z W_m.
    let mut old = [(0.0, 0.0); MAX_DEGREE + 2];
    // The recurrence's factors over r2_0 (and times z_0), fixed for the step.
    let (mut am, mut bm, mut za) = (
        [0.0; MAX_DEGREE + 2],
        [0.0; MAX_DEGREE + 2],
        [0.0; MAX_DEGREE + 2],
    );
    // The state's coefficients of the order at hand. Each is stored forwards only once
    // the order's middle sums have read the forward sides (the chunk they load holds its
    // slot): a vector load of a value just stored as a scalar would wait for the store
    // to retire.
    let mut next = *y0;
    for n in 0..order {
        // Each product's middle terms first (`mid`), then its end terms: r's coefficient
        // n, made from the velocity's of the order before, is at hand.
        let xn = [next[0], next[1], next[2]];
        let (mut ax_old, mut ay_old, mut az_old) = (0.0, 0.0, 0.0);
        let r2n;
        if n == 0 {
            r2n = xn[0] * xn[0] + xn[1] * xn[1] + xn[2] * xn[2];
            r2_0 = r2n;
            inv_r2_0 = 1.0 / r2n;
            w[1].set(0, inv_r2_0 * inv_r2_0.sqrt());
            old[1..=top].fill((0.0, 0.0));
        } else {
            let [gx, gy, gz, rr, sj, s0, zw1] =
                core_mids(lanes, x, g, &w[1], &r2_tail[1..], &jr2[1..], n);
            let mut wm = [(0.0, 0.0); MAX_DEGREE + 2];
            let m4 = mid::chunks(n);
            for m in 2..top {
                wm[m] = dot2(lanes, &r2_tail[1..], x[2].tail(), w[m].inner(n), m4);
            }
            wm[top].0 = dot(lanes, &r2_tail[1..], w[top].inner(n), m4);
            let x0 = [x[0].fwd[0], x[1].fwd[0], x[2].fwd[0]];
            let g0 = g.fwd[0];
            (ax_old, ay_old, az_old) = (gx + xn[0] * g0, gy + xn[1] * g0, gz + xn[2] * g0);
            r2n = rr + 2.0 * (x0[0] * xn[0] + x0[1] * xn[1] + x0[2] * xn[2]);
            r2_tail[n] = r2n;
            let nf = n as f64;
            jr2[n] = nf * r2n;
            let zn = xn[2];
            for m in 2..=top {
                let wm0 = w[m].fwd[0];
                old[m] = (wm[m].0 + r2n * wm0, wm[m].1 + zn * wm0);
            }
            // r^-3 by the power rule, n r2_0 w_n = sum_{j=1..=n} (-j/2 - n) r2_j w_{n-j}.
            let w10 = w[1].fwd[0];
            let (sj, s0) = (sj + nf * r2n * w10, s0 + r2n * w10);
            old[1] = (s0, zw1 + zn * w10);
            // (-0.0: the sums hold every term, and x + -0.0 is x.)
            w[1].set(
                n,
                recurrence::power(-0.5, nf, sj, s0, -0.0, 1.0 / (nf * r2_0)),
            );
        }
        for (xi, c) in x.iter_mut().zip(next) {
            xi.fwd[n] = c;
        }
        // The added forces' middle sums, well after their last stores of the order before.
        extra.prepare(lanes, n);
        // (z W_{m-1})_n with its newest term, then W_m by division by r^2:
        // W_m = a_m (z W_{m-1}) - c_m with a_m = (2m-1)/(m-1) / r2_0 and
        // c_m = (m/(m-1) W_{m-2} + the older terms of r^2 W_m) / r2_0, and
        // (z W_m) = z_0 a_m (z W_{m-1}) + (the older terms of z W_m - z_0 c_m): one
        // multiply-add from one degree to the next, W_m itself off that chain.
        if n == 0 {
            for m in 2..=top {
                am[m] = RECURRENCE[m].0 * inv_r2_0;
                bm[m] = RECURRENCE[m].1 * inv_r2_0;
                za[m] = x[2].fwd[0] * am[m];
            }
        }
        let k = Factors {
            am: &am,
            bm: &bm,
            za: &za,
            z0: x[2].fwd[0],
            inv_r2_0,
        };
        // g = mu r^-3 - F (a = -r g + G z-hat), G = -sum c_n W_n: the degrees above 2
        // first, to see whether they still matter.
        let (mut fz, mut gz) = match top {
            3 => degrees::<3, L, Z>(w, n, &old, &k, &f.c),
            4 => degrees::<4, L, Z>(w, n, &old, &k, &f.c),
            5 => degrees::<5, L, Z>(w, n, &old, &k, &f.c),
            6 => degrees::<6, L, Z>(w, n, &old, &k, &f.c),
            7 => degrees::<7, L, Z>(w, n, &old, &k, &f.c),
            8 => degrees::<8, L, Z>(w, n, &old, &k, &f.c),
            _ => degrees::<9, L, Z>(w, n, &old, &k, &f.c),
        };
        // Their acceleration is x F and z-hat G, at most |r|_inf |F| + |G|.
        if top > 3 && high.negligible(r_inf * fz.abs() + gz.abs()) {
            top = 3;
        }
        fz += f.c[2] * w[3].fwd[n];
        gz -= f.c[2] * w[2].fwd[n];
        let gn = f.mu_km3_s2 * w[1].fwd[n] - fz;
        g.set(n, gn);
        let p = extra.at(n, x, r2n);
        let a = [
            p[0] - (ax_old + x[0].fwd[0] * gn),
            p[1] - (ay_old + x[1].fwd[0] * gn),
            p[2] - (az_old + x[2].fwd[0] * gn) + gz,
        ];
        let inv = 1.0 / (n + 1) as f64;
        let v = [next[3], next[4], next[5]];
        for i in 0..3 {
            next[i] = v[i] * inv;
            next[i + 3] = a[i] * inv;
        }
        for (xi, c) in x.iter_mut().zip(next) {
            xi.set_reversed(n + 1, c);
        }
    }
    for (xi, c) in x.iter_mut().zip(next) {
        xi.fwd[order] = c;
    }
    for (c, xi) in out.c.iter_mut().zip(x.iter()) {
        *c = xi.head();
    }
    out.order = order;
}

/// The recurrence's factors of a step ([`degrees`]).
struct Factors<'a> {
    am: &'a [f64; MAX_DEGREE + 2],
    bm: &'a [f64; MAX_DEGREE + 2],
    za: &'a [f64; MAX_DEGREE + 2],
    z0: f64,
    inv_r2_0: f64,
}

/// W_2 ..= W_T's coefficients of order `n` from W_1's and the older sums `old` (one
/// multiply-add from one degree to the next: see `series`), and the degrees 3 ..= T - 1's
/// parts of F and G; `T`, the highest W in use, fixed so that the chain is unrolled.
#[inline(always)]
fn degrees<const T: usize, const L: usize, const Z: usize>(
    w: &mut [Mid<L, Z>; MAX_DEGREE + 2],
    n: usize,
    old: &[(f64, f64); MAX_DEGREE + 2],
    k: &Factors,
    c: &[f64; MAX_DEGREE + 1],
) -> (f64, f64) {
    let mut zw_prev = old[1].1 + k.z0 * w[1].fwd[n];
    let mut w_prev2 = 0.0;
    let mut w_prev = w[1].fwd[n];
    let mut wn = [0.0; MAX_DEGREE + 2];
    for m in 2..=T {
        let cm = k.bm[m] * w_prev2 + old[m].0 * k.inv_r2_0;
        let wm = k.am[m] * zw_prev - cm;
        wn[m] = wm;
        zw_prev = k.za[m] * zw_prev + (old[m].1 - k.z0 * cm);
        w_prev2 = w_prev;
        w_prev = wm;
    }
    for m in 2..=T {
        w[m].set(n, wn[m]);
    }
    let (mut fz, mut gz) = (0.0, 0.0);
    for deg in 3..T {
        fz += c[deg] * wn[deg + 1];
        gz -= c[deg] * wn[deg];
    }
    (fz, gz)
}

/// The middle terms of order `n` (>= 1) of x g, y g, z g, |r|^2, and of j r2_j W_1,
/// r2 W_1 and z W_1 (`r2` and `jr2` from their coefficient 1 on), in one pass over the
/// groups of four: each a side loaded once for the products it takes part in.
#[inline(always)]
fn core_mids<I: Lanes, const L: usize, const Z: usize>(
    lanes: I,
    x: &[Mid<L, Z>; 6],
    g: &Mid<L, Z>,
    w1: &Mid<L, Z>,
    r2: &[f64],
    jr2: &[f64],
    n: usize,
) -> [f64; 7] {
    let m4 = mid::chunks(n);
    let rows = |s| mid::groups(s, m4);
    let (x0, x1, x2, r, j) = (
        rows(x[0].tail()),
        rows(x[1].tail()),
        rows(x[2].tail()),
        rows(r2),
        rows(jr2),
    );
    let (bg, b0, b1, b2, bw) = (
        rows(g.inner(n)),
        rows(x[0].inner(n)),
        rows(x[1].inner(n)),
        rows(x[2].inner(n)),
        rows(w1.inner(n)),
    );
    let mut s = [lanes.zero(); 7];
    for k in 0..m4 {
        let (a0, a1, a2) = (lanes.load(&x0[k]), lanes.load(&x1[k]), lanes.load(&x2[k]));
        let g = lanes.load(&bg[k]);
        s[0] = lanes.madd(s[0], a0, g);
        s[1] = lanes.madd(s[1], a1, g);
        s[2] = lanes.madd(s[2], a2, g);
        let b = [lanes.load(&b0[k]), lanes.load(&b1[k]), lanes.load(&b2[k])];
        s[3] = madd3(lanes, s[3], [a0, a1, a2], b);
        let w = lanes.load(&bw[k]);
        s[4] = lanes.madd(s[4], lanes.load(&j[k]), w);
        s[5] = lanes.madd(s[5], lanes.load(&r[k]), w);
        s[6] = lanes.madd(s[6], a2, w);
    }
    sums(lanes, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::astro::taylor::{J2Coefficients, integrate};

    const MU: f64 = 398600.4418;
    const R: f64 = 6378.137;
    const J: [f64; 9] = [
        0.0,
        0.0,
        1.08262668e-3,
        -2.53241051856772e-6,
        -1.61989759991697e-6,
        -2.27753590730836e-7,
        5.40666576283813e-7,
        -3.52360905258917e-7,
        -2.04798088590990e-7,
    ];

    fn field(degree: usize) -> ZonalField {
        let mut c = [0.0; MAX_DEGREE + 1];
        for n in 2..=degree {
            c[n] = MU * J[n] * R.powi(n as i32);
        }
        ZonalField {
            mu_km3_s2: MU,
            c,
            degree,
        }
    }

    #[test]
    fn the_avx_lanes_give_the_portable_lanes_bits() {
        // The same sums in the same order, wider: zonal 8, forwards and back, bit for bit
        // (on a processor without AVX both runs take the portable lanes).
        let zonal = field(8);
        let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
        for (dt, tol) in [(30000.0, 1e-13), (-20000.0, 1e-10), (50000.0, 1e-15)] {
            let run = || integrate_zonal(&zonal, &y0, dt, tol).unwrap();
            let (wide, narrow) = (run(), crate::astro::taylor::portable(run));
            assert_eq!(wide.steps, narrow.steps);
            assert_eq!(
                wide.y.map(f64::to_bits),
                narrow.y.map(f64::to_bits),
                "{dt} {tol}"
            );
        }
    }

    #[test]
    fn degree_two_is_the_j2_integration() {
        let j2 = J2Coefficients {
            mu_km3_s2: MU,
            k_km5_s2: 1.5 * J[2] * MU * R * R,
        };
        let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
        let a = integrate(&j2, &y0, 30000.0, 1e-13).unwrap();
        let b = integrate_zonal(&field(2), &y0, 30000.0, 1e-13).unwrap();
        for i in 0..6 {
            assert!((a.y[i] - b.y[i]).abs() < 1e-8, "{:?} {:?}", a.y, b.y);
        }
    }

    #[test]
    fn a_part_is_cut_after_two_negligible_orders_in_a_row() {
        // tol 1e-12, |v| 7 km/s: the bound is 0.3e-12 * 8 km/s; steps of 10 s.
        let y0 = [7000.0, 0.0, 0.0, 0.0, 7.0, 0.0];
        let bound = 0.3e-12 * 8.0;
        let mut cut = Cut::new(1e-12, 10.0, &y0);
        // Order n's size times 10^(n+1): above, below, above (a reset), below, below.
        let sizes = [10.0, 0.5, 5.0, 0.5, 0.5].map(|f| f * bound);
        let said: Vec<bool> = (0..5)
            .map(|n| cut.negligible(sizes[n] / 10f64.powi(n as i32 + 1)))
            .collect();
        assert_eq!(said, [false, false, false, false, true]);
        assert!(cut.done() && cut.negligible(1e9));
        // Before a first step, and by default, nothing is cut.
        for mut off in [Cut::new(1e-12, 0.0, &y0), Cut::default()] {
            assert!(!(0..10).any(|_| off.negligible(0.0)));
        }
    }

    #[test]
    fn forward_then_back_returns_to_the_start() {
        let y0 = [7000.0, 100.0, 2000.0, -0.5, 6.0, 3.5];
        let there = integrate_zonal(&field(8), &y0, 30000.0, 1e-13).unwrap();
        let back = integrate_zonal(&field(8), &there.y, -30000.0, 1e-13).unwrap();
        for (got, want) in back.y.iter().zip(y0) {
            assert!((got - want).abs() < 1e-7, "{:?}", back.y);
        }
    }
}
