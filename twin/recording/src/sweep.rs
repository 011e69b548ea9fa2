//! A speed sweep as a Rerun recording: the bifurcation diagram and the waterfall.
//!
//! Schema (timeline `spin_rpm`, a sequence in rpm): `/sweep/poincare/x` \[m\] the disc's X once per
//! revolution after the transients (one point per revolution at each speed: a single dot per speed
//! is a synchronous orbit, several a sub-harmonic or quasi-periodic one, a cloud chaos),
//! `/sweep/waterfall/image` the amplitude spectra of X (columns: speeds, rows: frequency, dB),
//! `/sweep/notes` how to read them.

use crate::common::db_image;
use crate::common::rgb;
use crate::rrd_file::{write_rrd_atomically, Live, RecordingName};
use crate::writer::{RecordingError, GIT_COMMIT, VERSION};
use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TextDocumentView, TimeSeriesView};
use rerun::TimeColumn;
use std::path::Path;

/// Dynamic range of the waterfall \[dB\].
pub const WATERFALL_DB_RANGE: f64 = 60.0;

/// One speed of a sweep.
pub struct SweepColumn<'a> {
    /// Motor speed \[rpm\].
    pub rpm: f64,
    /// Poincaré samples of X \[m\].
    pub poincare_x: &'a [f64],
    /// Amplitude spectrum of X on the common grid 0..f_max \[m\].
    pub spectrum: &'a [f64],
}

/// Writes the sweep recording to `path` atomically.
pub fn write_sweep_recording(
    path: &Path,
    name: &str,
    columns: &[SweepColumn],
    f_max_hz: f64,
) -> Result<(), RecordingError> {
    write_rrd_atomically(
        path,
        RecordingName::unnamed(format!("{name} (speed sweep)")),
        Blueprint::new(Horizontal::new([
            TimeSeriesView::new("Bifurcation: X once per revolution [m] against speed [rpm]")
                .with_origin("/sweep/poincare")
                .into(),
            Spatial2DView::new("Waterfall of X: speed → (columns), frequency ↑")
                .with_origin("/sweep/waterfall")
                .into(),
            TextDocumentView::new("Notes")
                .with_origin("/sweep/notes")
                .into(),
        ])),
        &Live::None,
        |rec| {
            let rpm: Vec<i64> = columns.iter().map(|c| c.rpm.round() as i64).collect();
            rec.log_static(
                "/sweep/poincare/x",
                &rerun::SeriesPoints::new()
                    .with_names(["X once per revolution [m]"])
                    .with_colors([rgb(31, 119, 180)])
                    .with_marker_sizes([2.0]),
            )?;
            let lengths: Vec<usize> = columns.iter().map(|c| c.poincare_x.len()).collect();
            rec.send_columns(
                "/sweep/poincare/x",
                [TimeColumn::new_sequence("spin_rpm", rpm.iter().copied())],
                rerun::Scalars::new(columns.iter().flat_map(|c| c.poincare_x.iter().copied()))
                    .columns(lengths)?,
            )?;
            let (cols, bins) = (
                columns.len(),
                columns.first().map_or(0, |c| c.spectrum.len()),
            );
            if cols > 0 && bins > 0 {
                let spectra: Vec<&[f64]> = columns.iter().map(|c| c.spectrum).collect();
                let pixels = db_image(&spectra, bins, WATERFALL_DB_RANGE);
                rec.log_static(
                    "/sweep/waterfall/image",
                    &rerun::Image::from_rgb24(pixels, [cols as u32, bins as u32]),
                )?;
            }
            let (first, last) = (
                columns.first().map_or(0.0, |c| c.rpm),
                columns.last().map_or(0.0, |c| c.rpm),
            );
            rec.log_static(
            "/sweep/notes",
            &rerun::TextDocument::from_markdown(format!(
                "# Speed sweep of {name}\n\ntwin {VERSION}, commit `{GIT_COMMIT}`\n\n\
                 - bifurcation: at each speed the disc's X once per motor revolution after the \
                 transients; one dot per speed is a synchronous (period-1) orbit, k dots a period-k \
                 orbit, a band quasi-periodic or chaotic motion\n\
                 - waterfall: columns {first:.0} rpm (left) to {last:.0} rpm (right), {cols} speeds; \
                 rows 0 Hz (bottom) to {f_max_hz:.1} Hz (top), {bins} bins; colour: amplitude of X \
                 in dB re the maximum, −{WATERFALL_DB_RANGE} dB (black) to 0 dB (pale yellow)\n"
            )),
        )?;
            Ok(())
        },
    )
}
