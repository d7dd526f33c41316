//! Impulsive manoeuvres: two-impulse apse-to-apse transfers between coplanar or nearly
//! coplanar orbits (any plane change folded into the burn at the larger radius), and the
//! rocket equation.

use super::{AstroError, State, Vec3};
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2 (the definition of specific impulse in seconds).
pub const G0_M_S2: f64 = 9.80665;

/// Propellant to give `dv_km_s` to a vehicle of `mass_kg` (before the burn), kg:
/// m (1 - exp(-dv / (g0 Isp))).
pub fn propellant_spent_kg(mass_kg: f64, dv_km_s: f64, isp_s: f64) -> f64 {
    mass_kg * (1.0 - (-dv_km_s * 1e3 / (G0_M_S2 * isp_s)).exp())
}

/// Propellant a vehicle must carry to give itself `dv_km_s` and end at `dry_kg`, kg:
/// m_dry (exp(dv / (g0 Isp)) - 1).
pub fn propellant_carried_kg(dry_kg: f64, dv_km_s: f64, isp_s: f64) -> f64 {
    dry_kg * ((dv_km_s * 1e3 / (G0_M_S2 * isp_s)).exp() - 1.0)
}

/// Which apse of an orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Apse {
    /// The periapsis.
    Periapsis,
    /// The apoapsis.
    Apoapsis,
}

/// A two-impulse transfer from one orbit to another with the same line of apsides (the
/// phase and the orientation of the apsides are left free).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ApseTransfer {
    /// Where on the present orbit the first burn is.
    pub first: Apse,
    /// Radius of the first burn, km.
    pub r1_km: f64,
    /// Radius of the second burn (an apse of the target orbit), km.
    pub r2_km: f64,
    /// The target orbit's other apse, km (it ends up where the first burn was).
    pub r_other_km: f64,
    /// First burn, km/s.
    pub dv1_km_s: f64,
    /// Second burn, km/s.
    pub dv2_km_s: f64,
    /// Plane change folded into the burn at the larger radius, rad.
    pub plane_change_rad: f64,
}

impl ApseTransfer {
    /// Both burns, km/s.
    pub fn dv_km_s(&self) -> f64 {
        self.dv1_km_s + self.dv2_km_s
    }

    /// Time from the first burn to the second: half the transfer orbit's period, s.
    pub fn coast_s(&self, mu_km3_s2: f64) -> f64 {
        let a = 0.5 * (self.r1_km + self.r2_km);
        std::f64::consts::PI * (a.powi(3) / mu_km3_s2).sqrt()
    }
}

/// Speed at radius `r_km` on the orbit with apses `r_km` and `r_opp_km` (vis-viva), km/s.
pub fn apse_speed_km_s(r_km: f64, r_opp_km: f64, mu_km3_s2: f64) -> f64 {
    (2.0 * mu_km3_s2 * r_opp_km / (r_km * (r_km + r_opp_km))).sqrt()
}

/// One tangential burn from speed `v1` to `v2` with a plane change `di_rad`, km/s.
fn burn_km_s(v1: f64, v2: f64, di_rad: f64) -> f64 {
    if di_rad == 0.0 {
        (v2 - v1).abs()
    } else {
        (v1 * v1 + v2 * v2 - 2.0 * v1 * v2 * di_rad.cos())
            .max(0.0)
            .sqrt()
    }
}

/// The cheapest apse-to-apse transfer from the orbit with apses (`rp_km`, `ra_km`) to the
/// one with apses (`target_rp_km`, `target_ra_km`), with `plane_change_rad` folded into
/// the burn at the larger radius (the first of [`apse_transfers`]).
pub fn cheapest_apse_transfer(
    current: (f64, f64),
    target: (f64, f64),
    plane_change_rad: f64,
    mu_km3_s2: f64,
) -> Result<ApseTransfer, AstroError> {
    Ok(apse_transfers(current, target, plane_change_rad, mu_km3_s2)?[0])
}

