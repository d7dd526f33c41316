//! The Earth beyond J2: zonal harmonics to degree 8, drag in a co-rotating atmosphere, and
//! the Moon's and Sun's pull, as one force model that propagates, gives the transition
//! matrix and samples arcs.
//!
//! A propagation runs through the Taylor integrator: the zonal field's recurrences
//! (`zonal_series::integrate_zonal`), with drag's and the third bodies' series added order by
//! order (`series`), each step cut at the atmosphere's band joins and the ephemeris
//! windows' ends. The transition matrix, dense arcs and thrust arcs run through DOP853,
//! with time as a seventh state component (its derivative is 1, which every stage
//! integrates exactly).
//!
//! The acceleration is written once, generic over dual numbers (`num_dual`), so the
//! variational equations take its Jacobian in position and velocity exactly.

/// The atmosphere's density for drag.
pub mod atmosphere;
mod bracket;
/// Where the Moon and the Sun are, in the mission frame (mean equator and equinox of J2000,
/// EME2000), from analytic series, interpolated for the integrator.
pub mod ephemeris;
mod series;
/// The zonal harmonics J2 to J8.
pub mod zonal;
/// The Taylor series of motion under the zonal harmonics J2 to J8, and its integration.
pub(crate) mod zonal_series;

use super::dense::{integration, pack, unpack};
use super::dop853::{self, StepTolerance, System};
use super::{AstroError, State};
use atmosphere::Atmosphere;
use ephemeris::Body;
use nalgebra::Matrix6;
use num_dual::{DualNum, DualSVec64};
use serde::{Deserialize, Serialize};

/// The Earth's rotation rate about z, rad/s (the atmosphere turns with it).
pub const EARTH_ROTATION_RAD_S: f64 = 7.292_115e-5;
/// The Moon's gravitational parameter, km^3/s^2.
pub const MU_MOON_KM3_S2: f64 = 4_902.800_066;
/// The Sun's gravitational parameter, km^3/s^2.
pub const MU_SUN_KM3_S2: f64 = 1.327_124_400_18e11;

/// A force model beyond J2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceModel {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// The body's equatorial radius (also the sphere heights are measured from), km.
    pub radius_km: f64,
    /// J_n at index n; terms above `degree` are not used.
    pub zonal: [f64; zonal::MAX_DEGREE + 1],
    /// The highest zonal degree (2 ..= 8).
    pub degree: usize,
    /// The atmosphere, if drag acts.
    pub drag: Option<Atmosphere>,
    /// This body's ballistic coefficient Cd A / m, m^2/kg (0: no drag on it).
    pub ballistic_m2_kg: f64,
    /// Whether the Moon pulls.
    pub moon: bool,
    /// Whether the Sun pulls.
    pub sun: bool,
    /// The mission's t = 0 in TT seconds after J2000 (where the Moon and Sun are).
    pub epoch_tt_s: f64,
    /// Relative tolerance of the integrator (absolute: this times 1 km or 1 km/s).
    pub rtol: f64,
}

impl ForceModel {
    /// Whether the model is the zonal field alone (for this body).
    fn conservative(&self) -> bool {
        !self.moon && !self.sun && (self.drag.is_none() || self.ballistic_m2_kg == 0.0)
    }

