//! A Monte Carlo sample's tosses and catches at a tether's tip: the arm where the plan
//! points it, spinning as the sample's catches left it, each toss with its own errors.

use super::super::tip::Tip;
use super::{Flight, Flown, normal3};
use crate::astro::gravity::Gravity;
use crate::astro::stm::rsw_rotation;
use crate::astro::{State, Vec3};
use crate::engine::error::EngineError;
use crate::engine::exchange::Exchange;
use rand::RngExt;
use rand_distr::StandardNormal;

impl Flown<'_, '_> {
    /// Toss `e` from the tip of `tip`, the tether's centre of mass at `before` (flown with
    /// `station_grav`): released `dt` late from the centre then, its arm turned by the
    /// spin meanwhile and by its phase error, its spin and length off by their errors,
    /// the payload's velocity off by the throw's; the rest recoils in place and velocity.
    pub(super) fn toss(
        &mut self,
        e: usize,
        tip: &Tip,
        before: &State,
        station_grav: Gravity,
    ) -> Result<(), EngineError> {
        let plan = self.plan;
        let ev = &plan.sol.events[e];
        let (station, time_s) = (ev.event.station, ev.event.time_s);
        let errors = plan.spec.errors_of(station);
        let delay_s = errors.release_s * self.rng.sample::<f64, _>(StandardNormal);
        let z = normal3(&mut self.rng);
        let state_z = normal3(&mut self.rng);
        let centre = if delay_s != 0.0 {
            station_grav
                .propagate(before, time_s, delay_s)
                .map_err(|err| self.fail(ev, err))?
        } else {
            *before
        };
        let w = tip.spin_rad_s() + self.spins[station];
        let arm = tip.spun(self.spins[station] + errors.spin_sigma_rad_s(w) * state_z[0]);
        let p = tip
            .pointing
            .turned(arm.spin_rad_s, delay_s)
            .turned(errors.phase_rad * state_z[1], 1.0);
        let mut released = arm.tip(&centre, &p);
        let longer_km = errors.arm_km * state_z[2];
        released.r_km += p.arm * longer_km;
        released.v_km_s += p.axis.cross(&p.arm) * (arm.spin_rad_s * longer_km);
        let err_rsw = Vec3::new(
            errors.velocity_km_s[0] * z[0],
            errors.velocity_km_s[1] * z[1],
            errors.velocity_km_s[2] * z[2],
        );
        released.v_km_s += rsw_rotation(&centre).transpose() * err_rsw;
        let x = Exchange::of(&ev.event, ev.payload_mass_kg);
        let t_s = time_s + delay_s;
        self.stations[station] = (t_s, x.rest_after_toss(&centre, &released));
        if let Some(j) = plan.throws.index(e) {
            self.flights.insert(
                j,
                Flight {
                    released_s: t_s,
                    released,
                    t_s,
                    state: released,
                    dv_km_s: 0.0,
                },
            );
        }
        Ok(())
    }

    /// Catch `e` at the tip of `tip`, the centre of mass at `before`, of the payload
    /// `arrived` as the sample flew it (None: a free payload, as planned): the rigid
    /// arm's catch, whose closing velocity turns the spin.
    pub(super) fn tip_catch(
        &mut self,
        e: usize,
        tip: &Tip,
        before: &State,
        arrived: Option<State>,
    ) -> Result<(), EngineError> {
        let ev = &self.plan.sol.events[e];
        let station = ev.event.station;
        let tr = ev.tether.as_ref().ok_or_else(|| {
            EngineError::Settings("a catch at a tip has no record of its arm".into())
        })?;
        let payload = arrived.unwrap_or(State {
            r_km: tr.payload_r_km,
            v_km_s: tr.payload_v_km_s,
        });
        let arm = tip.spun(self.spins[station]);
        let caught = Exchange::of(&ev.event, ev.payload_mass_kg).catch_at_tip(
            &arm,
            before,
            &tip.pointing,
            &payload,
        );
        self.spins[station] = if tip.restored {
            0.0
        } else {
            caught.arm.spin_rad_s - tip.after.spin_rad_s
        };
        self.stations[station] = (ev.event.time_s, caught.centre);
        Ok(())
    }
}
