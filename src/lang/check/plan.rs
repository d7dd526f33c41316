//! Payloads and their ejections: timing, options, the station each leaves from.

use super::*;
use crate::lang::keyword::{EJECT_OPTIONS, Keyword, VrelTof};

impl Checker<'_> {
    pub(super) fn payload_stmt(&mut self, id: &Ident, fields: &[BlockField], _span: Span) {
        let src = &self.src.clone();
        let map = self.fields("payload", fields, &block_fields("payload"));
        let mass = self.required_positive(&map, "mass", "a payload", id.span, "10 kg", Dim::MASS);
        self.own_navigation(id, &map, true);
        if let Some(f) = map.get("orbit") {
            self.free_payload(id, &map, f, mass);
            return;
        }
        let at = self
            .required(&map, "at", "a payload", id.span, "S1")
            .and_then(|f| self.push(self.station_ref(&f.value)));
        let ballistic_m2_kg = self.ballistic_field(&map);
        if map.contains_key("ballistic") && ballistic_m2_kg.is_none() {
            return;
        }
        let (Some(mass_kg), Some(at)) = (mass, at) else {
            return;
        };
        let station = &self.program.scenario.stations[at];
        if station.mass_kg <= mass_kg {
            let p = err(
                src,
                Code::Plan,
                map["mass"].value.span(),
                format!(
                    "payload {} ({mass_kg} kg) is not lighter than its station {} ({} kg)",
                    id.name, station.name, station.mass_kg
                ),
                "too heavy",
            )
            .with_help(
                "a station throws and catches payloads much lighter than itself: lower `mass`",
            );
            self.problems.push(p);
            return;
        }
        self.add_payload(id, (mass_kg, ballistic_m2_kg), at, None);
    }

    /// Registers payload `id` of `(mass, ballistic coefficient)`, on station `at` or free
    /// on `orbit` (then `at` is set by its first catch).
    fn add_payload(
        &mut self,
        id: &Ident,
        (mass_kg, ballistic_m2_kg): (f64, Option<f64>),
        at: usize,
        orbit: Option<Elements>,
    ) {
        if !self.register_name(id, false) {
            return;
        }
        self.payload_ids
            .insert(id.name.clone(), self.program.scenario.payloads.len());
        self.program.scenario.payloads.push(PayloadSpec {
            name: id.name.clone(),
            mass_kg,
            at: if orbit.is_some() { 0 } else { at },
            ops: vec![],
            board_s: 0.0,
            leave_s: None,
            ballistic_m2_kg,
            orbit,
        });
        self.program.op_origins.push(vec![]);
        self.payload_at
            .push(if orbit.is_some() { tether::FREE } else { at });
    }

    /// A payload declared on its own orbit (`orbit: { ... }`), free until a tether
    /// catches it.
    fn free_payload(
        &mut self,
        id: &Ident,
        map: &HashMap<&str, &BlockField>,
        orbit: &BlockField,
        mass: Option<f64>,
    ) {
        if let Some(at) = map.get("at") {
            let p = err(
                &self.src,
                Code::Field,
                at.name.span,
                "give a payload either `at` (the station it starts on) or `orbit` (its own orbit), not both",
                "at and orbit",
            )
            .with_help("a payload on its own orbit is on no station until a tether catches it");
            self.problems.push(p);
        }
        let elements = self.payload_orbit(orbit);
        let ballistic_m2_kg = self.ballistic_field(map);
        if map.contains_key("ballistic") && ballistic_m2_kg.is_none() || map.contains_key("at") {
            return;
        }
        let (Some(mass_kg), Some(elements)) = (mass, elements) else {
            return;
        };
        self.add_payload(id, (mass_kg, ballistic_m2_kg), 0, Some(elements));
    }

    pub(super) fn timing(
        &mut self,
        t: &TimingAst,
        what: &str,
        strictly_positive: bool,
    ) -> Option<Timing> {
        let src = &self.src.clone();
        match t {
            TimingAst::Hohmann(_) => Some(Timing::Hohmann),
            // Resolved against the mission epoch in `finish`.
            TimingAst::At(e) => {
                self.at_epoch = Some(self.push(self.epoch(e))?);
                Some(Timing::At(f64::NAN))
            }
            TimingAst::Expr(e) => {
                let v = self.push(self.quantity(e, Dim::TIME, what))?;
                if v < 0.0 || (strictly_positive && v == 0.0) {
                    let bound = if strictly_positive {
                        "positive"
                    } else {
                        "zero or more"
                    };
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            e.span(),
                            format!("{what} must be {bound}, got {v} s"),
                            "out of range",
                        )
                        .with_help(format!("write a {what} that is {bound}, or `hohmann`")),
                    );
                    return None;
                }
                if v > super::epoch::MAX_AT_S {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            e.span(),
                            format!(
                                "a {what} of {v:.3e} s is over relay's limit of {:e} s (317 years)",
                                super::epoch::MAX_AT_S
                            ),
                            "too long",
                        )
                        .with_help(format!("write a {what} of at most 1e10 s")),
                    );
                    return None;
                }
                Some(Timing::Seconds(v))
            }
        }
    }

    pub(super) fn eject_stmt(
        &mut self,
        span: Span,
        payload: &Ident,
        from: Option<&Ident>,
        to: &Ident,
        (after, tof): (Option<&TimingAst>, Option<&TimingAst>),
        options: &[BlockField],
    ) {
        let src = &self.src.clone();
        let p = self.push(self.payload_id(payload));
        let target = self.push(self.station_id(to));
        let from_id = from.and_then(|f| self.push(self.station_id(f)).map(|s| (s, f)));
        self.ejects_at.extend(target);
        self.ejects_at.extend(p.map(|p| self.payload_at[p]));
        // A bare `eject P to S` is estimated, as `hohmann` is.
        let hohmann = TimingAst::Hohmann(span);
        let (after, tof) = match (after, tof) {
            (None, None) => (Some(&hohmann), Some(&hohmann)),
            other => other,
        };
        let wait = match after {
            Some(t) => self.timing(t, "wait", false),
            None => {
                self.problems.push(err(src, Code::Missing, span, "this ejection does not say when", "no `after`").with_help("add `after 1000 s` (or `after hohmann`), or write `hohmann` for both wait and tof"));
                None
            }
        };
        let vrel_f = options.iter().find(|f| f.name.name == "vrel");
        let tof_t = match tof {
            Some(t) if vrel_f.is_some() => {
                let _ = t;
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        vrel_f.map_or(span, |f| f.name.span),
                        "give either `tof` or `vrel`, not both",
                        "tof and vrel",
                    )
                    .with_help("`vrel` solves for the tof that gives that v_rel: drop `tof`"),
                );
                None
            }
            Some(t) => self.timing(t, "time of flight", true),
            // With a prescribed v_rel the tof is solved for; the Hohmann tof is its guess.
            None if vrel_f.is_some() => Some(Timing::Hohmann),
            None if after.is_some() => {
                self.problems.push(
                    err(
                        src,
                        Code::Missing,
                        span,
                        "this ejection has no time of flight",
                        "no `tof`",
                    )
                    .with_help("add `tof 3500 s` or `tof hohmann`"),
                );
                None
            }
            None => None,
        };
        let mut op_fields = (0u32, Branch::Left, None);
        let map = self.fields(
            "ejection option",
            options,
            &EJECT_OPTIONS.iter().map(|o| o.word()).collect::<Vec<_>>(),
        );
        let vrel_km_s = map.get("vrel").and_then(|f| {
            let e = self.push(self.expr_of(&f.value))?;
            self.positive(e, Dim::SPEED, "vrel")
        });
        let vrel_longest = match map.get("vrel_tof") {
            Some(f) => match self.push(self.word(&f.value, "vrel_tof", &VrelTof::words())) {
                Some(w) => VrelTof::parse(w) == Some(VrelTof::Longest),
                None => return,
            },
            None => false,
        };
        if map.contains_key("vrel") && vrel_km_s.is_none() {
            return;
        }
        if let Some(f) = map.get("revs") {
            let r = self.expr_of(&f.value).and_then(|e| self.count(e, "revs"));
            op_fields.0 = self.push(r).unwrap_or(0) as u32;
        }
        if let Some(f) = map.get("branch")
            && let Some(b) = self.push(self.keyword::<Branch>(&f.value))
        {
            op_fields.1 = b;
        }
        if let Some(f) = map.get("arc")
            && let Some(a) = self.push(self.keyword::<ArcRule>(&f.value))
        {
            op_fields.2 = Some(a);
        }
        let (Some(p), Some(target)) = (p, target) else {
            return;
        };
        let at = self.payload_at[p];
        if at == tether::FREE {
            let e = err(
                src,
                Code::Plan,
                payload.span,
                format!("{} is on its own orbit here, on no station", payload.name),
                "free",
            )
            .with_help("a tether catches it first: `catch P with T at perigee`");
            self.problems.push(e);
            return;
        }
        if self.refuse_tip_throw((p, payload), at, (target, to), vrel_f.map(|f| &f.name)) {
            return;
        }
        let st = |s: usize| self.program.scenario.stations[s].name.clone();
        if let Some((f, fid)) = from_id
            && f != at
        {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    fid.span,
                    format!("{} is on {} here, not on {}", payload.name, st(at), st(f)),
                    "not where the payload is",
                )
                .with_help(format!("write `from {}` or drop `from`", st(at))),
            );
            return;
        }
        if target == at {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    to.span,
                    format!("{} is already on {}", payload.name, st(at)),
                    "target is the origin",
                )
                .with_help("eject it to another station"),
            );
            return;
        }
        let (Some(wait), Some(tof)) = (wait, tof_t) else {
            return;
        };
        let Some(hop) = self.written_phases(&map, (at, target), (wait, tof)) else {
            return;
        };
        let correct_at = match map.get("correct_at") {
            Some(f) => {
                let Some(shares) = self.correction_shares(f) else {
                    return;
                };
                self.correct_at.get_or_insert(Origin {
                    src: src.clone(),
                    span: f.name.span,
                });
                Some(shares)
            }
            None => None,
        };
        let (revs, branch, arc) = op_fields;
        self.program.scenario.payloads[p].ops.push(Operation {
            from: from_id.map(|(f, _)| f),
            target,
            wait,
            tof,
            arc,
            revs,
            branch,
            vrel_km_s,
            vrel_longest,
            at_s: None,
            tip: None,
            hop,
            correct_at,
        });
        self.program.op_origins[p].push(Origin {
            src: src.clone(),
            span,
        });
        if let (Some(TimingAst::At(e)), Some(epoch)) = (after, self.at_epoch.take()) {
            let op = self.program.scenario.payloads[p].ops.len() - 1;
            self.defer_at(p, op, epoch, e.span);
        }
        self.payload_at[p] = target;
    }
}

