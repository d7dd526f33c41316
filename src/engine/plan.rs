//! The event graph: events of a resolved scenario in time order, what each depends on,
//! and its strongly connected components in topological order.

use super::error::EngineError;
use super::scenario::{Scenario, Timing};
use super::tether::Phase;
use serde::{Deserialize, Serialize};

mod loads;
mod scc;

use loads::Loads;

/// Ejection or attachment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// A payload leaves a station.
    Ejection,
    /// A payload is caught by a station.
    Attachment,
}

/// One event of the mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Ejection or attachment.
    pub kind: EventKind,
    /// Time, s.
    pub time_s: f64,
    /// Payload index.
    pub payload: usize,
    /// Operation index within the payload, from 0.
    pub op: usize,
    /// Station where the event happens.
    pub station: usize,
    /// The other end: target of an ejection, origin of an attachment.
    pub other: usize,
    /// Time of flight of the operation, s.
    pub tof_s: f64,
    /// The matching attachment (of an ejection) or ejection (of an attachment).
    pub partner: usize,
    /// Previous event at the same station, if any.
    pub prev_at_station: Option<usize>,
    /// Station mass (with attached payloads) just before the event, kg.
    pub station_mass_before_kg: f64,
    /// Station mass just after the event, kg.
    pub station_mass_after_kg: f64,
    /// The ballistic coefficient of the station with what it carries just after the
    /// event, m^2/kg: its own Cd A and each carried payload's, over their total mass.
    pub station_ballistic_after_m2_kg: f64,
    /// At a tether's tip, the arm's phase (None: at the centre of an ideal station). A
    /// tip's ejection is a toss with no target (its `partner` the payload's next catch at
    /// a tip, if any); a tip's attachment catches a free payload (its `partner` the toss
    /// it flew from, if any, and its `tof_s` the time since, or since the start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<super::tether::Phase>,
}

impl Event {
    /// The event of one cycle placed in a campaign: `t0_s` later, its payload after
    /// `payloads` earlier ones and its partner and previous event after `events` earlier
    /// ones.
    pub fn shifted(mut self, t0_s: f64, payloads: usize, events: usize) -> Self {
        self.time_s += t0_s;
        self.payload += payloads;
        if self.partner != usize::MAX {
            self.partner += events;
        }
        self.prev_at_station = self.prev_at_station.map(|e| e + events);
        self
    }
}

/// A strongly connected component of the event graph: its events are
/// [`EventGraph::members`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Component {
    /// Where its events are in the graph's `order`.
    pub range: std::ops::Range<usize>,
    /// Whether the events depend on each other in a cycle.
    pub cyclic: bool,
}

/// Events in time order plus their components in an order that respects dependencies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventGraph {
    /// All events, in time order (ties: payload declaration order, then operation order).
    pub events: Vec<Event>,
    /// Components in topological order.
    pub components: Vec<Component>,
    /// The events of every component, component after component (each's in time order).
    pub order: Vec<usize>,
    /// For each station, its last event (None if it has none).
    pub last_at_station: Vec<Option<usize>>,
    /// For each station, its ballistic coefficient with what it carries at t = 0, m^2/kg.
    pub initial_ballistic_m2_kg: Vec<f64>,
}

impl EventGraph {
    /// The event that the target position of ejection `e` depends on: the last event at
    /// the target station before the arrival.
    pub fn target_dependency(&self, e: usize) -> Option<usize> {
        self.events[self.events[e].partner].prev_at_station
    }

    /// The events of component `c`, in time order.
    pub fn members(&self, c: &Component) -> &[usize] {
        &self.order[c.range.clone()]
    }

    /// Number of components that needed iteration.
    pub fn cyclic_components(&self) -> usize {
        self.components.iter().filter(|c| c.cyclic).count()
    }
}

/// The latest a mission's catch may be, s after its start (317 years: the limit of an
/// `at`, a wait and a tof alone).
pub const MAX_MISSION_S: f64 = 1e10;

/// An event before the masses and links: (time, payload, sequence) orders them.
struct Raw {
    time_s: f64,
    payload: usize,
    seq: usize,
    kind: EventKind,
    op: usize,
    station: usize,
    other: usize,
    tof_s: f64,
    mass_kg: f64,
    tip: Option<super::tether::Phase>,
}

