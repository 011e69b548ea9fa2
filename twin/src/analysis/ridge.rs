//! Ridge extraction on a synchrosqueezed transform and instantaneous frequency.
//!
//! A ridge is one row index per sample, `k(b)`, minimising
//! `Σ_b c(k(b), b) + Σ_b P(k(b) − k(b−1))` with the cell cost
//! `c = −ln(|T|²/max|T|² + 1e−12)` (nepers, ≥ 0, at most 27.6) and the jump
//! penalty `P(d) = λ|d|` ([`JumpPenalty::L1`]) or `λd²`
//! ([`JumpPenalty::Quadratic`]) (nepers per row, per row²). Solved exactly by
//! dynamic programming; the minimum over the previous column is a distance
//! transform (two running-min passes for L1, the lower envelope of parabolas
//! for the quadratic penalty), so each column costs O(rows), not O(rows²).
//! Several ridges are extracted one after another: after each, the cells within
//! `band_half_width` rows of it are set to the maximal cost.
//!
//! Instantaneous frequency (Hz) below the bin width: with a transform computed
//! with `refine_frequency`, the `|W|²`-weighted mean of the reassigned
//! frequencies of all cells within `band_half_width` rows of the ridge;
//! otherwise parabolic interpolation of `ln|T|²` over the three rows around the
//! ridge, on the log-frequency axis.

use super::error::{AnalysisError, AnalysisResult};
use super::ssq::{fast_log2, Wsst};

/// Floor of the normalised energy in the cell cost (and cost of removed cells).
const ENERGY_FLOOR: f32 = 1e-12;
/// Columns per block when building the cost matrix.
const COST_BLOCK: usize = 64;

/// Jump penalty between consecutive samples of a ridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JumpPenalty {
    /// `λ·|Δk|`, λ in nepers per row, finite and ≥ 0.
    L1(f64),
    /// `λ·Δk²`, λ in nepers per row², finite and ≥ 0.
    Quadratic(f64),
}

impl JumpPenalty {
    fn validate(&self) -> AnalysisResult<()> {
        let (field, value) = match *self {
            Self::L1(l) => ("penalty.L1", l),
            Self::Quadratic(l) => ("penalty.Quadratic", l),
        };
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(AnalysisError::OutOfRange {
                field,
                value,
                allowed: "finite and >= 0 nepers per row (or row²)".into(),
            })
        }
    }

    /// Penalty of a jump of `d` rows (nepers).
    pub fn of(&self, d: i64) -> f64 {
        match *self {
            Self::L1(l) => l * d.unsigned_abs() as f64,
            Self::Quadratic(l) => l * (d * d) as f64,
        }
    }
}

/// Configuration of [`extract_ridges`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RidgeConfig {
    /// Number of ridges to extract, ≥ 1.
    pub count: usize,
    /// Jump penalty.
    pub penalty: JumpPenalty,
    /// Rows on each side of a ridge removed before the next ridge and used for
    /// its frequency, amplitude and reconstruction.
    pub band_half_width: usize,
}

/// One extracted ridge.
#[derive(Debug, Clone, PartialEq)]
pub struct Ridge {
    /// Row index per sample.
    pub rows: Vec<usize>,
    /// Instantaneous frequency per sample (Hz), refined below the bin width.
    pub freq_hz: Vec<f64>,
    /// Amplitude per sample, `|Σ_{band} T|` (signal unit).
    pub amplitude: Vec<f64>,
    /// Total path cost (nepers).
    pub cost: f64,
}

/// Reusable work space for ridge extraction (cost matrix, back-pointers and
/// per-column buffers).
#[derive(Debug, Default, Clone)]
pub struct RidgeTracker {
    cost: Vec<f32>,
    back: Vec<u16>,
    previous: Vec<f64>,
    transformed: Vec<f64>,
    arg: Vec<u16>,
    envelope_at: Vec<usize>,
    envelope_from: Vec<f64>,
}

impl RidgeTracker {
    /// Empty tracker; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Minimum-cost path through `cost` (row-major `[row][col]`, nepers,
    /// finite; transposed internally) with jump `penalty`. Returns the row per column and the total
    /// cost. At most [`super::cwt::MAX_CWT_ROWS`] rows.
    pub fn path(
        &mut self,
        cost: &[f32],
        n_rows: usize,
        n_cols: usize,
        penalty: JumpPenalty,
    ) -> AnalysisResult<(Vec<usize>, f64)> {
        penalty.validate()?;
        check_shape(cost.len(), n_rows, n_cols)?;
        let mut transposed = vec![0.0f32; cost.len()];
        for (k, row) in cost.chunks_exact(n_cols).enumerate() {
            for (b, &c) in row.iter().enumerate() {
                transposed[b * n_rows + k] = c;
            }
        }
        let mut out = vec![0usize; n_cols];
        let total = self.path_into(&transposed, n_rows, n_cols, penalty, &mut out);
        Ok((out, total))
    }

