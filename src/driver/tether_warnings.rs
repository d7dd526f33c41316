//! A solved mission's warnings about its tethers: rephasings over 1 % of the spin or
//! beyond the motor's power, tethers lighter than their material allows.

use crate::engine::{EventKind, Solution};
use crate::lang::check::Program;
use crate::lang::code::Code;
use crate::lang::diag::Problem;

/// Tether events whose phasing needs a spin change over 1 % of the spin, and tethers
/// lighter than their material's least mass for the loads they carry.
pub(super) fn tether_warnings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let mut out = Vec::new();
    let scn = &prog.scenario;
    let mut light_warned = vec![false; scn.stations.len()];
    for r in &sol.events {
        let (Some(tip), Some(o)) = (&r.tether, prog.op_origin(r.event.payload, r.event.op)) else {
            continue;
        };
        let st = &scn.stations[r.event.station];
        let Some(t) = st.tether.as_ref() else {
            continue;
        };
        if let Some(dw) = tip.rephase_rate_rad_s
            && dw.abs() > 0.01 * tip.spin_minus_rad_s
        {
            out.push(Problem::warning(
                Code::Tether,
                &o.src,
                o.span,
                format!(
                    "{}'s arm must turn {:.2} deg against its free spin before this event: {:.3e} rad/s over the {:.1} s since its last, {:.2} % of its spin",
                    st.name,
                    tip.rephase_deg.unwrap_or(0.0),
                    dw,
                    tip.rephase_deg.unwrap_or(0.0).to_radians() / dw,
                    100.0 * dw.abs() / tip.spin_minus_rad_s
                ),
                "rephasing",
            )
            .with_help("time the event a spin period earlier or later, or choose its phase to suit the free spin")
            .with_topic(st.name.clone()));
        }
        let material = t.material.or(scn.settings.material);
        if let Some(m) = material
            && !light_warned[r.event.station]
        {
            // The heaviest tip load at the fastest tip speed of this event.
            let held_kg = match r.event.kind {
                EventKind::Ejection => tip.held_plus_kg + r.payload_mass_kg,
                EventKind::Attachment => tip.held_plus_kg,
            };
            let tip_kg = t.make.grapple_kg + held_kg;
            let speed = tip.tip_speed_minus_km_s.max(tip.tip_speed_plus_km_s);
            let least = m.least_tether_kg(tip_kg, speed);
            if t.make.tether_kg < least {
                light_warned[r.event.station] = true;
                out.push(Problem::warning(
                    Code::Tether,
                    &o.src,
                    o.span,
                    format!(
                        "{}'s tether ({} kg) is lighter than the least its material allows here ({least:.0} kg for {tip_kg} kg at the tip moving {:.1} m/s): it breaks",
                        st.name, t.make.tether_kg, speed * 1e3
                    ),
                    "too light",
                )
                .with_help("make the tether heavier, spin it slower, or use a stronger material"));
            }
        }
    }
    out.extend(slow_rephasings(prog, sol));
    out
}

/// Rephasings a tether's `spin_power` cannot make within their intervals.
fn slow_rephasings(prog: &Program, sol: &Solution) -> Vec<Problem> {
    let scn = &prog.scenario;
    let mut out = Vec::new();
    for u in crate::engine::maintenance::spin::spin_upkeep(scn, sol) {
        for &e in &u.too_slow {
            let r = &sol.events[e];
            let Some(o) = prog.op_origin(r.event.payload, r.event.op) else {
                continue;
            };
            let name = &scn.stations[u.station].name;
            out.push(
                Problem::warning(
                    Code::Tether,
                    &o.src,
                    o.span,
                    format!(
                        "{name}'s motor ({} W) cannot make the rephasing before this event within its interval",
                        u.power_w.unwrap_or(0.0)
                    ),
                    "rephasing too slow",
                )
                .with_help(format!("raise {name}'s `spin_power`, or time the event to suit the free spin (`report ledger` gives the energy)"))
                .with_topic(name.clone()),
            );
        }
    }
    out
}
