//! Maintenance and its means: station thrusters, the payloads' specific impulse,
//! campaigns (`every`, `cycles` in a traffic) and `maintain`.

use super::*;
use crate::engine::maintenance::campaign::{BurnModel, CampaignSpec, MaintainSpec, Trigger};
use crate::engine::scenario::Thruster;
use crate::lang::keyword::{BurnsWord, MaintainWhen, ThrusterKind};

/// `an electric` or `an electrodynamic`.
fn kind_article(k: ThrusterKind) -> &'static str {
    match k {
        ThrusterKind::Electric => "an electric",
        ThrusterKind::Electrodynamic => "an electrodynamic",
    }
}

/// The most propellant a station's tank may hold, kg.
pub const MAX_PROPELLANT_KG: f64 = 1e9;

/// The largest specific impulse, s (gridded ion thrusters reach about 10,000 s).
pub const MAX_ISP_S: f64 = 1e5;
/// The largest thrust, N.
pub const MAX_THRUST_N: f64 = 1e7;
/// The smallest thrust, N (1 uN, a cold-gas micro-thruster).
pub const MIN_THRUST_N: f64 = 1e-6;
/// The smallest and largest power of an electrodynamic tether, W.
pub const MIN_POWER_W: f64 = 1.0;
/// The largest power of an electrodynamic tether, W (a gigawatt).
pub const MAX_POWER_W: f64 = 1e9;
/// The smallest efficiency of an electrodynamic tether, uN/W.
pub const MIN_EFFICIENCY_UN_W: f64 = 0.1;
/// The largest efficiency of an electrodynamic tether, uN/W.
pub const MAX_EFFICIENCY_UN_W: f64 = 1000.0;
/// The smallest duty: one percent of an orbit.
pub const MIN_DUTY: f64 = 0.01;
/// The largest duty: half an orbit (the arcs at the two apses would overlap past it).
pub const MAX_DUTY: f64 = 0.5;
/// The smallest specific impulse, s.
pub const MIN_ISP_S: f64 = 1.0;
/// The longest period of a campaign's cycles, s (about 32 years).
pub const MAX_EVERY_S: f64 = 1e9;
/// The most cycles of a campaign.
pub const MAX_CYCLES: u64 = 100_000;

/// A campaign as written, until `finish` pairs it with `maintain`.
#[derive(Debug, Clone)]
pub(super) struct PendingCampaign {
    pub(super) traffic: crate::engine::maintenance::campaign::CycleTraffic,
    pub(super) every_s: f64,
    pub(super) cycles: usize,
    pub(super) origin: Origin,
}