    fn path_into(
        &mut self,
        cost: &[f32],
        n_rows: usize,
        n_cols: usize,
        penalty: JumpPenalty,
        out: &mut [usize],
    ) -> f64 {
        self.back.resize(n_rows * n_cols, 0);
        for v in [&mut self.previous, &mut self.transformed] {
            v.resize(n_rows, 0.0);
        }
        self.arg.resize(n_rows, 0);
        for (p, &c) in self.previous.iter_mut().zip(&cost[..n_rows]) {
            *p = c as f64;
        }
        for b in 1..n_cols {
            distance_transform(
                penalty,
                &self.previous,
                &mut self.transformed,
                &mut self.arg,
                &mut self.envelope_at,
                &mut self.envelope_from,
            );
            self.back[b * n_rows..(b + 1) * n_rows].copy_from_slice(&self.arg);
            let column = &cost[b * n_rows..(b + 1) * n_rows];
            for ((p, t), c) in self.previous.iter_mut().zip(&self.transformed).zip(column) {
                *p = t + *c as f64;
            }
        }
        let (mut best, mut total) = (0usize, f64::INFINITY);
        for (k, &d) in self.previous.iter().enumerate() {
            if d < total {
                total = d;
                best = k;
            }
        }
        for b in (0..n_cols).rev() {
            out[b] = best;
            if b > 0 {
                best = self.back[b * n_rows + best] as usize;
            }
        }
        total
    }

    /// Extract `config.count` ridges from `wsst`, strongest first.
    pub fn extract(&mut self, wsst: &Wsst, config: &RidgeConfig) -> AnalysisResult<Vec<Ridge>> {
        config.penalty.validate()?;
        if config.count == 0 {
            return Err(AnalysisError::CountOutOfRange {
                field: "count",
                value: 0,
                allowed: ">= 1 ridge".into(),
            });
        }
        let (n_rows, n_cols) = (wsst.n_rows(), wsst.n_cols);
        check_shape(wsst.data.len(), n_rows, n_cols)?;
        let max_energy = wsst
            .data
            .iter()
            .map(|t| t.norm_sqr())
            .fold(0.0f32, f32::max);
        if !(max_energy > 0.0 && max_energy.is_finite()) {
            return Err(AnalysisError::OutOfRange {
                field: "max |T|^2",
                value: max_energy as f64,
                allowed: "finite and > 0 (transform is all zero)".into(),
            });
        }
        let inv = 1.0 / max_energy;
        let removed = -(ENERGY_FLOOR.ln());
        self.cost.clear();
        // Column-major cost `[b][k]`, built in blocks of columns so that both
        // the reads of T and the writes stay in cache. Polynomial log2 (error
        // < 1e−4 bit): costs need no more precision.
        let to_nepers = -std::f32::consts::LN_2;
        self.cost.resize(n_rows * n_cols, 0.0);
        for b0 in (0..n_cols).step_by(COST_BLOCK) {
            let b1 = (b0 + COST_BLOCK).min(n_cols);
            for k in 0..n_rows {
                let row = &wsst.data[k * n_cols + b0..k * n_cols + b1];
                for (i, t) in row.iter().enumerate() {
                    self.cost[(b0 + i) * n_rows + k] =
                        to_nepers * fast_log2(t.norm_sqr() * inv + ENERGY_FLOOR);
                }
            }
        }
        let mut cost = std::mem::take(&mut self.cost);
        let mut ridges = Vec::with_capacity(config.count);
        for _ in 0..config.count {
            let mut rows = vec![0usize; n_cols];
            let total = self.path_into(&cost, n_rows, n_cols, config.penalty, &mut rows);
            for (b, &r) in rows.iter().enumerate() {
                let lo = r.saturating_sub(config.band_half_width);
                let hi = (r + config.band_half_width).min(n_rows - 1);
                for k in lo..=hi {
                    cost[b * n_rows + k] = removed;
                }
            }
            let freq_hz = instantaneous_frequency(wsst, &rows, config.band_half_width)?;
            let amplitude = wsst
                .ridge_sum(&rows, config.band_half_width)?
                .iter()
                .map(|z| z.norm())
                .collect();
            ridges.push(Ridge {
                rows,
                freq_hz,
                amplitude,
                cost: total,
            });
        }
        self.cost = cost;
        Ok(ridges)
    }
}

