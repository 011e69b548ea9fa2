//! `rig calibrate`: fit the twin's lateral parameters to a measured probe record (the `rig analyze`
//! CSV) with the constrained least squares of `twin_calibrate` (clarabel), write the calibrated
//! scenario, a JSON report and a recording that overlays the record and the calibrated twin.
//!
//! The probes are taken to see the disc centre (X, Y of the lumped rig). Formulation (a), the
//! equation-error fit, gives the estimates; (b), the 1X frequency-domain fit of a run-up, is
//! reported beside it as a cross-check; (c) fits the casing's clearance and stiffness from the
//! contact episodes when `clearance` is asked for.

use anyhow::{Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use twin::scenario::DriveSpec;
use twin::{RunSpec, Scenario};
use twin_calibrate::{
    contact_fit, equation_error, frequency_fit, FitSpec, JeffcottParams, Known, LateralFit,
    ProbeFile, RecordPasses,
};

/// What can be fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// K0: the lateral stiffness.
    K0,
    /// C_XX: the lateral damping coefficient.
    Damping,
    /// m_a: the added mass (the lateral mass less M + m_u).
    AddedMass,
    /// m_u e and its angle.
    Unbalance,
    /// The casing's clearance δ and contact stiffness K_s.
    Clearance,
}

/// Parses `k0,damping,...`.
pub fn parse_targets(text: &str) -> Result<Vec<Target>> {
    let mut out = Vec::new();
    for word in text.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        let t = match word {
            "k0" => Target::K0,
            "damping" => Target::Damping,
            "added_mass" => Target::AddedMass,
            "unbalance" => Target::Unbalance,
            "clearance" => Target::Clearance,
            other => anyhow::bail!(
                "--fit: `{other}` is not a parameter (allowed: k0, damping, added_mass, unbalance, clearance)"
            ),
        };
        if !out.contains(&t) {
            out.push(t);
        }
    }
    if out.is_empty() {
        anyhow::bail!("--fit is empty (allowed: k0, damping, added_mass, unbalance, clearance)");
    }
    Ok(out)
}

/// Samples in contact below which `--fit clearance` finds no casing.
const MIN_CONTACT_SAMPLES: usize = 100;

/// One fit's estimates, SI.
#[derive(Clone, Debug, Serialize)]
pub struct Estimates {
    /// Lateral mass M + m_u + m_a \[kg\] and its standard error.
    pub mass_kg: [f64; 2],
    /// Lateral stiffness at the mean axial load k [N/m].
    pub stiffness_n_per_m: [f64; 2],
    /// Lateral damping coefficient c [N s/m].
    pub damping_n_s_per_m: [f64; 2],
    /// Its damping ratio ζ = c / (2 √(k m)) \[-\] and the standard error c's gives it.
    pub damping_ratio: [f64; 2],
    /// Unbalance m_u e [kg m].
    pub unbalance_kg_m: [f64; 2],
    /// Unbalance angle \[rad\].
    pub unbalance_angle_rad: [f64; 2],
    /// Probe offsets (x, y) \[m\].
    pub probe_offset_m: [f64; 2],
    /// Scaled condition number of the fit \[-\].
    pub scaled_condition_number: f64,
    /// Free parameters.
    pub free: Vec<&'static str>,
    /// RMS of the equation residual (row units).
    pub residual_rms: f64,
}

fn estimates(fit: &LateralFit) -> Estimates {
    let (p, e) = (&fit.params, &fit.std_errors);
    Estimates {
        mass_kg: [p.mass, e.mass],
        stiffness_n_per_m: [p.stiffness, e.stiffness],
        damping_n_s_per_m: [p.damping, e.damping],
        damping_ratio: {
            let critical = 2.0 * (p.stiffness * p.mass).max(0.0).sqrt();
            [p.damping / critical, e.damping / critical]
        },
        unbalance_kg_m: [p.unbalance, e.unbalance],
        unbalance_angle_rad: [p.unbalance_phase, e.unbalance_phase],
        probe_offset_m: [fit.probe.offset_x, fit.probe.offset_y],
        scaled_condition_number: fit.diagnostics.scaled_condition_number,
        free: fit.diagnostics.free_parameters.clone(),
        residual_rms: fit.diagnostics.residual_rms,
    }
}