impl Checker<'_> {
    /// A throw's written `release_phase` and `catch_phase`, each at a tether's end, as
    /// the hop the solver starts from (None: an error; `Some(None)`: none written).
    fn written_phases(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        (from, to): (usize, usize),
        (wait, tof): (Timing, Timing),
    ) -> Option<Option<crate::engine::tether::Hop>> {
        let src = &self.src.clone();
        let phase = |this: &mut Self, name: &str, station: usize| -> Option<Option<f64>> {
            let Some(f) = map.get(name) else {
                return Some(None);
            };
            let st = &this.program.scenario.stations[station];
            if st.tether.is_none() {
                let end = if name == "release_phase" {
                    "thrower"
                } else {
                    "catcher"
                };
                this.problems.push(
                    err(
                        src,
                        Code::Plan,
                        f.name.span,
                        format!("`{name}` is the arm's phase at a tether's tip, and the {end}, {}, has no tether", st.name),
                        "no tether",
                    )
                    .with_help(format!("drop `{name}`: an ideal station throws and catches at its centre")),
                );
                return None;
            }
            let e = this.push(this.expr_of(&f.value))?;
            let rad = this.push(this.quantity(e, Dim::ANGLE, name))?;
            if !(rad.abs() <= std::f64::consts::TAU) {
                this.problems.push(
                    err(src, Code::Range, f.value.span(), format!("`{name}` must be within one turn, got {} deg", rad.to_degrees()), "out of range")
                        .with_help("write an angle from the top of the swing, such as `180 deg` for the bottom"),
                );
                return None;
            }
            Some(Some(rad.rem_euclid(std::f64::consts::TAU)))
        };
        let release = phase(self, "release_phase", from);
        let catch = phase(self, "catch_phase", to);
        let (release, catch) = (release?, catch?);
        if release.is_none() && catch.is_none() {
            return Some(None);
        }
        let scn = &self.program.scenario;
        let free = (wait == Timing::Hohmann, tof == Timing::Hohmann);
        let mut hop = crate::engine::hop::new_hop(scn, (from, to), free)?;
        hop.release_rad = release.or(hop.release_rad);
        hop.catch_rad = catch.or(hop.catch_rad);
        Some(Some(hop))
    }
}
