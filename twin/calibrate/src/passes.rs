//! A probe record read in passes, from memory or from its file, and cut into overlapping blocks
//! for the spectral derivatives: what lets every fit run in memory bounded by its block, not by
//! the record.
//!
//! # Blocks
//!
//! The fits differentiate the record spectrally ([`crate::spectral_derivatives`]) and drop
//! [`LowPass::edge_samples`](crate::LowPass::edge_samples) rows at each end, where the mirror
//! extension disturbs the filter. A long record is differentiated in blocks of `L` samples that
//! overlap by `2·margin` (`margin ≥` the edge): block `b` gives the rows `margin..L − margin` of
//! itself (from the record's edge at the record's first and last sample), so that the rows of
//! consecutive blocks tile the record's rows exactly. The same filter acts on every column of a
//! block, so each block's rows satisfy the filtered equation as the whole record's do; a record no
//! longer than one block is differentiated whole, as in memory. The disc angle `φ` is integrated
//! over the whole record (trapezoidal, `φ = 0` at the first sample) and handed to each block.

use crate::record::Samples;
use crate::Result;
use rustfft::num_complex::Complex64;
use std::ops::Range;
use std::path::{Path, PathBuf};
use twin_signal::probes::{ProbeRecord, ProbeScan, Source, TimeRange};

/// Samples of a block when the fit does not say (`2^17`, about 26 MB of working arrays), or ten
/// margins when that is more.
pub const DEFAULT_BLOCK_SAMPLES: usize = 1 << 17;

/// What the passes over a record know in advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordInfo {
    /// Samples on the even grid.
    pub samples: usize,
    /// Sampling interval \[s\].
    pub dt: f64,
    /// Time of the first sample \[s\] (the record's time base).
    pub t0: f64,
    /// Lowest and highest shaft speed [rad/s].
    pub speed_range: [f64; 2],
    /// Mean of `x + iy` \[m\].
    pub mean_z: Complex64,
}

impl RecordInfo {
    /// Largest |speed| [rad/s].
    pub fn max_abs_speed(&self) -> f64 {
        self.speed_range[0].abs().max(self.speed_range[1].abs())
    }
}

/// A probe record with a speed column that can be read from its start again, sample by sample on
/// the even grid: [`InMemory`] (a [`ProbeRecord`]) or [`ProbeFile`] (a CSV, one parse per pass).
pub trait RecordPasses {
    /// The record's length, sampling and ranges.
    fn info(&self) -> &RecordInfo;
    /// Hands every sample `(index, x [m], y [m], speed [rad/s])` to `f`, in order.
    fn pass(&self, f: &mut dyn FnMut(usize, f64, f64, f64) -> Result<()>) -> Result<()>;
}

/// A [`ProbeRecord`] in memory, checked once (speed column, at least 16 samples, finite values,
/// even sampling to 1e-6).
#[derive(Debug, Clone, Copy)]
pub struct InMemory<'a> {
    samples: Samples<'a>,
    x: &'a [f64],
    y: &'a [f64],
    info: RecordInfo,
}

impl<'a> InMemory<'a> {
    /// The checked view of `record`.
    pub fn new(record: &'a ProbeRecord) -> Result<Self> {
        let samples = Samples::of(record)?;
        let speed = samples.speed();
        let (lo, hi) = speed
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
                (a.min(s), b.max(s))
            });
        let n = samples.len();
        let mean_z = record
            .x
            .iter()
            .zip(&record.y)
            .map(|(&a, &b)| Complex64::new(a, b))
            .sum::<Complex64>()
            / n as f64;
        Ok(Self {
            samples,
            x: &record.x,
            y: &record.y,
            info: RecordInfo {
                samples: n,
                dt: samples.dt(),
                t0: samples.time(0),
                speed_range: [lo, hi],
                mean_z,
            },
        })
    }
}

impl RecordPasses for InMemory<'_> {
    fn info(&self) -> &RecordInfo {
        &self.info
    }
    fn pass(&self, f: &mut dyn FnMut(usize, f64, f64, f64) -> Result<()>) -> Result<()> {
        for (i, ((&x, &y), &s)) in self
            .x
            .iter()
            .zip(self.y)
            .zip(self.samples.speed())
            .enumerate()
        {
            f(i, x, y, s)?;
        }
        Ok(())
    }
}

/// A probe CSV read as a stream: scanned once ([`ProbeScan`]: sampling, ranges), then parsed
/// again for every pass, in memory bounded by the reader's buffer.
#[derive(Debug, Clone)]
pub struct ProbeFile {
    path: PathBuf,
    scan: ProbeScan,
    info: RecordInfo,
}

impl ProbeFile {
    /// Scans `path` within `range`; the record needs a speed column
    /// ([`crate::CalibrationError::MissingSpeed`] otherwise).
    pub fn open(path: &Path, range: TimeRange) -> Result<Self> {
        let scan = ProbeScan::scan(Source::File(path), range)?;
        let speed_range = scan
            .speed_range_rad_s
            .ok_or(crate::CalibrationError::MissingSpeed)?;
        let info = RecordInfo {
            samples: scan.rows,
            dt: scan.dt,
            t0: scan.first_time_s,
            speed_range,
            mean_z: Complex64::new(scan.mean_m[0], scan.mean_m[1]),
        };
        Ok(Self {
            path: path.to_owned(),
            scan,
            info,
        })
    }

