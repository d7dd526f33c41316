//! The optimizer on the thesis's section 6.4 missions (margin 2 %, tof range 20 %,
//! limit vrel 0.7 km/s): the thesis-budget GA and the stronger methods.

use criterion::{Criterion, criterion_group, criterion_main};
use relay::engine::{Scenario, TrafficMode, estimate};
use relay::optimize::{Method, OptimizeSpec, optimize};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn limited(scn: Scenario) -> Scenario {
    let mut s = estimate(&scn).unwrap();
    s.settings.vrel_limit_km_s = Some(0.7);
    s
}

fn bench_optimize(c: &mut Criterion) {
    let base = limited(common::base_case());
    let mut g = c.benchmark_group("optimize_base_case");
    g.sample_size(10);
    for (name, method) in [
        ("ga_625", Method::Ga),
        ("cmaes_3000", Method::Cmaes),
        ("de_3000", Method::De),
    ] {
        let spec = OptimizeSpec {
            method,
            seed: 1,
            ..OptimizeSpec::default()
        };
        let (o, _) = optimize(&base, &spec, None).unwrap();
        eprintln!(
            "{name}: {} evaluations ({} refining), energy {:.4e} -> {:.4e} ({:.2} %)",
            o.evaluations,
            o.refine_evaluations,
            o.cost_before,
            o.cost_after,
            100.0 * (1.0 - o.cost_after / o.cost_before)
        );
        g.bench_function(name, |b| {
            b.iter(|| optimize(black_box(&base), &spec, None).unwrap())
        });
    }
    // The Pareto front of energy and mission time: NSGA-II, population 40, 3000
    // evaluations; and DE without its refinement, to set beside the default de_3000.
    let pareto = OptimizeSpec {
        seed: 1,
        pareto_time: true,
        ..OptimizeSpec::default()
    };
    let (o, _) = optimize(&base, &pareto, None).unwrap();
    eprintln!("pareto_nsga2_3000: {} points on the front", o.front.len());
    g.bench_function("pareto_nsga2_3000", |b| {
        b.iter(|| optimize(black_box(&base), &pareto, None).unwrap())
    });
    let plain = OptimizeSpec {
        seed: 1,
        refine: Some(0.0),
        ..OptimizeSpec::default()
    };
    g.bench_function("de_3000_unrefined", |b| {
        b.iter(|| optimize(black_box(&base), &plain, None).unwrap())
    });
    g.finish();
    // Network design of examples/network_design.relay: S2-S4 within 30 %, DE, 3000
    // evaluations, every candidate's traffic generated and estimated again.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/network_design.relay")).unwrap();
    let (prog, _) = relay::lang::check::check_text("network_design.relay", &text, None).unwrap();
    let (spec, _) = prog.optimize.clone().unwrap();
    let net = spec.network.clone().unwrap();
    let mut g = c.benchmark_group("network_design");
    g.sample_size(10);
    g.bench_function("base_case_de_3000", |b| {
        b.iter(|| {
            relay::optimize::network::design(black_box(&prog.scenario), &prog.traffic, &net, &spec)
                .unwrap()
        })
    });
    g.finish();
    let mut g = c.benchmark_group("optimize_four_payload");
    g.sample_size(10);
    for (name, mode) in [
        ("staggered_de", TrafficMode::Staggered),
        ("simultaneous_de", TrafficMode::Simultaneous),
    ] {
        // Two payloads each way, 10 kg each, hosts 980 kg; the estimate breaks the v_rel
        // limit (0.72 km/s), so no limit is set here, as in the thesis's Table 18.
        let scn = estimate(&common::base_network(2, mode, 10.0)).unwrap();
        let spec = OptimizeSpec {
            method: Method::De,
            seed: 1,
            ..OptimizeSpec::default()
        };
        let (o, _) = optimize(&scn, &spec, None).unwrap();
        eprintln!(
            "{name}: {} evaluations, energy {:.4e} -> {:.4e} ({:.1} %)",
            o.evaluations,
            o.cost_before,
            o.cost_after,
            100.0 * (1.0 - o.cost_after / o.cost_before)
        );
        g.bench_function(name, |b| {
            b.iter(|| optimize(black_box(&scn), &spec, None).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench_optimize);
criterion_main!(benches);
