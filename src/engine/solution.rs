//! What a solved mission holds: every event, every station's start and end, the costs
//! of thesis 6.4 and the convergence record.

use super::plan::Event;
use crate::astro::gravity::Gravity;
use crate::astro::manoeuvre::Apse;
use crate::astro::thrust::{ThrustLaw, fly};
use crate::astro::{AstroError, Elements, State, Vec3, state_to_shape};
use serde::{Deserialize, Serialize};

/// Shape and energy of an orbit, as the station reports list them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrbitSummary {
    /// Semi-major axis, km.
    pub a_km: f64,
    /// Eccentricity.
    pub e: f64,
    /// Specific energy -mu / (2 a), km^2/s^2.
    pub xi_km2_s2: f64,
    /// Periapsis radius, km.
    pub rp_km: f64,
    /// Apoapsis radius, km.
    pub ra_km: f64,
}

impl OrbitSummary {
    /// The summary of classical elements.
    pub fn of(el: &Elements, mu_km3_s2: f64) -> Self {
        Self {
            a_km: el.a_km,
            e: el.e,
            xi_km2_s2: el.xi_km2_s2(mu_km3_s2),
            rp_km: el.rp_km(),
            ra_km: el.ra_km(),
        }
    }

    /// The summary of the osculating orbit through `state` (two-body energy; the
    /// elements' own numbers, without their angles).
    pub fn of_state(state: &State, mu_km3_s2: f64) -> Result<Self, AstroError> {
        Ok(Self::of(&state_to_shape(state, mu_km3_s2)?, mu_km3_s2))
    }

    /// The osculating summary of `state` with `grav`'s conserved energy (its two-body
    /// one, or the model's with its potential's terms).
    pub fn osculating(state: &State, grav: &Gravity) -> Result<Self, AstroError> {
        let mut o = Self::of_state(state, grav.mu_km3_s2())?;
        o.xi_km2_s2 = grav.energy_km2_s2(state);
        Ok(o)
    }
}

/// One solved event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    /// The event as planned: kind, time, payload, operation, stations, masses.
    #[serde(flatten)]
    pub event: Event,
    /// Station state just before.
    pub station_before: State,
    /// Station state just after.
    pub station_after: State,
    /// Payload velocity just before, km/s.
    pub payload_v_before_km_s: Vec3,
    /// Payload velocity just after, km/s.
    pub payload_v_after_km_s: Vec3,
    /// Payload mass, kg.
    pub payload_mass_kg: f64,
    /// Station osculating elements before.
    pub before: OrbitSummary,
    /// Station osculating elements after.
    pub after: OrbitSummary,
    /// Relative speed of the throw or catch, km/s.
    pub v_rel_km_s: f64,
    /// Velocity change of the payload (ejections), km/s.
    pub delta_v_km_s: Option<f64>,
    /// Distance between the payload's propagated arc and the station (attachments), km.
    pub miss_km: Option<f64>,
    /// Closest approach to the centre on the arc that starts here (ejections), km.
    pub arc_min_radius_km: Option<f64>,
    /// Transfer angle of the arc that starts here (ejections), rad.
    pub transfer_angle_rad: Option<f64>,
    /// At a tether's tip: the arm, its loads and the payload at the tip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tether: Option<TipRecord>,
}

