//! What the report needs of a run, kept as the run streams past, in memory bounded whatever the
//! run's length: the recording and the summary's statistics take the samples chunk by chunk, and
//! `Taps` keeps the tail of the run, one decimated series for the plot, the peak orbit near the
//! critical speed and the peaks of the torsional angle.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use twin::signals::Signals;
use twin::sim::SampleSink;
use twin::summary::RunStats;
use twin_recording::{RecordingError, RunRecorder};

/// Points of the plotted series over the whole run.
pub const SERIES_POINTS: usize = 4000;
/// Most samples of the tail (the last quarter of a run, or its last 2 s when longer); the
/// suite's runs have at most 12 501.
pub const MAX_TAIL: usize = 1 << 18;
/// Most peaks of ψ kept (one per torsional cycle).
pub const MAX_PSI_PEAKS: usize = 1 << 16;

/// The quantity of the run-long plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// The torque on bit \[N m\].
    TorqueOnBit,
    /// ψ = φ − θ \[rad\].
    Psi,
    /// The orbit radius \[mm\].
    OrbitRadiusMm,
}

/// The samples of the run's tail.
#[derive(Debug, Clone, Default)]
pub struct Tail {
    /// Time \[s\].
    pub time: VecDeque<f64>,
    /// Disc centre X \[m\].
    pub x: VecDeque<f64>,
    /// Disc centre Y \[m\].
    pub y: VecDeque<f64>,
    /// Disc spin speed φ̇ [rad/s].
    pub phi_rate: VecDeque<f64>,
}

/// The sink of one suite run.
pub struct Taps {
    pub(super) stats: RunStats,
    /// The run's recording, until it is finished.
    pub(super) recorder: Option<RunRecorder>,
    pub(super) error: Option<RecordingError>,
    /// Samples the run makes when it completes.
    expected: usize,
    /// Samples seen.
    seen: usize,
    tail_len: usize,
    pub(super) tail: Tail,
    kind: SeriesKind,
    stride: usize,
    /// Every `stride`-th sample of the plotted quantity: (t \[s\], value).
    pub(super) series: Vec<(f64, f64)>,
    /// The lateral natural frequency [rad/s] and the largest orbit radius \[m\] with φ̇ within
    /// ±50 % of it, and φ̇ there [rad/s].
    wn: f64,
    pub(super) peak: (f64, f64),
    /// ψ at the two samples before this one, for the local maxima.
    psi_prev: [f64; 2],
    /// Local maxima of ψ (`ψ[k] > ψ[k−1]`, `ψ[k] ≥ ψ[k+1]`): (t \[s\], ψ \[rad\]).
    pub(super) psi_peaks: Vec<(f64, f64)>,
    /// Σ ψ and count over the second half of the run (from sample `expected / 2`).
    pub(super) psi_second_half: (f64, usize),
    prev_time: f64,
}

impl Taps {
    /// The taps of a run of `expected` samples (`spec.sim().samples() + 1`) sampled every
    /// `sample_dt` \[s\], with lateral natural frequency `wn` [rad/s].
    pub fn new(
        stats: RunStats,
        recorder: RunRecorder,
        expected: usize,
        sample_dt: f64,
        wn: f64,
        kind: SeriesKind,
    ) -> Self {
        let two_seconds = (2.0 / sample_dt).ceil() as usize + 1;
        let tail_len = (expected - 3 * expected / 4).max(two_seconds).min(MAX_TAIL);
        Self {
            stats,
            recorder: Some(recorder),
            error: None,
            expected,
            seen: 0,
            tail_len,
            tail: Tail::default(),
            kind,
            stride: (expected / SERIES_POINTS).max(1),
            series: Vec::with_capacity(SERIES_POINTS + 1),
            wn,
            peak: (0.0, 0.0),
            psi_prev: [f64::NAN; 2],
            psi_peaks: Vec::new(),
            psi_second_half: (0.0, 0),
            prev_time: 0.0,
        }
    }

    /// Samples absorbed.
    pub fn samples(&self) -> usize {
        self.seen
    }
}

