//! Design tools of thesis section 4.2: Hohmann time of flight and burns, the phasing
//! wait, and the three station spacing strategies.

use super::AstroError;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Mean motion sqrt(mu / a^3), rad/s.
pub fn mean_motion_rad_s(a_km: f64, mu_km3_s2: f64) -> f64 {
    (mu_km3_s2 / (a_km * a_km * a_km)).sqrt()
}

/// Time of flight of the Hohmann half-ellipse between radii `a1_km` and `a2_km`, s.
pub fn hohmann_tof_s(a1_km: f64, a2_km: f64, mu_km3_s2: f64) -> f64 {
    let a_t = 0.5 * (a1_km + a2_km);
    PI * (a_t * a_t * a_t / mu_km3_s2).sqrt()
}

/// Departure burn of a Hohmann transfer from a circular orbit of radius `r1_km` toward
/// radius `r2_km` (thesis eq. 16, signed: negative when descending), km/s.
pub fn hohmann_departure_dv_km_s(r1_km: f64, r2_km: f64, mu_km3_s2: f64) -> f64 {
    (mu_km3_s2 / r1_km).sqrt() * ((2.0 * r2_km / (r1_km + r2_km)).sqrt() - 1.0)
}

/// Arrival burn of a Hohmann transfer from `r1_km` circularizing at `r2_km` (thesis
/// eq. 17, signed), km/s.
pub fn hohmann_arrival_dv_km_s(r1_km: f64, r2_km: f64, mu_km3_s2: f64) -> f64 {
    (mu_km3_s2 / r2_km).sqrt() * (1.0 - (2.0 * r1_km / (r1_km + r2_km)).sqrt())
}

/// Synodic period of two orbits with mean motions `n_a` and `n_b`, s (None if equal).
pub fn synodic_period_s(n_a_rad_s: f64, n_b_rad_s: f64) -> Option<f64> {
    let dn = n_b_rad_s - n_a_rad_s;
    (dn != 0.0 && dn.is_finite()).then(|| TAU / dn.abs())
}

/// The smallest wait >= 0 after which leaving A (phase `theta_a_rad`, mean motion `n_a`)
/// on an arc of `tof_s` arrives at B (phase `theta_b_rad`, mean motion `n_b`) 180 deg
/// from the departure point (thesis eqs. 14-15, taken modulo the synodic period).
pub fn phasing_wait_s(
    theta_a_rad: f64,
    n_a_rad_s: f64,
    theta_b_rad: f64,
    n_b_rad_s: f64,
    tof_s: f64,
) -> Result<f64, AstroError> {
    let synodic = synodic_period_s(n_a_rad_s, n_b_rad_s).ok_or(AstroError::InvalidInput(
        "stations with equal periods have no phasing wait",
    ))?;
    let tw = (PI - theta_b_rad + theta_a_rad - n_b_rad_s * tof_s) / (n_b_rad_s - n_a_rad_s);
    let w = tw.rem_euclid(synodic);
    Ok(if w >= synodic { 0.0 } else { w })
}

/// How a network's radii are chosen (thesis 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SpacingStrategy {
    /// Equal steps in radius from `first_km` to `last_km`.
    EqualRadius {
        /// Innermost radius, km.
        first_km: f64,
        /// Outermost radius, km.
        last_km: f64,
    },
    /// Equal steps in specific energy xi = -mu / (2 a) from `first_km` to `last_km`.
    EqualEnergy {
        /// Innermost radius, km.
        first_km: f64,
        /// Outermost radius, km.
        last_km: f64,
    },
    /// Each next radius such that the Hohmann departure burn equals `dv_km_s`.
    EqualDepartureDv {
        /// Innermost radius, km.
        first_km: f64,
        /// Design departure burn, km/s.
        dv_km_s: f64,
    },
}

/// The radii of `count` stations spaced by `strategy`, innermost first, km.
pub fn space_stations(
    strategy: SpacingStrategy,
    count: usize,
    mu_km3_s2: f64,
) -> Result<Vec<f64>, AstroError> {
    if count < 2 {
        return Err(AstroError::InvalidInput(
            "a network needs at least two stations",
        ));
    }
    let steps = (count - 1) as f64;
    let radii = match strategy {
        SpacingStrategy::EqualRadius { first_km, last_km } => {
            check_pair(first_km, last_km)?;
            (0..count)
                .map(|k| first_km + (last_km - first_km) * k as f64 / steps)
                .collect()
        }
        SpacingStrategy::EqualEnergy { first_km, last_km } => {
            check_pair(first_km, last_km)?;
            let xi0 = -mu_km3_s2 / (2.0 * first_km);
            let xi1 = -mu_km3_s2 / (2.0 * last_km);
            (0..count)
                .map(|k| {
                    if k + 1 == count {
                        last_km
                    } else {
                        -mu_km3_s2 / (2.0 * (xi0 + (xi1 - xi0) * k as f64 / steps))
                    }
                })
                .collect()
        }
        SpacingStrategy::EqualDepartureDv { first_km, dv_km_s } => {
            if !(first_km > 0.0) || !(dv_km_s > 0.0) {
                return Err(AstroError::InvalidInput(
                    "first radius and delta-v must be positive",
                ));
            }
            let mut radii = vec![first_km];
            for _ in 1..count {
                let r = *radii.last().expect("radii starts non-empty");
                // sqrt(2x / (1 + x)) = 1 + dv / v_circ  =>  x = k / (2 - k).
                let k = (1.0 + dv_km_s / (mu_km3_s2 / r).sqrt()).powi(2);
                if k >= 2.0 {
                    return Err(AstroError::InvalidInput(
                        "the design delta-v reaches escape before the last station",
                    ));
                }
                radii.push(r * k / (2.0 - k));
            }
            radii
        }
    };
    Ok(radii)
}

fn check_pair(first_km: f64, last_km: f64) -> Result<(), AstroError> {
    if first_km > 0.0 && last_km > first_km && last_km.is_finite() {
        Ok(())
    } else {
        Err(AstroError::InvalidInput(
            "radii must be positive and increasing",
        ))
    }
}
