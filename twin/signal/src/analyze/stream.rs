//! The analysis of a probe record of any length, as a stream in bounded memory.
//!
//! The file is read twice ([`ProbeScan`]): the first pass gives the record's length, mean step,
//! means, standard deviations and mean speed; the second hands the samples one at a time to
//! [`WindowedAnalysis`], which keeps only:
//! - a buffer of at most two windows of x, y and the speed;
//! - the normal equations of the order fit (1 + 2·7 unknowns, accumulated sample by sample over
//!   the whole record, so the order figures are those of the whole record);
//! - running means and variances per level-trend segment;
//! - power sums of the spectra per bin (one window's bins);
//! - the time–frequency map max-pooled to at most [`TF_COLUMNS`] columns, the ridges' running
//!   statistics and the decimated traces ([`MAX_TRACE_POINTS`], [`MAX_ORBIT_POINTS`]).
//!
//! Windows hold [`WINDOW`] samples (the whole record when it is shorter: then every figure is
//! that of the in-memory [`analyze`](super::analyze), to rounding). They start every
//! `hop = 3/4·WINDOW` samples; the last one ends at the record's end. In each window:
//! - the spectra of x and y (Hann, the window's mean removed) and the full spectrum of x + i·y
//!   (the record's means removed) are power-averaged over the windows: a stationary line reads
//!   its amplitude, at the window's resolution 1/(WINDOW·dt);
//! - the NWSST of y (the record's mean removed, threshold γ = 1e-3·std(y) of the record) runs on
//!   the window; each window contributes the samples between the middles of its overlaps with
//!   its neighbours, so the stitched map and ridges cover every sample once, away from the
//!   transform's edges. Ridges are ranked (strongest first) within each window.

use super::view::{
    stride, AnalysisView, TfMap, Trace, MAX_ORBIT_POINTS, MAX_TRACE_POINTS, TF_COLUMNS,
};
use super::{
    lines, nwsst_config, order_figures, AnalysisReport, InputReport, NwsstReport, RidgeReport,
    TrendReport, WindowReport, RIDGES, TREND_SEGMENTS, VOICES_PER_OCTAVE,
};
use crate::error::{AnalysisError, AnalysisResult as Result};
use crate::indicators::{nwsst, HarmonicRatios, RUB_ORDERS};
use crate::probes::{ProbeError, ProbeRecord, ProbeScan, Sampling, Source, TimeRange};
use crate::probes::{RESAMPLE_TOLERANCE, SAMPLING_TOLERANCE};
use crate::spectrum::{Detrend, FullSpectrum, OrderLine, Spectrum, SpectrumAnalyzer, Window};
use thiserror::Error;

/// Samples per analysis window (2^17: 13.1 s at 10 kHz).
pub const WINDOW: usize = 1 << 17;

/// Why a streamed analysis stopped: the file, or the analysis of what it holds.
#[derive(Debug, Error)]
pub enum StreamError {
    /// The file was refused.
    #[error(transparent)]
    Probe(#[from] ProbeError),
    /// The analysis refused the record.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}

/// What the windowed analysis needs to know of the record before its first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordStats {
    /// Samples.
    pub samples: usize,
    /// Sampling interval \[s\].
    pub dt: f64,
    /// First sample's time \[s\], in the record's time base.
    pub start_s: f64,
    /// Means of x and y \[m\].
    pub mean_m: [f64; 2],
    /// Population standard deviations of x and y about their means \[m\].
    pub std_m: [f64; 2],
    /// Mean shaft speed [rad/s], when given.
    pub mean_speed_rad_s: Option<f64>,
}

impl RecordStats {
    /// The statistics of the first pass over a file.
    pub fn of_scan(scan: &ProbeScan) -> Self {
        Self {
            samples: scan.rows,
            dt: scan.dt,
            start_s: scan.first_time_s,
            mean_m: scan.mean_m,
            std_m: scan.std_m,
            mean_speed_rad_s: scan.mean_speed_rad_s,
        }
    }

