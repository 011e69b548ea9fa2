//! The instantaneous frequency of a linear chirp (100 → 400 Hz over 6.55 s at 10 kHz) read off
//! the synchrosqueezed plane's ridge, against the chirp's own: first and second order, clean and
//! at 10 dB SNR, over the middle 90 % of the record (the ends carry the transform's edge effect).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

// The measured figures' record (`docs/validation.md`), shared with the workspace's tests.
#[allow(dead_code)]
#[path = "../../../tests/figures.rs"]
mod figures;

use std::f64::consts::PI;
use twin_signal::cwt::{CwtConfig, CwtWavelet};
use twin_signal::ridge::{extract_ridges, JumpPenalty, RidgeConfig};
use twin_signal::ssq::{wsst, SsqOrder, WsstConfig};

const FS: f64 = 10_000.0;
const N: usize = 1 << 16;

/// The chirp (unit amplitude) and its instantaneous frequency \[Hz\] at each sample.
fn linear_chirp() -> (Vec<f64>, Vec<f64>) {
    let rate = 300.0 / (N as f64 / FS);
    (0..N)
        .map(|i| {
            let t = i as f64 / FS;
            let phase = 2.0 * PI * (100.0 * t + 0.5 * rate * t * t);
            (phase.cos(), 100.0 + rate * t)
        })
        .unzip()
}

/// Deterministic standard-normal samples (xorshift64* and Box–Muller).
fn gaussian(n: usize, seed: u64) -> Vec<f64> {
    let mut state = seed.max(1);
    let mut uniform = || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| (-2.0 * uniform().ln()).sqrt() * (2.0 * PI * uniform()).cos())
        .collect()
}

/// RMS error \[Hz\] of the strongest ridge's frequency over the middle 90 % of the record.
fn chirp_if_rms(x: &[f64], truth: &[f64], order: SsqOrder, refine: bool) -> f64 {
    let config = WsstConfig {
        cwt: CwtConfig {
            min_pad: N / 4,
            ..CwtConfig::new(CwtWavelet::MORSE_3_60, FS, 50.0, 1000.0, 32)
        },
        order,
        threshold: 1e-3,
        refine_frequency: refine,
    };
    let plane = wsst(x, config).unwrap();
    let ridge_config = RidgeConfig {
        count: 1,
        penalty: JumpPenalty::L1(1.0),
        band_half_width: 4,
    };
    let ridges = extract_ridges(&plane, &ridge_config).unwrap();
    let middle = N / 20..N - N / 20;
    let sq: f64 = middle
        .clone()
        .map(|b| (ridges[0].freq_hz[b] - truth[b]).powi(2))
        .sum();
    (sq / middle.len() as f64).sqrt()
}

#[test]
fn chirp_instantaneous_frequency() {
    let (x, truth) = linear_chirp();
    // 10 dB SNR: signal power 1/2, noise variance 0.05.
    let sigma = (0.5f64 / 10.0).sqrt();
    let noisy: Vec<f64> = x
        .iter()
        .zip(gaussian(N, 0x5eed))
        .map(|(s, g)| s + sigma * g)
        .collect();
    // Tolerances: 10× the clean RMS errors measured (1.8e-3 Hz first order, 1.1e-4 Hz second),
    // and 0.5 Hz at 10 dB SNR (measured 0.45 Hz and 0.36 Hz: the noise sets it).
    for (order, key, clean_tol, noise_tol) in [
        (SsqOrder::First, "signal.chirp_if.first_order", 1.8e-2, 0.5),
        (
            SsqOrder::Second,
            "signal.chirp_if.second_order",
            1.1e-3,
            0.5,
        ),
    ] {
        let clean = chirp_if_rms(&x, &truth, order, true);
        let parabolic = chirp_if_rms(&x, &truth, order, false);
        let noise = chirp_if_rms(&noisy, &truth, order, true);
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
        figures::figure(
            key,
            &format!(
                "linear chirp 100 → 400 Hz: RMS error of the {order:?}-order WSST ridge's frequency against the chirp's, clean and at 10 dB SNR"
            ),
            format!("{clean:.1e} Hz, {noise:.2} Hz"),
        );
    }
}
