//! Amplitude spectra, full (two-sided) spectra of orbits, dominant peaks,
//! order analysis (least-squares order fit and angle-domain order tracking)
//! and waterfalls.
//!
//! Conventions (all items of this module):
//! * signals are sampled at a constant interval `dt` in seconds; sample `i`
//!   is at time `t_i = i·dt`, so phases refer to the first sample;
//! * amplitudes are in the signal's own unit (metres for the probes) and are
//!   *amplitude-correct*: a sinusoid `A·cos(2πft + φ)` exactly on a bin reads
//!   `A` at that bin whatever the window, because the DFT is divided by the
//!   window's coherent gain `Σ w[n]` (and doubled on the single-sided bins
//!   other than DC and Nyquist);
//! * windows are *periodic* (DFT-even) cosine sums, which is what makes the
//!   on-bin reading exact;
//! * shaft speed is in rad/s and shaft angle in rad; an *order* is a multiple of
//!   the shaft rotation frequency (order 1 = 1X).

mod linalg;
mod order;
mod peaks;
mod tracking;
mod waterfall;
mod window;

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use super::error::{check_dt, check_finite, check_same_len, AnalysisError, AnalysisResult};

pub(crate) use order::fit_orders;
pub use order::{order_amplitudes, order_amplitudes_with, shaft_angle, OrderLine, PhaseReference};
pub use peaks::{dominant_frequencies, dominant_frequencies_windowed, Peak};
pub use tracking::{order_tracking, resample_to_angle, AngleResampled, OrderSpectrum};
pub use waterfall::{waterfall, Waterfall, WaterfallStream};
pub use window::{Detrend, Window};

// ---------------------------------------------------------------------------
// Spectra
// ---------------------------------------------------------------------------

/// Single-sided, amplitude-correct spectrum of a real signal.
///
/// Bins `k = 0..=N/2` (integer division), `freq_hz[k] = k/(N·dt)` in Hz.
/// `amplitude[k]` is in the signal's unit: `2|X_k|/Σw` except at DC and (for
/// even N) Nyquist, which are not doubled. `phase_rad[k] = arg X_k` in rad, so
/// an on-bin `A·cos(2πf t + φ)` reads amplitude `A` and phase `φ` (t = 0 at the
/// first sample).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrum {
    /// Bin frequencies in Hz, ascending from 0.
    pub freq_hz: Vec<f64>,
    /// Amplitude per bin, in the signal's unit (m for displacement).
    pub amplitude: Vec<f64>,
    /// Phase per bin in rad, in (−π, π].
    pub phase_rad: Vec<f64>,
}

/// Two-sided spectrum of the complex orbit `z = x + i·y`.
///
/// Bins sorted from negative to positive frequency, `k = −⌊N/2⌋ ..= ⌈N/2⌉−1`,
/// `freq_hz[k] = k/(N·dt)` in Hz. `amplitude = |Z_k|/Σw` in m: a forward
/// circular whirl `x = r cos ωt, y = r sin ωt` reads `r` at `+ω/2π` and ≈ 0 at
/// `−ω/2π`; a backward whirl the reverse. An elliptical 1X orbit reads its
/// forward and backward circular components (semi-axes `|F| ± |B|`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FullSpectrum {
    /// Bin frequencies in Hz, ascending (negative = backward whirl).
    pub freq_hz: Vec<f64>,
    /// Radius of the circular component per bin, in m.
    pub amplitude: Vec<f64>,
    /// Phase of the circular component at t = 0, in rad.
    pub phase_rad: Vec<f64>,
}

/// Reusable spectrum analyser for records of one length `len`: owns the FFT
/// plan (from one `FftPlanner`), the complex work buffer, the FFT scratch and
/// the last window used.
pub struct SpectrumAnalyzer {
    len: usize,
    fft: Arc<dyn Fft<f64>>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    window_kind: Option<Window>,
    window: Vec<f64>,
    window_sum: f64,
}

impl std::fmt::Debug for SpectrumAnalyzer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrumAnalyzer")
            .field("len", &self.len)
            .field("window", &self.window_kind)
            .finish()
    }
}

