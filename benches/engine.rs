//! Benchmarks of the two-body core and the mission solver.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relay::astro::*;
use relay::engine::{estimate, solve};
use std::f64::consts::TAU;
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

const MU: f64 = MU_EARTH_THESIS_KM3_S2;

fn lambert_set() -> Vec<(Vec3, Vec3, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..1000)
        .map(|_| {
            let mut p = || {
                let r: f64 = rng.random_range(7000.0..50000.0);
                let th: f64 = rng.random_range(0.0..TAU);
                let z: f64 = rng.random_range(-0.3..0.3);
                Vec3::new(r * th.cos(), r * th.sin(), r * z)
            };
            let (r1, r2) = (p(), p());
            let a = 0.5 * (r1.norm() + r2.norm());
            let tof = rng.random_range(0.1..0.9) * TAU * (a.powi(3) / MU).sqrt();
            (r1, r2, tof)
        })
        .collect()
}

fn bench_lambert(c: &mut Criterion) {
    let set = lambert_set();
    let mut g = c.benchmark_group("lambert_1000_random");
    g.bench_function("relay", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (r1, r2, tof) in &set {
                let s = solve_lambert(&LambertProblem {
                    r1_km: *r1,
                    r2_km: *r2,
                    tof_s: *tof,
                    mu_km3_s2: MU,
                    direction: ArcDirection::Prograde(Vec3::z()),
                    revs: 0,
                    branch: Branch::Left,
                })
                .unwrap();
                acc += s.v1_km_s.x;
            }
            black_box(acc)
        })
    });
    g.bench_function("lambert_izzo", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (r1, r2, tof) in &set {
                let long = r1.cross(r2).z < 0.0;
                let s = lambert_izzo::lambert(&lambert_izzo::LambertInput {
                    r1: (*r1).into(),
                    r2: (*r2).into(),
                    tof: *tof,
                    mu: MU,
                    way: if long {
                        lambert_izzo::TransferWay::Long
                    } else {
                        lambert_izzo::TransferWay::Short
                    },
                    revolutions: lambert_izzo::RevolutionBudget::SingleOnly,
                })
                .unwrap();
                acc += s.single.v1[0];
            }
            black_box(acc)
        })
    });
    g.finish();
}

fn bench_kepler(c: &mut Criterion) {
    let el = Elements {
        a_km: 26869.5,
        e: 0.05,
        i_rad: 0.3,
        raan_rad: 1.0,
        argp_rad: 0.5,
        nu_rad: 0.2,
    };
    let s0 = elements_to_state(&el, MU).unwrap();
    c.bench_function("kepler_propagate", |b| {
        b.iter(|| propagate(black_box(&s0), black_box(12345.6), MU).unwrap())
    });
}

fn bench_solve(c: &mut Criterion) {
    let base = estimate(&common::base_case()).unwrap();
    c.bench_function("solve_base_case_6_4", |b| {
        b.iter(|| solve(black_box(&base)).unwrap())
    });
    let s53 = common::section_5_3();
    c.bench_function("solve_mission_5_3", |b| {
        b.iter(|| solve(black_box(&s53)).unwrap())
    });
}

/// A solve with its tips held to their tethers' limits, as a run's.
fn solve_held(scn: &relay::engine::Scenario) -> relay::engine::Solution {
    let sol = solve(scn).unwrap();
    relay::engine::tip::check_limits(scn, &sol).unwrap();
    sol
}

