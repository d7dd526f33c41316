//! The columns of the linear analysis: the error sources of a mission, each body's
//! deviation as a linear function of them, and the maps that carry it.

use crate::astro::gravity::{Gravity, reaim_inverse};
use crate::astro::{AstroError, State};
use nalgebra::{Matrix3, Matrix6, Matrix6xX};

/// The deviation of a body from the plan as a linear function of every error source
/// (one column each: unit Gaussians; column 0 the deterministic mean the plan's own
/// misses give), at the epoch of its nominal `state`.
#[derive(Clone)]
pub(super) struct Tangent {
    pub t_s: f64,
    pub state: State,
    pub d: Matrix6xX<f64>,
    /// The body's dynamics (its drag).
    pub grav: Gravity,
}

impl Tangent {
    /// Carries the body to `t_s` along its nominal arc.
    pub fn advance(&mut self, t_s: f64) -> Result<(), AstroError> {
        if t_s != self.t_s {
            let (state, phi) =
                self.grav
                    .propagate_with_stm(&self.state, self.t_s, t_s - self.t_s)?;
            map_columns(&mut self.d, &phi);
            self.state = state;
            self.t_s = t_s;
        }
        Ok(())
    }
}

/// The error sources of a mission, in the order of a deviation's columns (after the
/// mean): each one line, with its unit Gaussians.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Source {
    /// A throw's velocity error along the thrower's R, S, W axes (per throw).
    ThrowVelocity,
    /// A throw's release-time error (per throw).
    Release,
    /// The spin's error at a toss from a tether's tip (per throw).
    TipSpin,
    /// The arm's phase error at a toss (per throw).
    TipPhase,
    /// The arm's length error at a toss (per throw).
    TipArm,
    /// A correction burn's fresh errors, three columns (per burn of a throw): its
    /// execution error and the navigation errors it was computed from (the payload's
    /// and, aimed at the tracked catcher, the catcher's). Fresh at the burn and reaching
    /// the payload only through the burn's three axes, they are carried together by a
    /// square root of their covariance there.
    Correction,
}

impl Source {
    /// The sources of each throw, in column order.
    const PER_THROW: &[Source] = &[Source::ThrowVelocity, Source::Release];
    /// The same where tosses from tips have spin-state errors.
    const PER_THROW_TIPS: &[Source] = &[
        Source::ThrowVelocity,
        Source::Release,
        Source::TipSpin,
        Source::TipPhase,
        Source::TipArm,
    ];

    /// Its unit Gaussians.
    fn width(self) -> usize {
        match self {
            Source::ThrowVelocity | Source::Correction => 3,
            Source::Release | Source::TipSpin | Source::TipPhase | Source::TipArm => 1,
        }
    }

    /// Its first column within `block`, and the block's width.
    fn offset_in(self, block: &[Source]) -> (usize, usize) {
        let at = block.iter().position(|&s| s == self).unwrap_or(block.len());
        let width = |b: &[Source]| b.iter().map(|s| s.width()).sum::<usize>();
        (width(&block[..at]), width(block))
    }
}

/// The columns of a deviation: the mean (column 0, not a source), then each throw's
/// sources (the throws with a catch, then the tosses no catch ends), then each correction
/// burn's (of the throws with a catch).
pub(super) struct Columns {
    /// Throws with errors of their own.
    pub throws: usize,
    /// The first throw whose sources still have columns of their own: those of the
    /// throws before it (all caught) are folded into `folded` columns after the mean.
    pub first_live: usize,
    /// Columns that carry, together, what the earlier throws' sources left.
    pub folded: usize,
    /// Of them, those with a catch (and so with corrections).
    pub paired: usize,
    pub burns_per_throw: usize,
    /// The sources of each throw, in column order.
    per_throw: &'static [Source],
    /// The sources of each burn, in column order.
    per_burn: &'static [Source],
}

/// The column of the deterministic mean.
pub(super) const MEAN: usize = 0;

impl Columns {
    /// The columns of `throws` throws (`paired` of them with a catch) with
    /// `burns_per_throw` corrections each; with `tips` a throw has spin-state errors.
    pub fn new((throws, paired): (usize, usize), burns_per_throw: usize, tips: bool) -> Self {
        Self {
            throws,
            first_live: 0,
            folded: 0,
            paired,
            burns_per_throw,
            per_throw: if tips {
                Source::PER_THROW_TIPS
            } else {
                Source::PER_THROW
            },
            per_burn: &[Source::Correction],
        }
    }

    fn per_throw(&self) -> usize {
        Source::Release.offset_in(self.per_throw).1
    }

    /// Every column.
    pub fn total(&self) -> usize {
        let (_, per_burn) = Source::Correction.offset_in(self.per_burn);
        let paired = self.paired.saturating_sub(self.first_live);
        self.live_start()
            + self.per_throw() * (self.throws - self.first_live)
            + per_burn * paired * self.burns_per_throw
    }

    /// Where the live throws' columns begin: after the mean and the folded ones.
    fn live_start(&self) -> usize {
        1 + self.folded
    }

    /// The first column of throw `j`'s source (None: the throws have no such source).
    pub fn throw(&self, j: usize, source: Source) -> Option<usize> {
        if !self.per_throw.contains(&source) || j < self.first_live {
            return None;
        }
        let (at, per_throw) = source.offset_in(self.per_throw);
        Some(self.live_start() + per_throw * (j - self.first_live) + at)
    }

    /// The first column of burn `b` of throw `j`'s source, if a burn has it.
    pub fn burn(&self, j: usize, b: usize, source: Source) -> Option<usize> {
        if !self.per_burn.contains(&source) || j < self.first_live {
            return None;
        }
        let (at, per_burn) = source.offset_in(self.per_burn);
        let live = j - self.first_live;
        Some(
            self.live_start()
                + self.per_throw() * (self.throws - self.first_live)
                + per_burn * (live * self.burns_per_throw + b)
                + at,
        )
    }
}

/// Each column of `d` (a deviation per error source) mapped by the 6 x 6 matrix `m`, in
/// place: a small product that a general matrix multiply would pack and allocate for.
pub(super) fn map_columns(d: &mut Matrix6xX<f64>, m: &Matrix6<f64>) {
    for mut col in d.column_iter_mut() {
        let v: nalgebra::Vector6<f64> = m * col.fixed_rows::<6>(0);
        col.copy_from(&v);
    }
}

/// The covariance sum over sources of d d^T of a deviation matrix (the mean's column left
/// out).
pub(super) fn gram(d: &Matrix6xX<f64>) -> Matrix6<f64> {
    let mut p = Matrix6::zeros();
    for col in d.column_iter().skip(MEAN + 1) {
        let v = col.fixed_rows::<6>(0);
        p += v * v.transpose();
    }
    p
}

/// The linear re-aim of a flight with transition matrix `phi` to its end: the gain G on
/// the position deviation and the projector kept of the velocity deviation (the directions
/// the pseudo-inverse cuts off), dv' = G dr + keep dv, and the pseudo-inverse itself (a
/// miss m at the end is aimed away by -pinv m).
pub(super) fn reaim_maps(phi: &Matrix6<f64>) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let pinv = reaim_inverse(phi);
    let rr = phi.fixed_view::<3, 3>(0, 0).into_owned();
    let rv = phi.fixed_view::<3, 3>(0, 3).into_owned();
    (-pinv * rr, Matrix3::identity() - pinv * rv, pinv)
}