fn check_shape(len: usize, n_rows: usize, n_cols: usize) -> AnalysisResult<()> {
    if n_rows == 0 || n_rows > super::cwt::MAX_CWT_ROWS {
        return Err(AnalysisError::CountOutOfRange {
            field: "n_rows",
            value: n_rows,
            allowed: format!("1..={}", super::cwt::MAX_CWT_ROWS),
        });
    }
    if n_cols == 0 || n_rows.checked_mul(n_cols) != Some(len) {
        return Err(AnalysisError::CountOutOfRange {
            field: "cost.len()",
            value: len,
            allowed: format!("n_rows·n_cols = {n_rows}·{n_cols} with n_cols >= 1"),
        });
    }
    Ok(())
}

/// `out[k] = min_j d[j] + P(k − j)`, `arg[k]` the minimising j. O(len).
fn distance_transform(
    penalty: JumpPenalty,
    d: &[f64],
    out: &mut [f64],
    arg: &mut [u16],
    envelope_at: &mut Vec<usize>,
    envelope_from: &mut Vec<f64>,
) {
    let n = d.len();
    match penalty {
        JumpPenalty::Quadratic(lambda) if lambda > 0.0 => {
            // Felzenszwalb–Huttenlocher lower envelope of parabolas.
            envelope_at.clear();
            envelope_from.clear();
            envelope_at.push(0);
            envelope_from.push(f64::NEG_INFINITY);
            for q in 1..n {
                let fq = d[q] + lambda * (q * q) as f64;
                loop {
                    let v = envelope_at[envelope_at.len() - 1];
                    let s =
                        (fq - (d[v] + lambda * (v * v) as f64)) / (2.0 * lambda * (q - v) as f64);
                    if s <= envelope_from[envelope_from.len() - 1] && envelope_at.len() > 1 {
                        envelope_at.pop();
                        envelope_from.pop();
                    } else {
                        envelope_at.push(q);
                        envelope_from.push(s);
                        break;
                    }
                }
            }
            let mut j = 0;
            for q in 0..n {
                while j + 1 < envelope_at.len() && envelope_from[j + 1] < q as f64 {
                    j += 1;
                }
                let v = envelope_at[j];
                let dq = q as f64 - v as f64;
                out[q] = d[v] + lambda * dq * dq;
                arg[q] = v as u16;
            }
        }
        _ => {
            let lambda = match penalty {
                JumpPenalty::L1(l) => l,
                JumpPenalty::Quadratic(_) => 0.0,
            };
            // min_j d[j] + λ|k − j| = min(λk + min_{j<=k} (d[j] − λj),
            // −λk + min_{j>=k} (d[j] + λj)): two independent running minima
            // (interleaved in one loop, `a < b ? a : b` compiles to `minsd`),
            // then an elementwise combine.
            envelope_from.resize(n, 0.0);
            envelope_at.resize(n, 0);
            let (mut up, mut up_j) = (f64::INFINITY, 0u16);
            let (mut down, mut down_j) = (f64::INFINITY, 0usize);
            for i in 0..n {
                let e = d[i] - lambda * i as f64;
                up_j = if e < up { i as u16 } else { up_j };
                up = if e < up { e } else { up };
                out[i] = up + lambda * i as f64;
                arg[i] = up_j;
                let k = n - 1 - i;
                let e = d[k] + lambda * k as f64;
                down_j = if e < down { k } else { down_j };
                down = if e < down { e } else { down };
                envelope_from[k] = down - lambda * k as f64;
                envelope_at[k] = down_j;
            }
            for k in 0..n {
                let candidate = envelope_from[k];
                let take = candidate < out[k];
                out[k] = if take { candidate } else { out[k] };
                arg[k] = if take { envelope_at[k] as u16 } else { arg[k] };
            }
        }
    }
}

/// Extract ridges from `wsst` with a fresh [`RidgeTracker`].
pub fn extract_ridges(wsst: &Wsst, config: &RidgeConfig) -> AnalysisResult<Vec<Ridge>> {
    RidgeTracker::new().extract(wsst, config)
}

