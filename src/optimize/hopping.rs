//! Refinement of a root-sum-of-squares cost: box-constrained Gauss-Newton from the best
//! point, then monotonic basin hopping (Leary 2000) with Gauss-Newton as its local solver.
//!
//! Relay's costs are sqrt(sum r_s^2) over a few stations' residuals, and the optimum of a
//! plan sits with most of its event times on their windows' edges. Each Gauss-Newton
//! step minimizes the linearized sum over the cube inside a trust region (a box, so the
//! subproblem is a bounded linear least squares), which lands on those faces at once
//! where a simplex creeps along them. The optima differ by which faces they sit on, so
//! the rest of the budget hops: a point drawn within the cube's width of the best and
//! clamped (each coordinate on a face stays there with probability one half) is solved
//! loosely, and the best of all hops is polished at the end.
//!
//! Written here because it works on relay's `Landscape` and shared budget tracker, with
//! batches evaluated in parallel; the least-squares crates (argmin's Gauss-Newton,
//! levenberg-marquardt) have no bounds and own the evaluation loop.

use super::{Landscape, Tracker};
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Forward-difference step for the Jacobian, in the unit cube.
const FD_STEP: f64 = 1e-7;
/// The first trust region's half-width, in the unit cube.
const FIRST_RADIUS: f64 = 0.05;
/// A trust region narrower than this has converged.
const LEAST_RADIUS: f64 = 1e-9;
/// A hop stops when its model predicts less than this share of its sum of squares.
const HOP_TOL: f64 = 1e-3;
/// The polish stops when its model predicts less than this share.
const POLISH_TOL: f64 = 1e-15;
/// Evaluations kept back from hopping for the polish.
const POLISH_RESERVE: usize = 300;
/// The half-width of a hop's draw around the best point: the cube's width.
const HOP_RADIUS: f64 = 1.0;

/// Spends what is left of the tracker's budget: Gauss-Newton from the best point, hops
/// while more than the polish's reserve is left, the polish of the best, then fully
/// converged hops until the budget is spent.
pub(crate) fn run(problem: &dyn Landscape, seed: u64, t: &mut Tracker) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draw = |best: &[f64]| -> Vec<f64> {
        best.iter()
            .map(|&b| (b + rng.random_range(-HOP_RADIUS..HOP_RADIUS)).clamp(0.0, 1.0))
            .collect()
    };
    gauss_newton(problem, t, t.best.clone(), HOP_TOL);
    while t.evaluations + POLISH_RESERVE < t.budget {
        let x = draw(&t.best);
        gauss_newton(problem, t, x, HOP_TOL);
    }
    gauss_newton(problem, t, t.best.clone(), POLISH_TOL);
    while !t.exhausted() {
        let x = draw(&t.best);
        gauss_newton(problem, t, x, POLISH_TOL);
    }
}

/// Gauss-Newton with a box trust region from `x`, until the model predicts less than
/// `tol` of the sum of squares, the region has shrunk away, or the budget is spent. The
/// tracker keeps the best point seen.
fn gauss_newton(problem: &dyn Landscape, t: &mut Tracker, mut x: Vec<f64>, tol: f64) {
    let n = problem.dim();
    let Some((e, f)) = t.eval_residuals(problem, std::slice::from_ref(&x)).pop() else {
        return;
    };
    if f.is_empty() || !e.feasible {
        return;
    }
    let m = f.len();
    let mut f = DVector::from_vec(f);
    let mut cost = e.cost;
    let mut radius = FIRST_RADIUS;
    let mut jac: Option<DMatrix<f64>> = None;
    while !t.exhausted() && radius > LEAST_RADIUS {
        let j = match jac.take() {
            Some(j) => j,
            None => match jacobian(problem, t, &x, &f) {
                Some(j) => j,
                None => return,
            },
        };
        let lo: Vec<f64> = x.iter().map(|&xi| (-radius).max(-xi)).collect();
        let hi: Vec<f64> = x.iter().map(|&xi| radius.min(1.0 - xi)).collect();
        let delta = box_least_squares(&j, &f, &lo, &hi);
        let predicted = f.norm_squared() - (&f + &j * &delta).norm_squared();
        if predicted <= tol * f.norm_squared() {
            return;
        }
        let trial: Vec<f64> = (0..n).map(|i| (x[i] + delta[i]).clamp(0.0, 1.0)).collect();
        let Some((e, ft)) = t
            .eval_residuals(problem, std::slice::from_ref(&trial))
            .pop()
        else {
            return;
        };
        if e.feasible && ft.len() == m && e.cost < cost {
            // Widen a region whose full step the model predicted well, narrow one it did not.
            let ratio = (cost * cost - e.cost * e.cost) / predicted;
            if ratio > 0.75 && delta.amax() >= 0.99 * radius {
                radius *= 2.0;
            } else if ratio < 0.25 {
                radius *= 0.5;
            }
            x = trial;
            f = DVector::from_vec(ft);
            cost = e.cost;
        } else {
            // The same model, in a smaller region.
            jac = Some(j);
            radius *= 0.25;
        }
    }
}

