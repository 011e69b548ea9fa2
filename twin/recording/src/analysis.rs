//! The Rerun recording of a probe analysis (`rig analyze`), with its own layout.
//!
//! Schema (timeline `sim_time` = the file's `time` column, seconds):
//! - `/signals/probe/{x,y}` \[m\], `/signals/probe/speed` [rad/s] when given: every sample up to
//!   [`MAX_TRACE_POINTS`] samples, else every ⌈N / [`MAX_TRACE_POINTS`]⌉-th (the same for the
//!   ridges' frequencies);
//! - `/spectra/{x,y}` — single-sided amplitude spectra (Hann, mean removed) [m vs Hz], the
//!   lowest [`MAX_BARS`] bins;
//! - `/orbit/probe` — the measured orbit (x, y) in mm, z = 0;
//! - `/tf/map/image` — the WSST magnitude of y in dB re its maximum (−[`DB_RANGE`]..0 dB, colour),
//!   max-pooled to at most [`MAX_COLS`] × [`MAX_ROWS`] pixels: time left → right, frequency
//!   bottom → top on a log axis; `/tf/map/ridge_k` the ridges drawn over it; `/tf/axes` states the
//!   extents;
//! - `/tf/ridges/k` \[Hz\] — instantaneous frequency of ridge k (0 = strongest) over time;
//!   `/tf/if` \[Hz\] the strongest one;
//! - `/summary` — the report, markdown.

use crate::common::{colormap, log_orbit_origin, log_series, rgb, RecResult};
use crate::rrd_file::{write_rrd_atomically, Live, RecordingName};
use crate::writer::{fnv1a, RecordingError};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TimeSeriesView, Vertical,
};
use rerun::RecordingStream;
use std::path::Path;
use twin_signal::analyze::view::{AnalysisView, TfMap};
use twin_signal::analyze::Analysis;

/// Widest time–frequency image \[pixels\] (about the aspect of its view).
pub const MAX_COLS: usize = 600;
/// Tallest time–frequency image \[pixels\].
pub const MAX_ROWS: usize = 300;
/// Dynamic range of the time–frequency image \[dB\].
pub const DB_RANGE: f64 = 60.0;
/// Most spectrum bars drawn; the bar charts end at 6 × 1X with a speed, else at twice the
/// highest of the three strongest lines (never beyond fs/2).
pub const MAX_BARS: usize = 8192;
pub use twin_signal::analyze::view::{MAX_ORBIT_POINTS, MAX_TRACE_POINTS};

/// The time–frequency image and how it maps to time and frequency.
pub struct TfImage {
    /// RGB pixels, row-major, top row = highest frequency.
    pub rgb: Vec<u8>,
    /// Width \[pixels\].
    pub width: usize,
    /// Height \[pixels\].
    pub height: usize,
    /// Samples per pixel column.
    pub col_step: usize,
    /// WSST rows per pixel row (when > 1).
    pub row_step: usize,
    /// Pixel rows per WSST row (when > 1; rows are repeated so that the map is ~[`MAX_ROWS`] tall).
    pub row_repeat: usize,
}

impl TfImage {
    /// Pixel row (centre) of WSST row `k` (frequencies ascend with k; the image's top is high).
    pub fn y_of_row(&self, k: usize) -> f32 {
        (self.height as f32)
            - ((k / self.row_step * self.row_repeat) as f32 + 0.5 * self.row_repeat as f32)
    }
}

/// Max-pools |T| of the WSST of an in-memory analysis to at most [`MAX_COLS`] × [`MAX_ROWS`]
/// and maps dB to colour.
pub fn tf_image(a: &Analysis) -> TfImage {
    tf_image_of(&a.view().tf)
}

/// Max-pools a time–frequency map to at most [`MAX_COLS`] × [`MAX_ROWS`] and maps dB to colour.
pub fn tf_image_of(map: &TfMap) -> TfImage {
    let (n_rows, n_cols) = (map.freqs_hz.len(), map.cols);
    let extra = n_cols.div_ceil(MAX_COLS).max(1);
    let col_step = map.col_step * extra;
    let row_step = n_rows.div_ceil(MAX_ROWS).max(1);
    let (width, pooled_rows) = (n_cols.div_ceil(extra), n_rows.div_ceil(row_step));
    let mut pooled = vec![0.0f32; width * pooled_rows];
    for k in 0..n_rows {
        let py = pooled_rows - 1 - k / row_step;
        let row = &map.magnitude[k * n_cols..(k + 1) * n_cols];
        let out = &mut pooled[py * width..(py + 1) * width];
        for (b, &m) in row.iter().enumerate() {
            let p = &mut out[b / extra];
            if m > *p {
                *p = m;
            }
        }
    }
    let row_repeat = ((MAX_ROWS as f64 / pooled_rows.max(1) as f64).round() as usize).max(1);
    let height = pooled_rows * row_repeat;
    let peak = pooled.iter().copied().fold(0.0f32, f32::max) as f64;
    let mut rgb = Vec::with_capacity(3 * width * height);
    let mut line = Vec::with_capacity(3 * width);
    for row in pooled.chunks_exact(width.max(1)) {
        line.clear();
        for &m in row {
            let db = if peak > 0.0 && m > 0.0 {
                20.0 * (m as f64 / peak).log10()
            } else {
                -DB_RANGE
            };
            line.extend_from_slice(&colormap(1.0 + db / DB_RANGE));
        }
        for _ in 0..row_repeat {
            rgb.extend_from_slice(&line);
        }
    }
    TfImage {
        rgb,
        width,
        height,
        col_step,
        row_step,
        row_repeat,
    }
}

