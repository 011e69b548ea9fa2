//! The run's figures: orbit radius, spectra of X and Y and their dominant lines, and the JSON
//! summary written beside the recording.

use crate::error::{Result, TwinError};
use crate::model::RunSpec;
use crate::signals::Signals;
use crate::sim::RunOutput;
use serde::Serialize;
use std::collections::VecDeque;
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
    /// Samples recorded.
    pub samples: usize,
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
    /// The analysed window \[s\]; `null` for a run too short for spectra (see `missing`).
    pub spectrum_window_s: Option<[f64; 2]>,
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
    /// The figures this run could not give, each with the reason (a run too short for a
    /// spectrum has no dominant lines, spectrum window or whirl); empty when all are there.
    pub missing: Vec<String>,
    /// The steady state over the run's last window (filled by `rig run` from the disc's
    /// orbit); absent for a run too short for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_state: Option<SteadyState>,
}

/// The disc's orbit over the run's last window: its 1X, its whirl and the lines of its full
/// spectrum (the orbit `X + iY`: forward whirl at positive frequencies, backward at negative).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SteadyState {
    /// The window \[s\].
    pub window_s: [f64; 2],
    /// Mean disc speed over it [rad/s].
    pub speed_rad_s: f64,
    /// Forward 1X amplitude \[m\].
    pub one_x_m: f64,
    /// Its phase against the disc angle integrated from its speed, 0 at t = 0 \[rad\].
    pub one_x_phase_rad: f64,
    /// Backward 1X amplitude \[m\].
    pub backward_one_x_m: f64,
    /// `forward` when the forward 1X is the larger, else `backward`.
    pub whirl: &'static str,
    /// The strongest forward lines of the full spectrum, strongest first: (f \[Hz\], amplitude
    /// \[m\]).
    pub forward_lines: Vec<[f64; 2]>,
    /// The strongest backward lines (f < 0 \[Hz\], amplitude \[m\]).
    pub backward_lines: Vec<[f64; 2]>,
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
    /// `residual_j` over the drive work (absent without drive work) \[-\]: what the integration
    /// leaves unaccounted.
    pub residual_fraction: Option<f64>,
}

/// A residual above this fraction of the drive work is worth a smaller step \[-\].
pub const RESIDUAL_WARNING: f64 = 0.01;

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

/// What a run's summary needs, accumulated chunk by chunk in memory that does not grow with the
/// run: running extremes, counts and sums, the energy balance's integrals, and a ring of the last
/// `2 × SPECTRUM_WINDOW_S` of the orbit for the spectra and the whirl.
#[derive(Clone, Debug)]
pub struct RunStats {
    /// Longest the ring holds \[samples\].
    ring_capacity: usize,
    ring_t: VecDeque<f64>,
    ring_x: VecDeque<f64>,
    ring_y: VecDeque<f64>,
    samples: usize,
    last_t: f64,
    max_r: f64,
    max_r_at: f64,
    any_contact: usize,
    casing_contacts: usize,
    screw_contacts: usize,
    max_normal_force: f64,
    max_penetration: [f64; 2],
    first_energy: Option<f64>,
    last_energy: f64,
    /// The first sample's summed work (drive, dissipated) \[J\].
    first_work: Option<(f64, f64)>,
    drive_work: f64,
    dissipated: f64,
    on_bottom: usize,
    stuck: usize,
    drive_samples: usize,
    sum_tob_on_bottom: f64,
    sum_wob_on_bottom: f64,
    max_tob: f64,
    max_bit_speed: f64,
    sum_motor_torque: f64,
}

impl RunStats {
    /// Empty statistics for signals sampled every `sample_dt` \[s\].
    pub fn new(sample_dt: f64) -> Self {
        let ring_capacity = if sample_dt > 0.0 {
            ((2.0 * SPECTRUM_WINDOW_S / sample_dt).ceil() as usize).saturating_add(2)
        } else {
            2
        };
        RunStats {
            ring_capacity,
            ring_t: VecDeque::new(),
            ring_x: VecDeque::new(),
            ring_y: VecDeque::new(),
            samples: 0,
            last_t: 0.0,
            max_r: 0.0,
            max_r_at: 0.0,
            any_contact: 0,
            casing_contacts: 0,
            screw_contacts: 0,
            max_normal_force: 0.0,
            max_penetration: [0.0; 2],
            first_energy: None,
            last_energy: 0.0,
            first_work: None,
            drive_work: 0.0,
            dissipated: 0.0,
            on_bottom: 0,
            stuck: 0,
            drive_samples: 0,
            sum_tob_on_bottom: 0.0,
            sum_wob_on_bottom: 0.0,
            max_tob: 0.0,
            max_bit_speed: 0.0,
            sum_motor_torque: 0.0,
        }
    }

    /// The statistics of signals held whole.
    pub fn of(signals: &Signals) -> Self {
        let mut stats = RunStats::new(signals.dt());
        stats.absorb(signals);
        stats
    }

