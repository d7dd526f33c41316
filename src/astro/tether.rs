//! A rotating tether as a rigid arm: the control station at its root, the tether's mass at
//! its centroid, the grapple and every payload it holds at its tip, spinning in the orbital
//! plane about the system's centre of mass at a constant inertial rate. Its tip's state,
//! catches and tosses at the tip (by conservation of momentum and of angular momentum about
//! the centre of mass), and its loads: the tip's acceleration, the grapple's tension, the
//! cross-section and least tether mass a material needs, the catch window.

use super::manoeuvre::G0_M_S2;
use super::{State, Vec3};
use serde::{Deserialize, Serialize};

/// What a tether is made of, fixed for the mission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TetherMake {
    /// Root to tip, km.
    pub length_km: f64,
    /// The tether's own mass, kg.
    pub tether_kg: f64,
    /// Its centroid's distance from the root, km (L/2 for a uniform tether, nearer the
    /// root for a tapered one).
    pub centroid_km: f64,
    /// The grapple at the tip, kg.
    pub grapple_kg: f64,
}

/// A tether's material: what bounds its loads and its least mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Ultimate tensile strength, Pa.
    pub strength_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Safety factor (at least 1).
    pub safety: f64,
}

impl Material {
    /// The characteristic velocity V_c = sqrt(2 sigma_u / (f rho)), km/s.
    pub fn characteristic_velocity_km_s(&self) -> f64 {
        (2.0 * self.strength_pa / (self.safety * self.density_kg_m3)).sqrt() * 1e-3
    }

    /// The cross-section a tension of `tension_n` needs, m^2: S = f T / sigma_u (thesis
    /// eq. 11 with the safety factor).
    pub fn cross_section_m2(&self, tension_n: f64) -> f64 {
        self.safety * tension_n / self.strength_pa
    }

    /// The least mass of a tapered tether whose tip, holding `tip_kg`, moves at
    /// `tip_speed_km_s` (Moravec): m_tip sqrt(pi) VR exp(VR^2) erf(VR), VR = v_tip / V_c.
    pub fn least_tether_kg(&self, tip_kg: f64, tip_speed_km_s: f64) -> f64 {
        let vr = tip_speed_km_s / self.characteristic_velocity_km_s();
        tip_kg * std::f64::consts::PI.sqrt() * vr * (vr * vr).exp() * crate::astro::erf::erf(vr)
    }
}

/// The arm at an instant: its make, the mass at its root, what its tip holds and its spin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    /// The tether.
    pub make: TetherMake,
    /// The control station with its ballast, at the root, kg.
    pub root_kg: f64,
    /// The payloads the grapple holds, kg.
    pub held_kg: f64,
    /// The spin rate, rad/s (positive; its sense is the spin axis's).
    pub spin_rad_s: f64,
}

/// What a catch at the tip did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catch {
    /// The arm after, holding the payload (its spin changed by a residual closing
    /// velocity's angular momentum).
    pub arm: Arm,
    /// The new centre of mass's state.
    pub centre: State,
    /// The payload's position less the tip's, km.
    pub miss_km: Vec3,
    /// The payload's velocity less the tip's, km/s.
    pub closing_km_s: Vec3,
}

/// What a toss from the tip did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Toss {
    /// The arm after, without the payload.
    pub arm: Arm,
    /// The new centre of mass's state.
    pub centre: State,
    /// The payload's state as it leaves: the tip's.
    pub payload: State,
}

/// Where the arm points: its unit direction from the centre of mass to the tip, and the
/// unit spin axis (the orbit's normal for a prograde spin, its opposite for a retrograde
/// one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointing {
    /// Centre of mass to tip, unit.
    pub arm: Vec3,
    /// The spin axis, unit.
    pub axis: Vec3,
}

impl Pointing {
    /// The arm at `phase_rad` from the local vertical of the centre of mass at `centre`,
    /// turned in the spin's sense (0: the tip straight up, the top of the swing; pi: the
    /// bottom), spinning about the orbit's normal (`prograde`) or against it.
    pub fn at_phase(centre: &State, phase_rad: f64, prograde: bool) -> Self {
        let up = centre.r_km.normalize();
        let normal = centre.r_km.cross(&centre.v_km_s).normalize();
        let axis = if prograde { normal } else { -normal };
        let ahead = axis.cross(&up);
        let (sin, cos) = phase_rad.sin_cos();
        Self {
            arm: up * cos + ahead * sin,
            axis,
        }
    }

    /// The arm's phase from the local vertical of `centre`, in the spin's sense, in
    /// [0, 2 pi).
    pub fn phase_rad(&self, centre: &State) -> f64 {
        let up = centre.r_km.normalize();
        let ahead = self.axis.cross(&up);
        self.arm
            .dot(&ahead)
            .atan2(self.arm.dot(&up))
            .rem_euclid(std::f64::consts::TAU)
    }

    /// The arm `dt_s` later, turned by the spin `spin_rad_s` about the axis.
    pub fn turned(&self, spin_rad_s: f64, dt_s: f64) -> Self {
        let (s, c) = (spin_rad_s * dt_s).sin_cos();
        Self {
            arm: self.arm * c + self.axis.cross(&self.arm) * s,
            axis: self.axis,
        }
    }
}