fn blueprint(tf_title: String) -> Blueprint {
    Blueprint::new(Horizontal::new([
        Vertical::new([
            TimeSeriesView::new("Probes x, y [m]")
                .with_contents(["/signals/probe/x", "/signals/probe/y"])
                .into(),
            TimeSeriesView::new("Ridge instantaneous frequency [Hz]")
                .with_contents(["/tf/ridges/**"])
                .into(),
            Tabs::new([
                TimeSeriesView::new("Vibration level [m]")
                    .with_contents(["/signals/probe/level_x", "/signals/probe/level_y"])
                    .into(),
                TimeSeriesView::new("Speed [rad/s]")
                    .with_contents(["/signals/probe/speed"])
                    .into(),
            ])
            .into(),
        ])
        .into(),
        Vertical::new([
            Spatial2DView::new(tf_title).with_origin("/tf/map").into(),
            Spatial3DView::new("Probe orbit [mm]")
                .with_origin("/orbit")
                .into(),
        ])
        .into(),
        Vertical::new([
            BarChartView::new("Spectrum of x [m]")
                .with_origin("/spectra/x")
                .into(),
            BarChartView::new("Spectrum of y [m]")
                .with_origin("/spectra/y")
                .into(),
            Tabs::new([
                TextDocumentView::new("Summary")
                    .with_origin("/summary")
                    .into(),
                TextDocumentView::new("TF axes")
                    .with_origin("/tf/axes")
                    .into(),
            ])
            .into(),
        ])
        .into(),
    ]))
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}

/// Writes the recording of an in-memory analysis to `path` atomically (to its temporary, renamed
/// once flushed).
pub fn write_analysis_recording(path: &Path, analysis: &Analysis) -> Result<(), RecordingError> {
    write_analysis_view(path, &analysis.view(), &Live::None)
}

/// Writes the recording of an analysis's bounded arrays (in-memory or streamed) to `path`
/// atomically, and to a live viewer too when `live` names one.
pub fn write_analysis_view(
    path: &Path,
    analysis: &AnalysisView,
    live: &Live,
) -> Result<(), RecordingError> {
    let summary_md = twin_signal::analyze::summary_markdown(&analysis.report);
    let r = &analysis.report;
    let (t0, t1) = (r.start_s, r.start_s + r.duration_s);
    let f = &analysis.tf.freqs_hz;
    let (f0, f1) = (
        f.first().copied().unwrap_or(0.0),
        f.last().copied().unwrap_or(0.0),
    );
    let title = format!("WSST of y, dB: {t0:.3}–{t1:.3} s × {f0:.2}–{f1:.1} Hz (log)");
    let id = format!(
        "{:016x}",
        fnv1a(format!("analysis\n{}\n{}", r.source, r.samples).as_bytes())
    );
    let name = RecordingName {
        name: format!("{} (analysis)", r.source),
        id: Some(id),
    };
    write_rrd_atomically(path, name, blueprint(title), live, |rec| {
        log_all(rec, analysis, &summary_md, [t0, t1, f0, f1])
    })
}

