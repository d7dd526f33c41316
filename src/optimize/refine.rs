//! Local refinement after a global search. A cost that is a root sum of squares goes to
//! [`hopping`] (Gauss-Newton and basin hopping); any other to Nelder-Mead in the unit cube
//! with the dimension-adaptive coefficients of Gao and Han (2012), restarted on a fresh
//! simplex around the best point whenever the simplex collapses, until the budget is spent.
//!
//! Written here because it is forty lines over relay's `Landscape` and budget tracker;
//! the crates that offer Nelder-Mead (argmin among them) own the loop, the stopping rule
//! and the evaluation, where relay needs batches evaluated in parallel under one shared
//! budget and the best feasible point kept across restarts.

use super::{Landscape, Tracker, hopping};

/// The name of the refinement of a root-sum-of-squares cost.
pub const GAUSS_NEWTON: &str = "gauss-newton hopping";
/// The name of the simplex refinement.
pub const NELDER_MEAD: &str = "nelder-mead";

/// The refinement `problem` gets.
pub fn name(problem: &dyn Landscape) -> &'static str {
    if problem.has_residuals() {
        GAUSS_NEWTON
    } else {
        NELDER_MEAD
    }
}

/// Edge of the first simplex, in the unit cube.
const FIRST_STEP: f64 = 0.05;
/// A simplex whose points differ by less than this in every coordinate has collapsed.
const COLLAPSED: f64 = 1e-7;

fn clamp(u: Vec<f64>) -> Vec<f64> {
    u.into_iter().map(|x| x.clamp(0.0, 1.0)).collect()
}

/// The simplex of `x` and one point `step` along each axis (inwards at the cube's faces).
fn simplex_around(x: &[f64], step: f64) -> Vec<Vec<f64>> {
    let mut s = vec![x.to_vec()];
    for i in 0..x.len() {
        let mut p = x.to_vec();
        p[i] = if p[i] + step <= 1.0 {
            p[i] + step
        } else {
            p[i] - step
        };
        s.push(p);
    }
    s
}

/// Spends what is left of the tracker's budget refining its best point; returns the
/// evaluations spent. `seed` drives the basin hopping.
pub(crate) fn run(problem: &dyn Landscape, seed: u64, t: &mut Tracker) -> usize {
    let start = t.evaluations;
    let n = problem.dim();
    if n == 0 {
        return 0;
    }
    if problem.has_residuals() {
        hopping::run(problem, seed, t);
        return t.evaluations - start;
    }
    let nf = n as f64;
    let (alpha, gamma, rho, sigma) = (1.0, 1.0 + 2.0 / nf, 0.75 - 1.0 / (2.0 * nf), 1.0 - 1.0 / nf);
    let mut step = FIRST_STEP;
    while !t.exhausted() {
        let mut pts = simplex_around(&t.best, step);
        let mut f: Vec<f64> = t.eval(problem, &pts).iter().map(|e| e.cost).collect();
        if f.len() < pts.len() {
            break;
        }
        loop {
            if t.exhausted() {
                break;
            }
            let mut order: Vec<usize> = (0..pts.len()).collect();
            order.sort_by(|&a, &b| f[a].total_cmp(&f[b]));
            pts = order.iter().map(|&i| pts[i].clone()).collect();
            f = order.iter().map(|&i| f[i]).collect();
            let spread = (0..n)
                .map(|i| {
                    pts.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max)
                        - pts.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            if spread < COLLAPSED {
                break;
            }
            let centroid: Vec<f64> = (0..n)
                .map(|i| pts[..n].iter().map(|p| p[i]).sum::<f64>() / nf)
                .collect();
            let toward = |k: f64| -> Vec<f64> {
                clamp(
                    (0..n)
                        .map(|i| centroid[i] + k * (pts[n][i] - centroid[i]))
                        .collect(),
                )
            };
            let xr = toward(-alpha);
            let Some(fr) = t
                .eval(problem, std::slice::from_ref(&xr))
                .first()
                .map(|e| e.cost)
            else {
                break;
            };
            if fr < f[0] {
                let xe = toward(-alpha * gamma);
                let Some(fe) = t
                    .eval(problem, std::slice::from_ref(&xe))
                    .first()
                    .map(|e| e.cost)
                else {
                    break;
                };
                (pts[n], f[n]) = if fe < fr { (xe, fe) } else { (xr, fr) };
            } else if fr < f[n - 1] {
                (pts[n], f[n]) = (xr, fr);
            } else {
                let xc = if fr < f[n] {
                    toward(-alpha * rho)
                } else {
                    toward(rho)
                };
                let Some(fc) = t
                    .eval(problem, std::slice::from_ref(&xc))
                    .first()
                    .map(|e| e.cost)
                else {
                    break;
                };
                if fc < f[n].min(fr) {
                    (pts[n], f[n]) = (xc, fc);
                } else {
                    // Shrink toward the best point.
                    let best = pts[0].clone();
                    let shrunk: Vec<Vec<f64>> = pts[1..]
                        .iter()
                        .map(|p| {
                            clamp((0..n).map(|i| best[i] + sigma * (p[i] - best[i])).collect())
                        })
                        .collect();
                    let fs: Vec<f64> = t.eval(problem, &shrunk).iter().map(|e| e.cost).collect();
                    if fs.len() < shrunk.len() {
                        break;
                    }
                    for (k, (p, c)) in shrunk.into_iter().zip(fs).enumerate() {
                        pts[k + 1] = p;
                        f[k + 1] = c;
                    }
                }
            }
        }
        // Restart smaller around the best point found so far.
        step = (step * 0.5).max(1e-4);
    }
    t.evaluations - start
}
