//! Online indicators of a probe stream, sample by sample, over a sliding window evaluated every
//! hop: order tracking of the orbit `z = x + iy` against the measured speed (the forward ½X,
//! 1X, 2X, 3X and the backward 1X components), the non-synchronous rest, and the residual of a
//! twin running in lockstep. Memory is the window, whatever the stream's length.
//!
//! # Order tracking
//!
//! The disc angle `φ` is the trapezoidal integral of the measured speed. Over the window's
//! samples `j`, with Hann weights `w_j`, the component of order `k` is
//! `A_k = Σ w_j (z_j − z̄) e^{−ikφ_j} / Σ w_j` (`z̄` the weighted mean, the probes' offset): for
//! `z = A e^{ikφ}` over many revolutions `A_k = A`, and the components of other orders average out
//! (the Hann window's leakage falls as the window holds more revolutions). `k = 1` is the forward
//! 1X whirl, `k = −1` the backward one. What the orders do not explain is
//! `sqrt(max(var_w(z) − Σ_k |A_k|², 0))` (m RMS).

use serde::Serialize;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// The window and the hop of [`OnlineAnalyzer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineConfig {
    /// Window length \[s\] (> 0).
    pub window_s: f64,
    /// Time between two evaluations \[s\] (> 0, at most the window).
    pub hop_s: f64,
    /// The ratios to the 1X are 0 while the 1X amplitude is below this \[m\] (≥ 0): a ratio to a
    /// 1X in the noise (at rest, at low speed) means nothing.
    pub one_x_floor_m: f64,
    /// How long the probes' 1X against the twin's is learned, over windows where both are at
    /// or above the floor, before the 1X drifts are reported \[s\] (> 0).
    pub baseline_s: f64,
}

impl Default for OnlineConfig {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            hop_s: 0.02,
            one_x_floor_m: 0.0,
            baseline_s: 1.0,
        }
    }
}

/// The indicators of one window.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Indicators {
    /// Time of the window's last sample \[s\] (the stream's time base).
    pub t: f64,
    /// Mean measured speed over the window [rad/s].
    pub speed_rad_s: f64,
    /// Forward 1X amplitude `|A_1|` \[m\].
    pub one_x_m: f64,
    /// Its phase `arg A_1` \[rad\] (against `φ = 0` at the stream's first sample).
    pub one_x_phase_rad: f64,
    /// Backward 1X amplitude `|A_−1|` \[m\].
    pub backward_1x_m: f64,
    /// `|A_½| / |A_1|` \[-\].
    pub half_x_ratio: f64,
    /// `|A_2| / |A_1|` \[-\].
    pub two_x_ratio: f64,
    /// `|A_3| / |A_1|` \[-\].
    pub three_x_ratio: f64,
    /// `|A_−1| / |A_1|`: above 1 the orbit whirls backward \[-\].
    pub backward_ratio: f64,
    /// What the orders ½, ±1, 2, 3 do not explain, RMS \[m\].
    pub non_synchronous_m: f64,
    /// RMS of the residual (measured − twin, each less its window mean) over the window \[m\].
    pub residual_rms_m: f64,
    /// Largest residual over the last hop \[m\].
    pub residual_peak_m: f64,
    /// The twin's forward 1X amplitude \[m\] (of the probes less the residual: the twin's orbit).
    pub twin_one_x_m: f64,
    /// Its phase \[rad\].
    pub twin_one_x_phase_rad: f64,
    /// 1X amplitude drift: `| (|A_1|/|A_1 twin|) / baseline − 1 |` \[-\], where the baseline is
    /// the mean ratio over the first `baseline_s` of windows with both 1X at or above the floor;
    /// 0 until then and while either is below the floor.
    pub one_x_amplitude_drift: f64,
    /// 1X phase drift: `|arg A_1 − arg A_1 twin − baseline|`, wrapped to [0, π] \[rad\], the
    /// baseline the circular mean over the same windows; 0 as the amplitude drift is.
    pub one_x_phase_drift_rad: f64,
    /// Impact indicator: the largest probe acceleration `|Δ²z|/dt²` over the last hop divided by
    /// its RMS over the window \[-\]. A smooth orbit stays near 1–2 (1 for a circular whirl); a
    /// contact's impulse makes it jump (13.6 at the bench's first rub-screw contact).
    pub impact_crest: f64,
}

