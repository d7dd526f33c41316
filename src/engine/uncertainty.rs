//! What a mission's dispersion assumes: the throws' errors, the catch envelopes, the
//! correction burns and the pickup limit (plain data, known to the scenario).

use serde::{Deserialize, Serialize};

/// The 1-sigma errors of a throw (independent and Gaussian).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ThrowErrors {
    /// The payload's velocity error just after the throw, per axis of the throwing
    /// station's R, S, W frame, km/s.
    pub velocity_km_s: [f64; 3],
    /// The release-timing error, s: the throw happens that much later, from the station's
    /// state then, with the planned velocity relative to the station.
    pub release_s: f64,
    /// At a tether's tip, the spin's error: a ratio of the spin (`spin: 1e-5`) or, when
    /// `spin_rad_s` is given, that absolute error instead.
    #[serde(default)]
    pub spin_ratio: f64,
    /// The spin's absolute error, rad/s (`spin: 2e-7 rad/s`), in place of the ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_rad_s: Option<f64>,
    /// At a tether's tip, the arm's phase error at release, rad.
    #[serde(default)]
    pub phase_rad: f64,
    /// At a tether's tip, the arm's length error, km.
    #[serde(default)]
    pub arm_km: f64,
}

impl ThrowErrors {
    /// The spin's 1-sigma error at a tip spinning at `spin_rad_s`, rad/s.
    pub fn spin_sigma_rad_s(&self, spin_rad_s: f64) -> f64 {
        self.spin_rad_s.unwrap_or(self.spin_ratio * spin_rad_s)
    }

    /// Whether any spin-state error (spin, phase, arm) is given.
    pub fn has_spin_state(&self) -> bool {
        self.spin_ratio != 0.0
            || self.spin_rad_s.is_some_and(|s| s != 0.0)
            || self.phase_rad != 0.0
            || self.arm_km != 0.0
    }
}

/// A catch mechanism's envelope: a catch succeeds when the payload is within `radius_km`
/// of the station and its relative velocity within `speed_km_s` of the planned one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// Position tolerance, km.
    pub radius_km: f64,
    /// Relative-velocity tolerance, km/s.
    pub speed_km_s: f64,
}

impl Default for Envelope {
    /// A grapple of 10 m and 0.5 m/s.
    fn default() -> Self {
        Self {
            radius_km: 0.01,
            speed_km_s: 0.5e-3,
        }
    }
}

/// Where a correction burn aims.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aim {
    /// At the planned catch point, at the planned time.
    #[default]
    Plan,
    /// At where the tracked catcher will be at the planned catch time: its estimated state
    /// then, flown through the velocity changes planned at it before the catch.
    Station,
}

/// Correction burns: at each fraction of every flight (and each time before its catch)
/// the payload re-aims from the state it estimates it has then (a Lambert arc, or a shot
/// under the force models).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    /// Fractions of the flight, in (0, 1), ascending.
    pub at: Vec<f64>,
    /// Burns this long before the catch, s, descending (the earliest first).
    #[serde(default)]
    pub before_s: Vec<f64>,
    /// Where the burns aim.
    #[serde(default)]
    pub aim: Aim,
    /// The fixed 1-sigma execution error of each burn, per axis, km/s.
    pub error_km_s: f64,
    /// The 1-sigma magnitude error, a ratio of the burn's size (along the burn).
    #[serde(default)]
    pub magnitude: f64,
    /// The 1-sigma pointing error, rad (across the burn, in both directions).
    #[serde(default)]
    pub pointing_rad: f64,
    /// Each flight's own shares, by throw in time order (what `optimize corrections`
    /// chose): in place of `at` and `before` where given.
    #[serde(default)]
    pub per_throw: Option<Vec<Vec<f64>>>,
}

