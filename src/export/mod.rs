//! Exchange formats for other tools: the solved trajectories cut into pieces at every
//! event (velocities jump there), sampled on a fixed step, as CCSDS OEM and CZML; a
//! tether's tip (and what it holds) as its centre of mass plus the turning arm.

use crate::astro::State;
use crate::engine::arm::{ArmMotion, ArmSpan, arm_spans};
use crate::engine::{Scenario, Solution};

/// CZML for CesiumJS: stations and payloads as entities with sampled positions and trails, the
/// events as labelled points, and a clock spanning the mission.
pub mod czml;
/// CCSDS Orbit Ephemeris Messages (OEM 2.0, CCSDS 502.0-B-3), in the KVN text form: one file
/// per station and per payload, one segment per piece between events.
pub mod oem;
/// `--samples-out`: the Monte Carlo's samples as a Parquet or CSV table.
pub mod samples;

/// The sample step of the OEM and CZML when none is asked for, s.
pub const DEFAULT_STEP_S: f64 = 60.0;

/// The shortest sample step, s (the OEM writes its epochs to the microsecond).
pub const MIN_STEP_S: f64 = 1e-3;

/// The most states one export may hold (over all files): a whole-year campaign at a
/// one-minute step is about half a million per body.
pub const MAX_SAMPLES: usize = 5_000_000;

/// A body whose trajectory is exported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A relay station.
    Station,
    /// A payload.
    Payload,
    /// A tether's tip (its track is named `STATION.tip`).
    Tip,
}

/// One piece of a trajectory between two events, on one smooth arc.
#[derive(Debug, Clone)]
pub struct Piece {
    /// Start of the piece, s.
    pub t0_s: f64,
    /// End of the piece, s.
    pub t1_s: f64,
    /// When the arc it lies on starts, s (at or before `t0_s`).
    pub arc_t0_s: f64,
    /// The state at `arc_t0_s`.
    pub arc_start: State,
    /// The body's ballistic coefficient on the arc, m^2/kg.
    pub ballistic_m2_kg: f64,
    /// The arc's thrust, if it is a restore's thrust arc.
    pub thrust: Option<crate::engine::solution::SegmentThrust>,
    /// At a tether's tip, the arm from the arc's body (the centre of mass) to it.
    pub arm: Option<ArmMotion>,
    /// What the piece is: `free flight S1 -> S2`, `on S2`.
    pub what: String,
}

/// One body's trajectory over the mission.
#[derive(Debug, Clone)]
pub struct Track {
    /// The body's name.
    pub name: String,
    /// Station or payload.
    pub kind: BodyKind,
    /// Its pieces in time order, each longer than zero.
    pub pieces: Vec<Piece>,
}

/// The pieces of station `s`'s segments that lie within `[t0_s, t1_s]`.
fn station_pieces(sol: &Solution, s: usize, t0_s: f64, t1_s: f64, what: &str) -> Vec<Piece> {
    sol.station_segments[s]
        .iter()
        .filter_map(|g| {
            let (a, b) = (g.t0_s.max(t0_s), g.t1_s.min(t1_s));
            (b > a).then(|| Piece {
                t0_s: a,
                t1_s: b,
                arc_t0_s: g.t0_s,
                arc_start: g.start,
                ballistic_m2_kg: g.ballistic_m2_kg,
                thrust: g.thrust,
                arm: None,
                what: what.to_string(),
            })
        })
        .collect()
}

/// [`station_pieces`] at tether station `s`'s tip: cut again where the arm's motion
/// changes, each with its arm.
fn tip_station_pieces(
    sol: &Solution,
    s: usize,
    (t0_s, t1_s): (f64, f64),
    spans: &[ArmSpan],
    what: &str,
) -> Vec<Piece> {
    let mut out = Vec::new();
    for p in station_pieces(sol, s, t0_s, t1_s, what) {
        for &(a, b, motion) in spans {
            let (t0, t1) = (a.max(p.t0_s), b.min(p.t1_s));
            if t1 > t0 {
                out.push(Piece {
                    t0_s: t0,
                    t1_s: t1,
                    arm: Some(motion),
                    ..p.clone()
                });
            }
        }
    }
    out
}

