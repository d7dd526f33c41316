//! The coupled-mission engine: scenario, estimator and traffic generators, the event
//! graph, and the solver that turns a plan into a [`Solution`].

/// A tether's arm over the solved mission: centre of mass to tip at any time.
pub mod arm;
/// Throw dispersion.
pub mod dispersion;
/// Drift: what each throw of a lower-fidelity plan would miss in orbit, where the model set
/// acts.
pub mod drift;
/// Absolute time: the mission epoch, and mission seconds as calendar epochs (hifitime).
pub mod epoch;
/// Typed errors of the engine, naming the payloads, stations and events involved.
pub mod error;
/// The Hohmann estimator of thesis 4.2: each hop's wait and tof from the stations' phases.
pub mod estimate;
/// The one home of an exchange between a station and a payload: the station's recoil from a
/// throw and its merge with a catch, by conservation of linear momentum.
pub mod exchange;
/// Throws aimed tip to tip: which they are, their first phases and `spin: auto`'s guess.
pub mod hop;
/// Keeping a network on its design orbits: campaigns of cycles, the maintenance burns in their
/// quiet windows, what restoring a station costs, and finite restores by thrust.
pub mod maintenance;
/// The event graph: events of a resolved scenario in time order, what each depends on, and its
/// strongly connected components in topological order.
pub mod plan;
/// The plain-data description of a mission: network, payloads, operations, settings.
pub mod scenario;
/// What machine each station's throws and catches would need.
pub mod sizing;
/// What a solved mission holds: every event, every station's start and end, the costs of thesis
/// 6.4 and the convergence record.
pub mod solution;
/// The coupled solver: components of the event graph in topological order, acyclic ones in one
/// exact pass, cyclic ones iterated to the tolerance within themselves.
pub mod solve;
/// A solved mission's summaries: each station's report at the mission time and the costs of
/// thesis 6.4 over them.
pub mod summary;
/// What a tether is in a scenario: its make, spin and limits, and a catch or toss at its
/// tip.
pub mod tether;
/// Catches and tosses at tethers' tips in a mission: the perigee passages their times are
/// found at, the limits each is held to, and the analyses that refuse them.
pub mod tip;
/// The traffic generators of thesis chapter 6: a two-way traffic of payloads through a chain of
/// stations, every hop estimated (Hohmann, or thrown at a prescribed v_rel).
pub mod traffic;
/// What a mission's dispersion assumes: the throws' errors, the catch envelopes, the correction
/// burns and the pickup limit (plain data, known to the scenario).
pub mod uncertainty;
/// Throws by v_rel: the time of flight of every ejection with a prescribed v_rel, solved on the
/// mission it belongs to.
pub mod vrel;
/// The one walk over a mission's timeline.
pub mod walk;

pub use error::EngineError;
pub use estimate::estimate;
pub use plan::{Event, EventGraph, EventKind, build_graph};
pub use scenario::{ArcRule, Operation, PayloadSpec, Scenario, Settings, StationSpec, Timing};
pub use solution::{
    Convergence, Costs, EventRecord, OrbitSummary, Solution, StationReport, ThrowId,
};
pub use solve::{simulate, solve};
pub use traffic::{TrafficMode, TrafficSpec, generate_traffic};
