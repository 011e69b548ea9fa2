//! Calibration of the lumped lateral (Jeffcott) rotor model from
//! proximity-probe records.
//!
//! # Model
//!
//! Disc centre `Z = X + iY` \[m\], disc angle `φ(t)` \[rad\] (integrated
//! tachometer speed `Ω = φ̇` \[rad/s\], `φ = 0` at the first sample),
//! imbalance `m_u e` \[kg·m\] at phase `β` \[rad\] from the `φ = 0` reference.
//! The imbalance sits at `r_u = (X + e cos(φ+β), Y + e sin(φ+β))`, so
//! `d²/dt² (e cos θ) = −e(θ̇² cos θ + θ̈ sin θ)` and
//! `d²/dt² (e sin θ) = e(θ̈ cos θ − θ̇² sin θ)`; the lateral equations are
//!
//! ```text
//! m Ẍ + c Ẋ + k X = m_u e (φ̇² cos(φ+β) + φ̈ sin(φ+β)) + F_cx
//! m Ÿ + c Ẏ + k Y = m_u e (φ̇² sin(φ+β) − φ̈ cos(φ+β)) + F_cy
//! ```
//!
//! (signs checked against the closed-form Jeffcott response), i.e. in complex form with
//! `U = m_u e·e^{iβ} = U_c + i U_s` and `E = e^{iφ}`:
//!
//! ```text
//! m Z̈ + c Ż + k Z = U (φ̇² − iφ̈) e^{iφ} + F_c = −U Ë + F_c
//! ```
//!
//! `m = M + m_u + m_a` is the total vibrating mass (disc + imbalance + the
//! liquid's added mass) \[kg\], `c` \[N·s/m\], `k` \[N/m\]. Casing contact
//! (clearance `δ` \[m\], stiffness `K_s` \[N/m\], Coulomb friction `μ`):
//! `F_c = −K_s (r − δ)(1 + iμ sgn Ω) Z/r` for `r = |Z| > δ` (friction
//! assumes the disc surface speed dominates the whirl speed, so the slip
//! direction is that of the spin).
//!
//! # Probe errors
//!
//! Probes read `Z_m = Z + o + R e^{iφ} + noise`: a constant offset
//! `o = o_x + i o_y` (always estimated) and optionally a forward
//! once-per-rev run-out `R` (mechanical eccentricity of the probe track,
//! [`RunoutModel::OncePerRev`]). Substituting `Z = Z_m − o − R E` keeps the
//! equations linear if `k·o`, `U' = U − R m`, `A₀ = R k`, `A₁ = R c` are
//! used as parameters (`R = A₀/k`, `U = U' + R m`, `o = (k o)/k`
//! afterwards; the redundant `A₁` is fitted freely in (a), and tied to `A₀`
//! through `c/k` after the first SK iteration in (b)). Run-out is separated
//! from the unbalance only by its speed dependence (constant vs `∝ Ω²` at
//! low speed), so it needs a run-up that starts slow; unmodelled, a 14 µm
//! run-out biased `c` by +10 % in (a) and +3 % in (b) in the tests.
//! Backward and higher-harmonic (electrical) run-out is not modelled; it
//! acts as noise.
//!
//! # Identifiability
//!
//! The equations are homogeneous in `(m, c, k, U)`: one of them has to be
//! known ([`Known`]); otherwise [`CalibrationError::ScaleNotIdentifiable`].
//! A record at one constant speed only shows the complex ratio
//! `(k − mΩ² + icΩ)/U`; mass and stiffness cannot both be fitted from it
//! ([`CalibrationError::MassStiffnessAtOneSpeed`]) and without a known
//! unbalance neither can damping/stiffness be separated from the unbalance.
//!
//! # Formulations
//!
//! * [`equation_error`] — (a) time-domain equation error with spectral
//!   derivatives;
//! * [`frequency_fit`] — (b) 1X complex response over a run-up,
//!   Sanathanan–Koerner iterations;
//! * [`contact_fit`] — (c) casing stiffness and clearance from the residual
//!   force during contact;
//! * [`qp`] — the bounded least-squares wrapper around Clarabel they share.
//!
//! [`simulate`] integrates the model (RK4) to rerun fitted parameters.
//!
//! The fits read a [`ProbeRecord`] (`twin-signal`'s probe record) that has a
//! speed column, at least 16 samples, finite values and time steps equal to
//! its `dt` to 1e-6 relative ([`CalibrationError::MissingSpeed`] without the
//! speed); [`simulate`] returns one. Each fit also reads a record in passes
//! (`fit_equation_error_passes`, `fit_contact_passes`, `extract_1x_passes` over a
//! [`RecordPasses`]: a [`ProbeFile`] parses its CSV once per pass), in memory
//! bounded by a block of the differentiator and a radius histogram, whatever
//! the record's length ([`passes`]); the in-memory fits are these over an
//! [`InMemory`] record. [`NormalEquations`] and [`NeweyWest`] are the
//! sums that make it possible.
//!
//! # Accuracy on synthetic bench records (see the tests)
//!
//! Bench rotor (m = 1.38 kg, k = 26 800 N/m, ζ = 0.0287, m_u e = 9.6e-5 kg·m,
//! β = 0.7 rad), run-up 0→1600 rpm in 8 s at 2 kHz, mass known, white noise
//! relative to the signal RMS, worst error over 16 noise seeds:
//!
//! | formulation | SNR | k | c | U |
//! |---|---|---|---|---|
//! | (a) equation error | 30 dB | 0.01 % | 0.17 % | 0.12 % |
//! | (a) equation error | 10 dB | 0.15 % | 1.4 % | 1.1 % |
//! | (b) 1X / SK | 30 dB | 0.07 % | 0.39 % | 0.38 % |
//! | (b) 1X / SK | 10 dB | 0.24 % | 3.4 % | 1.7 % |
//!
//! (c) with the true rotor: K_s = 2e5 N/m within 2.3 %, δ = 1 mm within
//! 0.9 µm at 30 dB. The quasi-steady 1X model without the sweep correction
//! is off by +6.7 % (k) and +12 % (c) even without noise. Each fit takes
//! 2–20 ms (release build, 16 000 samples).

// NaN-rejecting range checks are written `!(x > 0.0)` on purpose, and the
// small dense loops index several arrays at once.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod contact_fit;
pub mod equation_error;
pub mod frequency_fit;
pub mod passes;
pub mod qp;

mod error;
mod layout;
mod params;
mod record;
mod simulation;
mod spec;
mod spectral;
mod start;
mod sums;
#[cfg(test)]
mod testkit;

pub use error::{CalibrationError, Result};
pub use layout::{FitDiagnostics, LateralFit};
pub use params::{JeffcottParams, JeffcottStdErrors, ProbeErrors};
pub use passes::{InMemory, ProbeFile, RecordInfo, RecordPasses};
pub use qp::{solve_lsq, solve_normal, LsqProblem, LsqSolution, QpError};
pub use simulation::{relative_rms, simulate, Casing, SimulationOptions, SpeedProfile};
pub use spec::{FitSpec, Known, RunoutModel};
pub use spectral::{spectral_derivatives, LowPass};
pub use start::start_from_residual;
pub use sums::{NeweyWest, NormalEquations};
/// The probe record the fits read (a [`twin_signal::probes::ProbeRecord`] with a speed column).
#[doc(no_inline)]
pub use twin_signal::probes::ProbeRecord;

pub(crate) use error::out_of_range;
pub(crate) use layout::{
    check_speed_span, diagnostics, solve_columns, solve_layout, to_lateral_fit, Layout,
};
