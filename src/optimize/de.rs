//! Differential evolution, current-to-pbest/1/bin with adaptive F and CR (JADE, Zhang
//! and Sanderson 2009), in the unit cube; trial vectors of a generation are drawn from the
//! seeded generator first and evaluated in parallel after.

use super::{Evaluation, Landscape, OptimizeSpec, Tracker};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Cauchy, Distribution, Normal};

/// The rest of a first population of `size` beside `start`: every other point near it,
/// the others anywhere in the cube.
pub(crate) fn scattered(start: &[f64], size: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    (1..size)
        .map(|k| {
            if k % 2 == 0 {
                (0..start.len())
                    .map(|_| rng.random_range(0.0..1.0))
                    .collect()
            } else {
                start
                    .iter()
                    .map(|s| (s + rng.random_range(-0.25..0.25)).clamp(0.0, 1.0))
                    .collect()
            }
        })
        .collect()
}

/// Runs DE from a population seeded with the estimate `start`.
pub(crate) fn run(
    problem: &dyn Landscape,
    spec: &OptimizeSpec,
    start: &[f64],
    e0: Evaluation,
    t: &mut Tracker,
) {
    let n = problem.dim();
    let size = spec.population.unwrap_or((2 * n).clamp(10, 40));
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let others = scattered(start, size, &mut rng);
    let (mut pop, mut cost) = t.first_population(problem, start, e0, others);
    let (mut mu_cr, mut mu_f) = (0.5f64, 0.5f64);
    let c = 0.1;
    let p_best = ((0.1 * pop.len() as f64).ceil() as usize)
        .max(2)
        .min(pop.len());
    while !t.exhausted() {
        let mut order: Vec<usize> = (0..pop.len()).collect();
        order.sort_by(|&a, &b| cost[a].total_cmp(&cost[b]));
        t.history.push(t.best_cost);
        let mut trials = Vec::with_capacity(pop.len());
        let mut params = Vec::with_capacity(pop.len());
        for i in 0..pop.len() {
            let cr = Normal::new(mu_cr, 0.1)
                .map_or(mu_cr, |d| d.sample(&mut rng))
                .clamp(0.0, 1.0);
            let mut f = 0.0;
            while f <= 0.0 {
                f = Cauchy::new(mu_f, 0.1).map_or(mu_f, |d| d.sample(&mut rng));
            }
            let f = f.min(1.0);
            let pb = order[rng.random_range(0..p_best)];
            let mut r1 = rng.random_range(0..pop.len());
            while r1 == i {
                r1 = rng.random_range(0..pop.len());
            }
            let mut r2 = rng.random_range(0..pop.len());
            while r2 == i || r2 == r1 {
                r2 = rng.random_range(0..pop.len());
            }
            let j_rand = rng.random_range(0..n);
            let x = &pop[i];
            let trial: Vec<f64> = (0..n)
                .map(|j| {
                    if j == j_rand || rng.random_range(0.0..1.0) < cr {
                        let v = x[j] + f * (pop[pb][j] - x[j]) + f * (pop[r1][j] - pop[r2][j]);
                        // Out of the cube: halfway back toward the bound from the parent.
                        if v < 0.0 {
                            x[j] / 2.0
                        } else if v > 1.0 {
                            (x[j] + 1.0) / 2.0
                        } else {
                            v
                        }
                    } else {
                        x[j]
                    }
                })
                .collect();
            trials.push(trial);
            params.push((cr, f));
        }
        let evals = t.eval(problem, &trials);
        let (mut s_cr, mut s_f) = (Vec::new(), Vec::new());
        for (i, (trial, e)) in trials.into_iter().zip(evals).enumerate() {
            if e.cost <= cost[i] {
                if e.cost < cost[i] {
                    s_cr.push(params[i].0);
                    s_f.push(params[i].1);
                }
                pop[i] = trial;
                cost[i] = e.cost;
            }
        }
        if !s_cr.is_empty() {
            mu_cr = (1.0 - c) * mu_cr + c * s_cr.iter().sum::<f64>() / s_cr.len() as f64;
            let lehmer = s_f.iter().map(|f| f * f).sum::<f64>() / s_f.iter().sum::<f64>();
            mu_f = (1.0 - c) * mu_f + c * lehmer;
        }
    }
}
