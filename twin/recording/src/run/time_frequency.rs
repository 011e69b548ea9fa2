//! The run's time–frequency map of X with its order lines, and the spectra at the run's end.

use crate::common::{rgb, RecResult};
use crate::run::SPECTRUM_MAX_HZ;
use rerun::RecordingStream;
use twin::signals::Signals;
use twin::summary::RunSpectra;
use twin_signal::spectrum::{WaterfallStream, Window};

/// Longest segment of the time–frequency map \[s\].
pub const TF_SEGMENT_S: f64 = 0.4;

/// Most columns of the time–frequency map.
pub const TF_COLUMNS: usize = 400;

/// Dynamic range of the time–frequency map \[dB\].
pub const TF_DB_RANGE: f64 = 60.0;

/// Orders drawn over the map.
pub const TF_ORDERS: [f64; 6] = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0];

/// The time–frequency map of X built as the run goes: a Hann spectrogram of segments of up to
/// `TF_SEGMENT_S`, at most `TF_COLUMNS` of them over the run's planned length, and the disc speed
/// at each segment's centre for the order lines.
pub(super) struct MapBuilder {
    stream: Option<WaterfallStream>,
    dt: f64,
    segment: usize,
    hop: usize,
    /// Index of the next sample.
    next: usize,
    /// The disc speed at each segment's centre \[Hz\].
    speeds: Vec<f64>,
}

impl MapBuilder {
    /// A map for `planned` samples every `dt` s (none below 64 samples).
    pub fn new(dt: f64, planned: usize) -> Self {
        let n = planned;
        // A power of two, at most TF_SEGMENT_S long and at most half the record.
        let mut segment = 16usize;
        while 2 * segment <= n / 2 && (2 * segment) as f64 * dt <= TF_SEGMENT_S {
            segment *= 2;
        }
        let hop = (n.saturating_sub(segment) / TF_COLUMNS).max(1);
        let stream = if dt > 0.0 && n >= 64 {
            // The map shows at most SPECTRUM_MAX_HZ: the rest of each row is not kept.
            WaterfallStream::new(dt, segment, hop, Window::Hann)
                .ok()
                .map(|w| w.up_to(SPECTRUM_MAX_HZ))
        } else {
            None
        };
        MapBuilder {
            stream,
            dt,
            segment,
            hop,
            next: 0,
            speeds: Vec::new(),
        }
    }

    /// Takes in the next chunk of X and of the disc speed.
    pub fn push(&mut self, s: &Signals) -> RecResult {
        let Some(stream) = self.stream.as_mut() else {
            return Ok(());
        };
        stream.push(&s.x)?;
        for (k, w) in s.phi_rate.iter().enumerate() {
            let i = self.next + k;
            // The segment centres: c·hop + segment/2.
            if i >= self.segment / 2 && (i - self.segment / 2).is_multiple_of(self.hop) {
                self.speeds.push(w.abs() / std::f64::consts::TAU);
            }
        }
        self.next += s.len();
        Ok(())
    }