/// The base case with the Tether Boost Facility beside it, catching and tossing a free
/// payload at given times (no passages to find): what a tip's catch and toss add to a
/// solve; and the facility's own mission, its passages found, from its script.
fn bench_tether(c: &mut Criterion) {
    let base = estimate(&common::base_case()).unwrap();
    let tbf = std::fs::read_to_string("examples/tether_boost_facility.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("t.relay", &tbf, None).unwrap();
    // The base case with the facility beside it, its catch and toss at the times its
    // passages are found at.
    let (resolved, _) = relay::engine::solve::solve_tips(prog.scenario.clone()).unwrap();
    let mut tipped = base.clone();
    let mut t = resolved.stations[0].clone();
    t.name = "T".into();
    tipped.stations.push(t);
    let mut q = resolved.payloads[0].clone();
    q.name = "Q".into();
    for op in &mut q.ops {
        op.target = tipped.stations.len() - 1;
        if let Some(tip) = &mut op.tip {
            tip.when = relay::engine::tether::TipTime::At(tip.time_s.unwrap());
        }
        assert!(op.tip.is_some_and(|t| t.time_s.is_some()));
    }
    q.at = tipped.stations.len() - 1;
    let idle = tipped.clone();
    tipped.payloads.push(q);
    c.bench_function("solve_base_case_6_4_again", |b| {
        b.iter(|| solve(black_box(&base)).unwrap())
    });
    // The facility beside the base case with nothing to catch: what the station costs.
    c.bench_function("solve_base_case_6_4_with_idle_tether", |b| {
        b.iter(|| solve(black_box(&idle)).unwrap())
    });
    // The catch and toss at times as they stand: the solve and the limits, as a run's.
    c.bench_function("solve_base_case_6_4_with_tether_catch_and_toss", |b| {
        b.iter(|| solve_held(black_box(&tipped)))
    });
    // The catch and toss's own cost: the tipped solve less the idle one, the two timed in
    // turn so that the machine's drift falls on both alike.
    c.bench_function("tether_catch_and_toss_added", |b| {
        b.iter_custom(|iters| {
            let (mut with, mut without) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
            for _ in 0..iters {
                let t0 = std::time::Instant::now();
                black_box(solve(black_box(&idle)).unwrap());
                let t1 = std::time::Instant::now();
                black_box(solve_held(black_box(&tipped)));
                let t2 = std::time::Instant::now();
                without += t1 - t0;
                with += t2 - t1;
            }
            with.saturating_sub(without)
        })
    });
    c.bench_function("tether_boost_facility_passages_and_solve", |b| {
        b.iter(|| relay::engine::solve::solve_tips(black_box(prog.scenario.clone())).unwrap())
    });
}

/// The section 6.4 base case flown by tethers, its plan solved (every hop's wait, tof,
/// phases and spin), against the same plan flown by ideal stations: the same events, each
/// exchange at a tip against each at a centre of mass. A toss needs no Lambert solve; a
/// tip's catch is measured against the arm.
fn bench_tip_exchanges(c: &mut Criterion) {
    let text = std::fs::read_to_string("examples/base_case_tethers.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("t.relay", &text, None).unwrap();
    let (tips, _) = relay::engine::solve::solve_tips(estimate(&prog.scenario).unwrap()).unwrap();
    let mut ideal = tips.clone();
    for st in &mut ideal.stations {
        st.tether = None;
    }
    for op in ideal.payloads.iter_mut().flat_map(|p| &mut p.ops) {
        op.hop = None;
    }
    c.bench_function("solve_base_case_6_4_tether_plan_at_ideal_stations", |b| {
        b.iter(|| solve(black_box(&ideal)).unwrap())
    });
    c.bench_function("solve_base_case_6_4_tether_plan_at_tips", |b| {
        b.iter(|| solve_held(black_box(&tips)))
    });
}

/// The section 6.4 base case flown by tethers (`examples/base_case_tethers.relay`: every
/// hop's wait, tof and phases and every spin solved) against the ideal base case, both
/// estimated and solved as a run does, two-body and under J2.
fn bench_tether_network(c: &mut Criterion) {
    use relay::engine::scenario::GravityModel;
    let text = std::fs::read_to_string("examples/base_case_tethers.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("t.relay", &text, None).unwrap();
    let ideal = common::base_case();
    for (label, model) in [
        ("two_body", GravityModel::TwoBody),
        ("j2", GravityModel::J2),
    ] {
        let (mut tethered, mut base) = (prog.scenario.clone(), ideal.clone());
        tethered.settings.gravity = model;
        base.settings.gravity = model;
        c.bench_function(&format!("base_case_6_4_ideal_{label}"), |b| {
            b.iter(|| relay::engine::simulate(black_box(&base)).unwrap())
        });
        c.bench_function(&format!("base_case_6_4_tethers_{label}"), |b| {
            b.iter(|| relay::engine::simulate(black_box(&tethered)).unwrap())
        });
    }
}

criterion_group!(
    benches,
    bench_lambert,
    bench_kepler,
    bench_solve,
    bench_tether,
    bench_tip_exchanges,
    bench_tether_network
);
criterion_main!(benches);
