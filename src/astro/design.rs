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
    phasing_wait_for_angle_s(theta_a_rad, n_a_rad_s, theta_b_rad, n_b_rad_s, tof_s, PI)
}

/// [`phasing_wait_s`] for an arc that arrives `angle_rad` ahead of its departure point.
pub fn phasing_wait_for_angle_s(
    theta_a_rad: f64,
    n_a_rad_s: f64,
    theta_b_rad: f64,
    n_b_rad_s: f64,
    tof_s: f64,
    angle_rad: f64,
) -> Result<f64, AstroError> {
    let synodic = synodic_period_s(n_a_rad_s, n_b_rad_s).ok_or(AstroError::InvalidInput(
        "stations with equal periods have no phasing wait",
    ))?;
    let tw = (angle_rad - theta_b_rad + theta_a_rad - n_b_rad_s * tof_s) / (n_b_rad_s - n_a_rad_s);
    let w = tw.rem_euclid(synodic);
    Ok(if w >= synodic { 0.0 } else { w })
}

/// The time of flight of the throw along (raising) or against (lowering) the motion of a
/// circular orbit of radius `r1_km` that reaches radius `r2_km` after turning `angle_rad`
/// (< pi: a little faster than the Hohmann throw, which turns pi), s; None where no such
/// throw exists. The throw's speed is found by bisection on [`tangential_transfer`]'s
/// angle, which falls as the speed grows.
pub fn tangential_tof_for_angle_s(
    r1_km: f64,
    r2_km: f64,
    angle_rad: f64,
    mu_km3_s2: f64,
) -> Option<f64> {
    if !(angle_rad > 0.0 && angle_rad < PI) {
        return None;
    }
    let v1 = (mu_km3_s2 / r1_km).sqrt();
    let hohmann = hohmann_departure_dv_km_s(r1_km, r2_km, mu_km3_s2).abs();
    let mut lo = hohmann * (1.0 + 1e-12);
    let mut hi = lo;
    // Widen until the angle falls below the target (lowering: below the orbit's speed).
    loop {
        hi *= 2.0;
        if r2_km < r1_km && hi >= v1 {
            hi = v1 * (1.0 - 1e-12);
            break;
        }
        match tangential_transfer(r1_km, r2_km, hi, mu_km3_s2) {
            Some((_, a)) if a < angle_rad => break,
            Some(_) if hi < 1e3 * v1 => lo = hi,
            _ => return None,
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match tangential_transfer(r1_km, r2_km, mid, mu_km3_s2) {
            Some((_, a)) if a > angle_rad => lo = mid,
            Some(_) => hi = mid,
            None => lo = mid,
        }
    }
    let (tof, angle) = tangential_transfer(r1_km, r2_km, hi, mu_km3_s2)?;
    ((angle - angle_rad).abs() < 1e-9).then_some(tof)
}

/// A throw at relative speed `dv_km_s` along (raising) or against (lowering) the motion
/// of a circular orbit of radius `r1_km`: its time of flight to radius `r2_km` (the first
/// crossing) and the angle it turns, rad. None when the throw cannot reach `r2_km` (its
/// apoapsis or periapsis falls short: `dv_km_s` is below the Hohmann delta-v) or, when
/// lowering, is faster than the orbit itself.
pub fn tangential_transfer(
    r1_km: f64,
    r2_km: f64,
    dv_km_s: f64,
    mu_km3_s2: f64,
) -> Option<(f64, f64)> {
    if !(dv_km_s > 0.0) || !(r1_km > 0.0) || !(r2_km > 0.0) || r1_km == r2_km {
        return None;
    }
    let v1 = (mu_km3_s2 / r1_km).sqrt();
    let raising = r2_km > r1_km;
    let v = if raising { v1 + dv_km_s } else { v1 - dv_km_s };
    if !(v > 0.0) {
        return None;
    }
    let h = r1_km * v;
    let p = h * h / mu_km3_s2;
    // The throw leaves at periapsis (raising) or apoapsis (lowering).
    let e = (r1_km * v * v / mu_km3_s2 - 1.0).abs();
    let cos_nu = if e > 0.0 {
        (p / r2_km - 1.0) / e
    } else {
        return None;
    };
    if !(-1.0..=1.0).contains(&cos_nu) {
        return None;
    }
    let nu = cos_nu.acos();
    // Time from periapsis to true anomaly `nu` (0 <= nu <= pi).
    let from_periapsis = |nu: f64| -> f64 {
        let half = (nu / 2.0).tan();
        if (e - 1.0).abs() < 1e-12 {
            // Barker's equation.
            0.5 * (p * p * p / mu_km3_s2).sqrt() * (half + half * half * half / 3.0)
        } else if e < 1.0 {
            let a = p / (1.0 - e * e);
            let ea = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * half).atan();
            (ea - e * ea.sin()) / (mu_km3_s2 / (a * a * a)).sqrt()
        } else {
            let a = p / (e * e - 1.0);
            let ha = 2.0 * (((e - 1.0) / (e + 1.0)).sqrt() * half).atanh();
            (e * ha.sinh() - ha) / (mu_km3_s2 / (a * a * a)).sqrt()
        }
    };
    if raising {
        Some((from_periapsis(nu), nu))
    } else {
        // From apoapsis down to the crossing before periapsis.
        let a = p / (1.0 - e * e);
        let half_period = PI * (a * a * a / mu_km3_s2).sqrt();
        Some((half_period - from_periapsis(nu), PI - nu))
    }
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

#[cfg(test)]
mod tangential {
    use super::*;

    const MU: f64 = 398_600.441_8;

    #[test]
    fn a_throw_short_of_half_a_revolution_turns_the_angle_asked() {
        for (r1, r2) in [(8000.0, 8400.0), (9000.0, 8500.0), (6778.0, 6978.0)] {
            for deg in [175.0_f64, 170.0, 150.0] {
                let tof = tangential_tof_for_angle_s(r1, r2, deg.to_radians(), MU).unwrap();
                // The same throw flown by Kepler's equation: tangential from r1 at the
                // speed whose flight lasts tof reaches r2 at the angle.
                let h = hohmann_tof_s(r1, r2, MU);
                assert!(tof < h, "{r1} {r2} {deg}: {tof} >= {h}");
                let v1 = (MU / r1).sqrt();
                let mut found = None;
                let (mut lo, mut hi) = (0.0, 0.5 * v1);
                for _ in 0..200 {
                    let dv = 0.5 * (lo + hi);
                    match tangential_transfer(r1, r2, dv, MU) {
                        Some((t, a)) => {
                            found = Some(a);
                            if t > tof { lo = dv } else { hi = dv }
                        }
                        None => lo = dv,
                    }
                }
                let angle = found.unwrap();
                let s = crate::astro::State {
                    r_km: crate::astro::Vec3::new(r1, 0.0, 0.0),
                    v_km_s: crate::astro::Vec3::new(0.0, v1 + if r2 > r1 { hi } else { -hi }, 0.0),
                };
                let end = crate::astro::propagate(&s, tof, MU).unwrap();
                assert!((end.r_km.norm() - r2).abs() < 1e-6, "{r1} {r2} {deg}");
                let turned = end
                    .r_km
                    .y
                    .atan2(end.r_km.x)
                    .rem_euclid(std::f64::consts::TAU);
                assert!(
                    (turned - deg.to_radians()).abs() < 1e-7,
                    "{deg}: {turned} {angle}"
                );
            }
        }
        assert!(tangential_tof_for_angle_s(8000.0, 8400.0, PI, MU).is_none());
    }

    #[test]
    fn at_the_hohmann_delta_v_it_is_the_hohmann_transfer() {
        for (r1, r2) in [(8946.5, 12239.0), (49653.0, 27828.0)] {
            let dv = hohmann_departure_dv_km_s(r1, r2, MU).abs() * (1.0 + 1e-12);
            let (tof, angle) = tangential_transfer(r1, r2, dv, MU).unwrap();
            assert!(
                (tof / hohmann_tof_s(r1, r2, MU) - 1.0).abs() < 1e-4,
                "{r1} -> {r2}: {tof}"
            );
            assert!((angle - PI).abs() < 1e-4, "{angle}");
            // Below it, the throw falls short.
            assert!(tangential_transfer(r1, r2, dv * 0.99, MU).is_none());
        }
    }

    #[test]
    fn a_faster_throw_arrives_sooner_and_the_arc_ends_on_the_target_radius() {
        let (r1, r2) = (8946.5, 12239.0);
        let dv = hohmann_departure_dv_km_s(r1, r2, MU) + 0.2;
        let (tof, angle) = tangential_transfer(r1, r2, dv, MU).unwrap();
        assert!(tof < hohmann_tof_s(r1, r2, MU) && angle < PI);
        // Propagated by Kepler from the throw, the payload is at r2 after tof, `angle` on.
        let s0 = crate::astro::State {
            r_km: crate::astro::Vec3::new(r1, 0.0, 0.0),
            v_km_s: crate::astro::Vec3::new(0.0, (MU / r1).sqrt() + dv, 0.0),
        };
        let s = crate::astro::propagate(&s0, tof, MU).unwrap();
        assert!((s.r_km.norm() - r2).abs() < 1e-6, "{}", s.r_km.norm());
        assert!((s.r_km.y.atan2(s.r_km.x) - angle).abs() < 1e-9);
        // A hyperbolic throw too.
        let (tof, _) = tangential_transfer(r1, 40_000.0, 3.5, MU).unwrap();
        let s0 = crate::astro::State {
            v_km_s: crate::astro::Vec3::new(0.0, (MU / r1).sqrt() + 3.5, 0.0),
            ..s0
        };
        let s = crate::astro::propagate(&s0, tof, MU).unwrap();
        assert!((s.r_km.norm() - 40_000.0).abs() < 1e-5, "{}", s.r_km.norm());
    }

    #[test]
    fn lowering_turns_the_other_half() {
        let (r1, r2) = (27828.0, 17719.0);
        let dv = hohmann_departure_dv_km_s(r1, r2, MU).abs() + 0.1;
        let (tof, angle) = tangential_transfer(r1, r2, dv, MU).unwrap();
        let s0 = crate::astro::State {
            r_km: crate::astro::Vec3::new(r1, 0.0, 0.0),
            v_km_s: crate::astro::Vec3::new(0.0, (MU / r1).sqrt() - dv, 0.0),
        };
        let s = crate::astro::propagate(&s0, tof, MU).unwrap();
        assert!((s.r_km.norm() - r2).abs() < 1e-6, "{}", s.r_km.norm());
        assert!((s.r_km.y.atan2(s.r_km.x) - angle).abs() < 1e-9, "{angle}");
        assert!(
            tangential_transfer(r1, r2, 10.0, MU).is_none(),
            "faster than the orbit"
        );
    }
}
