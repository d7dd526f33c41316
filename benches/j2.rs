//! J2 gravity: one propagation of 20,000 s at 8946.5 km at relay's tolerance, the section
//! 6.4 base case and the section 5.3 mission solved under J2, and the thesis-budget GA.

use criterion::{Criterion, criterion_group, criterion_main};
use relay::astro::j2::{DEFAULT_RTOL, J2Field};
use relay::astro::*;
use relay::engine::scenario::{GravityModel, J2_EARTH};
use relay::engine::{Scenario, estimate, solve};
use relay::optimize::{Method, OptimizeSpec, optimize};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn j2(mut scn: Scenario) -> Scenario {
    scn.settings.gravity = GravityModel::J2;
    scn
}

fn bench_propagation(c: &mut Criterion) {
    let field = J2Field {
        mu_km3_s2: MU_EARTH_THESIS_KM3_S2,
        j2: J2_EARTH,
        radius_km: EARTH_RADIUS_KM,
        rtol: DEFAULT_RTOL,
    };
    let el = Elements {
        a_km: 8946.5,
        e: 0.0,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    };
    let s0 = elements_to_state(&el, MU_EARTH_THESIS_KM3_S2).unwrap();
    c.bench_function("j2_propagate_20000_s", |b| {
        b.iter(|| field.propagate(black_box(&s0), black_box(20000.0)).unwrap())
    });
}

fn bench_solve(c: &mut Criterion) {
    // The base case's traffic estimated under J2 (the phasing waits use the J2 rates).
    let mut base = j2(common::base_case());
    base.payloads.clear();
    let spec = common::staggered(1);
    base.payloads = relay::engine::generate_traffic(&base, &spec).unwrap();
    let base = estimate(&base).unwrap();
    c.bench_function("j2_solve_base_case_6_4", |b| {
        b.iter(|| solve(black_box(&base)).unwrap())
    });
    let s53 = j2(common::section_5_3());
    c.bench_function("j2_solve_mission_5_3", |b| {
        b.iter(|| solve(black_box(&s53)).unwrap())
    });
    let mut limited = base.clone();
    limited.settings.vrel_limit_km_s = Some(0.7);
    let spec = OptimizeSpec {
        method: Method::Ga,
        seed: 1,
        ..OptimizeSpec::default()
    };
    let mut g = c.benchmark_group("j2_optimize_base_case");
    g.sample_size(10);
    g.bench_function("ga_625", |b| {
        b.iter(|| optimize(black_box(&limited), &spec, None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_propagation, bench_solve);
criterion_main!(benches);
