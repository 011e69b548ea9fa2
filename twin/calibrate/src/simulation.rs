//! The Jeffcott model integrated by classical RK4 (optionally with casing contact), to rerun
//! fitted parameters, and the relative RMS difference of two records.

use crate::error::{check_finite, out_of_range};
use crate::record::Samples;
use crate::{CalibrationError, JeffcottParams, ProbeErrors, Result};
use rustfft::num_complex::Complex64;
use twin_signal::probes::ProbeRecord;

/// Casing contact parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Casing {
    /// Radial clearance `δ` \[m\] (> 0).
    pub clearance: f64,
    /// Contact stiffness `K_s` \[N/m\] (≥ 0).
    pub stiffness: f64,
    /// Coulomb friction coefficient `μ` (≥ 0), tangential, opposing the spin.
    pub friction: f64,
}

/// Speed profile `φ̇(t)` for [`simulate`] (time measured from the start).
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// Constant speed \[rad/s\].
    Constant(f64),
    /// Linear ramp from `start` to `end` \[rad/s\] over `duration` \[s\], then constant.
    LinearRamp {
        /// Initial speed \[rad/s\].
        start: f64,
        /// Final speed \[rad/s\].
        end: f64,
        /// Ramp duration \[s\].
        duration: f64,
    },
    /// Piecewise-linear through samples `speed[i]` at `i·dt` (held after the
    /// last sample); consistent with the disc angle the fits integrate from a
    /// record's speed (trapezoidal rule, `φ = 0` at the first sample).
    Sampled {
        /// Sample interval \[s\].
        dt: f64,
        /// Speeds \[rad/s\].
        speed: Vec<f64>,
    },
}

impl SpeedProfile {
    /// The profile of a record's tachometer channel (empty, which [`simulate`]
    /// refuses, for a record without a speed column).
    pub fn from_record(rec: &ProbeRecord) -> Self {
        Self::Sampled {
            dt: rec.dt,
            speed: rec.speed_rad_s.clone().unwrap_or_default(),
        }
    }
    /// `(φ, φ̇, φ̈)` at time `t` \[s\] (with `φ(0) = 0`); `cum` are the
    /// cumulative phases at the samples of a `Sampled` profile.
    fn eval(&self, t: f64, cum: &[f64]) -> (f64, f64, f64) {
        match self {
            Self::Constant(w) => (w * t, *w, 0.0),
            Self::LinearRamp {
                start,
                end,
                duration,
            } => {
                let a = (end - start) / duration;
                if t <= *duration {
                    (start * t + 0.5 * a * t * t, start + a * t, a)
                } else {
                    let p = start * duration + 0.5 * a * duration * duration;
                    (p + end * (t - duration), *end, 0.0)
                }
            }
            Self::Sampled { dt, speed } => {
                let n = speed.len();
                let u = (t / dt).max(0.0);
                let i = u.floor() as usize;
                if i + 1 >= n {
                    let last = speed[n - 1];
                    let tl = (n - 1) as f64 * dt;
                    (cum[n - 1] + last * (t - tl), last, 0.0)
                } else {
                    let tau = t - i as f64 * dt;
                    let a = (speed[i + 1] - speed[i]) / dt;
                    (
                        cum[i] + speed[i] * tau + 0.5 * a * tau * tau,
                        speed[i] + a * tau,
                        a,
                    )
                }
            }
        }
    }
    fn validate(&self) -> Result<Vec<f64>> {
        match self {
            Self::Constant(w) => {
                if !w.is_finite() {
                    return Err(out_of_range("SpeedProfile::Constant", *w, "finite rad/s"));
                }
                Ok(Vec::new())
            }
            Self::LinearRamp {
                start,
                end,
                duration,
            } => {
                if !(start.is_finite() && end.is_finite()) {
                    return Err(out_of_range(
                        "SpeedProfile::LinearRamp speeds",
                        start + end,
                        "finite rad/s",
                    ));
                }
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(out_of_range(
                        "SpeedProfile::LinearRamp duration",
                        *duration,
                        "(0, inf) s",
                    ));
                }
                Ok(Vec::new())
            }
            Self::Sampled { dt, speed } => {
                if !(dt.is_finite() && *dt > 0.0) {
                    return Err(out_of_range("SpeedProfile::Sampled dt", *dt, "(0, inf) s"));
                }
                if speed.is_empty() {
                    return Err(CalibrationError::TooFewSamples {
                        field: "SpeedProfile::Sampled speed",
                        value: 0,
                        required: 1,
                    });
                }
                check_finite("SpeedProfile::Sampled speed", speed)?;
                let mut cum = Vec::with_capacity(speed.len());
                let mut acc = 0.0;
                cum.push(0.0);
                for w in speed.windows(2) {
                    acc += 0.5 * (w[0] + w[1]) * dt;
                    cum.push(acc);
                }
                Ok(cum)
            }
        }
    }
}

