//! The validated drive: a prescribed speed profile or a torque-driven motor and its law.

use super::checks::{finite, non_negative, positive, rpm_speed};
use super::RPM;
use crate::error::{Result, TwinError};
use crate::scenario::DriveSpec;
use std::sync::Arc;

/// A knot of a prescribed speed profile: the speed Ω at time t and the angle θ reached there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knot {
    /// Time \[s\].
    pub t: f64,
    /// Ω: motor speed [rad/s].
    pub omega: f64,
    /// θ at `t` \[rad\] (the profile integrated from θ(0) = 0).
    pub theta: f64,
}

/// The torque a torque-driven motor delivers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MotorLaw {
    /// None: the motor turns freely.
    Free,
    /// T_M = T_stall (1 − θ̇/Ω_nl) [N m, rad/s].
    Linear {
        stall_torque: f64,
        no_load_speed: f64,
    },
    /// Eq 13 as printed: T_M = −K0 θ + c_r ω_Rb [N m/rad, N m s/rad].
    Paper { stiffness: f64, damping: f64 },
    /// A set torque \[N m\] (an input of a stepped run, `Simulator::set_motor_torque`).
    Constant { torque: f64 },
}

impl MotorLaw {
    /// T_M at motor angle θ, motor speed θ̇ and bit speed ω_Rb [N m].
    pub fn torque(&self, theta: f64, theta_rate: f64, bit_rate: f64) -> f64 {
        match *self {
            MotorLaw::Free => 0.0,
            MotorLaw::Linear {
                stall_torque,
                no_load_speed,
            } => stall_torque * (1.0 - theta_rate / no_load_speed),
            MotorLaw::Paper { stiffness, damping } => -stiffness * theta + damping * bit_rate,
            MotorLaw::Constant { torque } => torque,
        }
    }
}

/// A validated motor drive: the motor angle θ(t), speed θ̇(t) and acceleration θ̈(t) when the
/// speed is prescribed, or the motor's torque law when it is not.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// Prescribed speed, linear between knots (at least one), held before the first and after the
    /// last.
    Prescribed { knots: Arc<[Knot]> },
    /// The motor is a free body driven by `law`, starting at `omega` [rad/s].
    Torque { omega: f64, law: MotorLaw },
}

impl Drive {
    /// Validates a drive spec. Speeds are ≥ 0: the rig turns one way (counter-clockwise seen
    /// from above, +z).
    pub fn new(spec: &DriveSpec) -> Result<Self> {
        Ok(match spec {
            DriveSpec::Constant { speed_rpm } => {
                Self::from_points(&[(0.0, rpm_speed("drive.speed_rpm", *speed_rpm)?)])
            }
            &DriveSpec::Ramp {
                from_rpm,
                to_rpm,
                start,
                end,
            } => {
                let omega0 = rpm_speed("drive.from_rpm", from_rpm)?;
                let omega1 = rpm_speed("drive.to_rpm", to_rpm)?;
                let t0 = non_negative("drive.start", start, "s")?;
                let t1 = finite("drive.end", end, "s")?;
                if t1 <= t0 {
                    return Err(TwinError::OutOfRange {
                        field: "drive.end".into(),
                        value: t1,
                        unit: "s",
                        allowed: format!("must be after drive.start = {t0} s"),
                    });
                }
                Self::from_points(&[(t0, omega0), (t1, omega1)])
            }
            DriveSpec::Points { points } => {
                if points.is_empty() {
                    return Err(TwinError::Inconsistent {
                        message: "`drive.points` must hold at least one [time s, speed rpm] pair"
                            .into(),
                    });
                }
                let mut knots = Vec::with_capacity(points.len());
                let mut t_prev = f64::NEG_INFINITY;
                for (i, &[t, rpm]) in points.iter().enumerate() {
                    let t = non_negative(&format!("drive.points[{i}][0]"), t, "s")?;
                    if t <= t_prev {
                        return Err(TwinError::OutOfRange {
                            field: format!("drive.points[{i}][0]"),
                            value: t,
                            unit: "s",
                            allowed: format!(
                                "times must increase strictly: after {t_prev} s of the point before"
                            ),
                        });
                    }
                    t_prev = t;
                    knots.push((t, rpm_speed(&format!("drive.points[{i}][1]"), rpm)?));
                }
                Self::from_points(&knots)
            }
            DriveSpec::Free { speed_rpm } => Drive::Torque {
                omega: rpm_speed("drive.speed_rpm", *speed_rpm)?,
                law: MotorLaw::Free,
            },
            &DriveSpec::Torque {
                speed_rpm,
                stall_torque,
                no_load_rpm,
            } => Drive::Torque {
                omega: rpm_speed("drive.speed_rpm", speed_rpm)?,
                law: MotorLaw::Linear {
                    stall_torque: positive("drive.stall_torque", stall_torque, "N m")?,
                    no_load_speed: positive("drive.no_load_rpm", no_load_rpm, "rpm")? * RPM,
                },
            },
            &DriveSpec::PaperTorque {
                speed_rpm,
                stiffness,
                damping,
            } => Drive::Torque {
                omega: rpm_speed("drive.speed_rpm", speed_rpm)?,
                law: MotorLaw::Paper {
                    stiffness: non_negative("drive.stiffness", stiffness, "N m/rad")?,
                    damping: finite("drive.damping", damping, "N m s/rad")?,
                },
            },
        })
    }

