//! Wavelet synchrosqueezing transform (WSST), first and second order, and its
//! inverse.
//!
//! For every CWT coefficient `W(a, b)` (see [`super::cwt`]) with
//! `|W| > threshold` an instantaneous-frequency estimate is formed (Hz):
//! * first order: `f̂ = Im(∂_b W / W)/(2π)`, with `∂_b W` from a second inverse
//!   FFT per row using `iω·ψ̂(aω)`;
//! * second order (Oberlin, Meignen & Perrier 2015): with the transforms by
//!   ψ, t·ψ (`−i·ψ̂'` in frequency) and their b-derivatives,
//!   `ω̃ = −i W'/W`, `t̃ = b + a·W_tψ/W`,
//!   `q̃ = ∂_b ω̃ / ∂_b t̃ = −i (W''W − W'²) / (W² + a(W_tψ'·W − W_tψ·W'))`,
//!   `f̂ = Re(ω̃ + q̃ (b − t̃))/(2π)`, falling back to first order where
//!   `|∂_b t̃| < 1e−6` (e.g. at impulses).
//!
//! `W` is then added to the output row nearest to `f̂` on the CWT's own log
//! grid (`k = round(nv·log2(f̂/f_min))`; as MATLAB `wsst`); coefficients with
//! `|W| ≤ threshold`, `f̂ ≤ 0` or `f̂` outside the grid's half-bin margins are
//! dropped (not reassigned). The output is scaled by
//! `G = 2·ln2/(nv·C_ψ)` (`C_ψ = ∫ψ̂(ξ)/ξ dξ`), so that summing a column over
//! rows gives the analytic signal: `Re Σ_k T[k][b] = x(b)` for the part of the
//! signal inside the band. The CWT is never stored: rows are transformed in
//! groups of 32 (W, frequency estimate and target row kept per group, 14 bytes
//! per sample and row) and the group is scattered into the output block by
//! block; the output is `Complex<f32>`, `[row][sample]`.

use super::cwt::{Complex32, Cwt, CwtConfig, Kernel};
use super::error::{AnalysisError, AnalysisResult};

/// Order of the synchrosqueezing frequency estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SsqOrder {
    /// `Im(∂_b W/W)/2π` (2 inverse FFTs per row).
    #[default]
    First,
    /// Oberlin–Meignen–Perrier chirp-corrected estimate (5 inverse FFTs per row).
    Second,
}

/// Configuration of a [`Synchrosqueezer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WsstConfig {
    /// The underlying CWT (wavelet, band, voices, padding).
    pub cwt: CwtConfig,
    /// First or second order.
    pub order: SsqOrder,
    /// γ: coefficients with `|W| ≤ threshold` (signal unit, ≥ 0) are not reassigned.
    pub threshold: f64,
    /// Also accumulate, per output cell, `Σ|W|²` and the `|W|²`-weighted mean
    /// of the reassigned frequencies (8 more bytes per cell) for sub-bin
    /// instantaneous-frequency estimates.
    pub refine_frequency: bool,
}

impl WsstConfig {
    /// First order, `threshold = 0`, no frequency refinement.
    pub fn new(cwt: CwtConfig) -> Self {
        Self {
            cwt,
            order: SsqOrder::First,
            threshold: 0.0,
            refine_frequency: false,
        }
    }
}

/// Synchrosqueezed transform.
#[derive(Debug, Clone, PartialEq)]
pub struct Wsst {
    /// Output row frequencies (Hz), ascending: the CWT's grid `f_min·2^{k/nv}`.
    pub freqs_hz: Vec<f64>,
    /// Voices per octave of the grid.
    pub voices_per_octave: usize,
    /// Sampling rate (Hz).
    pub fs_hz: f64,
    /// Samples per row (record length N).
    pub n_cols: usize,
    /// `T[k·n_cols + b]` (signal unit), scaled so that `Σ_k T[k][b]` is the
    /// analytic signal of the in-band part of the record.
    pub data: Vec<Complex32>,
    /// With `refine_frequency`: `Σ|W|²` of the coefficients squeezed into each
    /// cell (signal unit²), else empty.
    pub energy: Vec<f32>,
    /// With `refine_frequency`: `|W|²`-weighted mean reassigned frequency of each
    /// cell (Hz; the row frequency where nothing was squeezed), else empty.
    pub mean_freq_hz: Vec<f32>,
    /// Order used.
    pub order: SsqOrder,
}