    /// The acceleration at position `r` and velocity `v`, `t_s` after the mission's
    /// t = 0, km/s^2, in any dual number (f64 for the motion, dual vectors for its
    /// Jacobian).
    pub fn acceleration<D: DualNum<Primitive = f64> + Copy>(
        &self,
        c: &[f64; zonal::MAX_DEGREE + 1],
        r: &[D; 3],
        v: &[D; 3],
        t_s: f64,
        eph: &ephemeris::Readers,
    ) -> [D; 3] {
        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let inv_r2 = r2.recip();
        let rn = r2.sqrt();
        let inv_r3 = inv_r2 / rn;
        let z = zonal::acceleration(c, self.degree, r, inv_r2, inv_r3);
        let mut a = [
            z[0] - r[0] * inv_r3 * self.mu_km3_s2,
            z[1] - r[1] * inv_r3 * self.mu_km3_s2,
            z[2] - r[2] * inv_r3 * self.mu_km3_s2,
        ];
        if let Some(atm) = self.drag
            && self.ballistic_m2_kg > 0.0
        {
            let h = rn - self.radius_km;
            let (rho0, h0, scale) = atm.layer_at(h.re());
            // rho B is per metre; per km it is a thousand times that.
            let k = ((h - h0) * (-1.0 / scale)).exp() * (-0.5e3 * rho0 * self.ballistic_m2_kg);
            let w = EARTH_ROTATION_RAD_S;
            let vr = [v[0] + r[1] * w, v[1] - r[0] * w, v[2]];
            let speed = (vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]).sqrt();
            for i in 0..3 {
                a[i] += k * speed * vr[i];
            }
        }
        let tt = self.epoch_tt_s + t_s;
        for (on, body, mu) in [
            (self.moon, Body::Moon, MU_MOON_KM3_S2),
            (self.sun, Body::Sun, MU_SUN_KM3_S2),
        ] {
            if !on {
                continue;
            }
            let b = eph.position_km(body, tt);
            let d = [r[0] * -1.0 + b.x, r[1] * -1.0 + b.y, r[2] * -1.0 + b.z];
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let inv_d3 = (d2 * d2.sqrt()).recip();
            let inv_b3 = 1.0 / b.norm().powi(3);
            for i in 0..3 {
                a[i] += (d[i] * inv_d3 - b[i] * inv_b3) * mu;
            }
        }
        a
    }

    /// The zonal field's conserved energy v^2/2 - mu/r + the zonal terms' potential,
    /// km^2/s^2 (conserved by the zonal field alone; drag and third bodies change it).
    pub fn energy_km2_s2(&self, s: &State) -> f64 {
        let r = [s.r_km.x, s.r_km.y, s.r_km.z];
        s.v_km_s.norm_squared() / 2.0 - self.mu_km3_s2 / s.r_km.norm()
            + zonal::potential_km2_s2(self.mu_km3_s2, self.radius_km, &self.zonal, self.degree, &r)
    }

    fn tolerance(&self) -> StepTolerance {
        StepTolerance {
            rtol: self.rtol,
            atol: self.rtol,
        }
    }

    /// Where the Moon and Sun are read from covers 1900-2100: an arc outside is an error.
    pub(crate) fn check_span(&self, t0_s: f64, dt_s: f64) -> Result<(), AstroError> {
        if !(self.moon || self.sun) {
            return Ok(());
        }
        let (lo, hi) = ephemeris::SPAN_TT_S;
        for t in [t0_s, t0_s + dt_s] {
            let tt = self.epoch_tt_s + t;
            if !(lo..=hi).contains(&tt) {
                return Err(AstroError::Integration(format!(
                    "the Moon's and Sun's series cover 1900 to 2100; this arc reaches {:.1} years from J2000",
                    tt / (86_400.0 * 365.25)
                )));
            }
        }
        Ok(())
    }

    /// The state at `t0_s + dt_s` of a body in state `s` at `t0_s` (mission time, s).
    pub fn propagate(&self, s: &State, t0_s: f64, dt_s: f64) -> Result<State, AstroError> {
        let field = zonal::ZonalField {
            mu_km3_s2: self.mu_km3_s2,
            c: zonal::scaled(self.mu_km3_s2, self.radius_km, &self.zonal),
            degree: self.degree,
        };
        let out = if self.conservative() {
            zonal_series::integrate_zonal(&field, &pack(s), dt_s, self.rtol)
        } else {
            self.check_span(t0_s, dt_s)?;
            let extra = series::Perturbations::new(self, dt_s.signum());
            zonal_series::integrate_zonal_with(&field, extra, t0_s, &pack(s), dt_s, self.rtol)
        };
        Ok(unpack(&out.map_err(integration)?.y))
    }

    /// [`ForceModel::propagate`] by DOP853 on the acceleration (what the transition matrix
    /// and the dense arcs integrate), for the tests that compare the two integrators.
    #[cfg(test)]
    pub(crate) fn propagate_dop853(
        &self,
        s: &State,
        t0_s: f64,
        dt_s: f64,
    ) -> Result<State, AstroError> {
        self.check_span(t0_s, dt_s)?;
        let mut y = [0.0; 7];
        y[..6].copy_from_slice(&pack(s));
        y[6] = t0_s;
        let out = dop853::integrate(&Motion::new(self), &y, dt_s, self.tolerance(), None)
            .map_err(integration)?;
        Ok(unpack(out.y[..6].try_into().expect("six")))
    }

    /// The state after `dt_s` and the 6 x 6 state transition matrix d(final)/d(initial).
    pub fn propagate_with_stm(
        &self,
        s: &State,
        t0_s: f64,
        dt_s: f64,
    ) -> Result<(State, Matrix6<f64>), AstroError> {
        self.check_span(t0_s, dt_s)?;
        let mut y = [0.0; 43];
        y[..6].copy_from_slice(&pack(s));
        for i in 0..6 {
            y[6 + 7 * i] = 1.0;
        }
        y[42] = t0_s;
        let out = dop853::integrate(&Variational::new(self), &y, dt_s, self.tolerance(), None)
            .map_err(integration)?;
        let phi = Matrix6::from_row_slice(&out.y[6..42]);
        Ok((unpack(out.y[..6].try_into().expect("six")), phi))
    }

    /// Integrates once over `dt_s` from `t0_s`, keeping the dense output.
    pub fn arc(&self, s: &State, t0_s: f64, dt_s: f64) -> Result<ModelArc, AstroError> {
        self.check_span(t0_s, dt_s)?;
        let mut y = [0.0; 7];
        y[..6].copy_from_slice(&pack(s));
        y[6] = t0_s;
        let mut steps = Vec::new();
        dop853::integrate(
            &Motion::new(self),
            &y,
            dt_s,
            self.tolerance(),
            Some(&mut steps),
        )
        .map_err(integration)?;
        Ok(ModelArc::new(*s, steps))
    }
}

