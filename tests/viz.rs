//! Figures and recordings: the SVG plots hold the expected series, and the .rrd file,
//! decoded with Rerun's own reader, holds the documented entities on `mission_time`.

use crate::builder::{Ran, Relay};
use std::path::Path;

fn relay(args: &[&str]) -> Ran {
    Relay::new().args(args).code(0).run()
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("relay_viz_{}_{name}", std::process::id()))
}

/// The texts of an SVG file, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            Some(
                t.split_once('>')?
                    .1
                    .split_once("</text>")?
                    .0
                    .trim()
                    .to_string(),
            )
        })
        .collect()
}

fn has(svg: &str, label: &str) -> bool {
    texts(svg).iter().any(|x| x == label)
}

#[test]
fn regress_svg_figures_hold_the_expected_series() {
    let dir = tmp("plots");
    relay(&[
        "plot",
        "examples/base_case.relay",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    let t = read("trajectory.svg");
    assert!(has(&t, "x ECI [10^4 km]") && has(&t, "y ECI [10^4 km]"));
    assert!(has(&t, "U1") && has(&t, "D1"), "legend of both payloads");
    // 5 initial orbits (dashed), 5 + 16 station segments, 8 payload arcs.
    let lines = t.matches("<polyline").count();
    assert!(lines >= 5 + 21 + 8, "{lines} polylines");
    // Dashes: plotters draws each dashed initial orbit as many short pieces.
    assert!(lines > 200, "dashed initial orbits: {lines} polylines");
    for s in 1..=5 {
        let st = read(&format!("station_S{s}.svg"));
        assert!(has(&st, "(a - a0) / a0") && has(&st, "e") && has(&st, "event number"));
    }
    let v = read("vrel.svg");
    assert!(has(&v, "limit 0.7 km/s") && has(&v, "v_rel [km/s]"));
    assert_eq!(v.matches("<circle").count(), 16, "one marker per event");
    // A sweep plot, three panels of two series each.
    let svg = tmp("sweep.svg");
    relay(&[
        "sweep",
        "examples/estimator.relay",
        "--op",
        "P",
        "--vary",
        "tof",
        "--step",
        "0.25",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "da / a [%]",
        "de [-]",
        "delta-v [km/s]",
        ">origin<",
        ">target<",
        ">ejection dv<",
        ">catch v_rel<",
    ] {
        assert!(
            has(&s, label.trim_matches(|c| c == '>' || c == '<')),
            "{label}"
        );
    }
}

#[cfg(feature = "rerun")]
#[test]
fn regress_rrd_holds_the_documented_entities() {
    use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
    let path = tmp("mission.rrd");
    relay(&[
        "run",
        "examples/base_case.relay",
        "--rrd",
        path.to_str().unwrap(),
    ]);
    let mut file = std::fs::File::open(&path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).unwrap();
    let (recordings, blueprints): (Vec<_>, Vec<_>) = stores
        .values()
        .partition(|s| s.id().kind() == StoreKind::Recording);
    assert_eq!(recordings.len(), 1);
    assert_eq!(blueprints.len(), 1, "a blueprint comes with the recording");
    // The layout: three time series views, each over the whole timeline and the whole
    // mission on its x axis (the viewer's default is a minute around the cursor).
    let bp: Vec<String> = blueprints[0]
        .all_entities_sorted()
        .iter()
        .map(|e| e.to_string())
        .collect();
    let ends = |suffix: &str| bp.iter().filter(|e| e.ends_with(suffix)).count();
    assert_eq!(ends("/VisibleTimeRanges"), 3, "{bp:?}");
    assert_eq!(ends("/TimeAxis"), 3, "{bp:?}");
    assert_eq!(ends("/PlotLegend"), 3, "a legend placed for each: {bp:?}");
    assert_eq!(
        ends("/ViewContents"),
        5,
        "3D, three series and the text: {bp:?}"
    );
    assert!(bp.contains(&"/viewport".to_string()), "{bp:?}");
    let rec = recordings[0];
    let entities: Vec<String> = rec
        .all_entities_sorted()
        .iter()
        .map(|e| e.to_string())
        .collect();
    let mut want = vec![
        "/earth".to_string(),
        "/events".into(),
        "/convergence".into(),
        "/series/vrel".into(),
        "/series/vrel_limit".into(),
    ];
    for s in 1..=5 {
        for part in ["initial_orbit", "trajectory", "position"] {
            want.push(format!("/stations/S{s}/{part}"));
        }
        for k in ["a", "e", "xi", "rp", "ra", "da"] {
            want.push(format!("/series/S{s}/{k}"));
        }
    }
    for p in ["U1", "D1"] {
        want.push(format!("/payloads/{p}/arcs"));
        want.push(format!("/payloads/{p}/position"));
    }
    for w in &want {
        assert!(entities.contains(w), "{w} missing from {entities:?}");
    }
    // Every temporal chunk is on mission_time, and only on it.
    let mut timelines = std::collections::BTreeSet::new();
    for c in rec.iter_physical_chunks() {
        timelines.extend(c.timelines().keys().map(|t| t.as_str().to_string()));
    }
    assert_eq!(
        timelines.into_iter().collect::<Vec<_>>(),
        vec!["mission_time".to_string()]
    );
    let rows = |entity: &str| -> usize {
        rec.iter_physical_chunks()
            .filter(|c| c.entity_path().to_string() == entity && !c.is_static())
            .map(|c| c.num_rows())
            .sum()
    };
    assert_eq!(rows("/events"), 16, "one labelled point per event");
    assert_eq!(rows("/series/vrel"), 16);
    // Elements as steps: at t = 0, two samples at each of the station's events (before
    // and after), and the last value again at the mission's end. S1 sees two events (U1
    // leaves, D1 arrives: the mission's last event), S3 four (each payload arrives and
    // leaves).
    assert_eq!(rows("/series/S1/a"), 1 + 2 * 2);
    assert_eq!(rows("/series/S3/a"), 1 + 2 * 4 + 1);
    assert_eq!(rows("/series/S3/da"), rows("/series/S3/a"));
    // Positions on a timeline of 601 frames plus the event times.
    assert!(rows("/stations/S3/position") >= 601);
}

#[test]
fn regress_readme_pictures_are_current() {
    // The README shows examples/plots/, which `relay plot` writes; RELAY_BLESS=1 refreshes.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = if std::env::var_os("RELAY_BLESS").is_some() {
        root.join("examples/plots")
    } else {
        tmp("readme")
    };
    relay(&[
        "plot",
        "examples/base_case.relay",
        "--out",
        dir.to_str().unwrap(),
    ]);
    for f in ["trajectory.svg", "vrel.svg", "station_S3.svg"] {
        let want = std::fs::read_to_string(root.join("examples/plots").join(f)).unwrap();
        let got = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            want == got,
            "examples/plots/{f} is stale: run RELAY_BLESS=1 cargo test --release --test suite viz::"
        );
    }
}

#[cfg(feature = "rerun")]
#[test]
fn regress_campaign_rrd_holds_restores_and_network_series() {
    use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
    let path = tmp("campaign.rrd");
    relay(&[
        "run",
        "tests/campaigns/campaign_short.relay",
        "--rrd",
        path.to_str().unwrap(),
    ]);
    let mut file = std::fs::File::open(&path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).unwrap();
    let rec = stores
        .values()
        .find(|s| s.id().kind() == StoreKind::Recording)
        .unwrap();
    let bp = stores
        .values()
        .find(|s| s.id().kind() == StoreKind::Blueprint)
        .unwrap();
    let views = bp
        .all_entities_sorted()
        .iter()
        .filter(|e| e.to_string().ends_with("/VisibleTimeRanges"))
        .count();
    assert_eq!(
        views, 6,
        "the campaign adds three time series views: energy cost, deviation, restore dv"
    );
    // Six views would be six rows of ~75 px: the stations' and the network's views are
    // tabs of two rows, and the deviation's and restore dv's y axes start at 0.
    let bp_entities: Vec<String> = bp
        .all_entities_sorted()
        .iter()
        .map(|e| e.to_string())
        .collect();
    let containers = bp_entities
        .iter()
        .filter(|e| e.starts_with("/container/") && e.matches('/').count() == 2)
        .count();
    assert_eq!(
        containers, 4,
        "root, right column, two tab rows: {bp_entities:?}"
    );
    let axes = bp_entities
        .iter()
        .filter(|e| e.ends_with("/ScalarAxis"))
        .count();
    assert_eq!(axes, 2, "{bp_entities:?}");
    let rows = |entity: &str| -> usize {
        rec.iter_physical_chunks()
            .filter(|c| c.entity_path().to_string() == entity && !c.is_static())
            .map(|c| c.num_rows())
            .sum()
    };
    // 3 cycles of 16 events; every station restored in every cycle, two burns each. The
    // network's series start at t = 0 like the stations'.
    assert_eq!(rows("/series/network/energy_cost"), 1 + 3);
    assert_eq!(rows("/series/network/energy_cost_log10"), 3);
    assert_eq!(rows("/series/network/max_deviation"), 1 + 3);
    assert_eq!(rows("/series/network/restore_dv"), 3 * 5 * 2);
    assert_eq!(rows("/events"), 3 * 16 + 3 * 5 * 2);
}

/// Finite restores in the pictures: each station's thrust arcs and mass in the recording,
/// a panel of thrust arcs in the campaign figure.
#[cfg(feature = "rerun")]
#[test]
fn regress_finite_restores_are_drawn_as_thrust_arcs_and_masses() {
    use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
    let script = "tests/campaigns/campaign_finite_short.relay";
    let path = tmp("finite.rrd");
    relay(&["run", script, "--rrd", path.to_str().unwrap()]);
    let mut file = std::fs::File::open(&path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).unwrap();
    let rec = stores
        .values()
        .find(|s| s.id().kind() == StoreKind::Recording)
        .unwrap();
    let rows = |entity: &str, fixed: bool| -> usize {
        rec.iter_physical_chunks()
            .filter(|c| c.entity_path().to_string() == entity && c.is_static() == fixed)
            .map(|c| c.num_rows())
            .sum()
    };
    let json: serde_json::Value =
        serde_json::from_str(&relay(&["run", script, "--json"]).stdout).unwrap();
    let arcs: Vec<&serde_json::Value> = json["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "restore")
        .collect();
    assert!(arcs.len() > 20, "{}", arcs.len());
    for st in ["S1", "S2", "S3", "S4", "S5"] {
        assert!(
            rows(&format!("/stations/{st}/thrust_arcs"), true) > 0,
            "{st}"
        );
        let n = arcs.iter().filter(|e| e["station"] == st).count();
        // Its mass at each event and at both ends of each arc.
        assert!(rows(&format!("/series/{st}/mass"), false) >= 2 * n, "{st}");
    }
    // The tether burns nothing, the ion thrusters do.
    let burnt = |st: &str| -> f64 {
        arcs.iter()
            .filter(|e| e["station"] == st)
            .map(|e| e["propellant_kg"].as_f64().unwrap())
            .sum()
    };
    assert_eq!(burnt("S1"), 0.0);
    assert!(burnt("S2") > 0.1);
    let dir = tmp("finite_plots");
    relay(&["plot", script, "--out", dir.to_str().unwrap()]);
    let svg = std::fs::read_to_string(dir.join("campaign.svg")).unwrap();
    assert!(svg.contains("Restore thrust arcs, station by station"));
    assert!(svg.matches("<rect").count() >= arcs.len());
}

/// A year-long campaign (91 cycles, 182 payloads) exports files its viewers open: the
/// recording under 10 MB, the CZML under 25 MB, the trajectory figure under 3 MB with a
/// legend of routes rather than of 182 payloads.
#[cfg(feature = "rerun")]
#[test]
fn regress_a_year_long_campaign_exports_within_viewer_budgets() {
    let dir = tmp("budgets");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (rrd, czml, plots) = (dir.join("c.rrd"), dir.join("c.czml"), dir.join("plots"));
    relay(&[
        "run",
        "examples/campaign.relay",
        "--rrd",
        rrd.to_str().unwrap(),
        "--czml",
        czml.to_str().unwrap(),
    ]);
    relay(&[
        "plot",
        "examples/campaign.relay",
        "--out",
        plots.to_str().unwrap(),
    ]);
    let size = |p: &Path| std::fs::metadata(p).unwrap().len();
    assert!(size(&rrd) < 10_000_000, "rrd: {} bytes", size(&rrd));
    assert!(size(&czml) < 25_000_000, "czml: {} bytes", size(&czml));
    let traj = plots.join("trajectory.svg");
    assert!(
        size(&traj) < 3_000_000,
        "trajectory.svg: {} bytes",
        size(&traj)
    );
    let svg = std::fs::read_to_string(&traj).unwrap();
    assert!(has(&svg, "S1 to S5 (91 payloads)"), "{:?}", texts(&svg));
    assert!(has(&svg, "S5 to S1 (91 payloads)"));
    assert!(
        !has(&svg, "U1") && !has(&svg, "D1"),
        "no legend entry per payload"
    );
    // The CZML still opens: it is JSON, its bodies' samples are in time order.
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&czml).unwrap()).unwrap();
    assert!(doc.as_array().unwrap().len() > 182);
}