    /// Samples absorbed so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Time of the last sample absorbed \[s\].
    pub fn last_time(&self) -> f64 {
        self.last_t
    }

    /// Largest orbit radius so far \[m\] and its time \[s\].
    pub fn max_orbit_radius(&self) -> (f64, f64) {
        (self.max_r, self.max_r_at)
    }

    /// Largest disc spin speed so far \[rad/s\].
    pub fn max_bit_speed(&self) -> f64 {
        self.max_bit_speed
    }

    /// Takes in the next chunk of a run's samples.
    pub fn absorb(&mut self, s: &Signals) {
        for k in 0..s.len() {
            let t = s.time[k];
            let r = s.x[k].hypot(s.y[k]);
            if r > self.max_r {
                self.max_r = r;
                self.max_r_at = t;
            }
            if self.ring_t.len() == self.ring_capacity {
                self.ring_t.pop_front();
                self.ring_x.pop_front();
                self.ring_y.pop_front();
            }
            self.ring_t.push_back(t);
            self.ring_x.push_back(s.x[k]);
            self.ring_y.push_back(s.y[k]);
            let casing = s.casing.normal_force.get(k).copied().unwrap_or(0.0);
            let screw = s.rub_screw.normal_force.get(k).copied().unwrap_or(0.0);
            if casing > 0.0 || screw > 0.0 {
                self.any_contact += 1;
            }
            self.max_normal_force = self.max_normal_force.max(casing).max(screw);
            for (i, rub) in [&s.casing, &s.rub_screw].into_iter().enumerate() {
                if let Some(&p) = rub.penetration.get(k) {
                    self.max_penetration[i] = self.max_penetration[i].max(p);
                }
            }
            if let Some(&e) = s.energy.get(k) {
                self.first_energy.get_or_insert(e);
                self.last_energy = e;
            }
            if let (Some(&w), Some(&d)) = (s.drive_work.get(k), s.dissipated.get(k)) {
                let (w0, d0) = *self.first_work.get_or_insert((w, d));
                self.drive_work = w - w0;
                self.dissipated = d - d0;
            }
            self.max_bit_speed = self.max_bit_speed.max(s.phi_rate[k]);
            let d = &s.drive;
            if let (Some(&w), Some(&tob), Some(&stuck), Some(&tm)) = (
                d.weight_on_bit.get(k),
                d.torque_on_bit.get(k),
                d.stuck.get(k),
                d.motor_torque.get(k),
            ) {
                self.drive_samples += 1;
                if w > 0.0 {
                    self.on_bottom += 1;
                    self.sum_tob_on_bottom += tob;
                    self.sum_wob_on_bottom += w;
                }
                self.stuck += usize::from(stuck);
                self.max_tob = self.max_tob.max(tob);
                self.sum_motor_torque += tm;
            }
            self.last_t = t;
        }
        self.samples += s.len();
        self.casing_contacts += s.casing.events.len();
        self.screw_contacts += s.rub_screw.events.len();
    }

    /// The analysed window's first sample in the ring and its span \[s\]: the last
    /// `SPECTRUM_WINDOW_S`, or the whole run when it is shorter than twice that.
    fn window(&self) -> Option<(usize, f64)> {
        let n = self.ring_t.len();
        let dt = if n >= 2 {
            self.ring_t[1] - self.ring_t[0]
        } else {
            0.0
        };
        if n < 16 || dt <= 0.0 {
            return None;
        }
        let t_end = self.ring_t[n - 1];
        let window = if t_end >= 2.0 * SPECTRUM_WINDOW_S {
            SPECTRUM_WINDOW_S
        } else {
            t_end
        };
        let first = self
            .ring_t
            .partition_point(|&t| t < t_end - window - 0.5 * dt);
        (n - first >= 16).then_some((first, dt))
    }

    /// Spectra of the run's end: the last `SPECTRUM_WINDOW_S` (the whole run when shorter than
    /// twice that). A run of fewer than 16 samples has none.
    pub fn spectra(&self) -> Result<RunSpectra> {
        let Some((first, dt)) = self.window() else {
            return Err(TwinError::RunTooShort {
                samples: self.samples,
            });
        };
        let n = self.ring_t.len();
        let mut analyzer = SpectrumAnalyzer::new(n - first)?;
        let mut spectrum = |v: &VecDeque<f64>| {
            let v: Vec<f64> = v.range(first..).copied().collect();
            analyzer
                .amplitude_spectrum_with(&v, dt, Window::Hann, Detrend::Mean)
                .map_err(TwinError::from)
        };
        Ok(RunSpectra {
            window_s: [self.ring_t[first], self.ring_t[n - 1]],
            x: spectrum(&self.ring_x)?,
            y: spectrum(&self.ring_y)?,
        })
    }