/// One sample in the window.
#[derive(Debug, Clone, Copy)]
struct Slot {
    speed: f64,
    /// e^{iφ/2} (the ½X reference; its square is e^{iφ}).
    half: (f64, f64),
    z: (f64, f64),
    residual: (f64, f64),
    /// |Δ²z|/dt² \[m/s²\] (0 for the stream's first two samples).
    accel: f64,
}

/// The sliding window of a probe stream and its indicators.
#[derive(Debug, Clone)]
pub struct OnlineAnalyzer {
    dt: f64,
    capacity: usize,
    hop: usize,
    window: VecDeque<Slot>,
    since_hop: usize,
    hop_peak: f64,
    phase: f64,
    /// The previous sample's time \[s\] and speed [rad/s].
    prev: Option<(f64, f64)>,
    /// The two previous positions, for the acceleration.
    /// (t \[s\], x \[m\], y \[m\]).
    prev_z: [Option<(f64, f64, f64)>; 2],
    hop_accel: f64,
    weights: Vec<f64>,
    floor: f64,
    baseline: Baseline,
    /// The full spectrum's transform (planned at its first use) and its buffer.
    fft: Option<Planned>,
    fft_buffer: Vec<rustfft::num_complex::Complex<f64>>,
}

impl FullSpectrum {
    /// Its `n` strongest lines at positive frequencies and at negative ones, strongest first:
    /// (f \[Hz\], amplitude \[m\]). A line is a local maximum within 60 dB of the strongest, its
    /// frequency and amplitude refined from its bin and its larger neighbour (the window's bins
    /// are 1/window apart: a line between two bins reads up to 15 % low on either).
    pub fn lines(&self, n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let a = &self.amplitude_m;
        let top = a.iter().fold(0.0f64, |m, &v| m.max(v));
        let df = match self.freq_hz.as_slice() {
            [f0, f1, ..] => f1 - f0,
            _ => 0.0,
        };
        let mut peaks: Vec<[f64; 2]> = (1..a.len().saturating_sub(1))
            .filter(|&k| {
                a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] > 1e-3 * top && self.freq_hz[k] != 0.0
            })
            .map(|k| {
                // Grandke's interpolation for the Hann window: from the larger neighbour's ratio
                // α, the offset δ = ±(2α − 1)/(α + 1) bins, and the window's response
                // sinc(δ)/(1 − δ²) at it; exact for a lone tone.
                let (right, ratio) = if a[k + 1] >= a[k - 1] {
                    (1.0, a[k + 1] / a[k])
                } else {
                    (-1.0, a[k - 1] / a[k])
                };
                let d = right * ((2.0 * ratio - 1.0) / (ratio + 1.0)).clamp(0.0, 0.5);
                let response = if d == 0.0 {
                    1.0
                } else {
                    (PI * d).sin() / (PI * d) / (1.0 - d * d)
                };
                [self.freq_hz[k] + d * df, a[k] / response]
            })
            .collect();
        peaks.sort_by(|p, q| q[1].total_cmp(&p[1]));
        let pick = |forward: bool| {
            peaks
                .iter()
                .filter(|p| (p[0] > 0.0) == forward)
                .take(n)
                .copied()
                .collect()
        };
        (pick(true), pick(false))
    }
}

/// A planned transform (its own `Debug`: rustfft's has none).
#[derive(Clone)]
struct Planned(std::sync::Arc<dyn rustfft::Fft<f64>>);

impl std::fmt::Debug for Planned {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fft({})", self.0.len())
    }
}

/// The full spectrum of the window: the Hann-weighted transform of the orbit `z = x + iy` (less its
/// weighted mean), scaled so that a circular whirl `A e^{i 2π f t}` at a bin's frequency gives `A`
/// at `f` (forward whirl at f > 0, backward at f < 0).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FullSpectrum {
    /// Time of the window's last sample \[s\].
    pub t: f64,
    /// The bins' frequencies, from −f_max to f_max \[Hz\] (the window's resolution, 1/window).
    pub freq_hz: Vec<f64>,
    /// The amplitude at each \[m\].
    pub amplitude_m: Vec<f64>,
}

