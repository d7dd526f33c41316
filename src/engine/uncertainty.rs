//! What a mission's dispersion assumes: the throws' errors, the catch envelopes, the
//! correction burns and the pickup limit (plain data, known to the scenario).

use serde::{Deserialize, Serialize};

/// The 1-sigma errors of a throw (independent and Gaussian).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrowErrors {
    /// The payload's velocity error just after the throw, per axis of the throwing
    /// station's R, S, W frame, km/s.
    pub velocity_km_s: [f64; 3],
    /// The release-timing error, s: the throw happens that much later, from the station's
    /// state then, with the planned velocity relative to the station.
    pub release_s: f64,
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

/// Correction burns: at each fraction of every flight the payload re-aims at its planned
/// catch point (a Lambert arc, or a shot under J2, from the state it has then).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    /// Fractions of the flight, in (0, 1), ascending.
    pub at: Vec<f64>,
    /// The 1-sigma execution error of each burn, per axis, km/s.
    pub error_km_s: f64,
}

/// What a mission's `dispersion` asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
}

impl DispersionSpec {
    /// The errors of throws from `station`.
    pub fn errors_of(&self, station: usize) -> ThrowErrors {
        self.station_errors
            .iter()
            .find(|(s, _)| *s == station)
            .map_or(self.errors, |(_, e)| *e)
    }

    /// The catch envelope of `station`.
    pub fn envelope_of(&self, station: usize) -> Envelope {
        self.station_envelopes
            .iter()
            .find(|(s, _)| *s == station)
            .map_or(self.envelope, |(_, e)| *e)
    }
}
