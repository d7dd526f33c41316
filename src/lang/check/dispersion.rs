//! `dispersion`, `set catch`, `correct`, `limit pickup` and a station's `catch:` and
//! `dispersion:`: the throws' errors, the catch envelopes and the correction burns.

use super::*;
use crate::engine::dispersion::{Correction, DispersionSpec, Envelope, ThrowErrors};
use crate::engine::uncertainty::Navigation;

/// The largest 1-sigma velocity error of a throw or a burn, km/s (100 m/s).
pub(super) const MAX_SPEED_SIGMA_KM_S: f64 = 0.1;
/// The largest 1-sigma release error, s.
const MAX_RELEASE_S: f64 = 3600.0;
/// The largest relative spin error of a tether at a toss.
const MAX_SPIN_RATIO: f64 = 0.1;
/// The largest absolute spin error, rad/s.
const MAX_SPIN_RAD_S: f64 = 0.1;
/// The largest phase error of a tether's arm, rad.
const MAX_PHASE_RAD: f64 = 0.5;
/// The largest arm-length error, km.
const MAX_ARM_KM: f64 = 10.0;
/// The fields of a throw's errors, in the order of `written`.
const ERROR_FIELDS: [&str; 5] = ["throw", "release", "spin", "phase", "arm"];
/// The largest catch radius, km.
const MAX_RADIUS_KM: f64 = 1000.0;
/// The largest catch speed, km/s.
const MAX_CATCH_SPEED_KM_S: f64 = 10.0;

/// What the dispersion statements said, until `finish` puts it together.
#[derive(Clone, Default)]
pub(super) struct PendingDispersion {
    errors: Option<(ThrowErrors, Origin)>,
    written: Option<Origin>,
    pub(super) envelope: Option<(Envelope, Origin)>,
    pub(super) correction: Option<(Correction, Origin)>,
    pub(super) navigation: Option<(Navigation, Origin)>,
    /// Where the first `navigation` was written (also one refused).
    pub(super) navigation_written: Option<Origin>,
    pub(super) station_navigation: Vec<(String, Navigation, Origin)>,
    pub(super) payload_navigation: Vec<(String, Navigation, Origin)>,
    pickup_limit: Option<(f64, Origin)>,
    /// A station's own errors, with which of its fields (`ERROR_FIELDS`) it wrote: the
    /// others are the mission's.
    station_errors: Vec<(String, ThrowErrors, [bool; 5], Origin)>,
    station_envelopes: Vec<(String, Envelope, Origin)>,
}