impl Correction {
    /// Burns at the fractions `at` of each flight, aimed at the plan, with a fixed error
    /// of `error_km_s` per axis.
    pub fn at(at: Vec<f64>, error_km_s: f64) -> Self {
        Self {
            at,
            before_s: Vec::new(),
            aim: Aim::Plan,
            error_km_s,
            magnitude: 0.0,
            pointing_rad: 0.0,
            per_throw: None,
        }
    }

    /// The burns' times of throw `j`'s flight from `throw_s` to `catch_s`, in order: the
    /// shares a search chose for it, else its operation's own (`own`), else the block's;
    /// an error names a burn placed outside the flight.
    pub fn times_of(
        &self,
        j: usize,
        own: Option<&[f64]>,
        throw_s: f64,
        catch_s: f64,
    ) -> Result<Vec<f64>, String> {
        let chosen = self.per_throw.as_ref().and_then(|p| p.get(j));
        match chosen.map(Vec::as_slice).or(own) {
            Some(at) => Ok(at
                .iter()
                .map(|f| throw_s + f * (catch_s - throw_s))
                .collect()),
            None => self.times(throw_s, catch_s),
        }
    }

    /// The burns' times of a flight from `throw_s` to `catch_s`, in order; an error names
    /// a burn placed outside the flight.
    pub fn times(&self, throw_s: f64, catch_s: f64) -> Result<Vec<f64>, String> {
        let tof_s = catch_s - throw_s;
        let mut times: Vec<f64> = self.at.iter().map(|f| throw_s + f * tof_s).collect();
        for &b in &self.before_s {
            if !(b < tof_s) {
                return Err(format!(
                    "a correction {b} s before the catch is before the throw: this flight lasts {tof_s:.1} s"
                ));
            }
            times.push(catch_s - b);
        }
        times.sort_by(f64::total_cmp);
        Ok(times)
    }

    /// The covariance of a burn's execution error, given the second moment `c` (E[dv
    /// dv^T], km^2/s^2) of the burn it executes: the fixed error per axis, the magnitude
    /// error along the burn and the pointing error across it (Gates's model), each
    /// independent of the burn's direction given its size.
    pub fn error_covariance(&self, c: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
        let eye = nalgebra::Matrix3::identity();
        eye * self.error_km_s.powi(2)
            + c * self.magnitude.powi(2)
            + (eye * c.trace() - c) * self.pointing_rad.powi(2)
    }

    /// One burn's execution error, for the burn `dv` (km/s) and three unit Gaussians for
    /// the fixed error, one along the burn and two across it.
    pub fn execution_error(
        &self,
        dv: &crate::astro::Vec3,
        fixed: [f64; 3],
        own: [f64; 3],
    ) -> crate::astro::Vec3 {
        let mut e = crate::astro::Vec3::from(fixed) * self.error_km_s;
        let size = dv.norm();
        if size > 0.0 {
            let u = dv / size;
            let helper = if u.x.abs() < 0.9 {
                crate::astro::Vec3::x()
            } else {
                crate::astro::Vec3::y()
            };
            let p1 = u.cross(&helper).normalize();
            let p2 = u.cross(&p1);
            e += u * (self.magnitude * size * own[0])
                + (p1 * own[1] + p2 * own[2]) * (self.pointing_rad * size);
        }
        e
    }
}

/// What a body knows of its own state: the true state plus an error, 1-sigma per axis of
/// its own R, S, W frame, drawn afresh at each correction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Navigation {
    /// Position knowledge, km.
    pub position_km: f64,
    /// Velocity knowledge, km/s.
    pub velocity_km_s: f64,
}

impl Navigation {
    /// Whether it knows its state exactly.
    pub fn is_exact(&self) -> bool {
        self.position_km == 0.0 && self.velocity_km_s == 0.0
    }
}