/// Checks a resolved scenario and builds its event graph.
pub fn build_graph(scn: &Scenario) -> Result<EventGraph, EngineError> {
    let (raw, order) = raw_events(scn)?;
    let mut loads = Loads::of(scn, &raw)?;
    let initial_ballistic_m2_kg: Vec<f64> = (0..scn.stations.len())
        .map(|s| loads.cda_m2[s] / loads.mass_kg[s])
        .collect();
    let (events, last_at_station) = linked_events(scn, order.iter().map(|&i| &raw[i]), &mut loads);
    for (s, m) in loads.mass_kg.iter().enumerate() {
        if !(scn.stations[s].mass_kg > 0.0) || !m.is_finite() {
            return Err(EngineError::BadReference(format!(
                "station {} must have a positive mass",
                scn.stations[s].name
            )));
        }
    }
    let (components, order) = components(&events);
    Ok(EventGraph {
        events,
        components,
        order,
        last_at_station,
        initial_ballistic_m2_kg,
    })
}

/// Every payload's throws and catches, checked, payload by payload (each payload's in its
/// own order, which is its time order), and the order of their indices in time (then
/// payload, then its own order).
fn raw_events(scn: &Scenario) -> Result<(Vec<Raw>, Vec<usize>), EngineError> {
    let n_st = scn.stations.len();
    // At most two events an operation.
    let mut raw = Vec::with_capacity(scn.payloads.iter().map(|p| 2 * p.ops.len()).sum());
    for (pi, p) in scn.payloads.iter().enumerate() {
        if p.at >= n_st {
            return Err(EngineError::BadReference(format!(
                "payload {} starts on a station that does not exist",
                p.name
            )));
        }
        if !(p.mass_kg > 0.0) || !p.mass_kg.is_finite() {
            return Err(EngineError::BadReference(format!(
                "payload {} must have a positive mass",
                p.name
            )));
        }
        if p.at_tips() {
            tip_events(scn, pi, &mut raw)?;
            continue;
        }
        let mut at = p.at;
        let mut t_s = 0.0;
        for (k, op) in p.ops.iter().enumerate() {
            let (wait_s, tof_s) = check_op(scn, pi, k, at)?;
            t_s += wait_s;
            raw.push(Raw {
                time_s: t_s,
                payload: pi,
                seq: 2 * k,
                kind: EventKind::Ejection,
                op: k,
                station: at,
                other: op.target,
                tof_s,
                mass_kg: p.mass_kg,
                tip: op.hop.and_then(|h| h.release_rad).map(Phase::AngleRad),
            });
            t_s += tof_s;
            if t_s > MAX_MISSION_S {
                return Err(EngineError::MissionTooLong {
                    payload: p.name.clone(),
                    index: Some(pi),
                    op: k + 1,
                    time_s: t_s,
                });
            }
            raw.push(Raw {
                time_s: t_s,
                payload: pi,
                seq: 2 * k + 1,
                kind: EventKind::Attachment,
                op: k,
                station: op.target,
                other: at,
                tof_s,
                mass_kg: p.mass_kg,
                tip: op.hop.and_then(|h| h.catch_rad).map(Phase::AngleRad),
            });
            at = op.target;
        }
    }
    // The keys sorted, not the events: a key is a third of an event's size, and its
    // comparison three integer ones. Each (time, payload, seq) is an event's own.
    let mut keys: Vec<(u64, usize, usize, usize)> = raw
        .iter()
        .enumerate()
        .map(|(i, r)| (total_order_key(r.time_s), r.payload, r.seq, i))
        .collect();
    keys.sort_unstable();
    Ok((raw, keys.iter().map(|k| k.3).collect()))
}

