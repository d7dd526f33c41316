//! Maintenance: 50 cycles of the base case's traffic with maintenance (two-body and J2),
//! the year of 91 cycles with finite-burn restores (two-body and J2), and the
//! 2048-payload staggered mission on the delta-v network (estimate and solve).

use criterion::{Criterion, criterion_group, criterion_main};
use relay::engine::maintenance::campaign::{CampaignSpec, MaintainSpec, Trigger};
use relay::engine::maintenance::cycles::run_campaign;
use relay::engine::scenario::GravityModel;
use relay::engine::{estimate, solve};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn bench_campaign(c: &mut Criterion) {
    let spec = CampaignSpec {
        traffic: relay::engine::maintenance::campaign::CycleTraffic::Chain(common::staggered(1)),
        every_s: 4.0 * 86400.0,
        cycles: 50,
        maintain: Some(MaintainSpec {
            stations: None,
            trigger: Trigger::Deviation { threshold_km: 5.0 },
            burns: relay::engine::maintenance::campaign::BurnModel::Impulsive,
            threshold_km: None,
        }),
    };
    let base = common::base_case();
    c.bench_function("campaign_50_cycles_maintained", |b| {
        b.iter(|| run_campaign(black_box(&base), &spec).unwrap())
    });
    let mut j2 = base.clone();
    j2.settings.gravity = GravityModel::J2;
    let mut g = c.benchmark_group("campaign_j2");
    g.sample_size(10);
    g.bench_function("50_cycles_maintained", |b| {
        b.iter(|| run_campaign(black_box(&j2), &spec).unwrap())
    });
    g.finish();
}

fn bench_finite(c: &mut Criterion) {
    // examples/campaign.relay with its restores flown as thrust arcs.
    let spec = CampaignSpec {
        traffic: relay::engine::maintenance::campaign::CycleTraffic::Chain(common::staggered(1)),
        every_s: 4.0 * 86400.0,
        cycles: 91,
        maintain: Some(MaintainSpec {
            stations: None,
            trigger: Trigger::Deviation { threshold_km: 5.0 },
            burns: relay::engine::maintenance::campaign::BurnModel::Finite,
            threshold_km: None,
        }),
    };
    let base = common::base_case();
    let mut g = c.benchmark_group("campaign_finite_91_cycles");
    g.sample_size(10);
    g.bench_function("two_body", |b| {
        b.iter(|| run_campaign(black_box(&base), &spec).unwrap())
    });
    let mut j2 = base.clone();
    j2.settings.gravity = GravityModel::J2;
    g.bench_function("j2", |b| {
        b.iter(|| run_campaign(black_box(&j2), &spec).unwrap())
    });
    g.finish();
}

fn bench_large_traffic(c: &mut Criterion) {
    // examples/spacing_dv.relay with 1024 payloads each way: 16,384 events.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/spacing_dv.relay"))
        .unwrap()
        .replace("raise: 1, descend: 1", "raise: 1024, descend: 1024");
    let (prog, _) = relay::lang::check::check_text("spacing_dv.relay", &text, None).unwrap();
    let scn = prog.scenario;
    assert_eq!(scn.payloads.len(), 2048);
    let mut g = c.benchmark_group("traffic_2048_staggered");
    g.sample_size(20);
    g.bench_function("estimate_and_solve", |b| {
        b.iter(|| solve(&estimate(black_box(&scn)).unwrap()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_campaign, bench_finite, bench_large_traffic);
criterion_main!(benches);