/// Options of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Output sample interval \[s\].
    pub dt: f64,
    /// Number of output samples.
    pub samples: usize,
    /// RK4 steps per output sample (≥ 1).
    pub substeps: usize,
    /// Initial `(X, Y, Ẋ, Ẏ)` of the disc centre \[m, m/s\].
    pub initial: [f64; 4],
    /// Casing contact, if any.
    pub casing: Option<Casing>,
    /// Probe errors added to the output (no noise).
    pub probe: ProbeErrors,
}

/// Integrate the Jeffcott equations (module docs) with classical RK4 and
/// return the probe record (`x`, `y` = disc centre + probe errors; `speed`
/// from the profile; sample `i` at `i·dt`, no axial channel).
pub fn simulate(
    params: &JeffcottParams,
    profile: &SpeedProfile,
    opts: &SimulationOptions,
) -> Result<ProbeRecord> {
    params.validate()?;
    let cum = profile.validate()?;
    if !(opts.dt.is_finite() && opts.dt > 0.0) {
        return Err(out_of_range("SimulationOptions::dt", opts.dt, "(0, inf) s"));
    }
    if opts.substeps == 0 {
        return Err(out_of_range("SimulationOptions::substeps", 0.0, "[1, inf)"));
    }
    check_finite("SimulationOptions::initial", &opts.initial)?;
    if let Some(cs) = &opts.casing {
        if !(cs.clearance.is_finite() && cs.clearance > 0.0) {
            return Err(out_of_range(
                "Casing::clearance",
                cs.clearance,
                "(0, inf) m",
            ));
        }
        if !(cs.stiffness.is_finite() && cs.stiffness >= 0.0) {
            return Err(out_of_range(
                "Casing::stiffness",
                cs.stiffness,
                "[0, inf) N/m",
            ));
        }
        if !(cs.friction.is_finite() && cs.friction >= 0.0) {
            return Err(out_of_range("Casing::friction", cs.friction, "[0, inf)"));
        }
    }
    let JeffcottParams {
        mass: m,
        damping: c,
        stiffness: k,
        ..
    } = *params;
    let u = params.unbalance_vector();
    let casing = opts.casing;
    let rhs = |t: f64, s: [f64; 4]| -> [f64; 4] {
        let (phi, w, a) = profile.eval(t, &cum);
        let e = Complex64::from_polar(1.0, phi);
        let f_u = u * Complex64::new(w * w, -a) * e;
        let z = Complex64::new(s[0], s[1]);
        let mut f = f_u - z * k - Complex64::new(s[2], s[3]) * c;
        if let Some(cs) = casing {
            let r = z.norm();
            if r > cs.clearance {
                let fn_ = cs.stiffness * (r - cs.clearance);
                let dir = z / r;
                f -= dir * Complex64::new(1.0, cs.friction * w.signum()) * fn_;
            }
        }
        [s[2], s[3], f.re / m, f.im / m]
    };
    let h = opts.dt / opts.substeps as f64;
    let mut s = opts.initial;
    let mut x = Vec::with_capacity(opts.samples);
    let mut y = Vec::with_capacity(opts.samples);
    let mut sp = Vec::with_capacity(opts.samples);
    let off = opts.probe.offset();
    let ro = opts.probe.runout();
    let mut t = 0.0;
    for i in 0..opts.samples {
        let (phi, w, _) = profile.eval(t, &cum);
        let zm = Complex64::new(s[0], s[1]) + off + ro * Complex64::from_polar(1.0, phi);
        x.push(zm.re);
        y.push(zm.im);
        sp.push(w);
        if i + 1 == opts.samples {
            break;
        }
        for j in 0..opts.substeps {
            let t0 = i as f64 * opts.dt + j as f64 * h;
            let k1 = rhs(t0, s);
            let s2: [f64; 4] = std::array::from_fn(|q| s[q] + 0.5 * h * k1[q]);
            let k2 = rhs(t0 + 0.5 * h, s2);
            let s3: [f64; 4] = std::array::from_fn(|q| s[q] + 0.5 * h * k2[q]);
            let k3 = rhs(t0 + 0.5 * h, s3);
            let s4: [f64; 4] = std::array::from_fn(|q| s[q] + h * k3[q]);
            let k4 = rhs(t0 + h, s4);
            s = std::array::from_fn(|q| {
                s[q] + h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
            });
        }
        t = (i + 1) as f64 * opts.dt;
        if s.iter().any(|v| !v.is_finite()) {
            return Err(CalibrationError::NonFinite {
                field: "simulated state",
                index: i + 1,
                value: f64::NAN,
            });
        }
    }
    let record = ProbeRecord {
        time: (0..x.len()).map(|i| i as f64 * opts.dt).collect(),
        x,
        y,
        z: None,
        speed_rad_s: Some(sp),
        dt: opts.dt,
    };
    Samples::of(&record)?;
    Ok(record)
}

