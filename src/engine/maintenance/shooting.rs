//! The shooting of a finite restore: Gauss-Newton steps on its burns' lengths and
//! centres, from a difference Jacobian kept fresh by Broyden's updates.

use super::flight::{Flight, Pair, Params, Start, fly_pair};
use super::restore::Deviation;
use crate::astro::AstroError;
use crate::engine::error::EngineError;

/// The shooting stops once the deviation is within this share of the aim.
const GOAL_SHARE: f64 = 1e-3;
/// Newton steps of the shooting on the two burns' lengths.
const MAX_SHOTS: usize = 24;

/// Gauss-Newton steps on the shooting's parameters (a difference Jacobian, then
/// Broyden's updates): the burns' lengths, and for a circular design also the shifts of
/// their centres; returns the best flight.
pub(super) fn shoot(
    st: &Start,
    pair: &Pair,
    x0: Params,
    n: [usize; 2],
    miss: &Miss,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<(Params, Flight, Deviation), EngineError> {
    // A burn without passages has no length or centre to vary; under an elliptic design
    // the apse line is free and the centres stay on the apses.
    let free: Vec<usize> = (0..4)
        .filter(|&k| n[k % 2] > 0 && (k < 2 || pair.circular))
        .collect();
    let shot = Shooting {
        st,
        pair,
        n,
        miss,
        err,
        free,
        x0,
    };
    let mut x = x0;
    let (flight, mut r, dev) = shot.eval(x)?;
    let mut best = (x, flight, dev);
    let goal_km = st.aim_km * GOAL_SHARE;
    let mut jac = shot.jacobian(&x, &r)?;
    let mut fresh = true;
    for _ in 0..MAX_SHOTS {
        if best.2.max_km() <= goal_km {
            break;
        }
        let free = &shot.free;
        let jf = nalgebra::DMatrix::from_fn(3, free.len(), |i, j| jac[(i, free[j])]);
        let Ok(pinv) = jf.pseudo_inverse(1e-12) else {
            break;
        };
        let step = pinv * nalgebra::DVector::from_column_slice(&r);
        let Some((next, f2, r2, dev2)) = shot.line_search(x, &r, &step)? else {
            // Broyden's Jacobian has gone stale: differences again, once.
            if fresh {
                break;
            }
            jac = shot.jacobian(&x, &r)?;
            fresh = true;
            continue;
        };
        broyden(&mut jac, free, (&x, &r), (&next, &r2));
        fresh = false;
        (x, r) = (next, r2);
        if dev2.max_km() < best.2.max_km() {
            best = (next, f2, dev2);
        }
    }
    Ok(best)
}

/// Broyden's update of the Jacobian `jac` over the `free` parameters, from the step
/// `(x, r)` to `(next, r2)`: J += (dr - J dx) dx^T / |dx|^2.
fn broyden(
    jac: &mut nalgebra::SMatrix<f64, 3, 4>,
    free: &[usize],
    (x, r): (&Params, &[f64; 3]),
    (next, r2): (&Params, &[f64; 3]),
) {
    let dx: Vec<f64> = (0..4).map(|k| next[k] - x[k]).collect();
    let norm2: f64 = dx.iter().map(|v| v * v).sum();
    if norm2 > 0.0 {
        for i in 0..3 {
            let jdx: f64 = (0..4).map(|k| jac[(i, k)] * dx[k]).sum();
            let u = (r2[i] - r[i] - jdx) / norm2;
            for &k in free {
                jac[(i, k)] += u * dx[k];
            }
        }
    }
}

/// What one shooting flies: the pair over its passages, judged by `miss`.
struct Shooting<'a, 'b> {
    st: &'a Start<'b>,
    pair: &'a Pair,
    n: [usize; 2],
    miss: &'a Miss<'a>,
    err: &'a dyn Fn(AstroError) -> EngineError,
    /// The parameters that may vary.
    free: Vec<usize>,
    /// The first guess.
    x0: Params,
}

/// A flight of the shooting with its residuals and deviation.
type Shoot = (Params, Flight, [f64; 3], Deviation);

impl Shooting<'_, '_> {
    fn eval(&self, x: Params) -> Result<(Flight, [f64; 3], Deviation), EngineError> {
        let f = fly_pair(self.st, self.pair, x, self.n, self.err)?;
        let (r, dev) = (self.miss)(&f)?;
        Ok((f, r, dev))
    }

    /// The Jacobian d(residual)/d(parameter) by forward differences at `x`.
    fn jacobian(
        &self,
        x: &Params,
        r: &[f64; 3],
    ) -> Result<nalgebra::SMatrix<f64, 3, 4>, EngineError> {
        let mut jac = nalgebra::SMatrix::<f64, 3, 4>::zeros();
        for &k in &self.free {
            // At least a second, or a hundredth of the first guess when that is shorter
            // (a strong thruster's millisecond burn).
            let h = if k < 2 {
                (1e-3 * x[k].abs()).max((1e-2 * self.x0[k].abs()).clamp(1e-9, 1.0))
            } else {
                1.0
            };
            let mut xk = *x;
            xk[k] += h;
            let (_, rk, _) = self.eval(xk)?;
            for i in 0..3 {
                jac[(i, k)] = (rk[i] - r[i]) / h;
            }
        }
        Ok(jac)
    }

    /// The Gauss-Newton `step` from `x` (residual `r`), halved (three times at most) until
    /// it reduces the residual; the shifts stay near the apses. None if none does.
    fn line_search(
        &self,
        x: Params,
        r: &[f64; 3],
        step: &nalgebra::DVector<f64>,
    ) -> Result<Option<Shoot>, EngineError> {
        let norm = |r: &[f64; 3]| r.iter().map(|v| v * v).sum::<f64>();
        let mut scale = 1.0;
        for _ in 0..4 {
            let mut next = x;
            for (j, &k) in self.free.iter().enumerate() {
                next[k] -= scale * step[j];
                if k >= 2 {
                    next[k] = next[k].clamp(-self.pair.max_shift_s, self.pair.max_shift_s);
                }
            }
            let (f2, r2, dev2) = self.eval(next)?;
            if norm(&r2) < norm(r) {
                return Ok(Some((next, f2, r2, dev2)));
            }
            scale *= 0.5;
        }
        Ok(None)
    }
}

/// A flight's residuals (km) and its deviation from the reference.
pub(super) type Miss<'a> = dyn Fn(&Flight) -> Result<([f64; 3], Deviation), EngineError> + 'a;
