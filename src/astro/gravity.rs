//! One interface over the dynamics: exact two-body motion or J2 motion, each able to
//! propagate a state, target a point (Lambert, then shooting under J2), give the energy,
//! and sample an arc.

use super::j2::{DenseArc, J2Field};
use super::kepler::{min_radius_on_arc_km, propagate};
use super::stm::kepler_stm;
use super::{AstroError, LambertProblem, State, Vec3, solve_lambert};
use serde::{Deserialize, Serialize};

/// The dynamics a mission is solved with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum Gravity {
    /// A point mass: exact Kepler motion.
    TwoBody {
        /// Gravitational parameter, km^3/s^2.
        mu_km3_s2: f64,
    },
    /// A point mass plus J2, integrated numerically.
    J2(J2Field),
}

/// A throw's departure velocity and how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throw {
    /// Departure velocity, km/s.
    pub v1_km_s: Vec3,
    /// Transfer angle of the two-body Lambert arc it started from, rad.
    pub transfer_angle_rad: f64,
    /// Newton iterations of the J2 shooting (0 under two-body gravity).
    pub iterations: usize,
}

impl Gravity {
    /// The gravitational parameter, km^3/s^2.
    pub fn mu_km3_s2(&self) -> f64 {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => *mu_km3_s2,
            Gravity::J2(f) => f.mu_km3_s2,
        }
    }

    /// The J2 field, if this is J2 gravity.
    pub fn j2(&self) -> Option<&J2Field> {
        match self {
            Gravity::TwoBody { .. } => None,
            Gravity::J2(f) => Some(f),
        }
    }

    /// The state after `dt_s` (either sign).
    pub fn propagate(&self, s: &State, dt_s: f64) -> Result<State, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => propagate(s, dt_s, *mu_km3_s2),
            Gravity::J2(f) => f.propagate(s, dt_s),
        }
    }

    /// The state after `dt_s` and the 6 x 6 state transition matrix d(final)/d(initial):
    /// in closed form under two-body gravity, by the variational equations under J2.
    pub fn propagate_with_stm(
        &self,
        s: &State,
        dt_s: f64,
    ) -> Result<(State, nalgebra::Matrix6<f64>), AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => Ok((
                propagate(s, dt_s, *mu_km3_s2)?,
                kepler_stm(s, dt_s, *mu_km3_s2)?,
            )),
            Gravity::J2(f) => f.propagate_with_stm(s, dt_s),
        }
    }

    /// The conserved specific energy of a state, km^2/s^2.
    pub fn energy_km2_s2(&self, s: &State) -> f64 {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => {
                s.v_km_s.norm_squared() / 2.0 - mu_km3_s2 / s.r_km.norm()
            }
            Gravity::J2(f) => f.energy_km2_s2(s),
        }
    }

    /// The departure velocity that reaches `p.r2_km` after `p.tof_s`: the two-body Lambert
    /// solution, and under J2 the shot continued from it (or from `warm`, an earlier shot
    /// of the same throw at a nearby target) to a miss of at most `tol_km`.
    pub fn throw(
        &self,
        p: &LambertProblem,
        tol_km: f64,
        warm: Option<Vec3>,
    ) -> Result<Throw, AstroError> {
        let lambert = solve_lambert(p)?;
        match self {
            Gravity::TwoBody { .. } => Ok(Throw {
                v1_km_s: lambert.v1_km_s,
                transfer_angle_rad: lambert.transfer_angle_rad,
                iterations: 0,
            }),
            Gravity::J2(f) => {
                let guess = warm.unwrap_or(lambert.v1_km_s);
                let shot = match f.shoot(&p.r1_km, &guess, &p.r2_km, p.tof_s, tol_km) {
                    Ok(s) => s,
                    // A warm start that went astray: start again from Lambert.
                    Err(_) if warm.is_some() => {
                        f.shoot(&p.r1_km, &lambert.v1_km_s, &p.r2_km, p.tof_s, tol_km)?
                    }
                    Err(e) => return Err(e),
                };
                Ok(Throw {
                    v1_km_s: shot.v1_km_s,
                    transfer_angle_rad: lambert.transfer_angle_rad,
                    iterations: shot.iterations,
                })
            }
        }
    }

    /// The velocity that takes a body from `s` to `r2_km` in `tof_s`, by Newton's method
    /// from its own velocity: a re-aim (of a throw from a state off the plan, or of a
    /// correction burn), which finds the nearest transfer, so a multi-revolution arc keeps
    /// its revolutions.
    ///
    /// The Jacobian d(r2)/d(v) is the transition matrix's, computed once (closed form under
    /// two-body gravity, variational under J2) and inverted with its singular directions
    /// cut off: near a transfer of 180 deg the arrival hardly depends on the out-of-plane
    /// velocity, and a re-aim would otherwise spend metres per second on millimetres of
    /// miss; it leaves that miss instead, as an operator would.
    pub fn reaim(&self, s: &State, r2_km: &Vec3, tof_s: f64) -> Result<Vec3, AstroError> {
        let (mut end, phi) = self.propagate_with_stm(s, tof_s)?;
        let mut pinv = reaim_inverse(&phi);
        let mut v = s.v_km_s;
        for it in 0..super::j2::MAX_SHOOTING_ITERATIONS {
            // Far from the plan the first Jacobian is not good enough: refresh it.
            if it > 0 && it % 6 == 0 {
                let from = State {
                    r_km: s.r_km,
                    v_km_s: v,
                };
                let (e, phi) = self.propagate_with_stm(&from, tof_s)?;
                end = e;
                pinv = reaim_inverse(&phi);
            }
            let step = pinv * (end.r_km - r2_km);
            if !step.iter().all(|x| x.is_finite()) {
                break;
            }
            v -= step;
            // 1e-13 km/s: a micrometre per second over a day's flight is 0.01 mm.
            if step.norm() <= 1e-13 {
                return Ok(v);
            }
            end = self.propagate(
                &State {
                    r_km: s.r_km,
                    v_km_s: v,
                },
                tof_s,
            )?;
        }
        Err(AstroError::NoConvergence {
            what: "the re-aim at the planned catch point",
            iterations: super::j2::MAX_SHOOTING_ITERATIONS as u32,
        })
    }

    /// The smallest radius along the arc from `s` over `dt_s`, km.
    pub fn min_radius_km(&self, s: &State, dt_s: f64) -> Result<f64, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => min_radius_on_arc_km(s, dt_s, *mu_km3_s2),
            Gravity::J2(f) => Ok(f.arc(s, dt_s)?.min_radius_km()),
        }
    }

    /// States along the arc from `s` at the times `dt_s` after it (each within the arc's
    /// span `0..=span_s`): one integration with dense output under J2.
    pub fn sample(&self, s: &State, span_s: f64, dt_s: &[f64]) -> Result<Vec<State>, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => {
                dt_s.iter().map(|&t| propagate(s, t, *mu_km3_s2)).collect()
            }
            Gravity::J2(f) => {
                let arc: DenseArc = f.arc(s, span_s)?;
                Ok(dt_s.iter().map(|&t| arc.at(t)).collect())
            }
        }
    }
}

/// The smallest singular value of d(r2)/d(v), relative to the largest, that a re-aim uses.
pub const REAIM_CUTOFF: f64 = 1e-3;

/// The pseudo-inverse of the block d(r2)/d(v) of a transition matrix, without its
/// directions below [`REAIM_CUTOFF`]: dv = -this * miss cancels a miss where it can.
pub fn reaim_inverse(phi: &nalgebra::Matrix6<f64>) -> nalgebra::Matrix3<f64> {
    let rv = phi.fixed_view::<3, 3>(0, 3).into_owned();
    let svd = rv.svd(true, true);
    let s_max = svd.singular_values.max();
    svd.pseudo_inverse(s_max * REAIM_CUTOFF)
        .unwrap_or_else(|_| nalgebra::Matrix3::zeros())
}
