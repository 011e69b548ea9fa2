//! Signal analysis of the rig's probe signals: spectra, order analysis,
//! orbits, discrete wavelet transform and wavelet denoising (part 1);
//! continuous wavelet transform, synchrosqueezing (1st and 2nd order) and its
//! inverse, ridge extraction with instantaneous frequency, rub indicators and
//! the NWSST pipeline (part 2: `cwt`, `ssq`, `ridge`, `indicators`).
//!
//! Units are SI throughout: time in seconds (s), displacement in metres (m),
//! frequency in hertz (Hz), shaft speed in radians per second (rad/s),
//! angles and phases in radians (rad). Phases refer to the first sample of the
//! analysed record (t = 0 s there) unless an item says otherwise.
//!
//! No routine panics on data: bad input is reported as [`AnalysisError`].

#![warn(missing_docs)]

// The measured figures' record (`docs/validation.md`), shared with the workspace's tests.
pub mod alarms;
pub mod analyze;
pub mod cwt;
pub mod denoise;
pub mod dwt;
pub mod error;
#[cfg(test)]
#[allow(dead_code)]
#[path = "../../../tests/figures.rs"]
mod figures;
pub mod indicators;
pub mod keyphasor;
pub mod online;
pub mod orbit;
pub mod probes;
pub mod ridge;
pub mod spectrum;
pub mod ssq;

#[cfg(test)]
mod pywt_vectors;

pub use error::{AnalysisError, AnalysisResult};
