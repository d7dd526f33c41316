//! Thrust arcs: a body under its gravity model with a constant thrust along or against its
//! velocity and the mass flow that feeds it, integrated by DOP853 (state, mass and time).

use super::dense::{integration, pack};
use super::dop853::{self, DenseStep, StepTolerance, System};
use super::gravity::Gravity;
use super::{AstroError, State, Vec3};
use serde::{Deserialize, Serialize};

/// Which way a thrust arc pushes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Along the velocity (raises the orbit).
    Prograde,
    /// Against the velocity (lowers it).
    Retrograde,
}

impl Direction {
    /// +1 along the velocity, -1 against it.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Prograde => 1.0,
            Direction::Retrograde => -1.0,
        }
    }

    /// `prograde` or `retrograde`.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Prograde => "prograde",
            Direction::Retrograde => "retrograde",
        }
    }
}

/// A constant thrust along (or against) the velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrustLaw {
    /// Thrust, N.
    pub thrust_n: f64,
    /// Mass flow, kg/s (F / (g0 Isp); zero for an electrodynamic tether).
    pub mdot_kg_s: f64,
    /// Along or against the velocity.
    pub direction: Direction,
}

/// The state and mass at the end of a thrust arc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flown {
    /// The state, km and km/s.
    pub state: State,
    /// The mass, kg.
    pub mass_kg: f64,
}

/// The tolerance of thrust arcs: that of the gravity model's own integrations.
const RTOL: f64 = 1e-12;

/// The thrust arc's right-hand side: position, velocity, mass, mission time.
struct Thrusting<'a> {
    grav: &'a Gravity,
    field: Option<super::force::ForceField<'a>>,
    law: ThrustLaw,
}

impl Thrusting<'_> {
    fn gravity_km_s2(&self, r: &[f64; 3], v: &[f64; 3], t_s: f64) -> [f64; 3] {
        match (self.grav, &self.field) {
            (_, Some(f)) => f.acceleration_km_s2(r, v, t_s),
            (Gravity::J2(j2), None) => {
                let a = j2.acceleration(&Vec3::new(r[0], r[1], r[2]));
                [a.x, a.y, a.z]
            }
            (g, None) => {
                let mu = g.mu_km3_s2();
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let k = -mu / (r2 * r2.sqrt());
                [k * r[0], k * r[1], k * r[2]]
            }
        }
    }
}

impl System<8> for Thrusting<'_> {
    fn rhs(&self, y: &[f64; 8], dy: &mut [f64; 8]) {
        let (r, v) = ([y[0], y[1], y[2]], [y[3], y[4], y[5]]);
        let g = self.gravity_km_s2(&r, &v, y[7]);
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        // F / m in km/s^2 along the velocity's direction.
        let k = self.law.direction.sign() * self.law.thrust_n * 1e-3 / (y[6] * speed);
        *dy = [
            v[0],
            v[1],
            v[2],
            g[0] + k * v[0],
            g[1] + k * v[1],
            g[2] + k * v[2],
            -self.law.mdot_kg_s,
            1.0,
        ];
    }

    fn controlled(&self) -> usize {
        7
    }
}

fn checked(
    grav: &Gravity,
    mass_kg: f64,
    t0_s: f64,
    dt_s: f64,
    law: &ThrustLaw,
) -> Result<(), AstroError> {
    if !(dt_s >= 0.0 && dt_s.is_finite()) {
        return Err(AstroError::InvalidInput(
            "a thrust arc needs a duration of zero or more",
        ));
    }
    if !(law.thrust_n > 0.0 && law.mdot_kg_s >= 0.0 && mass_kg > 0.0) {
        return Err(AstroError::InvalidInput(
            "a thrust arc needs a positive thrust and mass and a mass flow of zero or more",
        ));
    }
    if law.mdot_kg_s * dt_s >= mass_kg {
        return Err(AstroError::InvalidInput(
            "a thrust arc would burn more mass than the body has",
        ));
    }
    if let Some(m) = grav.model() {
        m.check_span(t0_s, dt_s)?;
    }
    Ok(())
}

fn start(s: &State, mass_kg: f64, t0_s: f64) -> [f64; 8] {
    let p = pack(s);
    [p[0], p[1], p[2], p[3], p[4], p[5], mass_kg, t0_s]
}

fn flown(y: &[f64; 8]) -> Flown {
    Flown {
        state: State {
            r_km: Vec3::new(y[0], y[1], y[2]),
            v_km_s: Vec3::new(y[3], y[4], y[5]),
        },
        mass_kg: y[6],
    }
}