    /// The first pass's findings (separator, lines, sampling).
    pub fn scan(&self) -> &ProbeScan {
        &self.scan
    }
}

impl RecordPasses for ProbeFile {
    fn info(&self) -> &RecordInfo {
        &self.info
    }
    fn pass(&self, f: &mut dyn FnMut(usize, f64, f64, f64) -> Result<()>) -> Result<()> {
        self.scan.for_each_sample(Source::File(&self.path), |s| {
            f(s.index, s.x, s.y, s.speed_rad_s)
        })
    }
}

/// One block of the record: the samples `start..start + z.len()` (global indices).
pub(crate) struct Block<'a> {
    /// Global index of the block's first sample.
    pub(crate) start: usize,
    /// `x + iy` \[m\].
    pub(crate) z: &'a [Complex64],
    /// `e^{iφ}`.
    pub(crate) e: &'a [Complex64],
    /// Speed [rad/s].
    pub(crate) speed: &'a [f64],
    /// The block's own rows (local indices).
    pub(crate) rows: Range<usize>,
}

/// Reads `rec` once and hands it to `f` in blocks of `len` samples overlapping by `2·margin`
/// (module docs); `edge` rows are dropped at the record's ends. `len` is raised to
/// `4·margin + 16` when shorter.
pub(crate) fn for_each_block(
    rec: &dyn RecordPasses,
    len: usize,
    margin: usize,
    edge: usize,
    f: &mut dyn FnMut(&Block<'_>) -> Result<()>,
) -> Result<()> {
    let info = *rec.info();
    let n = info.samples;
    let len = len.max(4 * margin + 16);
    let cap = len.min(n);
    let (mut z, mut e, mut sp) = (
        Vec::with_capacity(cap),
        Vec::with_capacity(cap),
        Vec::with_capacity(cap),
    );
    let mut start = 0usize;
    let (mut phase, mut prev) = (0.0f64, 0.0f64);
    rec.pass(&mut |i, x, y, s| {
        if i > 0 {
            phase += 0.5 * (prev + s) * info.dt;
        }
        prev = s;
        z.push(Complex64::new(x, y));
        e.push(Complex64::from_polar(1.0, phase));
        sp.push(s);
        if z.len() == len && i + 1 < n {
            let lo = if start == 0 { edge } else { margin };
            f(&Block {
                start,
                z: &z,
                e: &e,
                speed: &sp,
                rows: lo..len - margin,
            })?;
            let keep = len - 2 * margin;
            z.drain(..keep);
            e.drain(..keep);
            sp.drain(..keep);
            start += keep;
        }
        Ok(())
    })?;
    let lo = if start == 0 { edge } else { margin };
    let hi = z.len().saturating_sub(edge);
    f(&Block {
        start,
        z: &z,
        e: &e,
        speed: &sp,
        rows: lo..hi.max(lo),
    })
}

/// Running range and mean of |speed| over the rows a fit uses, for the one-speed check.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpeedSpan {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) sum_abs: f64,
    pub(crate) n: usize,
}

impl Default for SpeedSpan {
    fn default() -> Self {
        Self {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            sum_abs: 0.0,
            n: 0,
        }
    }
}

impl SpeedSpan {
    pub(crate) fn push(&mut self, s: f64) {
        self.lo = self.lo.min(s);
        self.hi = self.hi.max(s);
        self.sum_abs += s.abs();
        self.n += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_the_rows_and_carry_the_phase() {
        let n = 1000;
        let rec = ProbeRecord {
            time: (0..n).map(|i| i as f64 * 1e-3).collect(),
            dt: 1e-3,
            x: (0..n).map(|i| i as f64).collect(),
            y: vec![0.0; n],
            z: None,
            speed_rad_s: Some((0..n).map(|i| 10.0 + 0.01 * i as f64).collect()),
        };
        let mem = InMemory::new(&rec).unwrap();
        let speed = rec.speed_rad_s.as_deref().unwrap();
        let mut whole = vec![0.0];
        for w in speed.windows(2) {
            whole.push(whole[whole.len() - 1] + 0.5 * (w[0] + w[1]) * 1e-3);
        }
        for (len, margin, edge) in [(100, 10, 7), (64, 12, 12), (5000, 3, 3), (200, 40, 40)] {
            let mut rows = Vec::new();
            for_each_block(&mem, len, margin, edge, &mut |b| {
                for i in b.rows.clone() {
                    rows.push(b.start + i);
                    // the samples are where the block says, and φ is the whole record's
                    assert_eq!(b.z[i].re, (b.start + i) as f64);
                    assert!(
                        (b.e[i] - Complex64::from_polar(1.0, whole[b.start + i])).norm() < 1e-12
                    );
                }
                Ok(())
            })
            .unwrap();
            let expected: Vec<usize> = (edge..n - edge).collect();
            assert_eq!(rows, expected, "len {len} margin {margin} edge {edge}");
        }
    }
}
