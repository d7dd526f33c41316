//! Benchmarks of the dispersion analysis: the linear analysis of the base case against its
//! plain solve, and 10,000 Monte Carlo samples under two-body gravity and J2; the closed
//! loop (navigation, two corrections aimed at the tracked catcher) of the base case and of
//! the LEO network under the full force model.

use criterion::{Criterion, criterion_group, criterion_main};
use relay::engine::dispersion::linear::mission_pickup;
use relay::engine::dispersion::{
    Correction, DispersionSpec, Envelope, SampleOptions, ThrowErrors, analyse, monte_carlo,
};
use relay::engine::scenario::GravityModel;
use relay::engine::uncertainty::{Aim, Navigation};
use relay::engine::{Scenario, TrafficMode, estimate, solve};
use std::hint::black_box;
use std::time::Duration;

#[path = "../tests/common/mod.rs"]
mod common;

/// The base case's errors: 1 mm/s and 1 ms, one correction at half of each flight.
fn spec(correction: bool) -> DispersionSpec {
    DispersionSpec {
        errors: ThrowErrors {
            velocity_km_s: [1e-6; 3],
            release_s: 1e-3,
            ..Default::default()
        },
        station_errors: vec![],
        envelope: Envelope::default(),
        station_envelopes: vec![],
        correction: correction.then(|| Correction::at(vec![0.5], 1e-7)),
        pickup_limit: None,
        ..Default::default()
    }
}

fn base_case(gravity: GravityModel) -> Scenario {
    let mut scn = common::base_network(1, TrafficMode::Staggered, 10.0);
    scn.settings.gravity = gravity;
    estimate(&scn).unwrap()
}

/// The closed loop of the 99 % example: 0.5 m and 0.5 mm/s of navigation, corrections at
/// 50 % and 95 % aimed at the tracked catcher.
fn closed_loop() -> DispersionSpec {
    let mut correction = Correction::at(vec![0.5, 0.95], 1e-7);
    correction.aim = Aim::Station;
    DispersionSpec {
        correction: Some(correction),
        navigation: Some(Navigation {
            position_km: 0.5e-3,
            velocity_km_s: 0.5e-6,
        }),
        ..spec(false)
    }
}

/// The LEO example (zonal 6, drag, the Moon and Sun) with the closed loop.
fn leo() -> Scenario {
    let text = std::fs::read_to_string("examples/leo_drag.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("leo_drag.relay", &text, None).unwrap();
    prog.scenario
}

fn bench_linear(c: &mut Criterion) {
    let scn = base_case(GravityModel::TwoBody);
    let sol = solve(&scn).unwrap();
    let mut g = c.benchmark_group("dispersion_base_case");
    g.bench_function("plain_solve", |b| {
        b.iter(|| solve(black_box(&scn)).unwrap())
    });
    for (name, corrected) in [("linear_open_loop", false), ("linear_corrected", true)] {
        let d = spec(corrected);
        g.bench_function(name, |b| {
            b.iter(|| analyse(black_box(&scn), black_box(&sol), &d).unwrap())
        });
    }
    let d = closed_loop();
    g.bench_function("linear_closed_loop", |b| {
        b.iter(|| analyse(black_box(&scn), black_box(&sol), &d).unwrap())
    });
    // What `limit pickup` in an optimization computes per candidate.
    let d = spec(true);
    g.bench_function("pickup_corrected", |b| {
        b.iter(|| mission_pickup(black_box(&scn), black_box(&sol), &d).unwrap())
    });
    g.finish();
}

fn bench_monte_carlo(c: &mut Criterion) {
    let mut g = c.benchmark_group("monte_carlo_10000");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for (name, gravity) in [
        ("two_body", GravityModel::TwoBody),
        ("j2", GravityModel::J2),
    ] {
        let scn = base_case(gravity);
        let sol = solve(&scn).unwrap();
        let d = spec(true);
        let opts = SampleOptions {
            samples: 10_000,
            seed: 1,
            shard: None,
        };
        if gravity == GravityModel::J2 {
            g.sample_size(10).measurement_time(Duration::from_secs(90));
        }
        g.bench_function(name, |b| {
            b.iter(|| monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap())
        });
        let d = closed_loop();
        g.bench_function(format!("closed_loop_{name}"), |b| {
            b.iter(|| monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap())
        });
    }
    let scn = leo();
    let sol = solve(&scn).unwrap();
    let d = closed_loop();
    let opts = SampleOptions {
        samples: 10_000,
        seed: 1,
        shard: None,
    };
    g.sample_size(10).measurement_time(Duration::from_secs(120));
    g.bench_function("closed_loop_leo_full_force", |b| {
        b.iter(|| monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap())
    });
    // The base case flown by tethers, every toss with its spin-state errors, open loop
    // and with the example's navigation and two station-aimed corrections.
    let text = std::fs::read_to_string("examples/base_case_tethers_dispersion.relay").unwrap();
    let (prog, _) = relay::lang::check::check_text("t.relay", &text, None).unwrap();
    let scn = prog.scenario;
    let sol = relay::engine::simulate(&scn).unwrap();
    let closed = scn.dispersion.clone().unwrap();
    let open = DispersionSpec {
        correction: None,
        navigation: None,
        ..closed.clone()
    };
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for (name, d) in [
        ("tethers_two_body", open),
        ("closed_loop_tethers_two_body", closed),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| monte_carlo(&scn, &sol, &d, &opts, &|| {}).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench_linear, bench_monte_carlo);
criterion_main!(benches);