/// An integer that orders as `f64::total_cmp` orders `x`.
fn total_order_key(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The catches and tosses of payload `pi`, whose operations are all at tethers' tips, at
/// their solved times.
fn tip_events(scn: &Scenario, pi: usize, raw: &mut Vec<Raw>) -> Result<(), EngineError> {
    use super::tether::TipKind;
    let p = &scn.payloads[pi];
    let tip_error = |k: usize, time_s: f64, message: String, help: &str| EngineError::Tip {
        payload: p.name.clone(),
        index: Some(pi),
        op: k + 1,
        time_s,
        message,
        help: help.into(),
    };
    let mut on = p.orbit.is_none().then_some(p.at);
    let mut t_prev = 0.0;
    for (k, op) in p.ops.iter().enumerate() {
        let station = scn.stations.get(op.target).ok_or_else(|| {
            EngineError::BadReference(format!(
                "payload {} operation {} names a station that does not exist",
                p.name,
                k + 1
            ))
        })?;
        let (Some(tip), true) = (op.tip, station.tether.is_some()) else {
            return Err(tip_error(
                k,
                t_prev,
                format!(
                    "{} has no tether, and a payload that starts free or is caught at a tip is only caught and tossed at tethers' tips",
                    station.name
                ),
                "give the station a `tether: { ... }`, or start the payload on a station (`at:`)",
            ));
        };
        let Some(t) = tip.time_s.filter(|t| t.is_finite()) else {
            return Err(EngineError::BadReference(format!(
                "payload {} operation {} has no time yet: find the tips' passages first",
                p.name,
                k + 1
            )));
        };
        if !(t >= t_prev) || t > MAX_MISSION_S {
            return Err(tip_error(
                k,
                t,
                format!(
                    "this is before the payload's previous event (t = {} s)",
                    crate::astro::ms(t_prev)
                ),
                "give each catch and toss a later time than the one before",
            ));
        }
        let (kind, tof_s) = match (tip.kind, on) {
            (TipKind::Catch, None) => (EventKind::Attachment, t - t_prev),
            (TipKind::Toss, Some(s)) if s == op.target => (EventKind::Ejection, 0.0),
            (TipKind::Catch, Some(s)) => {
                return Err(tip_error(
                    k,
                    t,
                    format!("it is on {}, not free", scn.stations[s].name),
                    "a tether catches a free payload: toss it first (`eject P from T at ...`)",
                ));
            }
            (TipKind::Toss, _) => {
                return Err(tip_error(
                    k,
                    t,
                    format!("it is not on {}'s tip", station.name),
                    "a tether tosses only what its tip holds: catch it first",
                ));
            }
        };
        raw.push(Raw {
            time_s: t,
            payload: pi,
            seq: k,
            kind,
            op: k,
            station: op.target,
            other: op.target,
            tof_s,
            mass_kg: p.mass_kg,
            tip: Some(tip.phase),
        });
        on = (kind == EventKind::Attachment).then_some(op.target);
        t_prev = t;
    }
    Ok(())
}

/// Operation `k` of payload `pi`, thrown from station `at`: its wait and tof, s, once
/// they and its stations are checked.
fn check_op(scn: &Scenario, pi: usize, k: usize, at: usize) -> Result<(f64, f64), EngineError> {
    let n_st = scn.stations.len();
    let st_name = |s: usize| scn.stations[s].name.clone();
    let p = &scn.payloads[pi];
    let op = &p.ops[k];
    if op.target >= n_st {
        return Err(EngineError::BadReference(format!(
            "payload {} operation {} targets a station that does not exist",
            p.name,
            k + 1
        )));
    }
    if let Some(from) = op.from
        && from != at
    {
        return Err(EngineError::NotOnStation {
            payload: p.name.clone(),
            index: Some(pi),
            op: k + 1,
            stated: if from < n_st {
                st_name(from)
            } else {
                format!("#{from}")
            },
            actual: st_name(at),
        });
    }
    let tethered = |s: usize| scn.stations[s].tether.is_some();
    let phases = op
        .hop
        .map(|h| (h.release_rad.is_some(), h.catch_rad.is_some()));
    if (tethered(at) || tethered(op.target)) && phases != Some((tethered(at), tethered(op.target)))
    {
        return Err(EngineError::BadReference(format!(
            "payload {} operation {} is thrown at a tether's tip without its phases: run the estimator first",
            p.name,
            k + 1
        )));
    }
    if op.target == at {
        return Err(EngineError::TargetIsOrigin {
            payload: p.name.clone(),
            index: Some(pi),
            op: k + 1,
            station: st_name(at),
        });
    }
    let (Timing::Seconds(wait_s), Timing::Seconds(tof_s)) = (op.wait, op.tof) else {
        return Err(EngineError::BadReference(format!(
            "payload {} operation {} still has an estimated time: run the estimator first",
            p.name,
            k + 1
        )));
    };
    if !(wait_s >= 0.0) || !wait_s.is_finite() {
        return Err(EngineError::NegativeWait {
            payload: p.name.clone(),
            index: Some(pi),
            op: k + 1,
            wait_s,
        });
    }
    if !(tof_s > 0.0) || !tof_s.is_finite() {
        return Err(EngineError::NonPositiveTof {
            payload: p.name.clone(),
            index: Some(pi),
            op: k + 1,
            tof_s,
        });
    }
    Ok((wait_s, tof_s))
}

/// The events with their stations' masses and ballistic coefficients, each linked to its
/// partner and its station's previous event; and each station's last event.
fn linked_events<'r>(
    scn: &Scenario,
    raw: impl ExactSizeIterator<Item = &'r Raw>,
    loads: &mut Loads,
) -> (Vec<Event>, Vec<Option<usize>>) {
    let n_st = scn.stations.len();
    let Loads {
        mass_kg,
        cda_m2,
        changes,
    } = loads;
    let mut next_change = 0;
    let mut last_at_station: Vec<Option<usize>> = vec![None; n_st];
    let mut events = Vec::with_capacity(raw.len());
    let mut open_ejection: Vec<Option<usize>> = vec![None; scn.payloads.len()];
    for (idx, r) in raw.enumerate() {
        while next_change < changes.len() && changes[next_change].0 <= r.time_s {
            let (_, s, dm, dcda) = changes[next_change];
            mass_kg[s] += dm;
            cda_m2[s] += dcda;
            next_change += 1;
        }
        let before = mass_kg[r.station];
        let after = match r.kind {
            EventKind::Ejection => before - r.mass_kg,
            EventKind::Attachment => before + r.mass_kg,
        };
        mass_kg[r.station] = after;
        let payload_cda = scn.payload_ballistic_m2_kg(r.payload) * r.mass_kg;
        cda_m2[r.station] += match r.kind {
            EventKind::Ejection => -payload_cda,
            EventKind::Attachment => payload_cda,
        };
        let partner = match r.kind {
            EventKind::Ejection => {
                open_ejection[r.payload] = Some(idx);
                usize::MAX
            }
            // A free payload's first catch has no toss before it.
            EventKind::Attachment if r.tip.is_some() => {
                open_ejection[r.payload].take().unwrap_or(usize::MAX)
            }
            EventKind::Attachment => open_ejection[r.payload]
                .take()
                .expect("attachment follows its ejection"),
        };
        events.push(Event {
            kind: r.kind,
            time_s: r.time_s,
            payload: r.payload,
            op: r.op,
            station: r.station,
            other: r.other,
            tof_s: r.tof_s,
            partner,
            prev_at_station: last_at_station[r.station],
            station_mass_before_kg: before,
            station_mass_after_kg: after,
            station_ballistic_after_m2_kg: (cda_m2[r.station] / after).max(0.0),
            tip: r.tip,
        });
        if r.kind == EventKind::Attachment && partner != usize::MAX {
            events[partner].partner = idx;
            events[partner].tof_s = r.tof_s;
        }
        last_at_station[r.station] = Some(idx);
    }
    (events, last_at_station)
}