    /// The statistics of a record in memory.
    pub fn of_record(r: &ProbeRecord) -> Self {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let std = |v: &[f64]| {
            let m = mean(v);
            (v.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / v.len().max(1) as f64).sqrt()
        };
        Self {
            samples: r.len(),
            dt: r.dt,
            start_s: r.time.first().copied().unwrap_or(0.0),
            mean_m: [mean(&r.x), mean(&r.y)],
            std_m: [std(&r.x), std(&r.y)],
            mean_speed_rad_s: r.speed_rad_s.as_deref().map(mean),
        }
    }
}

/// Analyses the rows of `source` within `range` in windows of `window` samples (two passes over
/// the file); `name` names the record in the report.
pub fn analyze_file(
    source: Source<'_>,
    range: TimeRange,
    name: &str,
    window: usize,
) -> std::result::Result<AnalysisView, StreamError> {
    let scan = ProbeScan::scan(source, range)?;
    let mut analysis = WindowedAnalysis::new(RecordStats::of_scan(&scan), window)?;
    scan.for_each_sample(source, |s| -> std::result::Result<(), StreamError> {
        Ok(analysis.push(s.time, s.x, s.y, s.speed_rad_s)?)
    })?;
    let mut view = analysis.finish(name)?;
    let resampled = scan.sampling == Sampling::Resampled;
    if resampled {
        view.report.notes.push(format!(
            "time steps departed from the mean step {:e} s by up to {:.3e} of it (more than \
             {SAMPLING_TOLERANCE:e}, within {RESAMPLE_TOLERANCE}): resampled onto the mean step \
             by linear interpolation",
            scan.dt, scan.max_step_deviation
        ));
    }
    view.report.input = Some(InputReport {
        separator: scan.columns.separator_name(),
        lines: scan.lines,
        time_range_s: [range.from_s, range.to_s],
        resampled,
        max_step_deviation: scan.max_step_deviation,
        even_tolerance: SAMPLING_TOLERANCE,
        resample_tolerance: RESAMPLE_TOLERANCE,
    });
    Ok(view)
}

/// The windowed analysis of a record in memory (the same as [`analyze_file`] on its file).
pub fn analyze_windowed(record: &ProbeRecord, name: &str, window: usize) -> Result<AnalysisView> {
    let mut analysis = WindowedAnalysis::new(RecordStats::of_record(record), window)?;
    for i in 0..record.len() {
        let w = record.speed_rad_s.as_ref().map(|w| w[i]).unwrap_or(0.0);
        analysis.push(record.time[i], record.x[i], record.y[i], w)?;
    }
    analysis.finish(name)
}

/// Running mean and variance (Welford).
#[derive(Debug, Clone, Copy, Default)]
struct Running {
    n: f64,
    mean: f64,
    m2: f64,
}

impl Running {
    fn push(&mut self, v: f64) {
        self.n += 1.0;
        let d = v - self.mean;
        self.mean += d / self.n;
        self.m2 += d * (v - self.mean);
    }
}

/// The normal equations of the joint fit of a constant plus cos/sin of each order of
/// [`RUB_ORDERS`] at ψ = Ω̄·i·dt, for x and y at once.
struct OrderFit {
    omega_dt: f64,
    p: usize,
    normal: Vec<f64>,
    rhs: [Vec<f64>; 2],
    basis: Vec<f64>,
}

impl OrderFit {
    fn new(mean_speed: f64, dt: f64) -> Self {
        let p = 1 + 2 * RUB_ORDERS.len();
        Self {
            omega_dt: mean_speed * dt,
            p,
            normal: vec![0.0; p * p],
            rhs: [vec![0.0; p], vec![0.0; p]],
            basis: vec![0.0; p],
        }
    }

    fn push(&mut self, i: usize, x: f64, y: f64) {
        let psi = self.omega_dt * i as f64;
        self.basis[0] = 1.0;
        for (j, o) in RUB_ORDERS.iter().enumerate() {
            let (sin, cos) = (o * psi).sin_cos();
            self.basis[1 + 2 * j] = cos;
            self.basis[2 + 2 * j] = sin;
        }
        let p = self.p;
        for r in 0..p {
            let b = self.basis[r];
            self.rhs[0][r] += b * x;
            self.rhs[1][r] += b * y;
            let row = &mut self.normal[r * p..(r + 1) * p];
            for (c, value) in row.iter_mut().enumerate().take(r + 1) {
                *value += b * self.basis[c];
            }
        }
    }

