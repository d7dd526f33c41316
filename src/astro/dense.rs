//! An integrated arc with its dense output, read anywhere along it; and the integrators'
//! states and errors in astro's types.

use super::dop853::{DenseStep, IntegrationError};
use super::{AstroError, State, Vec3};

/// An integrated arc with its dense output: the state's six components first (`N` = 7
/// where the force model carries time after them).
#[derive(Debug, Clone, PartialEq)]
pub struct DenseArc<const N: usize = 6> {
    start: State,
    steps: Vec<DenseStep<N>>,
}

impl<const N: usize> DenseArc<N> {
    /// The arc from `start` with the integrator's `steps`.
    pub(super) fn new(start: State, steps: Vec<DenseStep<N>>) -> Self {
        DenseArc { start, steps }
    }

    fn state(y: &[f64; N]) -> State {
        State {
            r_km: Vec3::new(y[0], y[1], y[2]),
            v_km_s: Vec3::new(y[3], y[4], y[5]),
        }
    }

    /// The state `t_s` after the arc's start (clamped to the arc).
    pub fn at(&self, t_s: f64) -> State {
        if self.steps.is_empty() {
            return self.start;
        }
        let forward = self.steps[0].h_s > 0.0;
        let k = self.steps.partition_point(|s| {
            if forward {
                s.t1_s() < t_s
            } else {
                s.t1_s() > t_s
            }
        });
        let step = &self.steps[k.min(self.steps.len() - 1)];
        Self::state(&step.eval(t_s))
    }

    /// The smallest radius at the steps' ends and midpoints, km.
    pub fn min_radius_km(&self) -> f64 {
        let mut r = self.start.r_km.norm();
        for s in &self.steps {
            for th in [0.25, 0.5, 0.75, 1.0] {
                r = r.min(Self::state(&s.eval(s.t0_s + th * s.h_s)).r_km.norm());
            }
        }
        r
    }
}

pub(super) fn integration(e: IntegrationError) -> AstroError {
    match e {
        IntegrationError::Interrupted => AstroError::Interrupted,
        IntegrationError::Fell { t_s } => AstroError::Fell { t_s },
        e => AstroError::Integration(e.to_string()),
    }
}

pub(super) fn pack(s: &State) -> [f64; 6] {
    [
        s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z,
    ]
}

pub(super) fn unpack(y: &[f64; 6]) -> State {
    State {
        r_km: Vec3::new(y[0], y[1], y[2]),
        v_km_s: Vec3::new(y[3], y[4], y[5]),
    }
}
