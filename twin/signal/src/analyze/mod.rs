//! The analysis of a measured [`ProbeRecord`] (`rig analyze`): spectra, dominant lines, whirl,
//! 1X and its harmonic ratios, the vibration-level trend and the NWSST time–frequency pipeline.
//!
//! [`analyze`] takes a whole record in memory; [`stream`] analyses a file of any length in
//! windows, in bounded memory, with the same choices per window, and [`view`] holds the bounded
//! arrays that a recording draws.
//!
//! Choices (stated in the report too):
//! - spectra: Hann window over the whole record, mean removed, amplitude-correct \[m\];
//!   dominant lines refined with the window's response, at least 4 bins apart;
//! - order figures (with a speed column): the mean speed Ω̄ [rad/s] of the record as reference,
//!   1X = Ω̄/2π \[Hz\]; 1X amplitude \[m\] and phase [rad, t = 0 at the first sample] of x and y and
//!   the ratios 1/3X, 1/2X, 2X..5X over 1X from a joint least-squares fit of those orders;
//! - whirl: the full spectrum of x + i·y at ±1X (forward = the shaft's direction, x → y);
//! - level trend: standard deviation over 20 equal segments;
//! - NWSST on y (mean removed): sym8 hard-threshold denoise at level ≤ 3 (details above fs/16),
//!   first-order WSST with the Morse(3, 60) wavelet, 16 voices per octave over
//!   [max(1 Hz, 4/T), 0.4·fs], threshold γ = 1e-3·std(y), three ridges (L1 jump penalty 1 neper
//!   per row, ±4 rows), instantaneous frequency \[Hz\] refined below the bin width; the IF band is
//!   taken over the middle 80 % of the record (the transform's edges are left out).

use crate::cwt::{CwtConfig, CwtWavelet};
use crate::dwt::{dwt_max_level, ExtensionMode, Wavelet};
use crate::error::{AnalysisError, AnalysisResult as Result};
use crate::indicators::{
    harmonic_ratios, nwsst, vibration_level_trend, HarmonicRatios, Nwsst, NwsstConfig,
};
use crate::orbit::Whirl;
use crate::probes::ProbeRecord;

pub mod stream;
pub mod view;
use crate::ridge::{JumpPenalty, RidgeConfig};
use crate::spectrum::{
    dominant_frequencies_windowed, Detrend, FullSpectrum, Spectrum, SpectrumAnalyzer, Window,
};
use crate::ssq::{SsqOrder, WsstConfig};
use serde::Serialize;

/// Dominant lines reported per probe.
pub const LINES: usize = 5;
/// Segments of the vibration-level trend.
pub const TREND_SEGMENTS: usize = 20;
/// Voices per octave of the WSST.
pub const VOICES_PER_OCTAVE: usize = 16;
/// Ridges extracted from the WSST.
pub const RIDGES: usize = 3;
/// Highest DWT level of the denoiser.
pub const DENOISE_LEVEL: usize = 3;

/// A spectral line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Line {
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Amplitude \[m\].
    pub amplitude_m: f64,
}

/// Amplitude and phase of an order line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OrderFigure {
    /// Amplitude \[m\].
    pub amplitude_m: f64,
    /// Phase \[rad\] of `amplitude·cos(order·Ω̄·t + phase)`, t = 0 at the first sample.
    pub phase_rad: f64,
}

/// Figures that need the shaft speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderReport {
    /// Mean shaft speed Ω̄ [rad/s], the reference of every order figure.
    pub mean_speed_rad_s: f64,
    /// 1X = Ω̄/2π \[Hz\].
    pub one_x_hz: f64,
    /// 1X of x.
    pub x_1x: OrderFigure,
    /// 1X of y.
    pub y_1x: OrderFigure,
    /// Harmonic ratios of x.
    pub ratios_x: HarmonicRatios,
    /// Harmonic ratios of y.
    pub ratios_y: HarmonicRatios,
    /// Forward circular component at +1X in the full spectrum (Hann) \[m\].
    pub forward_1x_m: f64,
    /// Backward circular component at −1X in the full spectrum (Hann) \[m\].
    pub backward_1x_m: f64,
    /// `forward`, `backward` or `mixed` (within 1e-9 relative).
    pub whirl: &'static str,
}