impl Wsst {
    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.freqs_hz.len()
    }

    /// Row `k`, or `None` if out of range.
    pub fn row(&self, k: usize) -> Option<&[Complex32]> {
        self.data.get(k * self.n_cols..(k + 1) * self.n_cols)
    }

    /// Inverse over all rows: `x̂(b) = Re Σ_k T[k][b]` (signal unit).
    pub fn reconstruct(&self) -> Vec<f64> {
        self.reconstruct_band_unchecked(0, self.n_rows())
    }

    /// Inverse over rows `row_lo..row_hi` (exclusive; frequencies
    /// `freqs_hz[row_lo]..freqs_hz[row_hi−1]` Hz): a band-pass component.
    pub fn reconstruct_band(&self, row_lo: usize, row_hi: usize) -> AnalysisResult<Vec<f64>> {
        if row_lo >= row_hi || row_hi > self.n_rows() {
            return Err(AnalysisError::CountOutOfRange {
                field: "row_hi",
                value: row_hi,
                allowed: format!("row_lo = {row_lo} < row_hi <= {}", self.n_rows()),
            });
        }
        Ok(self.reconstruct_band_unchecked(row_lo, row_hi))
    }

    fn reconstruct_band_unchecked(&self, row_lo: usize, row_hi: usize) -> Vec<f64> {
        let n = self.n_cols;
        let mut out = vec![0.0f64; n];
        if n == 0 {
            return out;
        }
        for row in self.data.chunks_exact(n).take(row_hi).skip(row_lo) {
            for (o, t) in out.iter_mut().zip(row) {
                *o += t.re as f64;
            }
        }
        out
    }

    /// Inverse along a ridge: `Re Σ_{|k − ridge[b]| ≤ half_width} T[k][b]`
    /// (signal unit). `ridge` holds one row index per sample.
    pub fn reconstruct_ridge(
        &self,
        ridge: &[usize],
        half_width: usize,
    ) -> AnalysisResult<Vec<f64>> {
        Ok(self
            .ridge_sum(ridge, half_width)?
            .iter()
            .map(|z| z.re)
            .collect())
    }

    /// Complex ridge component `Σ_{|k − ridge[b]| ≤ half_width} T[k][b]`
    /// (signal unit): its modulus is the component's amplitude.
    pub fn ridge_sum(
        &self,
        ridge: &[usize],
        half_width: usize,
    ) -> AnalysisResult<Vec<rustfft::num_complex::Complex<f64>>> {
        self.check_ridge(ridge)?;
        let (n, rows) = (self.n_cols, self.n_rows());
        Ok(ridge
            .iter()
            .enumerate()
            .map(|(b, &r)| {
                let lo = r.saturating_sub(half_width);
                let hi = (r + half_width).min(rows - 1);
                let mut z = rustfft::num_complex::Complex::new(0.0, 0.0);
                for k in lo..=hi {
                    let t = self.data[k * n + b];
                    z.re += t.re as f64;
                    z.im += t.im as f64;
                }
                z
            })
            .collect())
    }

    /// Check `data.len() == n_rows·n_cols`.
    pub(crate) fn check_shape(&self) -> AnalysisResult<()> {
        if self.n_rows().checked_mul(self.n_cols) == Some(self.data.len()) {
            Ok(())
        } else {
            Err(AnalysisError::CountOutOfRange {
                field: "data.len()",
                value: self.data.len(),
                allowed: format!("n_rows·n_cols = {}·{}", self.n_rows(), self.n_cols),
            })
        }
    }

    pub(crate) fn check_ridge(&self, ridge: &[usize]) -> AnalysisResult<()> {
        self.check_shape()?;
        if ridge.len() != self.n_cols {
            return Err(AnalysisError::CountOutOfRange {
                field: "ridge.len()",
                value: ridge.len(),
                allowed: format!("exactly {} (n_cols)", self.n_cols),
            });
        }
        if let Some(&bad) = ridge.iter().find(|&&r| r >= self.n_rows()) {
            return Err(AnalysisError::CountOutOfRange {
                field: "ridge[b]",
                value: bad,
                allowed: format!("0..{} (n_rows)", self.n_rows()),
            });
        }
        Ok(())
    }

    /// Rényi entropy of order α (bits) of the normalised distribution
    /// `p = |T|²/Σ|T|²`: `R_α = log2(Σ p^α)/(1 − α)`. Lower means more
    /// concentrated. α finite, > 0 and ≠ 1.
    pub fn renyi_entropy(&self, alpha: f64) -> AnalysisResult<f64> {
        if !(alpha.is_finite() && alpha > 0.0 && (alpha - 1.0).abs() > 1e-12) {
            return Err(AnalysisError::OutOfRange {
                field: "alpha",
                value: alpha,
                allowed: "finite, > 0 and != 1".into(),
            });
        }
        let total: f64 = self.data.iter().map(|t| t.norm_sqr() as f64).sum();
        if total <= 0.0 {
            return Err(AnalysisError::OutOfRange {
                field: "sum |T|^2",
                value: total,
                allowed: "> 0 (transform is all zero)".into(),
            });
        }
        let sum: f64 = self
            .data
            .iter()
            .map(|t| (t.norm_sqr() as f64 / total).powf(alpha))
            .sum();
        Ok(sum.log2() / (1.0 - alpha))
    }

    /// Time-normalised Rényi entropy of order α (bits): the mean over columns
    /// of `log2(Σ_k p_k^α)/(1 − α)` with `p_k = |T[k][b]|²/Σ_k |T[k][b]|²`
    /// (columns with no energy are skipped). Measures frequency concentration
    /// only, insensitive to how energy varies along time. α as for
    /// [`Wsst::renyi_entropy`].
    pub fn renyi_entropy_per_column(&self, alpha: f64) -> AnalysisResult<f64> {
        self.check_shape()?;
        self.renyi_entropy(alpha)?;
        let (n, rows) = (self.n_cols, self.n_rows());
        let (mut acc, mut used) = (0.0, 0usize);
        for b in 0..n {
            let total: f64 = (0..rows)
                .map(|k| self.data[k * n + b].norm_sqr() as f64)
                .sum();
            if total <= 0.0 {
                continue;
            }
            let sum: f64 = (0..rows)
                .map(|k| (self.data[k * n + b].norm_sqr() as f64 / total).powf(alpha))
                .sum();
            acc += sum.log2() / (1.0 - alpha);
            used += 1;
        }
        Ok(acc / used.max(1) as f64)
    }
}