    fn lines(&self, which: usize) -> Result<Vec<OrderLine>> {
        let mut m = self.normal.clone();
        let mut rhs = self.rhs[which].clone();
        let solution = cholesky_solve(&mut m, &mut rhs, self.p)?;
        Ok(RUB_ORDERS
            .iter()
            .enumerate()
            .map(|(j, o)| {
                let (pc, qs) = (solution[1 + 2 * j], solution[2 + 2 * j]);
                OrderLine {
                    order: *o,
                    amplitude: pc.hypot(qs),
                    phase_rad: (-qs).atan2(pc),
                }
            })
            .collect())
    }
}

/// Solves the symmetric positive-definite system whose lower triangle is in `m` (row-major
/// p×p); `rhs` is overwritten. The same steps as the in-memory order fit's.
fn cholesky_solve(m: &mut [f64], rhs: &mut [f64], p: usize) -> Result<Vec<f64>> {
    for k in 0..p {
        let diag_scale = m[k * p + k];
        let mut d = diag_scale;
        for j in 0..k {
            d -= m[k * p + j] * m[k * p + j];
        }
        if d.is_nan() || d <= 1e-10 * diag_scale || diag_scale <= 0.0 {
            return Err(AnalysisError::SingularFit {
                field: "orders",
                index: k,
                pivot: if diag_scale > 0.0 {
                    d / diag_scale
                } else {
                    0.0
                },
            });
        }
        let l_kk = d.sqrt();
        m[k * p + k] = l_kk;
        for i in k + 1..p {
            let mut v = m[i * p + k];
            for j in 0..k {
                v -= m[i * p + j] * m[k * p + j];
            }
            m[i * p + k] = v / l_kk;
        }
    }
    for i in 0..p {
        let mut v = rhs[i];
        for j in 0..i {
            v -= m[i * p + j] * rhs[j];
        }
        rhs[i] = v / m[i * p + i];
    }
    for i in (0..p).rev() {
        let mut v = rhs[i];
        for j in i + 1..p {
            v -= m[j * p + i] * rhs[j];
        }
        rhs[i] = v / m[i * p + i];
    }
    Ok(rhs.to_vec())
}

/// Running figures of one ridge rank over the middle 80 % of the record.
#[derive(Debug, Clone, Copy)]
struct RidgeStats {
    n: usize,
    sum_if: f64,
    min_if: f64,
    max_if: f64,
    sum_amplitude: f64,
}

impl Default for RidgeStats {
    fn default() -> Self {
        Self {
            n: 0,
            sum_if: 0.0,
            min_if: f64::INFINITY,
            max_if: f64::NEG_INFINITY,
            sum_amplitude: 0.0,
        }
    }
}

/// Power sums of a spectrum over the windows.
#[derive(Debug, Default)]
struct PowerSum {
    freq_hz: Vec<f64>,
    power: Vec<f64>,
    first_phase: Vec<f64>,
}

impl PowerSum {
    fn add(&mut self, freq: &[f64], amplitude: &[f64], phase: &[f64]) {
        if self.power.is_empty() {
            self.freq_hz = freq.to_vec();
            self.power = vec![0.0; amplitude.len()];
            self.first_phase = phase.to_vec();
        }
        for (p, a) in self.power.iter_mut().zip(amplitude) {
            *p += a * a;
        }
    }

