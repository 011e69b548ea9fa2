//! Waterfalls: amplitude spectra of overlapping segments.

use super::{SpectrumAnalyzer, Window};
use crate::error::{check_dt, check_finite, check_segment_len, AnalysisError, AnalysisResult};

/// Spectrogram of a record: amplitude spectra of overlapping segments.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Waterfall {
    /// Centre time of each segment in s (`(start + (segment_len−1)/2)·dt`).
    pub time_s: Vec<f64>,
    /// Bin frequencies in Hz (`k/(segment_len·dt)`, k = 0..=segment_len/2).
    pub freq_hz: Vec<f64>,
    /// Amplitudes, row-major `[segment][bin]`, amplitude-correct as [`Spectrum`](super::Spectrum).
    pub amplitude: Vec<f64>,
}

impl Waterfall {
    /// Number of bins per row.
    pub fn n_bins(&self) -> usize {
        self.freq_hz.len()
    }

    /// Amplitudes of segment `segment` (None if out of range).
    pub fn row(&self, segment: usize) -> Option<&[f64]> {
        let n = self.n_bins();
        self.amplitude.get(segment * n..(segment + 1) * n)
    }
}

/// Waterfall of `signal` (sampled every `dt` s): segments of `segment_len`
/// samples, consecutive segments sharing `overlap` samples (hop =
/// `segment_len − overlap`), each windowed and transformed with one reused
/// [`SpectrumAnalyzer`]. Trailing samples that do not fill a segment are
/// dropped. Requires `2 <= segment_len <= signal.len()` and `overlap < segment_len`.
pub fn waterfall(
    signal: &[f64],
    dt: f64,
    segment_len: usize,
    overlap: usize,
    window: Window,
) -> AnalysisResult<Waterfall> {
    check_dt(dt)?;
    check_finite("signal", signal)?;
    check_segment_len(segment_len, signal.len())?;
    if overlap >= segment_len {
        return Err(AnalysisError::CountOutOfRange {
            field: "overlap",
            value: overlap,
            allowed: format!("0..={} (segment_len − 1)", segment_len - 1),
        });
    }
    let hop = segment_len - overlap;
    let n_segments = 1 + (signal.len() - segment_len) / hop;
    let mut analyzer = SpectrumAnalyzer::new(segment_len)?;
    let n_bins = analyzer.n_bins();
    let df = 1.0 / (segment_len as f64 * dt);
    let mut out = Waterfall {
        time_s: Vec::with_capacity(n_segments),
        freq_hz: (0..n_bins).map(|k| k as f64 * df).collect(),
        amplitude: vec![0.0; n_segments * n_bins],
    };
    for (s, row) in out.amplitude.chunks_exact_mut(n_bins).enumerate() {
        let start = s * hop;
        analyzer.amplitudes_into(&signal[start..start + segment_len], window, row)?;
        out.time_s
            .push((start as f64 + 0.5 * (segment_len - 1) as f64) * dt);
    }
    Ok(out)
}
/// A waterfall built as the signal arrives, in chunks of any length, in memory of one segment
/// and the rows: the same rows as [`waterfall`] on the whole signal with overlap
/// `segment_len − hop` (or, for `hop > segment_len`, segments `hop` apart with the samples between
/// them skipped), without keeping the signal.
pub struct WaterfallStream {
    dt: f64,
    segment_len: usize,
    hop: usize,
    window: Window,
    analyzer: SpectrumAnalyzer,
    /// Samples of the next segment so far.
    segment: Vec<f64>,
    /// Index of the next segment's first sample.
    next_start: usize,
    /// Samples seen.
    seen: usize,
    /// Bins kept per row.
    keep: usize,
    /// One row's every bin.
    row: Vec<f64>,
    out: Waterfall,
}