impl SpectrumAnalyzer {
    /// Plan an analyser for records of `len` samples (`len >= 2`).
    pub fn new(len: usize) -> AnalysisResult<Self> {
        if len < 2 {
            return Err(AnalysisError::CountOutOfRange {
                field: "len",
                value: len,
                allowed: ">= 2 samples".into(),
            });
        }
        let mut planner = FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(len);
        let scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Ok(Self {
            len,
            fft,
            buffer: vec![Complex::new(0.0, 0.0); len],
            scratch,
            window_kind: None,
            window: vec![0.0; len],
            window_sum: 0.0,
        })
    }

    /// Record length (samples) this analyser was planned for.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: an analyser has at least 2 samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    fn check_len(&self, field: &'static str, data: &[f64]) -> AnalysisResult<()> {
        if data.len() == self.len {
            Ok(())
        } else {
            Err(AnalysisError::CountOutOfRange {
                field,
                value: data.len(),
                allowed: format!("exactly {} samples (analyser length)", self.len),
            })
        }
    }

    fn ensure_window(&mut self, window: Window) {
        if self.window_kind != Some(window) {
            window.fill(&mut self.window);
            self.window_sum = self.window.iter().sum();
            self.window_kind = Some(window);
        }
    }

    /// Window `signal` (after optional mean removal) into the buffer and FFT it.
    fn transform_real(
        &mut self,
        signal: &[f64],
        window: Window,
        detrend: Detrend,
    ) -> AnalysisResult<()> {
        self.check_len("signal.len()", signal)?;
        check_finite("signal", signal)?;
        self.ensure_window(window);
        let offset = match detrend {
            Detrend::None => 0.0,
            Detrend::Mean => signal.iter().sum::<f64>() / self.len as f64,
        };
        for ((b, s), w) in self.buffer.iter_mut().zip(signal).zip(&self.window) {
            *b = Complex::new((s - offset) * w, 0.0);
        }
        self.fft
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        Ok(())
    }

    /// Single-sided amplitude of bin `k` of the current buffer.
    fn single_sided(&self, k: usize) -> (f64, f64) {
        let value = self.buffer[k];
        let is_edge = k == 0 || (self.len.is_multiple_of(2) && k == self.len / 2);
        let scale = if is_edge { 1.0 } else { 2.0 };
        (scale * value.norm() / self.window_sum, value.arg())
    }

    /// Number of single-sided bins, `len/2 + 1`.
    pub fn n_bins(&self) -> usize {
        self.len / 2 + 1
    }

    /// Amplitude-correct single-sided spectrum of `signal` (unit of the signal,
    /// e.g. m) sampled every `dt` seconds, without mean removal.
    /// `signal.len()` must equal [`SpectrumAnalyzer::len`].
    pub fn amplitude_spectrum(
        &mut self,
        signal: &[f64],
        dt: f64,
        window: Window,
    ) -> AnalysisResult<Spectrum> {
        self.amplitude_spectrum_with(signal, dt, window, Detrend::None)
    }

    /// As [`SpectrumAnalyzer::amplitude_spectrum`], with optional mean removal.
    pub fn amplitude_spectrum_with(
        &mut self,
        signal: &[f64],
        dt: f64,
        window: Window,
        detrend: Detrend,
    ) -> AnalysisResult<Spectrum> {
        let mut out = Spectrum::default();
        self.amplitude_spectrum_into(signal, dt, window, detrend, &mut out)?;
        Ok(out)
    }

    /// As [`SpectrumAnalyzer::amplitude_spectrum_with`], writing into `out`
    /// (its vectors are reused, so repeated calls do not allocate).
    pub fn amplitude_spectrum_into(
        &mut self,
        signal: &[f64],
        dt: f64,
        window: Window,
        detrend: Detrend,
        out: &mut Spectrum,
    ) -> AnalysisResult<()> {
        check_dt(dt)?;
        self.transform_real(signal, window, detrend)?;
        let n_bins = self.n_bins();
        let df = 1.0 / (self.len as f64 * dt);
        out.freq_hz.clear();
        out.amplitude.clear();
        out.phase_rad.clear();
        for k in 0..n_bins {
            let (amplitude, phase) = self.single_sided(k);
            out.freq_hz.push(k as f64 * df);
            out.amplitude.push(amplitude);
            out.phase_rad.push(phase);
        }
        Ok(())
    }

    /// Single-sided amplitudes only, written into `out` (length [`SpectrumAnalyzer::n_bins`]).
    fn amplitudes_into(
        &mut self,
        signal: &[f64],
        window: Window,
        out: &mut [f64],
    ) -> AnalysisResult<()> {
        self.transform_real(signal, window, Detrend::None)?;
        for (k, a) in out.iter_mut().enumerate() {
            *a = self.single_sided(k).0;
        }
        Ok(())
    }

    /// Two-sided spectrum of the orbit `z = x + i·y` (x, y in m, `dt` in s),
    /// see [`FullSpectrum`]. Both records must have the analyser's length.
    pub fn full_spectrum(
        &mut self,
        x: &[f64],
        y: &[f64],
        dt: f64,
        window: Window,
    ) -> AnalysisResult<FullSpectrum> {
        check_dt(dt)?;
        self.check_len("x.len()", x)?;
        check_same_len("y", y, "x", x)?;
        check_finite("x", x)?;
        check_finite("y", y)?;
        self.ensure_window(window);
        for (((b, xv), yv), w) in self.buffer.iter_mut().zip(x).zip(y).zip(&self.window) {
            *b = Complex::new(xv * w, yv * w);
        }
        self.fft
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        let n = self.len;
        let half = (n / 2) as isize;
        let df = 1.0 / (n as f64 * dt);
        let mut out = FullSpectrum {
            freq_hz: Vec::with_capacity(n),
            amplitude: Vec::with_capacity(n),
            phase_rad: Vec::with_capacity(n),
        };
        for s in 0..n as isize {
            let k = s - half;
            let index = k.rem_euclid(n as isize) as usize;
            let value = self.buffer[index];
            out.freq_hz.push(k as f64 * df);
            out.amplitude.push(value.norm() / self.window_sum);
            out.phase_rad.push(value.arg());
        }
        Ok(out)
    }
}