/// The 1X of the probes against the twin's, learned over the first windows where both are at or
/// above the floor.
#[derive(Debug, Clone, Default)]
struct Baseline {
    needed_s: f64,
    seen_s: f64,
    ratio_sum: f64,
    phasor_sum: (f64, f64),
    windows: u64,
    /// The mean ratio and the mean phase difference, once learned.
    learned: Option<(f64, f64)>,
}

impl Baseline {
    /// Takes a window's 1X ratio and phase difference over `hop_s`; returns the drifts once
    /// learned (amplitude \[-\], phase \[rad\]).
    fn update(&mut self, ratio: f64, phase: f64, hop_s: f64) -> Option<(f64, f64)> {
        let Some((r0, p0)) = self.learned else {
            self.ratio_sum += ratio;
            self.phasor_sum.0 += phase.cos();
            self.phasor_sum.1 += phase.sin();
            self.windows += 1;
            self.seen_s += hop_s;
            if self.seen_s >= self.needed_s {
                self.learned = Some((
                    self.ratio_sum / self.windows as f64,
                    self.phasor_sum.1.atan2(self.phasor_sum.0),
                ));
            }
            return None;
        };
        let d = phase - p0;
        Some(((ratio / r0 - 1.0).abs(), d.sin().atan2(d.cos()).abs()))
    }
}