/// The casing fit.
#[derive(Clone, Debug, Serialize)]
pub struct CasingEstimate {
    /// δ \[m\] and its standard error.
    pub clearance_m: [f64; 2],
    /// K_s [N/m] and its standard error.
    pub stiffness_n_per_m: [f64; 2],
    /// μ estimated from the tangential residual \[-\].
    pub friction: f64,
    /// Samples in contact.
    pub contact_samples: usize,
}

/// The JSON report.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationReport {
    /// The record.
    pub probes: String,
    /// The base scenario.
    pub scenario: String,
    /// What was fitted.
    pub fitted: Vec<Target>,
    /// Formulation (a): the estimates written to the scenario.
    pub equation_error: Estimates,
    /// Formulation (b), when the record is a run-up (else why not).
    pub frequency_fit: Result<Estimates, String>,
    /// Formulation (c).
    pub casing: Option<CasingEstimate>,
    /// Relative RMS of the calibrated twin's X, Y against the record \[-\].
    pub rerun_relative_rms: f64,
    /// How the probe file was read (separator, lines, time range, resampling).
    pub input: twin_signal::analyze::InputReport,
    /// When the file's times were resampled: the file's first time \[s\]; the fits and the
    /// recording then count time from 0 at it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_origin_s: Option<f64>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Everything `rig calibrate` does.