/// Reusable synchrosqueezer for records of one length.
#[derive(Debug)]
pub struct Synchrosqueezer {
    cwt: Cwt,
    config: WsstConfig,
    gain: f64,
    group_w: Vec<Complex32>,
    group_bin: Vec<u16>,
    group_f: Vec<f32>,
}

/// Rows transformed before their coefficients are scattered together.
const SQUEEZE_GROUP: usize = 32;
/// Samples per scatter block.
const SQUEEZE_BLOCK: usize = 1024;
/// Marks a coefficient that is not reassigned.
const NO_BIN: u16 = u16::MAX;

/// Per-row output of the frequency estimation: the coefficient, its
/// approximate target row (or `NO_BIN`) and its frequency (Hz; −1 where
/// `|W| ≤ threshold`).
struct RowOut<'a> {
    w: &'a mut [Complex32],
    bin: &'a mut [u16],
    f_hz: &'a mut [f32],
}

/// First-order estimate `Im(W'/W)·fs/2π`; branch-free so that it vectorises.
fn first_order_row(
    w_row: &[Complex32],
    d_row: &[Complex32],
    threshold2: f32,
    to_hz: f32,
    grid: &Grid,
    out: RowOut<'_>,
) {
    out.w.copy_from_slice(w_row);
    for ((f, w), d) in out.f_hz.iter_mut().zip(w_row).zip(d_row) {
        let mag2 = w.re * w.re + w.im * w.im;
        let estimate = (d.im * w.re - d.re * w.im) / mag2 * to_hz;
        *f = if mag2 > threshold2 { estimate } else { -1.0 };
    }
    grid.approximate_bins(out.f_hz, out.bin);
}

