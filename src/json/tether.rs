//! The JSON of tethers: a tip event's arm and loads, and each payload at the mission's end.

use super::{ElementsJson, StateJson, arr};
use serde::Serialize;

/// A catch or toss at a tether's tip.
#[derive(Debug, Clone, Serialize)]
pub struct TipJson {
    /// Centre of mass to tip before, km.
    pub arm_minus_km: f64,
    /// Centre of mass to tip after, km.
    pub arm_plus_km: f64,
    /// The tip's speed about the centre of mass before, km/s.
    pub tip_speed_minus_km_s: f64,
    /// The tip's speed after, km/s.
    pub tip_speed_plus_km_s: f64,
    /// The tip's acceleration before, g.
    pub accel_minus_g: f64,
    /// The tip's acceleration after, g.
    pub accel_plus_g: f64,
    /// The spin after, rad/s.
    pub spin_rad_s: f64,
    /// The arm's phase from the local vertical, deg (0: the top of the swing).
    pub phase_deg: f64,
    /// The grapple's tension, N.
    pub tension_n: f64,
    /// The payload's position at the tip (just after a toss, just before a catch), km.
    pub payload_r_km: [f64; 3],
    /// Its velocity, km/s.
    pub payload_v_km_s: [f64; 3],
    /// A catch's miss from the tip, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub miss_m: Option<f64>,
    /// A catch's closing speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closing_speed_m_s: Option<f64>,
    /// A catch's window: its half-width, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_s: Option<f64>,
    /// The closing speed at the window's edges, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_speed_m_s: Option<f64>,
    /// The phase change against the free spin since the tether's previous event, deg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rephase_deg: Option<f64>,
}

impl From<&crate::engine::solution::TipRecord> for TipJson {
    fn from(t: &crate::engine::solution::TipRecord) -> Self {
        Self {
            arm_minus_km: t.arm_minus_km,
            arm_plus_km: t.arm_plus_km,
            tip_speed_minus_km_s: t.tip_speed_minus_km_s,
            tip_speed_plus_km_s: t.tip_speed_plus_km_s,
            accel_minus_g: t.accel_minus_g,
            accel_plus_g: t.accel_plus_g,
            spin_rad_s: t.spin_rad_s,
            phase_deg: t.phase_deg,
            tension_n: t.tension_n,
            payload_r_km: arr(&t.payload_r_km),
            payload_v_km_s: arr(&t.payload_v_km_s),
            miss_m: t.miss_m,
            closing_speed_m_s: t.closing_speed_m_s,
            window_s: t.window_s,
            window_speed_m_s: t.window_speed_m_s,
            rephase_deg: t.rephase_deg,
        }
    }
}

/// A payload at the mission's end.
#[derive(Debug, Clone, Serialize)]
pub struct PayloadJson {
    /// Payload name.
    pub name: String,
    /// Its osculating orbit at the mission time.
    #[serde(rename = "final")]
    pub final_: ElementsJson,
    /// Its state then.
    pub final_state: StateJson,
}
