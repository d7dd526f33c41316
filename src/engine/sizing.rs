//! What machine each station's throws and catches would need: its fastest exchange, the
//! rotation radius that speed needs at 4 g and 5 g (thesis eq. 10, Table 3), and with a
//! tether material the least tether mass and the grapple's cross-section.

use super::scenario::Scenario;
use super::solution::Solution;
use crate::astro::tether::{Material, gravities_km_s2, radius_for_km};

/// The accelerations a station's sizing is given at, standard gravities.
pub const SIZING_G: [f64; 2] = [4.0, 5.0];

/// One station's sizing.
#[derive(Debug, Clone, PartialEq)]
pub struct StationSizing {
    /// The station.
    pub station: usize,
    /// Its fastest throw or catch relative to it, km/s (0 with none).
    pub vrel_km_s: f64,
    /// The event of that throw or catch.
    pub event: Option<usize>,
    /// The heaviest payload it throws or catches, kg.
    pub payload_kg: f64,
    /// The rotation radius that v_rel needs at 4 g and 5 g, km.
    pub radius_km: [f64; 2],
    /// With a material: a tapered tether's least mass for the heaviest payload at that
    /// tip speed (Moravec), kg.
    pub least_tether_kg: Option<f64>,
    /// With a material: the cross-section at the tip at 4 g, the catch's tension wave
    /// doubling the load (thesis eq. 11 with the safety factor), m^2.
    pub cross_section_m2: Option<f64>,
    /// A tether station with a `g_limit`: the tether its fastest exchange needs there.
    pub tether: Option<TetherSizing>,
}

/// The tether a tether station's fastest exchange needs at its own `g_limit` and
/// material (the tether's, else `set material`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherSizing {
    /// Its g_limit, standard gravities.
    pub g_limit_g: f64,
    /// The rotation radius the fastest v_rel needs at the g_limit, km.
    pub radius_km: f64,
    /// Its own arm at that exchange, km.
    pub arm_km: f64,
    /// With a material: the least tether mass for the heaviest payload at that v_rel, kg.
    pub least_tether_kg: Option<f64>,
    /// Its own tether's mass, kg.
    pub tether_kg: f64,
}

/// Every station's sizing, in the scenario's order.
pub fn sizing(scn: &Scenario, sol: &Solution) -> Vec<StationSizing> {
    let material: Option<Material> = scn.settings.material;
    (0..scn.stations.len())
        .map(|s| {
            let at: Vec<(usize, &crate::engine::EventRecord)> = sol
                .events
                .iter()
                .enumerate()
                .filter(|(_, r)| r.event.station == s)
                .collect();
            let fastest = at
                .iter()
                .max_by(|a, b| a.1.v_rel_km_s.total_cmp(&b.1.v_rel_km_s));
            let vrel_km_s = fastest.map_or(0.0, |(_, r)| r.v_rel_km_s);
            let payload_kg = at
                .iter()
                .map(|(_, r)| r.payload_mass_kg)
                .fold(0.0, f64::max);
            let radius_km = SIZING_G.map(|g| radius_for_km(vrel_km_s, gravities_km_s2(g)));
            let tension_n = 2.0 * payload_kg * gravities_km_s2(SIZING_G[0]) * 1e3;
            StationSizing {
                station: s,
                vrel_km_s,
                event: fastest.map(|(e, _)| *e),
                payload_kg,
                radius_km,
                least_tether_kg: material.map(|m| m.least_tether_kg(payload_kg, vrel_km_s)),
                cross_section_m2: material.map(|m| m.cross_section_m2(tension_n)),
                tether: tether_sizing(scn, s, fastest.map(|f| f.1), payload_kg),
            }
        })
        .collect()
}

/// Tether station `s`'s tether at its `g_limit`, for its fastest exchange `fastest`.
fn tether_sizing(
    scn: &Scenario,
    s: usize,
    fastest: Option<&crate::engine::EventRecord>,
    payload_kg: f64,
) -> Option<TetherSizing> {
    let t = scn.stations[s].tether.as_ref()?;
    let g_limit_g = t.g_limit_g?;
    let r = fastest?;
    let vrel_km_s = r.v_rel_km_s;
    let material = t.material.or(scn.settings.material);
    Some(TetherSizing {
        g_limit_g,
        radius_km: radius_for_km(vrel_km_s, gravities_km_s2(g_limit_g)),
        arm_km: r.tether.map_or(0.0, |tip| tip.arm_minus_km),
        least_tether_kg: material.map(|m| m.least_tether_kg(payload_kg, vrel_km_s)),
        tether_kg: t.make.tether_kg,
    })
}