    /// Draws the map (dB re its maximum) with the order lines ½X, 1X … 5X of the disc speed,
    /// up to `SPECTRUM_MAX_HZ` or 6 × `top_speed` \[rad/s\].
    pub fn log(self, rec: &RecordingStream, top_speed: f64) -> RecResult {
        let Some(stream) = self.stream else {
            return Ok(());
        };
        if stream.rows() == 0 {
            return Ok(());
        }
        let w = stream.finish();
        let (dt, seg) = (self.dt, self.segment);
        let speeds = self.speeds;
        let f_max = (6.0 * top_speed / std::f64::consts::TAU)
            .clamp(10.0, SPECTRUM_MAX_HZ)
            .min(0.5 / dt);
        let bins = w.freq_hz.iter().take_while(|&&f| f <= f_max).count().max(2);
        let cols = w.time_s.len();
        let repeat = (300 / bins).max(1);
        let height = bins * repeat;
        let peak = w.amplitude.iter().fold(0.0f64, |m, &a| m.max(a));
        let mut pixels = vec![0u8; 3 * cols * height];
        for c in 0..cols {
            let Some(row) = w.row(c) else { continue };
            for (b, &a) in row.iter().take(bins).enumerate() {
                let db = if peak > 0.0 && a > 0.0 {
                    20.0 * (a / peak).log10()
                } else {
                    -TF_DB_RANGE
                };
                let color = crate::common::colormap(1.0 + db / TF_DB_RANGE);
                for r in 0..repeat {
                    let y = height - 1 - (b * repeat + r);
                    pixels[3 * (y * cols + c)..3 * (y * cols + c) + 3].copy_from_slice(&color);
                }
            }
        }
        rec.log_static(
            "/tf/map/image",
            &rerun::Image::from_rgb24(pixels, [cols as u32, height as u32]),
        )?;
        // Pixel row of a frequency: bin k's centre.
        let df = w.freq_hz[1] - w.freq_hz[0];
        let y_of = |f: f64| height as f32 - ((f / df) as f32 + 0.5) * repeat as f32;
        for order in TF_ORDERS {
            let pts: Vec<[f32; 2]> = w
                .time_s
                .iter()
                .enumerate()
                .filter_map(|(c, _)| {
                    let f = order * speeds.get(c).copied().unwrap_or(0.0);
                    (f <= w.freq_hz[bins - 1]).then(|| [c as f32 + 0.5, y_of(f)])
                })
                .collect();
            if pts.len() > 1 {
                let name = if order < 1.0 {
                    "half_x".to_owned()
                } else {
                    format!("{order:.0}x")
                };
                rec.log_static(
                    format!("/tf/map/order_{name}"),
                    &rerun::LineStrips2D::new([pts])
                        .with_colors([rerun::Color::from_unmultiplied_rgba(80, 220, 255, 120)])
                        .with_radii([rerun::Radius::new_ui_points(0.5)]),
                )?;
            }
        }
        // Frequency ticks every 50 Hz (or 10 Hz below 100 Hz), at the left edge.
        let step = if f_max > 100.0 { 50.0 } else { 10.0 };
        let ticks: Vec<f64> = (1..)
            .map(|k| k as f64 * step)
            .take_while(|&f| f <= w.freq_hz[bins - 1])
            .collect();
        rec.log_static(
            "/tf/map/ticks",
            &rerun::Points2D::new(ticks.iter().map(|&f| [0.06 * cols as f32, y_of(f)]))
                .with_labels(ticks.iter().map(|f| format!("{f:.0} Hz")))
                .with_radii([rerun::Radius::new_ui_points(2.0)])
                .with_colors([rgb(255, 255, 255)]),
        )?;
        rec.log_static(
            "/tf/axes",
            &rerun::TextDocument::from_markdown(format!(
                "# Time–frequency map of X\n\n\
             - horizontal: time {t0:.3} s (left) to {t1:.3} s (right), segment centres, {cols} \
             columns\n\
             - vertical: frequency 0 (bottom) to {f1:.1} Hz (top), linear, {df:.3} Hz bins (Hann \
             segments of {seg} samples, {segs:.3} s)\n\
             - colour: amplitude in dB re the map's maximum, −{db} dB (black) to 0 dB (pale \
             yellow)\n\
             - lines: the orders ½X, 1X … 5X of the disc speed\n",
                t0 = w.time_s[0],
                t1 = w.time_s[cols - 1],
                f1 = w.freq_hz[bins - 1],
                segs = seg as f64 * dt,
                db = TF_DB_RANGE,
            )),
        )?;
        Ok(())
    }
}

pub(super) fn log_spectra(rec: &RecordingStream, spectra: &RunSpectra) -> RecResult {
    for (path, spectrum, color) in [
        ("/spectra/x", &spectra.x, rgb(220, 60, 60)),
        ("/spectra/y", &spectra.y, rgb(60, 120, 220)),
    ] {
        let n = spectrum.freq_hz.partition_point(|&f| f <= SPECTRUM_MAX_HZ);
        let freqs: Vec<f64> = spectrum.freq_hz[..n].to_vec();
        let amps: Vec<f64> = spectrum.amplitude[..n].to_vec();
        rec.log_static(
            path,
            &rerun::BarChart::new(amps.as_slice())
                .with_abscissa(freqs.as_slice())
                .with_color(color),
        )?;
    }
    Ok(())
}