fn log_all(rec: &RecordingStream, a: &AnalysisView, summary_md: &str, ext: [f64; 4]) -> RecResult {
    let r = &a.report;
    let tr = &a.trace;
    let t = &tr.time;
    rec.log_static(
        "/summary",
        &rerun::TextDocument::from_markdown(summary_md.to_owned()),
    )?;
    log_series(rec, "/signals/probe/x", "x [m]", rgb(220, 60, 60), t, &tr.x)?;
    log_series(
        rec,
        "/signals/probe/y",
        "y [m]",
        rgb(60, 120, 220),
        t,
        &tr.y,
    )?;
    log_series(
        rec,
        "/signals/probe/level_x",
        "std x [m]",
        rgb(220, 60, 60),
        &r.trend.time_s,
        &r.trend.std_x_m,
    )?;
    log_series(
        rec,
        "/signals/probe/level_y",
        "std y [m]",
        rgb(60, 120, 220),
        &r.trend.time_s,
        &r.trend.std_y_m,
    )?;
    if let Some(speed) = &tr.speed_rad_s {
        log_series(
            rec,
            "/signals/probe/speed",
            "speed [rad/s]",
            rgb(220, 120, 40),
            t,
            speed,
        )?;
    }
    let f_end = match &r.orders {
        Some(o) => 6.0 * o.one_x_hz,
        None => {
            2.0 * r
                .dominant_x
                .iter()
                .take(3)
                .chain(r.dominant_y.iter().take(3))
                .map(|l| l.freq_hz)
                .fold(0.0, f64::max)
        }
    };
    for (path, s, color) in [
        ("/spectra/x", &a.spectrum_x, rgb(220, 60, 60)),
        ("/spectra/y", &a.spectrum_y, rgb(60, 120, 220)),
    ] {
        let n = s
            .freq_hz
            .partition_point(|&f| f <= f_end)
            .clamp(2, MAX_BARS)
            .min(s.freq_hz.len());
        rec.log_static(
            path,
            &rerun::BarChart::new(&s.amplitude[..n])
                .with_abscissa(&s.freq_hz[..n])
                .with_color(color),
        )?;
    }
    // The orbit at true scale in mm.
    let strip: Vec<[f32; 3]> = a
        .orbit
        .iter()
        .map(|[x, y]| [(1e3 * x) as f32, (1e3 * y) as f32, 0.0])
        .collect();
    rec.log_static("/orbit", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static(
        "/orbit/probe",
        &rerun::LineStrips3D::new([strip])
            .with_colors([rgb(40, 120, 220)])
            .with_radii([rerun::Radius::new_ui_points(1.0)]),
    )?;
    log_orbit_origin(rec, "probe zero")?;
    // The time–frequency map and the ridges over it (pixel coordinates).
    let img = tf_image_of(&a.tf);
    rec.log_static(
        "/tf/map/image",
        &rerun::Image::from_rgb24(img.rgb.clone(), [img.width as u32, img.height as u32]),
    )?;
    // Translucent, so that the map stays readable under them.
    let colors = [
        rerun::Color::from_unmultiplied_rgba(80, 220, 255, 110),
        rerun::Color::from_unmultiplied_rgba(120, 255, 120, 110),
        rerun::Color::from_unmultiplied_rgba(255, 255, 255, 110),
    ];
    let extra = img.col_step / a.tf.col_step.max(1);
    for (k, rows) in a.tf.ridge_rows.iter().enumerate() {
        let color = colors[k % colors.len()];
        let pts: Vec<[f32; 2]> = rows
            .iter()
            .enumerate()
            .step_by(extra.max(1))
            .map(|(c, &row)| [(c / extra.max(1)) as f32 + 0.5, img.y_of_row(row)])
            .collect();
        rec.log_static(
            format!("/tf/map/ridge_{k}"),
            &rerun::LineStrips2D::new([pts])
                .with_colors([color])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )?;
        if let Some(f) = tr.ridge_if_hz.get(k) {
            log_series(
                rec,
                &format!("/tf/ridges/{k}"),
                &format!("ridge {k} IF [Hz]"),
                color,
                t,
                f,
            )?;
        }
    }
    if let Some(top) = tr.ridge_if_hz.first() {
        log_series(
            rec,
            "/tf/if",
            "IF of the strongest ridge [Hz]",
            rgb(255, 80, 80),
            t,
            top,
        )?;
    }
    // Frequency ticks every octave (`log_frequency_ticks`).
    let nv = a.tf.voices_per_octave.max(1);
    let ticks: Vec<(usize, f64)> =
        a.tf.freqs_hz
            .iter()
            .copied()
            .enumerate()
            .step_by(nv)
            .collect();
    crate::common::log_frequency_ticks(
        rec,
        "/tf/map/ticks",
        img.width as f32,
        ticks
            .iter()
            .map(|(k, f)| (img.y_of_row(*k), format!("{f:.1} Hz"))),
    )?;
    rec.log_static(
        "/tf/axes",
        &rerun::TextDocument::from_markdown(format!(
            "# Time–frequency map of y (NWSST)\n\n\
             - horizontal: time {t0:.4} s (left) to {t1:.4} s (right), {cs} samples per pixel \
             ({w} px)\n\
             - vertical: frequency {f0:.3} Hz (bottom) to {f1:.2} Hz (top), logarithmic, \
             {nv} voices per octave, {rs} rows per pixel, each drawn {rr} px tall ({h} px); a white \
             mark at the left edge every octave, at the frequency of the label just below it\n\
             - colour: |T| in dB re its maximum, −{db} dB (black) to 0 dB (pale yellow), \
             max-pooled over each pixel\n\
             - lines: the ridges (cyan = strongest, then green, white)\n",
            t0 = ext[0],
            t1 = ext[1],
            f0 = ext[2],
            f1 = ext[3],
            cs = img.col_step,
            rs = img.row_step,
            rr = img.row_repeat,
            w = img.width,
            h = img.height,
            db = DB_RANGE,
        )),
    )?;
    Ok(())
}
