//! Classical orbital elements and their conversion to and from position/velocity.

use super::{AstroError, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Below this eccentricity an orbit is treated as circular (periapsis undefined).
pub const CIRCULAR_E: f64 = 1e-11;
/// Below this inclination (rad) an orbit is treated as equatorial (node undefined).
pub const EQUATORIAL_I_RAD: f64 = 1e-11;

/// Position and velocity of a body, km and km/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Position, km.
    pub r_km: Vec3,
    /// Velocity, km/s.
    pub v_km_s: Vec3,
}

/// Which singular cases of the classical elements apply to an orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum OrbitShape {
    /// Elliptic and inclined: all elements defined.
    EllipticInclined,
    /// Elliptic in the equatorial plane: `raan` is 0 and `argp` is the longitude of periapsis.
    EllipticEquatorial,
    /// Circular and inclined: `argp` is 0 and `nu` is the argument of latitude.
    CircularInclined,
    /// Circular and equatorial: `raan`, `argp` are 0 and `nu` is the true longitude.
    CircularEquatorial,
    /// Hyperbolic (e > 1, a < 0).
    Hyperbolic,
}

/// Classical orbital elements. Angles in radians; `a_km` is negative for hyperbolas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Elements {
    /// Semi-major axis, km (negative for a hyperbola).
    pub a_km: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad.
    pub i_rad: f64,
    /// Right ascension of the ascending node, rad.
    pub raan_rad: f64,
    /// Argument of periapsis, rad.
    pub argp_rad: f64,
    /// True anomaly, rad.
    pub nu_rad: f64,
}

impl Elements {
    /// A circular orbit of radius `a_km` at argument of latitude `u_rad`.
    pub fn circular(a_km: f64, u_rad: f64, i_rad: f64, raan_rad: f64) -> Self {
        Self {
            a_km,
            e: 0.0,
            i_rad,
            raan_rad,
            argp_rad: 0.0,
            nu_rad: u_rad,
        }
    }

    /// Argument of latitude `argp + nu`, in [0, 2 pi).
    pub fn u_rad(&self) -> f64 {
        wrap_tau(self.argp_rad + self.nu_rad)
    }

    /// True longitude `raan + argp + nu`, in [0, 2 pi) (the in-plane phase).
    pub fn true_longitude_rad(&self) -> f64 {
        wrap_tau(self.raan_rad + self.argp_rad + self.nu_rad)
    }

    /// Specific orbital energy xi = -mu / (2 a), km^2/s^2.
    pub fn xi_km2_s2(&self, mu_km3_s2: f64) -> f64 {
        -mu_km3_s2 / (2.0 * self.a_km)
    }

    /// Periapsis radius, km.
    pub fn rp_km(&self) -> f64 {
        self.a_km * (1.0 - self.e)
    }

    /// Apoapsis radius, km (infinite for open orbits).
    pub fn ra_km(&self) -> f64 {
        if self.e < 1.0 {
            self.a_km * (1.0 + self.e)
        } else {
            f64::INFINITY
        }
    }