/// A catch or toss at a tether's tip: the arm just before (`minus`) and after (`plus`),
/// its loads, and the payload's state at the tip (just after a toss, just before a catch).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipRecord {
    /// Centre of mass to tip before, km.
    pub arm_minus_km: f64,
    /// Centre of mass to tip after, km.
    pub arm_plus_km: f64,
    /// The tip's speed about the centre of mass before, km/s.
    pub tip_speed_minus_km_s: f64,
    /// The tip's speed after, km/s.
    pub tip_speed_plus_km_s: f64,
    /// The tip's acceleration before, g.
    pub accel_minus_g: f64,
    /// The tip's acceleration after, g.
    pub accel_plus_g: f64,
    /// The spin before, rad/s.
    pub spin_minus_rad_s: f64,
    /// The spin after, rad/s.
    pub spin_rad_s: f64,
    /// The arm's phase from the local vertical, in the spin's sense, deg (0: the top).
    pub phase_deg: f64,
    /// The tension at the grapple, N: a catch's doubled (m_g + m) a_n, or the steady pull
    /// on what it holds before a toss.
    pub tension_n: f64,
    /// The payload's position at the tip, km.
    pub payload_r_km: Vec3,
    /// The payload's velocity at the tip, km/s.
    pub payload_v_km_s: Vec3,
    /// A catch's miss: the payload's distance from the tip, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub miss_m: Option<f64>,
    /// A catch's closing speed: the payload's speed relative to the tip, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closing_speed_m_s: Option<f64>,
    /// A catch's window: the half-width about the ideal instant in which the grapple's
    /// reach (the envelope's radius) holds the payload, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window_s: Option<f64>,
    /// The closing speed at the window's edges, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window_speed_m_s: Option<f64>,
    /// The phase change this event needs against the free spin since the tether's
    /// previous event, deg in (-180, 180] (None: its first event).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rephase_deg: Option<f64>,
    /// The rate change that would make that phase change over the interval, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rephase_rate_rad_s: Option<f64>,
    /// The arm's unit direction from the centre of mass to the tip at the event.
    pub arm_unit: Vec3,
    /// The unit spin axis.
    pub axis_unit: Vec3,
    /// The mass the tip holds after, kg.
    pub held_plus_kg: f64,
}

/// What names one throw and its catch: the rows of the analyses that report per throw
/// (drift, dispersion, Monte Carlo) share it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrowId {
    /// Payload index.
    pub payload: usize,
    /// Operation index, from 0.
    pub op: usize,
    /// The throwing station.
    pub from: usize,
    /// The catching station.
    pub to: usize,
    /// Throw time, s.
    pub time_s: f64,
    /// Time of flight, s.
    pub tof_s: f64,
}

impl ThrowId {
    /// The throw of the ejection `throw` caught at `catch`.
    pub fn of(throw: &EventRecord, catch: &EventRecord) -> Self {
        Self {
            payload: throw.event.payload,
            op: throw.event.op,
            from: throw.event.station,
            to: catch.event.station,
            time_s: throw.event.time_s,
            tof_s: catch.event.time_s - throw.event.time_s,
        }
    }
}

/// A station's start and end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StationReport {
    /// Elements at t = 0.
    pub initial: OrbitSummary,
    /// Elements just after its last event.
    pub final_: OrbitSummary,
    /// State at the mission time.
    pub final_state: State,
    /// The event-free trajectory's elements at the mission time, which the eccentricity
    /// and apsis costs compare with (two-body: the initial elements).
    pub reference: OrbitSummary,
    /// Whether the model conserves the energy (no drag, Moon or Sun): the energy cost then
    /// compares with the initial energy, otherwise with the reference's.
    #[serde(default = "conserved_default")]
    pub conserved: bool,
}

fn conserved_default() -> bool {
    true
}

impl StationReport {
    /// The change of specific orbital energy, km^2/s^2: this station's term of the energy
    /// cost.
    pub fn energy_change_km2_s2(&self) -> f64 {
        if self.conserved {
            self.final_.xi_km2_s2 - self.initial.xi_km2_s2
        } else {
            self.final_.xi_km2_s2 - self.reference.xi_km2_s2
        }
    }

    /// The change of eccentricity against the reference: its term of the eccentricity cost.
    pub fn eccentricity_change(&self) -> f64 {
        self.final_.e - self.reference.e
    }

    /// The changes of periapsis and apoapsis radius against the reference, km: its terms
    /// of the apsis cost.
    pub fn apsis_changes_km(&self) -> [f64; 2] {
        [
            self.final_.rp_km - self.reference.rp_km,
            self.final_.ra_km - self.reference.ra_km,
        ]
    }
}

/// The three network degradation costs of thesis 6.4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Costs {
    /// sqrt(sum (xi_f - xi_0)^2), km^2/s^2.
    pub energy_km2_s2: f64,
    /// sqrt(sum (e_f - e_0)^2).
    pub eccentricity: f64,
    /// sqrt(sum (rp_f - rp_0)^2 + (ra_f - ra_0)^2), km.
    pub apsis_km: f64,
}