/// Every station's and payload's trajectory, stations first.
pub fn tracks(scn: &Scenario, sol: &Solution) -> Vec<Track> {
    let end_s = sol.mission_time_s;
    let mut out: Vec<Track> = scn
        .stations
        .iter()
        .enumerate()
        .map(|(s, st)| Track {
            name: st.name.clone(),
            kind: BodyKind::Station,
            pieces: station_pieces(sol, s, 0.0, end_s, "station orbit"),
        })
        .collect();
    for (s, st) in scn.stations.iter().enumerate() {
        let spans = arm_spans(sol, s);
        if !spans.is_empty() {
            out.push(Track {
                name: format!("{}.tip", st.name),
                kind: BodyKind::Tip,
                pieces: tip_station_pieces(sol, s, (0.0, end_s), &spans, "tether's tip"),
            });
        }
    }
    for (p, spec) in scn.payloads.iter().enumerate() {
        if spec.at_tips() {
            out.push(Track {
                name: spec.name.clone(),
                kind: BodyKind::Payload,
                pieces: tip_pieces(scn, sol, p),
            });
            continue;
        }
        let mut pieces = Vec::new();
        let (mut t_s, mut on) = (spec.board_s, spec.at);
        for (arc, op) in sol.payload_arcs[p].iter().zip(&spec.ops) {
            let name = &scn.stations[on].name;
            pieces.extend(station_pieces(
                sol,
                on,
                t_s,
                arc.t0_s,
                &format!("on {name}"),
            ));
            if arc.t1_s > arc.t0_s {
                let to = &scn.stations[op.target].name;
                pieces.push(free_piece(arc, format!("free flight {name} -> {to}")));
            }
            t_s = arc.t1_s;
            on = op.target;
        }
        let last = spec.leave_s.unwrap_or(end_s).min(end_s);
        let name = &scn.stations[on].name;
        pieces.extend(station_pieces(sol, on, t_s, last, &format!("on {name}")));
        out.push(Track {
            name: spec.name.clone(),
            kind: BodyKind::Payload,
            pieces,
        });
    }
    out
}

/// The pieces of payload `p`, caught and tossed at tethers' tips: free on its own orbit
/// (or after a toss, for a revolution), then held at a tether's tip.
fn tip_pieces(scn: &Scenario, sol: &Solution, p: usize) -> Vec<Piece> {
    let end_s = sol.mission_time_s;
    let held_at = |s: usize, t0: f64, t1: f64, on: &str| {
        tip_station_pieces(sol, s, (t0, t1), &arm_spans(sol, s), on)
    };
    let mut pieces = Vec::new();
    let mut held: Option<(usize, f64)> = scn.payloads[p]
        .orbit
        .is_none()
        .then_some((scn.payloads[p].at, 0.0));
    let mut arcs = sol.payload_arcs[p].iter();
    for r in sol.events.iter().filter(|r| r.event.payload == p) {
        let st = r.event.station;
        let name = &scn.stations[st].name;
        match held.take() {
            // A toss: held until now, then free.
            Some((s, t0)) => {
                let on = format!("on {}'s tip", scn.stations[s].name);
                pieces.extend(held_at(s, t0, r.event.time_s, &on));
                if let Some(a) = arcs.next().filter(|a| a.t1_s > a.t0_s) {
                    pieces.push(free_piece(a, format!("free flight, tossed from {name}")));
                }
            }
            // A catch: the free flight before it is its toss's arc, or its own orbit's.
            None => {
                if r.event.partner == usize::MAX
                    && let Some(a) = arcs.next()
                    && a.t1_s > a.t0_s
                {
                    let what = format!("free flight on its own orbit, caught by {name}");
                    pieces.push(free_piece(a, what));
                }
                held = Some((st, r.event.time_s));
            }
        }
    }
    if let Some((s, t0)) = held {
        let on = format!("on {}'s tip", scn.stations[s].name);
        pieces.extend(held_at(s, t0, end_s, &on));
    }
    // Never caught: its own orbit over the mission.
    if let (true, Some(el)) = (pieces.is_empty(), scn.payloads[p].orbit)
        && end_s > 0.0
        && let Ok(start) = crate::astro::elements_to_state(&el, sol.mu_km3_s2)
    {
        let own = crate::engine::solution::Segment {
            t0_s: scn.payloads[p].board_s,
            t1_s: end_s,
            start,
            ballistic_m2_kg: scn.payload_ballistic_m2_kg(p),
            thrust: None,
        };
        pieces.push(free_piece(&own, "free flight on its own orbit".into()));
    }
    pieces
}

/// The piece of a payload's free flight along arc `a`.
fn free_piece(a: &crate::engine::solution::Segment, what: String) -> Piece {
    Piece {
        t0_s: a.t0_s,
        t1_s: a.t1_s,
        arc_t0_s: a.t0_s,
        arc_start: a.start,
        ballistic_m2_kg: a.ballistic_m2_kg,
        thrust: None,
        arm: None,
        what,
    }
}