/// Amplitude-correct single-sided spectrum of `signal` sampled every `dt` s
/// (plans a one-off [`SpectrumAnalyzer`]; reuse one for repeated records).
pub fn amplitude_spectrum(signal: &[f64], dt: f64, window: Window) -> AnalysisResult<Spectrum> {
    SpectrumAnalyzer::new(signal.len())?.amplitude_spectrum(signal, dt, window)
}

/// Two-sided spectrum of `z = x + i·y` (m), sampled every `dt` s; see [`FullSpectrum`].
pub fn full_spectrum(
    x: &[f64],
    y: &[f64],
    dt: f64,
    window: Window,
) -> AnalysisResult<FullSpectrum> {
    SpectrumAnalyzer::new(x.len())?.full_spectrum(x, y, dt, window)
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn tone(n: usize, dt: f64, amp: f64, f: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| amp * (2.0 * PI * f * i as f64 * dt + phase).cos())
            .collect()
    }

    #[test]
    fn on_bin_amplitude_and_phase_exact_for_every_window() {
        let (n, dt) = (1024, 1e-3);
        let df = 1.0 / (n as f64 * dt);
        let mut analyzer = SpectrumAnalyzer::new(n).unwrap();
        for window in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            for (k, amp, phase) in [
                (37usize, 2.5e-4, 0.7),
                (100, 1.0, -2.0),
                (511 - 7, 3e-3, 3.0),
            ] {
                let signal = tone(n, dt, amp, k as f64 * df, phase);
                let spec = analyzer.amplitude_spectrum(&signal, dt, window).unwrap();
                assert_abs_diff_eq!(spec.freq_hz[k], k as f64 * df, epsilon = 1e-12);
                assert!(
                    (spec.amplitude[k] - amp).abs() <= 1e-12 * amp.max(1.0),
                    "{window:?} k={k}"
                );
                assert_abs_diff_eq!(spec.phase_rad[k], phase, epsilon = 1e-9);
            }
        }
    }

    #[test]
    fn dc_and_nyquist_not_doubled() {
        let (n, dt) = (64, 0.01);
        let signal: Vec<f64> = (0..n)
            .map(|i| 0.3 + 0.2 * if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        for window in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let spec = amplitude_spectrum(&signal, dt, window).unwrap();
            assert_eq!(spec.amplitude.len(), n / 2 + 1);
            assert_abs_diff_eq!(spec.amplitude[0], 0.3, epsilon = 1e-12);
            assert_abs_diff_eq!(spec.amplitude[n / 2], 0.2, epsilon = 1e-12);
            assert_abs_diff_eq!(spec.freq_hz[n / 2], 50.0, epsilon = 1e-12);
            let detrended = SpectrumAnalyzer::new(n)
                .unwrap()
                .amplitude_spectrum_with(&signal, dt, window, Detrend::Mean)
                .unwrap();
            assert!(detrended.amplitude[0] < 1e-12);
        }
    }

    #[test]
    fn odd_length_spectrum() {
        let (n, dt) = (999, 1e-3);
        let df = 1.0 / (n as f64 * dt);
        let signal = tone(n, dt, 0.5, 100.0 * df, 0.1);
        let spec = amplitude_spectrum(&signal, dt, Window::Hann).unwrap();
        assert_eq!(spec.amplitude.len(), 500);
        assert_abs_diff_eq!(spec.amplitude[100], 0.5, epsilon = 1e-12);
    }

    /// Off-bin reading: worst case at half a bin. Measured reading/true:
    /// rectangular 0.6366 (−3.92 dB), Hann 0.8488 (−1.42 dB), flat-top 0.99888
    /// (error 1.12e-3 at exactly 0.5 bin; < 1e-3 up to 0.45 bin).
    #[test]
    fn off_bin_scalloping() {
        let (n, dt) = (4096, 1e-3);
        let df = 1.0 / (n as f64 * dt);
        let mut analyzer = SpectrumAnalyzer::new(n).unwrap();
        let mut worst = [0.0f64; 3];
        for (w_index, window) in [Window::Rectangular, Window::Hann, Window::FlatTop]
            .into_iter()
            .enumerate()
        {
            for step in 0..=10 {
                let frac = step as f64 / 20.0; // 0 ..= 0.5 bin
                let signal = tone(n, dt, 1.0, (300.0 + frac) * df, 0.3);
                let spec = analyzer.amplitude_spectrum(&signal, dt, window).unwrap();
                let reading = spec.amplitude[300];
                worst[w_index] = worst[w_index].max((1.0 - reading).abs());
                if window == Window::FlatTop && frac <= 0.45 {
                    assert!(
                        (1.0 - reading).abs() < 1e-3,
                        "flat-top at {frac} bin reads {reading}"
                    );
                }
                let predicted = window.amplitude_response(frac);
                assert!(
                    (reading - predicted).abs() < 2e-3,
                    "{window:?} frac={frac} {reading} vs {predicted}"
                );
            }
        }
        assert_abs_diff_eq!(Window::Hann.scalloping_loss_db(), -1.4236, epsilon = 1e-3);
        assert_abs_diff_eq!(
            Window::Rectangular.scalloping_loss_db(),
            -3.9224,
            epsilon = 1e-3
        );
        assert!(Window::FlatTop.scalloping_loss_db().abs() < 0.01);
        assert!(
            worst[2] < 1.13e-3,
            "flat-top worst off-bin error {}",
            worst[2]
        );
        assert_abs_diff_eq!(worst[1], 1.0 - 0.8488, epsilon = 2e-3);
        assert_abs_diff_eq!(worst[0], 1.0 - 2.0 / PI, epsilon = 2e-3);
    }

    #[test]
    fn two_tone_dominant_frequencies() {
        let (n, dt) = (2048, 1.0 / 2048.0); // df = 1 Hz
        let (f1, a1, f2, a2) = (123.37, 1.0, 311.81, 0.4);
        let signal: Vec<f64> = tone(n, dt, a1, f1, 0.2)
            .iter()
            .zip(tone(n, dt, a2, f2, -1.0))
            .map(|(a, b)| a + b)
            .collect();
        let mut analyzer = SpectrumAnalyzer::new(n).unwrap();
        // Rectangular: the other tone's 1/d sidelobes limit it to ~3e-3 bin, 5e-3 in amplitude.
        for (window, tol_bin, tol_amp) in [
            (Window::Rectangular, 5e-3, 1e-2),
            (Window::Hann, 1e-3, 1e-3),
            (Window::FlatTop, 1e-3, 1e-3),
        ] {
            let spec = analyzer.amplitude_spectrum(&signal, dt, window).unwrap();
            let peaks = dominant_frequencies_windowed(&spec, 2, 10.0, window);
            assert_eq!(peaks.len(), 2);
            assert!(
                (peaks[0].freq_hz - f1).abs() < tol_bin,
                "{window:?} {:?}",
                peaks
            );
            assert!(
                (peaks[1].freq_hz - f2).abs() < tol_bin,
                "{window:?} {:?}",
                peaks
            );
            assert!(
                (peaks[0].amplitude - a1).abs() < tol_amp * a1,
                "{window:?} {:?}",
                peaks
            );
            assert!(
                (peaks[1].amplitude - a2).abs() < tol_amp * a2,
                "{window:?} {:?}",
                peaks
            );
            eprintln!("two-tone {window:?}: {peaks:?}");
        }
        // Plain log-parabolic refinement with Hann: bias a few 1e-3..1e-2 bin.
        let spec = analyzer
            .amplitude_spectrum(&signal, dt, Window::Hann)
            .unwrap();
        let peaks = dominant_frequencies(&spec, 2, 10.0);
        eprintln!("two-tone log-parabolic Hann: {peaks:?}");
        assert!(
            (peaks[0].freq_hz - f1).abs() < 0.02 && (peaks[1].freq_hz - f2).abs() < 0.02,
            "{peaks:?}"
        );
        // Separation: asking for 3 peaks with 10 Hz spacing does not return a sidelobe next to f1.
        let many = dominant_frequencies(&spec, 3, 10.0);
        for pair in many.windows(2) {
            assert!(pair[0].amplitude >= pair[1].amplitude);
        }
        assert!(many.iter().skip(1).all(|p| (p.freq_hz - f1).abs() >= 10.0));
    }

    #[test]
    fn full_spectrum_separates_whirl_direction() {
        let (n, dt) = (1000, 1e-3);
        let f = 25.0; // on bin (df = 1 Hz)
        let r = 2e-4;
        let t = |i: usize| i as f64 * dt;
        let xf: Vec<f64> = (0..n).map(|i| r * (2.0 * PI * f * t(i)).cos()).collect();
        let yf: Vec<f64> = (0..n).map(|i| r * (2.0 * PI * f * t(i)).sin()).collect();
        let yb: Vec<f64> = yf.iter().map(|v| -v).collect();
        let mut analyzer = SpectrumAnalyzer::new(n).unwrap();
        for window in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let fwd = analyzer.full_spectrum(&xf, &yf, dt, window).unwrap();
            let bwd = analyzer.full_spectrum(&xf, &yb, dt, window).unwrap();
            assert!(fwd.freq_hz.windows(2).all(|w| w[0] < w[1]));
            let pos = fwd
                .freq_hz
                .iter()
                .position(|v| (v - f).abs() < 1e-9)
                .unwrap();
            let neg = fwd
                .freq_hz
                .iter()
                .position(|v| (v + f).abs() < 1e-9)
                .unwrap();
            assert_abs_diff_eq!(fwd.amplitude[pos], r, epsilon = 1e-15);
            assert!(fwd.amplitude[neg] < 1e-12 * r);
            assert_abs_diff_eq!(bwd.amplitude[neg], r, epsilon = 1e-15);
            assert!(bwd.amplitude[pos] < 1e-12 * r);
        }
        // Ellipse: semi-axes a = 3, b = 1 (forward) → |F| = 2, |B| = 1.
        let xe: Vec<f64> = (0..n).map(|i| 3.0 * (2.0 * PI * f * t(i)).cos()).collect();
        let ye: Vec<f64> = (0..n).map(|i| 1.0 * (2.0 * PI * f * t(i)).sin()).collect();
        let fs = full_spectrum(&xe, &ye, dt, Window::Hann).unwrap();
        let pos = fs
            .freq_hz
            .iter()
            .position(|v| (v - f).abs() < 1e-9)
            .unwrap();
        let neg = fs
            .freq_hz
            .iter()
            .position(|v| (v + f).abs() < 1e-9)
            .unwrap();
        assert_abs_diff_eq!(fs.amplitude[pos], 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(fs.amplitude[neg], 1.0, epsilon = 1e-12);
    }

    #[test]
    fn order_fit_exact_off_bin() {
        let (n, dt) = (1500, 1.0 / 1000.0);
        let omega: f64 = 2.0 * PI * 17.3171; // 17.3171 Hz: not on a 0.667 Hz bin
        let speed = vec![omega; n];
        let signal: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                1e-5 + 3e-4 * (omega * t + 0.9).cos()
                    + 7e-5 * (2.0 * omega * t - 2.1).cos()
                    + 2e-5 * (3.5 * omega * t + 0.3).cos()
            })
            .collect();
        let lines = order_amplitudes(&signal, &speed, dt, &[0.0, 1.0, 2.0, 3.5]).unwrap();
        assert_abs_diff_eq!(lines[0].amplitude, 1e-5, epsilon = 1e-15);
        assert_abs_diff_eq!(lines[1].amplitude, 3e-4, epsilon = 1e-15);
        assert_abs_diff_eq!(lines[1].phase_rad, 0.9, epsilon = 1e-10);
        assert_abs_diff_eq!(lines[2].amplitude, 7e-5, epsilon = 1e-15);
        assert_abs_diff_eq!(lines[2].phase_rad, -2.1, epsilon = 1e-9);
        assert_abs_diff_eq!(lines[3].amplitude, 2e-5, epsilon = 1e-15);
        // Shaft-angle reference is identical for a constant speed.
        let by_angle = order_amplitudes_with(
            &signal,
            &speed,
            dt,
            &[0.0, 1.0, 2.0, 3.5],
            PhaseReference::ShaftAngle,
        )
        .unwrap();
        assert_abs_diff_eq!(by_angle[1].amplitude, 3e-4, epsilon = 1e-15);
        // Leaving an order out of a short window biases the others (that is why the fit is joint).
        let partial = order_amplitudes(&signal, &speed, dt, &[1.0]).unwrap();
        eprintln!(
            "order fit: 1X alone reads {:e} (true 3e-4)",
            partial[0].amplitude
        );
        // Duplicate orders are reported, not solved.
        assert!(matches!(
            order_amplitudes(&signal, &speed, dt, &[1.0, 1.0]),
            Err(AnalysisError::SingularFit { .. })
        ));
        assert!(matches!(
            order_amplitudes(&signal, &vec![0.0; n], dt, &[1.0]),
            Err(AnalysisError::OutOfRange {
                field: "mean(speed)",
                ..
            })
        ));
    }

    /// Linear run-up 10 → 40 Hz shaft speed in 4 s, 1X and 2X locked to the
    /// shaft angle: order tracking reads both on their order bins.
    #[test]
    fn order_tracking_linear_run_up() {
        let dt = 1.0 / 5000.0;
        let n = 20_010;
        let (w0, alpha) = (2.0 * PI * 10.0, 2.0 * PI * 7.5); // rad/s, rad/s²
        let speed: Vec<f64> = (0..n).map(|i| w0 + alpha * i as f64 * dt).collect();
        let theta = |t: f64| w0 * t + 0.5 * alpha * t * t;
        let signal: Vec<f64> = (0..n)
            .map(|i| {
                let th = theta(i as f64 * dt);
                2e-4 * (th + 0.4).cos() + 5e-5 * (2.0 * th - 1.2).cos()
            })
            .collect();
        let spec = order_tracking(&signal, &speed, dt, 32, Window::Rectangular).unwrap();
        assert_eq!(spec.revolutions, 100); // θ_end/2π = 10·4 + 0.5·7.5·16 = 100 (just under, minus one dt)
        let one = spec.line(1.0).unwrap();
        let two = spec.line(2.0).unwrap();
        assert_abs_diff_eq!(one.order, 1.0, epsilon = 1e-12);
        // Measured: relative amplitude errors ~1e-11 (1X) and ~1e-9 (2X), phases within 1e-11 rad.
        assert!((one.amplitude - 2e-4).abs() < 2e-4 * 1e-6, "{one:?}");
        assert!((two.amplitude - 5e-5).abs() < 5e-5 * 1e-6, "{two:?}");
        assert_abs_diff_eq!(one.phase_rad, 0.4, epsilon = 1e-6);
        assert_abs_diff_eq!(two.phase_rad, -1.2, epsilon = 1e-6);
        eprintln!("order tracking: {one:?} {two:?}");
        // A plain FFT of the run-up smears the 1X over 10..40 Hz: its peak is far below 2e-4.
        let plain = amplitude_spectrum(&signal, dt, Window::Rectangular).unwrap();
        let plain_max = plain.amplitude.iter().cloned().fold(0.0, f64::max);
        eprintln!("plain FFT peak over the run-up: {plain_max:e} (1X amplitude 2e-4)");
        assert!(plain_max < 0.3 * 2e-4, "plain FFT peak {plain_max}");
    }

    #[test]
    fn waterfall_follows_chirp() {
        let dt = 1.0 / 2000.0;
        let n = 8000; // 4 s
        let (f0, rate) = (50.0, 100.0); // f(t) = 50 + 100 t Hz
        let signal: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                (2.0 * PI * (f0 * t + 0.5 * rate * t * t)).cos()
            })
            .collect();
        let wf = waterfall(&signal, dt, 256, 128, Window::Hann).unwrap();
        assert_eq!(wf.time_s.len(), 1 + (n - 256) / 128);
        assert_eq!(wf.amplitude.len(), wf.time_s.len() * wf.n_bins());
        let df = wf.freq_hz[1];
        for (s, t) in wf.time_s.iter().enumerate() {
            let row = wf.row(s).unwrap();
            let k = (0..row.len())
                .max_by(|a, b| row[*a].total_cmp(&row[*b]))
                .unwrap();
            let expected = f0 + rate * t;
            assert!(
                (wf.freq_hz[k] - expected).abs() <= df,
                "segment {s}: {} vs {expected}",
                wf.freq_hz[k]
            );
        }
        assert!(waterfall(&signal, dt, 256, 256, Window::Hann).is_err());
    }

    #[test]
    fn bad_input_is_reported() {
        assert!(matches!(
            amplitude_spectrum(&[1.0], 0.1, Window::Hann),
            Err(AnalysisError::CountOutOfRange { .. })
        ));
        assert!(matches!(
            amplitude_spectrum(&[1.0, 2.0], 0.0, Window::Hann),
            Err(AnalysisError::OutOfRange { field: "dt", .. })
        ));
        assert!(matches!(
            amplitude_spectrum(&[1.0, f64::NAN], 0.1, Window::Hann),
            Err(AnalysisError::NonFinite { index: 1, .. })
        ));
        let mut analyzer = SpectrumAnalyzer::new(8).unwrap();
        assert!(analyzer
            .amplitude_spectrum(&[0.0; 9], 0.1, Window::Hann)
            .is_err());
        assert!(full_spectrum(&[0.0; 8], &[0.0; 7], 0.1, Window::Hann).is_err());
        let message = AnalysisError::OutOfRange {
            field: "dt",
            value: -1.0,
            allowed: "finite and > 0 s".into(),
        }
        .to_string();
        assert_eq!(message, "dt = -1 is out of range: allowed finite and > 0 s");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn on_bin_tone_reads_its_amplitude(
            n in 16usize..300, k_frac in 0.2f64..0.8, amp in 1e-6f64..10.0, phase in -3.0f64..3.0,
        ) {
            let k = ((n / 2) as f64 * k_frac).round() as usize;
            let dt = 1e-3;
            let df = 1.0 / (n as f64 * dt);
            let signal = tone(n, dt, amp, k as f64 * df, phase);
            let spec = amplitude_spectrum(&signal, dt, Window::Hann).unwrap();
            prop_assume!(k >= 2 && k + 2 <= n / 2);
            prop_assert!((spec.amplitude[k] - amp).abs() <= 1e-11 * amp);
        }
    }
}
