//! The run's figures: orbit radius, spectra of X and Y and their dominant lines, and the JSON
//! summary written beside the recording.

use crate::error::{Result, TwinError};
use crate::model::RunSpec;
use crate::sim::RunOutput;
use serde::Serialize;
use twin_signal::orbit::{whirl_direction, whirl_index, Whirl};
use twin_signal::spectrum::{dominant_frequencies, Detrend, Spectrum, SpectrumAnalyzer, Window};

/// Length of the run's end analysed for spectra \[s\] (the whole run when shorter than twice this).
pub const SPECTRUM_WINDOW_S: f64 = 2.0;

/// How many dominant lines the summary lists.
pub const DOMINANT_LINES: usize = 5;

/// Spectra of a run's end.
#[derive(Clone, Debug)]
pub struct RunSpectra {
    /// Analysed window \[s\].
    pub window_s: [f64; 2],
    /// Amplitude spectrum of X (Hann window, mean removed) \[m\].
    pub x: Spectrum,
    /// Amplitude spectrum of Y \[m\].
    pub y: Spectrum,
}

/// The JSON summary beside a recording.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// `multibody`, `reference` or `segmented`.
    pub model: String,
    /// The segmented shaft's solver (`articulated` or `rapier`); absent for the lumped dynamics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<String>,
    /// Simulated time reached \[s\].
    pub duration_s: f64,
    /// Multibody time step; for the reference model, its sampling interval \[s\].
    pub dt_s: f64,
    /// Sampling interval of the signals \[s\].
    pub sample_dt_s: f64,
    /// Integration steps taken.
    pub steps: u64,
    /// Rejected adaptive steps (reference model).
    pub rejected_steps: u64,
    /// Wall-clock time of the integration \[s\].
    pub wall_s: f64,
    /// Simulated time per wall-clock time \[-\].
    pub real_time_factor: f64,
    /// Largest √(X² + Y²) of the disc centre \[m\].
    pub max_orbit_radius_m: f64,
    /// Time of that largest radius \[s\].
    pub max_orbit_radius_at_s: f64,
    /// Dominant lines of the X spectrum over `spectrum_window_s`, strongest first \[Hz\].
    pub dominant_frequencies_hz: Vec<f64>,
    /// Their amplitudes \[m\].
    pub dominant_amplitudes_m: Vec<f64>,
    /// The analysed window \[s\].
    pub spectrum_window_s: [f64; 2],
    /// Linearised natural frequencies from the inputs \[Hz\].
    pub natural_frequencies_hz: NaturalFrequenciesHz,
    /// The segmented shaft's first three bending frequencies at rest, from the modal analysis of
    /// the same chain \[Hz\] (each a degenerate x/y pair); empty for the lumped dynamics.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bending_modes_hz: Vec<f64>,
    /// Fraction of the samples with any contact (casing or rub screw) \[-\].
    pub contact_fraction: f64,
    /// The same per pair \[-\].
    pub contact_fraction_by_pair: ContactFractions,
    /// Largest normal contact force of the run \[N\].
    pub max_normal_force_n: f64,
    /// Largest penetration into each contact over the run (p = δ_ax − gap) \[m\].
    pub max_penetration_m: ContactPenetrations,
    /// The disc's whirl over the spectrum window: `forward` (with the spin), `backward` or
    /// `mixed`, from the whirl index κ = Σh/Σ|h| of the orbit's angular momentum (±1: always
    /// one way).
    pub whirl: WhirlSummary,
    /// Change of the total mechanical energy over the run, E_end − E_0 (the drive's work less the
    /// dissipated energy) \[J\].
    pub energy_change_j: f64,
    /// The energy balance over the run: the drive's work, the energy dissipated and what is left
    /// over, drive − dissipated − (E_end − E_0), which is the integrator's error (the powers
    /// integrated over the samples by the trapezoidal rule).
    pub energy_balance: EnergyBalance,
    /// The drive and the bit.
    pub drive: DriveSummary,
    /// Whether the run finished; otherwise `failure` says why.
    pub completed: bool,
    /// The failure message of a run that stopped early.
    pub failure: Option<String>,
}

/// The drive's and the bit's figures.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DriveSummary {
    /// Fraction of the samples with the bit on the rock (W > 0) \[-\].
    pub on_bottom_fraction: f64,
    /// Fraction of the samples with the bit stuck \[-\].
    pub stick_fraction: f64,
    /// Mean torque on bit over the samples on bottom [N m] (0 when never on bottom).
    pub mean_torque_on_bit_nm: f64,
    /// Largest torque on bit [N m].
    pub max_torque_on_bit_nm: f64,
    /// Mean weight on bit over the samples on bottom \[N\].
    pub mean_weight_on_bit_n: f64,
    /// Largest bit (disc) speed [rad/s].
    pub max_bit_speed_rad_s: f64,
    /// Mean motor torque over the run [N m].
    pub mean_motor_torque_nm: f64,
}

