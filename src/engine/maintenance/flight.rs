//! A finite restore's pair of burns as flown: where it starts, the plan it is built on,
//! each burn's arcs centred on successive passages of its apse, and how far the flight
//! ends from the reference.

use super::maintain::in_phase;
use super::restore::{Deviation, deviation_of};
use crate::astro::gravity::Gravity;
use crate::astro::thrust::{Direction, ThrustLaw, fly};
use crate::astro::{AstroError, State, Vec3, state_to_elements};
use crate::engine::error::EngineError;
use crate::engine::scenario::Thruster;

/// Where a station's restore starts and what bounds it.
pub struct Start<'a> {
    /// The station.
    pub station: usize,
    /// The cycle, from 0.
    pub cycle: usize,
    /// Its dynamics (with its drag).
    pub grav: &'a Gravity,
    /// Its state after its last event of the cycle.
    pub state: State,
    /// The time of that state, s.
    pub t_s: f64,
    /// When the next cycle's traffic begins (the thrust pauses there), s.
    pub window_end_s: f64,
    /// Its mass, kg.
    pub mass_kg: f64,
    /// How far it is from its reference orbit.
    pub deviation: Deviation,
    /// Where the event-free trajectory is at a time.
    pub reference_at: &'a dyn Fn(f64) -> Result<State, EngineError>,
    /// The dynamics the event-free trajectory flies.
    pub reference_grav: &'a Gravity,
    /// The deviation it must end within, km.
    pub aim_km: f64,
}

/// One arc of a planned flight.
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    pub burn: usize,
    pub passage: usize,
    pub start_s: f64,
    pub duration_s: f64,
    pub law: ThrustLaw,
    pub start: State,
    pub mass_kg: f64,
    pub end: State,
    pub end_mass_kg: f64,
}

/// A flight of the pair with given burn lengths.
pub struct Flight {
    pub pieces: Vec<Piece>,
    pub end: State,
    pub end_s: f64,
}

/// The plan a flight is built on: the impulsive pair and the thruster.
pub struct Pair {
    /// The first burn's first centre, s: a passage of its apse.
    pub first_centre_s: f64,
    /// The direction of the station there: the pair's line of apses.
    pub u1: Vec3,
    /// The directions of the two burns when their lengths are positive.
    pub base: [Direction; 2],
    /// The longest arc of each burn, s: its share of the orbit's period.
    pub max_arc_s: [f64; 2],
    /// The largest shift of an arc's centre from its apse, s.
    pub max_shift_s: f64,
    /// The radii the two burns put the opposite apses at (an elliptic design), km.
    pub targets_km: [f64; 2],
    /// Whether the design orbit is circular.
    pub circular: bool,
    pub thruster: Thruster,
}

/// The shooting's parameters: the two burns' lengths (signed: a negative length thrusts
/// the other way), s, and the shifts of their arcs' centres from the apses, s.
pub type Params = [f64; 4];

/// Flies the pair with parameters `x` over `n` passages a burn, each arc centred on its
/// apse as flown (shifted by the burn's shift): the first burn's first centre at the next
/// passage of its apse, each next one an osculating period after the last, the second
/// burn's first half a period after the first burn's last.
pub fn fly_pair(
    st: &Start,
    pair: &Pair,
    x: Params,
    n: [usize; 2],
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<Flight, EngineError> {
    let mu = st.grav.mu_km3_s2();
    let period = |x: &State| -> Result<f64, EngineError> {
        let el = state_to_elements(x, mu).map_err(err)?;
        Ok(el.period_s(mu))
    };
    let (mut s, mut t, mut m) = (st.state, st.t_s, st.mass_kg);
    let mut centre = pair.first_centre_s;
    let mut pieces = Vec::with_capacity(n[0] + n[1]);
    let mut last_centre = centre;
    for b in 0..2 {
        if n[b] == 0 {
            continue;
        }
        let len = x[b].abs() / n[b] as f64;
        let direction = match (x[b] >= 0.0, pair.base[b]) {
            (true, d) => d,
            (false, Direction::Prograde) => Direction::Retrograde,
            (false, Direction::Retrograde) => Direction::Prograde,
        };
        let law = ThrustLaw {
            thrust_n: pair.thruster.thrust_n,
            mdot_kg_s: pair.thruster.mdot_kg_s(),
            direction,
        };
        if b == 1 {
            centre = last_centre + 0.5 * period(&s)?;
        }
        for k in 0..n[b] {
            // An arc that would begin before the last one ended begins when it ends.
            let start_s = (centre + x[2 + b] - 0.5 * len).max(t);
            s = st.grav.propagate(&s, t, start_s - t).map_err(err)?;
            t = start_s;
            let out = fly(st.grav, &s, m, t, len, &law).map_err(err)?;
            pieces.push(Piece {
                burn: b + 1,
                passage: k + 1,
                start_s,
                duration_s: len,
                law,
                start: s,
                mass_kg: m,
                end: out.state,
                end_mass_kg: out.mass_kg,
            });
            (s, m) = (out.state, out.mass_kg);
            t += len;
            last_centre = centre;
            centre += period(&s)?;
        }
    }
    Ok(Flight {
        pieces,
        end: s,
        end_s: t,
    })
}

/// The radius of the osculating orbit of `x` in the direction `u`, km.
fn radius_along_km(x: &State, u: &Vec3, mu: f64) -> f64 {
    let h = x.r_km.cross(&x.v_km_s);
    h.norm_squared() / mu / (1.0 + eccentricity(x, mu).dot(u))
}

/// The eccentricity vector of `x`.
pub fn eccentricity(x: &State, mu: f64) -> Vec3 {
    let h = x.r_km.cross(&x.v_km_s);
    x.v_km_s.cross(&h) / mu - x.r_km.normalize()
}

/// The residuals of a flight, km, and its deviation from the reference. A circular
/// design: the differences of a and of the eccentricity vector (times a, along and across
/// the pair's line) from the reference where the station is in its orbit. An elliptic
/// one, whose apse line is free: the end orbit's radii opposite and along the first
/// burn's line against the design's apses.
pub fn residual(
    st: &Start,
    pair: &Pair,
    f: &Flight,
    mu: f64,
    err: &dyn Fn(AstroError) -> EngineError,
) -> Result<([f64; 3], Deviation), EngineError> {
    // The reference the deviation is measured against (where the station is in its orbit
    // unless the orbits are Kepler's), read once for both.
    let reference = if st.grav.is_kepler() {
        (st.reference_at)(f.end_s)?
    } else {
        in_phase(&f.end, f.end_s, st.reference_at)?
    };
    let (dev, _) = deviation_of(&f.end, &reference, mu).map_err(err)?;
    if !pair.circular {
        let along = |u: &Vec3| radius_along_km(&f.end, u, mu);
        return Ok((
            [
                along(&-pair.u1) - pair.targets_km[0],
                along(&pair.u1) - pair.targets_km[1],
                0.0,
            ],
            dev,
        ));
    }
    let (a, a_ref) = (
        state_to_elements(&f.end, mu).map_err(err)?.a_km,
        state_to_elements(&reference, mu).map_err(err)?.a_km,
    );
    let de = (eccentricity(&f.end, mu) - eccentricity(&reference, mu)) * a_ref;
    let across = f.end.r_km.cross(&f.end.v_km_s).normalize().cross(&pair.u1);
    Ok(([a - a_ref, de.dot(&pair.u1), de.dot(&across)], dev))
}
