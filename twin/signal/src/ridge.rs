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

use rayon::prelude::*;

use super::error::{AnalysisError, AnalysisResult};
use super::ssq::{fast_log2, Wsst};

/// Floor of the normalised energy in the cell cost (and cost of removed cells).
const ENERGY_FLOOR: f32 = 1e-12;
/// Columns per block when building the cost matrix.
const COST_BLOCK: usize = 64;
/// Columns per chunk of the pipelined cost build (one chunk is built while
/// the DP walks the previous one).
const PIPE_COLS: usize = 4096;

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
    envelope_at: Vec<usize>,
    envelope_from: Vec<f64>,
    /// `d[q] + λq²` of the quadratic distance transform.
    lifted: Vec<f64>,
    /// Lifted values of the lower envelope's parabolas.
    stacked: Vec<f64>,
    /// `1/(2λd)` for jumps of d rows (quadratic penalty).
    inverse_span: Vec<f64>,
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
        let total = self.path_into(&mut transposed, n_rows, n_cols, penalty, &mut out, None);
        Ok((out, total))
    }

    /// Dynamic programming over the column-major `cost` (`[b][k]`); with
    /// `source`, `cost` is built from the transform while the DP runs: each
    /// chunk of `PIPE_COLS` columns is built on one thread while the DP
    /// walks the previous chunk on another (the DP is sequential in time).
    fn path_into(
        &mut self,
        cost: &mut [f32],
        n_rows: usize,
        n_cols: usize,
        penalty: JumpPenalty,
        out: &mut [usize],
        source: Option<CostSource<'_>>,
    ) -> f64 {
        self.back.resize(n_rows * n_cols, 0);
        for v in [
            &mut self.previous,
            &mut self.transformed,
            &mut self.lifted,
            &mut self.stacked,
        ] {
            v.resize(n_rows, 0.0);
        }
        self.envelope_at.resize(n_rows, 0);
        self.envelope_from.resize(n_rows, 0.0);
        if let JumpPenalty::Quadratic(lambda) = penalty {
            self.inverse_span.clear();
            self.inverse_span
                .extend((0..n_rows).map(|d| 1.0 / (2.0 * lambda * d as f64)));
        }
        let chunk = PIPE_COLS * n_rows;
        if let Some(src) = &source {
            let first = chunk.min(cost.len());
            src.fill_parallel(0, &mut cost[..first]);
        }
        for (p, &c) in self.previous.iter_mut().zip(&cost[..n_rows]) {
            *p = c as f64;
        }
        let mut work = DistanceWork {
            envelope_at: &mut self.envelope_at,
            envelope_from: &mut self.envelope_from,
            lifted: &mut self.lifted,
            stacked: &mut self.stacked,
            inverse_span: &self.inverse_span,
        };
        let (previous, transformed) = (&mut self.previous, &mut self.transformed);
        let mut col0 = 0;
        while col0 < n_cols {
            let col1 = (col0 + PIPE_COLS).min(n_cols);
            let (done, rest) = cost.split_at_mut(col1 * n_rows);
            let this = &done[col0 * n_rows..];
            let back = &mut self.back[col0 * n_rows..col1 * n_rows];
            let work = &mut work;
            let (previous, transformed) = (&mut *previous, &mut *transformed);
            let mut dp = move || {
                for (j, (column, arg)) in this
                    .chunks_exact(n_rows)
                    .zip(back.chunks_exact_mut(n_rows))
                    .enumerate()
                {
                    if col0 + j == 0 {
                        continue;
                    }
                    // D_b[k] = min_j D_{b−1}[j] + P(k − j) + c_b[k]; `arg` is
                    // the column's back-pointer row.
                    distance_transform(penalty, previous, column, transformed, arg, work);
                    std::mem::swap(previous, transformed);
                }
            };
            match &source {
                Some(src) if !rest.is_empty() => {
                    let next_len = chunk.min(rest.len());
                    let next = &mut rest[..next_len];
                    rayon::join(dp, || src.fill(col1, next));
                }
                _ => dp(),
            }
            col0 = col1;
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
        // A maximum does not depend on the order of the reduction.
        let max_energy = wsst
            .data
            .par_chunks(1 << 16)
            .map(|c| c.iter().map(|t| t.norm_sqr()).fold(0.0f32, f32::max))
            .reduce(|| 0.0f32, f32::max);
        if !(max_energy > 0.0 && max_energy.is_finite()) {
            return Err(AnalysisError::OutOfRange {
                field: "max |T|^2",
                value: max_energy as f64,
                allowed: "finite and > 0 (transform is all zero)".into(),
            });
        }
        let inv = 1.0 / max_energy;
        let removed = -(ENERGY_FLOOR.ln());
        let mut cost = std::mem::take(&mut self.cost);
        cost.clear();
        cost.resize(n_rows * n_cols, 0.0);
        let mut source = Some(CostSource {
            wsst,
            inv,
            n_rows,
            n_cols,
        });
        let mut ridges = Vec::with_capacity(config.count);
        for _ in 0..config.count {
            let mut rows = vec![0usize; n_cols];
            // The first path builds the cost matrix as it goes.
            let total = self.path_into(
                &mut cost,
                n_rows,
                n_cols,
                config.penalty,
                &mut rows,
                source.take(),
            );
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

/// Builds the column-major cell cost `c = −ln(|T|²/max|T|² + 1e−12)`
/// (nepers) of a transform, in blocks of `COST_BLOCK` columns so that both
/// the reads of T and the transposed writes stay in cache. Polynomial log2
/// (error < 1e−4 bit): costs need no more precision.
struct CostSource<'a> {
    wsst: &'a Wsst,
    /// `1/max|T|²` (per signal unit²).
    inv: f32,
    n_rows: usize,
    n_cols: usize,
}

impl CostSource<'_> {
    /// Columns `b0..b0 + block.len()/n_rows` into `block` (`[b][k]`).
    fn fill(&self, b0: usize, block: &mut [f32]) {
        let (n_rows, n_cols) = (self.n_rows, self.n_cols);
        let to_nepers = -std::f32::consts::LN_2;
        for (j, sub) in block.chunks_mut(COST_BLOCK * n_rows).enumerate() {
            let c0 = b0 + j * COST_BLOCK;
            let width = sub.len() / n_rows;
            for k in 0..n_rows {
                let start = k * n_cols + c0;
                let row = &self.wsst.data[start..start + width];
                for (i, t) in row.iter().enumerate() {
                    sub[i * n_rows + k] =
                        to_nepers * fast_log2(t.norm_sqr() * self.inv + ENERGY_FLOOR);
                }
            }
        }
    }

    /// As [`CostSource::fill`], blocks in parallel.
    fn fill_parallel(&self, b0: usize, block: &mut [f32]) {
        block
            .par_chunks_mut(COST_BLOCK * self.n_rows)
            .enumerate()
            .for_each(|(j, sub)| self.fill(b0 + j * COST_BLOCK, sub));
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

/// Work buffers of [`distance_transform`] (`len` = rows each).
struct DistanceWork<'a> {
    envelope_at: &'a mut [usize],
    envelope_from: &'a mut [f64],
    lifted: &'a mut [f64],
    /// Lifted value of each envelope entry (quadratic penalty only).
    stacked: &'a mut [f64],
    /// `1/(2λd)` for d = 0..len (quadratic penalty only).
    inverse_span: &'a [f64],
}

/// `out[k] = min_j d[j] + P(k − j) + c[k]`, `arg[k]` the minimising j. O(len).
fn distance_transform(
    penalty: JumpPenalty,
    d: &[f64],
    c: &[f32],
    out: &mut [f64],
    arg: &mut [u16],
    work: &mut DistanceWork<'_>,
) {
    let n = d.len();
    let (c, out, arg) = (&c[..n], &mut out[..n], &mut arg[..n]);
    match penalty {
        JumpPenalty::Quadratic(lambda) if lambda > 0.0 && work.inverse_span.len() >= n => {
            // Felzenszwalb–Huttenlocher lower envelope of the parabolas
            // q ↦ d[v] + λ(q − v)²: `at[0..=top]` are the envelope's parabolas,
            // `from[i]` where parabola `at[i]` starts to be the lowest. The
            // intersection of the parabolas of v < q is at
            // s = (d[q] + λq² − d[v] − λv²)/(2λ(q − v)).
            let at = &mut work.envelope_at[..n];
            let from = &mut work.envelope_from[..n];
            let lifted = &mut work.lifted[..n];
            let inverse_span = &work.inverse_span[..n];
            for (q, (l, &dq)) in lifted.iter_mut().zip(d).enumerate() {
                *l = dq + lambda * (q * q) as f64;
            }
            // The top of the stack is kept in registers (`v_top`, `l_top`,
            // `f_top`), and each entry's lifted value is stacked with it
            // (`stacked`), so the pop/push decisions do not wait on
            // dependent loads.
            let stacked = &mut work.stacked[..n];
            let mut top = 0usize;
            at[0] = 0;
            from[0] = f64::NEG_INFINITY;
            stacked[0] = lifted[0];
            let (mut v_top, mut l_top, mut f_top) = (0usize, lifted[0], f64::NEG_INFINITY);
            for q in 1..n {
                let lq = lifted[q];
                loop {
                    let s = (lq - l_top) * inverse_span[q - v_top];
                    if s <= f_top && top > 0 {
                        top -= 1;
                        v_top = at[top];
                        l_top = stacked[top];
                        f_top = from[top];
                    } else {
                        top += 1;
                        at[top] = q;
                        from[top] = s;
                        stacked[top] = lq;
                        (v_top, l_top, f_top) = (q, lq, s);
                        break;
                    }
                }
            }
            // Parabola `at[j]` is the lowest for the integers q with
            // from[j] < q ≤ from[j + 1] (q = 0 in the first one): fill the
            // output segment by segment.
            let mut q = 0usize;
            for j in 0..=top {
                let end = if j < top {
                    let e = from[j + 1];
                    if e < 0.0 {
                        0
                    } else {
                        (e.floor() as usize).saturating_add(1).min(n)
                    }
                } else {
                    n
                };
                let v = at[j];
                let dv = d[v];
                while q < end {
                    let dq = q as f64 - v as f64;
                    out[q] = dv + lambda * dq * dq + c[q] as f64;
                    arg[q] = v as u16;
                    q += 1;
                }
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
            let envelope_from = &mut work.envelope_from[..n];
            let envelope_at = &mut work.envelope_at[..n];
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
                let best = if take { candidate } else { out[k] };
                out[k] = best + c[k] as f64;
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
    // Columns are independent: computed in parallel, collected in order.
    Ok(rows
        .par_iter()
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

    /// The first ridge of `extract` (cost built in chunks while the DP runs)
    /// equals `path` on the same cost matrix, across chunk boundaries.
    #[test]
    fn pipelined_cost_build_equals_path() {
        let (rows, cols) = (23usize, 2 * PIPE_COLS + 123);
        let noise = gaussian(2 * rows * cols, 99);
        let data: Vec<crate::cwt::Complex32> = noise
            .chunks_exact(2)
            .map(|z| crate::cwt::Complex32::new(z[0] as f32, z[1] as f32))
            .collect();
        let max = data.iter().map(|t| t.norm_sqr()).fold(0.0f32, f32::max);
        let cost: Vec<f32> = data
            .iter()
            .map(|t| -std::f32::consts::LN_2 * fast_log2(t.norm_sqr() * (1.0 / max) + ENERGY_FLOOR))
            .collect();
        let wsst = Wsst {
            freqs_hz: (0..rows).map(|k| 20.0 * (k as f64 / 32.0).exp2()).collect(),
            voices_per_octave: 32,
            fs_hz: 10_000.0,
            n_cols: cols,
            data,
            energy: Vec::new(),
            mean_freq_hz: Vec::new(),
            order: crate::ssq::SsqOrder::First,
        };
        for penalty in [JumpPenalty::Quadratic(0.5), JumpPenalty::L1(1.0)] {
            let rc = RidgeConfig {
                count: 1,
                penalty,
                band_half_width: 2,
            };
            let ridge = RidgeTracker::new().extract(&wsst, &rc).unwrap();
            let (path, total) = RidgeTracker::new()
                .path(&cost, rows, cols, penalty)
                .unwrap();
            assert_eq!(ridge[0].rows, path, "{penalty:?}");
            assert_eq!(ridge[0].cost, total, "{penalty:?}");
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
        // Tolerances: 10× the clean RMS errors measured (1.8e-3 Hz first order, 1.1e-4 Hz
        // second), and 0.5 Hz at 10 dB SNR (measured 0.45 Hz and 0.36 Hz: the noise sets it).
        for (order, key, clean_tol, noise_tol) in [
            (SsqOrder::First, "signal.chirp_if.first_order", 1.8e-2, 0.5),
            (
                SsqOrder::Second,
                "signal.chirp_if.second_order",
                1.1e-3,
                0.5,
            ),
        ] {
            let clean = chirp_if_rms(&x, &truth, order, true, 1e-3);
            let parabolic = chirp_if_rms(&x, &truth, order, false, 1e-3);
            let noise = chirp_if_rms(&noisy, &truth, order, true, 1e-3);
            println!(
                "chirp IF RMS {order:?}: clean {clean:.4} Hz (refined), {parabolic:.3} Hz (parabolic), 10 dB SNR {noise:.4} Hz"
            );
            assert!(
                clean <= clean_tol,
                "{order:?} clean {clean:.2e} Hz (measured 1.8e-3 Hz first order, 1.1e-4 Hz second)"
            );
            assert!(
                noise <= noise_tol,
                "{order:?} at 10 dB SNR {noise:.3} Hz (measured 0.45 Hz first order, 0.36 Hz second)"
            );
            crate::figures::figure(
                key,
                &format!(
                    "linear chirp 100 → 400 Hz: RMS error of the {order:?}-order WSST ridge's frequency against the chirp's, clean and at 10 dB SNR"
                ),
                format!("{clean:.1e} Hz, {noise:.2} Hz"),
            );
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
