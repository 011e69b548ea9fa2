//! What every recording shares: the timeline, colours, series and the orbit view's origin.

use crate::writer::WriteError;
use rerun::{RecordingStream, TimeColumn};

/// What a logging function returns.
pub(crate) type RecResult = Result<(), WriteError>;

/// The timeline.
pub const TIMELINE: &str = "sim_time";

pub(crate) fn rgb(r: u8, g: u8, b: u8) -> rerun::Color {
    rerun::Color::from_rgb(r, g, b)
}

/// A perceptual dark-to-bright colour map (inferno-like), `v` in 0..=1.
pub(crate) fn colormap(v: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 6] = [
        [0.0, 0.0, 4.0],
        [40.0, 11.0, 84.0],
        [101.0, 21.0, 110.0],
        [187.0, 55.0, 84.0],
        [249.0, 142.0, 9.0],
        [252.0, 255.0, 164.0],
    ];
    let s = v.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let c = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [c(0), c(1), c(2)]
}

/// An RGB image (`3 · columns · rows` bytes, row-major from the top) of spectra side by side:
/// column `c` is `columns[c]`, its bin 0 at the bottom; the colour is [`colormap`] of the
/// amplitude in dB re the largest of all, over `range_db` (black) to 0 dB.
pub(crate) fn db_image(columns: &[&[f64]], rows: usize, range_db: f64) -> Vec<u8> {
    let cols = columns.len();
    let peak = columns
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |m, &a| m.max(a));
    let mut pixels = vec![0u8; 3 * cols * rows];
    for (c, column) in columns.iter().enumerate() {
        for (b, &a) in column.iter().enumerate().take(rows) {
            let db = if peak > 0.0 && a > 0.0 {
                20.0 * (a / peak).log10()
            } else {
                -range_db
            };
            let at = 3 * ((rows - 1 - b) * cols + c);
            pixels[at..at + 3].copy_from_slice(&colormap(1.0 + db / range_db));
        }
    }
    pixels
}

pub(crate) fn time_column(times: impl IntoIterator<Item = f64>) -> TimeColumn {
    TimeColumn::new_duration_secs(TIMELINE, times)
}

pub(crate) fn f32x3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// A time–frequency map's frequency ticks at `path`: each a white mark across the left edge of
/// an image `width` pixels wide at the pixel row `y`, with its `label` (the viewer draws a label
/// below its anchor, where a dot's label reads as the row beneath it; the mark shows the height
/// it means), long enough that the label centred on it is not clipped.
pub(crate) fn log_frequency_ticks(
    rec: &RecordingStream,
    path: &str,
    width: f32,
    ticks: impl IntoIterator<Item = (f32, String)>,
) -> RecResult {
    let mark = 0.14 * width;
    let (rows, labels): (Vec<f32>, Vec<String>) = ticks.into_iter().unzip();
    rec.log_static(
        path,
        &rerun::LineStrips2D::new(rows.iter().map(|&y| [[0.0, y], [mark, y]]))
            .with_labels(labels)
            .with_radii([rerun::Radius::new_ui_points(1.0)])
            .with_colors([rgb(255, 255, 255)]),
    )?;
    Ok(())
}

/// The orbit view's origin (the rest position or the probes' zero), for scale.
pub(crate) fn log_orbit_origin(rec: &RecordingStream, label: &str) -> RecResult {
    rec.log_static(
        "/orbit/axis",
        &rerun::Points3D::new([[0.0f32, 0.0, 0.0]])
            .with_radii([rerun::Radius::new_ui_points(3.0)])
            .with_colors([rgb(60, 60, 60)])
            .with_labels([label]),
    )?;
    Ok(())
}

/// A series' legend and colour (static).
pub(crate) fn style_series(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    color: rerun::Color,
) -> RecResult {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([color]),
    )?;
    Ok(())
}

/// A series' values at `times`, as one column.
pub(crate) fn send_scalars(
    rec: &RecordingStream,
    path: &str,
    times: &[f64],
    values: &[f64],
) -> RecResult {
    rec.send_columns(
        path,
        [time_column(times.iter().copied())],
        rerun::Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
    )?;
    Ok(())
}

pub(crate) fn log_series(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    color: rerun::Color,
    times: &[f64],
    values: &[f64],
) -> RecResult {
    style_series(rec, path, name, color)?;
    send_scalars(rec, path, times, values)
}
