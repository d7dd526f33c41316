//! Series whose products are summed over their middle terms, for the zonal series and the
//! forces added to it.
//!
//! The coefficient of order n of a product, sum_{j=0..=n} a_j b_{n-j}, is its two end
//! terms a_0 b_n + a_n b_0 and its middle ones, j = 1 ..= n - 1. The middle terms hold no
//! coefficient of order n, nor (where a is the position, whose coefficient n was made from
//! the velocity's of order n - 1) any made in the order before: summed first, they wait on
//! nothing recent, and the end terms are added as scalars. So no slot is zeroed before a
//! sum, no vector load reads a coefficient just stored as a scalar (which the processor
//! cannot forward to it), and the sums of order n take ceil((n - 1) / 4) groups of four
//! instead of n / 4 + 1: 45 groups over the 19 orders of a step at 1e-12, not 55.

/// One series, forwards and, zero-padded and without its constant term, in reverse
/// (`Z` = 2 `L`): the middle terms of order n are then one dot product over whole groups
/// of four, the forward side read from its coefficient 1 on (`tail`) and the reversed side
/// from b_{n-1} down (`inner`), whose entry n - 1 (where b_0 would be) and beyond are
/// zero. Whatever stale values either side holds past the middle meet those zeros, so the
/// buffers are reused from step to step without clearing.
#[derive(Clone, Copy)]
pub(crate) struct Mid<const L: usize, const Z: usize> {
    /// The coefficients (`Z` slots, so that a read of `tail` as long as `inner`'s groups
    /// stays within).
    pub(crate) fwd: [f64; Z],
    rev: [f64; Z],
}

impl<const L: usize, const Z: usize> Mid<L, Z> {
    /// Where b_0 would sit in `rev` (kept zero; b_n at `C - n`).
    const C: usize = L;
    pub(crate) const ZERO: Self = Mid {
        fwd: [0.0; Z],
        rev: [0.0; Z],
    };

    /// Sets coefficient `n` (the constant term forwards only).
    #[inline(always)]
    pub(crate) fn set(&mut self, n: usize, v: f64) {
        self.fwd[n] = v;
        if n > 0 {
            self.rev[Self::C - n] = v;
        }
    }

    /// Sets coefficient `n` (>= 1) in reverse only (the forward side written apart).
    #[inline(always)]
    pub(crate) fn set_reversed(&mut self, n: usize, v: f64) {
        self.rev[Self::C - n] = v;
    }

    /// The coefficients from the first on: entry k is a_{k+1}.
    #[inline(always)]
    pub(crate) fn tail(&self) -> &[f64] {
        &self.fwd[1..]
    }

    /// [b_{n-1}, ..., b_1, 0, ...]: entry k is b_{n-1-k} for k < n - 1, and zero from
    /// k = n - 1 on (n >= 1: order 0 has no middle terms).
    #[inline(always)]
    pub(crate) fn inner(&self, n: usize) -> &[f64; L] {
        debug_assert!(n >= 1);
        self.rev[Self::C + 1 - n..][..L]
            .try_into()
            .expect("Z is 2 L")
    }

    /// The first `L` coefficients.
    pub(crate) fn head(&self) -> [f64; L] {
        *self.fwd.first_chunk().expect("Z is 2 L")
    }
}

/// The groups of four the middle terms of order `n` fill.
#[inline(always)]
pub(crate) fn chunks(n: usize) -> usize {
    (n + 2) / 4
}

/// The first `m4` groups of four of `s`.
#[inline(always)]
pub(crate) fn groups(s: &[f64], m4: usize) -> &[[f64; 4]] {
    &s.as_chunks::<4>().0[..m4]
}
