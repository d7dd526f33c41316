//! Throws aimed tip to tip closed: each hop's free wait, time of flight and phases, and
//! every `spin: auto`, solved so that the payload leaves the thrower's tip at the tip's
//! velocity and meets the catcher's tip at its velocity. The ends move with the whole
//! mission, so this is a fixed point over whole solves, like the prescribed-v_rel tofs:
//! solve, close every hop at once by Gauss-Newton against the mission as solved
//! (`network.rs`, each hop's residual in `model.rs`), repeat until the solved mission's
//! hops meet.

use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::Solution;
use crate::engine::tether::Spin;
use network::Network;

mod model;
mod network;

/// Passes over the whole mission before the hops must have closed.
const MAX_PASSES: usize = 40;

/// Every hop of `scn`: (payload, operation).
fn hops(scn: &Scenario) -> Vec<(usize, usize)> {
    scn.payloads
        .iter()
        .enumerate()
        .flat_map(|(p, pl)| {
            pl.ops
                .iter()
                .enumerate()
                .filter(|(_, o)| o.hop.is_some())
                .map(move |(j, _)| (p, j))
        })
        .collect()
}

/// Solves `scn` by `pass` with every hop's free times and phases, and every `spin: auto`,
/// closed: the scenario with them and its solution by `full`. Without hops, one pass, in
/// full. With them, the passes are lean (`pass(scn, true)`: the events and segments
/// alone), and the scenario they close is solved by `full` once.
pub fn resolve_hops(
    scn: Scenario,
    pass: impl Fn(Scenario, bool) -> Result<(Scenario, Solution), EngineError>,
    full: impl Fn(&Scenario) -> Result<Solution, EngineError>,
) -> Result<(Scenario, Solution), EngineError> {
    let list = hops(&scn);
    if list.is_empty() {
        return pass(scn, false);
    }
    let tol_km = 0.1 * scn.settings.tolerance_km;
    let mut cur = scn;
    for _ in 0..MAX_PASSES {
        let (solved, sol) = pass(cur, true)?;
        cur = solved;
        let net = Network::of(&cur, &sol, &list)?;
        let z0 = net.z0();
        let r0 = net.residual(&z0)?;
        let miss_km = r0.amax();
        if miss_km <= tol_km {
            // The same events, with the reports the passes left out.
            let sol = full(&cur)?;
            return Ok((cur, sol));
        }
        // Closed a thousand times better than the mission now misses: the next solve
        // moves the ends by more than that.
        let enough_km = 1e-3 * miss_km;
        let (z, r) = net.close(z0.clone(), enough_km)?;
        if r.amax() > tol_km.max(enough_km) {
            return Err(net.mismatch(&z, &r));
        }
        let updates = net.updates(&z);
        let spins = net.spins(&z);
        for ((p, j), u) in list.iter().zip(updates) {
            u.apply(&mut cur.payloads[*p].ops[*j]);
        }
        for (s, w) in spins {
            if let Some(t) = cur.stations[s].tether.as_mut() {
                t.spin = Spin::AutoRadS(w);
            }
        }
        crate::engine::plan::pin_absolute(&mut cur)?;
    }
    Err(EngineError::Settings(format!(
        "the throws aimed tip to tip did not settle in {MAX_PASSES} solves of the mission"
    )))
}