/// Second-order estimate; `rows` = [W, W', W'', W_tψ, W_tψ'] (per-sample
/// derivatives), `a` the scale in samples.
fn second_order_row(
    rows: [&[Complex32]; 5],
    a: f64,
    threshold2: f32,
    to_hz: f64,
    grid: &Grid,
    out: RowOut<'_>,
) {
    out.w.copy_from_slice(rows[0]);
    for (b, f) in out.f_hz.iter_mut().enumerate() {
        let w32 = rows[0][b];
        let mag2 = w32.norm_sqr();
        if mag2.is_nan() || mag2 <= threshold2 {
            *f = -1.0;
            continue;
        }
        let w = c64(w32);
        let inv_w = w.conj() / mag2 as f64;
        let ratio = c64(rows[1][b]) * inv_w;
        let mut omega = ratio.im;
        // ∂_b t̃ = 1 + a(W_tψ'/W − (W_tψ/W)(W'/W)).
        let wt_w = c64(rows[3][b]) * inv_w;
        let dt_tilde = (c64(rows[4][b]) * inv_w - wt_w * ratio) * a + 1.0;
        if dt_tilde.norm_sqr() > 1e-12 {
            // i·∂_b ω̃ = W''/W − (W'/W)²; q̃ = ∂_b ω̃/∂_b t̃; b − t̃ = −a·W_tψ/W.
            let dw = c64(rows[2][b]) * inv_w - ratio * ratio;
            omega -= (dw / dt_tilde * wt_w * a).im;
        }
        *f = (omega * to_hz) as f32;
    }
    grid.approximate_bins(out.f_hz, out.bin);
}

impl Synchrosqueezer {
    /// Plan a WSST of records of `len` samples with `config`.
    pub fn new(config: WsstConfig, len: usize) -> AnalysisResult<Self> {
        if !(config.threshold.is_finite() && config.threshold >= 0.0) {
            return Err(AnalysisError::OutOfRange {
                field: "threshold",
                value: config.threshold,
                allowed: "finite and >= 0 (signal unit)".into(),
            });
        }
        let cwt = Cwt::new(config.cwt, len)?;
        let c_psi = config.cwt.wavelet.admissibility();
        let gain = 2.0 * std::f64::consts::LN_2 / (config.cwt.voices_per_octave as f64 * c_psi);
        Ok(Self {
            cwt,
            config,
            gain,
            group_w: Vec::new(),
            group_bin: Vec::new(),
            group_f: Vec::new(),
        })
    }

    /// The underlying CWT plan.
    pub fn cwt(&self) -> &Cwt {
        &self.cwt
    }

    /// Output scale `G = 2 ln2/(nv·C_ψ)` (dimensionless).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Synchrosqueeze `signal` (N finite samples, signal unit).
    pub fn transform(&mut self, signal: &[f64]) -> AnalysisResult<Wsst> {
        let mut out = Wsst {
            freqs_hz: Vec::new(),
            voices_per_octave: 0,
            fs_hz: 0.0,
            n_cols: 0,
            data: Vec::new(),
            energy: Vec::new(),
            mean_freq_hz: Vec::new(),
            order: self.config.order,
        };
        self.transform_into(signal, &mut out)?;
        Ok(out)
    }