/// Instantaneous frequency (Hz) along `rows` (one row per sample), refined
/// below the bin width as described in the module docs.
pub fn instantaneous_frequency(
    wsst: &Wsst,
    rows: &[usize],
    half_width: usize,
) -> AnalysisResult<Vec<f64>> {
    wsst.check_ridge(rows)?;
    let (n, n_rows) = (wsst.n_cols, wsst.n_rows());
    let refined =
        wsst.energy.len() == wsst.data.len() && wsst.mean_freq_hz.len() == wsst.data.len();
    let nv = wsst.voices_per_octave as f64;
    let f_min = wsst.freqs_hz[0];
    Ok(rows
        .iter()
        .enumerate()
        .map(|(b, &r)| {
            if refined {
                let lo = r.saturating_sub(half_width);
                let hi = (r + half_width).min(n_rows - 1);
                let (mut e, mut ef) = (0.0f64, 0.0f64);
                for k in lo..=hi {
                    let i = k * n + b;
                    let w = wsst.energy[i] as f64;
                    e += w;
                    ef += w * wsst.mean_freq_hz[i] as f64;
                }
                if e > 0.0 {
                    return ef / e;
                }
            }
            let level = |k: usize| (wsst.data[k * n + b].norm_sqr() as f64 + 1e-300).ln();
            let delta = if r > 0 && r + 1 < n_rows {
                let (l, c, h) = (level(r - 1), level(r), level(r + 1));
                let curvature = l - 2.0 * c + h;
                if curvature < 0.0 {
                    (0.5 * (l - h) / curvature).clamp(-0.5, 0.5)
                } else {
                    0.0
                }
            } else {
                0.0
            };
            f_min * ((r as f64 + delta) / nv).exp2()
        })
        .collect())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::cwt::{CwtConfig, CwtWavelet};
    use super::super::ssq::tests::{linear_chirp, middle};
    use super::super::ssq::{wsst, SsqOrder, WsstConfig};
    use super::*;
    use proptest::prelude::*;

    fn brute_force(cost: &[f32], rows: usize, cols: usize, p: JumpPenalty) -> (Vec<usize>, f64) {
        let mut d: Vec<f64> = (0..rows).map(|k| cost[k * cols] as f64).collect();
        let mut back = vec![0usize; rows * cols];
        for b in 1..cols {
            let mut next = vec![0.0; rows];
            for k in 0..rows {
                let (mut best, mut arg) = (f64::INFINITY, 0);
                for (j, dj) in d.iter().enumerate() {
                    let v = dj + p.of(k as i64 - j as i64);
                    if v < best {
                        best = v;
                        arg = j;
                    }
                }
                next[k] = best + cost[k * cols + b] as f64;
                back[b * rows + k] = arg;
            }
            d = next;
        }
        let (mut k, mut total) = (0, f64::INFINITY);
        for (j, &v) in d.iter().enumerate() {
            if v < total {
                total = v;
                k = j;
            }
        }
        let mut path = vec![0; cols];
        for b in (0..cols).rev() {
            path[b] = k;
            if b > 0 {
                k = back[b * rows + k];
            }
        }
        (path, total)
    }

    fn path_cost(cost: &[f32], cols: usize, path: &[usize], p: JumpPenalty) -> f64 {
        let mut total = 0.0;
        for (b, &k) in path.iter().enumerate() {
            total += cost[k * cols + b] as f64;
            if b > 0 {
                total += p.of(k as i64 - path[b - 1] as i64);
            }
        }
        total
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn dp_equals_brute_force(
            rows in 1usize..24,
            cols in 1usize..30,
            seed in any::<u64>(),
            lambda in 0.0f64..3.0,
            quadratic in any::<bool>(),
        ) {
            let mut state = seed | 1;
            let cost: Vec<f32> = (0..rows * cols)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    (state >> 40) as f32 / (1u64 << 24) as f32 * 10.0
                })
                .collect();
            let p = if quadratic { JumpPenalty::Quadratic(lambda) } else { JumpPenalty::L1(lambda) };
            let (fast, fast_total) = RidgeTracker::new().path(&cost, rows, cols, p).unwrap();
            let (slow, slow_total) = brute_force(&cost, rows, cols, p);
            prop_assert!((fast_total - slow_total).abs() < 1e-9 * (1.0 + slow_total.abs()));
            prop_assert!((path_cost(&cost, cols, &fast, p) - fast_total).abs() < 1e-6);
            // Random real costs: the optimum is unique almost surely.
            prop_assert_eq!(fast, slow);
        }
    }

    /// Deterministic standard-normal samples (xorshift64* + Box–Muller).
    pub(crate) fn gaussian(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed.max(1);
        let mut uniform = || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                (-2.0 * uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * uniform()).cos()
            })
            .collect()
    }

    fn chirp_if_rms(
        x: &[f64],
        truth: &[f64],
        order: SsqOrder,
        refine: bool,
        threshold: f64,
    ) -> f64 {
        let n = x.len();
        let config = WsstConfig {
            cwt: CwtConfig {
                min_pad: n / 4,
                ..CwtConfig::new(CwtWavelet::MORSE_3_60, 10_000.0, 50.0, 1000.0, 32)
            },
            order,
            threshold,
            refine_frequency: refine,
        };
        let t = wsst(x, config).unwrap();
        let ridge_config = RidgeConfig {
            count: 1,
            penalty: JumpPenalty::L1(1.0),
            band_half_width: 4,
        };
        let ridges = extract_ridges(&t, &ridge_config).unwrap();
        let r = middle(n);
        let sq: f64 = r
            .clone()
            .map(|b| (ridges[0].freq_hz[b] - truth[b]).powi(2))
            .sum();
        (sq / r.len() as f64).sqrt()
    }

    #[test]
    fn chirp_instantaneous_frequency() {
        let (fs, n) = (10_000.0, 1 << 16);
        let (x, truth) = linear_chirp(n, fs);
        // 10 dB SNR: signal power 1/2, noise variance 0.05.
        let sigma = (0.5f64 / 10.0).sqrt();
        let noisy: Vec<f64> = x
            .iter()
            .zip(gaussian(n, 0x5eed))
            .map(|(s, g)| s + sigma * g)
            .collect();
        for order in [SsqOrder::First, SsqOrder::Second] {
            let clean = chirp_if_rms(&x, &truth, order, true, 1e-3);
            let parabolic = chirp_if_rms(&x, &truth, order, false, 1e-3);
            let noise = chirp_if_rms(&noisy, &truth, order, true, 1e-3);
            println!(
                "chirp IF RMS {order:?}: clean {clean:.4} Hz (refined), {parabolic:.3} Hz (parabolic), 10 dB SNR {noise:.4} Hz"
            );
            assert!(clean <= 0.05, "{order:?} clean {clean}");
            assert!(noise <= 0.5, "{order:?} noisy {noise}");
        }
    }

    #[test]
    fn two_tones_two_ridges_and_errors() {
        let (fs, n) = (10_000.0, 1 << 15);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (2.0 * std::f64::consts::PI * 120.0 * t).cos()
                    + 0.3 * (2.0 * std::f64::consts::PI * 480.0 * t).sin()
            })
            .collect();
        let config = WsstConfig {
            refine_frequency: true,
            threshold: 1e-3,
            ..WsstConfig::new(CwtConfig {
                min_pad: n / 4,
                ..CwtConfig::new(CwtWavelet::MORLET_13_4, fs, 50.0, 1000.0, 32)
            })
        };
        let t = wsst(&x, config).unwrap();
        let rc = RidgeConfig {
            count: 2,
            penalty: JumpPenalty::Quadratic(0.5),
            band_half_width: 3,
        };
        let ridges = extract_ridges(&t, &rc).unwrap();
        for (ridge, (f, a)) in ridges.iter().zip([(120.0, 1.0), (480.0, 0.3)]) {
            let (mut df, mut da) = (0.0f64, 0.0f64);
            for b in middle(n) {
                df = df.max((ridge.freq_hz[b] - f).abs());
                da = da.max((ridge.amplitude[b] - a).abs() / a);
            }
            println!(
                "two tones, ridge at {f} Hz: max |Δf| {df:.2e} Hz, max relative |Δa| {da:.2e}"
            );
            assert!(df < 0.01 && da < 5e-3, "{f}: {df} {da}");
        }
        let bad = RidgeConfig {
            penalty: JumpPenalty::L1(-1.0),
            ..rc
        };
        let err = extract_ridges(&t, &bad).unwrap_err();
        assert!(err.to_string().contains("penalty.L1 = -1"), "{err}");
        assert!(RidgeTracker::new()
            .path(&[0.0; 5], 2, 3, JumpPenalty::L1(1.0))
            .is_err());
    }
}
