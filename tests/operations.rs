//! Operations over time: restore costs against vis-viva, the propellant ledger, and
//! campaigns solved cycle by cycle, with and without maintenance.

mod common;

use relay::astro::MU_EARTH_THESIS_KM3_S2 as MU;
use relay::astro::manoeuvre::G0_M_S2;
use relay::engine::campaign::{CampaignSpec, MaintainSpec, Trigger, run_campaign};
use relay::engine::restore::{ledger, restore};
use relay::engine::*;

const DAY_S: f64 = 86400.0;

fn traffic() -> TrafficSpec {
    TrafficSpec {
        mode: TrafficMode::Staggered,
        raise: 1,
        descend: 1,
        mass_kg: 10.0,
        from: 0,
        to: 4,
        raise_prefix: "U".into(),
        descend_prefix: "D".into(),
        via: None,
    }
}

fn campaign(cycles: usize, trigger: Trigger) -> CampaignSpec {
    CampaignSpec {
        traffic: traffic(),
        every_s: 4.0 * DAY_S,
        cycles,
        maintain: Some(MaintainSpec {
            stations: None,
            trigger,
        }),
    }
}

#[test]
fn scratch_campaign() {
    let mut base = common::base_case();
    if std::env::var("J2").is_ok() { base.settings.gravity = relay::engine::scenario::GravityModel::J2; }
    for trig in [Trigger::Never, Trigger::EveryCycle, Trigger::Deviation { threshold_km: 5.0 }] {
        let t = std::time::Instant::now();
        let c = run_campaign(&base, &campaign(50, trig)).unwrap();
        eprintln!("{trig:?}: {:?} burns {} events {}", t.elapsed(), c.solution.burns.len(), c.solution.events.len());
        for cy in c.solution.cycles.iter().step_by(10) {
            eprintln!("  {} E {:.3e} dev {:.3} end {:.3} dv {:.3e} prop {:.3e} deferred {:?}", cy.cycle, cy.energy_cost_km2_s2, cy.max_deviation_km, cy.end_deviation_km, cy.restore_dv_km_s, cy.propellant_kg, cy.deferred);
        }
        let min_r = c.solution.events.iter().filter_map(|e| e.arc_min_radius_km).fold(f64::INFINITY, f64::min);
        eprintln!("  min arc radius {min_r:.1}, costs {:?}", c.solution.costs);
    }
}