    /// As [`Synchrosqueezer::transform`], reusing the allocations of `out`
    /// (its previous contents are overwritten).
    pub fn transform_into(&mut self, signal: &[f64], out: &mut Wsst) -> AnalysisResult<()> {
        self.cwt.load(signal)?;
        let n = self.cwt.len();
        let rows = self.cwt.n_rows();
        let refine = self.config.refine_frequency;
        let cells = n * rows;
        let mut data = std::mem::take(&mut out.data);
        let mut energy = std::mem::take(&mut out.energy);
        let mut freq_sum = std::mem::take(&mut out.mean_freq_hz);
        reset(&mut data, cells, Complex32::new(0.0, 0.0));
        reset(&mut energy, if refine { cells } else { 0 }, 0.0);
        reset(&mut freq_sum, if refine { cells } else { 0 }, 0.0);
        let fs = self.config.cwt.fs_hz;
        let grid = Grid::new(&self.config.cwt, rows);
        let threshold2 = (self.config.threshold * self.config.threshold) as f32;
        let gain = self.gain as f32;
        let pad = self.cwt.pad_left();
        let mut sink = Sink {
            n,
            gain,
            data: &mut data,
            energy: &mut energy,
            freq_sum: &mut freq_sum,
            refine,
        };
        let group = SQUEEZE_GROUP.min(rows);
        let zero = Complex32::new(0.0, 0.0);
        self.group_w.resize(group * n, zero);
        self.group_bin.resize(group * n, NO_BIN);
        self.group_f.resize(group * n, 0.0);
        let to_hz = fs / (2.0 * std::f64::consts::PI);
        let order = self.config.order;
        for k0 in (0..rows).step_by(group) {
            let k1 = (k0 + group).min(rows);
            for k in k0..k1 {
                let g = k - k0;
                let out = RowOut {
                    w: &mut self.group_w[g * n..(g + 1) * n],
                    bin: &mut self.group_bin[g * n..(g + 1) * n],
                    f_hz: &mut self.group_f[g * n..(g + 1) * n],
                };
                match order {
                    SsqOrder::First => {
                        self.cwt.compute_rows(k, &[Kernel::Psi, Kernel::DPsi]);
                        let r = &self.cwt.rows;
                        first_order_row(
                            &r[0][pad..pad + n],
                            &r[1][pad..pad + n],
                            threshold2,
                            to_hz as f32,
                            &grid,
                            out,
                        );
                    }
                    SsqOrder::Second => {
                        let kernels = [
                            Kernel::Psi,
                            Kernel::DPsi,
                            Kernel::D2Psi,
                            Kernel::TPsi,
                            Kernel::DTPsi,
                        ];
                        self.cwt.compute_rows(k, &kernels);
                        let a = self.cwt.scale_samples(k);
                        let r = &self.cwt.rows;
                        let view = [
                            &r[0][pad..pad + n],
                            &r[1][pad..pad + n],
                            &r[2][pad..pad + n],
                            &r[3][pad..pad + n],
                            &r[4][pad..pad + n],
                        ];
                        second_order_row(view, a, threshold2, to_hz, &grid, out);
                    }
                }
            }
            // Scatter the group block by block, so that the output cells the
            // group's rows hit stay in cache.
            for b0 in (0..n).step_by(SQUEEZE_BLOCK) {
                let b1 = (b0 + SQUEEZE_BLOCK).min(n);
                for g in 0..k1 - k0 {
                    let base = g * n;
                    for b in b0..b1 {
                        let bin = self.group_bin[base + b];
                        if bin == NO_BIN {
                            continue;
                        }
                        let w = self.group_w[base + b];
                        let f_hz = self.group_f[base + b];
                        let k = grid.exact_bin(bin as usize, f_hz);
                        sink.add(k, b, w, w.norm_sqr(), f_hz);
                    }
                }
            }
        }
        if refine {
            let freqs = self.cwt.freqs_hz();
            for (k, (e_row, f_row)) in energy
                .chunks_exact(n)
                .zip(freq_sum.chunks_exact_mut(n))
                .enumerate()
            {
                let centre = freqs[k] as f32;
                for (e, f) in e_row.iter().zip(f_row.iter_mut()) {
                    *f = if *e > 0.0 { *f / *e } else { centre };
                }
            }
        }
        *out = Wsst {
            freqs_hz: self.cwt.freqs_hz().to_vec(),
            voices_per_octave: self.config.cwt.voices_per_octave,
            fs_hz: fs,
            n_cols: n,
            data,
            energy,
            mean_freq_hz: freq_sum,
            order: self.config.order,
        };
        Ok(())
    }
}

