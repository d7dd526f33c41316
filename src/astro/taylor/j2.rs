//! The J2 field's series: the acceleration -x g, -y g, -z g_z built from
//! r2 = x^2 + y^2 + z^2 and its powers r^-3, r^-5, r^-7: g = mu r^-3 + k (r^-5 - 5 z^2 r^-7)
//! and g_z = g + 2 k r^-5, with k = 1.5 J2 mu R^2.
//!
//! Each order waits on the one before (its newest coefficients feed the next order's
//! products), so the cost is the length of that chain more than the count of
//! multiplications: every product sums its older terms first and adds the term with the
//! newest coefficient last, which took a 20,000 s propagation from 16 to 12 us.

#[cfg(target_arch = "x86_64")]
use super::Avx;
use super::{Coefs, Lanes, Maker, Portable, Series, dot, dot2, recurrence};
use std::any::Any;
use std::cell::RefCell;

/// The coefficients of the field: mu (km^3/s^2) and k = 1.5 J2 mu R^2 (km^5/s^2).
#[derive(Debug, Clone, Copy)]
pub struct J2Coefficients {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// 1.5 J2 mu R^2, km^5/s^2.
    pub k_km5_s2: f64,
}

/// The series of every intermediate, reused from step to step.
pub(super) struct Work<const L: usize, const Z: usize> {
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

thread_local! {
    /// The work spaces of finished integrations on this thread, for the next ones: a
    /// fresh one is some 7 kB to allocate and clear, about what a short flight costs.
    static SPARE: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

impl<const L: usize, const Z: usize> Work<L, Z> {
    /// A work space: one that a finished integration on this thread gave back, or a new
    /// one. Reuse is sound for the reason a step's reuse is (see [`super::Coefs`]): the
    /// reversed padding is never written, so every stale entry meets a zero; and only
    /// an integration that finished gives its space back, so every entry is finite.
    fn take() -> Box<Self> {
        SPARE
            .with(|spare| {
                let mut spare = spare.borrow_mut();
                let k = spare.iter().position(|w| w.as_ref().is::<Self>())?;
                spare.swap_remove(k).downcast().ok()
            })
            .unwrap_or_else(Self::new)
    }

    /// Gives the space of an integration that finished back for the next.
    pub(super) fn give_back(self: Box<Self>) {
        SPARE.with(|spare| spare.borrow_mut().push(self));
    }

    pub(super) fn new() -> Box<Self> {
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
pub(super) struct J2Maker<'a, const L: usize, const Z: usize> {
    pub(super) work: Box<Work<L, Z>>,
    field: &'a J2Coefficients,
    #[cfg(target_arch = "x86_64")]
    avx: Option<Avx>,
}

impl<'a, const L: usize, const Z: usize> J2Maker<'a, L, Z> {
    pub(super) fn new(field: &'a J2Coefficients) -> Self {
        J2Maker {
            work: Work::take(),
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
pub(super) fn series<const L: usize, const Z: usize, I: Lanes>(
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
            // (-0.0: the sums hold every term, and x + -0.0 is x.)
            let w3 = recurrence::power(-0.5, nf, sj, s0, -0.0, 1.0 / (nf * r2_0));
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
