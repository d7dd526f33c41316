//! The physics, knowing nothing of the language: elements, exact two-body (Kepler)
//! propagation, Lambert's problem, the design tools and manoeuvres; and the J2 model
//! (`j2`), integrated by Taylor series (`taylor`) or DOP853 (`dop853`), behind the one
//! `Gravity` interface.

pub mod design;
pub mod dop853;
pub mod elements;
pub mod force;
pub mod gravity;
pub mod interrupt;
pub mod j2;
pub mod kepler;
pub mod lambert;
pub mod manoeuvre;
pub mod stm;
pub mod taylor;
pub mod thrust;

pub use design::{
    SpacingStrategy, hohmann_arrival_dv_km_s, hohmann_departure_dv_km_s, hohmann_tof_s,
    mean_motion_rad_s, phasing_wait_for_angle_s, phasing_wait_s, space_stations, synodic_period_s,
    tangential_tof_for_angle_s, tangential_transfer,
};
pub use elements::{Elements, OrbitShape, State, elements_to_state, state_to_elements};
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