    fn amplitudes(&self, count: usize) -> Vec<f64> {
        let c = count.max(1) as f64;
        self.power.iter().map(|p| (p / c).sqrt()).collect()
    }
}

/// The analysis of a record fed one sample at a time, in bounded memory.
pub struct WindowedAnalysis {
    stats: RecordStats,
    window: usize,
    hop: usize,
    count: usize,
    next: usize,
    pushed: usize,
    base: usize,
    buf: [Vec<f64>; 3],
    analyzer: SpectrumAnalyzer,
    spectrum: [PowerSum; 2],
    full: PowerSum,
    orders: Option<OrderFit>,
    segment: usize,
    trend: Vec<[Running; 2]>,
    trace: Trace,
    orbit_stride: usize,
    orbit: Vec<[f64; 2]>,
    tf: TfMap,
    ridges: Vec<RidgeStats>,
    sigma_sum: f64,
    threshold_sum: f64,
    band: [f64; 2],
    level: usize,
}

impl WindowedAnalysis {
    /// An analysis of the record described by `stats`, in windows of `window` samples (at least
    /// [`crate::probes::MIN_ROWS`]; the whole record when it is shorter).
    pub fn new(stats: RecordStats, window: usize) -> Result<Self> {
        let n = stats.samples;
        if n < crate::probes::MIN_ROWS || window < crate::probes::MIN_ROWS {
            return Err(AnalysisError::CountOutOfRange {
                field: "samples and window",
                value: n.min(window),
                allowed: format!(">= {}", crate::probes::MIN_ROWS),
            });
        }
        if !(stats.dt.is_finite() && stats.dt > 0.0) {
            return Err(AnalysisError::OutOfRange {
                field: "dt",
                value: stats.dt,
                allowed: "finite and > 0 s".into(),
            });
        }
        let window = window.min(n);
        let hop = (3 * window / 4).max(1);
        let count = if n <= window {
            1
        } else {
            (n - window).div_ceil(hop) + 1
        };
        let segment = (n / TREND_SEGMENTS).max(2);
        let trace_stride = stride(n, MAX_TRACE_POINTS);
        let col_step = stride(n, TF_COLUMNS);
        let orders = stats
            .mean_speed_rad_s
            .filter(|w| *w > 0.0)
            .map(|w| OrderFit::new(w, stats.dt));
        let (_, band, level) = nwsst_config(window, stats.dt, stats.std_m[1]);
        Ok(Self {
            stats,
            window,
            hop,
            count,
            next: 0,
            pushed: 0,
            base: 0,
            buf: [
                Vec::with_capacity(2 * window),
                Vec::with_capacity(2 * window),
                Vec::with_capacity(2 * window),
            ],
            analyzer: SpectrumAnalyzer::new(window)?,
            spectrum: [PowerSum::default(), PowerSum::default()],
            full: PowerSum::default(),
            orders,
            segment,
            trend: vec![[Running::default(); 2]; n / segment],
            trace: Trace {
                stride: trace_stride,
                speed_rad_s: stats.mean_speed_rad_s.map(|_| Vec::new()),
                ridge_if_hz: vec![Vec::new(); RIDGES],
                ..Trace::default()
            },
            orbit_stride: stride(n, MAX_ORBIT_POINTS),
            orbit: Vec::new(),
            tf: TfMap {
                col_step,
                cols: n.div_ceil(col_step),
                voices_per_octave: VOICES_PER_OCTAVE,
                ridge_rows: vec![Vec::new(); RIDGES],
                ..TfMap::default()
            },
            ridges: vec![RidgeStats::default(); RIDGES],
            sigma_sum: 0.0,
            threshold_sum: 0.0,
            band,
            level,
        })
    }

    fn start(&self, k: usize) -> usize {
        if k + 1 == self.count {
            self.stats.samples - self.window
        } else {
            k * self.hop
        }
    }

    /// The samples window `k` contributes to the map and the ridges.
    fn kept(&self, k: usize) -> std::ops::Range<usize> {
        let a = if k == 0 {
            0
        } else {
            (self.start(k) + self.start(k - 1) + self.window) / 2
        };
        let b = if k + 1 == self.count {
            self.stats.samples
        } else {
            (self.start(k + 1) + self.start(k) + self.window) / 2
        };
        a..b
    }

    /// Adds the next sample: time \[s\], x \[m\], y \[m\], speed [rad/s] (ignored without a speed).
    pub fn push(&mut self, time: f64, x: f64, y: f64, speed_rad_s: f64) -> Result<()> {
        let i = self.pushed;
        if i >= self.stats.samples {
            return Err(AnalysisError::CountOutOfRange {
                field: "samples pushed",
                value: i + 1,
                allowed: format!("<= {} (the record's length)", self.stats.samples),
            });
        }
        self.pushed += 1;
        if let Some(fit) = self.orders.as_mut() {
            fit.push(i, x, y);
        }
        if let Some(seg) = self.trend.get_mut(i / self.segment) {
            seg[0].push(x);
            seg[1].push(y);
        }
        if i.is_multiple_of(self.trace.stride) {
            self.trace.time.push(time);
            self.trace.x.push(x);
            self.trace.y.push(y);
            if let Some(w) = self.trace.speed_rad_s.as_mut() {
                w.push(speed_rad_s);
            }
        }
        if i.is_multiple_of(self.orbit_stride) {
            self.orbit.push([x, y]);
        }
        self.buf[0].push(x);
        self.buf[1].push(y);
        self.buf[2].push(speed_rad_s);
        while self.next < self.count && self.start(self.next) + self.window == i + 1 {
            self.window_done(self.next)?;
            self.next += 1;
        }
        if self.buf[0].len() >= 2 * self.window {
            let drop = self.buf[0].len() - self.window;
            for b in &mut self.buf {
                b.drain(..drop);
            }
            self.base += drop;
        }
        Ok(())
    }

