//! The genetic algorithm of thesis 6.1-6.4, as MATLAB's `ga` ran it: population 25, up
//! to 25 generations, stall 4 at a function tolerance of 1e-5, elitism, rank-scaled
//! stochastic universal selection, intermediate crossover (fraction 0.8) and a
//! feasibility-preserving mutation (every point of the cube decodes to a feasible plan).

use super::{Evaluation, Landscape, OptimizeSpec, Tracker};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const CROSSOVER_FRACTION: f64 = 0.8;
const FUNCTION_TOLERANCE: f64 = 1e-5;

/// Stochastic universal sampling of `count` parents, with rank scaling (weight 1/sqrt(rank)).
fn select(order: &[usize], count: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let weights: Vec<f64> = (1..=order.len()).map(|r| 1.0 / (r as f64).sqrt()).collect();
    let total: f64 = weights.iter().sum();
    let step = total / count as f64;
    let mut pointer = rng.random_range(0.0..step);
    let mut out = Vec::with_capacity(count);
    let mut acc = 0.0;
    let mut k = 0;
    for _ in 0..count {
        while acc + weights[k] < pointer && k + 1 < order.len() {
            acc += weights[k];
            k += 1;
        }
        out.push(order[k]);
        pointer += step;
    }
    // Shuffle so that consecutive pairs are not always neighbours in rank.
    for i in (1..out.len()).rev() {
        let j = rng.random_range(0..=i);
        out.swap(i, j);
    }
    out
}

/// Runs the GA from the estimate `start` (one individual of the first population).
pub(crate) fn run(
    problem: &dyn Landscape,
    spec: &OptimizeSpec,
    start: &[f64],
    e0: Evaluation,
    t: &mut Tracker,
) {
    let n = problem.dim();
    let size = spec.population.unwrap_or(25).max(4);
    let generations = spec.generations.unwrap_or(25).max(1);
    let elite = ((0.05 * size as f64).ceil() as usize).max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let others: Vec<Vec<f64>> = (1..size)
        .map(|_| (0..n).map(|_| rng.random_range(0.0..1.0)).collect())
        .collect();
    let (mut pop, mut cost) = t.first_population(problem, start, e0, others);
    let mut best_history = Vec::new();
    for g in 0..generations {
        let mut order: Vec<usize> = (0..pop.len()).collect();
        order.sort_by(|&a, &b| cost[a].total_cmp(&cost[b]));
        best_history.push(cost[order[0]]);
        t.history.push(t.best_cost);
        let stalled = best_history.len() > spec.stall && {
            let old = best_history[best_history.len() - 1 - spec.stall];
            let new = best_history[best_history.len() - 1];
            (old - new).abs() <= FUNCTION_TOLERANCE * old.abs().max(f64::MIN_POSITIVE)
        };
        if stalled || g + 1 == generations || t.exhausted() {
            break;
        }
        let children = size - elite;
        let n_cross = (CROSSOVER_FRACTION * children as f64).round() as usize;
        let parents = select(&order, 2 * n_cross + (children - n_cross), &mut rng);
        let sigma = 0.1 * (1.0 - g as f64 / generations as f64);
        let mut next: Vec<Vec<f64>> = Vec::with_capacity(children);
        for c in 0..n_cross {
            let (a, b) = (&pop[parents[2 * c]], &pop[parents[2 * c + 1]]);
            next.push(
                (0..n)
                    .map(|j| a[j] + rng.random_range(0.0..1.0) * (b[j] - a[j]))
                    .collect(),
            );
        }
        for c in 0..children - n_cross {
            let a = &pop[parents[2 * n_cross + c]];
            next.push(
                (0..n)
                    .map(|j| {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        (a[j] + sigma * z).clamp(0.0, 1.0)
                    })
                    .collect(),
            );
        }
        let evals = t.eval(problem, &next);
        let mut new_pop: Vec<Vec<f64>> = order[..elite].iter().map(|&i| pop[i].clone()).collect();
        let mut new_cost: Vec<f64> = order[..elite].iter().map(|&i| cost[i]).collect();
        for (x, e) in next.into_iter().zip(evals) {
            new_pop.push(x);
            new_cost.push(e.cost);
        }
        pop = new_pop;
        cost = new_cost;
    }
}
