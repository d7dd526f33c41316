//! The Earth beyond J2: one 20,000 s propagation at 8946.5 km under zonal 6 (against the
//! J2 one of `benches/j2.rs`), the same in LEO with drag, the Moon and the Sun, and the
//! section 6.4 base case solved under zonal 6 with the Moon and Sun.

use criterion::{Criterion, criterion_group, criterion_main};
use relay::astro::force::ForceModel;
use relay::astro::force::atmosphere::Atmosphere;
use relay::astro::force::zonal::EARTH_ZONALS;
use relay::astro::gravity::Gravity;
use relay::astro::*;
use relay::engine::scenario::{GravityModel, ThirdBodies};
use relay::engine::{estimate, solve};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn model(degree: usize) -> ForceModel {
    ForceModel {
        mu_km3_s2: MU_EARTH_WGS84_KM3_S2,
        radius_km: EARTH_RADIUS_KM,
        zonal: EARTH_ZONALS,
        degree,
        drag: None,
        ballistic_m2_kg: 0.0,
        moon: false,
        sun: false,
        // 2031-03-20T12:00:00 TT.
        epoch_tt_s: 985_046_400.0,
        rtol: relay::astro::j2::DEFAULT_RTOL,
    }
}

fn circular(a_km: f64, i_deg: f64) -> State {
    let el = Elements {
        a_km,
        e: 0.0,
        i_rad: i_deg.to_radians(),
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    };
    elements_to_state(&el, MU_EARTH_WGS84_KM3_S2).unwrap()
}

fn bench_propagation(c: &mut Criterion) {
    let zonal6 = Gravity::Model(model(6));
    let s0 = circular(8946.5, 0.0);
    c.bench_function("zonal6_propagate_20000_s", |b| {
        b.iter(|| {
            zonal6
                .propagate(black_box(&s0), 0.0, black_box(20000.0))
                .unwrap()
        })
    });
    let full = Gravity::Model(ForceModel {
        drag: Some(Atmosphere::Table),
        ballistic_m2_kg: 0.022,
        moon: true,
        sun: true,
        ..model(6)
    });
    let leo = circular(EARTH_RADIUS_KM + 400.0, 51.6);
    c.bench_function("leo_full_model_propagate_20000_s", |b| {
        b.iter(|| {
            full.propagate(black_box(&leo), 0.0, black_box(20000.0))
                .unwrap()
        })
    });
}

fn bench_solve(c: &mut Criterion) {
    let mut base = common::base_case();
    base.payloads.clear();
    base.settings.gravity = GravityModel::Zonal(6);
    base.settings.third_body = ThirdBodies {
        moon: true,
        sun: true,
    };
    base.settings.epoch = Some(relay::engine::epoch::default_epoch());
    let spec = common::staggered(1);
    base.payloads = relay::engine::generate_traffic(&base, &spec).unwrap();
    let base = estimate(&base).unwrap();
    c.bench_function("zonal6_moon_sun_solve_base_case_6_4", |b| {
        b.iter(|| solve(black_box(&base)).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench_propagation, bench_solve
}
criterion_main!(benches);