impl OnlineAnalyzer {
    /// The analyzer of a stream sampled every `dt` \[s\]; `None` when `dt`, the window or the hop
    /// is not positive and finite, or the hop is longer than the window, or the window holds fewer
    /// than 16 samples, or the floor is negative, or the baseline is not positive and finite.
    pub fn new(dt: f64, config: OnlineConfig) -> Option<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(dt)
            && ok(config.window_s)
            && ok(config.hop_s)
            && config.hop_s <= config.window_s
            && config.one_x_floor_m >= 0.0)
        {
            return None;
        }
        let capacity = (config.window_s / dt).round() as usize;
        if capacity < 16 || !ok(config.baseline_s) {
            return None;
        }
        let hop = ((config.hop_s / dt).round() as usize).clamp(1, capacity);
        let weights = (0..capacity)
            .map(|j| 0.5 - 0.5 * (2.0 * PI * (j as f64 + 0.5) / capacity as f64).cos())
            .collect();
        Some(Self {
            dt,
            capacity,
            hop,
            window: VecDeque::with_capacity(capacity),
            since_hop: 0,
            hop_peak: 0.0,
            phase: 0.0,
            prev: None,
            prev_z: [None, None],
            hop_accel: 0.0,
            weights,
            floor: config.one_x_floor_m,
            baseline: Baseline {
                needed_s: config.baseline_s,
                ..Baseline::default()
            },
            fft: None,
            fft_buffer: Vec::new(),
        })
    }

    /// Samples per window.
    pub fn window_samples(&self) -> usize {
        self.capacity
    }

    /// The stream's sampling interval \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Takes the next sample: time `t` \[s\] (increasing; a gap in the stream is allowed, the disc
    /// angle integrates over it), probe position `x`, `y` \[m\], speed [rad/s] and the residual
    /// measured − twin \[m\]. Returns the window's indicators at every hop once the window
    /// is full.
    pub fn push(
        &mut self,
        t: f64,
        x: f64,
        y: f64,
        speed: f64,
        residual: (f64, f64),
    ) -> Option<Indicators> {
        // φ over the actual step: a sample lost on the way does not shift the orders' phase.
        if let Some((t_prev, w_prev)) = self.prev {
            self.phase += 0.5 * (w_prev + speed) * (t - t_prev);
        }
        self.prev = Some((t, speed));
        let half = (0.5 * self.phase).sin_cos();
        // Over two steps of the stream's own interval only: across a gap (a sample lost or
        // dropped) the second difference is no acceleration.
        let accel = match self.prev_z {
            [Some(a), Some(b)] if t - b.0 < 1.5 * self.dt && b.0 - a.0 < 1.5 * self.dt => {
                let (h, k) = (x - 2.0 * b.1 + a.1, y - 2.0 * b.2 + a.2);
                h.hypot(k) / (self.dt * self.dt)
            }
            _ => 0.0,
        };
        self.prev_z = [self.prev_z[1], Some((t, x, y))];
        self.hop_accel = self.hop_accel.max(accel);
        if self.window.len() == self.capacity {
            self.window.pop_front();
        }
        self.window.push_back(Slot {
            speed,
            half: (half.1, half.0),
            z: (x, y),
            residual,
            accel,
        });
        self.hop_peak = self.hop_peak.max(residual.0.hypot(residual.1));
        self.since_hop += 1;
        if self.since_hop < self.hop || self.window.len() < self.capacity {
            return None;
        }
        self.since_hop = 0;
        let peak = std::mem::take(&mut self.hop_peak);
        let accel_peak = std::mem::take(&mut self.hop_accel);
        let mut ind = self.evaluate(t, peak, accel_peak);
        let floor = self.floor.max(f64::MIN_POSITIVE);
        if ind.one_x_m >= floor && ind.twin_one_x_m >= floor {
            let phase = ind.one_x_phase_rad - ind.twin_one_x_phase_rad;
            let hop_s = self.hop as f64 * self.dt;
            if let Some((amplitude, phase)) =
                self.baseline
                    .update(ind.one_x_m / ind.twin_one_x_m, phase, hop_s)
            {
                ind.one_x_amplitude_drift = amplitude;
                ind.one_x_phase_drift_rad = phase;
            }
        }
        Some(ind)
    }

    /// The indicators of the window as it stands, once it is full (between hops: at the end of
    /// a stream); `None` before.
    pub fn indicators_now(&self) -> Option<Indicators> {
        let t = self.prev?.0;
        (self.window.len() == self.capacity)
            .then(|| self.evaluate(t, self.hop_peak, self.hop_accel))
    }

    /// The full spectrum of the window from −`max_hz` to `max_hz` (at most the Nyquist
    /// frequency), once the window is full; `None` before or when `max_hz` is not positive.
    pub fn full_spectrum(&mut self, max_hz: f64) -> Option<FullSpectrum> {
        use rustfft::num_complex::Complex;
        let n = self.capacity;
        if self.window.len() < n || max_hz.is_nan() || max_hz <= 0.0 {
            return None;
        }
        let fft = self
            .fft
            .get_or_insert_with(|| Planned(rustfft::FftPlanner::new().plan_fft_forward(n)))
            .0
            .clone();
        let sw: f64 = self.weights.iter().sum();
        let mean = self
            .window
            .iter()
            .zip(&self.weights)
            .fold((0.0, 0.0), |m, (s, &w)| (m.0 + w * s.z.0, m.1 + w * s.z.1));
        let mean = (mean.0 / sw, mean.1 / sw);
        self.fft_buffer.clear();
        self.fft_buffer.extend(
            self.window
                .iter()
                .zip(&self.weights)
                .map(|(s, &w)| Complex::new(w * (s.z.0 - mean.0), w * (s.z.1 - mean.1))),
        );
        fft.process(&mut self.fft_buffer);
        let df = 1.0 / (n as f64 * self.dt);
        let k_max = ((max_hz / df).floor() as usize).min((n - 1) / 2);
        let t = self.prev.map_or(0.0, |p| p.0);
        let mut out = FullSpectrum {
            t,
            freq_hz: Vec::with_capacity(2 * k_max + 1),
            amplitude_m: Vec::with_capacity(2 * k_max + 1),
        };
        for k in -(k_max as isize)..=(k_max as isize) {
            let bin = k.rem_euclid(n as isize) as usize;
            out.freq_hz.push(k as f64 * df);
            out.amplitude_m.push(self.fft_buffer[bin].norm() / sw);
        }
        Some(out)
    }

    fn evaluate(&self, t: f64, residual_peak: f64, accel_peak: f64) -> Indicators {
        type C = (f64, f64);
        let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let conj = |a: C| (a.0, -a.1);
        let norm = |a: C| a.0.hypot(a.1);
        let (mut sw, mut mean, mut rmean, mut speed) = (0.0, (0.0, 0.0), (0.0, 0.0), 0.0);
        let mut rmean_w = (0.0, 0.0);
        for (s, &w) in self.window.iter().zip(&self.weights) {
            sw += w;
            mean.0 += w * s.z.0;
            mean.1 += w * s.z.1;
            rmean.0 += s.residual.0;
            rmean.1 += s.residual.1;
            rmean_w.0 += w * s.residual.0;
            rmean_w.1 += w * s.residual.1;
            speed += s.speed;
        }
        let n = self.window.len() as f64;
        let mean = (mean.0 / sw, mean.1 / sw);
        let rmean = (rmean.0 / n, rmean.1 / n);
        let rmean_w = (rmean_w.0 / sw, rmean_w.1 / sw);
        // The residual's forward 1X (the twin's is the probes' less it: the orders are linear).
        let mut residual_one = (0.0, 0.0);
        // Orders ½, 1, 2, 3 (forward) and −1 (backward).
        let mut acc = [(0.0, 0.0); 5];
        let (mut var, mut rvar, mut avar) = (0.0, 0.0, 0.0);
        for (s, &w) in self.window.iter().zip(&self.weights) {
            let d = (s.z.0 - mean.0, s.z.1 - mean.1);
            var += w * (d.0 * d.0 + d.1 * d.1);
            let r = (s.residual.0 - rmean.0, s.residual.1 - rmean.1);
            rvar += r.0 * r.0 + r.1 * r.1;
            avar += s.accel * s.accel;
            let e_half = s.half;
            let e1 = mul(e_half, e_half);
            let e2 = mul(e1, e1);
            let e3 = mul(e2, e1);
            for (a, e) in acc
                .iter_mut()
                .zip([conj(e_half), conj(e1), conj(e2), conj(e3), e1])
            {
                let p = mul(d, e);
                a.0 += w * p.0;
                a.1 += w * p.1;
            }
            let p = mul(
                (s.residual.0 - rmean_w.0, s.residual.1 - rmean_w.1),
                conj(e1),
            );
            residual_one.0 += w * p.0;
            residual_one.1 += w * p.1;
        }
        let twin_one = (acc[1].0 - residual_one.0, acc[1].1 - residual_one.1);
        let amp = |k: usize| norm((acc[k].0 / sw, acc[k].1 / sw));
        let one = amp(1);
        let ratio = |v: f64| {
            if one > 0.0 && one >= self.floor {
                v / one
            } else {
                0.0
            }
        };
        let explained: f64 = (0..5).map(|k| amp(k).powi(2)).sum();
        Indicators {
            t,
            speed_rad_s: speed / n,
            one_x_m: one,
            one_x_phase_rad: acc[1].1.atan2(acc[1].0),
            backward_1x_m: amp(4),
            half_x_ratio: ratio(amp(0)),
            two_x_ratio: ratio(amp(2)),
            three_x_ratio: ratio(amp(3)),
            backward_ratio: ratio(amp(4)),
            non_synchronous_m: (var / sw - explained).max(0.0).sqrt(),
            twin_one_x_m: norm((twin_one.0 / sw, twin_one.1 / sw)),
            twin_one_x_phase_rad: twin_one.1.atan2(twin_one.0),
            one_x_amplitude_drift: 0.0,
            one_x_phase_drift_rad: 0.0,
            residual_rms_m: (rvar / n).sqrt(),
            residual_peak_m: residual_peak,
            impact_crest: {
                let rms = (avar / n).sqrt();
                if rms > 0.0 {
                    accel_peak / rms
                } else {
                    0.0
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic orbit of known orders at a varying speed: the indicators give them back.
    #[test]
    fn orders_of_a_known_orbit_come_back() {
        let dt = 1e-4;
        let mut a = OnlineAnalyzer::new(dt, OnlineConfig::default()).unwrap();
        let (mut phase, mut last) = (0.0f64, None);
        let speed = |t: f64| 100.0 + 20.0 * t; // rad/s, a slow run-up
        let mut prev = speed(0.0);
        for i in 0..20_000 {
            let t = i as f64 * dt;
            let w = speed(t);
            if i > 0 {
                phase += 0.5 * (prev + w) * dt;
            }
            prev = w;
            // 100 µm forward 1X at 0.3 rad, 20 µm 2X, 10 µm ½X, 5 µm backward 1X, offset (50, −30) µm
            let z = |amp: f64, k: f64, p0: f64| {
                let a = k * phase + p0;
                (amp * a.cos(), amp * a.sin())
            };
            let parts = [
                z(100e-6, 1.0, 0.3),
                z(20e-6, 2.0, 1.0),
                z(10e-6, 0.5, -0.4),
                z(5e-6, -1.0, 0.2),
            ];
            let x = 50e-6 + parts.iter().map(|p| p.0).sum::<f64>();
            let y = -30e-6 + parts.iter().map(|p| p.1).sum::<f64>();
            if let Some(ind) = a.push(t, x, y, w, (0.0, 0.0)) {
                last = Some(ind);
            }
        }
        let ind = last.unwrap();
        println!("{ind:?}");
        let rel = |v: f64, want: f64| (v / want - 1.0).abs();
        // measured: 1X 2.3e-4, 2X 6e-4, ½X 0.019 (its period is two revolutions: leakage over the
        // window's 10.7), backward 1e-4 relative; 3X 1.1e-5; the rest 2.1 µm; phase 5.6e-5 rad
        assert!(rel(ind.one_x_m, 100e-6) < 2e-3, "{}", ind.one_x_m);
        assert!(
            (ind.one_x_phase_rad - 0.3).abs() < 5e-4,
            "{}",
            ind.one_x_phase_rad
        );
        assert!(rel(ind.two_x_ratio, 0.2) < 5e-3, "{}", ind.two_x_ratio);
        assert!(rel(ind.half_x_ratio, 0.1) < 0.05, "{}", ind.half_x_ratio);
        assert!(
            rel(ind.backward_ratio, 0.05) < 2e-3,
            "{}",
            ind.backward_ratio
        );
        assert!(ind.three_x_ratio < 1e-4, "{}", ind.three_x_ratio);
        assert!(ind.non_synchronous_m < 5e-6, "{}", ind.non_synchronous_m);
        // a smooth orbit: the acceleration's peak over a hop near its RMS (measured 1.53)
        assert!(
            ind.impact_crest > 1.0 && ind.impact_crest < 2.0,
            "{}",
            ind.impact_crest
        );
    }

    /// The probes' 1X against a twin's: the twin's 1X comes back from the residual, the baseline
    /// learns their ratio (1.1) and phase difference (0.2 rad), and a later change of either is
    /// reported as a drift from it.
    #[test]
    fn one_x_drift_from_the_learned_baseline() {
        let dt = 1e-4;
        let config = OnlineConfig {
            one_x_floor_m: 10e-6,
            baseline_s: 1.0,
            ..OnlineConfig::default()
        };
        let mut a = OnlineAnalyzer::new(dt, config).unwrap();
        let w = 150.0; // rad/s
        let mut by_time = Vec::new();
        for i in 0..60_000 {
            let t = i as f64 * dt;
            let phi = w * t;
            let twin = (100e-6 * (phi + 0.3).cos(), 100e-6 * (phi + 0.3).sin());
            // the probes: 1.1 times the twin, 0.2 rad ahead; 1.5 times from 3 s; 0.7 rad from 4.5 s
            let (gain, lead) = match t {
                t if t < 3.0 => (1.1, 0.2),
                t if t < 4.5 => (1.5, 0.2),
                _ => (1.5, 0.7),
            };
            let probe = (
                gain * 100e-6 * (phi + 0.3 + lead).cos(),
                gain * 100e-6 * (phi + 0.3 + lead).sin(),
            );
            let r = (probe.0 - twin.0, probe.1 - twin.1);
            if let Some(ind) = a.push(t, probe.0, probe.1, w, r) {
                by_time.push(ind);
            }
        }
        let at = |t: f64| {
            *by_time
                .iter()
                .find(|i| i.t >= t - 1e-9)
                .unwrap_or_else(|| by_time.last().unwrap())
        };
        // before the baseline is learned (0.5 s of window, then 1 s): no drift
        assert_eq!(at(1.2).one_x_amplitude_drift, 0.0);
        let steady = at(2.9);
        println!("{steady:?}");
        // measured: the twin's 1X off by 1.4e-13 m and 4.6e-12 rad (the window's leakage), the
        // drifts 4.4e-16 and 8.0e-15 rad; after the changes 2.7e-15, 4.8e-14 and 4.4e-14 rad
        assert!((steady.twin_one_x_m - 100e-6).abs() < 1e-12);
        assert!((steady.twin_one_x_phase_rad - 0.3).abs() < 5e-11);
        assert!(steady.one_x_amplitude_drift < 4e-15, "{steady:?}");
        assert!(steady.one_x_phase_drift_rad < 8e-14, "{steady:?}");
        let grown = at(4.4);
        assert!(
            (grown.one_x_amplitude_drift - (1.5 / 1.1 - 1.0)).abs() < 3e-14,
            "{grown:?}"
        );
        assert!(grown.one_x_phase_drift_rad < 5e-13, "{grown:?}");
        let turned = at(5.9);
        assert!(
            (turned.one_x_phase_drift_rad - 0.5).abs() < 4e-13,
            "{turned:?}"
        );
    }

    /// The full spectrum gives a forward and a backward whirl back at their frequencies and
    /// amplitudes.
    #[test]
    fn the_full_spectrum_of_two_whirls() {
        let dt = 1e-4;
        let mut a = OnlineAnalyzer::new(dt, OnlineConfig::default()).unwrap();
        // 0.5 s window: 2 Hz bins; 30 µm forward at 26 Hz, 8 µm backward at 44 Hz
        for i in 0..6000 {
            let t = i as f64 * dt;
            let (p, q) = (2.0 * PI * 26.0 * t, -2.0 * PI * 44.0 * t + 0.4);
            let x = 30e-6 * p.cos() + 8e-6 * q.cos() + 3e-6;
            let y = 30e-6 * p.sin() + 8e-6 * q.sin();
            let _ = a.push(t, x, y, 2.0 * PI * 26.0, (0.0, 0.0));
        }
        let s = a.full_spectrum(100.0).unwrap();
        assert_eq!(s.freq_hz.len(), 101);
        let at = |f: f64| {
            let k = s
                .freq_hz
                .iter()
                .position(|&g| (g - f).abs() < 1e-9)
                .unwrap();
            s.amplitude_m[k]
        };
        println!(
            "26 Hz {:.4e}, -44 Hz {:.4e}, 0 Hz {:.3e}",
            at(26.0),
            at(-44.0),
            at(0.0)
        );
        // measured: exact to 1e-18 m (whole periods in the window), the mean removed
        assert!((at(26.0) - 30e-6).abs() < 1e-15);
        assert!((at(-44.0) - 8e-6).abs() < 1e-15);
        assert!(at(0.0) < 1e-15);
        assert!(at(-26.0) < 1e-15 && at(44.0) < 1e-15);
    }

    /// A line between two bins comes back at its frequency and amplitude (to the other line's
    /// leakage); the noise below 60 dB is no line.
    #[test]
    fn lines_between_bins() {
        let dt = 1e-4;
        let mut a = OnlineAnalyzer::new(
            dt,
            OnlineConfig {
                window_s: 1.0,
                hop_s: 1.0,
                ..OnlineConfig::default()
            },
        )
        .unwrap();
        for i in 0..10_000 {
            let t = i as f64 * dt;
            let (p, q) = (2.0 * PI * 26.67 * t, -2.0 * PI * 44.3 * t);
            let x = 2e-4 * p.cos() + 2e-5 * q.cos();
            let y = 2e-4 * p.sin() + 2e-5 * q.sin();
            let _ = a.push(t, x, y, 2.0 * PI * 26.67, (0.0, 0.0));
        }
        let (forward, backward) = a.full_spectrum(f64::INFINITY).unwrap().lines(3);
        println!("{forward:?} {backward:?}");
        assert_eq!((forward.len(), backward.len()), (1, 1));
        // measured: 26.67 Hz to 1.3e-7 Hz and 2e-4 m to 2e-8; −44.3 Hz to 1.4e-5 Hz and 2e-5 m
        // to 2.9e-7 (the forward line's leakage)
        assert!((forward[0][0] - 26.67).abs() < 1e-6, "{forward:?}");
        assert!((forward[0][1] / 2e-4 - 1.0).abs() < 2e-7, "{forward:?}");
        assert!((backward[0][0] + 44.3).abs() < 1e-4, "{backward:?}");
        assert!((backward[0][1] / 2e-5 - 1.0).abs() < 3e-6, "{backward:?}");
    }
}
