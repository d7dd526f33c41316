//! A tether's tip in the dispersion's walks: the arm as planned at a toss or a catch, the
//! point a catch is measured from, and how the errors of a toss and a deviation of the
//! centre of mass and spin move the tip.
//!
//! The arm keeps the plan's direction at every tip event (the operator's rephasing holds
//! it there) and its rate is the plan's plus what the sample's catches changed: a catch's
//! residual closing velocity turns the rigid body (angular momentum about the new centre
//! of mass), and that spin carries into the tether's later tosses and catches, unless the
//! tether has a motor (`spin_power`), which restores the plan's spin after each event.

use super::DispersionSpec;
use crate::astro::tether::{Arm, Pointing};
use crate::astro::{State, Vec3};
use crate::engine::hop::arm_of;
use crate::engine::scenario::Scenario;
use crate::engine::solution::EventRecord;
use crate::engine::uncertainty::{Envelope, ThrowErrors};

/// The arm at one tip event as planned.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tip {
    /// Where the arm points, as planned.
    pub pointing: Pointing,
    /// The arm just before, spinning at the plan's rate.
    pub before: Arm,
    /// The arm just after, as planned.
    pub after: Arm,
    /// Whether a motor (`spin_power`) restores the plan's spin after the event, so that
    /// what the event changed of it does not carry into the tether's later ones.
    pub restored: bool,
}

impl Tip {
    /// The arm of event `rec`, if it happens at a tether's tip.
    pub fn of(scn: &Scenario, rec: &EventRecord) -> Option<Self> {
        let tr = rec.tether.as_ref()?;
        let spec = scn.stations.get(rec.event.station)?;
        Some(Self {
            pointing: Pointing {
                arm: tr.arm_unit,
                axis: tr.axis_unit,
            },
            before: arm_of(spec, rec.event.station_mass_before_kg, tr.spin_minus_rad_s)?,
            after: arm_of(spec, rec.event.station_mass_after_kg, tr.spin_rad_s)?,
            restored: spec
                .tether
                .as_ref()
                .is_some_and(|t| t.spin_power_w.is_some()),
        })
    }

    /// The arm's unit direction, centre of mass to tip.
    pub fn u(&self) -> Vec3 {
        self.pointing.arm
    }

    /// The tip's unit direction of motion about the centre of mass: axis x arm.
    pub fn t(&self) -> Vec3 {
        self.pointing.axis.cross(&self.pointing.arm)
    }

    /// The arm just before, km.
    pub fn arm_km(&self) -> f64 {
        self.before.tip_radius_km()
    }

    /// The spin just before, as planned, rad/s.
    pub fn spin_rad_s(&self) -> f64 {
        self.before.spin_rad_s
    }

    /// The arm before spinning `dw_rad_s` faster than planned.
    pub fn spun(&self, dw_rad_s: f64) -> Arm {
        Arm {
            spin_rad_s: self.before.spin_rad_s + dw_rad_s,
            ..self.before
        }
    }

    /// The tip's planned state, the centre of mass at `centre`.
    pub fn tip_at(&self, centre: &State) -> State {
        self.before.tip(centre, &self.pointing)
    }

    /// A catch's map of the spin: the spin after deviates by `carry` times the deviation
    /// before plus `gain` times the payload's velocity deviation less the centre's, along
    /// `t()`: the rigid body's angular momentum about the new centre of mass,
    /// I_a w_a = I_b w_b + mu R t . (v_p - v_c), mu the two bodies' reduced mass.
    pub fn catch_spin_maps(&self, payload_kg: f64) -> (f64, f64) {
        let (m_c, m_a) = (self.before.mass_kg(), self.after.mass_kg());
        let reduced_kg = payload_kg * m_c / m_a;
        let i_a = self.after.inertia_kg_km2();
        (
            self.before.inertia_kg_km2() / i_a,
            reduced_kg * self.arm_km() / i_a,
        )
    }
}

/// The point a catch is measured from, as planned: a tether's tip, or an ideal station's
/// centre.
pub(super) fn catch_point_km(scn: &Scenario, rec: &EventRecord) -> Vec3 {
    match Tip::of(scn, rec) {
        Some(tip) => tip.tip_at(&rec.station_before).r_km,
        None => rec.station_before.r_km,
    }
}

/// The catch envelope at `station`: a tether's grapple, or the dispersion's.
pub(super) fn envelope_at(scn: &Scenario, spec: &DispersionSpec, station: usize) -> Envelope {
    match scn.stations.get(station).and_then(|s| s.tether.as_ref()) {
        Some(t) => t.catch,
        None => spec.envelope_of(station),
    }
}

/// The point-mass gravity at `r_km`, km/s^2: what a late release's tip and payload part
/// by (the perturbations' difference across an arm is some 1e-5 of it).
pub(super) fn point_gravity(mu_km3_s2: f64, r_km: &Vec3) -> Vec3 {
    -r_km * (mu_km3_s2 / r_km.norm().powi(3))
}

/// The payload's deviation at a toss, per unit Gaussian of each spin-state error, as
/// (position, velocity), with the payload's position `payload_r_km` and the gravity's
/// `mu_km3_s2`: a release `dt` late leaves the payload where the plan's would be then, its
/// velocity turned by the tip's centripetal acceleration and the gravity between centre
/// and tip; a spin error adds R dw along the tip's motion; a phase error moves the tip by
/// R dphi along it and turns its velocity by w R dphi inward; an arm error moves it dR
/// outward and adds w dR along its motion.
pub(super) fn toss_error_columns(
    tip: &Tip,
    errors: &ThrowErrors,
    centre_r_km: &Vec3,
    payload_r_km: &Vec3,
    mu_km3_s2: f64,
) -> TossColumns {
    let (u, t, r, w) = (tip.u(), tip.t(), tip.arm_km(), tip.spin_rad_s());
    let centripetal = u * (w * w * r);
    let apart = point_gravity(mu_km3_s2, centre_r_km) - point_gravity(mu_km3_s2, payload_r_km);
    TossColumns {
        release: (Vec3::zeros(), (apart - centripetal) * errors.release_s),
        spin: (Vec3::zeros(), t * (r * errors.spin_sigma_rad_s(w))),
        phase: (t * (r * errors.phase_rad), -u * (w * r * errors.phase_rad)),
        arm: (u * errors.arm_km, t * (w * errors.arm_km)),
    }
}

/// A toss's spin-state error columns: (position, velocity) deviation of the payload per
/// unit Gaussian.
pub(super) struct TossColumns {
    pub release: (Vec3, Vec3),
    pub spin: (Vec3, Vec3),
    pub phase: (Vec3, Vec3),
    pub arm: (Vec3, Vec3),
}