pub fn run(
    probes_path: &Path,
    scenario_path: &Path,
    scenario: &Scenario,
    targets: &[Target],
    runout: bool,
    range: twin_signal::probes::TimeRange,
    out: &Path,
) -> Result<CalibrationReport> {
    let runout = if runout {
        twin_calibrate::RunoutModel::OncePerRev
    } else {
        twin_calibrate::RunoutModel::None
    };
    let ee_options = equation_error::EquationErrorOptions {
        runout,
        ..equation_error::EquationErrorOptions::default()
    };
    let ff_options = frequency_fit::FrequencyFitOptions {
        runout,
        ..frequency_fit::FrequencyFitOptions::default()
    };
    use twin_signal::probes::{Sampling, RESAMPLE_TOLERANCE, SAMPLING_TOLERANCE};
    // The record is read as a stream, once per pass (the scan, the fits' passes, the rerun).
    let probes = match ProbeFile::open(probes_path, range) {
        Err(twin_calibrate::CalibrationError::MissingSpeed) => anyhow::bail!(
            "{}: calibration needs the shaft speed: add a `speed_rpm` or `speed_rad_s` column",
            probes_path.display()
        ),
        other => other?,
    };
    let scan = probes.scan().clone();
    if let Some([lowest, _]) = scan.speed_range_rad_s.filter(|r| r[0] < 0.0) {
        // Named as the record's, not as the drive it would feed (`drive.points[..]`).
        anyhow::bail!(
            "{}: speed column `{}` down to {} rad/s: allowed ≥ 0 (the calibrated twin's motor \
             follows the record's speed, turning one way)",
            probes_path.display(),
            scan.columns.speed_column.as_deref().unwrap_or("speed"),
            twin::error::Sig6(lowest)
        );
    }
    let info = *probes.info();
    let resampled = scan.sampling == Sampling::Resampled;
    // The fits and the recording count time from 0 at the first row; a resampled record's
    // times are its grid's, t_first + k·dt.
    let time_origin_s = resampled.then_some(scan.first_time_s);
    let input = twin_signal::analyze::InputReport {
        separator: scan.columns.separator_name(),
        lines: scan.lines,
        time_range_s: [range.from_s, range.to_s],
        resampled,
        max_step_deviation: scan.max_step_deviation,
        even_tolerance: SAMPLING_TOLERANCE,
        resample_tolerance: RESAMPLE_TOLERANCE,
    };
    let spec = RunSpec::new(scenario, None)?;
    let rig = &spec.rig();
    let p = rig.params();
    let base = JeffcottParams {
        mass: rig.lateral_mass(),
        damping: rig.lateral_damping(),
        stiffness: rig.lateral_stiffness(p.axial_load.mean),
        unbalance: p.imbalance.mass * p.imbalance.radius,
        unbalance_phase: p.imbalance.angle,
    };
    let wants = |t: Target| targets.contains(&t);
    let mut fit_spec = FitSpec { known: Vec::new() };
    if !wants(Target::AddedMass) {
        fit_spec.known.push(Known::Mass(base.mass));
    }
    if !wants(Target::K0) {
        fit_spec.known.push(Known::Stiffness(base.stiffness));
    }
    if !wants(Target::Damping) {
        fit_spec.known.push(Known::Damping(base.damping));
    }
    if !wants(Target::Unbalance) {
        fit_spec.known.push(Known::Unbalance {
            magnitude: base.unbalance,
            phase: base.unbalance_phase,
        });
    }
    let mut a = equation_error::fit_equation_error_passes(&probes, &fit_spec, &ee_options)?;
    let bins = frequency_fit::extract_1x_passes(&probes, &ff_options);
    let b = bins.as_ref().map_err(|e| e.to_string()).and_then(|bins| {
        frequency_fit::fit_frequency_bins(bins, &fit_spec, &ff_options)
            .map(|f| estimates(&f.fit))
            .map_err(|e| e.to_string())
    });
    let casing = if wants(Target::Clearance) {
        // The contact forces bias a rotor fitted over the whole record: fit the contact, refit the
        // rotor on the samples safely out of contact (radius below 0.9 δ, 50 ms guard bands), and
        // fit the contact again with that rotor.
        let options = contact_fit::ContactFitOptions::default();
        let first = contact_fit::fit_contact_passes(&probes, &a.params, &a.probe, &options)?;
        a = equation_error::fit_equation_error_passes(
            &probes,
            &fit_spec,
            &equation_error::EquationErrorOptions {
                exclude_contact: Some(equation_error::ContactExclusion {
                    radius: 0.9 * first.clearance,
                    guard_s: 0.05,
                }),
                ..ee_options.clone()
            },
        )?;
        let c = contact_fit::fit_contact_passes(&probes, &a.params, &a.probe, &options)?;
        // A casing is identified when its stiffness is resolved (beyond two standard errors),
        // felt (at least a hundredth of the shaft's own: softer, its force past δ is lost in
        // the shaft's) and touched for long enough (MIN_CONTACT_SAMPLES: the few samples of a
        // noisy orbit's tail past a hinge are not a rub). A record without contact fails one:
        // the bench's run-up at 30 dB gave 47 samples, the same without noise K_s = 1e-4 k.
        if c.stiffness < 2.0 * c.stiffness_se
            || c.stiffness < 0.01 * a.params.stiffness
            || c.contact_samples < MIN_CONTACT_SAMPLES
        {
            anyhow::bail!(
                "--fit clearance: no contact in the record: the casing cannot be identified \
                 (K_s = {:.6e} ± {:.2e} N/m from {} samples past δ = {:.6e} m, against the shaft's \
                 k = {:.6e} N/m; allowed: a record whose rotor touches the casing)",
                c.stiffness,
                c.stiffness_se,
                c.contact_samples,
                c.clearance,
                a.params.stiffness
            );
        }
        Some(CasingEstimate {
            clearance_m: [c.clearance, c.clearance_se],
            stiffness_n_per_m: [c.stiffness, c.stiffness_se],
            friction: c.friction.clamp(0.0, 10.0),
            contact_samples: c.contact_samples,
        })
    } else {
        None
    };

    // The calibrated rig.
    let mut params = p.clone();
    let fitted = &a.params;
    if wants(Target::K0) {
        params.shaft.lateral_stiffness = fitted.stiffness + rig.softening(p.axial_load.mean, 0.0);
    }
    if wants(Target::Damping) {
        params.damping.lateral_coefficient = Some(fitted.damping);
    }
    if wants(Target::Unbalance) {
        // The fit gives m_u e; it goes back as a mass at the scenario's radius, M giving back
        // what m_u takes so that the lateral mass M + m_u stays the one fitted. The radius moves
        // only when the disc requires it: none set, or a mass that M cannot give.
        let radius = if params.imbalance.radius > 0.0 {
            params.imbalance.radius
        } else {
            0.8 * params.disc.radius
        };
        let mass = fitted.unbalance / radius;
        let taken = mass - params.imbalance.mass;
        if params.disc.mass - taken > 0.5 * params.disc.mass {
            params.imbalance.mass = mass;
            params.imbalance.radius = radius;
            params.disc.mass -= taken;
        } else {
            params.imbalance.radius =
                (fitted.unbalance / params.imbalance.mass.max(1e-12)).min(params.disc.radius);
            params.imbalance.mass = fitted.unbalance / params.imbalance.radius;
        }
        params.imbalance.angle = fitted.unbalance_phase;
    }
    if let Some(c) = &casing {
        params.casing.clearance = c.clearance_m[0];
        params.casing.contact.stiffness = c.stiffness_n_per_m[0];
        params.casing.contact.friction = c.friction;
    }
    let added_mass = fitted.mass - rig.moving_mass();
    if wants(Target::AddedMass) && added_mass.abs() > 1e-9 {
        // The lumped lateral mass is M + m_u + m_a: the fitted surplus rides on M here, so that the
        // calibrated scenario reproduces the record whatever the fluid model.
        params.disc.mass += added_mass - rig.lateral_added_mass();
    }
    let mut calibrated = scenario.clone();
    calibrated.rig = params;
    calibrated.name = format!("{}_calibrated", scenario.name);

    // Rerun the calibrated twin on the record's speed profile (400 points of it).
    let mut rerun_scenario = calibrated.clone();
    let (n, dt) = (info.samples, info.dt);
    let step = (n / 400).max(1);
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(n / step + 2);
    // The record's first stretch (three decay times of the fitted mode, or ten of its periods if
    // longer; at most 2 s), for the state it starts in.
    let omega_n = (fitted.stiffness / fitted.mass).sqrt();
    let zeta = fitted.damping / (2.0 * (fitted.stiffness * fitted.mass).sqrt());
    let stretch = (3.0 / (zeta * omega_n))
        .max(10.0 * std::f64::consts::TAU / omega_n)
        .min(2.0);
    let head = ((stretch / dt) as usize + 1).min(n);
    let mut first: [Vec<f64>; 2] = [Vec::with_capacity(head), Vec::with_capacity(head)];
    let (ox, oy) = (a.probe.offset_x, a.probe.offset_y);
    probes.pass(&mut |k, x, y, speed| {
        if k % step == 0 || k + 1 == n {
            points.push([k as f64 * dt, speed / twin::model::RPM]);
        }
        if k < head {
            first[0].push(x - ox);
            first[1].push(y - oy);
        }
        Ok(())
    })?;
    rerun_scenario.drive = DriveSpec::Points { points };
    let sub = (dt / 1e-4).ceil().max(1.0);
    rerun_scenario.simulation.dt = dt / sub;
    rerun_scenario.simulation.sample_dt = Some(dt);
    rerun_scenario.simulation.duration = (n - 1) as f64 * dt;
    rerun_scenario.simulation.model = twin::ModelKind::Multibody;
    // The state the record starts in: the twin from rest over the first stretch, and the free
    // response of the fitted mode that makes up the difference (least squares over the stretch).
    if head >= 2 && zeta < 1.0 {
        let mut from_rest = rerun_scenario.clone();
        from_rest.simulation.duration = (head - 1) as f64 * dt;
        let out = twin::sim::run(&RunSpec::new(&from_rest, None)?, &mut |_| {})
            .context("running the calibrated twin from rest")?;
        let s = &out.signals;
        let residual = |record: &[f64], twin: &[f64]| -> Vec<f64> {
            record.iter().zip(twin).map(|(r, t)| r - t).collect()
        };
        if let (Some([x, vx]), Some([y, vy])) = (
            twin_calibrate::start_from_residual(&residual(&first[0], &s.x), dt, omega_n, zeta),
            twin_calibrate::start_from_residual(&residual(&first[1], &s.y), dt, omega_n, zeta),
        ) {
            let initial = &mut rerun_scenario.simulation.initial;
            (initial.x, initial.vx, initial.y, initial.vy) = (x, vx, y, vy);
        }
    }
    let rerun_spec = RunSpec::new(&rerun_scenario, None)?;
    let overlay = rerun_alongside(&probes, rerun_spec, (ox, oy))?;
    let rerun_relative_rms = overlay.relative_rms();

    // Files: the scenario, the report, the overlay recording.
    let toml_body = toml::to_string_pretty(&calibrated.rig).context("serialising the rig")?;
    #[derive(Serialize)]
    struct Run<'a> {
        drive: &'a DriveSpec,
        simulation: &'a twin::scenario::SimulationSpec,
    }
    // The record's operating conditions: its speed profile, duration, sample rate and the state it
    // starts in, so that `rig run` of the calibrated scenario is the recorded experiment (in the
    // base's model).
    let mut simulation = rerun_scenario.simulation.clone();
    simulation.model = scenario.simulation.model;
    if simulation.model == twin::ModelKind::Segmented {
        // the chain's own step, sampled at the record's rate
        simulation.dt = scenario.simulation.dt;
    }
    let run_tables = toml::to_string_pretty(&Run {
        drive: &rerun_scenario.drive,
        simulation: &simulation,
    })
    .context("serialising the drive and the simulation")?;
    let mut header = format!(
        "# Calibrated by `rig calibrate {}` from {} (twin {}, commit {}).\n\
         # Fitted: {:?}; formulation (a), the equation-error fit.\n",
        probes_path.display(),
        scenario_path.display(),
        twin_recording::VERSION,
        twin_recording::GIT_COMMIT,
        targets,
    );
    if wants(Target::AddedMass) {
        header.push_str(&format!(
            "# Added mass m_a = {added_mass:.6e} kg (lateral mass {:.6e} kg less M + m_u), carried by disc.mass.\n",
            fitted.mass
        ));
    }
    let toml_text = format!(
        "{header}name = \"{}\"\ndescription = \"{} calibrated to {}\"\npreset = \"{}\"\n\n{toml_body}\n{run_tables}",
        calibrated.name,
        scenario.name,
        probes_path.display(),
        scenario.preset
    );
    // The file must read back as a valid scenario.
    Scenario::from_toml(&toml_text, "calibrated scenario", &calibrated.name)
        .and_then(|s| RunSpec::new(&s, None).map(|_| ()))
        .context("the calibrated scenario does not validate")?;
    let json_path = out.with_extension("json");
    let rrd_path = out.with_extension("rrd");
    twin_recording::write_atomically(out, toml_text.as_bytes())?;
    let spectra = overlay.spectra();
    twin_recording::calibration::write_overlay_recording(
        &rrd_path,
        &calibrated.name,
        &twin_recording::calibration::Overlay {
            time: &overlay.time,
            stride: overlay.stride,
            measured: (&overlay.measured[0], &overlay.measured[1]),
            twin: (&overlay.twin[0], &overlay.twin[1]),
            spectra: spectra
                .as_ref()
                .map(|(f, m, t)| (f.as_slice(), m.as_slice(), t.as_slice())),
            spectrum_segment: overlay.segment,
            bode: bins.as_ref().ok().map(|b| (b.as_slice(), info.t0)),
        },
    )?;
    let report = CalibrationReport {
        probes: probes_path.display().to_string(),
        scenario: scenario_path.display().to_string(),
        fitted: targets.to_vec(),
        equation_error: estimates(&a),
        frequency_fit: b,
        casing,
        rerun_relative_rms,
        input,
        time_origin_s,
        files: vec![out.to_path_buf(), json_path.clone(), rrd_path],
    };
    twin_recording::write_atomically(
        &json_path,
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    Ok(report)
}

