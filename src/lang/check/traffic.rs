//! `traffic`: two-way traffic between the ends of a route.

use super::*;
use crate::engine::maintenance::campaign::CycleTraffic;

/// The fastest throw a traffic may prescribe, km/s (faster than any orbital speed).
pub const MAX_TRAFFIC_VREL_KM_S: f64 = 30.0;

impl Checker<'_> {
    pub(super) fn traffic_stmt(&mut self, mode: &Ident, fields: &[BlockField], span: Span) {
        let src = &self.src.clone();
        let mode_v = self.push(self.keyword_name::<TrafficMode>(mode));
        let map = self.fields("traffic", fields, &block_fields("traffic"));
        if mode_v == Some(TrafficMode::Repeat) {
            self.repeat_traffic(&map, span);
            return;
        }
        let count = |this: &mut Self, name: &str| {
            this.required(&map, name, "traffic", mode.span, "1")
                .and_then(|f| {
                    let r = this.expr_of(&f.value).and_then(|e| this.count(e, name));
                    this.push(r)
                })
        };
        let raise = count(self, "raise");
        let descend = count(self, "descend");
        let mass = self.required_positive(&map, "mass", "traffic", mode.span, "10 kg", Dim::MASS);
        let from = self
            .required(&map, "from", "traffic", mode.span, "S1")
            .and_then(|f| self.push(self.station_ref(&f.value)));
        let to = self
            .required(&map, "to", "traffic", mode.span, "S5")
            .and_then(|f| self.push(self.station_ref(&f.value)));
        let prefix = |name: &str, default: &str| match map.get(name).map(|f| &f.value) {
            Some(Value::Expr(Expr::Str(s, _))) => s.clone(),
            Some(Value::Expr(Expr::Name(i))) => i.name.clone(),
            _ => default.to_string(),
        };
        let (up, down) = (prefix("up", "U"), prefix("down", "D"));
        let via = match map.get("via").map(|f| &f.value) {
            None => Some(None),
            Some(Value::List(items, _)) => self.station_list(items, "via").map(Some),
            Some(v) => self.push(self.station_ref(v)).map(|s| Some(vec![s])),
        };
        let campaign = self.campaign_fields(&map, span);
        let (Some(mode_v), Some(raise), Some(descend), Some(mass_kg), Some(from), Some(to)) =
            (mode_v, raise, descend, mass, from, to)
        else {
            return;
        };
        let Some(campaign) = campaign else { return };
        let Some(via) = via else { return };
        if let (Some(v), Some(Value::List(items, _))) = (&via, map.get("via").map(|f| &f.value)) {
            for (k, &s) in v.iter().enumerate() {
                if v[..k].contains(&s) {
                    let name = &self.program.scenario.stations[s].name;
                    self.problems.push(
                        err(
                            src,
                            Code::Plan,
                            items[k].span(),
                            format!("`via` lists {name} twice"),
                            "again",
                        )
                        .with_help("name each station between the ends once, in route order"),
                    );
                    return;
                }
            }
        }
        if let Some(v) = &via
            && v.iter().any(|&s| s == from || s == to)
        {
            let f = map["via"];
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    f.value.span(),
                    "`via` lists an end station",
                    "end station in via",
                )
                .with_help("`via` names only the stations between `from` and `to`"),
            );
            return;
        }
        if from == to {
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    span,
                    "traffic needs two different end stations",
                    "from = to",
                )
                .with_help("set `from` to the lowest and `to` to the highest station"),
            );
            return;
        }
        let stations = &self.program.scenario.stations;
        let hops = via
            .as_ref()
            .map_or(stations.len().saturating_sub(1), |v| v.len() + 1);
        let ops = (raise + descend).saturating_mul(hops.max(1));
        if ops > MAX_OPERATIONS {
            self.problems.push(
                err(
                    src,
                    Code::Limit,
                    span,
                    format!(
                        "this traffic makes up to {ops} operations, over relay's limit of {MAX_OPERATIONS} per mission"
                    ),
                    "too much traffic",
                )
                .with_help("send fewer payloads (`raise`, `descend`), or split the traffic into several missions"),
            );
            return;
        }
        // A campaign's cycles each add their throws and up to two restore burns a station.
        let per_cycle = ops.saturating_add(2 * stations.len());
        if let Some((_, cycles)) = campaign
            && self.over_campaign_limit(span, per_cycle, cycles)
        {
            return;
        }
        let stations = &self.program.scenario.stations;
        let route: Vec<usize> = std::iter::once(from)
            .chain(via.iter().flatten().copied())
            .chain(std::iter::once(to))
            .collect();
        if let Some(&s) = route.iter().find(|&&s| stations[s].mass_kg <= mass_kg) {
            let st = &stations[s];
            let f = map["mass"];
            self.problems.push(
                err(
                    src,
                    Code::Plan,
                    f.value.span(),
                    format!(
                        "the payloads ({mass_kg} kg) are not lighter than station {} ({} kg)",
                        st.name, st.mass_kg
                    ),
                    "too heavy",
                )
                .with_help(
                    "a station throws and catches payloads much lighter than itself: lower `mass`",
                ),
            );
            return;
        }
        if stations[from].elements.a_km > stations[to].elements.a_km {
            self.problems.push(
                Problem::warning(
                    Code::Plan,
                    src,
                    span,
                    format!(
                        "`from` ({}) is above `to` ({}): the `raise` payloads descend and the `descend` payloads rise",
                        stations[from].name, stations[to].name
                    ),
                    "reversed ends",
                )
                .with_help("set `from` to the lower station and `to` to the higher one"),
            );
        }
        for k in 0..raise.max(descend) {
            for (n, pre) in [(raise, &up), (descend, &down)] {
                let name = format!("{pre}{}", k + 1);
                if k < n
                    && (self.station_spans.contains_key(&name)
                        || self.payload_spans.contains_key(&name))
                {
                    self.problems.push(
                        err(
                            src,
                            Code::Duplicate,
                            span,
                            format!("traffic would define `{name}`, which exists"),
                            "name clash",
                        )
                        .with_help("set `up:` and `down:` to other name prefixes"),
                    );
                    return;
                }
            }
        }
        let vrel_km_s = match map.get("vrel") {
            None => None,
            Some(f) => {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|e| self.quantity(e, Dim::SPEED, "vrel"));
                match self.push(r) {
                    Some(v) if v > 0.0 && v <= MAX_TRAFFIC_VREL_KM_S => Some(v),
                    Some(v) => {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                f.value.span(),
                                format!("a traffic's vrel must be positive and at most {MAX_TRAFFIC_VREL_KM_S} km/s, got {v} km/s"),
                                "out of range",
                            )
                            .with_help("a launcher's v_rel is a fraction of the orbital speed, such as `vrel: 0.6 km/s`"),
                        );
                        return;
                    }
                    None => return,
                }
            }
        };
        let origin = Origin {
            src: src.clone(),
            span,
        };
        let spec = TrafficSpec {
            vrel_km_s,
            mode: mode_v,
            raise,
            descend,
            mass_kg,
            from,
            to,
            raise_prefix: up.clone(),
            descend_prefix: down.clone(),
            via: via.clone(),
        };
        if let Some((every_s, cycles)) = campaign {
            self.campaign = Some(super::maintenance::PendingCampaign {
                traffic: CycleTraffic::Chain(spec),
                every_s,
                cycles,
                origin,
            });
            return;
        }
        for (n, pre) in [(raise, &up), (descend, &down)] {
            for k in 0..n {
                self.payload_spans
                    .insert(format!("{pre}{}", k + 1), origin.clone());
            }
        }
        self.traffic.push(PendingTraffic {
            index: self.program.scenario.payloads.len(),
            spec,
            origin,
        });
    }

    /// `traffic repeat { every, cycles }`: the mission's own payloads flown every cycle.
    fn repeat_traffic(&mut self, map: &HashMap<&str, &BlockField>, span: Span) {
        let src = &self.src.clone();
        let mut others: Vec<(&&str, &&BlockField)> = map
            .iter()
            .filter(|(name, _)| !matches!(**name, "every" | "cycles"))
            .collect();
        others.sort_by_key(|(_, f)| f.name.span.start);
        for (name, f) in others {
            {
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        f.name.span,
                        format!("`traffic repeat` flies the mission's own payloads and takes no `{name}`"),
                        "not a field of a repeat",
                    )
                    .with_help("give only `every` and `cycles`; the payloads and their plan are the script's own `payload`, `catch` and `eject` statements"),
                );
            }
        }
        let written = self.campaign_written;
        let campaign = self.campaign_fields(map, span);
        let Some(campaign) = campaign else { return };
        let Some((every_s, cycles)) = campaign else {
            if !written {
                self.campaign_written = true;
            }
            self.problems.push(
                err(
                    src,
                    Code::Field,
                    span,
                    "`traffic repeat` needs `every` and `cycles`",
                    "no period",
                )
                .with_help("write e.g. `traffic repeat { every: 30 day, cycles: 12 }`"),
            );
            return;
        };
        self.campaign = Some(super::maintenance::PendingCampaign {
            traffic: CycleTraffic::Repeat(Vec::new()),
            every_s,
            cycles,
            origin: Origin {
                src: src.clone(),
                span,
            },
        });
    }

    pub(super) fn resolve_free(&mut self) {
        if self.free_names.is_empty() {
            return;
        }
        let names = std::mem::take(&mut self.free_names);
        let mut ids = Vec::new();
        for (id, src) in &names {
            // Each name is checked in the context of the file it was written in.
            let outer = std::mem::replace(&mut self.src, src.clone());
            if let Some(k) = self.push(self.payload_id(id)) {
                ids.push(k);
            }
            self.src = outer;
        }
        if let Some((spec, _)) = self.program.optimize.as_mut() {
            spec.free = Some(ids);
        }
    }

    pub(super) fn generate_traffic(&mut self) {
        // Where each traffic's payloads end up once all are inserted (in declaration
        // order: each after the explicit payloads declared before it and earlier traffic).
        let pending = std::mem::take(&mut self.traffic);
        let mut before = 0;
        for t in &pending {
            let count = t.spec.raise + t.spec.descend;
            let start = t.index + before;
            self.program
                .traffic
                .push((t.spec.clone(), start..start + count));
            before += count;
        }
        for t in pending.into_iter().rev() {
            match generate_traffic(&self.program.scenario, &t.spec) {
                Ok(payloads) => {
                    for (k, p) in payloads.into_iter().enumerate() {
                        let origins = vec![t.origin.clone(); p.ops.len()];
                        self.program.op_origins.insert(t.index + k, origins);
                        self.program.scenario.payloads.insert(t.index + k, p);
                    }
                }
                Err(e) => self.problems.push(
                    err(
                        &t.origin.src,
                        Code::Traffic,
                        t.origin.span,
                        format!("cannot generate this traffic: {e}"),
                        "this traffic",
                    )
                    .with_help(match &e {
                        crate::engine::EngineError::TrafficVrel { min_km_s, .. } => format!(
                            "give `vrel` at least {min_km_s:.4} km/s, or drop it for Hohmann hops"
                        ),
                        _ => "the two end stations must differ and have different periods".into(),
                    }),
                ),
            }
        }
    }
}
