//! The Campbell diagram as a Rerun recording: natural frequencies against spin speed.
//!
//! Schema (timeline `spin_rpm`, a sequence in rpm): `/campbell/mode_{k}` \[Hz\] each tracked mode,
//! `/campbell/order_{1,2,3}x` \[Hz\] the 1X … 3X lines, `/campbell/table` the modes at rest, the
//! diagram as a table and the critical speeds (the crossings with 1X … 3X); for a damped rotor
//! also `/damping/mode_{k}` \[-\], each tracked mode's damping ratio.

use crate::common::rgb;
use crate::rrd_file::{write_rrd_atomically, Live, RecordingName};
use crate::writer::{RecordingError, GIT_COMMIT, VERSION};
use rerun::blueprint::{Blueprint, Horizontal, TextDocumentView, TimeSeriesView};
use rerun::{RecordingStream, TimeColumn};
use std::path::Path;
use twin_modal::CampbellTable;

/// Timeline of the Campbell recording.
pub const SPEED_TIMELINE: &str = "spin_rpm";

/// Writes the Campbell recording to `path` atomically (via its temporary).
pub fn write_campbell_recording(
    path: &Path,
    name: &str,
    table: &CampbellTable,
    text_md: &str,
) -> Result<(), RecordingError> {
    let mut views = vec![
        TimeSeriesView::new("Natural frequencies [Hz] against spin speed [rpm]")
            .with_origin("/campbell")
            .into(),
    ];
    if table.is_damped() {
        views.push(
            TimeSeriesView::new("Damping ratio ζ [-] against spin speed [rpm]")
                .with_origin("/damping")
                .into(),
        );
    }
    views.push(
        TextDocumentView::new("Modes and critical speeds")
            .with_origin("/campbell/table")
            .into(),
    );
    write_rrd_atomically(
        path,
        RecordingName::unnamed(format!("{name} (Campbell diagram)")),
        Blueprint::new(Horizontal::new(views)),
        &Live::None,
        |rec| log_all(rec, table, text_md),
    )
}

fn log_all(
    rec: &RecordingStream,
    table: &CampbellTable,
    text_md: &str,
) -> crate::common::RecResult {
    let rpm: Vec<i64> = table
        .speeds
        .iter()
        .map(|w| (w * 60.0 / std::f64::consts::TAU).round() as i64)
        .collect();
    // One named, coloured line of `values` against the speeds at `path`.
    let curve = |path: &str,
                 name: String,
                 colour: rerun::Color,
                 values: &mut dyn Iterator<Item = f64>|
     -> crate::common::RecResult {
        rec.log_static(
            path,
            &rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([colour]),
        )?;
        rec.send_columns(
            path,
            [TimeColumn::new_sequence(
                SPEED_TIMELINE,
                rpm.iter().copied(),
            )],
            rerun::Scalars::new(values.collect::<Vec<_>>()).columns_of_unit_batches()?,
        )?;
        Ok(())
    };
    let palette = [
        rgb(31, 119, 180),
        rgb(214, 39, 40),
        rgb(44, 160, 44),
        rgb(148, 103, 189),
        rgb(255, 127, 14),
        rgb(23, 190, 207),
    ];
    for (k, b) in table.branches.iter().enumerate() {
        let whirl = b.whirl.first().map_or(String::new(), |w| format!(" ({w})"));
        let colour = palette[k % palette.len()];
        curve(
            &format!("/campbell/mode_{}", k + 1),
            format!("mode {}{whirl} [Hz]", k + 1),
            colour,
            &mut b.frequency_hz.iter().copied(),
        )?;
        if table.is_damped() {
            curve(
                &format!("/damping/mode_{}", k + 1),
                format!("mode {}{whirl} ζ", k + 1),
                colour,
                &mut b.damping_ratio.iter().copied(),
            )?;
        }
    }
    for order in [1.0, 2.0, 3.0] {
        curve(
            &format!("/campbell/order_{order:.0}x"),
            format!("{order:.0}X [Hz]"),
            rgb(120, 120, 120),
            &mut table
                .speeds
                .iter()
                .map(|w| order * w / std::f64::consts::TAU),
        )?;
    }
    rec.log_static(
        "/campbell/table",
        &rerun::TextDocument::from_markdown(format!(
            "twin {VERSION}, commit `{GIT_COMMIT}`\n\n{text_md}"
        )),
    )?;
    Ok(())
}
