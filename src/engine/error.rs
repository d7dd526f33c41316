//! Typed errors of the engine, naming the payloads, stations and events involved.

use crate::astro::AstroError;

/// Everything that can make a mission fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The work was interrupted (Ctrl-C in the REPL).
    #[error("interrupted")]
    Interrupted,
    /// A station or payload that drag brought down to the surface.
    #[error("{kind} {name} fell to the Earth's surface at t = {} s (drag brought it down){}", crate::astro::ms(*.time_s), .epoch.as_ref().map_or(String::new(), |e| format!(", {e}")))]
    Fell {
        /// `station` or `payload`.
        kind: &'static str,
        /// Its name.
        name: String,
        /// Its index among the stations or the payloads.
        index: usize,
        /// When it reached the surface, s.
        time_s: f64,
        /// That time as an epoch, when the mission has one.
        epoch: Option<String>,
    },
    /// A payload's waits and flights that end after relay's limit of a mission's length.
    #[error(
        "payload {payload}, operation {op}: its waits and flights so far end at t = {time_s:.6e} s, more than relay's limit of 1e10 s (317 years) after the mission's start"
    )]
    MissionTooLong {
        /// Payload name.
        payload: String,
        /// Payload index.
        index: Option<usize>,
        /// Operation, from 1.
        op: usize,
        /// When its catch would be, s.
        time_s: f64,
    },
    /// Solver settings that cannot work.
    #[error("invalid setting: {0}")]
    Settings(String),
    /// A station whose orbit cannot be built.
    #[error("station {station}: {source}")]
    Station {
        /// Station name.
        station: String,
        /// Why.
        source: AstroError,
    },
    /// A payload, station or operation refers to an index that does not exist.
    #[error("{0}")]
    BadReference(String),
    /// A plan that ejects a payload from a station it is not on.
    #[error("payload {payload}, operation {op}: ejected from {stated} but it is on {actual}")]
    NotOnStation {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// The station the plan names.
        stated: String,
        /// The station the payload is on at that point.
        actual: String,
    },
    /// A transfer whose target is the station it leaves.
    #[error("payload {payload}, operation {op}: target {station} is the station it leaves")]
    TargetIsOrigin {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// The station.
        station: String,
    },
    /// A time of flight that is not positive.
    #[error("payload {payload}, operation {op}: time of flight must be positive, got {} s", crate::astro::ms(*.tof_s))]
    NonPositiveTof {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// The value, s.
        tof_s: f64,
    },
    /// A wait that is negative.
    #[error("payload {payload}, operation {op}: wait must not be negative, got {} s", crate::astro::ms(*.wait_s))]
    NegativeWait {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// The value, s.
        wait_s: f64,
    },
    /// The Hohmann estimator could not produce a wait or tof.
    #[error("payload {payload}, operation {op}: cannot estimate: {source}")]
    Estimate {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// Why.
        source: AstroError,
    },
    /// An ejection `at` an absolute time that comes before the payload arrives.
    #[error("payload {payload}, operation {op}: the ejection time t = {} s comes before the payload arrives at its station (t = {} s)", crate::astro::ms(*.at_s), crate::astro::ms(*.arrival_s))]
    AtPassed {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario.
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// The ejection time, s.
        at_s: f64,
        /// When the payload arrives, s.
        arrival_s: f64,
    },
    /// A Lambert solve or propagation failed during the mission.
    #[error("payload {payload}, operation {op} at t = {} s: {source}", crate::astro::ms(*.time_s))]
    Transfer {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario (None for a payload traffic is generating).
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// Time of the event, s.
        time_s: f64,
        /// Why.
        source: AstroError,
    },
    /// A catch or toss at a tether's tip that its tether cannot make.
    #[error("payload {payload}, operation {op} at t = {} s: {message}", crate::astro::ms(*.time_s))]
    Tip {
        /// Payload name.
        payload: String,
        /// Payload index in the scenario.
        index: Option<usize>,
        /// Operation number, from 1.
        op: usize,
        /// Time of the event, s.
        time_s: f64,
        /// What is wrong, with the numbers.
        message: String,
        /// What to change.
        help: String,
    },
    /// A cyclic component did not converge within the iteration limit.
    #[error(
        "coupled events did not converge in {iterations} iterations (residual {residual_km:.3e} km > tolerance {tolerance_km:.3e} km): {}",
        events.join(", ")
    )]
    NoConvergence {
        /// Descriptions of the events in the component.
        events: Vec<String>,
        /// Passes made.
        iterations: u32,
        /// Largest change of a target position in the last pass, km.
        residual_km: f64,
        /// The tolerance, km.
        tolerance_km: f64,
    },
    /// A campaign cycle failed after earlier ones were solved: what those did, and why.
    #[error("{source} ({} solved: {delivered} payloads delivered, {:.1} m/s of restores, an energy cost of {energy_cost_km2_s2:.5e} km^2/s^2 at the end of cycle {completed}){}", if *.completed == 1 { "cycle 1 was".to_string() } else { format!("cycles 1 to {completed} were") }, restore_dv_km_s * 1e3, burned_text(burned_down))]
    AfterCycles {
        /// The cycles solved.
        completed: usize,
        /// The payloads they delivered.
        delivered: usize,
        /// The energy cost at the end of the last of them, km^2/s^2.
        energy_cost_km2_s2: f64,
        /// Their restores' delta-v, km/s.
        restore_dv_km_s: f64,
        /// Stations that had burned more than half their mass: name, kg burned, mass kg.
        burned_down: Vec<(String, f64, f64)>,
        /// Why the next failed.
        source: Box<EngineError>,
    },
    /// A cycle of a campaign failed.
    #[error("campaign cycle {cycle} (from t = {} s): {source}", crate::astro::ms(*.start_s))]
    Cycle {
        /// The cycle, from 1.
        cycle: usize,
        /// When it starts, s.
        start_s: f64,
        /// Why.
        source: Box<EngineError>,
    },
    /// A station's restore needs more propellant than its tank has left.
    #[error(
        "campaign cycle {cycle}: station {station} runs dry: its restore needs {needed_kg:.3} kg of propellant and {left_kg:.3} kg of its {tank_kg} kg are left"
    )]
    RunsDry {
        /// The cycle, from 1.
        cycle: usize,
        /// Station name.
        station: String,
        /// Propellant the restore needs, kg.
        needed_kg: f64,
        /// Propellant left, kg.
        left_kg: f64,
        /// The tank, kg.
        tank_kg: f64,
    },
    /// A finite-burn restore whose shooting could not bring the station within its aim.
    #[error(
        "campaign cycle {cycle}: the finite restore of station {station} ends {deviation_km:.3} km from its reference orbit, more than the aim of {aim_km:.3} km: its thrust arcs could not be shot onto the design orbit"
    )]
    RestoreMissed {
        /// The cycle, from 1.
        cycle: usize,
        /// Station name.
        station: String,
        /// The best deviation reached (a, rp or ra), km.
        deviation_km: f64,
        /// The aim, km.
        aim_km: f64,
    },
    /// A restore whose burns take longer to thrust than its quiet window lasts.
    #[error(
        "campaign cycle {cycle}: a restore of station {station} needs {} s of thrusting, longer than its quiet window of {} s (the cycle after its last event): its thruster cannot make it",
        crate::astro::ms(*.burn_s), crate::astro::ms(*.window_s)
    )]
    BurnTooLong {
        /// The cycle, from 1.
        cycle: usize,
        /// Station name.
        station: String,
        /// Thrusting time of the restore's burns, s.
        burn_s: f64,
        /// The quiet window they must fit in, s.
        window_s: f64,
    },
    /// A finite restore burn that would be split over more passages than a restore may fly.
    #[error(
        "campaign cycle {cycle}: a finite restore burn of station {station} needs {} s of thrusting, over {passages} passages of its apse, more than relay's limit of {limit}: its thruster is too weak for a finite restore",
        crate::astro::ms(*.burn_s)
    )]
    TooManyArcs {
        /// The cycle, from 1.
        cycle: usize,
        /// Station name.
        station: String,
        /// The passages the burn needs.
        passages: usize,
        /// The limit.
        limit: usize,
        /// Thrusting time, s.
        burn_s: f64,
    },
    /// A cycle's traffic lasts longer than the period of the cycles.
    #[error(
        "campaign cycle {cycle}: its traffic takes {} s, longer than the period of {} s, so the next cycle would start before it ends",
        crate::astro::ms(*.traffic_s), crate::astro::ms(*.every_s)
    )]
    CycleOverlap {
        /// The cycle, from 1.
        cycle: usize,
        /// How long its traffic takes, s.
        traffic_s: f64,
        /// The period, s.
        every_s: f64,
    },
    /// A traffic's v_rel with which a tangential throw cannot reach the next station.
    #[error(
        "payload {payload}, hop {op} ({from} -> {to}): a throw at v_rel = {vrel_km_s} km/s cannot reach {to}; it needs at least {min_km_s:.4} km/s (the Hohmann delta-v){}",
        if max_km_s.is_finite() { format!(" and less than {max_km_s:.4} km/s (the orbital speed)") } else { String::new() }
    )]
    TrafficVrel {
        /// Payload name.
        payload: String,
        /// Hop, from 1.
        op: usize,
        /// Station thrown from.
        from: String,
        /// Station aimed at.
        to: String,
        /// The v_rel asked for, km/s.
        vrel_km_s: f64,
        /// The least v_rel that reaches, km/s.
        min_km_s: f64,
        /// The v_rel a lowering throw must stay under, km/s (infinite when raising).
        max_km_s: f64,
    },
    /// A prescribed v_rel that no tof of the range gives.
    #[error(
        "payload {payload}, operation {op}: no transfer gives v_rel = {vrel_km_s} km/s; over tofs of {} to {} s its v_rel ranges from {min_km_s:.4} to {max_km_s:.4} km/s",
        crate::astro::ms(*.tof_lo_s), crate::astro::ms(*.tof_hi_s)
    )]
    VrelUnreachable {
        /// Payload name.
        payload: String,
        /// Payload index.
        index: Option<usize>,
        /// Operation, from 1.
        op: usize,
        /// The v_rel asked for, km/s.
        vrel_km_s: f64,
        /// The smallest v_rel reachable, km/s.
        min_km_s: f64,
        /// The largest, km/s.
        max_km_s: f64,
        /// The tofs searched, s.
        tof_lo_s: f64,
        /// The tofs searched, s.
        tof_hi_s: f64,
    },
}

/// `; station S1 had burned ...`: why a campaign's later cycle may fail.
fn burned_text(burned: &[(String, f64, f64)]) -> String {
    if burned.is_empty() {
        return String::new();
    }
    let each: Vec<String> = burned
        .iter()
        .map(|(name, kg, mass)| format!("{name} {kg:.1} of {mass} kg"))
        .collect();
    format!(
        "; {} had burned more than half {} mass restoring {} orbit ({}): so light a station is thrown about by its own throws and catches, which is likely why this cycle failed",
        if burned.len() == 1 {
            "a station"
        } else {
            "stations"
        },
        if burned.len() == 1 { "its" } else { "their" },
        if burned.len() == 1 { "its" } else { "their" },
        each.join(", ")
    )
}

impl EngineError {
    /// What failed, past the report of a campaign's cycles solved before it.
    pub fn cause(&self) -> &EngineError {
        match self {
            EngineError::AfterCycles { source, .. } => source,
            e => e,
        }
    }
}