impl Arm {
    /// The whole system's mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.root_kg + self.make.tether_kg + self.make.grapple_kg + self.held_kg
    }

    /// The centre of mass's distance from the root, km:
    /// (m_t c + (m_g + sum m_p) L) / M.
    pub fn centre_from_root_km(&self) -> f64 {
        let m = &self.make;
        (m.tether_kg * m.centroid_km + (m.grapple_kg + self.held_kg) * m.length_km) / self.mass_kg()
    }

    /// The tip's distance from the centre of mass, km: R = L - x_cm.
    pub fn tip_radius_km(&self) -> f64 {
        self.make.length_km - self.centre_from_root_km()
    }

    /// The tip's speed about the centre of mass, km/s: w R.
    pub fn tip_speed_km_s(&self) -> f64 {
        self.spin_rad_s * self.tip_radius_km()
    }

    /// The tip's acceleration about the centre of mass, km/s^2: w^2 R.
    pub fn tip_accel_km_s2(&self) -> f64 {
        self.spin_rad_s * self.spin_rad_s * self.tip_radius_km()
    }

    /// The same in standard gravities.
    pub fn tip_accel_g(&self) -> f64 {
        self.tip_accel_km_s2() * 1e3 / G0_M_S2
    }

    /// The moment of inertia about the centre of mass, kg km^2 (point masses at the root,
    /// the centroid and the tip).
    pub fn inertia_kg_km2(&self) -> f64 {
        let (m, x) = (&self.make, self.centre_from_root_km());
        self.root_kg * x * x
            + m.tether_kg * (m.centroid_km - x).powi(2)
            + (m.grapple_kg + self.held_kg) * (m.length_km - x).powi(2)
    }

    /// The spin that gives the tip `tip_speed_km_s` (before any catch), rad/s.
    pub fn spin_for_tip_speed(&self, tip_speed_km_s: f64) -> f64 {
        tip_speed_km_s / self.tip_radius_km()
    }

    /// The tip's state with the centre of mass at `centre` and the arm pointing `p`.
    pub fn tip(&self, centre: &State, p: &Pointing) -> State {
        let r = self.tip_radius_km();
        State {
            r_km: centre.r_km + p.arm * r,
            v_km_s: centre.v_km_s + p.axis.cross(&p.arm) * (self.spin_rad_s * r),
        }
    }

    /// The tension at the grapple when the tip holds `payload_kg` more, N: a catch's
    /// tension wave doubles the steady (m_g + m_p) a_n.
    pub fn catch_tension_n(&self, payload_kg: f64) -> f64 {
        2.0 * (self.make.grapple_kg + self.held_kg + payload_kg) * self.tip_accel_km_s2() * 1e3
    }

    /// The catch window of a grapple that captures within `reach_km` along the arm: its
    /// half-width about the ideal instant, s, sqrt(2 d / a_n), and the closing speed at its
    /// edges, km/s, sqrt(2 a_n d).
    pub fn catch_window(&self, reach_km: f64) -> (f64, f64) {
        let a = self.tip_accel_km_s2();
        ((2.0 * reach_km / a).sqrt(), (2.0 * a * reach_km).sqrt())
    }

    /// The payload of `payload_kg` at `payload` caught at the tip, the centre of mass at
    /// `centre` and the arm pointing `p`. The grapple holds it at the tip: momentum gives
    /// the new centre's velocity, the masses its place, and the angular momentum about it
    /// (the arm's spin, and the two bodies' motion about the new centre) the new spin.
    pub fn catch(&self, centre: &State, p: &Pointing, payload: &State, payload_kg: f64) -> Catch {
        let tip = self.tip(centre, p);
        let m_before = self.mass_kg();
        let arm = Arm {
            held_kg: self.held_kg + payload_kg,
            ..*self
        };
        let m_after = arm.mass_kg();
        let new = State {
            r_km: (centre.r_km * m_before + tip.r_km * payload_kg) / m_after,
            v_km_s: (centre.v_km_s * m_before + payload.v_km_s * payload_kg) / m_after,
        };
        let h = p.axis * (self.inertia_kg_km2() * self.spin_rad_s)
            + (centre.r_km - new.r_km).cross(&(centre.v_km_s - new.v_km_s)) * m_before
            + (tip.r_km - new.r_km).cross(&(payload.v_km_s - new.v_km_s)) * payload_kg;
        Catch {
            arm: Arm {
                spin_rad_s: h.dot(&p.axis) / arm.inertia_kg_km2(),
                ..arm
            },
            centre: new,
            miss_km: payload.r_km - tip.r_km,
            closing_km_s: payload.v_km_s - tip.v_km_s,
        }
    }

    /// The tip releases `payload_kg` of what it holds with the tip's state; the rest's
    /// centre of mass moves back, and the spin is unchanged (nothing acts at release).
    /// None when the tip does not hold that much.
    pub fn toss(&self, centre: &State, p: &Pointing, payload_kg: f64) -> Option<Toss> {
        if !(payload_kg > 0.0) || payload_kg > self.held_kg * (1.0 + 1e-12) {
            return None;
        }
        let tip = self.tip(centre, p);
        let m_before = self.mass_kg();
        let arm = Arm {
            held_kg: (self.held_kg - payload_kg).max(0.0),
            ..*self
        };
        let m_after = arm.mass_kg();
        Some(Toss {
            arm,
            centre: State {
                r_km: (centre.r_km * m_before - tip.r_km * payload_kg) / m_after,
                v_km_s: (centre.v_km_s * m_before - tip.v_km_s * payload_kg) / m_after,
            },
            payload: tip,
        })
    }
}

/// The rotation radius a tip speed of `v_rel_km_s` needs at a normal acceleration of
/// `accel_km_s2`, km: R = v^2 / a_n (thesis eq. 10).
pub fn radius_for_km(v_rel_km_s: f64, accel_km_s2: f64) -> f64 {
    v_rel_km_s * v_rel_km_s / accel_km_s2
}

/// `g` standard gravities (9.80665 m/s^2 each), km/s^2.
pub fn gravities_km_s2(g: f64) -> f64 {
    g * G0_M_S2 * 1e-3
}

#[cfg(test)]
mod tests;