/// The run's energy balance \[J\].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EnergyBalance {
    /// ∫ T_M θ̇ dt \[J\].
    pub drive_work_j: f64,
    /// ∫ dissipated power dt: dampers, contact damping, the contacts' and the bit's friction \[J\].
    pub dissipated_j: f64,
    /// drive − dissipated − (E_end − E_0) \[J\].
    pub residual_j: f64,
}

/// Largest penetration per pair \[m\].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ContactPenetrations {
    /// Disc into the casing.
    pub casing: f64,
    /// Shaft into the rub screw.
    pub rub_screw: f64,
}

/// The whirl direction of the disc's orbit.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct WhirlSummary {
    /// `forward`, `backward` or `mixed`.
    pub direction: &'static str,
    /// κ ∈ [−1, 1] \[-\].
    pub index: f64,
}

impl WhirlSummary {
    /// The whirl of samples `first..` of a run's orbit (mixed and 0 when too short).
    pub fn of(x: &[f64], y: &[f64], first: usize) -> Self {
        let (x, y) = (&x[first.min(x.len())..], &y[first.min(y.len())..]);
        let index = whirl_index(x, y).unwrap_or(0.0);
        let direction = match whirl_direction(x, y) {
            Ok(Whirl::Forward) => "forward",
            Ok(Whirl::Backward) => "backward",
            _ => "mixed",
        };
        WhirlSummary { direction, index }
    }
}

/// Contact duty per pair \[-\].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ContactFractions {
    /// Disc on the casing.
    pub casing: f64,
    /// Shaft on the rub screw.
    pub rub_screw: f64,
}

/// Natural frequencies \[Hz\].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct NaturalFrequenciesHz {
    /// Lateral √(K0/(M + m_u))/2π.
    pub lateral: f64,
    /// Axial √(K_ZZ/(M + m_u))/2π.
    pub axial: f64,
    /// Torsional, motor held: √(K_T/J)/2π.
    pub torsional_locked: f64,
    /// Torsional, free motor (two inertias).
    pub torsional_free: f64,
}

/// Spectra of the last `SPECTRUM_WINDOW_S` of the run.
pub fn run_spectra(output: &RunOutput) -> Result<RunSpectra> {
    let s = &output.signals;
    let dt = s.dt();
    let n = s.len();
    if n < 16 || dt <= 0.0 {
        return Err(TwinError::RunTooShort { samples: n });
    }
    let t_end = s.time[n - 1];
    let window = if t_end >= 2.0 * SPECTRUM_WINDOW_S {
        SPECTRUM_WINDOW_S
    } else {
        t_end
    };
    let first = s.time.partition_point(|&t| t < t_end - window - 0.5 * dt);
    let mut analyzer = SpectrumAnalyzer::new(n - first)?;
    let mut spectrum = |v: &[f64]| {
        analyzer
            .amplitude_spectrum_with(&v[first..], dt, Window::Hann, Detrend::Mean)
            .map_err(TwinError::from)
    };
    Ok(RunSpectra {
        window_s: [s.time[first], t_end],
        x: spectrum(&s.x)?,
        y: spectrum(&s.y)?,
    })
}