/// One-shot WSST of `signal` with `config`.
pub fn wsst(signal: &[f64], config: WsstConfig) -> AnalysisResult<Wsst> {
    Synchrosqueezer::new(config, signal.len())?.transform(signal)
}

/// Set `v` to `len` copies of `value`, reusing its allocation.
fn reset<T: Copy>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

fn c64(z: Complex32) -> rustfft::num_complex::Complex<f64> {
    rustfft::num_complex::Complex::new(z.re as f64, z.im as f64)
}

/// The output log-frequency grid: row k covers `[edges[k], edges[k+1])` Hz,
/// `edges[k] = f_min·2^{(k − 1/2)/nv}`.
struct Grid {
    nv: f32,
    log2_fmin: f32,
    edges: Vec<f32>,
}

impl Grid {
    fn new(config: &CwtConfig, rows: usize) -> Self {
        let nv = config.voices_per_octave as f64;
        Self {
            nv: nv as f32,
            log2_fmin: config.f_min_hz.log2() as f32,
            edges: (0..=rows)
                .map(|k| (config.f_min_hz * ((k as f64 - 0.5) / nv).exp2()) as f32)
                .collect(),
        }
    }

    /// Approximate row of each frequency (polynomial log2, error < 0.01
    /// row), `NO_BIN` outside the grid (also for NaN and negative values).
    /// Branch-free so that it vectorises; [`Grid::exact_bin`] corrects it.
    fn approximate_bins(&self, f_hz: &[f32], bins: &mut [u16]) {
        let rows = self.edges.len() - 1;
        let (first, last) = (self.edges[0], self.edges[rows]);
        let top = (rows - 1) as f32;
        for (bin, &f) in bins.iter_mut().zip(f_hz) {
            let approx = (self.nv * (fast_log2(f) - self.log2_fmin) + 0.5).clamp(0.0, top);
            let k = approx as i32 as u16;
            *bin = if f >= first && f < last { k } else { NO_BIN };
        }
    }

    /// Exact row of `f_hz` from an approximate row `k` (off by at most one).
    #[inline]
    fn exact_bin(&self, k: usize, f_hz: f32) -> usize {
        let rows = self.edges.len() - 1;
        match (self.edges.get(k), self.edges.get(k + 1)) {
            (Some(&lo), _) if f_hz < lo => k.saturating_sub(1),
            (_, Some(&hi)) if f_hz >= hi => (k + 1).min(rows - 1),
            _ => k,
        }
    }
}

/// log2 of a positive normal f32, absolute error < 1e−4.
#[inline]
pub(crate) fn fast_log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let poly = -1.741_793_9
        + (2.821_202_6 + (-1.469_956_8 + (0.447_179_55 - 0.056_570_85 * m) * m) * m) * m;
    exponent as f32 + poly
}

/// Accumulator of squeezed coefficients.
struct Sink<'a> {
    n: usize,
    gain: f32,
    data: &'a mut [Complex32],
    energy: &'a mut [f32],
    freq_sum: &'a mut [f32],
    refine: bool,
}

