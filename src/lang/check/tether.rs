//! Tethers: a station's `tether: { ... }`, a free payload's `orbit: { ... }`, and the
//! catches (`catch P with T at ...`) and tosses (`eject P from T at ...`) at a tip.

use super::*;
use crate::engine::tether::{Phase, Spin, TetherSpec, TipKind, TipOp, TipTime};
use crate::lang::keyword::{Sense, SwingPhase};
use crate::lang::syntax::{PhaseAst, TipTimeAst, TipWhenAst};

/// The longest tether, km.
pub const MAX_TETHER_KM: f64 = 10_000.0;

/// `payload_at` of a payload on its own orbit.
pub(super) const FREE: usize = usize::MAX;

/// The most perigee passages a catch or toss may wait for.
const MAX_PASSAGES: usize = 100_000;

impl Checker<'_> {
    /// A station's `tether:` block, every field checked; `station_catch` is the station's
    /// own `catch:` field, which a tether station may not have.
    pub(super) fn tether_block(
        &mut self,
        v: &Value,
        station_catch: Option<&BlockField>,
    ) -> Option<TetherSpec> {
        let example = "tether: { length: 100 km, mass: 8274 kg, centroid: 45.23 km, grapple: 650 kg, spin: 0.015514 rad/s }";
        let fields = self.block_of(v, "a tether", example)?;
        let map = self.fields("tether", fields, &block_fields("tether"));
        let span = v.span();
        let mut ok = true;
        if let Some(c) = station_catch {
            let p = err(
                &self.src,
                Code::Field,
                c.name.span,
                "a tether station catches at its tip: its envelope is the tether's",
                "a station envelope beside a tether",
            )
            .with_help("move `catch: { radius: .., speed: .. }` into the `tether: { ... }` block");
            self.problems.push(p);
            ok = false;
        }
        let length = self
            .required(&map, "length", "a tether", span, "100 km")
            .and_then(|f| {
                let e = self.push(self.expr_of(&f.value))?;
                self.bounded_positive(
                    e,
                    Dim::LENGTH,
                    "a tether's length",
                    (MAX_TETHER_KM, "10000 km"),
                    "root to tip, such as `length: 100 km`",
                )
            });
        let mass = self.required_positive(&map, "mass", "a tether", span, "8274 kg", Dim::MASS);
        let grapple =
            self.required_positive(&map, "grapple", "a tether", span, "650 kg", Dim::MASS);
        let centroid = self.centroid(&map, span, length);
        let spin = self.spin(&map, span);
        let prograde = match map.get("sense") {
            None => Some(true),
            Some(f) => self
                .push(self.keyword::<Sense>(&f.value))
                .map(|s| s == Sense::Prograde),
        };
        let g_limit_g = match map.get("g_limit") {
            None => Some(None),
            Some(f) => self
                .push(self.expr_of(&f.value))
                .and_then(|e| self.positive(e, Dim::ACCEL, "g_limit"))
                .map(|a| Some(a / crate::astro::tether::gravities_km_s2(1.0))),
        };
        let spin_power = match map.get("spin_power") {
            None => Some(None),
            Some(f) => self
                .push(self.expr_of(&f.value))
                .and_then(|e| self.positive(e, Dim::POWER, "spin_power"))
                // Base units are kg km^2/s^3, a millionth of a watt.
                .map(|p| Some(p * 1e6)),
        };
        let material = match map.get("material") {
            None => Some(None),
            Some(f) => self
                .material_of(
                    &f.value,
                    "material: { strength: 3.0 GPa, density: 970 kg/m^3, safety: 2 }",
                )
                .map(Some),
        };
        let catch = match map.get("catch") {
            None => Some(None),
            Some(f) => self
                .envelope(&f.value, "catch: { radius: 10 m, speed: 0.5 m/s }")
                .map(Some),
        };
        let make = crate::astro::tether::TetherMake {
            length_km: length?,
            tether_kg: mass?,
            centroid_km: centroid?,
            grapple_kg: grapple?,
        };
        let catch = catch?;
        if catch.is_none() {
            self.tether_default_catch
                .push(self.program.scenario.stations.len());
        }
        let spec = TetherSpec {
            make,
            spin: spin?,
            prograde: prograde?,
            g_limit_g: g_limit_g?,
            spin_power_w: spin_power?,
            material: material?,
            catch: catch.unwrap_or_default(),
        };
        ok.then_some(spec)
    }

    /// `centroid`: within [0, length].
    fn centroid(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        span: Span,
        length: Option<f64>,
    ) -> Option<f64> {
        let f = self.required(map, "centroid", "a tether", span, "45.23 km")?;
        let e = self.push(self.expr_of(&f.value))?;
        let c = self.push(self.quantity(e, Dim::LENGTH, "centroid"))?;
        let l = length?;
        if !(0.0..=l).contains(&c) {
            let p = err(
                &self.src,
                Code::Range,
                e.span(),
                format!("the tether's centroid must lie on it, within [0, {l}] km from the root, not {c} km"),
                "off the tether",
            )
            .with_help("a uniform tether's centroid is at half its length, a tapered one's nearer the root");
            self.problems.push(p);
            return None;
        }
        Some(c)
    }

    /// `spin: 0.015514 rad/s` or `tip_speed: 1267 m/s`, one of the two.
    fn spin(&mut self, map: &HashMap<&str, &BlockField>, span: Span) -> Option<Spin> {
        match (map.get("spin"), map.get("tip_speed")) {
            (Some(a), Some(b)) => {
                let p = err(
                    &self.src,
                    Code::Field,
                    b.name.span,
                    "give either `spin` or `tip_speed`, not both",
                    "spin and tip_speed",
                )
                .with_help(
                    "`tip_speed` stands for the spin that gives it before any catch: keep one",
                )
                .with_label(a.name.span, "the spin");
                self.problems.push(p);
                None
            }
            (Some(f), None) if matches!(&f.value, Value::Expr(Expr::Name(id)) if id.name == "auto") =>
            {
                let s = self.program.scenario.stations.len();
                self.tether_auto.push((s, f.value.span(), self.src.clone()));
                Some(Spin::Auto)
            }
            (Some(f), None) => {
                let e = self.push(self.expr_of(&f.value))?;
                self.bounded_positive(
                    e,
                    Dim::ANGLE.per(Dim::TIME),
                    "a tether's spin",
                    (10.0, "10 rad/s"),
                    "a rate such as `spin: 0.015514 rad/s`",
                )
                .map(Spin::RateRadS)
            }
            (None, Some(f)) => {
                let e = self.push(self.expr_of(&f.value))?;
                self.bounded_positive(
                    e,
                    Dim::SPEED,
                    "a tether's tip speed",
                    (20.0, "20 km/s"),
                    "a speed about the centre of mass such as `tip_speed: 1267 m/s`",
                )
                .map(Spin::TipSpeedKmS)
            }
            (None, None) => {
                let p = err(
                    &self.src,
                    Code::Missing,
                    span,
                    "a tether needs its spin",
                    "no `spin`",
                )
                .with_help("add `spin: 0.015514 rad/s`, or `tip_speed: 1267 m/s`");
                self.problems.push(p);
                None
            }
        }
    }

    /// Every tether without its own `catch:` takes `set catch`'s envelope, if any.
    pub(super) fn finish_tethers(&mut self) {
        // Stations thrown from or to, by an `eject` or by traffic.
        let mut hopped = self.ejects_at.clone();
        for p in self
            .program
            .scenario
            .payloads
            .iter()
            .filter(|p| !p.at_tips())
        {
            hopped.insert(p.at);
            hopped.extend(p.ops.iter().map(|o| o.target));
        }
        for (s, span, src) in std::mem::take(&mut self.tether_auto) {
            if !hopped.contains(&s) {
                let name = self.program.scenario.stations[s].name.clone();
                let p = err(
                    &src,
                    Code::Tether,
                    span,
                    format!("{name}'s spin is `auto`, and no throw is aimed from or to its tip"),
                    "nothing to take the spin from",
                )
                .with_help(format!(
                    "`spin: auto` is solved with the throws aimed tip to tip (`eject P to {name}`); give it a rate (`spin: 0.015514 rad/s`) or a `tip_speed`"
                ));
                self.problems.push(p);
            }
        }
        let envelope = self.dispersion.envelope.as_ref().map(|(e, _)| *e);
        for s in std::mem::take(&mut self.tether_default_catch) {
            if let (Some(e), Some(t)) = (
                envelope,
                self.program
                    .scenario
                    .stations
                    .get_mut(s)
                    .and_then(|st| st.tether.as_mut()),
            ) {
                t.catch = e;
            }
        }
    }

    /// `at perigee [N] | TIME | EPOCH [top | bottom | phase ANGLE]`: the time as written (an
    /// epoch is resolved in `finish`) and the phase (`default` when none is written).
    fn tip_when(&mut self, w: &TipWhenAst, default: Phase) -> Option<(TipTime, Phase, bool)> {
        let mut epoch = false;
        let time = match &w.time {
            TipTimeAst::Perigee(None, _) => Some(TipTime::Perigee(1)),
            TipTimeAst::Perigee(Some(n), _) => {
                let r = self.count_between(n, "a perigee passage", 1, MAX_PASSAGES as u64);
                self.push(r).map(|n| TipTime::Perigee(n as u32))
            }
            TipTimeAst::Expr(e) => {
                let t = self.push(self.quantity(e, Dim::TIME, "a catch's or toss's time"))?;
                if !(0.0..=crate::engine::plan::MAX_MISSION_S).contains(&t) {
                    let p = err(
                        &self.src,
                        Code::Range,
                        e.span(),
                        format!("a time after the mission's start, up to 1e10 s, not {t} s"),
                        "out of range",
                    )
                    .with_help("write the time after t = 0, such as `at 2000 s`, or `at perigee`");
                    self.problems.push(p);
                    return None;
                }
                Some(TipTime::At(t))
            }
            TipTimeAst::At(e) => {
                self.at_epoch = Some(self.push(self.epoch(e))?);
                epoch = true;
                Some(TipTime::At(f64::NAN))
            }
        };
        let phase = match &w.phase {
            None => Some(default),
            Some(PhaseAst::Word(id)) => {
                self.push(self.keyword_name::<SwingPhase>(id))
                    .map(|p| match p {
                        SwingPhase::Top => Phase::Top,
                        SwingPhase::Bottom => Phase::Bottom,
                    })
            }
            Some(PhaseAst::Angle(e)) => self
                .push(self.quantity(e, Dim::ANGLE, "phase"))
                .map(|a| Phase::AngleRad(a.rem_euclid(std::f64::consts::TAU))),
        };
        Some((time?, phase?, epoch))
    }

    /// `catch P with T at ...`.
    pub(super) fn catch_stmt(
        &mut self,
        span: Span,
        payload: &Ident,
        station: &Ident,
        w: &TipWhenAst,
    ) {
        let p = self.push(self.payload_id(payload));
        let s = self.push(self.station_id(station));
        let when = self.tip_when(w, Phase::Bottom);
        let (Some(p), Some(s), Some((time, phase, epoch))) = (p, s, when) else {
            self.at_epoch = None;
            return;
        };
        let st = &self.program.scenario.stations[s];
        let refusal = if st.tether.is_none() {
            Some((
                station.span,
                format!("{} has no tether to catch with", st.name),
                "no tether",
                format!(
                    "give {} a `tether: {{ ... }}`, or throw the payload to it with `eject {} to {}`",
                    st.name, payload.name, st.name
                ),
            ))
        } else if self.payload_at[p] != FREE {
            let on = &self.program.scenario.stations[self.payload_at[p]].name;
            Some((
                payload.span,
                format!("{} is on {on} here, not free", payload.name),
                "not free",
                format!(
                    "a tether catches a payload on its own orbit: give it `orbit: {{ ... }}`, or toss it first (`eject {} from {on} at perigee`)",
                    payload.name
                ),
            ))
        } else if self.program.scenario.payloads[p].mass_kg >= st.total_mass_kg() {
            Some((
                payload.span,
                format!(
                    "{} ({} kg) is not lighter than {} with its tether ({} kg)",
                    payload.name,
                    self.program.scenario.payloads[p].mass_kg,
                    st.name,
                    st.total_mass_kg()
                ),
                "too heavy",
                "a tether catches payloads lighter than itself: lower the payload's `mass`".into(),
            ))
        } else {
            None
        };
        if self.refused(refusal) {
            return;
        }
        if self.program.scenario.payloads[p].ops.is_empty() {
            self.program.scenario.payloads[p].at = s;
        }
        self.push_tip(
            p,
            s,
            TipOp {
                kind: TipKind::Catch,
                when: time,
                phase,
                time_s: None,
            },
            span,
            epoch.then_some(w.span),
        );
        self.payload_at[p] = s;
    }

    /// `eject P [from T] at ...`: a toss from a tether's tip.
    pub(super) fn toss_stmt(
        &mut self,
        span: Span,
        payload: &Ident,
        from: Option<&Ident>,
        w: &TipWhenAst,
    ) {
        let p = self.push(self.payload_id(payload));
        let from_id = from.and_then(|f| self.push(self.station_id(f)).map(|s| (s, f)));
        let when = self.tip_when(w, Phase::Top);
        let (Some(p), Some((time, phase, epoch))) = (p, when) else {
            self.at_epoch = None;
            return;
        };
        if from.is_some() && from_id.is_none() {
            self.at_epoch = None;
            return;
        }
        let at = self.payload_at[p];
        let refusal = if at == FREE {
            Some((
                payload.span,
                format!("{} is on its own orbit here, not on a tether", payload.name),
                "not on a tip",
                "catch it first: `catch P with T at perigee`".to_string(),
            ))
        } else if let Some((f, fid)) = from_id.filter(|(f, _)| *f != at) {
            let st = |s: usize| self.program.scenario.stations[s].name.clone();
            Some((
                fid.span,
                format!("{} is on {} here, not on {}", payload.name, st(at), st(f)),
                "not where the payload is",
                format!("write `from {}` or drop `from`", st(at)),
            ))
        } else if self.program.scenario.stations[at].tether.is_none() {
            let st = &self.program.scenario.stations[at].name;
            Some((
                w.span,
                format!("{st} has no tether: an ejection from it needs a target"),
                "no tether",
                format!(
                    "write `eject {} to STATION after WAIT tof TOF` (or `hohmann`)",
                    payload.name
                ),
            ))
        } else {
            None
        };
        if self.refused(refusal) {
            return;
        }
        self.push_tip(
            p,
            at,
            TipOp {
                kind: TipKind::Toss,
                when: time,
                phase,
                time_s: None,
            },
            span,
            epoch.then_some(w.span),
        );
        self.payload_at[p] = FREE;
    }

    /// Reports a catch's or toss's refusal, (where, message, label, help), if there is
    /// one; whether there was.
    fn refused(&mut self, refusal: Option<(Span, String, &str, String)>) -> bool {
        let Some((at, msg, label, help)) = refusal else {
            return false;
        };
        self.at_epoch = None;
        let e = err(&self.src, Code::Plan, at, msg, label).with_help(help);
        self.problems.push(e);
        true
    }

    /// Adds the tip operation of payload `p` at station `s`, with its origin and, for an
    /// epoch, its deferred resolution.
    fn push_tip(&mut self, p: usize, s: usize, tip: TipOp, span: Span, epoch_span: Option<Span>) {
        self.program.scenario.payloads[p]
            .ops
            .push(Operation::at_tip(s, tip));
        self.program.op_origins[p].push(Origin {
            src: self.src.clone(),
            span,
        });
        if let (Some(at), Some(epoch)) = (epoch_span, self.at_epoch.take()) {
            let op = self.program.scenario.payloads[p].ops.len() - 1;
            self.defer_at(p, op, epoch, at);
        }
    }

    /// A payload's `orbit:` block: its elements at t = 0.
    pub(super) fn payload_orbit(&mut self, f: &BlockField) -> Option<Elements> {
        let fields = self.block_of(
            &f.value,
            "an orbit",
            "orbit: { a: 6703.5 km, e: 0, nu: 0 deg }",
        )?;
        let map = self.fields("orbit", fields, &block_fields("orbit"));
        self.elements_of(&map, f.name.span, f.value.span(), "a payload's orbit")
    }

    /// A throw aimed from or to a tether's tip is solved tip to tip; refused (true) for a
    /// payload that is also caught or tossed at a tip, and with a prescribed `vrel` (the
    /// tip's spin gives the speed).
    pub(super) fn refuse_tip_throw(
        &mut self,
        payload: (usize, &Ident),
        at: usize,
        target: (usize, &Ident),
        vrel: Option<&Ident>,
    ) -> bool {
        let stations = &self.program.scenario.stations;
        let tether = [at, target.0]
            .into_iter()
            .find(|&s| s != FREE && stations[s].tether.is_some());
        let Some(t) = tether else {
            return false;
        };
        let name = stations[t].name.clone();
        let (p, id) = payload;
        if self.program.scenario.payloads[p].at_tips() {
            let e = err(
                &self.src,
                Code::Plan,
                id.span,
                format!(
                    "{} is caught or tossed at a tip, and is not also thrown tip to tip",
                    id.name
                ),
                "a targeted throw at a tip",
            )
            .with_help(format!(
                "plan its tether hops as tosses and catches (`eject {} from {name} at perigee`, `catch {} with T at perigee`), or start it on a station and throw it with `eject {} to {name}`",
                id.name, id.name, id.name
            ));
            self.problems.push(e);
            return true;
        }
        if let Some(v) = vrel {
            let e = err(
                &self.src,
                Code::Plan,
                v.span,
                format!("{name} is a tether: its tip's spin gives the throw's speed"),
                "a prescribed v_rel at a tip",
            )
            .with_help(format!(
                "drop `vrel`; relay solves the wait, tof and phases that meet the tips (give {name} the speed with `tip_speed:` or `spin: auto`)"
            ));
            self.problems.push(e);
            return true;
        }
        false
    }
}