impl WaterfallStream {
    /// A stream of segments of `segment_len` samples, `hop` samples apart, sampled every `dt` s.
    pub fn new(dt: f64, segment_len: usize, hop: usize, window: Window) -> AnalysisResult<Self> {
        check_dt(dt)?;
        check_segment_len(segment_len, segment_len)?;
        if hop == 0 {
            return Err(AnalysisError::CountOutOfRange {
                field: "hop",
                value: hop,
                allowed: "1 or more samples".into(),
            });
        }
        let analyzer = SpectrumAnalyzer::new(segment_len)?;
        let df = 1.0 / (segment_len as f64 * dt);
        let out = Waterfall {
            time_s: Vec::new(),
            freq_hz: (0..analyzer.n_bins()).map(|k| k as f64 * df).collect(),
            amplitude: Vec::new(),
        };
        let n_bins = analyzer.n_bins();
        Ok(WaterfallStream {
            dt,
            segment_len,
            hop,
            window,
            analyzer,
            segment: Vec::with_capacity(segment_len),
            next_start: 0,
            seen: 0,
            keep: n_bins,
            row: vec![0.0; n_bins],
            out,
        })
    }

    /// Keeps the bins up to `f_max` \[Hz\] only (at least two): a map of the band of interest
    /// in memory of that band.
    pub fn up_to(mut self, f_max: f64) -> Self {
        let keep = self.out.freq_hz.partition_point(|&f| f <= f_max).max(2);
        self.keep = keep.min(self.out.freq_hz.len());
        self.out.freq_hz.truncate(self.keep);
        self
    }

    /// Takes in the signal's next samples; a non-finite sample is an error.
    pub fn push(&mut self, samples: &[f64]) -> AnalysisResult<()> {
        check_finite("signal", samples)?;
        for &v in samples {
            let k = self.seen;
            self.seen += 1;
            if k < self.next_start {
                continue;
            }
            self.segment.push(v);
            if self.segment.len() == self.segment_len {
                self.analyzer
                    .amplitudes_into(&self.segment, self.window, &mut self.row)?;
                self.out.amplitude.extend_from_slice(&self.row[..self.keep]);
                self.out
                    .time_s
                    .push((self.next_start as f64 + 0.5 * (self.segment_len - 1) as f64) * self.dt);
                self.next_start += self.hop;
                if self.hop < self.segment_len {
                    self.segment.drain(..self.hop);
                } else {
                    self.segment.clear();
                }
            }
        }
        Ok(())
    }

    /// The rows so far.
    pub fn rows(&self) -> usize {
        self.out.time_s.len()
    }

    /// The waterfall of the samples pushed (trailing samples that fill no segment dropped).
    pub fn finish(self) -> Waterfall {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streamed rows are the batch rows, bit for bit, whatever the chunking.
    #[test]
    fn a_streamed_waterfall_has_the_rows_of_the_whole_signal() {
        let dt = 1.0e-3;
        let signal: Vec<f64> = (0..5000)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * std::f64::consts::PI * 37.0 * t).sin() + 0.3 * (7.0 * t * t).cos()
            })
            .collect();
        for (seg, hop) in [(256, 64), (256, 256), (128, 700)] {
            let mut stream = WaterfallStream::new(dt, seg, hop, Window::Hann).unwrap();
            for chunk in signal.chunks(333) {
                stream.push(chunk).unwrap();
            }
            let streamed = stream.finish();
            let whole = if hop < seg {
                waterfall(&signal, dt, seg, seg - hop, Window::Hann).unwrap()
            } else {
                // Segments `hop` apart: the batch waterfall of each segment alone.
                let mut w = Waterfall::default();
                let mut start = 0;
                while start + seg <= signal.len() {
                    let one =
                        waterfall(&signal[start..start + seg], dt, seg, 0, Window::Hann).unwrap();
                    w.time_s.push(one.time_s[0] + start as f64 * dt);
                    w.freq_hz = one.freq_hz.clone();
                    w.amplitude.extend_from_slice(&one.amplitude);
                    start += hop;
                }
                w
            };
            assert_eq!(
                streamed.amplitude, whole.amplitude,
                "segments of {seg}, hop {hop}"
            );
            assert_eq!(streamed.freq_hz, whole.freq_hz);
            assert_eq!(streamed.time_s.len(), whole.time_s.len());
            for (a, b) in streamed.time_s.iter().zip(&whole.time_s) {
                assert!((a - b).abs() < 1e-12, "{a} against {b}");
            }
        }
    }
}
