//! The force model beyond J2: `set gravity zonal N`, `set zonal`, `set drag`,
//! `set ballistic`, `set third_body`, `set drift_plan`, and the `ballistic:` of stations,
//! networks and payloads.

use super::*;
use crate::astro::force::atmosphere::Atmosphere;
use crate::astro::force::ephemeris::SPAN_TT_S;
use crate::astro::force::zonal::MAX_DEGREE;
use crate::engine::scenario::ThirdBodies;
use crate::lang::keyword::{DragWord, GravityWord, ThirdBodyWord};

/// The largest ballistic coefficient accepted, m^2/kg (a sheet of foil is about 1).
pub const MAX_BALLISTIC_M2_KG: f64 = 100.0;
/// The largest |J_n| accepted (the Earth's J3 .. J8 are of order 1e-6).
const MAX_ZONAL: f64 = 1e-2;
/// `x` to twelve significant digits: what a unit's factor (1e-6 for m^2 in km^2, itself
/// rounded) leaves of the value written, so `0.01 m^2/kg` is 0.01.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// kg/km^3 (relay's base units) per kg/m^3.
const KG_KM3_PER_KG_M3: f64 = 1e9;
/// km^2/kg per m^2/kg.
const KM2_PER_M2: f64 = 1e-6;

impl Checker<'_> {
    /// `two_body | j2 | zonal N` (for `set gravity` and `set drift_plan`).
    pub(super) fn gravity_model(&mut self, v: &Value, tail: &[Value]) -> Option<GravityModel> {
        let word = self.push(self.keyword::<GravityWord>(v))?;
        match word {
            GravityWord::TwoBody | GravityWord::J2 => {
                if !self.no_tail(tail, "`two_body` and `j2` take nothing after them") {
                    return None;
                }
                Some(if word == GravityWord::J2 {
                    GravityModel::J2
                } else {
                    GravityModel::TwoBody
                })
            }
            GravityWord::Zonal => {
                let help = "write the highest degree, from 2 to 8: `zonal 6` is J2 to J6";
                let Some(n) = tail.first().filter(|_| tail.len() == 1) else {
                    let p = err(
                        &self.src,
                        Code::Value,
                        v.span(),
                        "`zonal` needs its degree",
                        "degree missing",
                    )
                    .with_help(help);
                    self.problems.push(p);
                    return None;
                };
                let d = self.push(
                    self.expr_of(n)
                        .and_then(|e| self.quantity(e, Dim::NONE, "zonal")),
                )?;
                if !(d.fract() == 0.0 && (2.0..=MAX_DEGREE as f64).contains(&d)) {
                    let p = err(
                        &self.src,
                        Code::Range,
                        n.span(),
                        format!(
                            "the zonal degree is a whole number from 2 to {MAX_DEGREE}, not {d}"
                        ),
                        "out of range",
                    )
                    .with_help(help);
                    self.problems.push(p);
                    return None;
                }
                // `zonal 2` is J2 itself.
                Some(if d == 2.0 {
                    GravityModel::J2
                } else {
                    GravityModel::Zonal(d as u8)
                })
            }
        }
    }

    /// Whether a setting was given its one value alone (an error if more).
    pub(super) fn no_tail(&mut self, tail: &[Value], help: &str) -> bool {
        let Some(first) = tail.first() else {
            return true;
        };
        let span = Span {
            start: first.span().start,
            end: tail.last().map_or(first.span().end, |t| t.span().end),
        };
        let p = err(
            &self.src,
            Code::Value,
            span,
            "this setting takes one value",
            "unexpected",
        )
        .with_help(help);
        self.problems.push(p);
        false
    }

    /// `set zonal { j3: .., ..., j8: .. }`.
    pub(super) fn set_zonal(&mut self, v: &Value) {
        let Value::Block(fields, _) = v else {
            let p = err(
                &self.src,
                Code::Value,
                v.span(),
                "`set zonal` takes a block of coefficients",
                "not a block",
            )
            .with_help("write `set zonal { j3: -2.532e-6, j4: -1.620e-6 }` (J2 is `set j2`)");
            self.problems.push(p);
            return;
        };
        let map = self.fields("zonal", fields, &block_fields("zonal"));
        for (name, f) in map {
            let n: usize = name[1..].parse().unwrap_or(0);
            let r = self
                .expr_of(&f.value)
                .and_then(|e| self.quantity(e, Dim::NONE, name));
            let Some(x) = self.push(r) else { continue };
            if x.abs() > MAX_ZONAL {
                let p = err(&self.src, Code::Range, f.value.span(), format!("{name} = {x:e} is not a planet's zonal coefficient (|J_n| <= {MAX_ZONAL:e})"), "out of range")
                    .with_help("the Earth's are of order 1e-6: `j3_earth` .. `j8_earth` in std/earth");
                self.problems.push(p);
                continue;
            }
            self.program.scenario.settings.zonals[n] = x;
        }
    }

    /// `set drag none | exponential | exponential { rho0, h0, scale }`.
    pub(super) fn set_drag(&mut self, v: &Value, tail: &[Value]) {
        let Some(word) = self.push(self.keyword::<DragWord>(v)) else {
            return;
        };
        if word == DragWord::None {
            if !self.no_tail(tail, "`none` takes nothing after it") {
                return;
            }
            self.program.scenario.settings.drag = None;
            return;
        }
        let atm = match tail {
            [] => Some(Atmosphere::Table),
            [Value::Block(fields, span)] => self.layer(fields, *span),
            _ => {
                let p = err(&self.src, Code::Value, tail[0].span(), "`exponential` takes a block, or nothing", "unexpected")
                    .with_help("write `set drag exponential` for Vallado's table, or `set drag exponential { rho0: 3.725e-12 kg/m^3, h0: 400 km, scale: 58.515 km }`");
                self.problems.push(p);
                None
            }
        };
        if let Some(a) = atm {
            self.program.scenario.settings.drag = Some(a);
            self.drag_origin = Some(self.origin(v.span()));
        }
    }

    /// One exponential layer.
    fn layer(&mut self, fields: &[BlockField], span: Span) -> Option<Atmosphere> {
        let map = self.fields("drag", fields, &block_fields("drag"));
        let example = "exponential { rho0: 3.725e-12 kg/m^3, h0: 400 km, scale: 58.515 km }";
        let rho = self.required(&map, "rho0", "a layer", span, "3.725e-12 kg/m^3");
        let h0 = self.required(&map, "h0", "a layer", span, "400 km");
        let scale = self.required(&map, "scale", "a layer", span, "58.515 km");
        let (rho, h0, scale) = (rho?, h0?, scale?);
        let rho_v = self.positive_field(
            rho,
            (Dim::DENSITY, KG_KM3_PER_KG_M3, "kg/m^3"),
            "rho0",
            example,
        )?;
        let scale_v = self.positive_field(scale, (Dim::LENGTH, 1.0, "km"), "scale", example)?;
        let r = self
            .expr_of(&h0.value)
            .and_then(|e| self.quantity(e, Dim::LENGTH, "h0"));
        let h0_v = self.push(r)?;
        if !h0_v.is_finite() || h0_v.abs() > 1e5 {
            let p = err(
                &self.src,
                Code::Range,
                h0.value.span(),
                format!("h0 = {h0_v} km is not a height in an atmosphere"),
                "out of range",
            )
            .with_help("the reference height of the layer, such as `h0: 400 km`");
            self.problems.push(p);
            return None;
        }
        Some(Atmosphere::Layer {
            rho0_kg_m3: rho_v,
            h0_km: h0_v,
            scale_km: scale_v,
        })
    }

    /// A field's value of `dim` in `unit` (`per_unit` base units each), if positive and
    /// finite.
    fn positive_field(
        &mut self,
        f: &BlockField,
        (dim, per_unit, unit): (Dim, f64, &str),
        what: &str,
        example: &str,
    ) -> Option<f64> {
        let r = self
            .expr_of(&f.value)
            .and_then(|e| self.quantity(e, dim, what));
        let x = tidy(self.push(r)? / per_unit);
        if x > 0.0 && x.is_finite() {
            return Some(x);
        }
        let p = err(
            &self.src,
            Code::Range,
            f.value.span(),
            format!("{what} must be positive, got {x:e} {unit}"),
            "not positive",
        )
        .with_help(format!("for example `{example}`"));
        self.problems.push(p);
        None
    }

    /// A ballistic coefficient Cd A / m (m^2/kg), range-checked.
    pub(super) fn ballistic_value(&mut self, v: &Value) -> Option<f64> {
        let r = self
            .expr_of(v)
            .and_then(|e| self.quantity(e, Dim::BALLISTIC, "ballistic"));
        let b = tidy(self.push(r)? / KM2_PER_M2);
        self.ballistic_in_range(b, v.span())
    }

    fn ballistic_in_range(&mut self, b: f64, span: Span) -> Option<f64> {
        if (0.0..=MAX_BALLISTIC_M2_KG).contains(&b) {
            return Some(b);
        }
        let p = err(&self.src, Code::Range, span, format!("a ballistic coefficient is from 0 to {MAX_BALLISTIC_M2_KG} m^2/kg, not {b} m^2/kg"), "out of range")
            .with_help("Cd A / m: about 0.01 m^2/kg for a station, 0.02 to 0.05 for a small payload; 0 for no drag");
        self.problems.push(p);
        None
    }

    /// The `ballistic:` field of a station or payload block, if written.
    pub(super) fn ballistic_field(&mut self, map: &HashMap<&str, &BlockField>) -> Option<f64> {
        let f = map.get("ballistic")?;
        self.note_ballistic(f.value.span());
        self.ballistic_value(&f.value)
    }

    /// The `ballistic:` of a network: one value or one per station.
    pub(super) fn network_ballistic(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        count: usize,
    ) -> Option<Vec<Option<f64>>> {
        let Some(f) = map.get("ballistic") else {
            return Some(vec![None; count]);
        };
        self.note_ballistic(f.value.span());
        let values = self.per_station(f, count, Dim::BALLISTIC)?;
        values
            .into_iter()
            .map(|b| {
                self.ballistic_in_range(tidy(b / KM2_PER_M2), f.value.span())
                    .map(Some)
            })
            .collect()
    }

    /// `set ballistic VALUE`.
    pub(super) fn set_ballistic(&mut self, v: &Value) {
        if let Some(b) = self.ballistic_value(v) {
            self.program.scenario.settings.ballistic_m2_kg = b;
            self.note_ballistic(v.span());
        }
    }

    fn note_ballistic(&mut self, span: Span) {
        if self.ballistic_origin.is_none() {
            self.ballistic_origin = Some(self.origin(span));
        }
    }

    /// `set third_body moon, sun` (either, both, or `none`).
    pub(super) fn set_third_body(&mut self, v: &Value, tail: &[Value]) {
        let mut bodies = ThirdBodies::default();
        for item in std::iter::once(v).chain(tail) {
            match self.push(self.keyword::<ThirdBodyWord>(item)) {
                Some(ThirdBodyWord::Moon) => bodies.moon = true,
                Some(ThirdBodyWord::Sun) => bodies.sun = true,
                Some(ThirdBodyWord::None) if tail.is_empty() => {}
                Some(ThirdBodyWord::None) => {
                    let p = err(&self.src, Code::Value, item.span(), "`none` stands alone", "with others")
                        .with_help("write `set third_body none`, or name the bodies: `set third_body moon, sun`");
                    self.problems.push(p);
                    return;
                }
                None => return,
            }
        }
        self.program.scenario.settings.third_body = bodies;
        if bodies.any() {
            self.third_body_origin = Some(self.origin(v.span()));
        }
    }

    /// Once the script is read: the Moon and Sun need an epoch within their series'
    /// years; drag needs a body with a ballistic coefficient.
    pub(super) fn check_force_settings(&mut self) {
        let settings = &self.program.scenario.settings;
        if let Some(o) = self.third_body_origin.clone() {
            match settings.epoch {
                None => self.problems.push(
                    err(&o.src, Code::Value, o.span, "the Moon and Sun need the mission's calendar time", "no epoch")
                        .with_help("add `set epoch 2031-03-20T12:00:00 UTC` (where the Moon and Sun are at t = 0)"),
                ),
                Some(e) => {
                    let tt = crate::engine::epoch::tt_seconds_after_j2000(e);
                    // The epoch within the series' years; an arc that runs past 2100 is
                    // an error of that arc.
                    if !(SPAN_TT_S.0..=SPAN_TT_S.1).contains(&tt) {
                        self.problems.push(
                            err(&o.src, Code::Range, o.span, "the Moon's and Sun's series cover 1900 to 2100: this epoch is outside", "epoch outside 1900-2100")
                                .with_help("set an epoch between 1900 and 2100 (the mission must end by 2100 too)"),
                        );
                    }
                }
            }
        }
        if settings.drag.is_none()
            && let Some(o) = self.ballistic_origin.clone()
        {
            self.problems.push(
                Problem::warning(Code::Ignored, &o.src, o.span, "a ballistic coefficient has no effect without drag", "ignored")
                    .with_help("add `set drag exponential` to fly the bodies through the atmosphere, or remove it"),
            );
        }
        if let Some(o) = self.drag_origin.clone() {
            let scn = &self.program.scenario;
            let any = (0..scn.stations.len()).any(|s| scn.station_ballistic_m2_kg(s) > 0.0)
                || (0..scn.payloads.len()).any(|p| scn.payload_ballistic_m2_kg(p) > 0.0)
                || scn.settings.ballistic_m2_kg > 0.0;
            if !any {
                self.problems.push(
                    Problem::warning(Code::Ignored, &o.src, o.span, "drag has no effect: no body has a ballistic coefficient", "no ballistic")
                        .with_help("give stations and payloads `ballistic: 0.01 m^2/kg` (Cd A / m), or `set ballistic` for all"),
                );
            }
        }
    }
}