/// Every apse-to-apse transfer from the orbit with apses (`rp_km`, `ra_km`) to the one
/// with apses (`target_rp_km`, `target_ra_km`), cheapest first: the first burn at either
/// apse of the present orbit, the second at either apse of the target (for a circular
/// target the pairs differ only in where the first burn is).
pub fn apse_transfers(
    (rp_km, ra_km): (f64, f64),
    (target_rp_km, target_ra_km): (f64, f64),
    plane_change_rad: f64,
    mu_km3_s2: f64,
) -> Result<Vec<ApseTransfer>, AstroError> {
    let ok = |r: f64| r.is_finite() && r > 0.0;
    if !(ok(rp_km) && ok(ra_km) && ok(target_rp_km) && ok(target_ra_km)) {
        return Err(AstroError::InvalidInput(
            "apse-to-apse transfers need closed orbits with positive apse radii",
        ));
    }
    if !plane_change_rad.is_finite() {
        return Err(AstroError::InvalidInput("the plane change is not finite"));
    }
    let mut all = Vec::with_capacity(4);
    for (first, r1, r1_opp) in [
        (Apse::Periapsis, rp_km, ra_km),
        (Apse::Apoapsis, ra_km, rp_km),
    ] {
        for (r2, r_other) in [(target_rp_km, target_ra_km), (target_ra_km, target_rp_km)] {
            // At r1: from the present orbit to the transfer orbit (apses r1, r2); at r2:
            // from the transfer orbit to the target (apses r2, r_other).
            let di1 = if r1 >= r2 { plane_change_rad } else { 0.0 };
            let di2 = plane_change_rad - di1;
            let dv1 = burn_km_s(
                apse_speed_km_s(r1, r1_opp, mu_km3_s2),
                apse_speed_km_s(r1, r2, mu_km3_s2),
                di1,
            );
            let dv2 = burn_km_s(
                apse_speed_km_s(r2, r1, mu_km3_s2),
                apse_speed_km_s(r2, r_other, mu_km3_s2),
                di2,
            );
            all.push(ApseTransfer {
                first,
                r1_km: r1,
                r2_km: r2,
                r_other_km: r_other,
                dv1_km_s: dv1,
                dv2_km_s: dv2,
                plane_change_rad,
            });
        }
    }
    // Stable: on a tie (a circular target) the burn at the periapsis comes first.
    all.sort_by(|a, b| a.dv_km_s().total_cmp(&b.dv_km_s()));
    Ok(all)
}

/// The state after a tangential burn at `s` that makes the present radius an apse of an
/// orbit whose other apse is `r_opp_km`, in the plane normal to `plane` (the present
/// plane when None): the velocity becomes horizontal, of the vis-viva speed.
pub fn apse_burn(s: &State, r_opp_km: f64, plane: Option<Vec3>, mu_km3_s2: f64) -> State {
    let r = s.r_km.norm();
    let h = plane.unwrap_or_else(|| s.r_km.cross(&s.v_km_s));
    let dir = h.cross(&s.r_km).normalize();
    State {
        r_km: s.r_km,
        v_km_s: dir * apse_speed_km_s(r, r_opp_km, mu_km3_s2),
    }
}

/// The angle between the planes of two states' orbits, rad.
pub fn plane_angle_rad(a: &State, b: &State) -> f64 {
    let (ha, hb) = (a.r_km.cross(&a.v_km_s), b.r_km.cross(&b.v_km_s));
    // atan2 of |a x b| and a . b keeps small angles accurate.
    ha.cross(&hb).norm().atan2(ha.dot(&hb))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MU: f64 = 3.986e5;

    #[test]
    fn a_hohmann_transfer_between_circles() {
        // 7000 -> 42164 km: the textbook values from vis-viva.
        let t = cheapest_apse_transfer((7000.0, 7000.0), (42164.0, 42164.0), 0.0, MU).unwrap();
        let v1 = (MU / 7000.0_f64).sqrt();
        let a = (7000.0 + 42164.0) / 2.0;
        let vp = (MU * (2.0 / 7000.0 - 1.0 / a)).sqrt();
        let va = (MU * (2.0 / 42164.0 - 1.0 / a)).sqrt();
        let v2 = (MU / 42164.0_f64).sqrt();
        assert!((t.dv1_km_s - (vp - v1)).abs() < 1e-12);
        assert!((t.dv2_km_s - (v2 - va)).abs() < 1e-12);
    }

    #[test]
    fn an_orbit_already_on_target_needs_nothing() {
        let t = cheapest_apse_transfer((8000.0, 9000.0), (8000.0, 9000.0), 0.0, MU).unwrap();
        assert!(t.dv_km_s() < 1e-12, "{t:?}");
    }

    #[test]
    fn the_rocket_equation_both_ways() {
        // 1 km/s at 3000 s: exp(-1000 / 29419.95) = 0.966580...
        let spent = propellant_spent_kg(1000.0, 1.0, 3000.0);
        assert!((spent - 1000.0 * (1.0 - (-1000.0 / 29419.95_f64).exp())).abs() < 1e-9);
        let carried = propellant_carried_kg(10.0, 1.0, 300.0);
        assert!((carried - 10.0 * ((1000.0 / 2941.995_f64).exp() - 1.0)).abs() < 1e-9);
    }

    #[test]
    fn bad_orbits_are_errors() {
        assert!(
            cheapest_apse_transfer((7000.0, f64::INFINITY), (7000.0, 7000.0), 0.0, MU).is_err()
        );
        assert!(cheapest_apse_transfer((-1.0, 7000.0), (7000.0, 7000.0), 0.0, MU).is_err());
    }
}