impl Checker<'_> {
    /// A thruster block: `{ isp: .., thrust: .. }` (electric, the default kind) or
    /// `{ kind: electrodynamic, power: .., efficiency: .. }`, with an optional `duty`.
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
        let kind = match map.get("kind") {
            None => ThrusterKind::Electric,
            Some(f) => {
                if let Value::Expr(Expr::Name(id)) = &f.value {
                    self.warn_renamed::<ThrusterKind>(id);
                }
                self.push(self.keyword::<ThrusterKind>(&f.value))?
            }
        };
        let (foreign, help): (&[&str], &str) = match kind {
            ThrusterKind::Electric => (
                &["power", "efficiency"],
                "an electric thruster has `isp` and `thrust`; for an electrodynamic tether write `kind: electrodynamic`",
            ),
            ThrusterKind::Electrodynamic => (
                &["isp", "thrust", "propellant"],
                "an electrodynamic tether has `power` and `efficiency` and burns no propellant",
            ),
        };
        let mut ok = true;
        for name in foreign {
            if let Some(f) = map.get(name) {
                self.problems.push(
                    err(
                        src,
                        Code::Field,
                        f.name.span,
                        format!("`{name}` is not a field of {} thruster", kind_article(kind)),
                        "not of this kind",
                    )
                    .with_help(help),
                );
                ok = false;
            }
        }
        let duty = match map.get("duty") {
            None => None,
            Some(f) => Some(self.duty(f)?),
        };
        let thruster = match kind {
            ThrusterKind::Electric => self.electric(&map, *span),
            ThrusterKind::Electrodynamic => self.electrodynamic(&map, *span),
        }?;
        ok.then_some(Thruster { duty, ..thruster })
    }

    /// The `isp`, `thrust` and `propellant` of an electric thruster.
    fn electric(&mut self, map: &HashMap<&str, &BlockField>, span: Span) -> Option<Thruster> {
        let src = &self.src.clone();
        let isp = self.required_positive(map, "isp", "a thruster", span, "3000 s", Dim::TIME);
        let thrust = self.required_positive(map, "thrust", "a thruster", span, "0.5 N", Dim::FORCE);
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
            electrodynamic_power_w: None,
            duty: None,
        })
    }

    /// The `power` and `efficiency` of an electrodynamic tether: its thrust is their product.
    fn electrodynamic(&mut self, map: &HashMap<&str, &BlockField>, span: Span) -> Option<Thruster> {
        let src = &self.src.clone();
        let power = self.required_positive(
            map,
            "power",
            "an electrodynamic tether",
            span,
            "10 kW",
            Dim::POWER,
        );
        let eff = self.required_positive(
            map,
            "efficiency",
            "an electrodynamic tether",
            span,
            "33.5 uN/W",
            Dim::THRUST_PER_POWER,
        );
        // Base units: kg km^2/s^3 (1e6 W) and s/km (1e3 N/W).
        let (power_w, eff_n_w) = (power? * 1e6, eff? * 1e-3);
        for (name, x, min, max, unit) in [
            ("power", power_w, MIN_POWER_W, MAX_POWER_W, "W"),
            (
                "efficiency",
                eff_n_w * 1e6,
                MIN_EFFICIENCY_UN_W,
                MAX_EFFICIENCY_UN_W,
                "uN/W",
            ),
        ] {
            if !(min..=max).contains(&x) {
                self.problems.push(
                    err(
                        src,
                        Code::Range,
                        map[name].value.span(),
                        format!("{name} = {x:e} {unit} is outside relay's range of {min:e} to {max:e} {unit}"),
                        "out of range",
                    )
                    .with_help("electrodynamic tethers draw 1 to 100 kW at about 10 to 50 uN/W"),
                );
                return None;
            }
        }
        let thrust_n = power_w * eff_n_w;
        if !(MIN_THRUST_N..=MAX_THRUST_N).contains(&thrust_n) {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    span,
                    format!("the electrodynamic tether's thrust, efficiency x power = {thrust_n:e} N, is outside relay's range of {MIN_THRUST_N:e} to {MAX_THRUST_N:e} N"),
                    "out of range",
                )
                .with_help("give a power and an efficiency whose product is a thrust of micro- to kilonewtons"),
            );
            return None;
        }
        Some(Thruster {
            isp_s: 0.0,
            thrust_n,
            propellant_kg: None,
            electrodynamic_power_w: Some(power_w),
            duty: None,
        })
    }

    /// A thruster's `duty`: a share of the orbit above 0 and at most 100 %.
    fn duty(&mut self, f: &BlockField) -> Option<f64> {
        let r = self
            .expr_of(&f.value)
            .and_then(|e| self.quantity(e, Dim::NONE, "duty"));
        let x = self.push(r)?;
        if (MIN_DUTY..=MAX_DUTY).contains(&x) {
            return Some(x);
        }
        self.problems.push(
            err(
                &self.src,
                Code::Range,
                f.value.span(),
                format!("duty must be at least {} % and at most {} %, got {} %", MIN_DUTY * 100.0, MAX_DUTY * 100.0, x * 100.0),
                "out of range",
            )
            .with_help("the share of each orbit the thruster may thrust, centred on the apse, e.g. `duty: 40 %` (past half an orbit the arcs of the two apses would overlap)"),
        );
        None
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

    /// Whether a campaign of `cycles` cycles of `per_cycle` operations and restore burns
    /// each is over relay's limit (an error at `span` if so).
    pub(super) fn over_campaign_limit(
        &mut self,
        span: Span,
        per_cycle: usize,
        cycles: usize,
    ) -> bool {
        let total = per_cycle.saturating_mul(cycles);
        if total <= MAX_OPERATIONS {
            return false;
        }
        self.problems.push(
            err(
                &self.src,
                Code::Limit,
                span,
                format!(
                    "this campaign makes up to {total} operations and restore burns ({per_cycle} per cycle, {cycles} cycles), over relay's limit of {MAX_OPERATIONS} per mission"
                ),
                "too much traffic",
            )
            .with_help("run fewer cycles, or split the campaign into several missions that each start where the last one ended"),
        );
        true
    }

    /// The `every` and `cycles` fields of a traffic: a campaign, or None for one traffic.
    pub(super) fn campaign_fields(
        &mut self,
        map: &HashMap<&str, &BlockField>,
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
    pub(super) fn maintain_stmt(&mut self, fields: &[BlockField], span: Span) {
        let src = &self.src.clone();
        let map = self.fields("maintain", fields, &block_fields("maintain"));
        let Some(when) = self
            .required(&map, "when", "maintain", span, "deviation")
            .and_then(|f| self.push(self.keyword::<MaintainWhen>(&f.value)))
        else {
            return;
        };
        let burns = match map.get("burns") {
            None => BurnModel::Impulsive,
            Some(f) => match self.push(self.keyword::<BurnsWord>(&f.value)) {
                Some(BurnsWord::Impulsive) => BurnModel::Impulsive,
                Some(BurnsWord::Finite) => BurnModel::Finite,
                None => return,
            },
        };
        let finite_every = when == MaintainWhen::EveryCycle && burns == BurnModel::Finite;
        let threshold = match (when, map.get("threshold")) {
            (MaintainWhen::Deviation, Some(f)) | (MaintainWhen::EveryCycle, Some(f))
                if when == MaintainWhen::Deviation || finite_every =>
            {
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
                        "`threshold` is only for `when: deviation`, or for finite burns",
                        "unused",
                    )
                    .with_help("remove it, or write `when: deviation` (or `burns: finite`, where it is the restore's aim)"),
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
            MaintainSpec {
                stations,
                trigger,
                burns,
                threshold_km: threshold.filter(|_| finite_every),
            },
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
        let repeat = matches!(
            c.traffic,
            crate::engine::maintenance::campaign::CycleTraffic::Repeat(_)
        );
        if repeat && self.program.scenario.payloads.is_empty() {
            self.problems.push(
                err(&o.src, Code::Plan, o.span, "`traffic repeat` repeats the mission's payloads, and it has none", "nothing to repeat")
                    .with_help("declare the payloads of one cycle and their plan (`payload`, `catch`, `eject`), then repeat them"),
            );
            return;
        }
        if repeat {
            // Each cycle flies every operation again, and up to two restore burns a station.
            let ops = self.program.scenario.operations();
            let per_cycle = ops.saturating_add(2 * self.program.scenario.stations.len());
            let outer = std::mem::replace(&mut self.src, o.src.clone());
            let over = self.over_campaign_limit(o.span, per_cycle, c.cycles);
            self.src = outer;
            if over {
                return;
            }
        }
        if !repeat && !self.program.scenario.payloads.is_empty() {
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