    /// A prescribed profile through `(t \[s\], Ω [rad/s])` points with increasing times.
    pub(crate) fn from_points(points: &[(f64, f64)]) -> Self {
        let mut knots: Vec<Knot> = Vec::with_capacity(points.len());
        for &(t, omega) in points {
            let theta = match knots.last() {
                // Before the first knot the first speed holds from t = 0.
                None => omega * t,
                Some(k) => k.theta + 0.5 * (k.omega + omega) * (t - k.t),
            };
            knots.push(Knot { t, omega, theta });
        }
        Drive::Prescribed {
            knots: knots.into(),
        }
    }

    /// Whether the motor's motion is prescribed (speed-controlled).
    pub fn is_prescribed(&self) -> bool {
        matches!(self, Drive::Prescribed { .. })
    }

    /// The motor's torque law (`None` for a prescribed drive).
    pub fn motor_law(&self) -> Option<MotorLaw> {
        match self {
            Drive::Prescribed { .. } => None,
            Drive::Torque { law, .. } => Some(*law),
        }
    }

    /// (θ, θ̇, θ̈) at time t for a prescribed drive [rad, rad/s, rad/s²]; `None` for a motor driven
    /// by torque. θ is the profile's exact integral (piecewise quadratic).
    pub fn motion(&self, t: f64) -> Option<(f64, f64, f64)> {
        let Drive::Prescribed { knots } = self else {
            return None;
        };
        let first = knots.first()?;
        if t <= first.t {
            return Some((first.omega * t, first.omega, 0.0));
        }
        // The last knot at or before t.
        let i = knots.partition_point(|k| k.t <= t) - 1;
        let k = &knots[i];
        let s = t - k.t;
        match knots.get(i + 1) {
            None => Some((k.theta + k.omega * s, k.omega, 0.0)),
            Some(next) => {
                let alpha = (next.omega - k.omega) / (next.t - k.t);
                Some((
                    k.theta + k.omega * s + 0.5 * alpha * s * s,
                    k.omega + alpha * s,
                    alpha,
                ))
            }
        }
    }

    /// The same drive from `t0` \[s\] on at the constant speed `omega` \[rad/s\] (a step in θ̇; θ
    /// stays continuous); before `t0` it keeps only its last knot, so `motion` is the old drive's
    /// for `t ≥ t0` only. `None` for a torque-driven motor.
    pub fn with_speed_from(&self, t0: f64, omega: f64) -> Option<Drive> {
        let Drive::Prescribed { knots } = self else {
            return None;
        };
        let (theta, omega0, _) = self.motion(t0)?;
        // The motion from t0 on needs only the knots at t0; one knot before them keeps the
        // first-knot rule (θ = ω t before the first knot) out of the way. A speed set at every
        // sample (a twin in lockstep) so keeps three knots, not one more per call.
        let mut new: Vec<Knot> = knots
            .iter()
            .rfind(|k| k.t < t0)
            .copied()
            .into_iter()
            .collect();
        new.push(Knot {
            t: t0,
            omega: omega0,
            theta,
        });
        new.push(Knot {
            t: t0,
            omega,
            theta,
        });
        Some(Drive::Prescribed { knots: new.into() })
    }

    /// Motor speed at t = 0 [rad/s].
    pub fn initial_speed(&self) -> f64 {
        match self {
            Drive::Prescribed { .. } => self.motion(0.0).map_or(0.0, |m| m.1),
            Drive::Torque { omega, .. } => *omega,
        }
    }

    /// The largest speed the drive prescribes or starts at; for a linear torque law also its
    /// no-load speed [rad/s].
    pub fn max_speed(&self) -> f64 {
        match self {
            Drive::Prescribed { knots } => knots.iter().map(|k| k.omega.abs()).fold(0.0, f64::max),
            Drive::Torque { omega, law } => match *law {
                MotorLaw::Linear { no_load_speed, .. } => omega.abs().max(no_load_speed),
                _ => omega.abs(),
            },
        }
    }
}