/// The vibration-level trend.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrendReport {
    /// Segment length \[s\].
    pub segment_s: f64,
    /// Segment centres \[s\], in the file's time.
    pub time_s: Vec<f64>,
    /// Standard deviation of x per segment \[m\].
    pub std_x_m: Vec<f64>,
    /// Standard deviation of y per segment \[m\].
    pub std_y_m: Vec<f64>,
}

/// One WSST ridge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RidgeReport {
    /// Mean instantaneous frequency over the middle 80 % \[Hz\].
    pub mean_if_hz: f64,
    /// Lowest and highest instantaneous frequency over the middle 80 % \[Hz\].
    pub if_band_hz: [f64; 2],
    /// Mean amplitude over the middle 80 % \[m\].
    pub mean_amplitude_m: f64,
}

/// The NWSST figures of y.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NwsstReport {
    /// Analysed band \[Hz\].
    pub band_hz: [f64; 2],
    /// Voices per octave.
    pub voices_per_octave: usize,
    /// DWT level of the denoiser.
    pub denoise_level: usize,
    /// Estimated noise σ \[m\] (the mean over the windows, when analysed in windows).
    pub noise_sigma_m: f64,
    /// Universal threshold λ \[m\] (the mean over the windows, when analysed in windows).
    pub threshold_m: f64,
    /// Ridges, strongest first.
    pub ridges: Vec<RidgeReport>,
}

/// Everything `rig analyze` reports (the JSON beside the recording).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisReport {
    /// The probe file.
    pub source: String,
    /// Samples.
    pub samples: usize,
    /// Record length N·dt \[s\].
    pub duration_s: f64,
    /// Sampling interval \[s\].
    pub dt_s: f64,
    /// First sample's time in the file \[s\].
    pub start_s: f64,
    /// Spectral resolution \[Hz\]: 1/(N·dt), or 1/(window·dt) when analysed in windows.
    pub resolution_hz: f64,
    /// Dominant lines of x (Hann, mean removed), strongest first.
    pub dominant_x: Vec<Line>,
    /// Dominant lines of y.
    pub dominant_y: Vec<Line>,
    /// RMS of x and y about their means \[m\].
    pub rms_m: [f64; 2],
    /// Order figures, when the file gives a speed whose mean is > 0.
    pub orders: Option<OrderReport>,
    /// Vibration-level trend.
    pub trend: TrendReport,
    /// NWSST of y.
    pub nwsst: NwsstReport,
    /// How the file was read, when the analysis read it ([`stream`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input: Option<InputReport>,
    /// The windows of the analysis, when the record was analysed in more than one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub windows: Option<WindowReport>,
    /// Choices and caveats.
    pub notes: Vec<String>,
}

/// How the probe file was read.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputReport {
    /// Field separator: `comma`, `semicolon` or `tab`.
    pub separator: &'static str,
    /// Lines of the first and of the last row read (1 = the file's first line).
    pub lines: [u64; 2],
    /// The time range asked for \[s\], in the record's time base (`null` = open).
    pub time_range_s: [Option<f64>; 2],
    /// Whether the samples were resampled onto the mean step (linear interpolation).
    pub resampled: bool,
    /// Largest |step − dt|/dt of the file's time steps.
    pub max_step_deviation: f64,
    /// Steps within this of dt (relative) are taken as they are.
    pub even_tolerance: f64,
    /// Steps within this of dt (relative) are resampled; beyond it the file is refused.
    pub resample_tolerance: f64,
}

/// The windows of a record analysed in pieces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowReport {
    /// Samples per window.
    pub samples: usize,
    /// Window length \[s\].
    pub length_s: f64,
    /// Samples from one window's start to the next (the last window ends at the record's end).
    pub hop: usize,
    /// Windows.
    pub count: usize,
}

