//! Each tether drawn over time: the arm from its centre of mass to its tip, turning at
//! its spin between events (and by the rephasing each next event needs, spread over the
//! interval, so the tip arrives where the event finds it), and the tip's track.

use crate::astro::Vec3;
use crate::engine::solution::TipRecord;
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
    let tips: Vec<(f64, &TipRecord)> = sol
        .events
        .iter()
        .filter(|r| r.event.station == s)
        .filter_map(|r| Some((r.event.time_s, r.tether.as_ref()?)))
        .collect();
    let Some(&(t_first, first)) = tips.first() else {
        return Vec::new();
    };
    let end = sol.mission_time_s.max(t_first);
    let turns = end * first.spin_minus_rad_s / std::f64::consts::TAU;
    let n = ((turns * FRAMES_PER_TURN) as usize).clamp(64, MAX_FRAMES);
    (0..=n)
        .filter_map(|k| {
            let t = end * k as f64 / n as f64;
            let centre = sol.station_state_at(s, t).ok()?.r_km;
            Some((t, centre, centre + arm_at(&tips, t)))
        })
        .collect()
}

/// The arm's vector (centre of mass to tip, km) at `t_s`, from the tip events around it.
fn arm_at(tips: &[(f64, &TipRecord)], t_s: f64) -> Vec3 {
    let turned = |r: &TipRecord, angle: f64, length: f64| {
        let (s, c) = angle.sin_cos();
        (r.arm_unit * c + r.axis_unit.cross(&r.arm_unit) * s) * length
    };
    let next = tips.iter().position(|(t, _)| *t > t_s);
    match next {
        // Before the first event: its arm, turned back at its spin before.
        Some(0) => {
            let (t0, r) = tips[0];
            turned(r, r.spin_minus_rad_s * (t_s - t0), r.arm_minus_km)
        }
        // Between two events: from the earlier at its spin after, plus the rephasing the
        // later needs spread over the interval.
        Some(k) => {
            let ((t0, a), (t1, b)) = (tips[k - 1], tips[k]);
            let rephase = b.rephase_deg.unwrap_or(0.0).to_radians();
            let share = (t_s - t0) / (t1 - t0);
            turned(
                a,
                a.spin_rad_s * (t_s - t0) + rephase * share,
                a.arm_plus_km,
            )
        }
        // After the last: its arm, turning at its spin after.
        None => {
            let (t0, r) = tips[tips.len() - 1];
            turned(r, r.spin_rad_s * (t_s - t0), r.arm_plus_km)
        }
    }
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
        let tips: Vec<(f64, &TipRecord)> = sol
            .events
            .iter()
            .filter_map(|r| Some((r.event.time_s, r.tether.as_ref()?)))
            .collect();
        for (k, &(t, r)) in tips.iter().enumerate() {
            // Just before each event the arm is the event's arm before.
            let before = arm_at(&tips, t - 1e-9);
            let want = r.arm_unit * r.arm_minus_km;
            assert!((before - want).norm() < 1e-6, "event {k}: {before} {want}");
        }
        let frames = arm_frames(&sol, 0);
        assert!(frames.len() > 64 && frames.len() <= MAX_FRAMES + 1);
    }
}
