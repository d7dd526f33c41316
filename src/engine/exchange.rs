//! The one home of an exchange between a station and a payload: the station's recoil
//! from a throw and its merge with a catch, by conservation of linear momentum, at an
//! ideal station's centre or at a tether's tip.

use super::plan::Event;
use crate::astro::State;
use crate::astro::tether::{Arm, Catch, Pointing, Toss};
use std::ops::{Add, Div, Mul, Sub};

/// The masses of one exchange, kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exchange {
    /// The station (with what it carries) just before.
    pub station_before_kg: f64,
    /// The station just after.
    pub station_after_kg: f64,
    /// The payload thrown or caught.
    pub payload_kg: f64,
}

impl Exchange {
    /// The exchange of event `ev`, of a payload of `payload_kg`.
    pub fn of(ev: &Event, payload_kg: f64) -> Self {
        Self {
            station_before_kg: ev.station_mass_before_kg,
            station_after_kg: ev.station_mass_after_kg,
            payload_kg,
        }
    }

    /// The station's velocity after it throws the payload at `payload` from its own
    /// `station` velocity: (M_before v_station - m v_payload) / M_after.
    ///
    /// The map is linear, so the same call carries a velocity (`Vec3`) or a deviation of
    /// one per error source (the linear analysis's rows of tangents).
    pub fn recoil<T>(&self, station: T, payload: T) -> T
    where
        T: Mul<f64, Output = T> + Sub<Output = T> + Div<f64, Output = T>,
    {
        (station * self.station_before_kg - payload * self.payload_kg) / self.station_after_kg
    }

    /// The station's velocity after it catches the payload arriving at `payload`:
    /// (M_before v_station + m v_payload) / M_after. Linear, as [`Self::recoil`].
    pub fn merge<T>(&self, station: T, payload: T) -> T
    where
        T: Mul<f64, Output = T> + Add<Output = T> + Div<f64, Output = T>,
    {
        (station * self.station_before_kg + payload * self.payload_kg) / self.station_after_kg
    }

    /// The rest of a tether after it releases, from its centre of mass at `centre`, a
    /// payload in state `payload`: the centre moves back in place and in velocity,
    /// (M_before x_centre - m x_payload) / M_after. Linear, as [`Self::recoil`].
    pub fn rest_after_toss(&self, centre: &State, payload: &State) -> State {
        State {
            r_km: self.recoil(centre.r_km, payload.r_km),
            v_km_s: self.recoil(centre.v_km_s, payload.v_km_s),
        }
    }

    /// A toss from the tip of `arm` (its centre of mass at `centre`, pointing `p`): the
    /// payload leaves with the tip's state, the rest's centre of mass recoils in place and
    /// in velocity, the spin is unchanged. None when the tip does not hold the payload.
    pub fn toss_at_tip(&self, arm: &Arm, centre: &State, p: &Pointing) -> Option<Toss> {
        debug_assert!((arm.mass_kg() - self.station_before_kg).abs() <= 1e-9 * arm.mass_kg());
        arm.toss(centre, p, self.payload_kg)
    }

    /// A catch at the tip of `arm` of the payload arriving in state `payload`: the centre
    /// of mass merges with the tip's point in place and with the payload in velocity, and
    /// the angular momentum about the new centre gives the new spin.
    pub fn catch_at_tip(&self, arm: &Arm, centre: &State, p: &Pointing, payload: &State) -> Catch {
        debug_assert!((arm.mass_kg() - self.station_before_kg).abs() <= 1e-9 * arm.mass_kg());
        arm.catch(centre, p, payload, self.payload_kg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::astro::Vec3;

    fn exchange() -> Exchange {
        Exchange {
            station_before_kg: 1000.0,
            station_after_kg: 990.0,
            payload_kg: 10.0,
        }
    }

    #[test]
    fn a_throw_conserves_momentum() {
        let x = exchange();
        let (v, vp) = (Vec3::new(7.5, 0.1, -0.2), Vec3::new(7.9, 0.3, 0.0));
        let after = x.recoil(v, vp);
        let p0 = v * x.station_before_kg;
        let p1 = after * x.station_after_kg + vp * x.payload_kg;
        assert!((p0 - p1).norm() < 1e-10 * p0.norm());
    }

    #[test]
    fn a_catch_conserves_momentum() {
        let x = Exchange {
            station_before_kg: 990.0,
            station_after_kg: 1000.0,
            payload_kg: 10.0,
        };
        let (v, vp) = (Vec3::new(7.5, 0.1, -0.2), Vec3::new(7.9, 0.3, 0.0));
        let after = x.merge(v, vp);
        let p0 = v * x.station_before_kg + vp * x.payload_kg;
        assert!((p0 - after * x.station_after_kg).norm() < 1e-10 * p0.norm());
    }

    #[test]
    fn the_tangent_map_is_the_state_map_of_a_difference() {
        let x = exchange();
        let (v, vp) = (Vec3::new(7.5, 0.1, -0.2), Vec3::new(7.9, 0.3, 0.0));
        let (dv, dvp) = (Vec3::new(1e-3, -2e-3, 0.5e-3), Vec3::new(-1e-3, 0.0, 2e-3));
        let by_states = x.recoil(v + dv, vp + dvp) - x.recoil(v, vp);
        let by_tangents = x.recoil(dv, dvp);
        assert!((by_states - by_tangents).norm() < 1e-12);
    }
}
