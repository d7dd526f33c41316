//! Motion under a point mass plus the J2 zonal term (the body's spin axis is z):
//! propagation by Taylor series (`taylor`), dense sampling and the state transition matrix
//! by DOP853 (`dop853`, through `dense`); the shooting that meets a target is
//! `Gravity::shoot`.

use super::dense::{DenseArc, integration, pack, unpack};
use super::dop853::{self, StepTolerance, System};
use super::taylor;
use super::{AstroError, State, Vec3};
use nalgebra::{Matrix3, Matrix6};
use serde::{Deserialize, Serialize};

/// The J2 field and the accuracy it is integrated to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct J2Field {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// The J2 coefficient (Earth: 1.08262668e-3).
    pub j2: f64,
    /// The body's equatorial radius, km.
    pub radius_km: f64,
    /// Relative tolerance of the integrator (absolute: this times 1 km or 1 km/s).
    pub rtol: f64,
}

/// The integrator tolerance that keeps a LEO orbit within 1 m after 10 days.
pub const DEFAULT_RTOL: f64 = 1e-12;

impl J2Field {
    /// 1.5 J2 mu R^2.
    fn k(&self) -> f64 {
        1.5 * self.j2 * self.mu_km3_s2 * self.radius_km * self.radius_km
    }

    /// The acceleration at `r`, km/s^2.
    #[inline]
    pub fn acceleration(&self, r: &Vec3) -> Vec3 {
        let inv_r2 = 1.0 / r.norm_squared();
        let inv_r3 = inv_r2 * inv_r2.sqrt();
        let z2r2 = r.z * r.z * inv_r2;
        let kr5 = self.k() * inv_r3 * inv_r2;
        let f = 1.0 - 5.0 * z2r2;
        Vec3::new(
            -self.mu_km3_s2 * r.x * inv_r3 - kr5 * r.x * f,
            -self.mu_km3_s2 * r.y * inv_r3 - kr5 * r.y * f,
            -self.mu_km3_s2 * r.z * inv_r3 - kr5 * r.z * (3.0 - 5.0 * z2r2),
        )
    }

    /// The gradient of the acceleration with respect to position (3 x 3).
    pub fn gradient(&self, r: &Vec3) -> Matrix3<f64> {
        let r2 = r.norm_squared();
        let rn = r2.sqrt();
        let (inv_r3, inv_r5) = (1.0 / (r2 * rn), 1.0 / (r2 * r2 * rn));
        let inv_r7 = inv_r5 / r2;
        let inv_r9 = inv_r7 / r2;
        let mu = self.mu_km3_s2;
        // Point mass: mu / r^3 (3 r r^T / r^2 - I).
        let mut g = (r * r.transpose()) * (3.0 * mu * inv_r5) - Matrix3::identity() * (mu * inv_r3);
        // J2: a = -k (x f, y f, z h), f = r^-5 - 5 z^2 r^-7, h = 3 r^-5 - 5 z^2 r^-7.
        let k = self.k();
        let z = r.z;
        let f = inv_r5 - 5.0 * z * z * inv_r7;
        let h = 3.0 * inv_r5 - 5.0 * z * z * inv_r7;
        let xs = [r.x, r.y, r.z];
        for j in 0..3 {
            let dz = if j == 2 { 1.0 } else { 0.0 };
            let common = -10.0 * z * dz * inv_r7 + 35.0 * z * z * inv_r9 * xs[j];
            let df = -5.0 * inv_r7 * xs[j] + common;
            let dh = -15.0 * inv_r7 * xs[j] + common;
            for i in 0..3 {
                let delta = if i == j { 1.0 } else { 0.0 };
                let d = if i == 2 {
                    delta * h + xs[i] * dh
                } else {
                    delta * f + xs[i] * df
                };
                g[(i, j)] -= k * d;
            }
        }
        g
    }

    /// The conserved specific energy xi = v^2/2 - mu/r + mu J2 R^2 (3 z^2/r^2 - 1) / (2 r^3).
    pub fn energy_km2_s2(&self, s: &State) -> f64 {
        let r = s.r_km.norm();
        let z2r2 = s.r_km.z * s.r_km.z / (r * r);
        s.v_km_s.norm_squared() / 2.0 - self.mu_km3_s2 / r
            + self.mu_km3_s2 * self.j2 * self.radius_km * self.radius_km * (3.0 * z2r2 - 1.0)
                / (2.0 * r * r * r)
    }

