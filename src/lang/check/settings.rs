//! `set` and `limit`: the solver settings, each range-checked.

use super::*;
use crate::lang::keyword::{Keyword, Setting};

impl Checker<'_> {
    /// Under J2, refuses stations inside `body_radius`; without it, warns about `set j2` and
    /// `set body_radius`, which nothing reads then.
    pub(super) fn check_j2_settings(&mut self) {
        if self.program.scenario.settings.gravity != GravityModel::TwoBody {
            // Under J2 the body is `body_radius` large: a station must orbit above it.
            let radius_km = self.program.scenario.settings.body_radius_km;
            let inside: Vec<(String, f64)> = self
                .program
                .scenario
                .stations
                .iter()
                .filter(|st| st.elements.rp_km() < radius_km)
                .map(|st| (st.name.clone(), st.elements.rp_km()))
                .collect();
            let what = if self.program.scenario.settings.gravity == GravityModel::J2 {
                "J2 is"
            } else {
                "the zonal terms are"
            };
            for (name, rp_km) in inside {
                if let Some(o) = self.station_spans.get(&name) {
                    let p = err(
                        &o.src,
                        Code::Range,
                        o.span,
                        format!(
                            "station {name} has rp = {rp_km} km, inside the body_radius of {radius_km} km that {what} computed with"
                        ),
                        "inside the body",
                    )
                    .with_help("raise the station's orbit, or give the body's own radius with `set body_radius`");
                    self.problems.push(p);
                }
            }
            return;
        }
        for (src, span, name) in std::mem::take(&mut self.j2_only) {
            self.problems.push(
                Problem::warning(
                    Code::Ignored,
                    &src,
                    span,
                    format!(
                        "`set {name}` has no effect: the mission is solved under two-body gravity"
                    ),
                    "ignored",
                )
                .with_help("add `set gravity j2` (or `zonal N`) to solve under the zonal terms, or remove this line"),
            );
        }
    }

    pub(super) fn set_stmt(&mut self, id: &Ident, v: &Value, tail: &[Value]) {
        let src = &self.src.clone();
        let setting = Setting::parse(&id.name);
        let takes_more = matches!(
            setting,
            Some(Setting::Gravity | Setting::DriftPlan | Setting::Drag | Setting::ThirdBody)
        );
        if !takes_more && !self.no_tail(tail, "one value per `set`; a list is written in brackets")
        {
            return;
        }
        match setting {
            Some(Setting::Zonal) => {
                self.set_zonal(v);
                self.j2_only.push((src.clone(), id.span, "zonal"));
            }
            Some(Setting::Drag) => self.set_drag(v, tail),
            Some(Setting::Ballistic) => self.set_ballistic(v),
            Some(Setting::ThirdBody) => self.set_third_body(v, tail),
            Some(Setting::DriftPlan) => {
                if let Some(g) = self.gravity_model(v, tail) {
                    self.program.drift_plan = g;
                }
            }
            Some(Setting::Thruster) => {
                if let Some(t) = self.thruster(v) {
                    self.program.scenario.settings.thruster = t;
                }
            }
            Some(Setting::PayloadIsp) => self.payload_isp(v),
            Some(Setting::Epoch) => self.set_epoch(v),
            Some(Setting::Snapshot) => {
                self.warn_renamed::<Setting>(id);
                self.set_snapshot(v);
            }
            Some(Setting::Catch) => self.set_catch(v),
            Some(Setting::Material) => self.set_material(v),
            Some(Setting::Gravity) => {
                if let Some(g) = self.gravity_model(v, tail) {
                    self.program.scenario.settings.gravity = g;
                }
            }
            Some(Setting::J2) => {
                if let Some(x) = self.setting(
                    v,
                    (Dim::NONE, "j2"),
                    |x| (0.0..=MAX_J2).contains(&x),
                    |x| format!("j2 must be in [0, {MAX_J2}], got {x:e}"),
                    "the Earth's J2 is 1.08262668e-3 (`j2_earth` in std/earth); 0 turns the J2 term off",
                ) {
                    self.program.scenario.settings.j2 = x;
                    self.j2_only.push((src.clone(), id.span, "j2"));
                }
            }
            Some(Setting::BodyRadius) => {
                if let Some(x) = self.setting(
                    v,
                    (Dim::LENGTH, "body_radius"),
                    |x| x > 0.0 && x <= MAX_A_KM,
                    |x| format!("body_radius must be positive and at most {MAX_A_KM:e} km, got {x} km"),
                    "the Earth's equatorial radius is 6378.137 km (`earth_radius` in std/earth)",
                ) {
                    self.program.scenario.settings.body_radius_km = x;
                    self.j2_only.push((src.clone(), id.span, "body_radius"));
                }
            }
            Some(Setting::Arc) => {
                if let Some(a) = self.push(self.keyword::<ArcRule>(v)) {
                    self.program.scenario.settings.arc = a;
                }
            }
            Some(Setting::Tolerance | Setting::Mu) => {
                let (dim, what) = if id.name == "mu" {
                    (Dim::MU, "mu")
                } else {
                    (Dim::LENGTH, "tolerance")
                };
                let r = self.expr_of(v).and_then(|e| self.quantity(e, dim, what));
                let max = if id.name == "mu" {
                    MAX_MU_KM3_S2
                } else {
                    MAX_TOLERANCE_KM
                };
                if let Some(x) = self.push(r) {
                    if x > max {
                        let unit = if id.name == "mu" { "km^3/s^2" } else { "km" };
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!(
                                    "{what} = {x:e} {unit} is over relay's limit of {max:e} {unit}"
                                ),
                                "too large",
                            )
                            .with_help(if id.name == "mu" {
                                "the Earth's mu is 398600.4418 km^3/s^2 (`use std/earth`)"
                            } else {
                                "the coupling tolerance is a miss distance, such as `1 mm`"
                            }),
                        );
                    } else if x > 0.0 {
                        if id.name == "mu" {
                            self.program.scenario.settings.mu_km3_s2 = x;
                        } else {
                            self.program.scenario.settings.tolerance_km = x;
                        }
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                format!("{what} must be positive"),
                                "not positive",
                            )
                            .with_help("use a value greater than zero"),
                        );
                    }
                }
            }
            Some(Setting::MaxIterations) => {
                let r = self
                    .expr_of(v)
                    .and_then(|e| self.count(e, "max_iterations"));
                if let Some(n) = self.push(r) {
                    if n >= 1 {
                        self.program.scenario.settings.max_iterations = n as u32;
                    } else {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                v.span(),
                                "max_iterations must be at least 1",
                                "zero",
                            )
                            .with_help("write e.g. `set max_iterations 50`"),
                        );
                    }
                }
            }
            None => self
                .problems
                .push(self.unknown(id, "setting", Setting::words())),
        }
    }

    /// A setting's value of the given dimension, if `ok` accepts it; otherwise a range
    /// error with `message(value)` and `help`.
    pub(super) fn setting(
        &mut self,
        v: &Value,
        (dim, what): (Dim, &str),
        ok: impl Fn(f64) -> bool,
        message: impl Fn(f64) -> String,
        help: &str,
    ) -> Option<f64> {
        let r = self.expr_of(v).and_then(|e| self.quantity(e, dim, what));
        let x = self.push(r)?;
        if ok(x) {
            return Some(x);
        }
        let p = err(&self.src, Code::Range, v.span(), message(x), "out of range").with_help(help);
        self.problems.push(p);
        None
    }

    /// `set material { strength: 3.0 GPa, density: 970 kg/m^3, safety: 2 }`.
    fn set_material(&mut self, v: &Value) {
        let example = "set material { strength: 3.0 GPa, density: 970 kg/m^3, safety: 2 }";
        if let Some(m) = self.material_of(v, example) {
            self.program.scenario.settings.material = Some(m);
        }
    }

    /// A material block `{ strength, density, safety }`, each checked.
    pub(super) fn material_of(
        &mut self,
        v: &Value,
        example: &str,
    ) -> Option<crate::astro::tether::Material> {
        let fields = self.block_of(v, "a material", example)?;
        let map = self.fields("material", fields, &block_fields("material"));
        let mut bounded = |name: &str, dim: Dim, max: (f64, &str), example: &str, help: &str| {
            let f = self.required(&map, name, "a material", v.span(), example)?;
            let e = self.push(self.expr_of(&f.value))?;
            self.bounded_positive(e, dim, name, max, help)
        };
        // Up to 1,000 GPa (a carbon nanotube's is some 100) and 100,000 kg/m^3.
        let strength = bounded(
            "strength",
            Dim::PRESSURE,
            (1e15, "1000 GPa"),
            "3.0 GPa",
            "a fibre's ultimate tensile strength, such as `strength: 3.0 GPa`",
        );
        let density = bounded(
            "density",
            Dim::DENSITY,
            (1e14, "100000 kg/m^3"),
            "970 kg/m^3",
            "the fibre's density, such as `density: 970 kg/m^3`",
        );
        let safety = match map.get("safety") {
            None => Some(2.0),
            Some(f) => {
                let e = self.push(self.expr_of(&f.value));
                match e.and_then(|e| self.push(self.quantity(e, Dim::NONE, "safety"))) {
                    Some(x) if (1.0..=100.0).contains(&x) => Some(x),
                    Some(x) => {
                        let p = err(
                            &self.src,
                            Code::Range,
                            f.value.span(),
                            format!("a safety factor is from 1 to 100, not {x}"),
                            "out of range",
                        )
                        .with_help("the strength is divided by it: write e.g. `safety: 2`");
                        self.problems.push(p);
                        None
                    }
                    None => None,
                }
            }
        };
        let (s, d, f) = (strength?, density?, safety?);
        // Pa and kg/m^3 from relay's units, by the factors their words were read with (so
        // that the script `--out` writes reads back to the same numbers).
        let factor = |unit: &str| crate::lang::units::parse_unit(unit).map_or(1.0, |u| u.0);
        Some(crate::astro::tether::Material {
            strength_pa: s / factor("Pa"),
            density_kg_m3: d / factor("kg/m^3"),
            safety: f,
        })
    }
}