/// How the coupled solve went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Convergence {
    /// Largest number of passes over any component (1 if acyclic).
    pub iterations: u32,
    /// Largest target-position change in each pass, km (empty if acyclic).
    pub residual_history_km: Vec<f64>,
    /// Final largest residual, km.
    pub max_residual_km: f64,
    /// Largest distance between a payload's propagated arc and its station at arrival, km.
    pub max_miss_km: f64,
    /// Number of components that needed iteration.
    pub cyclic_components: usize,
    /// Events in each cyclic component (indices into `Solution::events`).
    pub cycles: Vec<Vec<usize>>,
}

/// One segment of a body's trajectory between events, flown under the solution's gravity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Start time, s.
    pub t0_s: f64,
    /// End time, s.
    pub t1_s: f64,
    /// State at `t0_s`.
    pub start: State,
    /// The body's ballistic coefficient over the segment, m^2/kg (with what a station
    /// carries).
    #[serde(default)]
    pub ballistic_m2_kg: f64,
    /// The thrust it flies under, if it is a restore's thrust arc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust: Option<SegmentThrust>,
}

/// The thrust of a segment that is a thrust arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentThrust {
    /// The thrust law.
    pub law: ThrustLaw,
    /// The body's mass at the segment's start, kg.
    pub mass_kg: f64,
}

impl Segment {
    /// A coast from `start` at `t0_s` to `t1_s`.
    pub fn coast(t0_s: f64, t1_s: f64, start: State, ballistic_m2_kg: f64) -> Segment {
        Segment {
            t0_s,
            t1_s,
            start,
            ballistic_m2_kg,
            thrust: None,
        }
    }

    /// The body's state at `t_s` under `grav` (its own drag, and its thrust on a thrust
    /// arc, where `t_s` must be within the arc).
    pub fn state_at(&self, grav: &Gravity, t_s: f64) -> Result<State, crate::astro::AstroError> {
        let g = grav.with_ballistic(self.ballistic_m2_kg);
        match &self.thrust {
            None => g.propagate(&self.start, self.t0_s, t_s - self.t0_s),
            Some(th) => {
                let dt = (t_s - self.t0_s).clamp(0.0, self.t1_s - self.t0_s);
                Ok(fly(&g, &self.start, th.mass_kg, self.t0_s, dt, &th.law)?.state)
            }
        }
    }

    /// The states at the offsets `dts_s` from the segment's start, by one integration.
    pub fn sample(
        &self,
        grav: &Gravity,
        dts_s: &[f64],
    ) -> Result<Vec<State>, crate::astro::AstroError> {
        let g = grav.with_ballistic(self.ballistic_m2_kg);
        let dt = self.t1_s - self.t0_s;
        match &self.thrust {
            None => g.sample(&self.start, self.t0_s, dt, dts_s),
            Some(th) => Ok(crate::astro::thrust::sample(
                &g,
                &self.start,
                th.mass_kg,
                self.t0_s,
                dt,
                &th.law,
                dts_s,
            )?
            .into_iter()
            .map(|f| f.state)
            .collect()),
        }
    }
}

/// A solved mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Events in time order.
    pub events: Vec<EventRecord>,
    /// One report per station, in scenario order.
    pub stations: Vec<StationReport>,
    /// Network costs.
    pub costs: Costs,
    /// Time of the last event, s.
    pub mission_time_s: f64,
    /// Convergence record.
    pub convergence: Convergence,
    /// Each station's trajectory as segments between events, up to the mission time.
    pub station_segments: Vec<Vec<Segment>>,
    /// Each payload's free flights, one segment per operation.
    pub payload_arcs: Vec<Vec<Segment>>,
    /// Gravitational parameter used, km^3/s^2.
    pub mu_km3_s2: f64,
    /// The dynamics the mission was solved with (segments follow it).
    pub gravity: Gravity,
    /// Maintenance burns of a campaign, in time order.
    #[serde(default)]
    pub burns: Vec<Burn>,
    /// The thrust arcs of finite-burn restores, in time order.
    #[serde(default)]
    pub restore_arcs: Vec<RestoreArc>,
    /// A campaign's cycles (empty for a single mission).
    #[serde(default)]
    pub cycles: Vec<CycleSummary>,
}

impl Solution {
    /// The campaign cycle an event at `time_s` belongs to (None: not a campaign).
    pub fn cycle_of(&self, time_s: f64) -> Option<usize> {
        let k = self.cycles.iter().rposition(|c| c.start_s <= time_s)?;
        Some(self.cycles[k].cycle)
    }