    fn tolerance(&self) -> StepTolerance {
        StepTolerance {
            rtol: self.rtol,
            atol: self.rtol,
        }
    }

    /// The state after `dt_s` (either sign).
    ///
    /// By the Taylor series (`taylor`): where no dense output or transition matrix is
    /// wanted, it takes a few steps per orbit where DOP853 takes fifty.
    pub fn propagate(&self, s: &State, dt_s: f64) -> Result<State, AstroError> {
        let field = taylor::J2Coefficients {
            mu_km3_s2: self.mu_km3_s2,
            k_km5_s2: self.k(),
        };
        let out = taylor::integrate(&field, &pack(s), dt_s, self.rtol).map_err(integration)?;
        Ok(unpack(&out.y))
    }

    /// Integrates once over `dt_s`, keeping the dense output, so that any time within can
    /// be sampled without integrating again.
    pub fn arc(&self, s: &State, dt_s: f64) -> Result<DenseArc, AstroError> {
        let mut steps = Vec::new();
        dop853::integrate(
            &Motion(self),
            &pack(s),
            dt_s,
            self.tolerance(),
            Some(&mut steps),
        )
        .map_err(integration)?;
        Ok(DenseArc::new(*s, steps))
    }

    /// The state after `dt_s` and the 6 x 6 state transition matrix d(final)/d(initial).
    pub fn propagate_with_stm(
        &self,
        s: &State,
        dt_s: f64,
    ) -> Result<(State, Matrix6<f64>), AstroError> {
        let mut y = [0.0; 42];
        y[..6].copy_from_slice(&pack(s));
        for i in 0..6 {
            y[6 + 7 * i] = 1.0;
        }
        let out = dop853::integrate(&Variational(self), &y, dt_s, self.tolerance(), None)
            .map_err(integration)?;
        let phi = Matrix6::from_row_slice(&out.y[6..]);
        Ok((unpack(out.y[..6].try_into().expect("six")), phi))
    }
}

struct Motion<'a>(&'a J2Field);

impl System<6> for Motion<'_> {
    fn rhs(&self, y: &[f64; 6], dy: &mut [f64; 6]) {
        let a = self.0.acceleration(&Vec3::new(y[0], y[1], y[2]));
        *dy = [y[3], y[4], y[5], a.x, a.y, a.z];
    }
}

/// The state and its 6 x 6 transition matrix (row-major after the state).
struct Variational<'a>(&'a J2Field);

impl System<42> for Variational<'_> {
    fn rhs(&self, y: &[f64; 42], dy: &mut [f64; 42]) {
        let r = Vec3::new(y[0], y[1], y[2]);
        let a = self.0.acceleration(&r);
        let g = self.0.gradient(&r);
        dy[..6].copy_from_slice(&[y[3], y[4], y[5], a.x, a.y, a.z]);
        // Phi' = [[0, I], [G, 0]] Phi.
        for c in 0..6 {
            for i in 0..3 {
                dy[6 + i * 6 + c] = y[6 + (i + 3) * 6 + c];
                let mut acc = 0.0;
                for k in 0..3 {
                    acc += g[(i, k)] * y[6 + k * 6 + c];
                }
                dy[6 + (i + 3) * 6 + c] = acc;
            }
        }
    }

    fn controlled(&self) -> usize {
        6
    }
}

/// First-order secular rates of a (mean) orbit under J2, rad/s: the node, the argument of
/// periapsis and the mean anomaly (the last including the mean motion).
pub fn secular_rates_rad_s(field: &J2Field, a_km: f64, e: f64, i_rad: f64) -> (f64, f64, f64) {
    let n = (field.mu_km3_s2 / a_km.powi(3)).sqrt();
    let p = a_km * (1.0 - e * e);
    let q = field.j2 * (field.radius_km / p).powi(2);
    let c = i_rad.cos();
    let raan = -1.5 * n * q * c;
    let argp = 0.75 * n * q * (5.0 * c * c - 1.0);
    let mean = n * (1.0 + 0.75 * q * (1.0 - e * e).sqrt() * (3.0 * c * c - 1.0));
    (raan, argp, mean)
}