impl Sink<'_> {
    #[inline]
    fn add(&mut self, bin: usize, b: usize, w: Complex32, mag2: f32, f_hz: f32) {
        let idx = bin * self.n + b;
        if let Some(t) = self.data.get_mut(idx) {
            *t += w * self.gain;
        }
        if self.refine {
            if let (Some(e), Some(f)) = (self.energy.get_mut(idx), self.freq_sum.get_mut(idx)) {
                *e += mag2;
                *f += mag2 * f_hz;
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::cwt::CwtWavelet;
    use super::*;
    use std::f64::consts::PI;

    /// Middle 90 % of a record of `n` samples.
    pub(crate) fn middle(n: usize) -> std::ops::Range<usize> {
        n / 20..n - n / 20
    }

    pub(crate) fn snr_db(reference: &[f64], estimate: &[f64]) -> f64 {
        let (mut s, mut e) = (0.0, 0.0);
        for (r, x) in reference.iter().zip(estimate) {
            s += r * r;
            e += (r - x) * (r - x);
        }
        10.0 * (s / e).log10()
    }

    fn config(wavelet: CwtWavelet, order: SsqOrder, n: usize) -> WsstConfig {
        WsstConfig {
            cwt: CwtConfig {
                min_pad: n / 4,
                ..CwtConfig::new(wavelet, 10_000.0, 20.0, 2000.0, 32)
            },
            order,
            threshold: 1e-4,
            refine_frequency: false,
        }
    }

    #[test]
    fn unit_cosine_reconstructs_to_unit_amplitude() {
        let (fs, n) = (10_000.0, 1 << 16);
        for wavelet in [
            CwtWavelet::AMOR,
            CwtWavelet::MORLET_13_4,
            CwtWavelet::MORSE_3_60,
        ] {
            for order in [SsqOrder::First, SsqOrder::Second] {
                for f in [60.0, 237.3, 800.0] {
                    let x: Vec<f64> = (0..n)
                        .map(|i| (2.0 * PI * f * i as f64 / fs + 0.4).cos())
                        .collect();
                    let t = wsst(&x, config(wavelet, order, n)).unwrap();
                    let y = t.reconstruct();
                    let mut worst = 0.0f64;
                    for b in middle(n) {
                        let z: f64 = (0..t.n_rows())
                            .map(|k| t.data[k * n + b])
                            .fold(rustfft::num_complex::Complex::new(0.0, 0.0), |s, v| {
                                s + c64(v)
                            })
                            .norm();
                        worst = worst.max((z - 1.0).abs()).max((y[b] - x[b]).abs());
                    }
                    println!(
                        "cosine {wavelet:?} {order:?} f = {f} Hz: max |amp − 1| = {worst:.2e}"
                    );
                    assert!(worst < 1e-3, "{wavelet:?} {order:?} {f}: {worst}");
                }
            }
        }
    }

    /// f(t) = 100 + span·(t/T)² Hz, T = record length; returns (x, f).
    pub(crate) fn quadratic_chirp_span(n: usize, fs: f64, span: f64) -> (Vec<f64>, Vec<f64>) {
        let big_t = n as f64 / fs;
        let mut x = Vec::with_capacity(n);
        let mut f = Vec::with_capacity(n);
        for i in 0..n {
            let t = i as f64 / fs;
            let u = t / big_t;
            f.push(100.0 + span * u * u);
            let phase = 2.0 * PI * (100.0 * t + span * big_t * u * u * u / 3.0);
            x.push(phase.cos());
        }
        (x, f)
    }

    /// Linear chirp 100 → 400 Hz over the record (unit amplitude) and its IF (Hz).
    pub(crate) fn linear_chirp(n: usize, fs: f64) -> (Vec<f64>, Vec<f64>) {
        let big_t = n as f64 / fs;
        let rate = 300.0 / big_t;
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let phase = 2.0 * PI * (100.0 * t + 0.5 * rate * t * t);
                (phase.cos(), 100.0 + rate * t)
            })
            .unzip()
    }

    #[test]
    fn chirp_reconstruction_snr() {
        let (fs, n) = (10_000.0, 1 << 16);
        let (x, _) = linear_chirp(n, fs);
        let r = middle(n);
        for wavelet in [CwtWavelet::MORLET_13_4, CwtWavelet::MORSE_3_60] {
            for order in [SsqOrder::First, SsqOrder::Second] {
                let t = wsst(&x, config(wavelet, order, n)).unwrap();
                let snr = snr_db(&x[r.clone()], &t.reconstruct()[r.clone()]);
                println!("chirp reconstruction {wavelet:?} {order:?}: SNR {snr:.1} dB");
                assert!(snr >= 40.0, "{wavelet:?} {order:?}: {snr}");
            }
        }
    }

    #[test]
    fn second_order_is_more_concentrated_on_quadratic_chirp() {
        // f(t) = 100 + 300 (t/T)² Hz over T = 1.64 s, and a faster one,
        // f(t) = 100 + 1500 (t/T)² Hz over T = 0.41 s.
        let fs = 10_000.0;
        for (n, span) in [(1usize << 14, 300.0), (1 << 12, 1500.0)] {
            let (x, _) = quadratic_chirp_span(n, fs, span);
            for wavelet in [
                CwtWavelet::AMOR,
                CwtWavelet::MORLET_13_4,
                CwtWavelet::MORSE_3_60,
            ] {
                let t1 = wsst(&x, config(wavelet, SsqOrder::First, n)).unwrap();
                let t2 = wsst(&x, config(wavelet, SsqOrder::Second, n)).unwrap();
                let (g1, g2) = (
                    t1.renyi_entropy(3.0).unwrap(),
                    t2.renyi_entropy(3.0).unwrap(),
                );
                let (c1, c2) = (
                    t1.renyi_entropy_per_column(3.0).unwrap(),
                    t2.renyi_entropy_per_column(3.0).unwrap(),
                );
                println!(
                    "Renyi(3) quadratic chirp span {span} Hz, N = {n}, {wavelet:?}: \
                     whole plane first {g1:.3} / second {g2:.3} bits; \
                     per column first {c1:.4} / second {c2:.4} bits"
                );
                assert!(c2 < 0.5 * c1, "{wavelet:?}: {c2} !< {c1}/2");
            }
        }
    }

    #[test]
    fn errors_and_band() {
        let n = 4096;
        let cfg = WsstConfig {
            threshold: -1.0,
            ..config(CwtWavelet::AMOR, SsqOrder::First, n)
        };
        let err = Synchrosqueezer::new(cfg, n).map(|_| ()).unwrap_err();
        assert!(err.to_string().contains("threshold = -1"), "{err}");
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / 10_000.0;
                (2.0 * PI * 100.0 * t).cos() + 0.5 * (2.0 * PI * 1000.0 * t).cos()
            })
            .collect();
        let t = wsst(&x, config(CwtWavelet::MORLET_13_4, SsqOrder::First, n)).unwrap();
        // Band around 100 Hz: rows 20·2^{k/32} in 70..140 Hz.
        let lo = (32.0 * (70.0f64 / 20.0).log2()).ceil() as usize;
        let hi = (32.0 * (140.0f64 / 20.0).log2()).floor() as usize;
        let y = t.reconstruct_band(lo, hi).unwrap();
        let low: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * 100.0 * i as f64 / 10_000.0).cos())
            .collect();
        let r = middle(n);
        assert!(snr_db(&low[r.clone()], &y[r]) > 40.0);
        assert!(t.reconstruct_band(5, 5).is_err());
        assert!(t.reconstruct_ridge(&[0; 3], 1).is_err());
        assert!(t.renyi_entropy(1.0).is_err());
    }
}