/// The report and the arrays the recording draws.
pub struct Analysis {
    /// The figures.
    pub report: AnalysisReport,
    /// Sample times \[s\] (as in the file).
    pub time: Vec<f64>,
    /// x and y \[m\].
    pub x: Vec<f64>,
    /// y \[m\].
    pub y: Vec<f64>,
    /// Shaft speed [rad/s], when given.
    pub speed_rad_s: Option<Vec<f64>>,
    /// Spectrum of x.
    pub spectrum_x: Spectrum,
    /// Spectrum of y.
    pub spectrum_y: Spectrum,
    /// The NWSST of y.
    pub nwsst: Nwsst,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn std_dev(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

fn lines(spec: &Spectrum, df: f64) -> Vec<Line> {
    dominant_frequencies_windowed(spec, LINES, 4.0 * df, Window::Hann)
        .into_iter()
        .map(|p| Line {
            freq_hz: p.freq_hz,
            amplitude_m: p.amplitude,
        })
        .collect()
}

/// Runs the whole analysis on `record`; `source` names it in the report.
pub fn analyze(record: &ProbeRecord, source: &str) -> Result<Analysis> {
    let n = record.len();
    let dt = record.dt;
    let duration = n as f64 * dt;
    let df = 1.0 / duration;
    let mut notes = Vec::new();

    let mut analyzer = SpectrumAnalyzer::new(n)?;
    let spectrum_x =
        analyzer.amplitude_spectrum_with(&record.x, dt, Window::Hann, Detrend::Mean)?;
    let spectrum_y =
        analyzer.amplitude_spectrum_with(&record.y, dt, Window::Hann, Detrend::Mean)?;

    let orders = match &record.speed_rad_s {
        None => {
            notes.push("no speed column: no order figures and no whirl".into());
            None
        }
        Some(speed) => {
            let w = mean(speed);
            if w > 0.0 {
                Some(order_report(record, speed, w, &mut analyzer)?)
            } else {
                notes.push(format!(
                    "mean speed {w} rad/s is not > 0: no order figures and no whirl"
                ));
                None
            }
        }
    };

    let segment = (n / TREND_SEGMENTS).max(2);
    let tx = vibration_level_trend(&record.x, dt, segment)?;
    let ty = vibration_level_trend(&record.y, dt, segment)?;
    let trend = TrendReport {
        segment_s: segment as f64 * dt,
        time_s: tx.time_s.iter().map(|t| t + record.time[0]).collect(),
        std_x_m: tx.std_dev,
        std_y_m: ty.std_dev,
    };

    // NWSST of y about its mean.
    let my = mean(&record.y);
    let y0: Vec<f64> = record.y.iter().map(|v| v - my).collect();
    let (config, band, level) = nwsst_config(n, dt, std_dev(&y0));
    let tf = nwsst(&y0, &config)?;
    let middle = n / 10..n - n / 10;
    let ridges = tf
        .ridges
        .iter()
        .map(|r| {
            let f = &r.freq_hz[middle.clone()];
            RidgeReport {
                mean_if_hz: mean(f),
                if_band_hz: [
                    f.iter().copied().fold(f64::INFINITY, f64::min),
                    f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                ],
                mean_amplitude_m: mean(&r.amplitude[middle.clone()]),
            }
        })
        .collect();
    notes.push(format!(
        "spectra: Hann, mean removed, {n} samples; NWSST of y: sym8 hard threshold level {level}, \
         WSST 1st order, Morse(3,60), {VOICES_PER_OCTAVE} voices/octave; IF over the middle 80 %"
    ));

    let report = AnalysisReport {
        source: source.to_owned(),
        samples: n,
        duration_s: duration,
        dt_s: dt,
        start_s: record.time[0],
        resolution_hz: df,
        dominant_x: lines(&spectrum_x, df),
        dominant_y: lines(&spectrum_y, df),
        rms_m: [std_dev(&record.x), std_dev(&record.y)],
        orders,
        trend,
        nwsst: NwsstReport {
            band_hz: band,
            voices_per_octave: VOICES_PER_OCTAVE,
            denoise_level: level,
            noise_sigma_m: tf.denoised.sigma,
            threshold_m: tf.denoised.threshold,
            ridges,
        },
        input: None,
        windows: None,
        notes,
    };
    Ok(Analysis {
        report,
        time: record.time.clone(),
        x: record.x.clone(),
        y: record.y.clone(),
        speed_rad_s: record.speed_rad_s.clone(),
        spectrum_x,
        spectrum_y,
        nwsst: tf,
    })
}

/// The NWSST settings for `n` samples every `dt` s of a signal of standard deviation `std`
/// (signal unit): the configuration, the band \[Hz\] and the denoiser's level.
pub(crate) fn nwsst_config(n: usize, dt: f64, std: f64) -> (NwsstConfig, [f64; 2], usize) {
    let fs = 1.0 / dt;
    let band = [(4.0 / (n as f64 * dt)).max(1.0), 0.4 * fs];
    let level = DENOISE_LEVEL.min(dwt_max_level(n, 16)).max(1);
    let config = NwsstConfig {
        wavelet: Wavelet::Sym(8),
        mode: ExtensionMode::Symmetric,
        level,
        wsst: WsstConfig {
            cwt: CwtConfig {
                min_pad: n / 4,
                ..CwtConfig::new(
                    CwtWavelet::MORSE_3_60,
                    fs,
                    band[0],
                    band[1],
                    VOICES_PER_OCTAVE,
                )
            },
            order: SsqOrder::First,
            threshold: 1e-3 * std,
            refine_frequency: true,
        },
        ridges: RidgeConfig {
            count: RIDGES,
            penalty: JumpPenalty::L1(1.0),
            band_half_width: 4,
        },
    };
    (config, band, level)
}

/// The report as text lines (the `rig analyze` screen; the recording's summary wraps them).
pub fn summary_lines(r: &AnalysisReport) -> Vec<String> {
    let lines = |v: &[Line]| {
        v.iter()
            .map(|l| format!("{:.3} Hz ({:.3e} m)", l.freq_hz, l.amplitude_m))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = vec![
        format!(
            "  record          {} samples, {:.4} s at dt = {:.3e} s (fs {:.1} Hz, resolution {:.4} Hz)",
            r.samples,
            r.duration_s,
            r.dt_s,
            1.0 / r.dt_s,
            r.resolution_hz
        ),
        format!("  rms x, y        {:.4e} m, {:.4e} m", r.rms_m[0], r.rms_m[1]),
    ];
    if let Some(i) = &r.input {
        let bound = |b: Option<f64>| b.map(|v| format!("{v} s")).unwrap_or_else(|| "…".into());
        out.push(format!(
            "  read            {}-separated, lines {}–{}{}",
            i.separator,
            i.lines[0],
            i.lines[1],
            if i.time_range_s == [None, None] {
                String::new()
            } else {
                format!(
                    ", time range {} to {}",
                    bound(i.time_range_s[0]),
                    bound(i.time_range_s[1])
                )
            }
        ));
        if i.resampled {
            out.push(format!(
                "  resampled       steps within {:.3e} of dt (allowed {}): linearly interpolated onto dt",
                i.max_step_deviation, i.resample_tolerance
            ));
        }
    }
    if let Some(w) = &r.windows {
        out.push(format!(
            "  windows         {} of {} samples ({:.4} s), hop {}",
            w.count, w.samples, w.length_s, w.hop
        ));
    }
    out.extend([
        format!("  lines of x      {}", lines(&r.dominant_x)),
        format!("  lines of y      {}", lines(&r.dominant_y)),
    ]);
    match &r.orders {
        Some(o) => {
            let ratios = |q: &HarmonicRatios| {
                format!(
                    "1/3X {:.4}, 1/2X {:.4}, 2X {:.4}, 3X {:.4}, 4X {:.4}, 5X {:.4}",
                    q.third, q.half, q.two_x, q.three_x, q.four_x, q.five_x
                )
            };
            out.push(format!(
                "  1X              {:.4} Hz (mean speed {:.4} rad/s)",
                o.one_x_hz, o.mean_speed_rad_s
            ));
            out.push(format!(
                "  1X of x, y      {:.4e} m at {:.4} rad, {:.4e} m at {:.4} rad",
                o.x_1x.amplitude_m, o.x_1x.phase_rad, o.y_1x.amplitude_m, o.y_1x.phase_rad
            ));
            out.push(format!("  ratios x / 1X   {}", ratios(&o.ratios_x)));
            out.push(format!("  ratios y / 1X   {}", ratios(&o.ratios_y)));
            out.push(format!(
                "  whirl at 1X     {} (forward {:.4e} m, backward {:.4e} m)",
                o.whirl, o.forward_1x_m, o.backward_1x_m
            ));
        }
        None => out.push("  1X              no speed given: no order figures".into()),
    }
    out.push(format!(
        "  NWSST of y      {:.3}–{:.1} Hz, {} voices/octave, noise σ {:.3e} m",
        r.nwsst.band_hz[0], r.nwsst.band_hz[1], r.nwsst.voices_per_octave, r.nwsst.noise_sigma_m
    ));
    for (k, g) in r.nwsst.ridges.iter().enumerate() {
        out.push(format!(
            "  ridge {k}         IF {:.4} Hz (band {:.4}–{:.4} Hz), amplitude {:.3e} m",
            g.mean_if_hz, g.if_band_hz[0], g.if_band_hz[1], g.mean_amplitude_m
        ));
    }
    out
}

/// The report as markdown (the recording's `/summary`).
pub fn summary_markdown(r: &AnalysisReport) -> String {
    format!(
        "# Analysis of {}\n\n```text\n{}\n```\n\nNotes:\n\n{}\n",
        r.source,
        summary_lines(r).join("\n"),
        r.notes
            .iter()
            .map(|n| format!("- {n}"))
            .collect::<Vec<_>>()
            .join("\n")
    )
}

fn order_report(
    record: &ProbeRecord,
    speed: &[f64],
    mean_speed: f64,
    analyzer: &mut SpectrumAnalyzer,
) -> Result<OrderReport> {
    let dt = record.dt;
    let rx = harmonic_ratios(&record.x, speed, dt)?;
    let ry = harmonic_ratios(&record.y, speed, dt)?;
    // Full spectrum of x + i·y, means removed.
    let (mx, my) = (mean(&record.x), mean(&record.y));
    let x0: Vec<f64> = record.x.iter().map(|v| v - mx).collect();
    let y0: Vec<f64> = record.y.iter().map(|v| v - my).collect();
    let full = analyzer.full_spectrum(&x0, &y0, dt, Window::Hann)?;
    let df = 1.0 / (record.len() as f64 * dt);
    order_figures(rx, ry, mean_speed, &full, df)
}

/// The order report from the order fits of x and y, the mean speed [rad/s] and the full
/// spectrum of x + i·y (resolution `df` \[Hz\]): the largest bin within ±1 bin of ±1X.
fn order_figures(
    rx: HarmonicRatios,
    ry: HarmonicRatios,
    mean_speed: f64,
    full: &FullSpectrum,
    df: f64,
) -> Result<OrderReport> {
    let one_x = |r: &HarmonicRatios| {
        r.lines
            .iter()
            .find(|l| (l.order - 1.0).abs() < 1e-9)
            .map(|l| OrderFigure {
                amplitude_m: l.amplitude,
                phase_rad: l.phase_rad,
            })
            .ok_or(AnalysisError::MissingOrder { order: 1.0 })
    };
    let f1 = mean_speed / (2.0 * std::f64::consts::PI);
    let near = |f: f64| {
        full.freq_hz
            .iter()
            .zip(&full.amplitude)
            .filter(|(g, _)| (*g - f).abs() <= 1.0 * df + 1e-12)
            .map(|(_, a)| *a)
            .fold(0.0, f64::max)
    };
    let (fw, bw) = (near(f1), near(-f1));
    let whirl = if (fw - bw).abs() <= 1e-9 * (fw + bw) {
        Whirl::Mixed
    } else if fw > bw {
        Whirl::Forward
    } else {
        Whirl::Backward
    };
    Ok(OrderReport {
        mean_speed_rad_s: mean_speed,
        one_x_hz: f1,
        x_1x: one_x(&rx)?,
        y_1x: one_x(&ry)?,
        ratios_x: rx,
        ratios_y: ry,
        forward_1x_m: fw,
        backward_1x_m: bw,
        whirl: match whirl {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
        },
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Standard normal samples (xorshift64* and Box–Muller), deterministic.
    fn gaussian(n: usize, mut seed: u64) -> Vec<f64> {
        let mut uniform = move || {
            seed ^= seed >> 12;
            seed ^= seed << 25;
            seed ^= seed >> 27;
            ((seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| (-2.0 * uniform().ln()).sqrt() * (2.0 * PI * uniform()).cos())
            .collect()
    }

    /// Forward whirl 1X (amplitude `a1`, phase `phi`) plus a 2X line (`0.3·a1`) and noise
    /// (σ = 0.005·a1) at 1 kHz for 8.192 s, 1X = 17.3 Hz, constant speed.
    pub(crate) fn synthetic(a1: f64, phi: f64) -> ProbeRecord {
        let (n, dt) = (8192, 1e-3);
        let w = 2.0 * PI * 17.3;
        let (nx, ny) = (gaussian(n, 0x1234_5678), gaussian(n, 0x9abc_def0));
        let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let x = time
            .iter()
            .zip(&nx)
            .map(|(t, e)| {
                a1 * (w * t + phi).cos() + 0.3 * a1 * (2.0 * w * t + 0.4).cos() + 0.005 * a1 * e
            })
            .collect();
        let y = time
            .iter()
            .zip(&ny)
            .map(|(t, e)| {
                a1 * (w * t + phi).sin() + 0.3 * a1 * (2.0 * w * t + 0.4).sin() + 0.005 * a1 * e
            })
            .collect();
        ProbeRecord {
            time,
            x,
            y,
            z: None,
            speed_rad_s: Some(vec![w; n]),
            dt,
        }
    }

    #[test]
    fn synthetic_forward_whirl_with_2x() {
        let (a1, phi) = (1e-4, 0.7);
        let a = analyze(&synthetic(a1, phi), "synthetic").unwrap();
        let r = &a.report;
        let o = r.orders.as_ref().unwrap();
        println!(
            "1X x {:.6e} m {:.5} rad, y {:.6e} m {:.5} rad, 2X/1X {:.6} {:.6}, fw {:.4e} bw {:.4e}, ridges {:?}",
            o.x_1x.amplitude_m,
            o.x_1x.phase_rad,
            o.y_1x.amplitude_m,
            o.y_1x.phase_rad,
            o.ratios_x.two_x,
            o.ratios_y.two_x,
            o.forward_1x_m,
            o.backward_1x_m,
            r.nwsst.ridges
        );
        assert!((o.one_x_hz - 17.3).abs() < 1e-9);
        for fig in [o.x_1x, o.y_1x] {
            assert!((fig.amplitude_m - a1).abs() < 1e-3 * a1, "{fig:?}");
        }
        assert!((o.x_1x.phase_rad - phi).abs() < 1e-2, "{:?}", o.x_1x);
        assert!(
            (o.y_1x.phase_rad - (phi - 0.5 * PI)).abs() < 1e-2,
            "{:?}",
            o.y_1x
        );
        for ratio in [o.ratios_x.two_x, o.ratios_y.two_x] {
            assert!((ratio - 0.3).abs() < 1e-3 * 0.3, "{ratio}");
        }
        assert!(o.ratios_x.half < 0.01 && o.ratios_x.five_x < 0.01);
        assert_eq!(o.whirl, "forward");
        assert!(o.forward_1x_m > 100.0 * o.backward_1x_m);
        let top = &r.nwsst.ridges[0];
        assert!((top.mean_if_hz - 17.3).abs() < 0.2, "{top:?}");
        assert!(
            (r.dominant_x[0].freq_hz - 17.3).abs() < 0.01,
            "{:?}",
            r.dominant_x
        );
        assert!(
            (r.dominant_x[1].freq_hz - 34.6).abs() < 0.01,
            "{:?}",
            r.dominant_x
        );
        assert_eq!(r.trend.std_x_m.len(), TREND_SEGMENTS);
        assert!(serde_json::to_string(r)
            .unwrap()
            .contains("\"whirl\":\"forward\""));
    }

    #[test]
    fn without_speed_there_are_no_order_figures() {
        let mut record = synthetic(1e-4, 0.0);
        record.speed_rad_s = None;
        let a = analyze(&record, "no speed").unwrap();
        assert!(a.report.orders.is_none());
        assert!(!a.report.nwsst.ridges.is_empty());
    }
}
