//! One interface over the dynamics: exact two-body motion, J2 motion, or a force model
//! beyond J2, each able to propagate a state from a given time, target a point (Lambert,
//! then shooting), give the energy, and sample an arc.

use super::dense::DenseArc;
use super::force::ForceModel;
use super::j2::J2Field;
use super::kepler::{min_radius_on_arc_km, propagate};
use super::stm::kepler_stm;
use super::{AstroError, LambertProblem, State, Vec3, solve_lambert};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// The most Newton iterations a shot may take.
pub const MAX_SHOOTING_ITERATIONS: usize = 30;

/// Newton's step J^-1 m; near a singular J (a 180 deg transfer, whose plane the two
/// end points do not fix) the least-squares step of the pseudo-inverse.
pub(super) fn solve_step(j: &Matrix3<f64>, miss: &Vec3) -> Option<Vec3> {
    let svd = j.svd(true, true);
    let s_max = svd.singular_values.max();
    let step = svd.solve(miss, s_max * 1e-12).ok()?;
    step.iter().all(|x| x.is_finite()).then_some(step)
}

/// A departure velocity found by shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shot {
    /// The velocity, km/s.
    pub v1_km_s: Vec3,
    /// The distance from the target at arrival, km.
    pub miss_km: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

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
    /// Zonal harmonics beyond J2, drag, the Moon and Sun (`force`), integrated
    /// numerically; the model of one body (its ballistic coefficient).
    Model(ForceModel),
}

/// A throw's departure velocity and how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throw {
    /// Departure velocity, km/s.
    pub v1_km_s: Vec3,
    /// Transfer angle of the two-body Lambert arc it started from, rad.
    pub transfer_angle_rad: f64,
    /// Newton iterations of the shooting (0 under two-body gravity).
    pub iterations: usize,
}