/// Samples per segment of the overlay's mean spectra.
const SPECTRUM_SEGMENT: usize = 1 << 16;

/// What the rerun beside the record leaves: the bounded arrays the recording draws and the
/// running sums of the comparison.
struct OverlayData {
    /// Every `stride`-th sample's time from the record's start \[s\].
    time: Vec<f64>,
    stride: usize,
    /// The record less its probe offsets, x and y \[m\], at `time`.
    measured: [Vec<f64>; 2],
    /// The twin's x and y \[m\] at `time`, as far as it ran.
    twin: [Vec<f64>; 2],
    /// Σ |twin − record|² and Σ |record|² \[m²\] over the samples both have.
    sums: [f64; 2],
    /// Samples per spectrum segment, the sampling interval \[s\], and the sums of the segments'
    /// amplitude spectra of x (measured, twin) with their count.
    segment: usize,
    dt: f64,
    spectra: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    segments: usize,
    /// Record samples not yet paired with the twin's: (index, x, y) \[m\], offsets removed.
    pending: std::collections::VecDeque<(usize, f64, f64)>,
    /// The current spectrum segment of x, measured and twin \[m\].
    seg: [Vec<f64>; 2],
}

impl OverlayData {
    fn relative_rms(&self) -> f64 {
        (self.sums[0] / self.sums[1].max(f64::MIN_POSITIVE)).sqrt()
    }
    /// The mean amplitude spectra (frequencies \[Hz\], measured x, twin x \[m\]).
    fn spectra(&self) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let (f, m, t) = self.spectra.as_ref()?;
        let k = self.segments as f64;
        Some((
            f.clone(),
            m.iter().map(|v| v / k).collect(),
            t.iter().map(|v| v / k).collect(),
        ))
    }
    /// Pairs the twin's samples with the pending record samples, in order.
    fn pair(&mut self, signals: &twin::signals::Signals) {
        for j in 0..signals.len() {
            let Some((k, mx, my)) = self.pending.pop_front() else {
                return;
            };
            let (tx, ty) = (signals.x[j], signals.y[j]);
            self.sums[0] += (tx - mx).powi(2) + (ty - my).powi(2);
            self.sums[1] += mx * mx + my * my;
            if k % self.stride == 0 {
                self.twin[0].push(tx);
                self.twin[1].push(ty);
            }
            self.seg[0].push(mx);
            self.seg[1].push(tx);
            if self.seg[0].len() == self.segment {
                let [m, t] = std::mem::take(&mut self.seg);
                self.add_segment(&m, &t);
                self.seg = [m, t];
                self.seg[0].clear();
                self.seg[1].clear();
            }
        }
    }

    /// Adds one full segment of x (measured, twin).
    fn add_segment(&mut self, measured: &[f64], twin: &[f64]) {
        let centred = |x: &[f64]| -> Vec<f64> {
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            x.iter().map(|v| v - mean).collect()
        };
        let hann = twin_signal::spectrum::Window::Hann;
        let (Ok(a), Ok(b)) = (
            twin_signal::spectrum::amplitude_spectrum(&centred(measured), self.dt, hann),
            twin_signal::spectrum::amplitude_spectrum(&centred(twin), self.dt, hann),
        ) else {
            return;
        };
        match &mut self.spectra {
            None => self.spectra = Some((a.freq_hz, a.amplitude, b.amplitude)),
            Some((_, m, t)) => {
                m.iter_mut().zip(&a.amplitude).for_each(|(s, v)| *s += v);
                t.iter_mut().zip(&b.amplitude).for_each(|(s, v)| *s += v);
            }
        }
        self.segments += 1;
    }
}