    fn window_done(&mut self, k: usize) -> Result<()> {
        let (w, dt, n) = (self.window, self.stats.dt, self.stats.samples);
        let s = self.start(k);
        let local = s - self.base;
        let xs = &self.buf[0][local..local + w];
        let ys = &self.buf[1][local..local + w];
        for (which, v) in [xs, ys].into_iter().enumerate() {
            let sp = self
                .analyzer
                .amplitude_spectrum_with(v, dt, Window::Hann, Detrend::Mean)?;
            self.spectrum[which].add(&sp.freq_hz, &sp.amplitude, &sp.phase_rad);
        }
        let [mx, my] = self.stats.mean_m;
        let y0: Vec<f64> = ys.iter().map(|v| v - my).collect();
        if self.orders.is_some() {
            let x0: Vec<f64> = xs.iter().map(|v| v - mx).collect();
            let f = self.analyzer.full_spectrum(&x0, &y0, dt, Window::Hann)?;
            self.full.add(&f.freq_hz, &f.amplitude, &f.phase_rad);
        }
        let (config, _, _) = nwsst_config(w, dt, self.stats.std_m[1]);
        let tf = nwsst(&y0, &config)?;
        self.sigma_sum += tf.denoised.sigma;
        self.threshold_sum += tf.denoised.threshold;
        let wsst = &tf.wsst;
        let rows = wsst.n_rows();
        if self.tf.freqs_hz.is_empty() {
            self.tf.freqs_hz = wsst.freqs_hz.clone();
            self.tf.voices_per_octave = wsst.voices_per_octave;
            self.tf.magnitude = vec![0.0; rows * self.tf.cols];
        }
        let kept = self.kept(k);
        let (cols, col_step) = (self.tf.cols, self.tf.col_step);
        for r in 0..rows.min(self.tf.freqs_hz.len()) {
            let src = &wsst.data[r * wsst.n_cols..(r + 1) * wsst.n_cols];
            let out = &mut self.tf.magnitude[r * cols..(r + 1) * cols];
            for g in kept.clone() {
                let m = src[g - s].norm();
                let p = &mut out[g / col_step];
                if m > *p {
                    *p = m;
                }
            }
        }
        let middle = n / 10..n - n / 10;
        for q in 0..RIDGES {
            let ridge = tf.ridges.get(q);
            for g in kept.clone() {
                let j = g - s;
                let (f, a, row) = match ridge {
                    Some(r) => (r.freq_hz[j], r.amplitude[j], r.rows[j]),
                    None => (f64::NAN, f64::NAN, 0),
                };
                if ridge.is_some() && middle.contains(&g) {
                    let st = &mut self.ridges[q];
                    st.n += 1;
                    st.sum_if += f;
                    st.min_if = st.min_if.min(f);
                    st.max_if = st.max_if.max(f);
                    st.sum_amplitude += a;
                }
                if g.is_multiple_of(self.trace.stride) {
                    self.trace.ridge_if_hz[q].push(f);
                }
                if g.is_multiple_of(col_step) {
                    self.tf.ridge_rows[q].push(row);
                }
            }
        }
        Ok(())
    }

