//! The rigid arm against Tethers Unlimited's Tether Boost Facility (AIAA 2000-3866, Table
//! 1, the 2,500 kg design) and the conservation laws.

use super::*;
use crate::astro::{EARTH_RADIUS_KM, Elements, elements_to_state, state_to_elements};

const MU: f64 = 398_600.441_8;

fn facility() -> Arm {
    Arm {
        make: TetherMake {
            length_km: 100.0,
            tether_kg: 8274.0,
            centroid_km: 45.23,
            grapple_kg: 650.0,
        },
        root_kg: 11514.0 + 3490.0,
        held_kg: 0.0,
        spin_rad_s: 0.015514,
    }
}

/// The state at perigee of an orbit of perigee and apogee altitudes `hp`, `ha` (km).
fn at_perigee(hp: f64, ha: f64) -> State {
    let (rp, ra) = (EARTH_RADIUS_KM + hp, EARTH_RADIUS_KM + ha);
    let el = Elements {
        a_km: 0.5 * (rp + ra),
        e: (ra - rp) / (ra + rp),
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 0.0,
    };
    elements_to_state(&el, MU).unwrap()
}

/// Perigee and apogee altitudes, km.
fn altitudes(s: &State) -> (f64, f64) {
    let el = state_to_elements(s, MU).unwrap();
    (
        el.a_km * (1.0 - el.e) - EARTH_RADIUS_KM,
        el.a_km * (1.0 + el.e) - EARTH_RADIUS_KM,
    )
}

/// The table's altitudes are cut to the kilometre, not rounded: `got` in [want, want + 1).
fn cut(got: f64, want: f64, what: &str) {
    assert!(
        (want..want + 1.0).contains(&got),
        "{what}: {got} is not {want} km cut"
    );
}

fn close(got: f64, want: f64, within: f64, what: &str) {
    assert!(
        (got - want).abs() <= within,
        "{what}: {got} against {want} +- {within}"
    );
}

#[test]
fn val_the_facility_arm_and_its_loads_match_the_table() {
    let arm = facility();
    close(arm.mass_kg(), 23928.0, 0.0, "facility mass");
    close(
        arm.tip_radius_km() * 1e3,
        81644.0,
        0.5,
        "arm before the catch, m",
    );
    close(
        arm.tip_speed_km_s() * 1e3,
        1267.0,
        0.5,
        "tip speed before, m/s",
    );
    close(arm.tip_accel_g(), 2.00, 0.005, "tip g before");
    let held = Arm {
        held_kg: 2500.0,
        ..arm
    };
    close(
        held.tip_radius_km() * 1e3,
        73920.0,
        0.5,
        "arm with the payload, m",
    );
    close(
        held.tip_speed_km_s() * 1e3,
        1147.0,
        0.5,
        "tip speed after, m/s",
    );
    close(held.tip_accel_g(), 1.81, 0.005, "tip g after");
    // The spin that gives 1,267 m/s is the table's.
    close(
        arm.spin_for_tip_speed(1.267),
        0.015514,
        1e-5,
        "spin from the tip speed",
    );
}

