//! Maintenance and its means: station thrusters, the payloads' specific impulse,
//! campaigns (`every`, `cycles` in a traffic) and `maintain`.

use super::*;
use crate::engine::campaign::{CampaignSpec, MaintainSpec, Trigger};
use crate::engine::scenario::Thruster;
use crate::lang::keyword::MaintainWhen;

/// The most propellant a station's tank may hold, kg.
pub const MAX_PROPELLANT_KG: f64 = 1e9;

/// The largest specific impulse, s (gridded ion thrusters reach about 10,000 s).
pub const MAX_ISP_S: f64 = 1e5;
/// The largest thrust, N.
pub const MAX_THRUST_N: f64 = 1e7;
/// The smallest thrust, N (1 uN, a cold-gas micro-thruster).
pub const MIN_THRUST_N: f64 = 1e-6;
/// The smallest specific impulse, s.
pub const MIN_ISP_S: f64 = 1.0;
/// The longest period of a campaign's cycles, s (about 32 years).
pub const MAX_EVERY_S: f64 = 1e9;
/// The most cycles of a campaign.
pub const MAX_CYCLES: u64 = 100_000;

/// A campaign as written, until `finish` pairs it with `maintain`.
#[derive(Debug, Clone)]
pub(super) struct PendingCampaign {
    pub(super) traffic: TrafficSpec,
    pub(super) every_s: f64,
    pub(super) cycles: usize,
    pub(super) origin: Origin,
}

