//! The optimizer: constraints on every plan the search can visit, the thesis's targets,
//! determinism whatever the thread count, a written plan that reproduces its cost, and
//! known optima found by every method.

use super::common;
use crate::builder::Relay;
use common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relay::engine::*;
use relay::optimize::*;

fn base() -> Scenario {
    let mut s = estimate(&base_case()).unwrap();
    s.settings.vrel_limit_km_s = Some(0.7);
    s
}

/// Event times (ejection, arrival) of each operation, in order.
fn event_times(scn: &Scenario) -> Vec<Vec<(f64, f64, f64, f64)>> {
    scn.payloads
        .iter()
        .map(|p| {
            let mut t = 0.0;
            p.ops
                .iter()
                .map(|o| {
                    let (w, f) = (o.wait.seconds().unwrap(), o.tof.seconds().unwrap());
                    let te = t + w;
                    t = te + f;
                    (te, t, w, f)
                })
                .collect()
        })
        .collect()
}

#[test]
fn regress_every_point_decodes_to_a_plan_within_the_thesis_bounds() {
    // Thesis 6.3: tof within +-20 % of its estimate, every event time within +-2 % of the
    // target station's period of its estimate, every wait and tof >= 5 s.
    let scn = base();
    let spec = OptimizeSpec::default();
    let problem = Problem::new(&scn, &spec).unwrap();
    let est = event_times(&scn);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for k in 0..20_000 {
        let u: Vec<f64> = (0..problem.dim())
            .map(|_| rng.random_range(-0.5..1.5))
            .collect();
        let (plan, violation) = problem.decode(&u);
        assert_eq!(violation, 0.0);
        for (p, ops) in event_times(&plan).iter().enumerate() {
            for (j, &(te, ta, w, f)) in ops.iter().enumerate() {
                let (te0, ta0, _, f0) = est[p][j];
                let target = scn.payloads[p].ops[j].target;
                let m = 0.02
                    * scn.stations[target]
                        .elements
                        .period_s(scn.settings.mu_km3_s2);
                assert!(w >= 5.0 && f >= 5.0, "point {k}: wait {w}, tof {f}");
                assert!(
                    (f - f0).abs() <= 0.2 * f0 * (1.0 + 1e-12),
                    "point {k}: tof {f} vs {f0}"
                );
                assert!(
                    (te - te0).abs() <= m * (1.0 + 1e-12) && (ta - ta0).abs() <= m * (1.0 + 1e-12),
                    "point {k}"
                );
            }
        }
    }
    // The estimate is the point the search starts from.
    let (plan, _) = problem.decode(&problem.estimate_point());
    for (a, b) in event_times(&plan)
        .iter()
        .flatten()
        .zip(est.iter().flatten())
    {
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6);
    }
}

#[test]
fn val_thesis_budget_ga_and_stronger_methods_beat_the_thesis() {
    // Thesis 6.4: its GA cut the energy cost by 42 % (7.2202e-4 -> 4.1635e-4). Targets:
    // the thesis-budget GA (<= 625 evaluations) does at least as well; the best method cuts
    // it by >= 51 % within 3000 evaluations. Every accepted plan respects the v_rel limit.
    let scn = base();
    let before = solve(&scn).unwrap().costs.energy_km2_s2;
    for (method, target) in [
        (Method::Ga, 0.42),
        (Method::Cmaes, 0.51),
        (Method::De, 0.51),
    ] {
        let spec = OptimizeSpec {
            method,
            seed: 1,
            ..OptimizeSpec::default()
        };
        let (out, plan) = optimize(&scn, &spec, None).unwrap();
        assert!(out.evaluations <= if method == Method::Ga { 625 } else { 3000 });
        // The start decodes to the estimate up to rounding of the window arithmetic.
        assert!(
            (out.cost_before - before).abs() < 1e-9 * before,
            "{} vs {before}",
            out.cost_before
        );
        let sol = solve(&plan).unwrap();
        assert_eq!(
            sol.costs.energy_km2_s2, out.cost_after,
            "{method:?}: reported cost is the plan's"
        );
        assert!(
            sol.max_v_rel_km_s() <= 0.7,
            "{method:?}: v_rel {}",
            sol.max_v_rel_km_s()
        );
        let cut = 1.0 - out.cost_after / before;
        assert!(
            cut >= target,
            "{method:?}: cut {:.1} % < {:.0} %",
            100.0 * cut,
            100.0 * target
        );
        // The history never gets worse.
        assert!(out.history.windows(2).all(|w| w[1] <= w[0]));
    }
}