#[test]
fn val_the_catch_and_toss_give_the_table_orbits() {
    let arm = facility();
    let centre = at_perigee(407.0, 8445.0);
    close(
        centre.v_km_s.norm() * 1e3,
        8978.0,
        0.5,
        "tether perigee speed, m/s",
    );
    // The payload waits on its 325 km circle where the tip at the bottom of the swing
    // passes: the tip's state is its own within the table's rounding.
    let bottom = Pointing::at_phase(&centre, std::f64::consts::PI, true);
    let tip = arm.tip(&centre, &bottom);
    close(
        tip.r_km.norm() - EARTH_RADIUS_KM,
        325.0,
        0.5,
        "tip altitude at the bottom",
    );
    close(
        tip.v_km_s.norm() * 1e3,
        7711.0,
        1.0,
        "tip speed at the bottom, m/s",
    );
    let caught = arm.catch(&centre, &bottom, &tip, 2500.0);
    let (hp, ha) = altitudes(&caught.centre);
    cut(hp, 399.0, "joined perigee altitude");
    cut(ha, 7199.0, "joined apogee altitude");
    close(
        caught.centre.v_km_s.norm() * 1e3,
        8858.0,
        0.5,
        "joined perigee speed, m/s",
    );
    // The next perigee: the same state on a Kepler orbit; the arm turned to the top.
    let top = Pointing::at_phase(&caught.centre, 0.0, true);
    let toss = caught.arm.toss(&caught.centre, &top, 2500.0).unwrap();
    close(
        toss.payload.v_km_s.norm() * 1e3,
        10005.0,
        1.0,
        "payload speed, m/s",
    );
    let (hp, ha) = altitudes(&toss.payload);
    cut(hp, 473.0, "payload perigee altitude");
    // GTO's apogee moves 60 km per m/s at perigee: the table's 10,005 m/s, rounded to the
    // m/s, holds it to +- 30 km (35,786 km is GEO's altitude, the aim).
    close(ha, 35786.0, 30.0, "payload apogee altitude (GTO)");
    let (hp, ha) = altitudes(&toss.centre);
    cut(hp, 391.0, "facility perigee altitude");
    cut(ha, 6105.0, "facility apogee altitude");
    let a = state_to_elements(&toss.centre, MU).unwrap().a_km;
    close(a, 9626.0, 1.0, "facility semi-major axis");
}

#[test]
fn regress_momentum_is_conserved_through_a_catch_and_a_toss() {
    let arm = facility();
    let centre = at_perigee(407.0, 8445.0);
    let p = Pointing::at_phase(&centre, 2.0, true);
    let mut payload = arm.tip(&centre, &p);
    payload.v_km_s += Vec3::new(1e-4, -2e-4, 0.0);
    let c = arm.catch(&centre, &p, &payload, 2500.0);
    let before = centre.v_km_s * arm.mass_kg() + payload.v_km_s * 2500.0;
    let after = c.centre.v_km_s * c.arm.mass_kg();
    assert!((before - after).norm() <= 1e-12 * before.norm());
    let t = c.arm.toss(&c.centre, &p, 1000.0).unwrap();
    let after_toss = t.centre.v_km_s * t.arm.mass_kg() + t.payload.v_km_s * 1000.0;
    assert!((after - after_toss).norm() <= 1e-12 * after.norm());
    assert_eq!(t.arm.spin_rad_s, c.arm.spin_rad_s, "a toss leaves the spin");
    assert!(
        c.arm.toss(&c.centre, &p, 3000.0).is_none(),
        "it holds 2,500 kg"
    );
}

#[test]
fn regress_an_ideal_catch_leaves_the_spin_and_a_closing_velocity_keeps_angular_momentum() {
    let arm = facility();
    let centre = at_perigee(407.0, 8445.0);
    let p = Pointing::at_phase(&centre, 0.7, true);
    let tip = arm.tip(&centre, &p);
    let ideal = arm.catch(&centre, &p, &tip, 2500.0);
    assert!((ideal.arm.spin_rad_s - arm.spin_rad_s).abs() <= 1e-12 * arm.spin_rad_s);
    assert!(ideal.closing_km_s.norm() == 0.0 && ideal.miss_km.norm() == 0.0);
    // A closing velocity in the plane: the orbit's and the spin's angular momentum about
    // the Earth's centre together are what they were.
    let mut payload = tip;
    payload.v_km_s += p.arm.cross(&p.axis) * 2e-3 + p.arm * 1e-3;
    let c = arm.catch(&centre, &p, &payload, 2500.0);
    let total = |s: &State, m: f64| s.r_km.cross(&s.v_km_s) * m;
    let before = total(&centre, arm.mass_kg())
        + p.axis * (arm.inertia_kg_km2() * arm.spin_rad_s)
        + total(
            &State {
                r_km: tip.r_km,
                v_km_s: payload.v_km_s,
            },
            2500.0,
        );
    let after =
        total(&c.centre, c.arm.mass_kg()) + p.axis * (c.arm.inertia_kg_km2() * c.arm.spin_rad_s);
    assert!(
        (before - after).norm() <= 1e-12 * before.norm(),
        "{before} {after}"
    );
    assert!(
        c.arm.spin_rad_s != arm.spin_rad_s,
        "the closing velocity changes the spin"
    );
}