/// What a mission's `dispersion` asks for.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DispersionSpec {
    /// The errors of every throw.
    pub errors: ThrowErrors,
    /// Stations whose launcher has errors of its own (station index, errors).
    #[serde(default)]
    pub station_errors: Vec<(usize, ThrowErrors)>,
    /// The network's catch envelope.
    pub envelope: Envelope,
    /// Stations with a catch mechanism of their own (station index, envelope).
    #[serde(default)]
    pub station_envelopes: Vec<(usize, Envelope)>,
    /// Correction burns, if any.
    #[serde(default)]
    pub correction: Option<Correction>,
    /// `limit pickup`: the smallest acceptable pickup probability of the mission.
    #[serde(default)]
    pub pickup_limit: Option<f64>,
    /// What every body knows of its state (None: exactly).
    #[serde(default)]
    pub navigation: Option<Navigation>,
    /// Stations with navigation of their own (station index, knowledge).
    #[serde(default)]
    pub station_navigation: Vec<(usize, Navigation)>,
    /// Payloads with navigation of their own (payload index, knowledge).
    #[serde(default)]
    pub payload_navigation: Vec<(usize, Navigation)>,
}

impl DispersionSpec {
    /// The errors of throws from `station`.
    pub fn errors_of(&self, station: usize) -> ThrowErrors {
        self.station_errors
            .iter()
            .find(|(s, _)| *s == station)
            .map_or(self.errors, |(_, e)| *e)
    }

    /// What `station` knows of its state.
    pub fn navigation_of_station(&self, station: usize) -> Navigation {
        own_or(&self.station_navigation, station, self.navigation)
    }

    /// What `payload` knows of its state.
    pub fn navigation_of_payload(&self, payload: usize) -> Navigation {
        own_or(&self.payload_navigation, payload, self.navigation)
    }

    /// Whether any body's knowledge has errors.
    pub fn has_navigation(&self) -> bool {
        self.navigation
            .iter()
            .chain(self.station_navigation.iter().map(|(_, n)| n))
            .chain(self.payload_navigation.iter().map(|(_, n)| n))
            .any(|n| !n.is_exact())
    }

    /// The catch envelope of `station`.
    pub fn envelope_of(&self, station: usize) -> Envelope {
        self.station_envelopes
            .iter()
            .find(|(s, _)| *s == station)
            .map_or(self.envelope, |(_, e)| *e)
    }
}

/// A body's own navigation, or the mission's (exact without one).
fn own_or(own: &[(usize, Navigation)], index: usize, all: Option<Navigation>) -> Navigation {
    own.iter()
        .find(|(i, _)| *i == index)
        .map(|(_, n)| *n)
        .or(all)
        .unwrap_or(Navigation {
            position_km: 0.0,
            velocity_km_s: 0.0,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::astro::Vec3;
    use nalgebra::Matrix3;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;

    #[test]
    fn an_execution_error_s_covariance_is_its_sampled_one() {
        // Burns drawn from a Gaussian of mean m and covariance C, each executed with
        // Gates's errors: the errors' sampled covariance against the closed form from the
        // burns' second moment m m^T + C.
        let c = Correction {
            magnitude: 0.05,
            pointing_rad: 0.02,
            error_km_s: 1e-7,
            ..Correction::at(vec![0.5], 0.0)
        };
        let mean = Vec3::new(2e-6, -1e-6, 0.5e-6);
        let l = Matrix3::new(3e-6, 0.0, 0.0, 1e-6, 2e-6, 0.0, -0.5e-6, 0.3e-6, 1e-6);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut z = || -> [f64; 3] { std::array::from_fn(|_| rng.sample(StandardNormal)) };
        let n = 400_000;
        let mut sampled = Matrix3::zeros();
        for _ in 0..n {
            let burn = mean + l * Vec3::from(z());
            let e = c.execution_error(&burn, z(), z());
            sampled += e * e.transpose();
        }
        sampled /= n as f64;
        let expected = c.error_covariance(&(mean * mean.transpose() + l * l.transpose()));
        let scale = expected.trace();
        assert!(
            (sampled - expected).abs().max() <= 0.01 * scale,
            "sampled {sampled} vs closed form {expected}"
        );
    }
}
