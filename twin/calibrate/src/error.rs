//! The calibration's error type and the range checks shared by its routines.

use crate::qp::QpError;

/// Errors of the calibration routines. Range errors name the field, the
/// value and the allowed range.
#[derive(Debug, Clone, thiserror::Error)]
pub enum CalibrationError {
    /// A scalar input is outside its allowed range.
    #[error("{field} = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// Name of the input.
        field: &'static str,
        /// Value given.
        value: f64,
        /// Allowed range, with units.
        allowed: String,
    },
    /// Two inputs that must have equal lengths do not.
    #[error("{field} has length {value}; allowed: {allowed}")]
    Length {
        /// Name of the input.
        field: &'static str,
        /// Length given.
        value: usize,
        /// Allowed length.
        allowed: String,
    },
    /// The record has no speed channel.
    #[error("the record has no shaft speed; allowed: a record with a speed column (`speed_rpm` or `speed_rad_s`)")]
    MissingSpeed,
    /// A sample is NaN or infinite.
    #[error("{field}[{index}] = {value} is not finite; allowed: finite values")]
    NonFinite {
        /// Name of the input.
        field: &'static str,
        /// Sample index.
        index: usize,
        /// Value found.
        value: f64,
    },
    /// The same parameter was declared known twice.
    #[error("parameter `{0}` is declared known more than once; allowed: at most once")]
    DuplicateKnown(&'static str),
    /// Nothing fixes the scale of the homogeneous equations.
    #[error("{free} cannot be identified: the lateral equations are homogeneous in (m, c, k, U), so only their ratios are observable; fix one of them with a nonzero value (Known::Mass, Known::Stiffness, Known::Damping or Known::Unbalance)")]
    ScaleNotIdentifiable {
        /// The free parameters, e.g. "mass, damping, stiffness and unbalance".
        free: String,
    },
    /// One-speed record with both mass and stiffness free.
    #[error("mass and stiffness cannot both be identified from a record at one speed (speed span {span:.3e} of the mean speed {mean_speed:.4} rad/s; a run-up needs a span >= {threshold}): only k - m*Omega^2 is seen; fix one or use a run-up")]
    MassStiffnessAtOneSpeed {
        /// Relative speed span `(max − min)/mean`.
        span: f64,
        /// Mean speed \[rad/s\].
        mean_speed: f64,
        /// Threshold of the relative span.
        threshold: f64,
    },
    /// Parameters that the data cannot separate.
    #[error("{parameters} cannot be identified: {reason}")]
    NotIdentifiable {
        /// The parameters concerned.
        parameters: String,
        /// Why.
        reason: String,
    },
    /// The scaled normal matrix is too ill-conditioned.
    #[error("ill-conditioned regression: scaled condition number {condition:.3e}, allowed: <= {limit:.1e}; the least identifiable combination involves {parameters}")]
    IllConditioned {
        /// Scaled condition number found.
        condition: f64,
        /// Limit.
        limit: f64,
        /// Parameters dominating the weakest eigenvector.
        parameters: String,
    },
    /// A record too short for the equation-error fit once the differentiation filter's edges
    /// (and the masked rows) are set aside.
    #[error(
        "the record leaves {used} usable samples once the differentiation filter's {edge} at each \
         end (and any masked or contact rows) are set aside; allowed: at least {required}, that is \
         a record of at least {} samples",
        required + 2 * edge
    )]
    RecordTooShort {
        /// Samples left.
        used: usize,
        /// Samples the filter takes at each end.
        edge: usize,
        /// Samples the fit needs.
        required: usize,
    },
    /// Not enough data.
    #[error("{field}: {value} available; allowed: at least {required}")]
    TooFewSamples {
        /// What is counted.
        field: &'static str,
        /// Count found.
        value: usize,
        /// Count required.
        required: usize,
    },
    /// A combination of options that the formulation does not support.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// An iteration did not converge.
    #[error("{what} did not converge in {iterations} iterations: last relative change {last_change:.3e}, allowed: < {tolerance:.1e}")]
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Iterations run.
        iterations: usize,
        /// Last relative parameter change.
        last_change: f64,
        /// Tolerance.
        tolerance: f64,
    },
    /// The least-squares solver failed.
    #[error(transparent)]
    Qp(#[from] QpError),
    /// A record read twice gave different samples.
    #[error("the record changed between two passes: {0}")]
    Changed(String),
    /// The probe file could not be read (or changed between two passes).
    #[error(transparent)]
    Probe(std::sync::Arc<twin_signal::probes::ProbeError>),
}

impl From<twin_signal::probes::ProbeError> for CalibrationError {
    fn from(e: twin_signal::probes::ProbeError) -> Self {
        Self::Probe(std::sync::Arc::new(e))
    }
}

/// Result of the calibration routines.
pub type Result<T> = std::result::Result<T, CalibrationError>;

pub(crate) fn out_of_range(field: &'static str, value: f64, allowed: &str) -> CalibrationError {
    CalibrationError::OutOfRange {
        field,
        value,
        allowed: allowed.to_string(),
    }
}

pub(crate) fn check_finite(field: &'static str, v: &[f64]) -> Result<()> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(CalibrationError::NonFinite {
            field,
            index,
            value,
        }),
        None => Ok(()),
    }
}

pub(crate) fn join_names(v: &[&str]) -> String {
    match v.len() {
        0 => String::from("no parameter"),
        1 => v[0].to_string(),
        _ => format!("{} and {}", v[..v.len() - 1].join(", "), v[v.len() - 1]),
    }
}