/// The strongly connected components of the events' dependencies, in topological order,
/// and their events, component after component.
fn components(events: &[Event]) -> (Vec<Component>, Vec<usize>) {
    let deps = |v: usize| {
        let ev = &events[v];
        // A toss aims at nothing; a free payload's first catch follows no throw.
        let other = match ev.kind {
            EventKind::Attachment if ev.partner != usize::MAX => Some(ev.partner),
            EventKind::Ejection if ev.tip.is_none() => events[ev.partner].prev_at_station,
            _ => None,
        };
        [ev.prev_at_station, other]
    };
    let c = scc::components(events.len(), deps);
    let components = c
        .ranges()
        .map(|range| Component {
            cyclic: range.len() > 1,
            range,
        })
        .collect();
    (components, c.order)
}

/// Gives every operation planned at an absolute time (`at EPOCH`) the wait that ends
/// then, after the tofs before it changed; one that now falls before the payload's
/// arrival is an error, as it is when planned.
pub fn pin_absolute(scn: &mut Scenario) -> Result<(), EngineError> {
    for (pi, p) in scn.payloads.iter_mut().enumerate() {
        let mut t_s = 0.0;
        for (k, op) in p.ops.iter_mut().enumerate() {
            if let Some(at_s) = op.at_s {
                if at_s < t_s {
                    return Err(EngineError::AtPassed {
                        payload: p.name.clone(),
                        index: Some(pi),
                        op: k + 1,
                        at_s,
                        arrival_s: t_s,
                    });
                }
                op.wait = Timing::Seconds(at_s - t_s);
            }
            t_s += op.wait.seconds().unwrap_or(0.0) + op.tof.seconds().unwrap_or(0.0);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::total_order_key;

    /// The integer keys order as `f64::total_cmp` does: negatives below -0 below +0, the
    /// infinities at the ends, NaN beyond them.
    #[test]
    fn keys_order_as_total_cmp() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -2.5,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            1.0,
            1.0 + f64::EPSILON,
            3.6e9,
            f64::INFINITY,
            f64::NAN,
        ];
        for a in xs {
            for b in xs {
                assert_eq!(
                    total_order_key(a).cmp(&total_order_key(b)),
                    a.total_cmp(&b),
                    "{a} against {b}"
                );
            }
        }
    }
}
