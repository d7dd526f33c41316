//! A tether's arm over the solved mission: from its centre of mass to its tip at any
//! time, turning at its spin between tip events and by the rephasing each next event
//! needs, spread over the interval, so that the tip arrives where the event finds it.

use super::solution::{Solution, TipRecord};
use crate::astro::{State, Vec3};
use serde::{Deserialize, Serialize};

/// The arm turning at a constant rate over one interval between tip events.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmMotion {
    /// When the arm is `arm_km`, s.
    pub t_ref_s: f64,
    /// Centre of mass to tip then, km.
    pub arm_km: Vec3,
    /// The unit spin axis.
    pub axis: Vec3,
    /// The rate it turns at, rad/s.
    pub rate_rad_s: f64,
}

impl ArmMotion {
    /// The tip's place and velocity relative to the centre of mass at `t_s`.
    pub fn offset_at(&self, t_s: f64) -> State {
        let (s, c) = (self.rate_rad_s * (t_s - self.t_ref_s)).sin_cos();
        let r = self.arm_km * c + self.axis.cross(&self.arm_km) * s;
        State {
            r_km: r,
            v_km_s: self.axis.cross(&r) * self.rate_rad_s,
        }
    }
}

/// One span of the arm's motion: from, to (s; infinite before the first tip event and
/// after the last) and the motion.
pub type ArmSpan = (f64, f64, ArmMotion);

/// The arm of station `s` over the mission, span by span between its tip events (empty
/// without one).
pub fn arm_spans(sol: &Solution, s: usize) -> Vec<ArmSpan> {
    let tips: Vec<(f64, &TipRecord)> = sol
        .events
        .iter()
        .filter(|r| r.event.station == s)
        .filter_map(|r| Some((r.event.time_s, r.tether.as_ref()?)))
        .collect();
    let (Some(&(t_first, first)), Some(&(t_last, last))) = (tips.first(), tips.last()) else {
        return Vec::new();
    };
    let motion = |t_ref_s: f64, r: &TipRecord, length_km: f64, rate_rad_s: f64| ArmMotion {
        t_ref_s,
        arm_km: r.arm_unit * length_km,
        axis: r.axis_unit,
        rate_rad_s,
    };
    let mut spans = vec![(
        f64::NEG_INFINITY,
        t_first,
        motion(t_first, first, first.arm_minus_km, first.spin_minus_rad_s),
    )];
    for w in tips.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        let rephase_rad = b.rephase_deg.unwrap_or(0.0).to_radians();
        let rate = if t1 > t0 {
            a.spin_rad_s + rephase_rad / (t1 - t0)
        } else {
            a.spin_rad_s
        };
        spans.push((t0, t1, motion(t0, a, a.arm_plus_km, rate)));
    }
    spans.push((
        t_last,
        f64::INFINITY,
        motion(t_last, last, last.arm_plus_km, last.spin_rad_s),
    ));
    spans
}

/// The span of `spans` that holds `t_s` (at an event, the one after it).
pub fn span_at(spans: &[ArmSpan], t_s: f64) -> Option<&ArmMotion> {
    spans
        .iter()
        .find(|(a, b, _)| *a <= t_s && t_s < *b)
        .or(spans.last())
        .map(|(_, _, m)| m)
}