#[test]
fn regress_same_seed_same_result_whatever_the_thread_count() {
    let scn = base();
    for method in [Method::Ga, Method::Cmaes, Method::De] {
        let spec = OptimizeSpec {
            method,
            seed: 7,
            evaluations: Some(400),
            ..OptimizeSpec::default()
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| optimize(&scn, &spec, None).unwrap().0)
        };
        let one = run(1);
        assert_eq!(one, run(2), "{method:?}");
        assert_eq!(one, run(3), "{method:?}");
        // Another seed goes elsewhere.
        let other = optimize(
            &scn,
            &OptimizeSpec {
                seed: 8,
                ..spec.clone()
            },
            None,
        )
        .unwrap()
        .0;
        assert_ne!(one.best, other.best, "{method:?}");
    }
}

/// A landscape with a known minimum: a shifted, scaled sphere plus a Rosenbrock valley,
/// minimum 0 at `c`.
struct Known {
    c: Vec<f64>,
}

impl Landscape for Known {
    fn dim(&self) -> usize {
        self.c.len()
    }

    fn evaluate(&self, u: &[f64]) -> Evaluation {
        let x: Vec<f64> = u.iter().zip(&self.c).map(|(u, c)| 4.0 * (u - c)).collect();
        let mut f: f64 = x
            .iter()
            .enumerate()
            .map(|(i, v)| (1.0 + i as f64) * v * v)
            .sum();
        for w in x.windows(2) {
            f += 0.5 * ((w[1] + 1.0) - (w[0] + 1.0).powi(2)).powi(2);
        }
        let inside = u.iter().all(|v| (0.0..=1.0).contains(v));
        Evaluation {
            cost: if inside { f } else { f + 1e3 },
            feasible: inside,
            max_v_rel_km_s: 0.0,
            objective: f,
            mission_time_s: 0.0,
        }
    }
}

#[test]
fn val_every_method_finds_a_known_optimum() {
    let known = Known {
        c: vec![0.3, 0.7, 0.55, 0.2],
    };
    let start = vec![0.9, 0.1, 0.9, 0.9];
    for (method, evals) in [
        (Method::Ga, 2000),
        (Method::Cmaes, 2000),
        (Method::De, 2000),
    ] {
        let spec = OptimizeSpec {
            method,
            seed: 3,
            evaluations: Some(evals),
            generations: Some(80),
            stall: 20,
            ..OptimizeSpec::default()
        };
        let out = run_method(&known, &spec, &start, None);
        let dist: f64 = out
            .best
            .iter()
            .zip(&known.c)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            out.cost_after < 1e-3 && dist < 0.02,
            "{method:?}: cost {} at distance {dist}",
            out.cost_after
        );
    }
}

#[test]
fn val_nelder_mead_refinement_alone_finds_the_known_optimum() {
    // The global method gets one evaluation (the start); the refinement does the rest.
    let known = Known {
        c: vec![0.3, 0.7, 0.55, 0.2],
    };
    let start = vec![0.5, 0.5, 0.5, 0.5];
    let spec = OptimizeSpec {
        method: Method::De,
        evaluations: Some(1500),
        population: Some(4),
        refine: Some(0.9),
        ..OptimizeSpec::default()
    };
    let out = run_method(&known, &spec, &start, None);
    assert_eq!(out.evaluations, 1500);
    assert!(out.refine_evaluations >= 1350, "{}", out.refine_evaluations);
    let dist: f64 = out
        .best
        .iter()
        .zip(&known.c)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        out.cost_after < 1e-8 && dist < 1e-3,
        "cost {} at {dist}",
        out.cost_after
    );
}

#[test]
fn val_refinement_improves_the_base_case_within_the_same_budget() {
    let scn = base();
    let run = |refine| {
        let spec = OptimizeSpec {
            method: Method::De,
            seed: 1,
            refine: Some(refine),
            ..OptimizeSpec::default()
        };
        optimize(&scn, &spec, None).unwrap()
    };
    let (plain, _) = run(0.0);
    let (refined, plan) = run(0.3);
    assert_eq!(plain.evaluations, 3000);
    assert_eq!(refined.evaluations, 3000);
    assert_eq!(refined.refine_evaluations, 900);
    assert!(refined.cost_after <= refined.cost_global);
    assert!(
        refined.cost_after < plain.cost_after,
        "{} vs {}",
        refined.cost_after,
        plain.cost_after
    );
    // The refined plan, solved again, has the reported cost and meets the limit.
    let sol = relay::engine::solve(&plan).unwrap();
    assert!((sol.costs.energy_km2_s2 - refined.cost_after).abs() < 1e-15);
    assert!(sol.max_v_rel_km_s() <= 0.7);
    let change = 100.0 * (refined.cost_after / refined.cost_before - 1.0);
    eprintln!("DE 2100 + refinement 900: {change:.2} %");
    assert!(change < -52.1, "{change}");
}