    /// The figures and the bounded arrays, once every sample is in; `name` names the record.
    pub fn finish(self, name: &str) -> Result<AnalysisView> {
        let n = self.stats.samples;
        if self.pushed != n || self.next != self.count {
            return Err(AnalysisError::CountOutOfRange {
                field: "samples pushed",
                value: self.pushed,
                allowed: format!("{n} (the record's length)"),
            });
        }
        let dt = self.stats.dt;
        let df = 1.0 / (self.window as f64 * dt);
        let count = self.count;
        let spectrum = |p: &PowerSum| Spectrum {
            freq_hz: p.freq_hz.clone(),
            amplitude: p.amplitudes(count),
            phase_rad: p.first_phase.clone(),
        };
        let (spectrum_x, spectrum_y) = (spectrum(&self.spectrum[0]), spectrum(&self.spectrum[1]));
        let mut notes = Vec::new();
        let orders = match (&self.orders, self.stats.mean_speed_rad_s) {
            (_, None) => {
                notes.push("no speed column: no order figures and no whirl".into());
                None
            }
            (None, Some(w)) => {
                notes.push(format!(
                    "mean speed {w} rad/s is not > 0: no order figures and no whirl"
                ));
                None
            }
            (Some(fit), Some(w)) => match (fit.lines(0), fit.lines(1)) {
                (Err(AnalysisError::SingularFit { .. }), _)
                | (_, Err(AnalysisError::SingularFit { .. })) => {
                    // Too few revolutions for the joint fit of the orders: analysed without them.
                    let span = (self.stats.samples.max(1) - 1) as f64 * self.stats.dt;
                    notes.push(format!(
                        "the record holds {:.3} revolutions at its mean speed {:.6} rad/s over {:.6} s: \
                         too few to tell the orders apart, so no order figures and no whirl",
                        w * span / (2.0 * std::f64::consts::PI),
                        w,
                        span
                    ));
                    None
                }
                (x, y) => {
                    let rx = HarmonicRatios::from_lines(&x?)?;
                    let ry = HarmonicRatios::from_lines(&y?)?;
                    let full = FullSpectrum {
                        freq_hz: self.full.freq_hz.clone(),
                        amplitude: self.full.amplitudes(count),
                        phase_rad: self.full.first_phase.clone(),
                    };
                    Some(order_figures(rx, ry, w, &full, df)?)
                }
            },
        };
        let seg = self.segment;
        let trend = TrendReport {
            segment_s: seg as f64 * dt,
            time_s: (0..self.trend.len())
                .map(|s| (s * seg) as f64 * dt + 0.5 * (seg - 1) as f64 * dt + self.stats.start_s)
                .collect(),
            std_x_m: self
                .trend
                .iter()
                .map(|r| (r[0].m2 / r[0].n).sqrt())
                .collect(),
            std_y_m: self
                .trend
                .iter()
                .map(|r| (r[1].m2 / r[1].n).sqrt())
                .collect(),
        };
        let ridges = self
            .ridges
            .iter()
            .filter(|r| r.n > 0)
            .map(|r| RidgeReport {
                mean_if_hz: r.sum_if / r.n as f64,
                if_band_hz: [r.min_if, r.max_if],
                mean_amplitude_m: r.sum_amplitude / r.n as f64,
            })
            .collect();
        let (w, hop, level) = (self.window, self.hop, self.level);
        if count == 1 {
            notes.push(format!(
                "spectra: Hann, mean removed, {n} samples; NWSST of y: sym8 hard threshold level \
                 {level}, WSST 1st order, Morse(3,60), {VOICES_PER_OCTAVE} voices/octave; IF over \
                 the middle 80 %"
            ));
        } else {
            notes.push(format!(
                "spectra: {count} Hann windows of {w} samples ({:.4} s, hop {hop}), each's mean \
                 removed, power-averaged; order figures fitted over all {n} samples; NWSST of y \
                 per window (sym8 hard threshold level {level}, WSST 1st order, Morse(3,60), \
                 {VOICES_PER_OCTAVE} voices/octave), stitched at the middles of the overlaps, \
                 ridges ranked within each window; IF over the middle 80 % of the record",
                w as f64 * dt
            ));
        }
        let report = AnalysisReport {
            source: name.to_owned(),
            samples: n,
            duration_s: n as f64 * dt,
            dt_s: dt,
            start_s: self.stats.start_s,
            resolution_hz: df,
            dominant_x: lines(&spectrum_x, df),
            dominant_y: lines(&spectrum_y, df),
            rms_m: self.stats.std_m,
            orders,
            trend,
            nwsst: NwsstReport {
                band_hz: self.band,
                voices_per_octave: VOICES_PER_OCTAVE,
                denoise_level: level,
                noise_sigma_m: self.sigma_sum / count as f64,
                threshold_m: self.threshold_sum / count as f64,
                ridges,
            },
            input: None,
            windows: (count > 1).then_some(WindowReport {
                samples: w,
                length_s: w as f64 * dt,
                hop,
                count,
            }),
            notes,
        };
        Ok(AnalysisView {
            report,
            trace: self.trace,
            orbit: self.orbit,
            spectrum_x,
            spectrum_y,
            tf: self.tf,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::analyze;
    use super::super::tests::synthetic;
    use super::*;
    use std::f64::consts::TAU;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// A record shorter than the window is one window: every figure is the in-memory analysis's
    /// (largest relative difference measured: 2.7e-14 over the lines, order figures, rms, trend
    /// and ridges; allowed 1e-13).
    #[test]
    fn one_window_is_the_in_memory_analysis() {
        let record = synthetic(1e-4, 0.7);
        let whole = analyze(&record, "r").unwrap().report;
        let view = analyze_windowed(&record, "r", WINDOW).unwrap();
        let w = &view.report;
        assert!(w.windows.is_none());
        let mut worst = 0.0f64;
        let mut cmp = |a: f64, b: f64| worst = worst.max(rel(a, b));
        for (a, b) in w.dominant_x.iter().zip(&whole.dominant_x) {
            cmp(a.freq_hz, b.freq_hz);
            cmp(a.amplitude_m, b.amplitude_m);
        }
        let (o, p) = (w.orders.as_ref().unwrap(), whole.orders.as_ref().unwrap());
        for (a, b) in [
            (o.x_1x.amplitude_m, p.x_1x.amplitude_m),
            (o.y_1x.phase_rad, p.y_1x.phase_rad),
            (o.ratios_x.two_x, p.ratios_x.two_x),
            (o.forward_1x_m, p.forward_1x_m),
            (w.rms_m[0], whole.rms_m[0]),
            (w.nwsst.noise_sigma_m, whole.nwsst.noise_sigma_m),
        ] {
            cmp(a, b);
        }
        for (a, b) in w.trend.std_y_m.iter().zip(&whole.trend.std_y_m) {
            cmp(*a, *b);
        }
        assert_eq!(w.nwsst.ridges.len(), whole.nwsst.ridges.len());
        for (a, b) in w.nwsst.ridges.iter().zip(&whole.nwsst.ridges) {
            cmp(a.mean_if_hz, b.mean_if_hz);
            cmp(a.mean_amplitude_m, b.mean_amplitude_m);
        }
        println!("one window: largest relative difference {worst:.3e}");
        assert!(worst < 1e-13, "{worst}");
        assert_eq!(w.notes, whole.notes);
        assert_eq!(view.trace.x, record.x);
    }

    /// x = Σ a_k cos(2π f_k t + φ_k), y the same with sin (forward whirl), f = 17.3 (1X), 34.6,
    /// 61.7 Hz, a = 1e-4, 3e-5, 1e-5 m, 1 kHz for 65.536 s, analysed whole and in 11 windows of
    /// 8192 samples. Measured differences, windowed against whole: line frequencies 2.6e-9 Hz,
    /// line amplitudes 2.6e-9 relative, 1X and 2X/1X (order fit over the whole record) 8.5e-14,
    /// ridge mean IF 2.5e-8 relative, ridge amplitude 3.3e-8 relative; the tolerances below are
    /// about 6× those.
    #[test]
    fn windows_match_the_whole_record_on_a_sum_of_sines() {
        let (n, dt) = (65_536, 1e-3);
        let lines = [(17.3, 1e-4, 0.7), (34.6, 3e-5, 0.4), (61.7, 1e-5, -1.1)];
        let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let sum = |t: f64, f: fn(f64) -> f64| {
            lines
                .iter()
                .map(|(fr, a, ph)| a * f(TAU * fr * t + ph))
                .sum::<f64>()
        };
        let record = ProbeRecord {
            x: time.iter().map(|&t| sum(t, f64::cos)).collect(),
            y: time.iter().map(|&t| sum(t, f64::sin)).collect(),
            z: None,
            speed_rad_s: Some(vec![TAU * 17.3; n]),
            time,
            dt,
        };
        let whole = analyze(&record, "r").unwrap().report;
        let view = analyze_windowed(&record, "r", 8192).unwrap();
        let w = &view.report;
        assert_eq!(w.windows.as_ref().map(|w| w.count), Some(11));
        let (mut df, mut da) = (0.0f64, 0.0f64);
        for (dom_w, dom) in [
            (&w.dominant_x, &whole.dominant_x),
            (&w.dominant_y, &whole.dominant_y),
        ] {
            for (k, (a, b)) in dom_w.iter().zip(dom.iter()).take(3).enumerate() {
                assert!((b.freq_hz - lines[k].0).abs() < 1e-3, "{b:?}");
                df = df.max((a.freq_hz - b.freq_hz).abs());
                da = da.max(rel(a.amplitude_m, b.amplitude_m));
            }
        }
        let (o, p) = (w.orders.as_ref().unwrap(), whole.orders.as_ref().unwrap());
        let dor = [
            rel(o.x_1x.amplitude_m, p.x_1x.amplitude_m),
            rel(o.y_1x.amplitude_m, p.y_1x.amplitude_m),
            rel(o.ratios_x.two_x, p.ratios_x.two_x),
            (o.x_1x.phase_rad - p.x_1x.phase_rad).abs(),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        let (mut dif, mut dam) = (0.0f64, 0.0f64);
        assert_eq!(w.nwsst.ridges.len(), RIDGES);
        for (a, b) in w.nwsst.ridges.iter().zip(&whole.nwsst.ridges) {
            dif = dif.max(rel(a.mean_if_hz, b.mean_if_hz));
            dam = dam.max(rel(a.mean_amplitude_m, b.mean_amplitude_m));
        }
        println!(
            "windows: lines {df:.3e} Hz, amplitudes {da:.3e}, orders {dor:.3e}, ridge IF {dif:.3e}, \
             ridge amplitude {dam:.3e}"
        );
        assert!(df < 1.5e-8, "{df}");
        assert!(da < 1.5e-8, "{da}");
        assert!(dor < 5e-13, "{dor}");
        assert!(dif < 1.5e-7, "{dif}");
        assert!(dam < 2e-7, "{dam}");
        assert_eq!(o.whirl, "forward");
        assert!(rel(w.rms_m[1], whole.rms_m[1]) < 1e-12);
        assert_eq!(view.tf.cols, n.div_ceil(n.div_ceil(TF_COLUMNS)));
        assert!(view.tf.cols <= TF_COLUMNS);
        assert_eq!(view.tf.ridge_rows[0].len(), view.tf.cols);
        assert_eq!(view.trace.ridge_if_hz[0].len(), view.trace.time.len());
    }

    /// The file path reads the same record as memory: the streamed analysis of a CSV (here in
    /// memory, `;`-separated, with a time range) equals the windowed analysis of its rows.
    #[test]
    fn a_file_and_its_record_give_the_same_figures() {
        let mut text = String::from("time;x;y;speed_rad_s\n");
        for i in 0..20_000 {
            let t = 100.0 + i as f64 * 1e-3;
            let p = TAU * 17.3 * (t - 100.0);
            text.push_str(&format!(
                "{t};{:e};{:e};{}\n",
                1e-4 * p.cos(),
                1e-4 * p.sin(),
                TAU * 17.3
            ));
        }
        let path = std::path::Path::new("p.csv");
        let range = TimeRange {
            from_s: Some(102.0),
            to_s: Some(115.0),
        };
        let source = Source::Text(text.as_bytes(), path);
        let streamed = analyze_file(source, range, "p", 4096).unwrap();
        let (record, _) = ProbeRecord::read(source, range).unwrap();
        let memory = analyze_windowed(&record, "p", 4096).unwrap();
        let s = &streamed.report;
        assert_eq!(s.samples, 13_001);
        assert!((s.start_s - 102.0).abs() < 1e-9);
        assert_eq!(s.dominant_x, memory.report.dominant_x);
        assert_eq!(s.orders, memory.report.orders);
        let input = s.input.as_ref().unwrap();
        assert_eq!(input.separator, "semicolon");
        assert_eq!(input.time_range_s, [Some(102.0), Some(115.0)]);
        assert!(!input.resampled);
        assert!(super::super::summary_lines(s)
            .iter()
            .any(|l| l.contains("time range 102 s to 115 s")));
    }
}
