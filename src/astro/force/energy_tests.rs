//! The energy of the force models: conserved along an arc of the zonal field alone, lost
//! to drag.

use super::ForceModel;
use super::stm_tests::zonal_only;
use super::tests_support::leo;

#[test]
fn the_zonal_energy_is_conserved_along_an_event_free_arc() {
    // v^2/2 - mu/r plus the zonal terms' potential is the integral of the motion of an
    // axially symmetric field: constant along any arc of zonal N alone. With the
    // zonal terms' sign flipped it drifts by 1e-6 relative over an orbit.
    let (m, s) = leo();
    for degree in [2, 3, 6, 8] {
        let zonal = zonal_only(&m, degree);
        let xi0 = zonal.energy_km2_s2(&s);
        for dt_s in [1_000.0, 5_000.0, 20_000.0] {
            let end = zonal.propagate(&s, 0.0, dt_s).unwrap();
            let xi = zonal.energy_km2_s2(&end);
            assert!(
                ((xi - xi0) / xi0).abs() < 1e-12,
                "zonal {degree} after {dt_s} s: {xi} against {xi0}"
            );
        }
    }
    // Degree 2 is the J2 model's own energy.
    let j2 = crate::astro::j2::J2Field {
        mu_km3_s2: m.mu_km3_s2,
        j2: m.zonal[2],
        radius_km: m.radius_km,
        rtol: 1e-12,
    };
    let two = zonal_only(&m, 2);
    let moved = two.propagate(&s, 0.0, 1234.0).unwrap();
    assert!((j2.energy_km2_s2(&moved) - two.energy_km2_s2(&moved)).abs() < 1e-13);
}

#[test]
fn a_station_under_drag_loses_energy() {
    // Drag alone takes energy: the energy of zonal 6 falls along every stretch of a
    // drag arc, by about the work drag does (v^2 rho B / 2 |v| dt summed).
    let (m, s) = leo();
    let drag = ForceModel {
        moon: false,
        sun: false,
        ..m
    };
    let mut prev = drag.energy_km2_s2(&s);
    let mut state = s;
    for k in 0..10 {
        state = drag.propagate(&state, 600.0 * k as f64, 600.0).unwrap();
        let xi = drag.energy_km2_s2(&state);
        assert!(xi < prev, "step {k}: {xi} after {prev}");
        prev = xi;
    }
}
