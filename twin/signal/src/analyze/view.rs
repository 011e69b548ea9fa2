//! What the recording of an analysis draws, bounded whatever the record's length: the traces
//! decimated to at most [`MAX_TRACE_POINTS`] points, the orbit to [`MAX_ORBIT_POINTS`], the
//! time–frequency map max-pooled to at most [`TF_COLUMNS`] columns (every WSST row kept).

use super::{Analysis, AnalysisReport};
use crate::spectrum::Spectrum;

/// Most points of each drawn time series (x, y, speed, ridge frequencies): every `stride`-th
/// sample, `stride = ⌈N / MAX_TRACE_POINTS⌉`.
pub const MAX_TRACE_POINTS: usize = 200_000;
/// Most points of the drawn orbit.
pub const MAX_ORBIT_POINTS: usize = 20_000;
/// Most columns of the time–frequency map.
pub const TF_COLUMNS: usize = 600;

/// Samples per point so that `n` samples give at most `max` points.
pub fn stride(n: usize, max: usize) -> usize {
    n.div_ceil(max.max(1)).max(1)
}

/// The time series, every `stride`-th sample from the first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Samples per point.
    pub stride: usize,
    /// Times \[s\], in the record's time base.
    pub time: Vec<f64>,
    /// x \[m\].
    pub x: Vec<f64>,
    /// y \[m\].
    pub y: Vec<f64>,
    /// Shaft speed [rad/s], when given.
    pub speed_rad_s: Option<Vec<f64>>,
    /// Instantaneous frequency \[Hz\] of each ridge (strongest first) at the same times.
    pub ridge_if_hz: Vec<Vec<f64>>,
}

/// The WSST magnitude of y, max-pooled over columns of `col_step` samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TfMap {
    /// Row frequencies \[Hz\], ascending.
    pub freqs_hz: Vec<f64>,
    /// Voices per octave.
    pub voices_per_octave: usize,
    /// Samples per column.
    pub col_step: usize,
    /// Columns.
    pub cols: usize,
    /// max |T| per row and column \[m\], row-major, row k at `freqs_hz[k]`.
    pub magnitude: Vec<f32>,
    /// Row of each ridge (strongest first) at the first sample of each column.
    pub ridge_rows: Vec<Vec<usize>>,
}

/// The report and the bounded arrays that the recording draws.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisView {
    /// The figures.
    pub report: AnalysisReport,
    /// The decimated time series.
    pub trace: Trace,
    /// The orbit (x, y) \[m\], every ⌈N / [`MAX_ORBIT_POINTS`]⌉-th sample.
    pub orbit: Vec<[f64; 2]>,
    /// Amplitude spectrum of x \[m\].
    pub spectrum_x: Spectrum,
    /// Amplitude spectrum of y \[m\].
    pub spectrum_y: Spectrum,
    /// The time–frequency map of y.
    pub tf: TfMap,
}

impl Analysis {
    /// The bounded arrays of this (in-memory) analysis.
    pub fn view(&self) -> AnalysisView {
        let n = self.time.len();
        let s = stride(n, MAX_TRACE_POINTS);
        let pick = |v: &[f64]| v.iter().step_by(s).copied().collect::<Vec<_>>();
        let trace = Trace {
            stride: s,
            time: pick(&self.time),
            x: pick(&self.x),
            y: pick(&self.y),
            speed_rad_s: self.speed_rad_s.as_deref().map(pick),
            ridge_if_hz: self.nwsst.ridges.iter().map(|r| pick(&r.freq_hz)).collect(),
        };
        let so = stride(n, MAX_ORBIT_POINTS);
        let orbit = self
            .x
            .iter()
            .zip(&self.y)
            .step_by(so)
            .map(|(x, y)| [*x, *y])
            .collect();
        let w = &self.nwsst.wsst;
        let (rows, n_cols) = (w.n_rows(), w.n_cols);
        let col_step = stride(n_cols, TF_COLUMNS);
        let cols = n_cols.div_ceil(col_step);
        let mut magnitude = vec![0.0f32; rows * cols];
        for k in 0..rows {
            let out = &mut magnitude[k * cols..(k + 1) * cols];
            for (b, c) in w.data[k * n_cols..(k + 1) * n_cols].iter().enumerate() {
                let m = c.norm();
                let p = &mut out[b / col_step];
                if m > *p {
                    *p = m;
                }
            }
        }
        let tf = TfMap {
            freqs_hz: w.freqs_hz.clone(),
            voices_per_octave: w.voices_per_octave,
            col_step,
            cols,
            magnitude,
            ridge_rows: self
                .nwsst
                .ridges
                .iter()
                .map(|r| r.rows.iter().step_by(col_step).copied().collect())
                .collect(),
        };
        AnalysisView {
            report: self.report.clone(),
            trace,
            orbit,
            spectrum_x: self.spectrum_x.clone(),
            spectrum_y: self.spectrum_y.clone(),
            tf,
        }
    }
}
