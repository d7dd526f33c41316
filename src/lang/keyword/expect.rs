//! The words of `expect`: what it measures, and the costs, orbit elements and event
//! values it names.

use super::{Keyword, keyword};

/// What an `expect` measures: its first word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// `cost energy | eccentricity | apsis`
    Cost,
    /// `miss`
    Miss,
    /// `closing`
    Closing,
    /// `vrel`
    Vrel,
    /// `mission_time`
    MissionTime,
    /// `delivered`
    Delivered,
    /// `propellant`
    Propellant,
    /// `drift`
    Drift,
    /// `station NAME ELEMENT`
    Station,
    /// `event PAYLOAD N WHAT`
    Event,
    /// `pickup [open_loop | worst]`
    Pickup,
    /// `correction`
    Correction,
    /// `payload NAME ELEMENT`
    Payload,
    /// `restore NAME`
    Restore,
}

keyword!(Measure, "quantity",
    Measure::Cost => "cost", "cost energy | eccentricity | apsis: a cost of the mission (thesis 6.4)";
    Measure::Miss => "miss", "the largest distance between a payload and its catcher at arrival (a length)";
    Measure::Closing => "closing", "the largest closing speed of a catch at a tether's tip, between the payload and the tip (a speed)";
    Measure::Vrel => "vrel", "the fastest throw or catch relative to its station (a speed)";
    Measure::MissionTime => "mission_time", "the time of the mission's last event (a time)";
    Measure::Delivered => "delivered", "the payloads that reached their last station (a count)";
    Measure::Propellant => "propellant", "the network's propellant: maintenance burns and the final restore (a mass)";
    Measure::Drift => "drift", "the largest miss of the two-body plan (or `set drift_plan`'s) flown under the mission's model, or under J2 for a two-body one (a length)";
    Measure::Station => "station", "station NAME a | e | rp | ra | xi [initial]: a station's element after the mission (or at t = 0)";
    Measure::Event => "event", "event PAYLOAD N time | vrel | tof | a | arrival | catch_vrel | catch_a: the payload's N-th operation (its N-th `eject`, from 1)";
    Measure::Payload => "payload", "payload NAME a | e | rp | ra | xi: a payload's osculating element at the mission's end (free after a toss, or its station's)";
    Measure::Restore => "restore", "restore NAME: the delta-v that returns station NAME to its design orbit (a speed)";
    Measure::Pickup => "pickup", "pickup [open_loop | worst]: the mission's probability of every catch, with its corrections (a share, with `dispersion`); `worst`: the least likely catch's";
    Measure::Correction => "correction", "the largest mean correction delta-v of a flight, its burns together (a speed, with `correct`)";
);

/// A cost an `expect` can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostKind {
    /// The energy cost, km^2/s^2.
    Energy,
    /// The eccentricity cost.
    Eccentricity,
    /// The apsis cost, km.
    Apsis,
}

keyword!(CostKind, "cost",
    CostKind::Energy => "energy", "sqrt(sum dxi^2), the network's energy change (km^2/s^2)";
    CostKind::Eccentricity => "eccentricity", "sqrt(sum de^2) (a plain number)";
    CostKind::Apsis => "apsis", "sqrt(sum drp^2 + dra^2) (a length)";
);

/// An element of a station's orbit an `expect` can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrbitValue {
    /// Semi-major axis.
    A,
    /// Eccentricity.
    E,
    /// Periapsis radius.
    Rp,
    /// Apoapsis radius.
    Ra,
    /// Specific energy.
    Xi,
}

keyword!(OrbitValue, "orbit element",
    OrbitValue::A => "a", "the semi-major axis (a length)";
    OrbitValue::E => "e", "the eccentricity (a plain number)";
    OrbitValue::Rp => "rp", "the periapsis radius (a length)";
    OrbitValue::Ra => "ra", "the apoapsis radius (a length)";
    OrbitValue::Xi => "xi", "the specific energy -mu / (2 a) (km^2/s^2)";
);

/// What of an operation (a throw and its catch) an `expect` can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventValue {
    /// When it is thrown.
    Time,
    /// The throw's v_rel.
    Vrel,
    /// Its time of flight.
    Tof,
    /// The throwing station's semi-major axis after the throw.
    A,
    /// When it is caught.
    Arrival,
    /// The catch's v_rel.
    CatchVrel,
    /// The catching station's semi-major axis after the catch.
    CatchA,
    /// At a tip: the centre of mass to tip before.
    Arm,
    /// At a tip: the arm after.
    ArmAfter,
    /// At a tip: the tip's speed before.
    TipSpeed,
    /// At a tip: the tip's speed after.
    TipSpeedAfter,
    /// At a tip: the tip's acceleration before.
    Accel,
    /// At a tip: the tip's acceleration after.
    AccelAfter,
    /// The station's periapsis radius after the event.
    Rp,
    /// The station's apoapsis radius after the event.
    Ra,
}

keyword!(EventValue, "event value",
    EventValue::Time => "time", "when the payload is thrown (a time)";
    EventValue::Vrel => "vrel", "the throw's speed relative to the throwing station (a speed)";
    EventValue::Tof => "tof", "the time of flight from the throw to the catch (a time)";
    EventValue::A => "a", "the throwing station's semi-major axis after the throw (a length)";
    EventValue::Arrival => "arrival", "when the payload is caught (a time)";
    EventValue::CatchVrel => "catch_vrel", "the catch's speed relative to the catching station (a speed)";
    EventValue::CatchA => "catch_a", "the catching station's semi-major axis after the catch (a length)";
    EventValue::Arm => "arm", "at a tether's tip: its centre of mass to tip just before (a length)";
    EventValue::ArmAfter => "arm_after", "at a tether's tip: its centre of mass to tip just after (a length)";
    EventValue::TipSpeed => "tip_speed", "at a tether's tip: the tip's speed about the centre of mass just before (a speed)";
    EventValue::TipSpeedAfter => "tip_speed_after", "at a tether's tip: the tip's speed just after (a speed)";
    EventValue::Accel => "accel", "at a tether's tip: the tip's acceleration just before (in g)";
    EventValue::AccelAfter => "accel_after", "at a tether's tip: the tip's acceleration just after (in g)";
    EventValue::Rp => "rp", "the station's periapsis radius after the operation's event (its catch, for a tip's catch; its throw otherwise) (a length)";
    EventValue::Ra => "ra", "the station's apoapsis radius after it (a length)";
);