/// Runs the calibrated twin in lockstep with one more pass over the record: the twin advances
/// to each chunk's last time and its samples are paired with the record's, so that neither is
/// held whole.
fn rerun_alongside(probes: &ProbeFile, spec: RunSpec, offset: (f64, f64)) -> Result<OverlayData> {
    use std::collections::VecDeque;
    let info = *probes.info();
    let n = info.samples;
    let stride =
        twin_signal::analyze::view::stride(n, twin_signal::analyze::view::MAX_TRACE_POINTS);
    let segment = n.min(SPECTRUM_SEGMENT);
    let mut out = OverlayData {
        time: Vec::with_capacity(n / stride + 1),
        stride,
        measured: [Vec::new(), Vec::new()],
        twin: [Vec::new(), Vec::new()],
        sums: [0.0; 2],
        segment,
        dt: info.dt,
        spectra: None,
        segments: 0,
        pending: VecDeque::with_capacity(2048),
        seg: [Vec::with_capacity(segment), Vec::with_capacity(segment)],
    };
    let mut sim = twin::Simulator::from_spec(spec)?;
    let mut failed: Option<twin::TwinError> = None;
    probes.pass(&mut |k, x, y, _| {
        let (mx, my) = (x - offset.0, y - offset.1);
        out.pending.push_back((k, mx, my));
        if k % stride == 0 {
            out.time.push(k as f64 * info.dt);
            out.measured[0].push(mx);
            out.measured[1].push(my);
        }
        if out.pending.len() >= 1024 && failed.is_none() {
            match sim.advance_to(k as f64 * info.dt) {
                Ok(_) => out.pair(&sim.take_signals()),
                Err(e) => failed = Some(e),
            }
        }
        Ok(())
    })?;
    if let Some(e) = failed {
        return Err(e).context("rerunning the calibrated twin");
    }
    // A twin that diverges stops sampling: the rest of the record stays unpaired.
    let end = sim.end_time();
    sim.advance_to(end)
        .context("rerunning the calibrated twin")?;
    out.pair(&sim.take_signals());
    let rest = sim.finish().context("rerunning the calibrated twin")?;
    out.pair(&rest.signals);
    Ok(out)
}