/// The Jacobian of the residuals at `x` (residuals `f`) by forward differences, inwards at
/// the cube's faces; None when the budget ran out. A neighbour that did not solve leaves
/// its column zero (out of the model).
fn jacobian(
    problem: &dyn Landscape,
    t: &mut Tracker,
    x: &[f64],
    f: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    let n = x.len();
    let steps: Vec<f64> = x
        .iter()
        .map(|&xi| {
            if xi + FD_STEP <= 1.0 {
                FD_STEP
            } else {
                -FD_STEP
            }
        })
        .collect();
    let pts: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut p = x.to_vec();
            p[i] += steps[i];
            p
        })
        .collect();
    let out = t.eval_residuals(problem, &pts);
    if out.len() < n {
        return None;
    }
    let mut j = DMatrix::<f64>::zeros(f.len(), n);
    for (i, (_, fi)) in out.iter().enumerate() {
        if fi.len() == f.len() {
            for r in 0..f.len() {
                j[(r, i)] = (fi[r] - f[r]) / steps[i];
            }
        }
    }
    Some(j)
}

/// The `delta` within [lo, hi] that minimizes |f + J delta|^2, by projected coordinate
/// descent on the normal equations: the problem is convex, so it converges, and the box
/// keeps it bounded where J has fewer rows than columns.
fn box_least_squares(j: &DMatrix<f64>, f: &DVector<f64>, lo: &[f64], hi: &[f64]) -> DVector<f64> {
    let n = j.ncols();
    let a = j.transpose() * j;
    let b = j.transpose() * f;
    let mut d = DVector::<f64>::zeros(n);
    // a d, kept up to date.
    let mut ad = DVector::<f64>::zeros(n);
    for _ in 0..2000 {
        let mut moved = 0.0_f64;
        for i in 0..n {
            if a[(i, i)] <= 0.0 {
                continue;
            }
            let new = (d[i] - (b[i] + ad[i]) / a[(i, i)]).clamp(lo[i], hi[i]);
            let change = new - d[i];
            if change != 0.0 {
                for k in 0..n {
                    ad[k] += a[(k, i)] * change;
                }
                d[i] = new;
                moved = moved.max(change.abs());
            }
        }
        if moved <= 1e-14 {
            break;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_least_squares_meets_the_unconstrained_solution_inside_and_a_face_outside() {
        // f + J d with J = I (2 x 2), f = (-0.3, 0.8): the free minimum is d = (0.3, -0.8).
        let j = DMatrix::<f64>::identity(2, 2);
        let f = DVector::from_vec(vec![-0.3, 0.8]);
        let d = box_least_squares(&j, &f, &[-1.0, -1.0], &[1.0, 1.0]);
        assert!(
            (d[0] - 0.3).abs() < 1e-12 && (d[1] + 0.8).abs() < 1e-12,
            "{d}"
        );
        let d = box_least_squares(&j, &f, &[-0.5, -0.5], &[0.5, 0.5]);
        assert!(
            (d[0] - 0.3).abs() < 1e-12 && (d[1] + 0.5).abs() < 1e-12,
            "{d}"
        );
        // One residual, two unknowns (J = [1 1]): any d0 + d1 = 0.3 is a minimum.
        let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let f = DVector::from_vec(vec![-0.3]);
        let d = box_least_squares(&j, &f, &[-1.0, -1.0], &[1.0, 1.0]);
        assert!((d[0] + d[1] - 0.3).abs() < 1e-12, "{d}");
    }
}