/// Relative RMS difference of two records' probe channels:
/// `sqrt(Σ|Z_a − Z_b|² / Σ|Z_b − mean(Z_b)|²)` (`b` is the reference; its
/// mean, i.e. the static offset, is excluded from the normalisation). Both
/// records are checked as the fits check theirs.
pub fn relative_rms(a: &ProbeRecord, reference: &ProbeRecord) -> Result<f64> {
    let (a, reference) = (Samples::of(a)?, Samples::of(reference)?);
    if a.len() != reference.len() {
        return Err(CalibrationError::Length {
            field: "record a",
            value: a.len(),
            allowed: format!("{} (the reference length)", reference.len()),
        });
    }
    let za = a.z();
    let zb = reference.z();
    let mean = zb.iter().sum::<Complex64>() / zb.len() as f64;
    let num: f64 = za.iter().zip(&zb).map(|(p, q)| (p - q).norm_sqr()).sum();
    let den: f64 = zb.iter().map(|q| (q - mean).norm_sqr()).sum();
    if den <= 0.0 {
        return Err(out_of_range("reference signal power", den, "(0, inf) m^2"));
    }
    Ok((num / den).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::*;

    #[test]
    fn simulation_matches_steady_state_response() {
        let p = bench_params();
        let w = 1200.0 * RPM;
        let opts = SimulationOptions {
            dt: 1.0 / FS,
            samples: 20000,
            substeps: 10,
            initial: [0.0; 4],
            casing: None,
            probe: ProbeErrors::default(),
        };
        let rec = simulate(&p, &SpeedProfile::Constant(w), &opts).unwrap();
        let zs = p.unbalance_vector() * w * w
            / Complex64::new(p.stiffness - p.mass * w * w, p.damping * w);
        let rec = Samples::of(&rec).unwrap();
        let phi: Vec<f64> = (0..rec.len()).map(|i| w * i as f64 * rec.dt()).collect();
        let z = rec.z();
        // after 8 s the transient (time constant ~0.25 s) is gone
        for i in 16000..20000 {
            let model = zs * Complex64::from_polar(1.0, phi[i]);
            assert!(
                (z[i] - model).norm() < 1e-6 * zs.norm(),
                "{} vs {}",
                z[i],
                model
            );
        }
    }
}