    /// Largest relative speed over all events, km/s.
    pub fn max_v_rel_km_s(&self) -> f64 {
        self.events.iter().map(|e| e.v_rel_km_s).fold(0.0, f64::max)
    }

    /// State of station `s` at time `t_s` (0 <= t_s <= mission time).
    pub fn station_state_at(&self, s: usize, t_s: f64) -> Result<State, crate::astro::AstroError> {
        let segs = &self.station_segments[s];
        let seg = segs
            .iter()
            .rev()
            .find(|g| g.t0_s <= t_s)
            .unwrap_or(&segs[0]);
        seg.state_at(&self.gravity, t_s)
    }
}

/// One impulsive maintenance burn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Burn {
    /// Time, s.
    pub time_s: f64,
    /// Station index.
    pub station: usize,
    /// Cycle, from 0.
    pub cycle: usize,
    /// First or second burn of its transfer.
    pub second: bool,
    /// Which apse of the orbit before it the first burn is at.
    pub apse: Apse,
    /// Station state before.
    pub before: State,
    /// Station state after.
    pub after: State,
    /// Orbit before.
    pub orbit_before: OrbitSummary,
    /// Orbit after.
    pub orbit_after: OrbitSummary,
    /// Delta-v, km/s.
    pub dv_km_s: f64,
    /// Station mass, kg.
    pub mass_kg: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// Thrusting time, s.
    pub burn_time_s: f64,
    /// The electric energy an electrodynamic tether draws for it, kWh (zero for a
    /// propellant thruster).
    #[serde(default)]
    pub energy_kwh: f64,
}

/// One thrust arc of a finite-burn restore.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestoreArc {
    /// Station index.
    pub station: usize,
    /// Cycle, from 0.
    pub cycle: usize,
    /// 1 or 2: the burn of the apse-to-apse pair it is part of.
    pub burn: usize,
    /// Its passage of that burn's apse, from 1.
    pub passage: usize,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// The thrust law.
    pub law: ThrustLaw,
    /// The station's state at the start.
    pub start: State,
    /// Its state at the end.
    pub end: State,
    /// Its orbit at the start.
    pub orbit_before: OrbitSummary,
    /// Its orbit at the end.
    pub orbit_after: OrbitSummary,
    /// Its mass at the start, kg.
    pub mass_before_kg: f64,
    /// Its mass at the end, kg.
    pub mass_after_kg: f64,
    /// The velocity change the thrust gives, the integral of F / m, km/s.
    pub dv_km_s: f64,
    /// The electric energy an electrodynamic tether draws, kWh (zero for a propellant thruster).
    pub energy_kwh: f64,
    /// Whether it was cut where the next cycle's traffic began (the thrust pauses).
    pub paused: bool,
}

impl RestoreArc {
    /// Propellant, kg.
    pub fn propellant_kg(&self) -> f64 {
        self.mass_before_kg - self.mass_after_kg
    }

    /// Thrusting time, s.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// One cycle at a glance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleSummary {
    /// Cycle, from 0.
    pub cycle: usize,
    /// Start, s.
    pub start_s: f64,
    /// When its last payload arrived, s.
    pub traffic_end_s: f64,
    /// The network energy cost at the end of the cycle, km^2/s^2.
    pub energy_cost_km2_s2: f64,
    /// The largest station deviation before maintenance, km.
    pub max_deviation_km: f64,
    /// The largest deviation at the end of the cycle (after maintenance), km.
    pub end_deviation_km: f64,
    /// Delta-v of this cycle's maintenance burns, km/s.
    pub restore_dv_km_s: f64,
    /// Their propellant, kg.
    pub propellant_kg: f64,
    /// Payloads delivered in this cycle.
    pub delivered: usize,
    /// Stations whose restore was triggered but did not fit their quiet window.
    pub deferred: Vec<usize>,
    /// Stations restored in this cycle that still end it farther from their reference than
    /// the maintenance threshold (under J2), with that deviation, km.
    #[serde(default)]
    pub off_threshold: Vec<(usize, f64)>,
    /// Stations whose finite restore was still thrusting when the next cycle began (it
    /// pauses for the traffic and is planned again after it).
    #[serde(default)]
    pub paused: Vec<usize>,
    /// The thrusting time of this cycle's finite restores, s.
    #[serde(default)]
    pub thrust_s: f64,
}
