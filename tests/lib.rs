//! Helpers for the workspace-level integration tests: running scenario text and measuring signals.

pub mod figures;

use twin::sim::RunOutput;
use twin::{ModelKind, RunSpec, Scenario};

/// Parses, validates and runs scenario text in one model; panics with the error (tests only).
pub fn run_toml(text: &str, model: ModelKind) -> (RunSpec, RunOutput) {
    let scenario = Scenario::from_toml(text, "test scenario", "test").expect("scenario parses");
    let spec = RunSpec::new(&scenario, Some(model)).expect("scenario validates");
    let out = twin::sim::run(&spec, &mut |_| {}).expect("run starts");
    if let Some(e) = &out.failure {
        panic!("run failed: {}", e.report());
    }
    (spec, out)
}

/// Mean frequency \[Hz\] of an oscillation from its upward zero crossings about `centre`,
/// located by linear interpolation between samples.
pub fn zero_crossing_frequency(t: &[f64], v: &[f64], centre: f64) -> f64 {
    let mut crossings = Vec::new();
    for i in 1..v.len() {
        let (a, b) = (v[i - 1] - centre, v[i] - centre);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    assert!(
        crossings.len() >= 3,
        "too few zero crossings: {}",
        crossings.len()
    );
    let n = crossings.len() - 1;
    n as f64 / (crossings[n] - crossings[0])
}

/// Least-squares complex amplitude c of the synchronous whirl X + iY ≈ c·e^{iφ} + d over samples
/// `range` (φ the disc angle): |c| is the orbit radius and −arg c the lag behind the imbalance.
pub fn synchronous_amplitude(out: &RunOutput, range: std::ops::Range<usize>) -> (f64, f64) {
    let s = &out.signals;
    // Normal equations of the 2-parameter complex fit [e^{iφ}, 1]: n·d + S·c = Σz, S̄·d + n·c = Σz e^{-iφ}.
    let (mut sz, mut sze, mut se) = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0));
    let n = range.len() as f64;
    for i in range {
        let (c, sn) = (s.phi[i].cos(), s.phi[i].sin());
        let (x, y) = (s.x[i], s.y[i]);
        sz.0 += x;
        sz.1 += y;
        // z · e^{-iφ}
        sze.0 += x * c + y * sn;
        sze.1 += y * c - x * sn;
        se.0 += c;
        se.1 += sn;
    }
    // Solve [[n, S],[S̄, n]] [d, c] = [Σz, Σze]: c = (n Σze − S̄ Σz)/(n² − |S|²).
    let sbar_sz = (se.0 * sz.0 + se.1 * sz.1, se.0 * sz.1 - se.1 * sz.0);
    let det = n * n - (se.0 * se.0 + se.1 * se.1);
    let c = ((n * sze.0 - sbar_sz.0) / det, (n * sze.1 - sbar_sz.1) / det);
    (c.0.hypot(c.1), -c.1.atan2(c.0))
}

/// RMS of (a − b) over RMS of b.
pub fn relative_rms_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "signals of different lengths");
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Times at which `flags` switches from false to true, and the lengths of the true runs that start
/// there (a run still open at the end is dropped).
pub fn runs(t: &[f64], flags: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for k in 1..flags.len() {
        match (flags[k - 1], flags[k], start) {
            (false, true, _) => start = Some(t[k]),
            (true, false, Some(s)) => {
                out.push((s, t[k] - s));
                start = None;
            }
            _ => {}
        }
    }
    out
}
