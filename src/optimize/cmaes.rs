//! CMA-ES (Hansen's covariance matrix adaptation) in the unit cube, with restarts of
//! doubling population (IPOP) from the best point until the budget is spent.
//!
//! Written here rather than taken from a crate so that candidates are drawn from the one
//! seeded generator and evaluated in parallel batches: the result is the same for a seed
//! whatever the thread count.

use super::{Landscape, OptimizeSpec, Tracker};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const SIGMA0: f64 = 0.25;

/// Runs CMA-ES from the estimate `start`.
pub(crate) fn run(problem: &dyn Landscape, spec: &OptimizeSpec, start: &[f64], t: &mut Tracker) {
    let n = problem.dim();
    let nf = n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let mut lambda = spec
        .population
        .unwrap_or(4 + (3.0 * nf.ln()).floor() as usize)
        .max(4);
    let mut mean0 = DVector::from_column_slice(start);
    while !t.exhausted() {
        one_run(problem, &mut rng, lambda, &mean0, t);
        // IPOP: restart from a random point with a doubled population.
        mean0 = DVector::from_fn(n, |_, _| rng.random_range(0.0..1.0));
        lambda *= 2;
    }
}

fn one_run(
    problem: &dyn Landscape,
    rng: &mut ChaCha8Rng,
    lambda: usize,
    mean0: &DVector<f64>,
    t: &mut Tracker,
) {
    let n = mean0.len();
    let nf = n as f64;
    let mu = lambda / 2;
    let raw: Vec<f64> = (0..mu)
        .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
        .collect();
    let sum: f64 = raw.iter().sum();
    let w: Vec<f64> = raw.iter().map(|x| x / sum).collect();
    let mueff = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
    let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
    let cs = (mueff + 2.0) / (nf + mueff + 5.0);
    let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
    let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
    let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
    let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
    let mut mean = mean0.clone();
    let mut sigma = SIGMA0;
    let mut c = DMatrix::<f64>::identity(n, n);
    let mut b = DMatrix::<f64>::identity(n, n);
    let mut d = DVector::<f64>::from_element(n, 1.0);
    let mut pc = DVector::<f64>::zeros(n);
    let mut ps = DVector::<f64>::zeros(n);
    // Stop when the best of each generation has stayed flat (relative range <= 1e-6) over
    // the last `patience` generations, Hansen's TolFun with the usual window.
    let mut recent: Vec<f64> = Vec::new();
    let patience = 10 + (30.0 * nf / lambda as f64).ceil() as usize;
    for generation in 0i32.. {
        if t.exhausted() {
            return;
        }
        let zs: Vec<DVector<f64>> = (0..lambda)
            .map(|_| DVector::from_fn(n, |_, _| StandardNormal.sample(rng)))
            .collect();
        let ys: Vec<DVector<f64>> = zs.iter().map(|z| &b * d.component_mul(z)).collect();
        let xs: Vec<Vec<f64>> = ys
            .iter()
            .map(|y| (&mean + y * sigma).iter().copied().collect())
            .collect();
        let evals = t.eval(problem, &xs);
        if evals.len() < lambda {
            return;
        }
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| evals[i].cost.total_cmp(&evals[j].cost));
        recent.push(evals[order[0]].cost);
        let flat = recent.len() > patience && {
            let window = &recent[recent.len() - patience..];
            let (lo, hi) = window
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            hi - lo <= 1e-6 * lo.abs()
        };
        t.history.push(t.best_cost);
        let old = mean.clone();
        let mut y_w = DVector::<f64>::zeros(n);
        for (k, &i) in order[..mu].iter().enumerate() {
            y_w += &ys[i] * w[k];
        }
        mean = &old + &y_w * sigma;
        // C^(-1/2) y_w = B D^-1 B^T y_w.
        let inv_sqrt_y = &b * (b.transpose() * &y_w).component_div(&d);
        ps = &ps * (1.0 - cs) + inv_sqrt_y * (cs * (2.0 - cs) * mueff).sqrt();
        let hsig = ps.norm() / (1.0 - (1.0 - cs).powi(2 * (generation + 1))).sqrt() / chi_n
            < 1.4 + 2.0 / (nf + 1.0);
        let hs = if hsig { 1.0 } else { 0.0 };
        pc = &pc * (1.0 - cc) + &y_w * (hs * (cc * (2.0 - cc) * mueff).sqrt());
        let mut rank_mu = DMatrix::<f64>::zeros(n, n);
        for (k, &i) in order[..mu].iter().enumerate() {
            rank_mu += &ys[i] * ys[i].transpose() * w[k];
        }
        c = &c * (1.0 - c1 - cmu)
            + (&pc * pc.transpose() + &c * ((1.0 - hs) * cc * (2.0 - cc))) * c1
            + rank_mu * cmu;
        sigma *= ((cs / damps) * (ps.norm() / chi_n - 1.0)).exp();
        sigma = sigma.min(1.0);
        // Keep C symmetric and decompose it (n is small: every generation).
        c = (&c + c.transpose()) * 0.5;
        let eig = SymmetricEigen::new(c.clone());
        b = eig.eigenvectors;
        d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
        let spread = sigma * d.max();
        if spread < 1e-7 || flat || !spread.is_finite() {
            return;
        }
    }
}