impl SampleSink for Taps {
    fn samples(&mut self, chunk: &Signals) -> ControlFlow<()> {
        self.stats.absorb(chunk);
        if let Some(Err(e)) = self.recorder.as_mut().map(|r| r.record(chunk)) {
            self.error = Some(e);
            return ControlFlow::Break(());
        }
        for k in 0..chunk.len() {
            let (t, x, y, w) = (chunk.time[k], chunk.x[k], chunk.y[k], chunk.phi_rate[k]);
            let r = x.hypot(y);
            let psi = chunk.phi[k] - chunk.theta[k];
            if self.seen.is_multiple_of(self.stride) {
                let v = match self.kind {
                    SeriesKind::TorqueOnBit => chunk.drive.torque_on_bit[k],
                    SeriesKind::Psi => psi,
                    SeriesKind::OrbitRadiusMm => r * 1e3,
                };
                self.series.push((t, v));
            }
            if w > 0.5 * self.wn && w < 1.5 * self.wn && r > self.peak.1 {
                self.peak = (w, r);
            }
            // ψ[k−1] is a peak when it exceeds ψ[k−2] and is not below ψ[k].
            let [p2, p1] = self.psi_prev;
            if p1 > p2 && p1 >= psi && self.psi_peaks.len() < MAX_PSI_PEAKS {
                self.psi_peaks.push((self.prev_time, p1));
            }
            self.psi_prev = [p1, psi];
            self.prev_time = t;
            if self.seen >= self.expected / 2 {
                self.psi_second_half.0 += psi;
                self.psi_second_half.1 += 1;
            }
            if self.tail.time.len() == self.tail_len {
                self.tail.time.pop_front();
                self.tail.x.pop_front();
                self.tail.y.pop_front();
                self.tail.phi_rate.pop_front();
            }
            self.tail.time.push_back(t);
            self.tail.x.push_back(x);
            self.tail.y.push_back(y);
            self.tail.phi_rate.push_back(w);
            self.seen += 1;
        }
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use twin::RunSpec;

    /// The taps of a streamed run hold what the whole run's samples give: the peak, the ψ peaks
    /// above the second half's mean, the tail and the decimated series.
    #[test]
    fn taps_keep_what_the_whole_run_gives() {
        let entry = &crate::suite::ENTRIES[1]; // fig07_torsion_air: a torsional ring-down
        let scenario = crate::suite::scenario(entry, true).unwrap();
        let spec = RunSpec::new(&scenario, None).unwrap();
        let whole = twin::sim::run(&spec, &mut |_| {}).unwrap().signals;
        let dir = tempfile::tempdir().unwrap();
        let dt = spec.sim().sample_dt();
        let wn = spec.rig().natural_frequencies().lateral;
        let mut taps = Taps::new(
            RunStats::new(dt),
            RunRecorder::create(
                &dir.path().join("t.rrd"),
                &spec,
                &twin_recording::Live::None,
            )
            .unwrap(),
            spec.sim().samples() + 1,
            dt,
            wn,
            SeriesKind::Psi,
        );
        twin::Simulator::from_spec(spec.clone())
            .unwrap()
            .run_streaming(97, &mut taps)
            .unwrap();
        let n = whole.len();
        assert_eq!(taps.samples(), n);
        // peak near the critical speed
        let r = whole.orbit_radius();
        let mut peak = (0.0, 0.0);
        for (&w, &rk) in whole.phi_rate.iter().zip(&r) {
            if w > 0.5 * wn && w < 1.5 * wn && rk > peak.1 {
                peak = (w, rk);
            }
        }
        assert_eq!(taps.peak, peak);
        // ψ peaks above the mean of the second half
        let psi = whole.psi();
        let mean = psi[n / 2..].iter().sum::<f64>() / (n - n / 2) as f64;
        let expected: Vec<(f64, f64)> = (1..n - 1)
            .filter(|&k| psi[k] > psi[k - 1] && psi[k] >= psi[k + 1] && psi[k] - mean > 0.0)
            .map(|k| (whole.time[k], psi[k]))
            .collect();
        let (sum, count) = taps.psi_second_half;
        let streamed_mean = sum / count as f64;
        let got: Vec<(f64, f64)> = taps
            .psi_peaks
            .iter()
            .copied()
            .filter(|(_, p)| p - streamed_mean > 0.0)
            .collect();
        assert!(expected.len() >= 3, "{} peaks", expected.len());
        assert_eq!(got, expected);
        // the tail is the run's last samples, the series every stride-th
        let tail: Vec<f64> = taps.tail.x.iter().copied().collect();
        assert_eq!(tail, whole.x[n - tail.len()..].to_vec());
        assert!(tail.len() >= n - 3 * n / 4);
        let stride = (n / SERIES_POINTS).max(1);
        let series: Vec<(f64, f64)> = (0..n)
            .step_by(stride)
            .map(|k| (whole.time[k], psi[k]))
            .collect();
        assert_eq!(taps.series, series);
    }
}
