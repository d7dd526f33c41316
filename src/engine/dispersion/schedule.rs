//! When each flight's corrections burn, and what an operator predicts of a catcher from
//! its estimated state: the velocity changes planned at it before the catch.

use super::DispersionSpec;
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{AstroError, State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::Solution;
use crate::engine::uncertainty::Navigation;
use crate::engine::walk::{Step, Throws, timeline_with};
use nalgebra::{Matrix3, Matrix6};

/// Each throw's correction times, and the mission's timeline with the corrections in it.
pub(super) struct Schedule {
    /// Throw j's burns' times, s, in order.
    pub times: Vec<Vec<f64>>,
    /// The mission's steps with the corrections at their times.
    pub steps: Vec<Step>,
    /// Throw j's burn b's planned velocity changes at the catcher between the burn and the
    /// catch (what a prediction of the catcher flies through), once for every sample.
    pub changes: Vec<Vec<Vec<Change>>>,
}

/// A change planned at a station: its time, s, the jump of its position, km (a tether's
/// centre of mass moves at a catch or toss at its tip), the change of its velocity, km/s,
/// and the station's ballistic coefficient after it, m^2/kg.
pub(super) type Change = (f64, Vec3, Vec3, f64);

impl Schedule {
    /// The corrections of `spec` in every flight of `throws`; a burn placed outside its
    /// flight is an error naming the throw.
    pub fn of(
        scn: &Scenario,
        sol: &Solution,
        throws: &Throws,
        spec: &DispersionSpec,
    ) -> Result<Self, EngineError> {
        let mut times = Vec::with_capacity(throws.len());
        let mut changes = Vec::with_capacity(throws.len());
        let mut more = Vec::new();
        for (j, (throw, catch)) in throws.pairs.iter().enumerate() {
            let own = scn.payloads[throw.event.payload].ops[throw.event.op]
                .correct_at
                .as_deref();
            let t = match &spec.correction {
                None => Vec::new(),
                Some(c) => c
                    .times_of(j, own, throw.event.time_s, catch.event.time_s)
                    .map_err(|why| {
                        EngineError::Settings(format!(
                            "payload {} operation {}: {why}",
                            scn.payloads[throw.event.payload].name,
                            throw.event.op + 1
                        ))
                    })?,
            };
            more.extend(
                t.iter()
                    .enumerate()
                    .map(|(burn, &tk)| (tk, Step::Correct { throw: j, burn })),
            );
            let (cat, tc) = (catch.event.station, catch.event.time_s);
            changes.push(
                t.iter()
                    .map(|&tk| planned_changes(sol, cat, tk, tc))
                    .collect(),
            );
            times.push(t);
        }
        Ok(Self {
            times,
            steps: timeline_with(sol, more),
            changes,
        })
    }
}

/// The changes planned at `station` strictly between `from_s` and `to_s`, in time order.
fn planned_changes(sol: &Solution, station: usize, from_s: f64, to_s: f64) -> Vec<Change> {
    let mut out: Vec<Change> = sol
        .events
        .iter()
        .filter(|r| r.event.station == station && r.event.time_s > from_s && r.event.time_s < to_s)
        .map(|r| {
            (
                r.event.time_s,
                r.station_after.r_km - r.station_before.r_km,
                r.station_after.v_km_s - r.station_before.v_km_s,
                r.event.station_ballistic_after_m2_kg,
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// A catcher flown from `state` at `from_s` to `to_s` with `grav`, each planned change
/// added at its time (and the dynamics then its own after it): `leg` flies each arc
/// (dynamics, state, start, duration).
fn through_changes(
    sol: &Solution,
    grav: Gravity,
    state: &State,
    (from_s, to_s): (f64, f64),
    changes: &[Change],
    mut leg: impl FnMut(&Gravity, &State, f64, f64) -> Result<State, AstroError>,
) -> Result<State, AstroError> {
    let (mut s, mut t, mut g) = (*state, from_s, grav);
    for &(te, dr, dv, ballistic) in changes {
        s = leg(&g, &s, t, te - t)?;
        s.r_km += dr;
        s.v_km_s += dv;
        t = te;
        g = sol.gravity.with_ballistic(ballistic);
    }
    leg(&g, &s, t, to_s - t)
}

/// A catcher's state at `to_s` predicted from `state` at `from_s` through its planned
/// changes.
pub(super) fn predict(
    sol: &Solution,
    grav: Gravity,
    state: &State,
    span_s: (f64, f64),
    changes: &[Change],
) -> Result<State, AstroError> {
    through_changes(sol, grav, state, span_s, changes, |g, s, t, dt| {
        g.propagate(s, t, dt)
    })
}

/// [`predict`]'s transition matrix: a deviation at the start carried to the end along the
/// prediction (a planned change moves the plan, not the deviation).
pub(super) fn predict_stm(
    sol: &Solution,
    grav: Gravity,
    state: &State,
    span_s: (f64, f64),
    changes: &[Change],
) -> Result<Matrix6<f64>, AstroError> {
    let mut psi = Matrix6::identity();
    through_changes(sol, grav, state, span_s, changes, |g, s, t, dt| {
        let (next, phi) = g.propagate_with_stm(s, t, dt)?;
        psi = phi * psi;
        Ok(next)
    })?;
    Ok(psi)
}

/// A navigation error's map from its six unit Gaussians (position R, S, W, then velocity)
/// to the inertial position and velocity of a body at `state`.
pub(super) fn navigation_map(nav: &Navigation, state: &State) -> (Matrix3<f64>, Matrix3<f64>) {
    let rot_t = rsw_rotation(state).transpose();
    (rot_t * nav.position_km, rot_t * nav.velocity_km_s)
}
