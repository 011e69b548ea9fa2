//! The integrator's options, statistics and errors.

use std::fmt;

/// Options of the [`Dopri5`](super::Dopri5) integrator. Validated by [`Dopri5::init`](super::Dopri5::init)(super::Dopri5::init).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance (`>= 0`, finite). Default `1e-9`.
    pub rtol: f64,
    /// Absolute tolerance (`> 0`, finite, so that the error weights never
    /// vanish). Default `1e-12`.
    pub atol: f64,
    /// Initial step size (`> 0`, finite). `None` selects it automatically with
    /// Hairer's `hinit` heuristic (one extra rhs evaluation). Default `None`.
    pub h_init: Option<f64>,
    /// Maximum step size (`> 0`, may be `f64::INFINITY`). Default infinity.
    pub h_max: f64,
    /// Maximum number of attempted (accepted + rejected) steps since
    /// [`Dopri5::init`](super::Dopri5::init)(super::Dopri5::init). Default `50_000_000`.
    pub max_steps: u64,
    /// Safety factor of the step-size controller, in `(0, 1)`. Default `0.9`.
    pub safety: f64,
    /// Lower bound on the step-size ratio `h_new / h`, in `(0, 1]`.
    /// Default `0.2`.
    pub fac_min: f64,
    /// Upper bound on the step-size ratio `h_new / h`, `>= 1`. Default `10.0`.
    pub fac_max: f64,
    /// PI-controller exponent `beta` of dopri5.f, in `[0, 0.2]`; `0` gives the
    /// plain I-controller `h_new = h * safety * err^(-1/5)`. Default `0.04`.
    pub beta: f64,
    /// If `Some(h)` (`h > 0`, finite), integrate with this constant step and
    /// no error control (every step is accepted; the tolerances, `h_init`,
    /// `h_max` and controller parameters are ignored). The step that reaches a
    /// limit is shortened (or lengthened by at most 1 %) to land on it exactly.
    /// Intended for convergence studies. Default `None`.
    pub fixed_step: Option<f64>,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            h_init: None,
            h_max: f64::INFINITY,
            max_steps: 50_000_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
            fixed_step: None,
        }
    }
}

impl Dopri5Options {
    /// Check all option values; returns [`Dopri5Error::InvalidInput`] naming the
    /// first offending field.
    pub fn validate(&self) -> Result<(), Dopri5Error> {
        let bad = |what: &'static str, value: f64| Err(Dopri5Error::InvalidInput { what, value });
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return bad("rtol must be finite and >= 0", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol must be finite and > 0", self.atol);
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return bad("h_init must be finite and > 0", h);
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max must be > 0", self.h_max);
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return bad("safety must lie in (0, 1)", self.safety);
        }
        if !(self.fac_min > 0.0 && self.fac_min <= 1.0) {
            return bad("fac_min must lie in (0, 1]", self.fac_min);
        }
        if !(self.fac_max >= 1.0 && self.fac_max.is_finite()) {
            return bad("fac_max must be finite and >= 1", self.fac_max);
        }
        if !(self.beta >= 0.0 && self.beta <= 0.2) {
            return bad("beta must lie in [0, 0.2]", self.beta);
        }
        if let Some(h) = self.fixed_step {
            if !(h.is_finite() && h > 0.0) {
                return bad("fixed_step must be finite and > 0", h);
            }
        }
        Ok(())
    }
}

/// Counters of an integration since the last [`Dopri5::init`](super::Dopri5::init)(super::Dopri5::init).
///
/// Exact relation (FSAL): `rhs_evals = 1 + 6 * (accepted + rejected)`, plus 1
/// if the initial step was chosen automatically (`h_init == None` and
/// `fixed_step == None`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dopri5Stats {
    /// Number of accepted steps.
    pub accepted: u64,
    /// Number of rejected step attempts (including those of the very first
    /// step, unlike `NREJCT` of dopri5.f).
    pub rejected: u64,
    /// Number of calls of [`OdeSystem::rhs`](super::OdeSystem::rhs).
    pub rhs_evals: u64,
}

/// Failure of the [`Dopri5`](super::Dopri5) integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dopri5Error {
    /// The step size became negligible relative to `t`
    /// (`0.1 * |h| <= |t| * eps`, as in dopri5.f); typically a singularity or
    /// a stiff/non-finite right-hand side.
    StepSizeUnderflow {
        /// Time of the last accepted state.
        t: f64,
        /// Offending step size.
        h: f64,
    },
    /// `max_steps` attempted steps were exceeded.
    TooManySteps {
        /// Time of the last accepted state.
        t: f64,
        /// Number of attempted steps.
        steps: u64,
    },
    /// The initial state, an initial derivative or an accepted new state or
    /// derivative contained NaN or infinity.
    NonFinite {
        /// Time at which the non-finite value appeared.
        t: f64,
    },
    /// Invalid argument or option.
    InvalidInput {
        /// Description of the violated requirement.
        what: &'static str,
        /// Offending value (NaN if it is not numeric).
        value: f64,
    },
}

impl fmt::Display for Dopri5Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::StepSizeUnderflow { t, h } => {
                write!(f, "dopri5: step size underflow at t = {t:e} (h = {h:e})")
            }
            Self::TooManySteps { t, steps } => {
                write!(
                    f,
                    "dopri5: more than {steps} steps needed, stopped at t = {t:e}"
                )
            }
            Self::NonFinite { t } => {
                write!(f, "dopri5: non-finite state or derivative at t = {t:e}")
            }
            Self::InvalidInput { what, value } => {
                write!(f, "dopri5: invalid input: {what} (value {value})")
            }
        }
    }
}

impl std::error::Error for Dopri5Error {}