/// The sample times of a piece: its start, every `step_s` after, and its end.
pub fn sample_times(piece: &Piece, step_s: f64) -> Vec<f64> {
    let n = ((piece.t1_s - piece.t0_s) / step_s).ceil().max(1.0) as usize;
    let mut ts: Vec<f64> = (0..n)
        .map(|k| piece.t0_s + k as f64 * step_s)
        .filter(|&t| t < piece.t1_s)
        .collect();
    ts.push(piece.t1_s);
    ts
}

/// The widest turn of a tether's arm between two samples of its tip, rad (10 deg): what
/// an OEM reader's interpolation follows to well under a metre on a 100 km arm.
pub const ARM_SPACING_RAD: f64 = std::f64::consts::PI / 18.0;

/// The step a piece is sampled at for a written `step_s`: that, or at a tether's tip at
/// most [`ARM_SPACING_RAD`] of its arm's turn.
pub fn piece_step_s(piece: &Piece, step_s: f64) -> f64 {
    match &piece.arm {
        Some(arm) if arm.rate_rad_s != 0.0 => {
            step_s.min((ARM_SPACING_RAD / arm.rate_rad_s.abs()).max(MIN_STEP_S))
        }
        _ => step_s,
    }
}

/// How many states sampling every track at `step_s` gives (a tip's pieces finer, by
/// [`piece_step_s`]); refused over [`MAX_SAMPLES`].
pub fn count_samples(tracks: &[Track], step_s: f64) -> Result<usize, String> {
    count_samples_by(
        tracks,
        |p| piece_step_s(p, step_s),
        &format!("sampling every {step_s} s"),
        "choose a longer step",
    )
}

/// How many states sampling each piece at its own `step_s(piece)` gives (its start, its
/// end, and at most a step apart between); refused over [`MAX_SAMPLES`], the error
/// saying `how` it sampled and the `remedy`, and refused for a mission with no events.
pub fn count_samples_by(
    tracks: &[Track],
    step_s: impl Fn(&Piece) -> f64,
    how: &str,
    remedy: &str,
) -> Result<usize, String> {
    if tracks.iter().all(|t| t.pieces.is_empty()) {
        return Err(
            "the mission has no events, so it spans no time to write: add a throw (`eject ...`) or a traffic".into(),
        );
    }
    let mut n = 0.0;
    for p in tracks.iter().flat_map(|t| &t.pieces) {
        n += ((p.t1_s - p.t0_s) / step_s(p)).ceil().max(1.0) + 1.0;
    }
    if n > MAX_SAMPLES as f64 {
        return Err(format!(
            "{how} gives {n:.0} states, over relay's limit of {MAX_SAMPLES}: {remedy}"
        ));
    }
    Ok(n as usize)
}

/// The states of a piece at `times_s` (absolute, within the piece), under the mission's
/// gravity (under J2 one integration of the arc, sampled by its dense output).
pub fn sample_piece(sol: &Solution, piece: &Piece, times_s: &[f64]) -> Result<Vec<State>, String> {
    let rel: Vec<f64> = times_s.iter().map(|t| t - piece.arc_t0_s).collect();
    let mut states = piece
        .arc(piece.t1_s)
        .sample(&sol.gravity, &rel)
        .map_err(|e| format!("cannot sample the trajectory: {e}"))?;
    if let Some(arm) = &piece.arm {
        for (s, &t) in states.iter_mut().zip(times_s) {
            *s = piece.at_tip(arm, s, t);
        }
    }
    Ok(states)
}

impl Piece {
    /// The tip's state at `t_s`, its centre of mass at `centre`.
    fn at_tip(&self, arm: &ArmMotion, centre: &State, t_s: f64) -> State {
        let off = arm.offset_at(t_s);
        State {
            r_km: centre.r_km + off.r_km,
            v_km_s: centre.v_km_s + off.v_km_s,
        }
    }

    /// The arc it lies on, up to `t1_s`.
    fn arc(&self, t1_s: f64) -> crate::engine::solution::Segment {
        crate::engine::solution::Segment {
            t0_s: self.arc_t0_s,
            t1_s,
            start: self.arc_start,
            ballistic_m2_kg: self.ballistic_m2_kg,
            thrust: self.thrust,
        }
    }
}

/// Where body `track` is at `t_s` (within the mission), or None outside its pieces. At
/// an event, the state after it (but at the very end, the last state).
pub fn state_at(sol: &Solution, track: &Track, t_s: f64) -> Option<State> {
    let last = track.pieces.last()?;
    let piece = track
        .pieces
        .iter()
        .find(|p| p.t0_s <= t_s && t_s < p.t1_s)
        .or((t_s == last.t1_s).then_some(last))?;
    let s = piece.arc(piece.t1_s).state_at(&sol.gravity, t_s).ok()?;
    Some(match &piece.arm {
        Some(arm) => piece.at_tip(arm, &s, t_s),
        None => s,
    })
}
