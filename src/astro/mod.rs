//! The physics, knowing nothing of the language: elements, exact two-body (Kepler)
//! propagation, Lambert's problem, the design tools and manoeuvres; the J2 model (`j2`)
//! and the force models beyond it (`force/`: zonal terms to J8, drag, the Moon and Sun),
//! integrated by Taylor series (`taylor/`) or DOP853 (`dop853/`, read anywhere through
//! `dense`), behind the one `Gravity` interface (`gravity`); thrust arcs (`thrust`), the
//! Kepler transition matrix and the RSW frame (`stm`), and the request to stop long work
//! (`interrupt`).

/// An integrated arc with its dense output; the integrators' states and errors.
pub mod dense;
/// Orbit design: Hohmann transfers, phasing, synodic periods, station spacing.
pub mod design;
/// The Dormand-Prince 8(5,3) integrator with dense output.
pub mod dop853;
/// Classical elements and Cartesian states, each from the other.
pub mod elements;
/// The error function and its complement.
pub mod erf;
/// The force models beyond J2: zonal terms, drag, the Moon and Sun.
pub mod force;
/// The one interface over every dynamics: propagate, throw, shoot, re-aim, sample.
pub mod gravity;
/// The request to stop long work (SIGINT, a language server's cancel).
pub mod interrupt;
/// Motion under a point mass plus J2.
pub mod j2;
/// Exact two-body propagation by universal variables.
pub mod kepler;
/// Lambert's problem, every revolution and branch.
pub mod lambert;
/// Apse-to-apse transfers and the rocket equation.
pub mod manoeuvre;
/// The Kepler state transition matrix in closed form; the RSW frame.
pub mod stm;
/// Taylor-series integration under J2 and the zonal field, with added forces.
pub mod taylor;
/// A rotating tether as a rigid arm: its tip, catches and tosses, loads and sizing.
pub mod tether;
/// Thrust arcs along or against the velocity, with their mass flow.
pub mod thrust;

pub use design::{
    SpacingStrategy, hohmann_arrival_dv_km_s, hohmann_departure_dv_km_s, hohmann_tof_s,
    mean_motion_rad_s, phasing_wait_for_angle_s, phasing_wait_s, space_stations, synodic_period_s,
    tangential_tof_for_angle_s, tangential_transfer,
};
pub use elements::{
    Elements, OrbitShape, State, elements_to_state, state_to_elements, state_to_shape,
};
pub use kepler::propagate;
pub use lambert::{ArcDirection, Branch, LambertProblem, LambertSolution, solve_lambert};

/// A 3-vector of `f64` (positions in km, velocities in km/s).
pub type Vec3 = nalgebra::Vector3<f64>;

/// A time in seconds rounded to the millisecond, for messages (`57338.478`, `10`).
pub fn ms(t_s: f64) -> f64 {
    if t_s.abs() < 1e12 {
        (t_s * 1e3).round() / 1e3
    } else {
        t_s
    }
}

/// The thesis's gravitational parameter of the Earth, km^3/s^2.
pub const MU_EARTH_THESIS_KM3_S2: f64 = 3.986e5;
/// The WGS-84 gravitational parameter of the Earth, km^3/s^2.
pub const MU_EARTH_WGS84_KM3_S2: f64 = 398_600.441_8;
/// Mean equatorial radius of the Earth (WGS-84), km.
pub const EARTH_RADIUS_KM: f64 = 6378.137;

/// Everything that can go wrong in the two-body layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AstroError {
    /// A time of flight that is zero, negative or not finite.
    #[error("time of flight must be positive and finite, got {} s", ms(*.tof_s))]
    NonPositiveTof {
        /// The offending time of flight, s.
        tof_s: f64,
    },
    /// The two Lambert points coincide or are parallel (zero transfer angle).
    #[error(
        "the two points are coincident or in the same direction: the transfer plane is undefined"
    )]
    CoincidentPoints,
    /// The two points are antiparallel and no orbit plane was given.
    #[error("the two points are opposite (180 deg) and no orbit plane was given")]
    AntiparallelWithoutPlane,
    /// No Lambert solution exists with the requested number of revolutions.
    #[error(
        "no transfer with {revs} full revolutions fits in {} s (minimum {} s)", ms(*.tof_s), ms(*.min_tof_s)
    )]
    NoSolutionForRevolutions {
        /// Requested full revolutions.
        revs: u32,
        /// Requested time of flight, s.
        tof_s: f64,
        /// Shortest time of flight that allows `revs` revolutions, s.
        min_tof_s: f64,
    },
    /// An iteration did not reach machine precision.
    #[error("{what} did not converge after {iterations} iterations")]
    NoConvergence {
        /// Which solver.
        what: &'static str,
        /// Iterations done.
        iterations: u32,
    },
    /// Input that is not physical (NaN, zero radius, negative mu, ...).
    #[error("invalid input: {0}")]
    InvalidInput(&'static str),
    /// A numerical integration (J2 or beyond) failed.
    #[error("the numerical propagation failed: {0}")]
    Integration(String),
    /// The work was interrupted (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
    /// Drag brought the body down to the surface.
    #[error("the body fell to the Earth's surface {} s into the arc (drag brought it down)", ms(*.t_s))]
    Fell {
        /// Time into the arc, s.
        t_s: f64,
    },
    /// Shooting for the J2 departure velocity did not reach the tolerance.
    #[error(
        "the throw under J2 gravity did not converge: the payload still misses its target by {miss_km:.6} km after {iterations} Newton iterations"
    )]
    ShootingFailed {
        /// The miss left, km.
        miss_km: f64,
        /// Iterations done.
        iterations: usize,
    },
}