impl Checker<'_> {
    pub(super) fn origin(&self, span: Span) -> Origin {
        Origin {
            src: self.src.clone(),
            span,
        }
    }

    /// A non-negative quantity of `dim` at most `max` (in base units), or a diagnostic.
    pub(super) fn sigma(
        &mut self,
        e: &Expr,
        dim: Dim,
        what: &str,
        max: (f64, &str),
    ) -> Option<f64> {
        let x = self.push(self.quantity(e, dim, what))?;
        if !(0.0..=max.0).contains(&x) {
            let p = err(
                &self.src,
                Code::Range,
                e.span(),
                if x < 0.0 {
                    format!("{what} is a standard deviation: it cannot be negative")
                } else {
                    format!("{what} is over relay's limit of {}", max.1)
                },
                "out of range",
            )
            .with_help(format!("a 1-sigma error between 0 and {}", max.1));
            self.problems.push(p);
            return None;
        }
        Some(x)
    }

    /// A positive quantity of `dim` at most `max`, or a diagnostic.
    pub(super) fn bounded_positive(
        &mut self,
        e: &Expr,
        dim: Dim,
        what: &str,
        max: (f64, &str),
        help: &str,
    ) -> Option<f64> {
        let x = self.push(self.quantity(e, dim, what))?;
        if !(x > 0.0 && x <= max.0) {
            let p = err(
                &self.src,
                Code::Range,
                e.span(),
                format!("{what} must be positive and at most {}", max.1),
                if x > 0.0 { "too large" } else { "not positive" },
            )
            .with_help(help.to_string());
            self.problems.push(p);
            return None;
        }
        Some(x)
    }

    /// A block value, or a diagnostic naming what it should look like.
    pub(super) fn block_of<'a>(
        &mut self,
        v: &'a Value,
        what: &str,
        example: &str,
    ) -> Option<&'a [BlockField]> {
        match v {
            Value::Block(fields, _) => Some(fields),
            _ => {
                let p = err(
                    &self.src,
                    Code::Value,
                    v.span(),
                    format!("{what} is a block"),
                    "expected `{ ... }`",
                )
                .with_help(format!("write `{example}`"));
                self.problems.push(p);
                None
            }
        }
    }

    /// The fields of a throw's errors (`dispersion { ... }` or a station's `dispersion:`).
    fn throw_errors(&mut self, fields: &[BlockField], at: Span) -> Option<ThrowErrors> {
        self.throw_errors_written(fields, at).map(|(e, _)| e)
    }

    /// [`Self::throw_errors`], with which of `ERROR_FIELDS` were written.
    fn throw_errors_written(
        &mut self,
        fields: &[BlockField],
        at: Span,
    ) -> Option<(ThrowErrors, [bool; 5])> {
        let map = self.fields("dispersion", fields, &block_fields("dispersion"));
        let written = ERROR_FIELDS.map(|f| map.contains_key(f));
        if map.is_empty() {
            let p = err(
                &self.src,
                Code::Missing,
                at,
                "a dispersion needs `throw`, `release` or a tether's `spin`, `phase` or `arm`",
                "no errors given",
            )
            .with_help("write `dispersion { throw: 1 mm/s, release: 1 ms }`");
            self.problems.push(p);
            return None;
        }
        let mut ok = true;
        let max_speed = (MAX_SPEED_SIGMA_KM_S, "100 m/s");
        let velocity_km_s = match map.get("throw").map(|f| &f.value) {
            None => [0.0; 3],
            Some(Value::List(items, span)) => {
                if items.len() != 3 {
                    let p = err(
                        &self.src,
                        Code::Value,
                        *span,
                        format!(
                            "a throw's errors are one speed or three (R, S, W), not {}",
                            items.len()
                        ),
                        "not three",
                    )
                    .with_help("write `throw: 1 mm/s` or `throw: [0.5 mm/s, 1 mm/s, 0.5 mm/s]`");
                    self.problems.push(p);
                    ok = false;
                    [0.0; 3]
                } else {
                    let v: Vec<Option<f64>> = items
                        .iter()
                        .map(|e| self.sigma(e, Dim::SPEED, "throw", max_speed))
                        .collect();
                    ok &= v.iter().all(Option::is_some);
                    [0, 1, 2].map(|k| v[k].unwrap_or(0.0))
                }
            }
            Some(v) => match self.expr_of(v) {
                Ok(e) => match self.sigma(e, Dim::SPEED, "throw", max_speed) {
                    Some(x) => [x; 3],
                    None => {
                        ok = false;
                        [0.0; 3]
                    }
                },
                Err(p) => {
                    self.problems.push(p);
                    ok = false;
                    [0.0; 3]
                }
            },
        };
        let release_s = match map.get("release") {
            None => 0.0,
            Some(f) => {
                let r = self.expr_of(&f.value);
                match self
                    .push(r)
                    .and_then(|e| self.sigma(e, Dim::TIME, "release", (MAX_RELEASE_S, "1 h")))
                {
                    Some(x) => x,
                    None => {
                        ok = false;
                        0.0
                    }
                }
            }
        };
        let (spin_ratio, spin_rad_s) = match map.get("spin") {
            None => (Some(0.0), None),
            Some(f) => match self.spin_error(&f.value) {
                Some(Ok(r)) => (Some(r), None),
                Some(Err(w)) => (Some(0.0), Some(w)),
                None => (None, None),
            },
        };
        let phase_rad = self.optional_sigma(&map, "phase", Dim::ANGLE, (MAX_PHASE_RAD, "0.5 rad"));
        let arm_km = self.optional_sigma(&map, "arm", Dim::LENGTH, (MAX_ARM_KM, "10 km"));
        let (Some(spin_ratio), Some(phase_rad), Some(arm_km), true) =
            (spin_ratio, phase_rad, arm_km, ok)
        else {
            return None;
        };
        Some((
            ThrowErrors {
                velocity_km_s,
                release_s,
                spin_ratio,
                spin_rad_s,
                phase_rad,
                arm_km,
            },
            written,
        ))
    }

    /// A tether's spin error: a bare number is a ratio of the spin (Ok), a rate an
    /// absolute error (Err), rad/s.
    fn spin_error(&mut self, v: &Value) -> Option<Result<f64, f64>> {
        let e = self.push(self.expr_of(v))?;
        let src = self.src.clone();
        let q = self.push(self.eval(&src, e))?;
        if q.dim == Dim::NONE {
            self.sigma(e, Dim::NONE, "spin", (MAX_SPIN_RATIO, "10 %"))
                .map(Ok)
        } else {
            let rate = Dim::ANGLE.per(Dim::TIME);
            if q.dim != rate {
                let p = err(
                    &self.src,
                    Code::Dimension,
                    e.span(),
                    format!(
                        "a spin error is a ratio of the spin or a rate, found {}",
                        q.dim
                    ),
                    "not a ratio or a rate",
                )
                .with_help("write `spin: 1e-5` (of the spin) or `spin: 2e-7 rad/s`");
                self.problems.push(p);
                return None;
            }
            self.sigma(e, rate, "spin", (MAX_SPIN_RAD_S, "0.1 rad/s"))
                .map(Err)
        }
    }

    /// The fields of a catch envelope (`set catch` or a station's `catch:`).
    pub(super) fn envelope(&mut self, v: &Value, example: &str) -> Option<Envelope> {
        let fields = self.block_of(v, "a catch envelope", example)?;
        let map = self.fields("catch", fields, &block_fields("catch"));
        let radius = self
            .required(&map, "radius", "a catch envelope", v.span(), "10 m")
            .and_then(|f| {
                let e = self.push(self.expr_of(&f.value))?;
                self.bounded_positive(
                    e,
                    Dim::LENGTH,
                    "a catch radius",
                    (MAX_RADIUS_KM, "1000 km"),
                    "a grapple or net catches within metres: write e.g. `radius: 10 m`",
                )
            });
        let speed = self.required(&map, "speed", "a catch envelope", v.span(), "0.5 m/s").and_then(|f| {
            let e = self.push(self.expr_of(&f.value))?;
            self.bounded_positive(e, Dim::SPEED, "a catch speed", (MAX_CATCH_SPEED_KM_S, "10 km/s"), "how far the relative velocity may be from the plan: write e.g. `speed: 0.5 m/s`")
        });
        Some(Envelope {
            radius_km: radius?,
            speed_km_s: speed?,
        })
    }

    pub(super) fn dispersion_stmt(&mut self, fields: &[BlockField], span: Span) {
        let errors = self.throw_errors(fields, span);
        if let Some(first) = &self.dispersion.written {
            let p = err(&self.src, Code::Duplicate, span, "a second `dispersion`", "written again")
                .with_help(format!("a mission has one `dispersion` (the first is in {}); give a station its own with `dispersion: {{ ... }}` in its block", first.src.name()));
            self.problems.push(p);
            return;
        }
        self.dispersion.written = Some(self.origin(span));
        if let Some(e) = errors {
            self.dispersion.errors = Some((e, self.origin(span)));
        }
    }

    pub(super) fn set_catch(&mut self, v: &Value) {
        if let Some(e) = self.envelope(v, "set catch { radius: 10 m, speed: 0.5 m/s }") {
            self.dispersion.envelope = Some((e, self.origin(v.span())));
        }
    }

    pub(super) fn limit_pickup(&mut self, e: &Expr) {
        let Some(x) = self.push(self.quantity(e, Dim::NONE, "limit pickup")) else {
            return;
        };
        if !(x > 0.0 && x <= 1.0) {
            let p = err(
                &self.src,
                Code::Range,
                e.span(),
                "a pickup probability is a share between 0 % and 100 %",
                "out of range",
            )
            .with_help("write e.g. `limit pickup 99 %`");
            self.problems.push(p);
            return;
        }
        self.dispersion.pickup_limit = Some((x, self.origin(e.span())));
    }

    /// A station's own `catch:` and `dispersion:`.
    pub(super) fn station_dispersion(&mut self, id: &Ident, map: &HashMap<&str, &BlockField>) {
        if let Some(f) = map.get("catch")
            && let Some(e) = self.envelope(&f.value, "catch: { radius: 10 m, speed: 0.5 m/s }")
        {
            let o = self.origin(f.name.span);
            self.dispersion
                .station_envelopes
                .push((id.name.clone(), e, o));
        }
        if let Some(f) = map.get("dispersion")
            && let Some(fields) = self.block_of(
                &f.value,
                "a station's dispersion",
                "dispersion: { throw: 1 mm/s, release: 1 ms }",
            )
            && let Some((e, written)) = self.throw_errors_written(fields, f.value.span())
        {
            let o = self.origin(f.name.span);
            self.dispersion
                .station_errors
                .push((id.name.clone(), e, written, o));
        }
    }

    /// Spin-state errors where no tether tosses: the mission's with no tether at all, a
    /// station's own on a station without one (warnings: they have no effect).
    fn spin_errors_without_tethers(
        &self,
        errors: &ThrowErrors,
        at: &Origin,
        own: &[(String, ThrowErrors, [bool; 5], Origin)],
    ) -> Vec<Problem> {
        let stations = &self.program.scenario.stations;
        let tethered = |name: &str| {
            stations
                .iter()
                .any(|s| s.name == name && s.tether.is_some())
        };
        let mut ignored: Vec<(Origin, String)> = Vec::new();
        if errors.has_spin_state() && !stations.iter().any(|s| s.tether.is_some()) {
            ignored.push((at.clone(), "the mission has no tether".into()));
        }
        for (name, _, written, o) in own {
            if written[2..].iter().any(|w| *w) && !tethered(name) {
                ignored.push((o.clone(), format!("{name} has no tether")));
            }
        }
        ignored
            .into_iter()
            .map(|(o, why)| {
                Problem::warning(
                    Code::Ignored,
                    &o.src,
                    o.span,
                    format!("spin, phase and arm errors are a tether's, and {why}: they have no effect"),
                    "no tether",
                )
                .with_help("keep `throw` and `release` for an ideal station; give `spin`, `phase` and `arm` to a station with a `tether: { ... }`")
            })
            .collect()
    }

    /// Puts the dispersion together, or warns about the pieces that have no effect
    /// without a `dispersion`.
    pub(super) fn finish_dispersion(&mut self) {
        let pending = std::mem::take(&mut self.dispersion);
        let index = |name: &str| self.program.scenario.station_index(name);
        let Some((errors, at)) = pending.errors else {
            if pending.written.is_some() {
                // A `dispersion` was written but refused: its error is the diagnostic.
                return;
            }
            let search = self
                .program
                .correction_search
                .as_ref()
                .map(|(_, o)| o.clone());
            let mut unused: Vec<(&Origin, &str)> = Vec::new();
            if let Some((_, o)) = &pending.envelope {
                unused.push((o, "`set catch`"));
            }
            if let Some((_, o)) = &pending.correction {
                unused.push((o, "`correct`"));
            }
            if let Some((_, o)) = &pending.pickup_limit {
                unused.push((o, "`limit pickup`"));
            }
            if let Some(o) = &search {
                unused.push((o, "`optimize corrections`"));
            }
            let correct_at = self.correct_at.clone();
            if let Some(o) = &correct_at {
                unused.push((o, "`correct_at`"));
            }
            for (_, _, o) in &pending.station_envelopes {
                unused.push((o, "a station's `catch`"));
            }
            for (_, _, _, o) in &pending.station_errors {
                unused.push((o, "a station's `dispersion`"));
            }
            if let Some((_, o)) = &pending.navigation {
                unused.push((o, "`navigation`"));
            }
            for (_, _, o) in &pending.station_navigation {
                unused.push((o, "a station's `navigation`"));
            }
            for (_, _, o) in &pending.payload_navigation {
                unused.push((o, "a payload's `navigation`"));
            }
            for (o, what) in unused {
                self.problems.push(
                    Problem::warning(Code::Ignored, &o.src, o.span, format!("{what} has no effect: the mission has no `dispersion`"), "ignored")
                        .with_help("add `dispersion { throw: 1 mm/s, release: 1 ms }` to analyse the throws' errors"),
                );
            }
            return;
        };
        if let Some((spec, campaign)) = &self.program.campaign
            && spec
                .maintain
                .as_ref()
                .is_some_and(|m| m.burns == crate::engine::maintenance::campaign::BurnModel::Finite)
        {
            // A campaign's impulsive restores are flown as planned in every sample; a
            // finite restore's thrust arcs are not followed by the analysis's walks.
            let p = err(
                &at.src,
                Code::Field,
                at.span,
                "a dispersion flies a campaign's restores as planned impulses, and this campaign's are thrust arcs (`burns: finite`)",
                "with finite restores",
            )
            .with_help(format!(
                "analyse the campaign with `burns: impulsive`, or one cycle: remove `every` and `cycles` from the traffic (in {})",
                campaign.src.name()
            ));
            self.problems.push(p);
            return;
        }
        let ignored = self.spin_errors_without_tethers(&errors, &at, &pending.station_errors);
        self.problems.extend(ignored);
        // A grapple smaller than the coupling tolerance: the plan itself may miss by more.
        let tol_km = self.program.scenario.settings.tolerance_km;
        let envelopes = pending
            .envelope
            .iter()
            .map(|(e, o)| (e, o))
            .chain(pending.station_envelopes.iter().map(|(_, e, o)| (e, o)));
        for (e, o) in envelopes {
            if e.radius_km < tol_km {
                self.problems.push(
                    Problem::warning(
                        Code::Range,
                        &o.src,
                        o.span,
                        format!(
                            "a catch radius of {} m is below the coupling tolerance of {} m: the plan itself may miss a catch by more than the grapple reaches",
                            e.radius_km * 1e3,
                            tol_km * 1e3
                        ),
                        "below the tolerance",
                    )
                    .with_help("tighten `set tolerance` below the catch radius, or widen the radius"),
                );
            }
        }
        if let Some((_, o)) = &self.program.correction_search
            && pending.correction.is_none()
        {
            let p = err(&o.src, Code::Missing, o.span, "`optimize corrections` places the burns of a `correct`, and there is none", "nothing to place")
                .with_help("add `correct { at: [50 %, 95 %], aim: station, error: 0.1 mm/s }`: its aim and errors are kept, its times chosen");
            self.problems.push(p);
        }
        if let Some(o) = &self.correct_at
            && pending.correction.is_none()
        {
            let p = err(&o.src, Code::Missing, o.span, "`correct_at` times a flight's correction burns, and there is no `correct` to give their aim and errors", "no `correct`")
                .with_help("add `correct { at: [50 %, 95 %], aim: station, error: 0.1 mm/s }`: a flight with its own `correct_at` keeps its aim and errors");
            self.problems.push(p);
        }
        let spec = DispersionSpec {
            errors,
            // A field a station's `dispersion:` leaves out is the mission's.
            station_errors: pending
                .station_errors
                .iter()
                .filter_map(|(n, e, [throw, release, spin, phase, arm], _)| {
                    let pick = |own: bool| if own { e } else { &errors };
                    let own = ThrowErrors {
                        velocity_km_s: pick(*throw).velocity_km_s,
                        release_s: pick(*release).release_s,
                        spin_ratio: pick(*spin).spin_ratio,
                        spin_rad_s: pick(*spin).spin_rad_s,
                        phase_rad: pick(*phase).phase_rad,
                        arm_km: pick(*arm).arm_km,
                    };
                    Some((index(n)?, own))
                })
                .collect(),
            envelope: pending.envelope.map(|(e, _)| e).unwrap_or_default(),
            station_envelopes: pending
                .station_envelopes
                .iter()
                .filter_map(|(n, e, _)| Some((index(n)?, *e)))
                .collect(),
            correction: pending.correction.map(|(c, _)| c),
            pickup_limit: pending.pickup_limit.as_ref().map(|(x, _)| *x),
            navigation: pending.navigation.map(|(n, _)| n),
            station_navigation: pending
                .station_navigation
                .iter()
                .filter_map(|(n, nav, _)| Some((index(n)?, *nav)))
                .collect(),
            payload_navigation: pending
                .payload_navigation
                .iter()
                .filter_map(|(n, nav, _)| Some((*self.payload_ids.get(n)?, *nav)))
                .collect(),
        };
        self.program.scenario.dispersion = Some(spec);
        self.program.dispersion_origins = (Some(at), pending.pickup_limit.map(|(_, o)| o));
    }
}
