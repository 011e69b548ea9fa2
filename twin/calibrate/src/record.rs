//! The calibration's view of a probe record: [`twin_signal::probes::ProbeRecord`] with a speed
//! column, checked once and read as evenly sampled channels.

use crate::error::{check_finite, out_of_range};
use crate::{CalibrationError, Result};
use rustfft::num_complex::Complex64;
use twin_signal::probes::ProbeRecord;

/// Fewest samples a fit accepts.
const MIN_SAMPLES: usize = 16;

/// The evenly sampled channels of a [`ProbeRecord`] that the fits read.
///
/// `x`, `y` \[m\]: probe readings along two orthogonal axes (right-handed, so that positive speed
/// is a counter-clockwise spin from +X to +Y); `speed` \[rad/s\]: tachometer speed `φ̇`; sample
/// `i` is at `t0 + i·dt` \[s\], with `t0` the record's first time and `dt` its sampling interval.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Samples<'a> {
    t0: f64,
    dt: f64,
    x: &'a [f64],
    y: &'a [f64],
    speed: &'a [f64],
}

impl<'a> Samples<'a> {
    /// The view of `record`: at least 16 samples, a shaft speed, equal lengths, finite values, a
    /// positive sampling interval and time steps equal to it to 1e-6 relative.
    pub(crate) fn of(record: &'a ProbeRecord) -> Result<Self> {
        let speed = record
            .speed_rad_s
            .as_deref()
            .ok_or(CalibrationError::MissingSpeed)?;
        let t = record.time.as_slice();
        if t.len() < MIN_SAMPLES {
            return Err(too_few(t.len()));
        }
        check_finite("t", t)?;
        let (t0, dt) = (t[0], record.dt);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(out_of_range("dt", dt, "(0, inf) s"));
        }
        for (i, w) in t.windows(2).enumerate() {
            let d = w[1] - w[0];
            if (d - dt).abs() > 1e-6 * dt.abs() {
                return Err(out_of_range(
                    "t (sample spacing)",
                    d,
                    &format!("{dt} s ± 1e-6 relative (even sampling), at index {i}"),
                ));
            }
        }
        let (x, y) = (record.x.as_slice(), record.y.as_slice());
        let n = x.len();
        if n < MIN_SAMPLES {
            return Err(too_few(n));
        }
        for (field, v) in [("t", t), ("y", y), ("speed", speed)] {
            if v.len() != n {
                return Err(CalibrationError::Length {
                    field,
                    value: v.len(),
                    allowed: format!("{n} (the length of x)"),
                });
            }
        }
        check_finite("x", x)?;
        check_finite("y", y)?;
        check_finite("speed", speed)?;
        Ok(Self {
            t0,
            dt,
            x,
            y,
            speed,
        })
    }

    /// Number of samples.
    pub(crate) fn len(&self) -> usize {
        self.x.len()
    }
    /// Sample interval \[s\].
    pub(crate) fn dt(&self) -> f64 {
        self.dt
    }
    /// Speed \[rad/s\].
    pub(crate) fn speed(&self) -> &'a [f64] {
        self.speed
    }
    /// Time of sample `i` \[s\].
    pub(crate) fn time(&self, i: usize) -> f64 {
        self.t0 + i as f64 * self.dt
    }
    /// Probe signal as complex `X + iY` \[m\].
    pub(crate) fn z(&self) -> Vec<Complex64> {
        self.x
            .iter()
            .zip(self.y)
            .map(|(&a, &b)| Complex64::new(a, b))
            .collect()
    }
}

fn too_few(value: usize) -> CalibrationError {
    CalibrationError::TooFewSamples {
        field: "record samples",
        value,
        required: MIN_SAMPLES,
    }
}