/// The model's acceleration with its coefficients scaled and its ephemeris readers open,
/// for integrations that add a force of their own (thrust arcs).
pub struct ForceField<'a>(Motion<'a>);

impl ForceModel {
    /// The model as an acceleration field.
    pub fn field(&self) -> ForceField<'_> {
        ForceField(Motion::new(self))
    }
}

impl ForceField<'_> {
    /// The acceleration at `r` (km), `v` (km/s) and mission time `t_s`, km/s^2.
    pub fn acceleration_km_s2(&self, r: &[f64; 3], v: &[f64; 3], t_s: f64) -> [f64; 3] {
        self.0.model.acceleration(&self.0.c, r, v, t_s, &self.0.eph)
    }
}

/// An integrated arc of the force model with its dense output (time its seventh
/// component).
pub type ModelArc = super::dense::DenseArc<7>;

/// The motion, with time as the seventh component.
struct Motion<'a> {
    model: &'a ForceModel,
    c: [f64; zonal::MAX_DEGREE + 1],
    eph: ephemeris::Readers,
}

impl<'a> Motion<'a> {
    fn new(model: &'a ForceModel) -> Self {
        Motion {
            model,
            c: zonal::scaled(model.mu_km3_s2, model.radius_km, &model.zonal),
            eph: ephemeris::Readers::default(),
        }
    }
}

impl System<7> for Motion<'_> {
    fn rhs(&self, y: &[f64; 7], dy: &mut [f64; 7]) {
        let a = self.model.acceleration(
            &self.c,
            &[y[0], y[1], y[2]],
            &[y[3], y[4], y[5]],
            y[6],
            &self.eph,
        );
        *dy = [y[3], y[4], y[5], a[0], a[1], a[2], 1.0];
    }

    fn controlled(&self) -> usize {
        6
    }
}

/// The state, its 6 x 6 transition matrix (row-major after the state) and time.
struct Variational<'a>(Motion<'a>);

impl<'a> Variational<'a> {
    fn new(model: &'a ForceModel) -> Self {
        Variational(Motion::new(model))
    }
}

impl System<43> for Variational<'_> {
    fn rhs(&self, y: &[f64; 43], dy: &mut [f64; 43]) {
        // The acceleration and its Jacobian d(a)/d(r, v) from one pass in dual numbers.
        let seed = |i: usize| DualSVec64::<6>::from_re(y[i]).derivative(i);
        let r = [seed(0), seed(1), seed(2)];
        let v = [seed(3), seed(4), seed(5)];
        let a = self
            .0
            .model
            .acceleration(&self.0.c, &r, &v, y[42], &self.0.eph);
        dy[..6].copy_from_slice(&[y[3], y[4], y[5], a[0].re, a[1].re, a[2].re]);
        let jac: [[f64; 6]; 3] = std::array::from_fn(|i| {
            let eps = a[i]
                .eps
                .unwrap_generic(nalgebra::Const::<6>, nalgebra::Const::<1>);
            std::array::from_fn(|k| eps[k])
        });
        // Phi' = [[0, I], [A_r, A_v]] Phi.
        for c in 0..6 {
            for i in 0..3 {
                dy[6 + i * 6 + c] = y[6 + (i + 3) * 6 + c];
                let mut acc = 0.0;
                for (k, jk) in jac[i].iter().enumerate() {
                    acc += jk * y[6 + k * 6 + c];
                }
                dy[6 + (i + 3) * 6 + c] = acc;
            }
        }
        dy[42] = 1.0;
    }

    fn controlled(&self) -> usize {
        6
    }
}

#[cfg(test)]
mod tests_support {
    use super::super::Vec3;
    use super::*;