#[test]
fn val_the_rotation_radius_of_thesis_table_3() {
    // R = v^2 / a_n, the thesis's Table 3 to its rounding, with its g of 9.81 m/s^2.
    let g = 9.81e-3;
    for (v_m_s, r4, r5) in [
        (1.0, 0.03, 0.02),
        (10.0, 2.55, 2.04),
        (50.0, 63.71, 50.97),
        (100.0, 254.84, 203.87),
        (500.0, 6371.05, 5096.84),
        (1000.0, 25484.20, 20387.36),
    ] {
        let v = v_m_s * 1e-3;
        close(radius_for_km(v, 4.0 * g) * 1e3, r4, 0.005, "4 g");
        close(radius_for_km(v, 5.0 * g) * 1e3, r5, 0.005, "5 g");
    }
    // relay's g is the standard one: 0.035 % less, so its radii are that much longer.
    let ratio = radius_for_km(1.0, gravities_km_s2(4.0)) / radius_for_km(1.0, 4.0 * g);
    close(ratio, 9.81 / 9.80665, 1e-15, "standard gravity");
}

#[test]
fn regress_the_catch_window_and_the_phase_round_trip() {
    let arm = facility();
    let a = arm.tip_accel_km_s2();
    let (half_s, edge_km_s) = arm.catch_window(0.01);
    close(half_s, (2.0 * 0.01 / a).sqrt(), 1e-12, "half-width");
    close(
        edge_km_s,
        a * half_s,
        1e-15,
        "the edge's closing speed is a_n times it",
    );
    let centre = at_perigee(407.0, 8445.0);
    for phase in [0.0, 0.5, 3.0, 5.5] {
        let p = Pointing::at_phase(&centre, phase, false);
        close(p.phase_rad(&centre), phase, 1e-12, "phase");
    }
    // A quarter turn of the spin moves the phase by a quarter turn.
    let p = Pointing::at_phase(&centre, 0.0, true);
    let q = p.turned(arm.spin_rad_s, std::f64::consts::FRAC_PI_2 / arm.spin_rad_s);
    close(
        q.phase_rad(&centre),
        std::f64::consts::FRAC_PI_2,
        1e-12,
        "turned",
    );
}

#[test]
fn val_a_material_sizes_the_tether() {
    // Spectra 2000 at 3.0 GPa, 970 kg/m^3, safety 2: V_c = sqrt(2 3e9 / (2 970)) m/s.
    let m = Material {
        strength_pa: 3.0e9,
        density_kg_m3: 970.0,
        safety: 2.0,
    };
    close(
        m.characteristic_velocity_km_s() * 1e3,
        1758.6,
        0.1,
        "V_c, m/s",
    );
    let arm = facility();
    let t = arm.catch_tension_n(2500.0);
    close(
        t,
        2.0 * 3150.0 * arm.tip_accel_km_s2() * 1e3,
        1e-9,
        "tension",
    );
    close(
        m.cross_section_m2(t),
        2.0 * t / 3.0e9,
        1e-18,
        "cross-section",
    );
    // The least mass grows as exp(VR^2): at VR = 1, m_tip sqrt(pi) e erf(1).
    let least = m.least_tether_kg(1.0, m.characteristic_velocity_km_s());
    close(
        least,
        std::f64::consts::PI.sqrt() * 1f64.exp() * 0.842_700_792_949_715,
        1e-12,
        "Moravec at VR = 1",
    );
}