impl Checker<'_> {
    /// A `{ isp: ..., thrust: ... }` block.
    pub(super) fn thruster(&mut self, v: &Value) -> Option<Thruster> {
        let src = &self.src.clone();
        let Value::Block(fields, span) = v else {
            self.problems.push(
                err(
                    src,
                    Code::Value,
                    v.span(),
                    "a thruster is a block",
                    "expected `{ ... }`",
                )
                .with_help("write `thruster: { isp: 3000 s, thrust: 0.5 N }`"),
            );
            return None;
        };
        let map = self.fields("thruster", fields, &block_fields("thruster"));
        let isp = self.required_positive(&map, "isp", "a thruster", *span, "3000 s", Dim::TIME);
        let thrust =
            self.required_positive(&map, "thrust", "a thruster", *span, "0.5 N", Dim::FORCE);
        let (isp_s, thrust_n) = (isp?, thrust? * 1e3);
        for (name, x, min, max, unit) in [
            ("isp", isp_s, MIN_ISP_S, MAX_ISP_S, "s"),
            ("thrust", thrust_n, MIN_THRUST_N, MAX_THRUST_N, "N"),
        ] {
            if !(min..=max).contains(&x) {
                let f = map[name];
                self.problems.push(
                    err(
                        src,
                        Code::Range,
                        f.value.span(),
                        format!("{name} = {x:e} {unit} is outside relay's range of {min:e} to {max:e} {unit}"),
                        "out of range",
                    )
                    .with_help(
                        "electric thrusters have an isp of 1000 to 10000 s and a thrust under 1 N",
                    ),
                );
                return None;
            }
        }
        let propellant_kg = match map.get("propellant") {
            None => None,
            Some(f) => {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|e| self.quantity(e, Dim::MASS, "propellant"));
                let kg = self.push(r)?;
                if !(kg > 0.0 && kg <= MAX_PROPELLANT_KG) {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            f.value.span(),
                            format!("propellant = {kg:e} kg is outside relay's range of more than 0 and at most {MAX_PROPELLANT_KG:e} kg"),
                            "out of range",
                        )
                        .with_help("give the propellant the station carries for its restores, e.g. `propellant: 200 kg`"),
                    );
                    return None;
                }
                Some(kg)
            }
        };
        Some(Thruster {
            isp_s,
            thrust_n,
            propellant_kg,
        })
    }

    /// `set payload_isp 300 s`.
    pub(super) fn payload_isp(&mut self, v: &Value) {
        if let Some(x) = self.setting(
            v,
            (Dim::TIME, "payload_isp"),
            |x| x > 0.0 && x <= MAX_ISP_S,
            |x| format!("payload_isp must be positive and at most {MAX_ISP_S:e} s, got {x} s"),
            "a storable bipropellant engine has about 300 s",
        ) {
            self.program.scenario.settings.payload_isp_s = x;
        }
    }

    /// The `every` and `cycles` fields of a traffic: a campaign, or None for one traffic.
    pub(super) fn campaign_fields(
        &mut self,
        map: &HashMap<&str, &Field>,
        span: Span,
    ) -> Option<Option<(f64, usize)>> {
        let src = &self.src.clone();
        let (every, cycles) = (map.get("every"), map.get("cycles"));
        // A campaign written but refused: `maintain` then has nothing more to say.
        self.campaign_written |= every.is_some() || cycles.is_some();
        match (every, cycles) {
            (None, None) => Some(None),
            (Some(f), None) | (None, Some(f)) => {
                let missing = if every.is_none() { "every" } else { "cycles" };
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        f.name.span,
                        format!("a repeated traffic needs both `every` and `cycles`; `{missing}` is missing"),
                        "half a campaign",
                    )
                    .with_help("write e.g. `every: 4 day, cycles: 50`"),
                );
                None
            }
            (Some(e), Some(c)) => {
                let every_s = self
                    .push(self.expr_of(&e.value))
                    .and_then(|x| self.positive(x, Dim::TIME, "every"));
                let n = self.push(
                    self.expr_of(&c.value)
                        .and_then(|x| self.count_between(x, "cycles", 1, MAX_CYCLES)),
                );
                let (every_s, n) = (every_s?, n?);
                if every_s > MAX_EVERY_S {
                    self.problems.push(
                        err(
                            src,
                            Code::Limit,
                            e.value.span(),
                            format!("every = {every_s:e} s is over relay's limit of {MAX_EVERY_S:e} s (about 32 years)"),
                            "too long",
                        )
                        .with_help("cycles repeat traffic within a mission: give a period of days or weeks"),
                    );
                    return None;
                }
                if n == 0 {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            c.value.span(),
                            "a campaign needs at least one cycle",
                            "zero",
                        )
                        .with_help("write e.g. `cycles: 50`"),
                    );
                    return None;
                }
                if self.campaign.is_some() {
                    self.problems.push(
                        err(src, Code::Plan, span, "a mission has one repeated traffic", "second campaign")
                            .with_help("merge the campaigns into one traffic, or run them as separate missions"),
                    );
                    return None;
                }
                Some(Some((every_s, n)))
            }
        }
    }

    /// `maintain { when: ..., threshold: ..., stations: [...] }`.
    pub(super) fn maintain_stmt(&mut self, fields: &[Field], span: Span) {
        let src = &self.src.clone();
        let map = self.fields("maintain", fields, &block_fields("maintain"));
        let Some(when) = self
            .required(&map, "when", "maintain", span, "deviation")
            .and_then(|f| self.push(self.keyword::<MaintainWhen>(&f.value)))
        else {
            return;
        };
        let threshold = match (when, map.get("threshold")) {
            (MaintainWhen::Deviation, Some(f)) => {
                let Some(x) = self
                    .push(self.expr_of(&f.value))
                    .and_then(|e| self.positive(e, Dim::LENGTH, "threshold"))
                else {
                    return;
                };
                Some(x)
            }
            (MaintainWhen::Deviation, None) => {
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        span,
                        "`when: deviation` needs a `threshold`",
                        "no threshold",
                    )
                    .with_help("write e.g. `threshold: 5 km` (the largest change of a, rp or ra)"),
                );
                return;
            }
            (_, Some(f)) => {
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        f.name.span,
                        "`threshold` is only for `when: deviation`",
                        "unused",
                    )
                    .with_help("remove it, or write `when: deviation`"),
                );
                return;
            }
            (_, None) => None,
        };
        let stations = match map.get("stations").map(|f| &f.value) {
            None => None,
            Some(Value::List(items, _)) => {
                let Some(ids) = self.station_list(items, "stations") else {
                    return;
                };
                // A station listed twice would be restored twice in one cycle.
                if let Some(k) = (1..ids.len()).find(|&k| ids[..k].contains(&ids[k])) {
                    let name = self.program.scenario.stations[ids[k]].name.clone();
                    self.problems.push(
                        err(
                            src,
                            Code::Duplicate,
                            items[k].span(),
                            format!("`stations` lists {name} twice"),
                            "listed again",
                        )
                        .with_help(format!("list {name} once")),
                    );
                    return;
                }
                Some(ids)
            }
            Some(v) => {
                let Some(s) = self.push(self.station_ref(v)) else {
                    return;
                };
                Some(vec![s])
            }
        };
        if self.maintain.is_some() {
            self.problems.push(
                err(
                    src,
                    Code::Duplicate,
                    span,
                    "a mission has one `maintain`",
                    "second maintain",
                )
                .with_help("put every station in one `maintain`"),
            );
            return;
        }
        let trigger = match when {
            MaintainWhen::Never => Trigger::Never,
            MaintainWhen::EveryCycle => Trigger::EveryCycle,
            MaintainWhen::Deviation => Trigger::Deviation {
                threshold_km: threshold.unwrap_or(0.0),
            },
        };
        self.maintain = Some((
            MaintainSpec { stations, trigger },
            Origin {
                src: src.clone(),
                span,
            },
        ));
    }

    /// Pairs the campaign with `maintain` and checks what a campaign excludes; refuses
    /// to design a network around prescribed-v_rel throws (the traffic is regenerated for
    /// every candidate, and their tofs with it).
    pub(super) fn finish_campaign(&mut self) {
        let vrel = self
            .program
            .scenario
            .payloads
            .iter()
            .any(|p| p.ops.iter().any(|o| o.vrel_km_s.is_some()));
        if let (true, Some((spec, o))) = (vrel, &self.program.optimize)
            && spec.network.is_some()
        {
            let p = err(
                &o.src,
                Code::Plan,
                o.span,
                "`optimize network` cannot design around prescribed-v_rel throws",
                "network design with vrel",
            )
            .with_help(
                "design the network with `tof hohmann` throws, then prescribe v_rel on the designed script",
            );
            self.problems.push(p);
        }
        let maintain = self.maintain.take();
        let Some(c) = self.campaign.take() else {
            if let Some((_, o)) = maintain.filter(|_| !self.campaign_written) {
                self.problems.push(
                    err(&o.src, Code::Plan, o.span, "`maintain` needs a repeated traffic", "nothing to maintain")
                        .with_help("add `every:` and `cycles:` to a `traffic`, such as `every: 4 day, cycles: 50`"),
                );
            }
            return;
        };
        let o = &c.origin;
        if !self.program.scenario.payloads.is_empty() {
            self.problems.push(
                err(&o.src, Code::Plan, o.span, "a repeated traffic is the whole mission: it cannot be mixed with other payloads", "campaign")
                    .with_help("remove the other `payload`s and `traffic`s, or drop `every` and `cycles`"),
            );
            return;
        }
        if let Some((_, opt)) = &self.program.optimize {
            self.problems.push(
                err(
                    &opt.src,
                    Code::Plan,
                    opt.span,
                    "a repeated traffic cannot be optimized",
                    "campaign",
                )
                .with_help("optimize one cycle's traffic (without `every` and `cycles`) first"),
            );
            return;
        }
        self.program.maintain_origin = maintain.as_ref().map(|m| m.1.clone());
        self.program.campaign = Some((
            CampaignSpec {
                traffic: c.traffic,
                every_s: c.every_s,
                cycles: c.cycles,
                maintain: maintain.map(|m| m.0),
            },
            c.origin,
        ));
    }
}
