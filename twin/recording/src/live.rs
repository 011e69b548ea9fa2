//! The recording of `rig live`, written as the stream comes in: the probes against the twin
//! running in lockstep, their residual, the online indicators and the alarms.
//!
//! Schema (timeline `sim_time`, seconds from the stream's first sample): `/probes/{x,y}` and
//! `/twin/{x,y}` \[m\] (the probes less the scenario's probe offsets), `/residual/{x,y}` \[m\],
//! `/speed` [rad/s] (measured), `/indicators/{one_x,non_synchronous}` \[m\],
//! `/indicators/{half_x,two_x,three_x,backward}` (ratios to the 1X), `/indicators/residual_peak`
//! \[m\], the 1X against the twin's and its drifts, `/spectrum` (the window's full spectrum,
//! `BarChart` over −f_max…f_max Hz, every fifth window), `/time_frequency/image` (the last 100
//! such spectra as a map, every 20th), `/alarms` (`TextLog`, one entry per alarm raised or
//! cleared), `/orbit/{probes,twin}` the orbits of the last 2000 samples in mm (static, replaced at
//! every chunk). The schema is `docs/recording-schema.md`'s "Live" table.

use crate::common::{db_image, rgb, send_scalars, style_series, time_column, RecResult, TIMELINE};
use crate::rrd_file::{Footer, Live, RecordingName, RrdStream};
use crate::writer::{PendingFile, RecordingError, GIT_COMMIT, VERSION};
use rerun::blueprint::{
    BarChartView, Blueprint, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextLogView,
    TimeSeriesView, Vertical,
};
use std::collections::VecDeque;
use std::path::Path;
use twin_signal::alarms::AlarmEvent;
use twin_signal::online::{FullSpectrum, Indicators};

/// One probe sample and the twin's prediction of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LiveSample {
    /// Stream time from the first sample \[s\].
    pub t: f64,
    /// Probes less their offsets \[m\].
    pub probe: [f64; 2],
    /// The twin's disc centre \[m\].
    pub twin: [f64; 2],
    /// Measured speed [rad/s].
    pub speed: f64,
}

/// Samples per chunk of the series (0.1 s at 10 kHz).
const CHUNK: usize = 1000;
/// Points of the drawn orbits (the last ones).
const ORBIT_POINTS: usize = 2000;
/// Spectra (columns) of the time–frequency map.
pub const TF_COLUMNS: usize = 100;
/// The map is drawn again after this many spectra.
pub const TF_EVERY: usize = 20;
/// The map's colour range below its largest amplitude \[dB\].
const TF_DB_RANGE: f64 = 60.0;

/// The sample series: path, legend, colour.
const SERIES: [(&str, &str, [u8; 3]); 7] = [
    ("/probes/x", "probe X [m]", [200, 200, 200]),
    ("/probes/y", "probe Y [m]", [150, 150, 150]),
    ("/twin/x", "twin X [m]", [214, 39, 40]),
    ("/twin/y", "twin Y [m]", [31, 119, 180]),
    ("/residual/x", "residual X [m]", [214, 39, 40]),
    ("/residual/y", "residual Y [m]", [31, 119, 180]),
    ("/speed", "measured speed [rad/s]", [90, 90, 90]),
];

/// An indicator series: path, legend, colour and its value in a window's indicators.
type IndicatorSeries = (&'static str, &'static str, [u8; 3], fn(&Indicators) -> f64);

/// The indicator series, styled once and sent 16 windows at a time.
const INDICATOR_SERIES: [IndicatorSeries; 14] = [
    ("/indicators/one_x", "1X [m]", [214, 39, 40], |i| i.one_x_m),
    (
        "/indicators/non_synchronous",
        "non-synchronous [m RMS]",
        [120, 70, 30],
        |i| i.non_synchronous_m,
    ),
    ("/indicators/half_x", "½X/1X", [148, 103, 189], |i| {
        i.half_x_ratio
    }),
    ("/indicators/two_x", "2X/1X", [44, 160, 44], |i| {
        i.two_x_ratio
    }),
    ("/indicators/three_x", "3X/1X", [23, 190, 207], |i| {
        i.three_x_ratio
    }),
    (
        "/indicators/backward",
        "backward/forward 1X",
        [255, 127, 14],
        |i| i.backward_ratio,
    ),
    (
        "/indicators/residual_peak",
        "residual peak [m]",
        [200, 40, 40],
        |i| i.residual_peak_m,
    ),
    (
        "/indicators/residual_rms",
        "residual RMS [m]",
        [140, 40, 40],
        |i| i.residual_rms_m,
    ),
    (
        "/indicators/impact",
        "impact: acceleration crest factor",
        [240, 200, 40],
        |i| i.impact_crest,
    ),
    (
        "/indicators/one_x_twin",
        "twin's 1X [m]",
        [31, 119, 180],
        |i| i.twin_one_x_m,
    ),
    (
        "/indicators/one_x_phase",
        "1X phase [rad]",
        [214, 39, 40],
        |i| i.one_x_phase_rad,
    ),
    (
        "/indicators/one_x_phase_twin",
        "twin's 1X phase [rad]",
        [31, 119, 180],
        |i| i.twin_one_x_phase_rad,
    ),
    (
        "/indicators/one_x_amplitude_drift",
        "1X amplitude drift [-]",
        [44, 160, 44],
        |i| i.one_x_amplitude_drift,
    ),
    (
        "/indicators/one_x_phase_drift",
        "1X phase drift [rad]",
        [255, 127, 14],
        |i| i.one_x_phase_drift_rad,
    ),
];