#[test]
fn regress_residuals_are_the_terms_of_their_costs() {
    // The refinement models each cost by its residuals: their root sum of squares is the
    // cost the solution reports (one per station, two per station for apsis).
    let sol = relay::engine::solve(&base()).unwrap();
    let rss = |o: Objective| {
        let r = o.residuals(&sol).unwrap();
        (r.len(), r.iter().map(|x| x * x).sum::<f64>().sqrt())
    };
    let n = sol.stations.len();
    for (o, cost, len) in [
        (Objective::Energy, sol.costs.energy_km2_s2, n),
        (Objective::Eccentricity, sol.costs.eccentricity, n),
        (Objective::Apsis, sol.costs.apsis_km, 2 * n),
    ] {
        let (k, v) = rss(o);
        assert_eq!(k, len, "{o:?}");
        assert!((v / cost - 1.0).abs() < 1e-14, "{o:?}: {v} vs {cost}");
        assert!(o.residuals_exist());
    }
    assert!(Objective::Propellant.residuals(&sol).is_none());
    assert!(!Objective::Propellant.residuals_exist());
}

#[test]
fn regress_windows_of_zero_width_search_the_estimate_alone() {
    // margin 0 and tof_range 0: every window is the estimate's own time (up to rounding),
    // so the search returns the estimated plan and its cost, not "no plan meets the bounds".
    let scn = base();
    let spec = OptimizeSpec {
        margin: 0.0,
        tof_range: 0.0,
        evaluations: Some(200),
        ..OptimizeSpec::default()
    };
    let (out, _) = optimize(&scn, &spec, None).unwrap();
    assert!(
        (out.cost_after / out.cost_before - 1.0).abs() < 1e-9,
        "{} vs {}",
        out.cost_after,
        out.cost_before
    );
}

#[test]
fn val_base_case_reaches_minus_52_5_percent_in_3000_evaluations() {
    // The best plan known from searches of over 100,000 evaluations is about -52.5 %.
    // The defaults (30 % global, 70 % Gauss-Newton and basin hopping) reach it with
    // either global method, whatever the seed.
    let scn = base();
    for method in [Method::De, Method::Cmaes] {
        for seed in 1..=4 {
            let spec = OptimizeSpec {
                method,
                seed,
                ..OptimizeSpec::default()
            };
            let (out, plan) = optimize(&scn, &spec, None).unwrap();
            assert_eq!(out.evaluations, 3000);
            assert_eq!(out.refine_evaluations, 2100);
            assert_eq!(out.refinement, Some(relay::optimize::refine::GAUSS_NEWTON));
            let change = 100.0 * (out.cost_after / out.cost_before - 1.0);
            eprintln!("{method:?} seed {seed}: {change:.3} %");
            assert!(change <= -52.5, "{method:?} seed {seed}: {change} %");
            // Solved again, the plan has the reported cost and meets every bound.
            let sol = relay::engine::solve(&plan).unwrap();
            assert!((sol.costs.energy_km2_s2 - out.cost_after).abs() < 1e-15);
            assert!(sol.max_v_rel_km_s() <= 0.7);
        }
    }
}

/// Each coordinate's residuals (u - 0.2)(u - 0.8) and 0.1 (1 - u): two basins per
/// coordinate, the deeper near 0.8 (about 0.81), the other near 0.2; and a residual
/// that pushes the last coordinate out through the face u = 1.
struct TwoBasins {
    n: usize,
}

impl TwoBasins {
    fn residuals(&self, u: &[f64]) -> Vec<f64> {
        let u: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        let mut r: Vec<f64> = u[..self.n - 1]
            .iter()
            .flat_map(|&x| [(x - 0.2) * (x - 0.8), 0.1 * (1.0 - x)])
            .collect();
        r.push(2.0 - u[self.n - 1]);
        r
    }
}

impl Landscape for TwoBasins {
    fn dim(&self) -> usize {
        self.n
    }
    fn evaluate(&self, u: &[f64]) -> Evaluation {
        self.evaluate_residuals(u).0
    }
    fn has_residuals(&self) -> bool {
        true
    }
    fn evaluate_residuals(&self, u: &[f64]) -> (Evaluation, Vec<f64>) {
        let r = self.residuals(u);
        let f = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let e = Evaluation {
            cost: f,
            feasible: true,
            max_v_rel_km_s: 0.0,
            objective: f,
            mission_time_s: 0.0,
        };
        (e, r)
    }
}