impl Gravity {
    /// The gravitational parameter, km^3/s^2.
    pub fn mu_km3_s2(&self) -> f64 {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => *mu_km3_s2,
            Gravity::J2(f) => f.mu_km3_s2,
            Gravity::Model(m) => m.mu_km3_s2,
        }
    }

    /// Whether this is exact Kepler motion (elements constant between events).
    pub fn is_kepler(&self) -> bool {
        matches!(self, Gravity::TwoBody { .. })
    }

    /// The J2 part of the field, for first-order estimates (secular rates), if any.
    pub fn j2_part(&self) -> Option<J2Field> {
        match self {
            Gravity::TwoBody { .. } => None,
            Gravity::J2(f) => Some(*f),
            Gravity::Model(m) => Some(J2Field {
                mu_km3_s2: m.mu_km3_s2,
                j2: m.zonal[2],
                radius_km: m.radius_km,
                rtol: m.rtol,
            }),
        }
    }

    /// Whether the model conserves the energy (no drag, Moon or Sun): costs then compare
    /// with the initial energy, otherwise with the event-free trajectory's.
    pub fn conserves_energy(&self) -> bool {
        self.model()
            .is_none_or(|m| m.drag.is_none() && !m.moon && !m.sun)
    }

    /// The force model, if this is one beyond J2.
    pub fn model(&self) -> Option<&ForceModel> {
        match self {
            Gravity::Model(m) => Some(m),
            _ => None,
        }
    }

    /// The dynamics of a body of ballistic coefficient `b_m2_kg` (Cd A / m): the same
    /// except where drag acts.
    pub fn with_ballistic(&self, b_m2_kg: f64) -> Gravity {
        match self {
            Gravity::Model(m) if m.drag.is_some() => Gravity::Model(ForceModel {
                ballistic_m2_kg: b_m2_kg,
                ..*m
            }),
            g => *g,
        }
    }

    /// The state at `t0_s + dt_s` (either sign) of a body in state `s` at mission time
    /// `t0_s` (which only the Moon and Sun depend on).
    pub fn propagate(&self, s: &State, t0_s: f64, dt_s: f64) -> Result<State, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => propagate(s, dt_s, *mu_km3_s2),
            Gravity::J2(f) => f.propagate(s, dt_s),
            Gravity::Model(m) => m.propagate(s, t0_s, dt_s),
        }
    }

    /// The state after `dt_s` and the 6 x 6 state transition matrix d(final)/d(initial):
    /// in closed form under two-body gravity, by the variational equations otherwise.
    pub fn propagate_with_stm(
        &self,
        s: &State,
        t0_s: f64,
        dt_s: f64,
    ) -> Result<(State, nalgebra::Matrix6<f64>), AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => Ok((
                propagate(s, dt_s, *mu_km3_s2)?,
                kepler_stm(s, dt_s, *mu_km3_s2)?,
            )),
            Gravity::J2(f) => f.propagate_with_stm(s, dt_s),
            Gravity::Model(m) => m.propagate_with_stm(s, t0_s, dt_s),
        }
    }

    /// The conserved specific energy of a state, km^2/s^2.
    pub fn energy_km2_s2(&self, s: &State) -> f64 {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => {
                s.v_km_s.norm_squared() / 2.0 - mu_km3_s2 / s.r_km.norm()
            }
            Gravity::J2(f) => f.energy_km2_s2(s),
            Gravity::Model(m) => m.energy_km2_s2(s),
        }
    }

    /// The departure velocity that reaches `p.r2_km` after `p.tof_s` from mission time
    /// `t0_s`: the two-body Lambert solution, and otherwise the shot continued from it (or
    /// from `warm`, an earlier shot of the same throw at a nearby target) to a miss of at
    /// most `tol_km`.
    pub fn throw(
        &self,
        p: &LambertProblem,
        t0_s: f64,
        tol_km: f64,
        warm: Option<Vec3>,
    ) -> Result<Throw, AstroError> {
        let lambert = solve_lambert(p)?;
        if self.is_kepler() {
            return Ok(Throw {
                v1_km_s: lambert.v1_km_s,
                transfer_angle_rad: lambert.transfer_angle_rad,
                iterations: 0,
            });
        }
        let guess = warm.unwrap_or(lambert.v1_km_s);
        let shoot = |v: &Vec3| self.shoot(&p.r1_km, v, &p.r2_km, t0_s, p.tof_s, tol_km);
        let newton = |v: &Vec3| self.least_squares(&p.r1_km, v, &p.r2_km, t0_s, p.tof_s, tol_km);
        let shot = match shoot(&guess) {
            Ok(s) => s,
            // A warm start that went astray: start again from Lambert.
            Err(_) if warm.is_some() => {
                shoot(&lambert.v1_km_s).or_else(|_| newton(&lambert.v1_km_s))?
            }
            // Beyond J2, where odd zonal terms and the Moon and Sun lift stations metres
            // out of their planes, a transfer of nearly 180 deg reaches such a target only
            // across the plane at an absurd cost: the least-squares shot in the plane
            // leaves that miss (at most `MAX_PLANE_MISS_KM`). Under J2 a failed shot stays
            // an error.
            Err(e) if matches!(self, Gravity::Model(_)) => match newton(&lambert.v1_km_s) {
                Ok(s) if s.miss_km <= MAX_PLANE_MISS_KM => s,
                _ => return Err(e),
            },
            Err(e) => return Err(e),
        };
        Ok(Throw {
            v1_km_s: shot.v1_km_s,
            transfer_angle_rad: lambert.transfer_angle_rad,
            iterations: shot.iterations,
        })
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
    pub fn reaim(
        &self,
        s: &State,
        t0_s: f64,
        r2_km: &Vec3,
        tof_s: f64,
    ) -> Result<Vec3, AstroError> {
        let (mut end, phi) = self.propagate_with_stm(s, t0_s, tof_s)?;
        let mut pinv = reaim_inverse(&phi);
        let mut v = s.v_km_s;
        for it in 0..MAX_SHOOTING_ITERATIONS {
            // Far from the plan the first Jacobian is not good enough: refresh it.
            if it > 0 && it % 6 == 0 {
                let from = State {
                    r_km: s.r_km,
                    v_km_s: v,
                };
                let (e, phi) = self.propagate_with_stm(&from, t0_s, tof_s)?;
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
                t0_s,
                tof_s,
            )?;
        }
        Err(AstroError::NoConvergence {
            what: "the re-aim at the planned catch point",
            iterations: MAX_SHOOTING_ITERATIONS as u32,
        })
    }

    /// The smallest radius along the arc from `s` (at `t0_s`) over `dt_s`, km.
    pub fn min_radius_km(&self, s: &State, t0_s: f64, dt_s: f64) -> Result<f64, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => min_radius_on_arc_km(s, dt_s, *mu_km3_s2),
            Gravity::J2(f) => Ok(f.arc(s, dt_s)?.min_radius_km()),
            Gravity::Model(m) => Ok(m.arc(s, t0_s, dt_s)?.min_radius_km()),
        }
    }

    /// States along the arc from `s` (at `t0_s`) at the times `dt_s` after it (each within
    /// the arc's span `0..=span_s`): one integration with dense output where numerical.
    pub fn sample(
        &self,
        s: &State,
        t0_s: f64,
        span_s: f64,
        dt_s: &[f64],
    ) -> Result<Vec<State>, AstroError> {
        match self {
            Gravity::TwoBody { mu_km3_s2 } => {
                dt_s.iter().map(|&t| propagate(s, t, *mu_km3_s2)).collect()
            }
            Gravity::J2(f) => {
                let arc: DenseArc = f.arc(s, span_s)?;
                Ok(dt_s.iter().map(|&t| arc.at(t)).collect())
            }
            Gravity::Model(m) => {
                let arc = m.arc(s, t0_s, span_s)?;
                Ok(dt_s.iter().map(|&t| arc.at(t)).collect())
            }
        }
    }

    /// The trajectory from `s` at `t0_s` over `span_s` (at least zero), integrated once so
    /// that it can be read at any time within.
    pub fn dense(&self, s: &State, t0_s: f64, span_s: f64) -> Result<Dense, AstroError> {
        let span_s = span_s.max(0.0);
        Ok(match self {
            Gravity::TwoBody { mu_km3_s2 } => Dense::Kepler {
                start: *s,
                t0_s,
                span_s,
                mu_km3_s2: *mu_km3_s2,
            },
            Gravity::J2(f) => Dense::J2 {
                t0_s,
                span_s,
                arc: f.arc(s, span_s)?,
            },
            Gravity::Model(m) => Dense::Model {
                t0_s,
                span_s,
                arc: m.arc(s, t0_s, span_s)?,
            },
        })
    }

    /// [`Gravity::shoot`] by Gauss-Newton steps within the plane of the guess (r1 and
    /// `v_guess`), with the transition matrix computed afresh at every step and each step
    /// shortened until the miss shrinks. Near a transfer of 180 deg the arrival hardly
    /// depends on the out-of-plane velocity: a target metres out of the plane (where odd
    /// zonal terms or the Moon lift a station from its plane) would take a throw of
    /// metres per second across it, and this leaves that miss instead, as an operator
    /// would; the solution reports it at the catch. The shot is refused
    /// (`ShootingFailed`) unless what it leaves is what no velocity in the plane reaches.
    pub fn least_squares(
        &self,
        r1: &Vec3,
        v_guess: &Vec3,
        r2: &Vec3,
        t0_s: f64,
        tof_s: f64,
        tol_km: f64,
    ) -> Result<Shot, AstroError> {
        let from = |v: &Vec3| State {
            r_km: *r1,
            v_km_s: *v,
        };
        // The velocity moves in the plane of the guess only (r1 and v_guess).
        let e1 = r1.normalize();
        let n = r1.cross(v_guess);
        let e2 = n.cross(r1).normalize();
        let basis = nalgebra::Matrix3x2::from_columns(&[e1, e2]);
        let mut v = *v_guess;
        let mut miss = self.propagate(&from(&v), t0_s, tof_s)?.r_km - r2;
        let failed = |miss: &Vec3, it| AstroError::ShootingFailed {
            miss_km: miss.norm(),
            iterations: it,
        };
        for it in 0..2 * MAX_SHOOTING_ITERATIONS {
            if miss.norm() <= tol_km {
                return Ok(Shot {
                    v1_km_s: v,
                    miss_km: miss.norm(),
                    iterations: MAX_SHOOTING_ITERATIONS + it,
                });
            }
            let (_, phi) = self.propagate_with_stm(&from(&v), t0_s, tof_s)?;
            let j = phi.fixed_view::<3, 3>(0, 3).into_owned() * basis;
            let Ok(x) = j.svd(true, true).solve(&miss, 1e-12) else {
                return Err(failed(&miss, it));
            };
            let step = basis * x;
            // What the plane's velocities cannot close.
            let unreachable = (miss - j * x).norm();
            if !step.iter().all(|c| c.is_finite()) {
                return Err(failed(&miss, it));
            }
            let mut lambda = 1.0;
            let mut moved = false;
            while lambda >= 1e-6 {
                let trial = v - step * lambda;
                let m = self.propagate(&from(&trial), t0_s, tof_s)?.r_km - r2;
                if m.norm() < miss.norm() {
                    v = trial;
                    miss = m;
                    moved = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !moved || step.norm() * lambda <= 1e-13 {
                if (miss.norm() - unreachable).abs() <= tol_km.max(1e-6 * miss.norm()) {
                    return Ok(Shot {
                        v1_km_s: v,
                        miss_km: miss.norm(),
                        iterations: MAX_SHOOTING_ITERATIONS + it,
                    });
                }
                return Err(failed(&miss, it));
            }
        }
        Err(failed(&miss, 2 * MAX_SHOOTING_ITERATIONS))
    }

    /// The departure velocity from `r1` at `t0_s` that reaches `r2` after `tof_s`, by
    /// Newton's method on the state transition matrix, started from `v_guess` (the
    /// two-body Lambert solution). Stops at a miss of at most `tol_km`.
    pub fn shoot(
        &self,
        r1: &Vec3,
        v_guess: &Vec3,
        r2: &Vec3,
        t0_s: f64,
        tof_s: f64,
        tol_km: f64,
    ) -> Result<Shot, AstroError> {
        let from = |v: &Vec3| State {
            r_km: *r1,
            v_km_s: *v,
        };
        let miss_of = |v: &Vec3| -> Result<Vec3, AstroError> {
            Ok(self.propagate(&from(v), t0_s, tof_s)?.r_km - r2)
        };
        let mut v = *v_guess;
        // The Jacobian d(r2)/d(v1) from the state transition matrix once, then kept
        // current by Broyden's rank-one updates (a quasi-Newton method that converges as
        // fast here, since the guess is close, at a sixth of the cost per iteration).
        let (end, phi) = self.propagate_with_stm(&from(&v), t0_s, tof_s)?;
        let mut miss = end.r_km - r2;
        let mut j = phi.fixed_view::<3, 3>(0, 3).into_owned();
        let failed = |miss: &Vec3, it| AstroError::ShootingFailed {
            miss_km: miss.norm(),
            iterations: it,
        };
        for it in 0..MAX_SHOOTING_ITERATIONS {
            if miss.norm() <= tol_km {
                return Ok(Shot {
                    v1_km_s: v,
                    miss_km: miss.norm(),
                    iterations: it,
                });
            }
            let step = solve_step(&j, &miss).ok_or_else(|| failed(&miss, it))?;
            // Backtrack if a full step does not reduce the miss (far from the answer).
            let mut lambda = 1.0;
            let (trial, m) = loop {
                let trial = v - step * lambda;
                let m = miss_of(&trial)?;
                if m.norm() < miss.norm() || lambda < 1e-3 {
                    break (trial, m);
                }
                lambda *= 0.5;
            };
            let dv = trial - v;
            let dm = m - miss;
            let dv2 = dv.norm_squared();
            if dv2 > 0.0 {
                j += (dm - j * dv) * dv.transpose() / dv2;
            }
            if m.norm() >= miss.norm() {
                // No progress even along a short step: refresh the Jacobian.
                let (_, phi) = self.propagate_with_stm(&from(&trial), t0_s, tof_s)?;
                j = phi.fixed_view::<3, 3>(0, 3).into_owned();
            }
            v = trial;
            miss = m;
        }
        if miss.norm() <= tol_km {
            return Ok(Shot {
                v1_km_s: v,
                miss_km: miss.norm(),
                iterations: MAX_SHOOTING_ITERATIONS,
            });
        }
        Err(failed(&miss, MAX_SHOOTING_ITERATIONS))
    }
}

/// The largest miss a least-squares shot may leave out of its plane, km: what odd zonal
/// terms and the Moon and Sun lift a station by over a few revolutions, with room.
pub const MAX_PLANE_MISS_KM: f64 = 1.0;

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

/// A trajectory integrated once ([`Gravity::dense`]), read at mission times within it.
#[derive(Debug, Clone)]
pub enum Dense {
    /// Kepler motion, exact at any time.
    Kepler {
        /// The state at `t0_s`.
        start: State,
        /// Its time, s.
        t0_s: f64,
        /// How long the trajectory is, s.
        span_s: f64,
        /// Gravitational parameter, km^3/s^2.
        mu_km3_s2: f64,
    },
    /// A J2 arc with its dense output.
    J2 {
        /// Its start, s.
        t0_s: f64,
        /// Its length, s.
        span_s: f64,
        /// The arc.
        arc: DenseArc,
    },
    /// A force model's arc with its dense output.
    Model {
        /// Its start, s.
        t0_s: f64,
        /// Its length, s.
        span_s: f64,
        /// The arc.
        arc: super::force::ModelArc,
    },
}

impl Dense {
    /// The state at mission time `t_s`, or None outside the trajectory.
    pub fn at(&self, t_s: f64) -> Option<Result<State, AstroError>> {
        let (t0, span) = match self {
            Dense::Kepler { t0_s, span_s, .. }
            | Dense::J2 { t0_s, span_s, .. }
            | Dense::Model { t0_s, span_s, .. } => (*t0_s, *span_s),
        };
        let dt = t_s - t0;
        if !(0.0..=span).contains(&dt) {
            return None;
        }
        Some(match self {
            Dense::Kepler {
                start, mu_km3_s2, ..
            } => propagate(start, dt, *mu_km3_s2),
            Dense::J2 { arc, .. } => Ok(arc.at(dt)),
            Dense::Model { arc, .. } => Ok(arc.at(dt)),
        })
    }
}