    pub fn leo() -> (ForceModel, State) {
        let model = ForceModel {
            mu_km3_s2: 398_600.441_8,
            radius_km: 6378.137,
            zonal: zonal::EARTH_ZONALS,
            degree: 6,
            drag: Some(Atmosphere::Table),
            ballistic_m2_kg: 0.022,
            moon: true,
            sun: true,
            epoch_tt_s: 9.5e8,
            rtol: 1e-12,
        };
        let a: f64 = 6778.137;
        let v = (model.mu_km3_s2 / a).sqrt();
        let i = 51.6_f64.to_radians();
        let s = State {
            r_km: Vec3::new(a, 0.0, 0.0),
            v_km_s: Vec3::new(0.0, v * i.cos(), v * i.sin()),
        };
        (model, s)
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::leo;
    use super::{Atmosphere, ForceModel, State};

    #[test]
    fn the_taylor_series_of_drag_and_third_bodies_agree_with_dop853() {
        // Drag through several of the table's bands (an orbit of 300 x 560 km), and the
        // Moon and Sun, forwards and backwards, across ephemeris windows, against DOP853
        // at a thousandth of the tolerance. DOP853 steps across the bands' kinks (where
        // the series stop), which costs it 3.6 cm here at 1e-12 and still a millimetre at
        // 1e-15; through one smooth layer the two agree to a fraction of that.
        let (m, s) = leo();
        let mut el = crate::astro::state_to_elements(&s, m.mu_km3_s2).unwrap();
        el.a_km = 6378.137 + 430.0;
        el.e = 0.019;
        let s = crate::astro::elements_to_state(&el, m.mu_km3_s2).unwrap();
        let layer = Some(Atmosphere::Layer {
            rho0_kg_m3: 3.725e-12,
            h0_km: 400.0,
            scale_km: 58.515,
        });
        for (m, t0, dt, within_km) in [
            (m, 100.0, 86_400.0, 5e-6),
            (m, 50_000.0, -86_400.0, 5e-6),
            (
                ForceModel {
                    moon: false,
                    sun: false,
                    ..m
                },
                0.0,
                86_400.0,
                5e-6,
            ),
            (ForceModel { drag: layer, ..m }, 100.0, 86_400.0, 5e-7),
            (ForceModel { drag: layer, ..m }, 50_000.0, -86_400.0, 5e-7),
            (ForceModel { drag: None, ..m }, 0.0, 200_000.0, 1e-5),
        ] {
            let a = m.propagate(&s, t0, dt).unwrap();
            let fine = ForceModel { rtol: 1e-15, ..m };
            let b = fine.propagate_dop853(&s, t0, dt).unwrap();
            let d = (a.r_km - b.r_km).norm();
            assert!(d < within_km, "{t0} {dt}: {d} km");
        }
    }

    #[test]
    fn a_perigee_dipping_through_the_bands_within_a_step_is_cut_at_their_joins() {
        // 120 x 2000 km: each perigee passes the 120 km join and the steps there straddle
        // the apse, dipping below the join and back; drag is a thousandth of gravity.
        // Flown with the band above the join all through such a step, the orbit ended
        // 7 km off after a day; DOP853 at 1e-12 ends 16 m off.
        let (m, s) = leo();
        let mut el = crate::astro::state_to_elements(&s, m.mu_km3_s2).unwrap();
        el.a_km = 6378.137 + 1060.0;
        el.e = 1880.0 / (2.0 * 6378.137 + 2120.0);
        let s = crate::astro::elements_to_state(&el, m.mu_km3_s2).unwrap();
        let a = m.propagate(&s, 0.0, 86_400.0).unwrap();
        let b = ForceModel { rtol: 1e-15, ..m }
            .propagate_dop853(&s, 0.0, 86_400.0)
            .unwrap();
        let d = (a.r_km - b.r_km).norm();
        assert!(d < 5e-4, "{d} km");
    }

    #[test]
    fn a_body_that_drag_brings_down_is_an_error_where_it_lands() {
        let (m, s) = leo();
        let low = State {
            r_km: s.r_km * (6478.137 / s.r_km.norm()),
            v_km_s: s.v_km_s * (6778.137_f64 / 6478.137).sqrt(),
        };
        let heavy = ForceModel {
            ballistic_m2_kg: 0.05,
            ..m
        };
        let e = heavy
            .propagate(&low, 0.0, 200_000.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fell to the Earth's surface"), "{e}");
    }

    #[test]
    fn the_full_model_gives_the_same_bits_on_either_vector_width() {
        let (m, s) = leo();
        for (t0, dt) in [(100.0, 86_400.0), (50_000.0, -30_000.0)] {
            let wide = m.propagate(&s, t0, dt).unwrap();
            let narrow = crate::astro::taylor::portable(|| m.propagate(&s, t0, dt)).unwrap();
            for i in 0..3 {
                assert_eq!(wide.r_km[i].to_bits(), narrow.r_km[i].to_bits());
                assert_eq!(wide.v_km_s[i].to_bits(), narrow.v_km_s[i].to_bits());
            }
        }
    }

    #[test]
    fn a_leo_orbit_under_the_full_model_propagates_and_returns() {
        let (m, s) = leo();
        let there = m.propagate(&s, 100.0, 20_000.0).unwrap();
        let back = m.propagate(&there, 20_100.0, -20_000.0).unwrap();
        assert!(
            (back.r_km - s.r_km).norm() < 1e-6,
            "{}",
            (back.r_km - s.r_km).norm()
        );
    }
}

#[cfg(test)]
mod energy_tests;

#[cfg(test)]
mod stm_tests {
    use super::tests_support::leo;
    use super::*;

    /// `m`'s zonal field alone, to `degree`.
    pub(super) fn zonal_only(m: &ForceModel, degree: usize) -> ForceModel {
        ForceModel {
            degree,
            drag: None,
            moon: false,
            sun: false,
            ..*m
        }
    }

    #[test]
    fn the_zonal_taylor_series_agrees_with_dop853_on_the_checked_acceleration() {
        // Zonal 8 alone: the Taylor integrator's own recurrences against DOP853 on the
        // acceleration that the closed forms check, over 20,000 s in LEO.
        let (m, s) = leo();
        let zonal = zonal_only(&m, 8);
        let taylor = zonal.propagate(&s, 0.0, 20_000.0).unwrap();
        let dop = zonal.propagate_with_stm(&s, 0.0, 20_000.0).unwrap().0;
        assert!(
            (taylor.r_km - dop.r_km).norm() < 1e-6,
            "{}",
            (taylor.r_km - dop.r_km).norm()
        );
    }

    #[test]
    fn the_degrees_above_two_left_out_where_they_stop_mattering_change_nothing() {
        // At 8946.5 km on the equator the terms above J2 stop mattering after order 12 or
        // so of 19, and the series leave them out from there; an inclined, eccentric orbit
        // keeps them longer. Ten days against DOP853 at 1e-15: 2.0 and 5.1 cm off, the
        // tolerance's own error (with every order kept, 2.0 and 5.3 cm).
        let (m, _) = leo();
        let zonal = zonal_only(&m, 6);
        for (i_deg, e, within_km) in [(0.0, 0.0, 3e-5), (51.6, 0.1, 8e-5)] {
            let el = crate::astro::Elements {
                a_km: 8946.5,
                e,
                i_rad: f64::to_radians(i_deg),
                raan_rad: 0.3,
                argp_rad: 0.7,
                nu_rad: 0.0,
            };
            let s = crate::astro::elements_to_state(&el, m.mu_km3_s2).unwrap();
            let a = zonal.propagate(&s, 0.0, 864_000.0).unwrap();
            let fine = ForceModel {
                rtol: 1e-15,
                ..zonal
            };
            let b = fine.propagate_dop853(&s, 0.0, 864_000.0).unwrap();
            let d = (a.r_km - b.r_km).norm();
            assert!(d < within_km, "{i_deg} deg, e = {e}: {d} km");
        }
    }

    #[test]
    fn the_transition_matrix_is_the_derivative_of_the_flow() {
        let (m, s) = leo();
        let (end, phi) = m.propagate_with_stm(&s, 100.0, 3000.0).unwrap();
        let plain = m.propagate(&s, 100.0, 3000.0).unwrap();
        assert!((end.r_km - plain.r_km).norm() < 1e-6);
        for j in 0..6 {
            let h = if j < 3 { 1e-3 } else { 1e-6 };
            let shifted = |d: f64| {
                let mut x = s;
                if j < 3 {
                    x.r_km[j] += d;
                } else {
                    x.v_km_s[j - 3] += d;
                }
                m.propagate(&x, 100.0, 3000.0).unwrap()
            };
            let (p, q) = (shifted(h), shifted(-h));
            for i in 0..3 {
                let fd = (p.r_km[i] - q.r_km[i]) / (2.0 * h);
                assert!(
                    (phi[(i, j)] - fd).abs() < 1e-5 * phi.fixed_view::<3, 6>(0, 0).amax(),
                    "{i} {j}: {} vs {fd}",
                    phi[(i, j)]
                );
            }
        }
    }
}