/// The live recording, written chunk by chunk.
pub struct LiveRecorder {
    stream: RrdStream,
    samples: Vec<LiveSample>,
    indicators: Vec<Indicators>,
    orbit: VecDeque<LiveSample>,
    /// The last spectra, for the time–frequency map.
    tf: VecDeque<FullSpectrum>,
    spectra: usize,
}

fn blueprint() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Vertical::new([
            TimeSeriesView::new("Probes and twin [m]")
                .with_contents(["/probes/**", "/twin/**"])
                .into(),
            TimeSeriesView::new("Residual: probes − twin [m]")
                .with_contents(["/residual/**", "/indicators/residual_peak"])
                .into(),
            Tabs::new([
                TimeSeriesView::new(
                    "Ratios to the 1X (½X, 2X, 3X, backward) and the impact crest factor",
                )
                .with_contents([
                    "/indicators/half_x",
                    "/indicators/two_x",
                    "/indicators/three_x",
                    "/indicators/backward",
                    "/indicators/impact",
                ])
                .into(),
                TimeSeriesView::new(
                    "1X of the probes and of the twin, non-synchronous, residual RMS [m]",
                )
                .with_contents([
                    "/indicators/one_x",
                    "/indicators/one_x_twin",
                    "/indicators/non_synchronous",
                    "/indicators/residual_rms",
                ])
                .into(),
                TimeSeriesView::new("1X phases [rad] and drifts from the baseline")
                    .with_contents([
                        "/indicators/one_x_phase",
                        "/indicators/one_x_phase_twin",
                        "/indicators/one_x_amplitude_drift",
                        "/indicators/one_x_phase_drift",
                    ])
                    .into(),
            ])
            .into(),
        ])
        .into(),
        Vertical::new([
            Spatial3DView::new("Orbits of the last 2000 samples: probes (grey), twin (red) [mm]")
                .with_origin("/orbit")
                .into(),
            Horizontal::new([
                BarChartView::new("Full spectrum of the window [m] over f [Hz] (f < 0: backward)")
                    .with_origin("/spectrum")
                    .into(),
                Spatial2DView::new("Time–frequency map: the last 100 spectra (+f top, −f bottom)")
                    .with_origin("/time_frequency")
                    .into(),
            ])
            .into(),
            Tabs::new([
                TextLogView::new("Alarms").with_origin("/alarms").into(),
                TimeSeriesView::new("Measured speed [rad/s]")
                    .with_contents(["/speed"])
                    .into(),
            ])
            .into(),
        ])
        .into(),
    ]))
}