    /// The whirl over the spectrum window (mixed and 0 without one).
    fn whirl(&self) -> WhirlSummary {
        match self.window() {
            Some((first, _)) => {
                let x: Vec<f64> = self.ring_x.range(first..).copied().collect();
                let y: Vec<f64> = self.ring_y.range(first..).copied().collect();
                WhirlSummary::of(&x, &y, 0)
            }
            None => WhirlSummary {
                direction: "mixed",
                index: 0.0,
            },
        }
    }

    /// The summary of a run whose samples these statistics absorbed; `output` gives the
    /// dynamics, the step counts, the wall time and the failure.
    pub fn summary(&self, spec: &RunSpec, output: &RunOutput) -> RunSummary {
        let spectra = self.spectra();
        let mut missing = Vec::new();
        let (peaks, window) = match &spectra {
            Ok(spectra) => {
                // The lines must be at least two bins apart to count as separate.
                let resolution =
                    1.0 / (spectra.window_s[1] - spectra.window_s[0]).max(f64::MIN_POSITIVE);
                (
                    dominant_frequencies(&spectra.x, DOMINANT_LINES, 2.0 * resolution),
                    Some(spectra.window_s),
                )
            }
            Err(e) => {
                missing.push(format!(
                    "dominant lines, spectrum window and whirl: {}",
                    e.report()
                ));
                (Vec::new(), None)
            }
        };
        let nf = spec.rig.natural_frequencies();
        let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
        let energy_change_j = self.first_energy.map_or(0.0, |e0| self.last_energy - e0);
        let fraction = |count: usize, of: usize| {
            if of == 0 {
                0.0
            } else {
                count as f64 / of as f64
            }
        };
        let mean_on_bottom = |sum: f64| {
            if self.on_bottom == 0 {
                0.0
            } else {
                sum / self.on_bottom as f64
            }
        };
        let drive = DriveSummary {
            on_bottom_fraction: fraction(self.on_bottom, self.drive_samples),
            stick_fraction: fraction(self.stuck, self.drive_samples),
            mean_torque_on_bit_nm: mean_on_bottom(self.sum_tob_on_bottom),
            max_torque_on_bit_nm: self.max_tob,
            mean_weight_on_bit_n: mean_on_bottom(self.sum_wob_on_bottom),
            max_bit_speed_rad_s: self.max_bit_speed,
            mean_motor_torque_nm: if self.drive_samples == 0 {
                0.0
            } else {
                self.sum_motor_torque / self.drive_samples as f64
            },
        };
        RunSummary {
            drive,
            contact_fraction: fraction(self.any_contact, self.samples),
            contact_fraction_by_pair: ContactFractions {
                casing: fraction(self.casing_contacts, self.samples),
                rub_screw: fraction(self.screw_contacts, self.samples),
            },
            max_normal_force_n: self.max_normal_force,
            max_penetration_m: ContactPenetrations {
                casing: self.max_penetration[0],
                rub_screw: self.max_penetration[1],
            },
            whirl: self.whirl(),
            scenario: spec.name.clone(),
            model: output.model.name().to_owned(),
            solver: (output.model == crate::scenario::ModelKind::Segmented)
                .then(|| spec.sim.segmented_solver.name().to_owned()),
            duration_s: self.last_t,
            dt_s: spec.sim.dt,
            sample_dt_s: spec.sim.sample_dt(),
            samples: self.samples,
            steps: output.steps,
            rejected_steps: output.rejected_steps,
            wall_s: output.wall_s,
            real_time_factor: if output.wall_s > 0.0 {
                self.last_t / output.wall_s
            } else {
                f64::INFINITY
            },
            max_orbit_radius_m: self.max_r,
            max_orbit_radius_at_s: self.max_r_at,
            dominant_frequencies_hz: peaks.iter().map(|p| p.freq_hz).collect(),
            dominant_amplitudes_m: peaks.iter().map(|p| p.amplitude).collect(),
            spectrum_window_s: window,
            natural_frequencies_hz: NaturalFrequenciesHz {
                lateral: hz(nf.lateral),
                axial: hz(nf.axial),
                torsional_locked: hz(nf.torsional_locked),
                torsional_free: hz(nf.torsional_free),
            },
            bending_modes_hz: bending_modes_hz(spec),
            energy_change_j,
            energy_balance: {
                let residual_j = self.drive_work - self.dissipated - energy_change_j;
                EnergyBalance {
                    drive_work_j: self.drive_work,
                    dissipated_j: self.dissipated,
                    residual_j,
                    residual_fraction: (self.drive_work > 0.0)
                        .then(|| residual_j / self.drive_work),
                }
            },
            completed: output.failure.is_none() && !output.stopped,
            failure: output.failure.as_ref().map(|e| e.report()),
            missing,
            steady_state: None,
        }
    }
}

/// Spectra of the last `SPECTRUM_WINDOW_S` of a run held whole.
pub fn run_spectra(output: &RunOutput) -> Result<RunSpectra> {
    RunStats::of(&output.signals).spectra()
}

/// The summary of a run held whole.
pub fn summarize(spec: &RunSpec, output: &RunOutput) -> RunSummary {
    RunStats::of(&output.signals).summary(spec, output)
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