#[test]
fn val_basin_hopping_leaves_the_shallow_basins_and_lands_on_the_face() {
    // Started in the shallow basin of every coordinate, with one evaluation for the
    // global method: Gauss-Newton alone would stay there.
    let problem = TwoBasins { n: 4 };
    let start = vec![0.2, 0.2, 0.2, 0.5];
    // The deep minimum of one coordinate: d/du [((u-0.2)(u-0.8))^2 + 0.01 (1-u)^2] = 0.
    let deep = {
        let g = |u: f64| 2.0 * (u - 0.2) * (u - 0.8) * (2.0 * u - 1.0) - 0.02 * (1.0 - u);
        let (mut lo, mut hi) = (0.6_f64, 1.0_f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid) > 0.0 { hi = mid } else { lo = mid }
        }
        0.5 * (lo + hi)
    };
    for seed in 1..=3 {
        let spec = OptimizeSpec {
            method: Method::De,
            seed,
            evaluations: Some(1500),
            population: Some(4),
            refine: Some(0.9),
            ..OptimizeSpec::default()
        };
        let out = run_method(&problem, &spec, &start, None);
        assert_eq!(out.refinement, Some(relay::optimize::refine::GAUSS_NEWTON));
        for (i, x) in out.best.iter().enumerate() {
            let want = if i == 3 { 1.0 } else { deep };
            assert!(
                (x - want).abs() < 1e-6,
                "seed {seed}: {:?} (deep {deep})",
                out.best
            );
        }
    }
}

#[test]
fn regress_optimized_script_reproduces_the_reported_cost() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("relay_opt_{}.relay", std::process::id()));
    let bin = env!("CARGO_BIN_EXE_relay");
    let r = std::process::Command::new(bin)
        .args([
            "run",
            "examples/optimize_base_case.relay",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(root)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let opt = &j["optimization"];
    assert_eq!(opt["method"], "de");
    assert_eq!(opt["seed"], 1);
    let after = opt["cost_after"].as_f64().unwrap();
    assert_eq!(after, j["costs"]["energy_km2_s2"].as_f64().unwrap());
    assert!(after < 0.49 * opt["cost_before"].as_f64().unwrap());
    let r2 = std::process::Command::new(bin)
        .args(["run", out.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(
        r2.status.success(),
        "{}",
        String::from_utf8_lossy(&r2.stderr)
    );
    let j2: serde_json::Value = serde_json::from_slice(&r2.stdout).unwrap();
    assert_eq!(
        j2["costs"]["energy_km2_s2"].as_f64().unwrap(),
        after,
        "the written plan gives the reported cost"
    );
}

#[test]
fn val_four_payload_missions_beat_the_thesis_table_18() {
    // Thesis Table 18, best energy cost found by its GA: staggered 0.00358, simultaneous
    // 0.00335 km^2/s^2 (from 0.00406 and 0.00438). Same bounds, no v_rel limit (the
    // estimated plans already exceed 0.7 km/s).
    for (mode, thesis) in [
        (TrafficMode::Staggered, 0.00358),
        (TrafficMode::Simultaneous, 0.00335),
    ] {
        let scn = estimate(&base_network(2, mode, 10.0)).unwrap();
        let (out, plan) = optimize(&scn, &OptimizeSpec::default(), None).unwrap();
        assert_eq!(out.method, Method::De);
        assert!(
            out.cost_after < thesis,
            "{mode:?}: {} vs thesis {thesis}",
            out.cost_after
        );
        assert_eq!(solve(&plan).unwrap().costs.energy_km2_s2, out.cost_after);
    }
}

/// The Pareto front of cost and mission time, and the mission-time bound.
#[path = "optimize/pareto.rs"]
mod pareto;

#[test]
fn regress_expectations_written_before_optimize_describe_the_plan_as_written() {
    // An example's expectations, written for its plan, with an `optimize` appended: the
    // optimized run does not fail for them, and says so at the `optimize`.
    let base = std::fs::read_to_string("examples/base_case.relay").unwrap();
    let text = base + "optimize energy { method: de, seed: 1, evaluations: 200 }\n";
    let r = Relay::new()
        .script(&text)
        .args(&["run", "mission.relay", "--json"])
        .code(0)
        .run();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["status"], "ok", "{}", r.stdout);
    let all = v["expectations"].as_array().unwrap();
    assert!(!all.is_empty());
    for e in all {
        assert_eq!(e["passed"], true);
        assert!(
            e["reason"].as_str().unwrap().starts_with("not checked"),
            "{e}"
        );
    }
    assert!(
        v["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .any(|d| d["code"] == "relay::ignored"
                && d["message"]
                    .as_str()
                    .unwrap()
                    .contains("written before this `optimize`")),
        "{}",
        r.stdout
    );
    // Written after it, they are the optimized plan's, and checked.
    let r = Relay::new()
        .args(&["run", "examples/optimize_base_case.relay", "--json"])
        .run();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(
        v["expectations"]
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e["got"].is_number())
    );
}
