//! A toss from a tether's tip in the linear analysis: the payload leaves with the tip's
//! state (no re-aim: the spin fixes its speed), moved by the centre of mass's deviation,
//! the spin's, and the toss's own errors; the rest of the tether recoils in place and in
//! velocity.

use super::super::DispersionSpec;
use super::super::columns::{Columns, Source, Tangent};
use super::super::tip::{Tip, catch_point_km, toss_error_columns};
use super::Linear;
use crate::astro::State;
use crate::astro::stm::rsw_rotation;
use crate::engine::error::EngineError;
use crate::engine::exchange::Exchange;
use crate::engine::solution::Solution;
use crate::engine::walk::transfer_error;
use nalgebra::{Matrix3, Matrix6xX};

/// Whether the mission has events at tips with spin-state errors (their columns are then
/// part of every throw's).
pub(in super::super) fn spin_state_errors(sol: &Solution, spec: &DispersionSpec) -> bool {
    sol.events
        .iter()
        .any(|r| r.tether.is_some() && spec.errors_of(r.event.station).has_spin_state())
}

/// A throw's velocity errors, `sigma_km_s` per axis of the thrower's R, S, W frame
/// (`rot_t` its axes in inertial columns), added to the payload's deviation `d`.
pub(super) fn add_velocity_errors(
    columns: &Columns,
    d: &mut Matrix6xX<f64>,
    j: usize,
    rot_t: &Matrix3<f64>,
    sigma_km_s: &[f64; 3],
) {
    let Some(c) = columns.throw(j, Source::ThrowVelocity) else {
        return;
    };
    for axis in 0..3 {
        let col = rot_t.column(axis) * sigma_km_s[axis];
        for i in 0..3 {
            d[(3 + i, c + axis)] += col[i];
        }
    }
}

impl Linear<'_> {
    /// Toss `e` (throw `j`'s errors) from the tip of `tip`, its station carried to it.
    pub(super) fn toss(&mut self, e: usize, j: usize, tip: &Tip) -> Result<(), EngineError> {
        let ev = &self.sol.events[e];
        let station = ev.event.station;
        let time_s = ev.event.time_s;
        let tr = ev.tether.as_ref().ok_or_else(|| {
            EngineError::Settings("a toss at a tip has no record of its arm".into())
        })?;
        let start = State {
            r_km: tr.payload_r_km,
            v_km_s: tr.payload_v_km_s,
        };
        // The tip moves with the centre of mass, and its speed with the spin.
        let mut d = self.stations[station].d.clone();
        let along = tip.t() * tip.arm_km();
        for i in 0..3 {
            let mut row = d.row_mut(3 + i);
            row += &self.spins[station] * along[i];
        }
        let errors = self.spec.errors_of(station);
        let rot_t = rsw_rotation(&ev.station_before).transpose();
        add_velocity_errors(&self.columns, &mut d, j, &rot_t, &errors.velocity_km_s);
        let cols = toss_error_columns(
            tip,
            &errors,
            &ev.station_before.r_km,
            &start.r_km,
            self.sol.gravity.mu_km3_s2(),
        );
        for (source, (dr, dv)) in [
            (Source::Release, cols.release),
            (Source::TipSpin, cols.spin),
            (Source::TipPhase, cols.phase),
            (Source::TipArm, cols.arm),
        ] {
            if let Some(c) = self.columns.throw(j, source) {
                for i in 0..3 {
                    d[(i, c)] += dr[i];
                    d[(3 + i, c)] += dv[i];
                }
            }
        }
        // The rest's centre of mass recoils in place and in velocity; its spin is the
        // one it had.
        let st = &mut self.stations[station];
        let x = Exchange::of(&ev.event, ev.payload_mass_kg);
        st.d = x.recoil(st.d.clone(), d.clone());
        st.state = ev.station_after;
        st.grav = self
            .sol
            .gravity
            .with_ballistic(ev.event.station_ballistic_after_m2_kg);
        let Some(&(_, catch)) = self.throws.pairs.get(j) else {
            // Nothing catches it: its errors moved only the tether.
            return Ok(());
        };
        let payload_grav = self.payload_grav(ev);
        let (end, phi) = payload_grav
            .propagate_with_stm(&start, time_s, catch.event.time_s - time_s)
            .map_err(|err| transfer_error(self.scn, &ev.event, err))?;
        let plan_miss_km = end.r_km - catch_point_km(self.scn, catch);
        let flown = Tangent {
            t_s: time_s,
            state: start,
            d,
            grav: payload_grav,
        };
        self.depart(j, flown, phi, plan_miss_km);
        Ok(())
    }
}