/// `rig calibrate` from the command line: checks the options, calibrates, prints the estimates.
pub fn run_cli(
    probes: &Path,
    scenario_path: &Path,
    fit: &str,
    out: Option<PathBuf>,
    runout: bool,
    range: twin_signal::probes::TimeRange,
) -> Result<(), crate::Failure> {
    let targets = parse_targets(fit).map_err(crate::input)?;
    let scenario = crate::load(Some(scenario_path)).map_err(crate::input)?;
    let stem = probes
        .file_stem()
        .map_or("probes".to_owned(), |s| s.to_string_lossy().into_owned());
    let out = crate::output_path_with(
        out,
        &format!("{stem}.calibrated.toml"),
        "toml",
        "the calibrated scenario",
    )?;
    crate::probe_writable(&out).map_err(crate::input)?;
    let report = run(
        probes,
        scenario_path,
        &scenario,
        &targets,
        runout,
        range,
        &out,
    )
    .map_err(crate::input)?;
    let e = &report.equation_error;
    println!(
        "calibrated {} from {} ({:?})",
        report.scenario, report.probes, report.fitted
    );
    println!(
        "  stiffness k  {:.6e} ± {:.2e} N/m\n  damping c    {:.6e} ± {:.2e} N s/m (ζ = {:.6} ± {:.2e})\n  mass         {:.6e} ± {:.2e} kg\n  unbalance    {:.6e} ± {:.2e} kg m at {:.4} rad\n  conditioning {:.3e} (scaled)",
        e.stiffness_n_per_m[0],
        e.stiffness_n_per_m[1],
        e.damping_n_s_per_m[0],
        e.damping_n_s_per_m[1],
        e.damping_ratio[0],
        e.damping_ratio[1],
        e.mass_kg[0],
        e.mass_kg[1],
        e.unbalance_kg_m[0],
        e.unbalance_kg_m[1],
        e.unbalance_angle_rad[0],
        e.scaled_condition_number
    );
    match &report.frequency_fit {
        Ok(f) => println!(
            "  cross-check (1X frequency fit): k {:.6e} N/m, c {:.6e} N s/m, unbalance {:.6e} kg m",
            f.stiffness_n_per_m[0], f.damping_n_s_per_m[0], f.unbalance_kg_m[0]
        ),
        Err(why) => println!("  cross-check (1X frequency fit) not possible: {why}"),
    }
    if let Some(c) = &report.casing {
        println!(
            "  casing       δ = {:.4e} ± {:.1e} m, K_s = {:.4e} ± {:.1e} N/m ({} samples in contact)",
            c.clearance_m[0], c.clearance_m[1], c.stiffness_n_per_m[0], c.stiffness_n_per_m[1], c.contact_samples
        );
    }
    if report.input.resampled {
        println!(
            "  resampled    steps within {:.3e} of dt (allowed {}): linearly interpolated onto dt; time from 0 at {} s",
            report.input.max_step_deviation,
            report.input.resample_tolerance,
            report.time_origin_s.unwrap_or(0.0)
        );
    }
    println!(
        "  rerun of the calibrated twin: relative RMS {:.4} of the record",
        report.rerun_relative_rms
    );
    for f in &report.files {
        println!("  wrote {}", f.display());
    }
    Ok(())
}
