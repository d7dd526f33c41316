//! The Pareto front of cost and mission time: non-dominated, solving as reported, within
//! the bounds and reaching the single-objective optimum; and `max_time` held by the plan.

use super::*;

fn pareto_spec(evaluations: usize) -> OptimizeSpec {
    OptimizeSpec {
        method: Method::De,
        seed: 1,
        evaluations: Some(evaluations),
        pareto_time: true,
        ..OptimizeSpec::default()
    }
}

#[test]
fn val_pareto_front_is_non_dominated_solves_as_reported_and_meets_the_bounds() {
    let scn = base();
    let spec = pareto_spec(3000);
    let (out, _) = optimize(&scn, &spec, None).unwrap();
    let front = &out.front;
    assert!(front.len() >= 10, "{} points", front.len());
    let plans = relay::optimize::decode_front(&scn, &spec, front).unwrap();
    let estimated = event_times(&scn);
    for (k, (p, plan)) in front.iter().zip(&plans).enumerate() {
        for (j, q) in front.iter().enumerate() {
            let dominated = q.cost <= p.cost
                && q.mission_time_s <= p.mission_time_s
                && (q.cost < p.cost || q.mission_time_s < p.mission_time_s);
            assert!(!dominated, "point {k} is dominated by {j}");
        }
        let sol = relay::engine::solve(plan).unwrap();
        assert!((sol.costs.energy_km2_s2 - p.cost).abs() < 1e-15);
        assert!((sol.mission_time_s - p.mission_time_s).abs() < 1e-6);
        assert!(sol.max_v_rel_km_s() <= 0.7);
        // Within the thesis 6.3 bounds: every tof within 20 % of its estimate, every wait
        // and tof at least 5 s.
        for (ops, ops0) in event_times(plan).iter().zip(&estimated) {
            for (&(te, ta, w, tof), &(_, _, _, tof0)) in ops.iter().zip(ops0) {
                assert!(w >= 5.0 - 1e-9 && tof >= 5.0 - 1e-9);
                assert!((tof / tof0 - 1.0).abs() <= 0.2 + 1e-9, "{tof} vs {tof0}");
                assert!(ta > te);
            }
        }
    }
    for w in front.windows(2) {
        assert!(w[0].mission_time_s <= w[1].mission_time_s && w[1].cost < w[0].cost);
    }
}

#[test]
fn val_pareto_front_reaches_the_single_objective_optimum_at_its_mission_time() {
    let scn = base();
    let (single, plan) = optimize(
        &scn,
        &OptimizeSpec {
            method: Method::De,
            seed: 1,
            ..OptimizeSpec::default()
        },
        None,
    )
    .unwrap();
    let t_single = relay::engine::solve(&plan).unwrap().mission_time_s;
    let (out, _) = optimize(&scn, &pareto_spec(3000), None).unwrap();
    // A point of the front as fast as the single-objective optimum is within 2 % of its
    // energy (both are searches of the same budget, one spread along the front).
    let best_in_time = out
        .front
        .iter()
        .filter(|p| p.mission_time_s <= t_single + 1.0)
        .map(|p| p.cost)
        .fold(f64::INFINITY, f64::min);
    let cheapest = out
        .front
        .iter()
        .map(|p| p.cost)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "single {:.5e} at {t_single:.1} s; front: {best_in_time:.5e} by then, cheapest {cheapest:.5e}",
        single.cost_after
    );
    assert!(
        cheapest <= single.cost_after * 1.02,
        "{cheapest} vs {}",
        single.cost_after
    );
    assert!(best_in_time <= single.cost_after * 1.02, "{best_in_time}");
}

#[test]
fn val_max_time_constraint_holds_for_the_plan_found() {
    let scn = base();
    let t0 = relay::engine::solve(&scn).unwrap().mission_time_s;
    let spec = OptimizeSpec {
        method: Method::De,
        seed: 1,
        evaluations: Some(1500),
        max_time_s: Some(t0 - 60.0),
        ..OptimizeSpec::default()
    };
    let (out, plan) = optimize(&scn, &spec, None).unwrap();
    let sol = relay::engine::solve(&plan).unwrap();
    assert!(
        sol.mission_time_s <= t0 - 60.0,
        "{} vs {}",
        sol.mission_time_s,
        t0 - 60.0
    );
    assert!(out.cost_after < out.cost_before);
}
