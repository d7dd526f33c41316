//! NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002) for two objectives, the cost and the
//! mission time, in the unit cube: fast non-dominated sorting, crowding distance, binary
//! tournaments, simulated binary crossover and polynomial mutation, with Deb's
//! constrained domination (a feasible plan beats an infeasible one; infeasible plans by
//! their penalty). Offspring are drawn from the seeded generator first and evaluated in
//! parallel after, so the front does not depend on the thread count.
//!
//! Written here rather than taken from a crate: the Rust multi-objective crates own the
//! evaluation loop, while relay evaluates batches in parallel under its own budget.

use super::{Evaluation, Landscape, Tracker};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Distribution index of the crossover.
const ETA_C: f64 = 15.0;
/// Distribution index of the mutation.
const ETA_M: f64 = 20.0;

/// One point of a front.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrontPoint {
    /// The point in the cube.
    pub u: Vec<f64>,
    /// The cost (objective).
    pub cost: f64,
    /// The mission time, s.
    pub mission_time_s: f64,
    /// Largest v_rel, km/s.
    pub max_v_rel_km_s: f64,
}

/// Whether `a` dominates `b` under constrained domination.
fn dominates(a: &Evaluation, b: &Evaluation) -> bool {
    match (a.feasible, b.feasible) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.cost < b.cost,
        (true, true) => {
            let (a1, a2, b1, b2) = (a.cost, a.mission_time_s, b.cost, b.mission_time_s);
            a1 <= b1 && a2 <= b2 && (a1 < b1 || a2 < b2)
        }
    }
}

/// The fronts of `e`, best first (indices).
fn sort_fronts(e: &[Evaluation]) -> Vec<Vec<usize>> {
    let n = e.len();
    let mut dominated: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    let mut fronts = vec![Vec::new()];
    for p in 0..n {
        for q in 0..n {
            if p != q && dominates(&e[p], &e[q]) {
                dominated[p].push(q);
            } else if p != q && dominates(&e[q], &e[p]) {
                count[p] += 1;
            }
        }
        if count[p] == 0 {
            fronts[0].push(p);
        }
    }
    let mut k = 0;
    while !fronts[k].is_empty() {
        let mut next = Vec::new();
        for &p in &fronts[k] {
            for &q in &dominated[p] {
                count[q] -= 1;
                if count[q] == 0 {
                    next.push(q);
                }
            }
        }
        fronts.push(next);
        k += 1;
    }
    fronts.pop();
    fronts
}

/// The crowding distance of each member of `front`.
fn crowding(front: &[usize], e: &[Evaluation]) -> Vec<f64> {
    let m = front.len();
    let mut d = vec![0.0; m];
    let keys: [fn(&Evaluation) -> f64; 2] = [|x| x.cost, |x| x.mission_time_s];
    for key in keys {
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| key(&e[front[a]]).total_cmp(&key(&e[front[b]])));
        let (lo, hi) = (key(&e[front[order[0]]]), key(&e[front[order[m - 1]]]));
        d[order[0]] = f64::INFINITY;
        d[order[m - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..m.saturating_sub(1) {
                d[order[w]] +=
                    (key(&e[front[order[w + 1]]]) - key(&e[front[order[w - 1]]])) / (hi - lo);
            }
        }
    }
    d
}

/// Rank (front number) and crowding distance of every member.
fn rank_and_crowd(e: &[Evaluation]) -> (Vec<usize>, Vec<f64>) {
    let mut rank = vec![0; e.len()];
    let mut crowd = vec![0.0; e.len()];
    for (k, f) in sort_fronts(e).iter().enumerate() {
        for (i, c) in f.iter().zip(crowding(f, e)) {
            rank[*i] = k;
            crowd[*i] = c;
        }
    }
    (rank, crowd)
}

/// Simulated binary crossover of one coordinate.
fn sbx(a: f64, b: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u: f64 = rng.random_range(0.0..1.0);
    let beta = if u <= 0.5 {
        (2.0 * u).powf(1.0 / (ETA_C + 1.0))
    } else {
        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (ETA_C + 1.0))
    };
    let c1 = 0.5 * ((1.0 + beta) * a + (1.0 - beta) * b);
    let c2 = 0.5 * ((1.0 - beta) * a + (1.0 + beta) * b);
    (c1.clamp(0.0, 1.0), c2.clamp(0.0, 1.0))
}