fn run(
    grav: &Gravity,
    s: &State,
    mass_kg: f64,
    t0_s: f64,
    dt_s: f64,
    law: &ThrustLaw,
    dense: Option<&mut Vec<DenseStep<8>>>,
) -> Result<Flown, AstroError> {
    checked(grav, mass_kg, t0_s, dt_s, law)?;
    let sys = Thrusting {
        grav,
        field: grav.model().map(|m| m.field()),
        law: *law,
    };
    let tol = StepTolerance {
        rtol: RTOL,
        atol: RTOL,
    };
    let out =
        dop853::integrate(&sys, &start(s, mass_kg, t0_s), dt_s, tol, dense).map_err(integration)?;
    Ok(flown(&out.y))
}

/// The state and mass after thrusting by `law` for `dt_s` from state `s` of `mass_kg` at
/// mission time `t0_s`, under `grav` (the body's own: with its drag).
pub fn fly(
    grav: &Gravity,
    s: &State,
    mass_kg: f64,
    t0_s: f64,
    dt_s: f64,
    law: &ThrustLaw,
) -> Result<Flown, AstroError> {
    run(grav, s, mass_kg, t0_s, dt_s, law, None)
}

/// [`fly`] read at the offsets `dts_s` from `t0_s` (each within the arc), by one
/// integration's dense output.
#[allow(clippy::too_many_arguments)]
pub fn sample(
    grav: &Gravity,
    s: &State,
    mass_kg: f64,
    t0_s: f64,
    dt_s: f64,
    law: &ThrustLaw,
    dts_s: &[f64],
) -> Result<Vec<Flown>, AstroError> {
    let mut steps = Vec::new();
    let end = run(grav, s, mass_kg, t0_s, dt_s, law, Some(&mut steps))?;
    Ok(dts_s
        .iter()
        .map(|&t| {
            // The step holding t (steps are in time order, from 0).
            let k = steps.partition_point(|st| st.t0_s + st.h_s < t);
            match steps.get(k) {
                Some(st) => flown(&st.eval(t)),
                None if steps.is_empty() => Flown { state: *s, mass_kg },
                None => end,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circular() -> (Gravity, State) {
        let mu = 398_600.441_8;
        let r = 7000.0;
        (
            Gravity::TwoBody { mu_km3_s2: mu },
            State {
                r_km: Vec3::new(r, 0.0, 0.0),
                v_km_s: Vec3::new(0.0, (mu / r).sqrt(), 0.0),
            },
        )
    }

    #[test]
    fn the_mass_falls_by_the_mass_flow_and_the_energy_rises_by_the_work_done() {
        let (g, s) = circular();
        let law = ThrustLaw {
            thrust_n: 0.5,
            mdot_kg_s: 0.5 / (9.80665 * 3000.0),
            direction: Direction::Prograde,
        };
        let out = fly(&g, &s, 1000.0, 0.0, 3600.0, &law).unwrap();
        assert!((out.mass_kg - (1000.0 - law.mdot_kg_s * 3600.0)).abs() < 1e-9);
        // Tangential thrust on a near-circular orbit: dE/dt = (F/m) v, v nearly constant.
        let e = |x: &State| x.v_km_s.norm_squared() / 2.0 - g.mu_km3_s2() / x.r_km.norm();
        let work = 0.5e-3 / 1000.0 * s.v_km_s.norm() * 3600.0;
        let gained = e(&out.state) - e(&s);
        assert!((gained / work - 1.0).abs() < 1e-3, "{gained} vs {work}");
    }

    #[test]
    fn a_sample_at_the_end_is_the_flown_end() {
        let (g, s) = circular();
        let law = ThrustLaw {
            thrust_n: 0.3,
            mdot_kg_s: 0.0,
            direction: Direction::Retrograde,
        };
        let end = fly(&g, &s, 500.0, 10.0, 2000.0, &law).unwrap();
        let pts = sample(&g, &s, 500.0, 10.0, 2000.0, &law, &[0.0, 1000.0, 2000.0]).unwrap();
        assert_eq!(pts[0].state, s);
        assert!((pts[2].state.r_km - end.state.r_km).norm() < 1e-9);
    }

    #[test]
    fn an_arc_that_burns_the_whole_body_is_refused() {
        let (g, s) = circular();
        let law = ThrustLaw {
            thrust_n: 1.0,
            mdot_kg_s: 1.0,
            direction: Direction::Prograde,
        };
        assert!(fly(&g, &s, 10.0, 0.0, 20.0, &law).is_err());
    }
}