/// The summary of a run.
pub fn summarize(spec: &RunSpec, output: &RunOutput, spectra: &RunSpectra) -> RunSummary {
    let s = &output.signals;
    let (max_r, at) =
        s.x.iter()
            .zip(&s.y)
            .zip(&s.time)
            .fold((0.0f64, 0.0), |acc, ((x, y), t)| {
                let r = x.hypot(*y);
                if r > acc.0 {
                    (r, *t)
                } else {
                    acc
                }
            });
    // The lines must be at least two bins apart to count as separate.
    let resolution = 1.0 / (spectra.window_s[1] - spectra.window_s[0]).max(f64::MIN_POSITIVE);
    let peaks = dominant_frequencies(&spectra.x, DOMINANT_LINES, 2.0 * resolution);
    let nf = spec.rig.natural_frequencies();
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    let energy_change_j = match (s.energy.first(), s.energy.last()) {
        (Some(&e0), Some(&e1)) => e1 - e0,
        _ => 0.0,
    };
    let (casing, screw) = (&s.casing, &s.rub_screw);
    let any_contact = casing
        .normal_force
        .iter()
        .zip(&screw.normal_force)
        .filter(|(a, b)| **a > 0.0 || **b > 0.0)
        .count();
    let contact_fraction = if s.is_empty() {
        0.0
    } else {
        any_contact as f64 / s.len() as f64
    };
    let max_normal_force_n = casing
        .normal_force
        .iter()
        .chain(&screw.normal_force)
        .fold(0.0f64, |a, &b| a.max(b));
    let d = &s.drive;
    let on_bottom: Vec<usize> = (0..d.weight_on_bit.len())
        .filter(|&k| d.weight_on_bit[k] > 0.0)
        .collect();
    let mean_over = |v: &[f64]| {
        if on_bottom.is_empty() {
            0.0
        } else {
            on_bottom.iter().map(|&k| v[k]).sum::<f64>() / on_bottom.len() as f64
        }
    };
    let drive = DriveSummary {
        on_bottom_fraction: d.on_bottom_fraction(),
        stick_fraction: d.stick_fraction(),
        mean_torque_on_bit_nm: mean_over(&d.torque_on_bit),
        max_torque_on_bit_nm: d.torque_on_bit.iter().fold(0.0f64, |a, &b| a.max(b)),
        mean_weight_on_bit_n: mean_over(&d.weight_on_bit),
        max_bit_speed_rad_s: s.phi_rate.iter().fold(0.0f64, |a, &b| a.max(b)),
        mean_motor_torque_nm: if d.motor_torque.is_empty() {
            0.0
        } else {
            d.motor_torque.iter().sum::<f64>() / d.motor_torque.len() as f64
        },
    };
    RunSummary {
        drive,
        contact_fraction,
        contact_fraction_by_pair: ContactFractions {
            casing: casing.contact_fraction(),
            rub_screw: screw.contact_fraction(),
        },
        max_normal_force_n,
        max_penetration_m: ContactPenetrations {
            casing: casing.max_penetration(),
            rub_screw: screw.max_penetration(),
        },
        whirl: WhirlSummary::of(
            &s.x,
            &s.y,
            s.time.partition_point(|&t| t < spectra.window_s[0]),
        ),
        scenario: spec.name.clone(),
        model: output.model.name().to_owned(),
        solver: (output.model == crate::scenario::ModelKind::Segmented)
            .then(|| spec.sim.segmented_solver.name().to_owned()),
        duration_s: output.simulated_s(),
        dt_s: spec.sim.dt,
        sample_dt_s: spec.sim.sample_dt(),
        steps: output.steps,
        rejected_steps: output.rejected_steps,
        wall_s: output.wall_s,
        real_time_factor: output.real_time_factor(),
        max_orbit_radius_m: max_r,
        max_orbit_radius_at_s: at,
        dominant_frequencies_hz: peaks.iter().map(|p| p.freq_hz).collect(),
        dominant_amplitudes_m: peaks.iter().map(|p| p.amplitude).collect(),
        spectrum_window_s: spectra.window_s,
        natural_frequencies_hz: NaturalFrequenciesHz {
            lateral: hz(nf.lateral),
            axial: hz(nf.axial),
            torsional_locked: hz(nf.torsional_locked),
            torsional_free: hz(nf.torsional_free),
        },
        bending_modes_hz: bending_modes_hz(spec),
        energy_change_j,
        energy_balance: {
            let (drive_work_j, dissipated_j) = s.work();
            EnergyBalance {
                drive_work_j,
                dissipated_j,
                residual_j: drive_work_j - dissipated_j - energy_change_j,
            }
        },
        completed: output.failure.is_none(),
        failure: output.failure.as_ref().map(|e| e.report()),
    }
}

/// The first three bending frequencies at rest of a segmented run's chain \[Hz\]; empty otherwise.
fn bending_modes_hz(spec: &RunSpec) -> Vec<f64> {
    if spec.sim.model != crate::scenario::ModelKind::Segmented {
        return Vec::new();
    }
    let shaft = crate::model::shaft_spec(&spec.rig);
    let Ok(chain) = twin_modal::Segmented::new(&shaft, spec.sim.segments) else {
        return Vec::new();
    };
    let Ok(modes) = twin_modal::modes(&chain, 0.0) else {
        return Vec::new();
    };
    modes
        .chunks(2)
        .take(3)
        .map(|pair| pair.iter().map(|m| m.frequency_hz).sum::<f64>() / pair.len() as f64)
        .collect()
}