/// Polynomial mutation of one coordinate in [0, 1].
fn mutate(x: f64, rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(0.0..1.0);
    let delta = if u < 0.5 {
        (2.0 * u).powf(1.0 / (ETA_M + 1.0)) - 1.0
    } else {
        1.0 - (2.0 * (1.0 - u)).powf(1.0 / (ETA_M + 1.0))
    };
    (x + delta).clamp(0.0, 1.0)
}

/// Runs NSGA-II from a population seeded with `start`; returns the feasible
/// non-dominated points found, in order of mission time.
pub(crate) fn run(
    problem: &dyn Landscape,
    population: usize,
    seed: u64,
    start: &[f64],
    e0: Evaluation,
    t: &mut Tracker,
) -> Vec<FrontPoint> {
    let n = problem.dim();
    // Never more individuals than the budget can evaluate.
    let size = population.clamp(8, t.budget.max(8)) & !1;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let others = super::de::scattered(start, size, &mut rng);
    let mut pop: Vec<Vec<f64>> = vec![start.to_vec()];
    let mut evals = vec![e0];
    evals.extend(t.eval(problem, &others));
    pop.extend(others);
    pop.truncate(evals.len());
    // Every feasible point ever evaluated, for the final front.
    let mut archive: Vec<(Vec<f64>, Evaluation)> = pop
        .iter()
        .cloned()
        .zip(evals.iter().copied())
        .filter(|(_, e)| e.feasible)
        .collect();
    let pm = 1.0 / n.max(1) as f64;
    while !t.exhausted() && !pop.is_empty() {
        let (rank, crowd) = rank_and_crowd(&evals);
        let better =
            |a: usize, b: usize| rank[a] < rank[b] || (rank[a] == rank[b] && crowd[a] > crowd[b]);
        let tournament = |rng: &mut ChaCha8Rng| {
            let (a, b) = (
                rng.random_range(0..pop.len()),
                rng.random_range(0..pop.len()),
            );
            if better(a, b) { a } else { b }
        };
        let mut kids = Vec::with_capacity(size);
        while kids.len() < size {
            let (p, q) = (tournament(&mut rng), tournament(&mut rng));
            let (mut c1, mut c2) = (pop[p].clone(), pop[q].clone());
            if rng.random_range(0.0..1.0) < 0.9 {
                for i in 0..n {
                    if rng.random_range(0.0..1.0) < 0.5 {
                        (c1[i], c2[i]) = sbx(pop[p][i], pop[q][i], &mut rng);
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for x in c.iter_mut() {
                    if rng.random_range(0.0..1.0) < pm {
                        *x = mutate(*x, &mut rng);
                    }
                }
            }
            kids.push(c1);
            kids.push(c2);
        }
        let ke = t.eval(problem, &kids);
        kids.truncate(ke.len());
        archive.extend(
            kids.iter()
                .cloned()
                .zip(ke.iter().copied())
                .filter(|(_, e)| e.feasible),
        );
        // Parents and offspring together; the best `size` survive.
        pop.extend(kids);
        evals.extend(ke);
        let (rank, crowd) = rank_and_crowd(&evals);
        let mut order: Vec<usize> = (0..pop.len()).collect();
        order.sort_by(|&a, &b| rank[a].cmp(&rank[b]).then(crowd[b].total_cmp(&crowd[a])));
        order.truncate(size);
        pop = order.iter().map(|&i| pop[i].clone()).collect();
        evals = order.iter().map(|&i| evals[i]).collect();
        t.history.push(
            evals
                .iter()
                .filter(|e| e.feasible)
                .map(|e| e.cost)
                .fold(f64::INFINITY, f64::min),
        );
    }
    front_of(archive)
}

/// The non-dominated points of `all` (feasible ones), by mission time, duplicates removed.
fn front_of(all: Vec<(Vec<f64>, Evaluation)>) -> Vec<FrontPoint> {
    let mut all = all;
    all.sort_by(|a, b| {
        a.1.mission_time_s
            .total_cmp(&b.1.mission_time_s)
            .then(a.1.cost.total_cmp(&b.1.cost))
    });
    let mut front: Vec<FrontPoint> = Vec::new();
    let mut best = f64::INFINITY;
    for (u, e) in all {
        // Sorted by time: a point is non-dominated if it is cheaper than every earlier one.
        if e.cost < best {
            best = e.cost;
            front.push(FrontPoint {
                u,
                cost: e.cost,
                mission_time_s: e.mission_time_s,
                max_v_rel_km_s: e.max_v_rel_km_s,
            });
        }
    }
    front
}
