//! What a tether is in a scenario: its make, spin and limits, and a catch or toss at its
//! tip (what, when, at which phase).

use super::uncertainty::Envelope;
use crate::astro::tether::{Material, TetherMake};
use serde::{Deserialize, Serialize};

/// How fast a tether spins before its first event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spin {
    /// A rate, rad/s.
    RateRadS(f64),
    /// The rate that gives the tip this speed about the centre of mass, km/s.
    TipSpeedKmS(f64),
    /// `spin: auto`: the rate relay solves with the tether's hops, so that every throw
    /// and catch aimed at its tip closes (first guessed by `hop::auto_spins`: the tip
    /// speed of the Hohmann v_rel of its first hop, at the tip's radius).
    Auto,
    /// `spin: auto` as guessed or solved: this rate, rad/s.
    AutoRadS(f64),
}

/// A station's rotating tether: its make, spin and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TetherSpec {
    /// Length, mass, centroid and grapple.
    pub make: TetherMake,
    /// Its spin before any event.
    pub spin: Spin,
    /// Whether it spins with the orbit (`sense: prograde`, the default) or against it.
    pub prograde: bool,
    /// The largest tip acceleration allowed, in standard gravities (None: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g_limit_g: Option<f64>,
    /// What it is made of (None: `set material`, if any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Material>,
    /// The grapple's catch envelope: the miss and closing speed it captures within.
    pub catch: Envelope,
    /// The power of the motor that restores its spin and rephases it, W (None: not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_power_w: Option<f64>,
}

/// A catch or a toss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TipKind {
    /// `catch P with T`: a free payload caught at the tip.
    Catch,
    /// `eject P from T at ...`: the payload released from the tip, with no target.
    Toss,
}

/// When a tip event happens.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TipTime {
    /// The tether's n-th (osculating) perigee passage after the payload's previous event
    /// (or after the tether's own last one, if later), n from 1.
    Perigee(u32),
    /// At this time, s after the mission's start.
    At(f64),
}

/// Where the arm points at a tip event, from the centre of mass's local vertical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The tip straight up.
    Top,
    /// The tip straight down.
    Bottom,
    /// An angle from the top, turned in the spin's sense, rad.
    AngleRad(f64),
}

impl Spin {
    /// Whether relay chooses the rate (`spin: auto`).
    pub fn is_auto(self) -> bool {
        matches!(self, Spin::Auto | Spin::AutoRadS(_))
    }
}

impl Phase {
    /// The angle from the top in the spin's sense, rad.
    pub fn angle_rad(self) -> f64 {
        match self {
            Phase::Top => 0.0,
            Phase::Bottom => std::f64::consts::PI,
            Phase::AngleRad(a) => a,
        }
    }
}

/// A catch or toss at a tether's tip: what, when and at which phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipOp {
    /// Catch or toss.
    pub kind: TipKind,
    /// When, as written.
    pub when: TipTime,
    /// The arm's phase.
    pub phase: Phase,
    /// The time it is solved at, s (None until the passages are found).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
}

/// A throw aimed from or to a tether's tip (`eject P to T2 ...` with a tether at either
/// end): the arm's phases at its ends, as solved, and which of its times relay solves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hop {
    /// The thrower's arm at the release, from the top in its spin's sense, rad (None: an
    /// ideal station throws, at any v_rel).
    pub release_rad: Option<f64>,
    /// The catcher's arm at the catch, rad (None: an ideal station catches).
    pub catch_rad: Option<f64>,
    /// Whether relay solves the wait (none was written, or `hohmann`).
    pub free_wait: bool,
    /// Whether relay solves the time of flight.
    pub free_tof: bool,
}