impl LiveRecorder {
    /// Starts the recording at this process's temporary for `path` (and on a live viewer).
    pub fn create(path: &Path, name: &str, live: &Live) -> Result<Self, RecordingError> {
        // A live run has no end fixed in advance: no footer, whose index would grow with it.
        let stream = RrdStream::create(
            path,
            RecordingName::unnamed(format!("{name} (live)")),
            blueprint(),
            live,
            Footer::Omit,
        )?;
        let rec = stream.rec();
        (|| -> RecResult {
            rec.log_static("/orbit", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
            for (path, label, [r, g, b]) in &SERIES {
                style_series(rec, path, label, rgb(*r, *g, *b))?;
            }
            for (path, label, [r, g, b], _) in &INDICATOR_SERIES {
                style_series(rec, path, label, rgb(*r, *g, *b))?;
            }
            rec.log_static(
                "/about",
                &rerun::TextDocument::from_markdown(format!(
                    "# {name}: live\n\ntwin {VERSION}, commit `{GIT_COMMIT}`\n\nThe probe stream \
                     against the twin run in lockstep on the measured speed; timeline \
                     `{TIMELINE}` from the stream's first sample.\n"
                )),
            )?;
            Ok(())
        })()
        .map_err(|source| RecordingError::from_write(path, source))?;
        Ok(Self {
            stream,
            samples: Vec::with_capacity(CHUNK),
            indicators: Vec::new(),
            orbit: VecDeque::with_capacity(ORBIT_POINTS),
            tf: VecDeque::with_capacity(TF_COLUMNS),
            spectra: 0,
        })
    }

    /// Takes one sample; the series go out a chunk at a time.
    pub fn sample(&mut self, s: LiveSample) -> Result<(), RecordingError> {
        self.samples.push(s);
        if self.orbit.len() == ORBIT_POINTS {
            self.orbit.pop_front();
        }
        self.orbit.push_back(s);
        if self.samples.len() >= CHUNK {
            self.flush_samples()?;
        }
        Ok(())
    }

    /// Takes one window's indicators.
    pub fn indicators(&mut self, ind: &Indicators) -> Result<(), RecordingError> {
        self.indicators.push(*ind);
        if self.indicators.len() >= 16 {
            self.flush_indicators()?;
        }
        Ok(())
    }

    /// Logs a window's full spectrum, and every [`TF_EVERY`] spectra the time–frequency map of the
    /// last [`TF_COLUMNS`].
    pub fn spectrum(&mut self, spectrum: FullSpectrum) -> Result<(), RecordingError> {
        let rec = self.stream.rec();
        let at = |source| RecordingError::from_write(self.stream.target_path(), source);
        let t = spectrum.t;
        (|| -> RecResult {
            rec.send_columns(
                "/spectrum",
                [time_column([t])],
                rerun::BarChart::new(spectrum.amplitude_m.as_slice())
                    .with_abscissa(spectrum.freq_hz.as_slice())
                    .with_color(rgb(214, 39, 40))
                    .columns_of_unit_batches()?,
            )?;
            Ok(())
        })()
        .map_err(at)?;
        if self.tf.len() == TF_COLUMNS {
            self.tf.pop_front();
        }
        self.tf.push_back(spectrum);
        self.spectra += 1;
        if self.spectra.is_multiple_of(TF_EVERY) {
            self.draw_time_frequency()?;
        }
        Ok(())
    }

    /// The map: columns the spectra, oldest at the left; rows the bins, +f_max at the top;
    /// colour the amplitude in dB re the map's largest.
    fn draw_time_frequency(&mut self) -> Result<(), RecordingError> {
        let rec = self.stream.rec();
        let at = |source| RecordingError::from_write(self.stream.target_path(), source);
        let (cols, rows) = (
            self.tf.len(),
            self.tf.front().map_or(0, |c| c.amplitude_m.len()),
        );
        if cols == 0 || rows == 0 || self.tf.iter().any(|c| c.amplitude_m.len() != rows) {
            return Ok(());
        }
        let spectra: Vec<&[f64]> = self.tf.iter().map(|c| c.amplitude_m.as_slice()).collect();
        let pixels = db_image(&spectra, rows, TF_DB_RANGE);
        let peak = spectra
            .iter()
            .flat_map(|c| c.iter())
            .fold(0.0f64, |m, &a| m.max(a));
        let (first, last) = (
            self.tf.front().map_or(0.0, |c| c.t),
            self.tf.back().map_or(0.0, |c| c.t),
        );
        let f_max = self
            .tf
            .back()
            .and_then(|c| c.freq_hz.last().copied())
            .unwrap_or(0.0);
        (|| -> RecResult {
            rec.send_columns(
                "/time_frequency/image",
                [time_column([last])],
                rerun::Image::from_rgb24(pixels, [cols as u32, rows as u32])
                    .columns_of_unit_batches()?,
            )?;
            rec.send_columns(
                "/time_frequency/about",
                [time_column([last])],
                rerun::TextDocument::from_markdown(format!(
                    "Columns: the full spectrum of the window from t = {first:.2} s (left) to \
                     {last:.2} s (right), {cols} windows. Rows: +{f_max:.1} Hz (top, forward \
                     whirl) to −{f_max:.1} Hz (bottom, backward), {rows} bins. Colour: \
                     amplitude in dB re {peak:.3e} m, −{TF_DB_RANGE} dB (black) to 0 dB \
                     (pale yellow)."
                ))
                .columns_of_unit_batches()?,
            )?;
            Ok(())
        })()
        .map_err(at)
    }

    /// Logs an alarm raised or cleared (at once: it is news).
    pub fn alarm(&mut self, t0: f64, event: &AlarmEvent) -> Result<(), RecordingError> {
        let rec = self.stream.rec();
        let at = |source| RecordingError::from_write(self.stream.target_path(), source);
        (|| -> RecResult {
            let level = if event.raised {
                rerun::TextLogLevel::WARN
            } else {
                rerun::TextLogLevel::INFO
            };
            let text = format!(
                "{} {}: {:.4e} (threshold {:.4e})",
                event.rule,
                if event.raised { "raised" } else { "cleared" },
                event.value,
                event.threshold
            );
            // On the stream's timeline only (not the logging clock's).
            rec.send_columns(
                "/alarms",
                [time_column([event.t - t0])],
                rerun::TextLog::new(text)
                    .with_level(level)
                    .columns_of_unit_batches()?,
            )?;
            Ok(())
        })()
        .map_err(at)
    }

    fn flush_samples(&mut self) -> Result<(), RecordingError> {
        if self.samples.is_empty() {
            return Ok(());
        }
        let rec = self.stream.rec();
        let s = std::mem::take(&mut self.samples);
        let t: Vec<f64> = s.iter().map(|v| v.t).collect();
        let col = |f: &dyn Fn(&LiveSample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
        let result = (|| -> RecResult {
            send_scalars(rec, "/probes/x", &t, &col(&|v| v.probe[0]))?;
            send_scalars(rec, "/probes/y", &t, &col(&|v| v.probe[1]))?;
            send_scalars(rec, "/twin/x", &t, &col(&|v| v.twin[0]))?;
            send_scalars(rec, "/twin/y", &t, &col(&|v| v.twin[1]))?;
            send_scalars(rec, "/residual/x", &t, &col(&|v| v.probe[0] - v.twin[0]))?;
            send_scalars(rec, "/residual/y", &t, &col(&|v| v.probe[1] - v.twin[1]))?;
            send_scalars(rec, "/speed", &t, &col(&|v| v.speed))?;
            // the orbits of the last points, as of this chunk's end
            rec.set_duration_secs(TIMELINE, t[t.len() - 1]);
            let strip = |f: &dyn Fn(&LiveSample) -> [f64; 2]| -> Vec<[f32; 3]> {
                self.orbit
                    .iter()
                    .map(|v| {
                        let p = f(v);
                        [(p[0] * 1e3) as f32, (p[1] * 1e3) as f32, 0.0]
                    })
                    .collect()
            };
            // Static: the viewer shows the latest.
            rec.log_static(
                "/orbit/probes",
                &rerun::LineStrips3D::new([strip(&|v| v.probe)]).with_colors([rgb(200, 200, 200)]),
            )?;
            rec.log_static(
                "/orbit/twin",
                &rerun::LineStrips3D::new([strip(&|v| v.twin)]).with_colors([rgb(214, 39, 40)]),
            )?;
            Ok(())
        })();
        let mut s = s;
        s.clear();
        self.samples = s;
        result.map_err(|source| RecordingError::from_write(self.stream.target_path(), source))
    }

    fn flush_indicators(&mut self) -> Result<(), RecordingError> {
        if self.indicators.is_empty() {
            return Ok(());
        }
        let rec = self.stream.rec();
        let v = std::mem::take(&mut self.indicators);
        let t: Vec<f64> = v.iter().map(|i| i.t).collect();
        (|| -> RecResult {
            for (path, _, _, value) in &INDICATOR_SERIES {
                let column: Vec<f64> = v.iter().map(value).collect();
                send_scalars(rec, path, &t, &column)?;
            }
            Ok(())
        })()
        .map_err(|source| RecordingError::from_write(self.stream.target_path(), source))
    }

    /// Writes what is still buffered and closes the stream; the file is put in place by
    /// committing the returned [`PendingFile`].
    pub fn finish(mut self, summary_markdown: &str) -> Result<PendingFile, RecordingError> {
        self.flush_samples()?;
        self.flush_indicators()?;
        let rec = self.stream.rec();
        rec.log_static(
            "/summary",
            &rerun::TextDocument::from_markdown(summary_markdown),
        )
        .map_err(|e| RecordingError::from_write(self.stream.target_path(), e.into()))?;
        self.stream.finish()
    }
}
