//! The viewer layout sent with every recording: the orbits in 3D beside time series of the
//! stations' elements, v_rel and (for campaigns) the network's energy and deviation.
//!
//! Logged archetype by archetype rather than with `rerun::blueprint::Blueprint`, because
//! that builder cannot set a time series view's visible time range or its time axis, and
//! without them the viewer shows a window of about a minute around the time cursor, which
//! over a mission of days is a flat line. Here every time series view shows the whole
//! timeline and its x axis spans the whole mission. View and container ids are derived
//! from their names, so the same mission gives the same blueprint.

use rerun::blueprint::components::{
    ContainerKind, Corner2D, IncludedContent, QueryExpression, RootContainer, RowShare, ViewClass,
};
use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PlotLegend, ScalarAxis, TimeAxis, ViewBlueprint, ViewContents,
    ViewportBlueprint, VisibleTimeRanges,
};
use rerun::{RecordingStream, RecordingStreamBuilder};

/// The most series a time series view shows a legend for.
const MAX_LEGEND: usize = 8;

/// One view of the layout.
pub struct ViewSpec {
    /// Its title.
    pub name: String,
    /// `3D`, `TimeSeries` or `TextDocument`.
    pub class: &'static str,
    /// Its space origin.
    pub origin: String,
    /// What it shows (query expressions).
    pub contents: Vec<String>,
    /// Views of one `tab` name share a row of the right column as tabs (each shown at
    /// the row's full height), at the place of the first.
    pub tab: Option<&'static str>,
    /// A time series view's y axis, when it must show this range (from 0).
    pub y_range: Option<[f64; 2]>,
}

/// An id from a name: FNV-1a of the name in both halves, formatted as a UUID.
fn id(kind: &str, name: &str) -> ([u8; 16], String) {
    let mut bytes = [0u8; 16];
    for (half, seed) in [
        (0usize, 0xcbf2_9ce4_8422_2325u64),
        (8, 0x8422_2325_cbf2_9ce4),
    ] {
        let mut h = seed;
        for b in kind.bytes().chain([0]).chain(name.bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        bytes[half..half + 8].copy_from_slice(&h.to_be_bytes());
    }
    // A version-8 (custom) UUID, RFC 9562.
    bytes[6] = (bytes[6] & 0x0f) | 0x80;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    let text = format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    );
    (bytes, text)
}

/// Sends the layout to `rec`: `spatial` on the left, `right` stacked on the right; time
/// series views cover `0..=end_s` of `timeline`.
pub fn send(
    rec: &RecordingStream,
    app: &'static str,
    spatial: ViewSpec,
    right: Vec<ViewSpec>,
    timeline: &str,
    end_s: f64,
) -> Result<(), String> {
    let e = |e: rerun::RecordingStreamError| e.to_string();
    let (bp, storage) = RecordingStreamBuilder::new(app)
        .blueprint()
        .memory()
        .map_err(e)?;
    bp.set_time_sequence("blueprint", 0);
    let log_view = |v: &ViewSpec| -> Result<String, String> {
        let (_, uuid) = id("view", &v.name);
        let path = format!("view/{uuid}");
        bp.log(
            format!("{path}/ViewContents"),
            &ViewContents::new(v.contents.iter().map(|q| QueryExpression(q.clone().into()))),
        )
        .map_err(e)?;
        bp.log(
            path.clone(),
            &ViewBlueprint::new(ViewClass(v.class.into()))
                .with_display_name(v.name.clone())
                .with_space_origin(v.origin.clone()),
        )
        .map_err(e)?;
        if v.class == "TimeSeries" {
            bp.log(
                format!("{path}/VisibleTimeRanges"),
                &VisibleTimeRanges::new([rerun::datatypes::VisibleTimeRange {
                    timeline: timeline.into(),
                    range: rerun::datatypes::TimeRange::EVERYTHING,
                }]),
            )
            .map_err(e)?;
            let end_ns = (end_s.max(1.0) * 1e9).min(i64::MAX as f64) as i64;
            bp.log(
                format!("{path}/TimeAxis"),
                &TimeAxis::new().with_view_range(rerun::datatypes::TimeRange {
                    start: rerun::datatypes::TimeRangeBoundary::Absolute(
                        rerun::datatypes::TimeInt(0),
                    ),
                    end: rerun::datatypes::TimeRangeBoundary::Absolute(rerun::datatypes::TimeInt(
                        end_ns,
                    )),
                }),
            )
            .map_err(e)?;
            // The legend in a top corner, with the short names the series carry; over
            // eight series (a large network) it would cover the plot, so it is hidden
            // and hovering a line names it.
            bp.log(
                format!("{path}/PlotLegend"),
                &PlotLegend::new()
                    .with_corner(Corner2D::LeftTop)
                    .with_visible(v.contents.len() <= MAX_LEGEND),
            )
            .map_err(e)?;
            if let Some([lo, hi]) = v.y_range {
                bp.log(
                    format!("{path}/ScalarAxis"),
                    &ScalarAxis::new().with_range(rerun::datatypes::Range1D([lo, hi])),
                )
                .map_err(e)?;
            }
        }
        Ok(path)
    };
    let left = log_view(&spatial)?;
    // The right column's rows: a view, or the views of one tab name as tabs.
    let mut rows: Vec<(Option<&str>, Vec<String>, f32)> = Vec::new();
    for v in &right {
        let path = log_view(v)?;
        let share = if v.class == "TextDocument" { 0.5 } else { 1.0 };
        match rows.iter_mut().find(|r| r.0.is_some() && r.0 == v.tab) {
            Some(row) => row.1.push(path),
            None => rows.push((v.tab, vec![path], share)),
        }
    }
    let mut stacked = Vec::new();
    for (tab, paths, _) in &rows {
        if paths.len() == 1 {
            stacked.push(paths[0].clone());
            continue;
        }
        let (_, tabs) = id("container", tab.unwrap_or_default());
        let tabs = format!("container/{tabs}");
        bp.log(
            tabs.clone(),
            &ContainerBlueprint::new(ContainerKind::Tabs)
                .with_contents(paths.iter().map(|p| IncludedContent(p.clone().into()))),
        )
        .map_err(e)?;
        stacked.push(tabs);
    }
    let (_, column) = id("container", "right");
    let column = format!("container/{column}");
    bp.log(
        column.clone(),
        &ContainerBlueprint::new(ContainerKind::Vertical)
            .with_contents(stacked.iter().map(|p| IncludedContent(p.clone().into())))
            .with_row_shares(rows.iter().map(|r| RowShare(r.2.into()))),
    )
    .map_err(e)?;
    let (root_bytes, root) = id("container", "root");
    bp.log(
        format!("container/{root}"),
        &ContainerBlueprint::new(ContainerKind::Horizontal)
            .with_contents([IncludedContent(left.into()), IncludedContent(column.into())]),
    )
    .map_err(e)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(rerun::datatypes::Uuid { bytes: root_bytes })),
    )
    .map_err(e)?;
    bp.flush_blocking().map_err(|e| e.to_string())?;
    let msgs = storage.take();
    let Some(blueprint_id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Err("the blueprint came out empty".into());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}
