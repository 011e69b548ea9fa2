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

    /// The sampling interval \[s\].
    pub fn sample_dt(&self) -> f64 {
        self.dt
    }

    /// Draws the map (dB re its maximum) up to `f_top` \[Hz\] ([`shown_top`]) with the order
    /// lines ½X, 1X … 5X of the disc speed.
    pub fn log(self, rec: &RecordingStream, f_top: f64) -> RecResult {
        let Some(stream) = self.stream else {
            return Ok(());
        };
        if stream.rows() == 0 {
            return Ok(());
        }
        let w = stream.finish();
        let (dt, seg) = (self.dt, self.segment);
        let speeds = self.speeds;
        let f_max = f_top;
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
        // Frequency ticks at the left edge, 1-2-5 steps, at most eight of them.
        let step = [10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
            .into_iter()
            .find(|&s| f_max / s <= 8.0)
            .unwrap_or(1000.0);
        let ticks: Vec<f64> = (1..)
            .map(|k| k as f64 * step)
            .take_while(|&f| f <= w.freq_hz[bins - 1])
            .collect();
        crate::common::log_frequency_ticks(
            rec,
            "/tf/map/ticks",
            cols as f32,
            ticks.iter().map(|&f| (y_of(f), format!("{f:.0} Hz"))),
        )?;
        rec.log_static(
            "/tf/axes",
            &rerun::TextDocument::from_markdown(format!(
                "# Time–frequency map of X\n\n\
             - horizontal: time {t0:.3} s (left) to {t1:.3} s (right), segment centres, {cols} \
             columns\n\
             - vertical: frequency 0 (bottom) to {f1:.1} Hz (top), linear, {df:.3} Hz bins (Hann \
             segments of {seg} samples, {segs:.3} s); each white mark at the left edge is at the \
             frequency of the label just below it\n\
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

/// The highest frequency a run's spectra and map show \[Hz\]: six times the top disc speed
/// `top_speed` \[rad/s\] (the order lines to 5X), or 1.25 times the strongest line of the end
/// spectra where that is higher (a rub's backward whirl runs at many times the speed); at least
/// 10 Hz, at most [`SPECTRUM_MAX_HZ`] and the Nyquist frequency of `dt` \[s\].
pub(super) fn shown_top(top_speed: f64, spectra: Option<&RunSpectra>, dt: f64) -> f64 {
    let strongest = spectra.map_or(0.0, |s| {
        let mut best = (0.0f64, 0.0f64);
        for sp in [&s.x, &s.y] {
            for (f, a) in sp.freq_hz.iter().zip(&sp.amplitude).skip(1) {
                if *a > best.1 {
                    best = (*f, *a);
                }
            }
        }
        best.0
    });
    (6.0 * top_speed / std::f64::consts::TAU)
        .max(1.25 * strongest)
        .clamp(10.0, SPECTRUM_MAX_HZ)
        .min(0.5 / dt)
}

pub(super) fn log_spectra(rec: &RecordingStream, spectra: &RunSpectra, f_top: f64) -> RecResult {
    for (path, spectrum, color) in [
        ("/spectra/x", &spectra.x, rgb(220, 60, 60)),
        ("/spectra/y", &spectra.y, rgb(60, 120, 220)),
    ] {
        let n = spectrum.freq_hz.partition_point(|&f| f <= f_top);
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use twin_signal::spectrum::Spectrum;

    /// A spectrum of bins every `df` Hz to `top` Hz with one line at `line` Hz.
    fn with_line(df: f64, top: f64, line: f64) -> Spectrum {
        let n = (top / df) as usize + 1;
        let freq_hz: Vec<f64> = (0..n).map(|k| k as f64 * df).collect();
        let amplitude = freq_hz
            .iter()
            .map(|&f| {
                if (f - line).abs() < 0.5 * df {
                    1e-3
                } else {
                    1e-6
                }
            })
            .collect();
        Spectrum {
            freq_hz,
            amplitude,
            phase_rad: vec![0.0; n],
        }
    }

    /// Six times the speed, or 1.25 times a stronger line above it (a rub's whirl), within the
    /// kept ceiling and Nyquist.
    #[test]
    fn the_shown_band_reaches_the_strongest_line() {
        let speed = 1600.0 * std::f64::consts::TAU / 60.0;
        let six = 6.0 * 1600.0 / 60.0;
        assert_eq!(shown_top(speed, None, 1e-4), six);
        let whirl = RunSpectra {
            window_s: [0.0, 1.0],
            x: with_line(0.5, 5000.0, 778.0),
            y: with_line(0.5, 5000.0, 26.5),
        };
        assert_eq!(shown_top(speed, Some(&whirl), 1e-4), 1.25 * 778.0);
        let slow = RunSpectra {
            window_s: [0.0, 1.0],
            x: with_line(0.5, 5000.0, 26.5),
            y: with_line(0.5, 5000.0, 26.5),
        };
        assert_eq!(shown_top(speed, Some(&slow), 1e-4), six);
        assert_eq!(shown_top(speed, Some(&whirl), 1e-3), 500.0);
        let fast = RunSpectra {
            window_s: [0.0, 1.0],
            x: with_line(0.5, 5000.0, 4000.0),
            y: with_line(0.5, 5000.0, 26.5),
        };
        assert_eq!(shown_top(speed, Some(&fast), 1e-5), SPECTRUM_MAX_HZ);
    }
}
