//! Each tether drawn over time: the arm from its centre of mass to its tip, turning at
//! its spin between events (and by the rephasing each next event needs, spread over the
//! interval, so the tip arrives where the event finds it), and the tip's track.

use crate::astro::Vec3;
use crate::engine::{Scenario, Solution};
use rerun::RecordingStream;

/// The most instants a tether is drawn at: enough for a smooth spin in the viewer, few
/// enough that a long mission's recording stays small.
pub const MAX_FRAMES: usize = 2000;

/// Instants drawn per turn of the arm.
const FRAMES_PER_TURN: f64 = 16.0;

/// One drawn instant: the time, the centre of mass and the tip, km.
pub type ArmFrame = (f64, Vec3, Vec3);

/// The arm of tether station `s` over the mission: (time, centre, tip) at evenly spread
/// instants, at most [`MAX_FRAMES`]. Empty without a tip event.
pub fn arm_frames(sol: &Solution, s: usize) -> Vec<ArmFrame> {
    let spans = crate::engine::arm::arm_spans(sol, s);
    let Some(&(_, t_first, first)) = spans.first() else {
        return Vec::new();
    };
    let end = sol.mission_time_s.max(t_first);
    let turns = end * first.rate_rad_s / std::f64::consts::TAU;
    let n = ((turns * FRAMES_PER_TURN) as usize).clamp(64, MAX_FRAMES);
    (0..=n)
        .filter_map(|k| {
            let t = end * k as f64 / n as f64;
            let centre = sol.station_state_at(s, t).ok()?.r_km;
            let arm = crate::engine::arm::span_at(&spans, t)?.offset_at(t).r_km;
            Some((t, centre, centre + arm))
        })
        .collect()
}

/// Logs every tether: `stations/NAME/tether`, the arm as a line over time;
/// `stations/NAME/tip`, the tip over time; `stations/NAME/tip_track`, the tip's path
/// (static).
pub fn log(rec: &RecordingStream, scn: &Scenario, sol: &Solution) -> Result<(), String> {
    let err = |e: rerun::RecordingStreamError| e.to_string();
    let clock = super::series::Clock::of(scn);
    let f32s = |v: &Vec3| [v.x as f32, v.y as f32, v.z as f32];
    for (s, st) in scn.stations.iter().enumerate() {
        if st.tether.is_none() {
            continue;
        }
        let frames = arm_frames(sol, s);
        if frames.is_empty() {
            continue;
        }
        let base = format!("stations/{}", st.name);
        for (t, centre, tip) in &frames {
            clock.set(rec, *t);
            rec.log(
                format!("{base}/tether"),
                &rerun::LineStrips3D::new([[f32s(centre), f32s(tip)]])
                    .with_colors([[230u8, 200, 60]])
                    .with_radii([rerun::Radius::new_ui_points(2.0)]),
            )
            .map_err(err)?;
            rec.log(
                format!("{base}/tip"),
                &rerun::Points3D::new([f32s(tip)])
                    .with_colors([[230u8, 200, 60]])
                    .with_radii([rerun::Radius::new_ui_points(3.0)]),
            )
            .map_err(err)?;
        }
        let track: Vec<[f32; 3]> = frames.iter().map(|(_, _, tip)| f32s(tip)).collect();
        rec.log_static(
            format!("{base}/tip_track"),
            &rerun::LineStrips3D::new([track])
                .with_colors([[200u8, 170, 40]])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )
        .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_drawn_arm_meets_every_event_where_the_event_found_it() {
        let text = std::fs::read_to_string("examples/tether_boost_facility.relay").unwrap();
        let (prog, _) = crate::lang::check::check_text("t.relay", &text, None).unwrap();
        let (_, sol) = crate::engine::solve::solve_tips(prog.scenario).unwrap();
        let spans = crate::engine::arm::arm_spans(&sol, 0);
        let tips: Vec<_> = sol
            .events
            .iter()
            .filter_map(|r| Some((r.event.time_s, r.tether.as_ref()?)))
            .collect();
        for (k, &(t, r)) in tips.iter().enumerate() {
            // Just before each event the arm is the event's arm before.
            let arm = crate::engine::arm::span_at(&spans, t - 1e-9).unwrap();
            let before = arm.offset_at(t - 1e-9).r_km;
            let want = r.arm_unit * r.arm_minus_km;
            assert!((before - want).norm() < 1e-6, "event {k}: {before} {want}");
        }
        let frames = arm_frames(&sol, 0);
        assert!(frames.len() > 64 && frames.len() <= MAX_FRAMES + 1);
    }
}
