//! What the recordings hold row by row: the elements as true stairs, a Monte Carlo's
//! catches apart with their axes, and the calendar timeline of a mission with an epoch.

use super::{entity_names, recorded};

/// The stations' elements are true stairs in the recording: every row at its own time,
/// and every change of value made within a millisecond (the old value held until just
/// before the event), so the viewer cannot join two rows of one time into a ramp.
#[test]
fn regress_element_series_are_stairs_not_ramps() {
    let rec = recorded("stairs.rrd", "tests/campaigns/campaign_short.relay", &[]);
    let timeline = rerun::TimelineName::from("mission_time");
    let scalars = rerun::Scalars::descriptor_scalars().component;
    for entity in ["/series/S5/da", "/series/S1/a", "/series/S3/e"] {
        let mut rows: Vec<(i64, f64)> = Vec::new();
        for c in rec
            .iter_physical_chunks()
            .filter(|c| c.entity_path().to_string() == entity && !c.is_static())
        {
            let times = c.timelines()[&timeline].times_raw().to_vec();
            let values: Vec<f64> = c
                .iter_slices::<f64>(scalars)
                .map(|v| v.first().copied().unwrap_or(f64::NAN))
                .collect();
            rows.extend(times.into_iter().zip(values));
        }
        rows.sort_by_key(|r| r.0);
        assert!(rows.len() > 10, "{entity}: {} rows", rows.len());
        let mut jumps = 0;
        for w in rows.windows(2) {
            let ((t0, v0), (t1, v1)) = (w[0], w[1]);
            assert!(t1 > t0, "{entity}: two rows at {t0} ns");
            if v1 != v0 {
                jumps += 1;
                assert!(
                    t1 - t0 <= 1_000_000,
                    "{entity}: a ramp from {v0} to {v1} over {} s",
                    (t1 - t0) as f64 * 1e-9
                );
            }
        }
        assert!(jumps > 5, "{entity}: {jumps} jumps");
    }
}

/// A Monte Carlo's recording: the sampled flights around each arc, and each catch's
/// sampled misses beside the others (its own place on the view's x axis), with its
/// envelope labelled and its R, S, W axes.
#[test]
fn regress_a_monte_carlo_recording_draws_each_catch_apart_with_axes() {
    let rec = recorded(
        "mc.rrd",
        "examples/base_case_dispersion.relay",
        &["--samples", "50"],
    );
    let entities = entity_names(&rec);
    for e in [
        "/payloads/U1/samples",
        "/dispersion/U1_1",
        "/dispersion/U1_1/misses",
        "/dispersion/U1_1/envelope",
        "/dispersion/U1_1/axes",
        "/dispersion/D1_4/axes",
    ] {
        assert!(entities.contains(&e.to_string()), "{e}: {entities:?}");
    }
    // Each catch's own place: a transform on its entity.
    let placed = rec
        .iter_physical_chunks()
        .filter(|c| {
            c.entity_path().to_string().starts_with("/dispersion/")
                && c.entity_path().to_string().matches('/').count() == 2
                && c.component_descriptors()
                    .any(|d| d.component.as_str().contains("translation"))
        })
        .count();
    assert_eq!(placed, 8, "a translation for each of the 8 catches");
}

/// With an epoch, every temporal chunk is also on the calendar timeline `mission_epoch`,
/// t = 0 at the epoch (UTC, nanoseconds since the Unix epoch).
#[test]
fn regress_a_mission_with_an_epoch_is_recorded_on_the_calendar_too() {
    let rec = recorded("epoch.rrd", "examples/leo_drag.relay", &[]);
    let (time, epoch) = (
        rerun::TimelineName::from("mission_time"),
        rerun::TimelineName::from("mission_epoch"),
    );
    let mut chunks = 0;
    for c in rec.iter_physical_chunks().filter(|c| !c.is_static()) {
        let (t, e) = (&c.timelines()[&time], c.timelines().get(&epoch));
        let e = e.unwrap_or_else(|| panic!("{} has no calendar time", c.entity_path()));
        for (t_ns, e_ns) in t.times_raw().iter().zip(e.times_raw()) {
            // 2031-03-20T12:00:00 UTC (the example's epoch) is 1,931,774,400 s after
            // 1970-01-01T00:00:00 UTC (no leap second falls between them and 2031 yet).
            assert_eq!(
                e_ns - t_ns,
                1_931_774_400_000_000_000,
                "{}",
                c.entity_path()
            );
        }
        chunks += 1;
    }
    assert!(chunks > 10, "{chunks}");
}