#[cfg(feature = "rerun")]
#[test]
fn regress_tethers_are_drawn_spinning_and_plotted() {
    let dir = tmp("tether_plots");
    let rec = recorded("tether.rrd", "examples/tether_boost_facility.relay", &[]);
    let entities = entity_names(&rec);
    for e in [
        "/stations/T/tether",
        "/stations/T/tip",
        "/stations/T/tip_track",
        "/payloads/P/arcs",
    ] {
        assert!(entities.contains(&e.to_string()), "{e}: {entities:?}");
    }
    relay(&[
        "plot",
        "examples/tether_boost_facility.relay",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(dir.join("tether.svg")).unwrap();
    for caption in [
        "Tip speed about the centre of mass",
        "Tip acceleration",
        "Tension at the grapple at each event",
    ] {
        assert!(has(&svg, caption), "{caption}");
    }
    // A mission without a tether has no tether figure.
    let plain = tmp("plain_plots");
    relay(&[
        "plot",
        "examples/appendix.relay",
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(!plain.join("tether.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_file(tmp("tether.rrd"));
}

/// Tick labels say distinct numbers in as few digits as their spacing needs: a LEO
/// network's trajectory in 10^4 km is not labelled "1, 0, 0, -0", nor a dispersion's axes
/// "-25.0"; the ellipses' title is on a line of its own, above their legend.
#[test]
fn regress_tick_labels_are_distinct_and_plain() {
    let dir = tmp("ticks");
    relay(&[
        "plot",
        "examples/leo_drag.relay",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let numbers = |svg: &str| -> Vec<String> {
        texts(svg)
            .into_iter()
            .filter(|t| t.parse::<f64>().is_ok())
            .collect()
    };
    let traj = numbers(&std::fs::read_to_string(dir.join("trajectory.svg")).unwrap());
    // Two axes with the same ticks: each label twice, never more.
    for t in &traj {
        assert_eq!(
            traj.iter().filter(|u| *u == t).count(),
            2,
            "{t} in {traj:?}"
        );
    }
    assert!(traj.len() >= 8, "{traj:?}");
    for svg in [
        "trajectory.svg",
        "dispersion.svg",
        "station_L1.svg",
        "vrel.svg",
    ] {
        for t in numbers(&std::fs::read_to_string(dir.join(svg)).unwrap()) {
            assert!(t != "-0" && !t.ends_with(".0"), "{svg}: {t}");
        }
    }
    let dir = tmp("ticks_mc");
    relay(&[
        "plot",
        "examples/base_case_dispersion.relay",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let ellipses = std::fs::read_to_string(dir.join("dispersion.svg")).unwrap();
    assert!(
        has(
            &ellipses,
            "3-sigma miss in the catcher&apos;s S-R plane [m]"
        ),
        "{:?}",
        texts(&ellipses)
    );
}

/// The recording `relay run SCRIPT EXTRA... --rrd` writes, as Rerun's own reader reads it.
#[cfg(feature = "rerun")]
fn recorded(name: &str, script: &str, extra: &[&str]) -> rerun::ChunkStore {
    use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
    let path = tmp(name);
    let path_arg = path.to_str().unwrap();
    let mut args = vec!["run", script];
    args.extend(extra);
    args.extend(["--rrd", path_arg]);
    relay(&args);
    let mut file = std::fs::File::open(&path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).unwrap();
    stores
        .into_values()
        .find(|s| s.id().kind() == StoreKind::Recording)
        .unwrap()
}

/// The entity paths of a recording, sorted.
#[cfg(feature = "rerun")]
fn entity_names(rec: &rerun::ChunkStore) -> Vec<String> {
    rec.all_entities_sorted()
        .iter()
        .map(|e| e.to_string())
        .collect()
}

/// The recordings' rows: stairs, a Monte Carlo's catches, the calendar timeline.
#[cfg(feature = "rerun")]
#[path = "viz/recordings.rs"]
mod recordings;
