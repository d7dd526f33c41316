//! The coupled-mission engine: scenario, estimator and traffic generators, the event
//! graph, and the solver that turns a plan into a [`Solution`].

pub mod dispersion;
pub mod drift;
pub mod epoch;
pub mod error;
pub mod estimate;
pub mod exchange;
pub mod maintenance;
pub mod plan;
pub mod scenario;
pub mod solution;
pub mod solve;
pub mod summary;
pub mod traffic;
pub mod uncertainty;
pub mod vrel;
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
