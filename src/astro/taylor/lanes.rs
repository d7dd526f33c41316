//! The dot products every Cauchy product of the series comes down to, over groups of four
//! terms, on whichever vector width the processor has: four f64 lanes as two SSE2
//! registers everywhere, or one AVX register where the processor has AVX (detected at
//! run time).
//!
//! Both widths do the same arithmetic: lane l sums the terms j = l mod 4 in order, the
//! four lanes are summed as (0 + 1) + (2 + 3), and no product is fused with its sum, so
//! the two give the same bits. Written with `std::arch` because the compiler, left to
//! vectorize the four-lane sums itself, shuffles the lanes of two sums together and
//! gains almost nothing from AVX; `std::simd` is not stable.

/// A vector width for the four lanes of a group of terms. A value of the type is the
/// proof that the processor runs it.
pub(crate) trait Lanes: Copy {
    /// Four f64 lanes.
    type V: Copy;
    /// All lanes zero.
    fn zero(self) -> Self::V;
    /// The four terms at `p`.
    fn load(self, p: &[f64; 4]) -> Self::V;
    /// `acc + a b`, lane by lane (a product, then a sum: never fused).
    fn madd(self, acc: Self::V, a: Self::V, b: Self::V) -> Self::V;
    /// (l0 + l1) + (l2 + l3).
    fn sum(self, v: Self::V) -> f64;
}

/// Four lanes as a plain array: what any processor runs (SSE2 on x86-64).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type V = [f64; 4];
    #[inline(always)]
    fn zero(self) -> [f64; 4] {
        [0.0; 4]
    }
    #[inline(always)]
    fn load(self, p: &[f64; 4]) -> [f64; 4] {
        *p
    }
    #[inline(always)]
    fn madd(self, mut acc: [f64; 4], a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        for l in 0..4 {
            acc[l] += a[l] * b[l];
        }
        acc
    }
    #[inline(always)]
    fn sum(self, v: [f64; 4]) -> f64 {
        (v[0] + v[1]) + (v[2] + v[3])
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::Avx;

#[cfg(test)]
thread_local! {
    /// Whether integrations on this thread keep to the portable lanes.
    static PORTABLE_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `f` run with every integration it makes on the portable lanes.
#[cfg(test)]
pub(crate) fn portable<R>(f: impl FnOnce() -> R) -> R {
    PORTABLE_ONLY.set(true);
    let out = f();
    PORTABLE_ONLY.set(false);
    out
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::Lanes;
    use std::arch::x86_64::{
        __m256d, _mm_add_sd, _mm_cvtsd_f64, _mm256_add_pd, _mm256_castpd256_pd128,
        _mm256_extractf128_pd, _mm256_hadd_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd,
    };

    /// Four lanes in one AVX register. Made only by [`Avx::detect`].
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx(());

    impl Avx {
        /// The AVX lanes, if this processor has them (and, in tests, unless this
        /// thread asked for the portable ones).
        pub(crate) fn detect() -> Option<Avx> {
            #[cfg(test)]
            if super::PORTABLE_ONLY.get() {
                return None;
            }
            std::arch::is_x86_feature_detected!("avx").then_some(Avx(()))
        }
    }

    // Each operation is a function with AVX enabled, which the compiler inlines only
    // into code compiled with AVX: the series' functions that take these lanes are
    // called through wrappers that enable it (`Avx` is their proof that they may).
    // Nothing inside them may call the lanes from a closure: a closure is compiled
    // apart, without AVX, and would call each operation out of line.

    #[target_feature(enable = "avx")]
    #[inline]
    fn zero() -> __m256d {
        _mm256_setzero_pd()
    }

    #[target_feature(enable = "avx")]
    #[inline]
    fn load(p: &[f64; 4]) -> __m256d {
        // SAFETY: `p` is four f64 in a row; the load needs no alignment.
        unsafe { _mm256_loadu_pd(p.as_ptr()) }
    }

    #[target_feature(enable = "avx")]
    #[inline]
    fn madd(acc: __m256d, a: __m256d, b: __m256d) -> __m256d {
        _mm256_add_pd(acc, _mm256_mul_pd(a, b))
    }

    #[target_feature(enable = "avx")]
    #[inline]
    fn sum(v: __m256d) -> f64 {
        // [l0 + l1, l0 + l1, l2 + l3, l2 + l3], then its two halves' first lanes.
        let h = _mm256_hadd_pd(v, v);
        _mm_cvtsd_f64(_mm_add_sd(
            _mm256_castpd256_pd128(h),
            _mm256_extractf128_pd::<1>(h),
        ))
    }

    // SAFETY (every call below): an `Avx` exists only where the processor has AVX.
    impl Lanes for Avx {
        type V = __m256d;
        #[inline(always)]
        fn zero(self) -> __m256d {
            unsafe { zero() }
        }
        #[inline(always)]
        fn load(self, p: &[f64; 4]) -> __m256d {
            unsafe { load(p) }
        }
        #[inline(always)]
        fn madd(self, acc: __m256d, a: __m256d, b: __m256d) -> __m256d {
            unsafe { madd(acc, a, b) }
        }
        #[inline(always)]
        fn sum(self, v: __m256d) -> f64 {
            unsafe { sum(v) }
        }
    }
}

/// sum_j a_j b_j over the first `chunks` groups of four terms (`a` a series' forward
/// coefficients, from its first or from its second on; `b` a reversed window).
#[inline(always)]
pub(crate) fn dot<I: Lanes, const L: usize>(
    lanes: I,
    a: &[f64],
    b: &[f64; L],
    chunks: usize,
) -> f64 {
    let (ca, cb) = (
        &a.as_chunks::<4>().0[..chunks],
        &b.as_chunks::<4>().0[..chunks],
    );
    let mut acc = lanes.zero();
    for (x, y) in ca.iter().zip(cb) {
        acc = lanes.madd(acc, lanes.load(x), lanes.load(y));
    }
    lanes.sum(acc)
}

/// Two dot products against one `b`, in one pass over it.
#[inline(always)]
pub(crate) fn dot2<I: Lanes, const L: usize>(
    lanes: I,
    a1: &[f64],
    a2: &[f64],
    b: &[f64; L],
    chunks: usize,
) -> (f64, f64) {
    let (c1, c2, cb) = (
        &a1.as_chunks::<4>().0[..chunks],
        &a2.as_chunks::<4>().0[..chunks],
        &b.as_chunks::<4>().0[..chunks],
    );
    let (mut s1, mut s2) = (lanes.zero(), lanes.zero());
    for k in 0..chunks {
        let bk = lanes.load(&cb[k]);
        s1 = lanes.madd(s1, lanes.load(&c1[k]), bk);
        s2 = lanes.madd(s2, lanes.load(&c2[k]), bk);
    }
    (lanes.sum(s1), lanes.sum(s2))
}

/// Each of `N` lanes' sums ([`Lanes::sum`]).
#[inline(always)]
pub(crate) fn sums<I: Lanes, const N: usize>(lanes: I, v: [I::V; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = lanes.sum(v[i]);
    }
    out
}

/// `acc + a0 b0 + a1 b1 + a2 b2`, lane by lane, in that order (a group of |a|^2's terms).
#[inline(always)]
pub(crate) fn madd3<I: Lanes>(lanes: I, acc: I::V, a: [I::V; 3], b: [I::V; 3]) -> I::V {
    let acc = lanes.madd(acc, a[0], b[0]);
    let acc = lanes.madd(acc, a[1], b[1]);
    lanes.madd(acc, a[2], b[2])
}