    /// Orbital period, s (infinite for open orbits).
    pub fn period_s(&self, mu_km3_s2: f64) -> f64 {
        if self.a_km > 0.0 && self.e < 1.0 {
            TAU * (self.a_km.powi(3) / mu_km3_s2).sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The singular cases that apply to these elements.
    pub fn shape(&self) -> OrbitShape {
        let circular = self.e < CIRCULAR_E;
        let equatorial = self.i_rad.abs() < EQUATORIAL_I_RAD
            || (self.i_rad - std::f64::consts::PI).abs() < EQUATORIAL_I_RAD;
        match (self.e >= 1.0, circular, equatorial) {
            (true, _, _) => OrbitShape::Hyperbolic,
            (false, true, true) => OrbitShape::CircularEquatorial,
            (false, true, false) => OrbitShape::CircularInclined,
            (false, false, true) => OrbitShape::EllipticEquatorial,
            (false, false, false) => OrbitShape::EllipticInclined,
        }
    }
}

/// Wraps an angle into [0, 2 pi).
pub fn wrap_tau(angle_rad: f64) -> f64 {
    let w = angle_rad.rem_euclid(TAU);
    if w >= TAU { 0.0 } else { w }
}

/// Position and velocity from classical elements (elliptic or hyperbolic).
pub fn elements_to_state(el: &Elements, mu_km3_s2: f64) -> Result<State, AstroError> {
    if !(mu_km3_s2 > 0.0) || !mu_km3_s2.is_finite() {
        return Err(AstroError::InvalidInput("mu must be positive"));
    }
    if !(el.e >= 0.0) || (el.e - 1.0).abs() < 1e-12 {
        return Err(AstroError::InvalidInput(
            "eccentricity must be >= 0 and not 1",
        ));
    }
    if el.e < 1.0 && !(el.a_km > 0.0) || el.e > 1.0 && !(el.a_km < 0.0) {
        return Err(AstroError::InvalidInput(
            "a must be > 0 for ellipses and < 0 for hyperbolas",
        ));
    }
    let p_km = el.a_km * (1.0 - el.e * el.e);
    let (s_nu, c_nu) = el.nu_rad.sin_cos();
    let denom = 1.0 + el.e * c_nu;
    if !(denom > 0.0) {
        return Err(AstroError::InvalidInput(
            "true anomaly beyond the hyperbola's asymptote",
        ));
    }
    let r = p_km / denom;
    let vp = (mu_km3_s2 / p_km).sqrt();
    let r_pf = [r * c_nu, r * s_nu];
    let v_pf = [-vp * s_nu, vp * (el.e + c_nu)];
    let (so, co) = el.raan_rad.sin_cos();
    let (si, ci) = el.i_rad.sin_cos();
    let (sw, cw) = el.argp_rad.sin_cos();
    // Columns of the perifocal-to-inertial rotation R3(-raan) R1(-i) R3(-argp).
    let p_hat = Vec3::new(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si);
    let q_hat = Vec3::new(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si);
    Ok(State {
        r_km: p_hat * r_pf[0] + q_hat * r_pf[1],
        v_km_s: p_hat * v_pf[0] + q_hat * v_pf[1],
    })
}

/// Signed angle from `from` to `to` measured about the unit axis `axis`, in [0, 2 pi).
fn angle_about(from: &Vec3, to: &Vec3, axis: &Vec3) -> f64 {
    wrap_tau(from.cross(to).dot(axis).atan2(from.dot(to)))
}

/// The in-plane shape of the orbit through `state`: what [`state_to_elements`] and
/// [`state_to_shape`] share.
struct Shape {
    a_km: f64,
    e: f64,
    e_vec: Vec3,
    h: Vec3,
    h_norm: f64,
}

fn shape(state: &State, mu_km3_s2: f64) -> Result<Shape, AstroError> {
    let r = &state.r_km;
    let v = &state.v_km_s;
    let r_km = r.norm();
    let h = r.cross(v);
    let h_norm = h.norm();
    if !(r_km > 0.0) || !(h_norm > 0.0) || !r_km.is_finite() || !h_norm.is_finite() {
        return Err(AstroError::InvalidInput(
            "state with zero radius or rectilinear motion",
        ));
    }
    let energy = 0.5 * v.norm_squared() - mu_km3_s2 / r_km;
    let e_vec = (r * (v.norm_squared() - mu_km3_s2 / r_km) - v * r.dot(v)) / mu_km3_s2;
    Ok(Shape {
        a_km: -mu_km3_s2 / (2.0 * energy),
        e: e_vec.norm(),
        e_vec,
        h,
        h_norm,
    })
}

/// The size and shape of the orbit through `state` (its `a_km` and `e` bit for bit those
/// of [`state_to_elements`]) as elements whose angles are zero, computed without
/// trigonometry: for what reads only the size and shape (energy, apsides, period).
pub fn state_to_shape(state: &State, mu_km3_s2: f64) -> Result<Elements, AstroError> {
    let s = shape(state, mu_km3_s2)?;
    Ok(Elements {
        a_km: s.a_km,
        e: s.e,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    })
}

/// Classical elements from position and velocity, with the singular cases resolved
/// as [`OrbitShape`] documents.
pub fn state_to_elements(state: &State, mu_km3_s2: f64) -> Result<Elements, AstroError> {
    let Shape {
        a_km,
        e,
        e_vec,
        h,
        h_norm,
    } = shape(state, mu_km3_s2)?;
    let r = &state.r_km;
    let h_hat = h / h_norm;
    let i_rad = (h_hat.z.clamp(-1.0, 1.0)).acos();
    let node = Vec3::new(-h.y, h.x, 0.0);
    let equatorial = node.norm() < EQUATORIAL_I_RAD * h_norm;
    let circular = e < CIRCULAR_E;
    let x_hat = Vec3::x();
    let (raan_rad, node_hat) = if equatorial {
        (0.0, x_hat)
    } else {
        let n_hat = node.normalize();
        (wrap_tau(n_hat.y.atan2(n_hat.x)), n_hat)
    };
    let (argp_rad, nu_rad) = if circular {
        (0.0, angle_about(&node_hat, r, &h_hat))
    } else {
        (
            angle_about(&node_hat, &e_vec, &h_hat),
            angle_about(&e_vec, r, &h_hat),
        )
    };
    Ok(Elements {
        a_km,
        e,
        i_rad,
        raan_rad,
        argp_rad,
        nu_rad,
    })
}
