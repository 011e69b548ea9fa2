//! The Rerun recording of a run (.rrd), with a default layout (blueprint).
//!
//! Schema (timeline `sim_time`, seconds):
//! - `/rig/...` — the rig in 3-D, world frame, z up: `tank`, `rock`, `casing`, `rub_screw`, `shaft`
//!   (a line strip through the bottom support, the rub screw's station, the disc and the motor,
//!   deflections magnified by the factor in the view's name), `disc` (transform over time: the
//!   disc centre and its spin angle; `disc/body` the disc, `disc/imbalance` the mass m_u).
//! - `/orbit/disc` — the disc centre's orbit (X, Y, Z − Z₀) at true scale, drawn in mm: a trail of the last
//!   `TRAIL_S` seconds and `/orbit/disc/now` the current point.
//! - `/signals/disc/{x,y,z}` [m], `/signals/disc/spin_speed` and `/signals/motor/speed` [rad/s],
//!   `/signals/disc/psi` (ψ) [rad], `/signals/disc/orbit_radius` [m], `/signals/energy` [J].
//! - `/signals/drive/{motor_torque,torque_on_bit,rub_torque}` [N m], `.../{weight_on_bit,axial_load}`
//!   [N], `.../stuck` (1 while the bit sticks) and `.../tachometer` (the once-per-revolution pulse
//!   of the motor's keyphasor: 1 at the first sample of each turn).
//! - `/rig/water` — the liquid up to its free surface (in water), `/rig/water/surface` the
//!   sloshing free surface (elevation magnified like the deflections); `/fluid/added_mass` [kg] and
//!   `/fluid/modes/{n}/{x,y}` the sloshing modes' displacements relative to the disc [m].
//! - `/tf/map/image` — the time–frequency map of X (Hann spectrogram, dB), `/tf/map/order_*` the
//!   order lines ½X, 1X … 5X over it, `/tf/map/ticks` frequency labels, `/tf/axes` how to read it.
//! - `/spectra/{x,y}` — single-sided amplitude spectra of X and Y over the run's end [m vs Hz].
//! - `/contacts/{casing,rub_screw}/{normal_force,friction_force}` [N], `.../state` (1 in contact),
//!   and at the contact instants `.../point` (world [m]) and `.../arrow` (the contact force on the
//!   moving body, drawn `ARROW_LENGTH` long for the run's largest force).
//! - `/scenario` (the scenario text) and `/summary` (the run's figures), as text documents.

use crate::error::{Result, TwinError};
use crate::model::RunSpec;
use crate::sim::RunOutput;
use crate::summary::{RunSpectra, RunSummary};
use geometry::{RigGeometry, TankKind, RUB_SCREW_LENGTH, RUB_SCREW_TIP_RADIUS};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, TimeColumn};
use std::path::{Path, PathBuf};

/// The git commit the twin was built from (`unknown` outside a git checkout; uncommitted changes
/// are not marked).
pub const GIT_COMMIT: &str = env!("TWIN_GIT_COMMIT");

/// The twin's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The recordings' application id.
pub const APP_ID: &str = "drill_string_twin";
/// The timeline.
pub const TIMELINE: &str = "sim_time";
/// Frames per simulated second of the 3-D views.
pub const FRAME_RATE: f64 = 250.0;
/// Length of the orbit trail [s].
pub const TRAIL_S: f64 = 0.2;
/// Highest frequency kept in the recorded spectra [Hz].
pub const SPECTRUM_MAX_HZ: f64 = 500.0;

/// A stable 64-bit FNV-1a hash (the recording id must not change between runs or builds).
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The display magnification of deflections in the rig view: a 1-2-5 factor that draws the
/// largest orbit at about 2 cm.
pub fn deflection_scale(max_orbit_radius: f64) -> f64 {
    if max_orbit_radius.is_nan() || max_orbit_radius <= 0.0 {
        return 1.0;
    }
    let target = 0.02 / max_orbit_radius;
    if target <= 1.0 {
        return 1.0;
    }
    let decade = 10f64.powf(target.log10().floor());
    let mantissa = [1.0, 2.0, 5.0]
        .into_iter()
        .filter(|m| m * decade <= target)
        .fold(1.0, f64::max);
    (mantissa * decade).min(1.0e4)
}

pub(crate) fn rgb(r: u8, g: u8, b: u8) -> rerun::Color {
    rerun::Color::from_rgb(r, g, b)
}

pub(crate) fn output_error(path: &Path, e: impl std::fmt::Display) -> TwinError {
    TwinError::Output {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// The default layout.
fn blueprint(scale: f64) -> Blueprint {
    let rig_name = if scale > 1.0 {
        format!("Rig (deflections drawn ×{scale})")
    } else {
        "Rig".to_owned()
    };
    Blueprint::new(Horizontal::new([
        Vertical::new([
            Spatial3DView::new(rig_name)
                .with_origin("/")
                .with_contents(["/rig/**", "/contacts/**"])
                .into(),
            Spatial3DView::new("Disc orbit [mm]")
                .with_origin("/orbit")
                .into(),
        ])
        .into(),
        Vertical::new([
            TimeSeriesView::new("Disc X, Y [m]")
                .with_contents(["/signals/disc/x", "/signals/disc/y"])
                .into(),
            TimeSeriesView::new("Disc Z [m]")
                .with_contents(["/signals/disc/z"])
                .into(),
            TimeSeriesView::new("Speeds [rad/s]")
                .with_contents(["/signals/disc/spin_speed", "/signals/motor/speed"])
                .into(),
            Tabs::new([
                TimeSeriesView::new("Torsion ψ [rad]")
                    .with_contents(["/signals/disc/psi"])
                    .into(),
                TimeSeriesView::new("Torques [N m]")
                    .with_contents([
                        "/signals/drive/motor_torque",
                        "/signals/drive/torque_on_bit",
                        "/signals/drive/rub_torque",
                    ])
                    .into(),
                TimeSeriesView::new("Weight on bit, axial load [N]")
                    .with_contents(["/signals/drive/weight_on_bit", "/signals/drive/axial_load"])
                    .into(),
                TimeSeriesView::new("Bit stuck, tachometer")
                    .with_contents(["/signals/drive/stuck", "/signals/drive/tachometer"])
                    .into(),
            ])
            .into(),
        ])
        .into(),
        Vertical::new([
            Tabs::new([
                BarChartView::new("Spectrum of X [m]")
                    .with_origin("/spectra/x")
                    .into(),
                BarChartView::new("Spectrum of Y [m]")
                    .with_origin("/spectra/y")
                    .into(),
            ])
            .into(),
            Tabs::new([
                Spatial2DView::new("Time–frequency map of X, with order lines")
                    .with_origin("/tf/map")
                    .into(),
                TextDocumentView::new("How to read the map")
                    .with_origin("/tf/axes")
                    .into(),
            ])
            .into(),
            Tabs::new([
                TextDocumentView::new("Summary")
                    .with_origin("/summary")
                    .into(),
                TextDocumentView::new("Scenario")
                    .with_origin("/scenario")
                    .into(),
                TimeSeriesView::new("Orbit radius and energy")
                    .with_contents(["/signals/disc/orbit_radius", "/signals/energy"])
                    .into(),
                TimeSeriesView::new("Fluid: added mass [kg], sloshing modes [m]")
                    .with_contents(["/fluid/**"])
                    .into(),
            ])
            .into(),
        ])
        .into(),
    ]))
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}

/// Writes `bytes` to `path` atomically: to `path.partial`, then renamed (nothing half-written is
/// left behind).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let partial = partial_path(path);
    std::fs::write(&partial, bytes)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&partial);
            output_error(path, e)
        })
}

/// Writes a recording named `name` with the layout `blueprint` to `path` atomically: the layout
/// first, then what `log` logs, to `path.partial`, renamed once flushed; on an error the partial
/// file is removed. The derived recordings (Campbell, sweep, calibration) are written through it.
pub(crate) fn write_rrd_atomically(
    path: &Path,
    name: String,
    blueprint: Blueprint,
    log: impl FnOnce(&RecordingStream) -> RecResult,
) -> Result<()> {
    let partial = partial_path(path);
    let result = (|| -> RecResult {
        let rec = rerun::RecordingStreamBuilder::new(APP_ID)
            .recording_name(name)
            .with_default_blueprint(blueprint)
            .save(&partial)?;
        rec.flush_blocking()?;
        log(&rec)?;
        rec.flush_blocking()?;
        Ok(())
    })();
    match result {
        Ok(()) => std::fs::rename(&partial, path).map_err(|e| output_error(path, e)),
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            Err(output_error(path, e))
        }
    }
}

/// Writes the recording to `path` atomically: to `path.partial`, then renamed once flushed.
pub fn write_recording(
    path: &Path,
    spec: &RunSpec,
    output: &RunOutput,
    spectra: &RunSpectra,
    summary: &RunSummary,
) -> Result<()> {
    let partial = partial_path(path);
    let result = write_to(&partial, spec, output, spectra, summary);
    match result {
        Ok(()) => std::fs::rename(&partial, path).map_err(|e| output_error(path, e)),
        Err(e) => {
            // Leave nothing half-written behind.
            let _ = std::fs::remove_file(&partial);
            Err(e)
        }
    }
}

/// The temporary file a recording is written to before it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

fn write_to(
    path: &Path,
    spec: &RunSpec,
    output: &RunOutput,
    spectra: &RunSpectra,
    summary: &RunSummary,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| output_error(path, e);
    // Deflections are magnified only when nothing touched: contacts are drawn at true scale.
    let scale = if summary.contact_fraction > 0.0 {
        1.0
    } else {
        deflection_scale(summary.max_orbit_radius_m)
    };
    let recording_id = format!(
        "{:016x}",
        fnv1a(format!("{}\n{}", output.model.name(), spec.scenario_text).as_bytes())
    );
    let rec = rerun::RecordingStreamBuilder::new(APP_ID)
        .recording_id(recording_id)
        .recording_name(format!("{} ({})", spec.name, output.model.name()))
        .with_default_blueprint(blueprint(scale))
        .save(path)
        .map_err(|e| err(&e))?;
    // The layout first, then the data: a viewer that sees data before a layout may build its own.
    rec.flush_blocking().map_err(|e| err(&e))?;
    log_all(&rec, spec, output, spectra, summary, &spec.geometry, scale).map_err(|e| err(&e))?;
    rec.flush_blocking().map_err(|e| err(&e))?;
    drop(rec);
    Ok(())
}

pub(crate) type RecResult = std::result::Result<(), Box<dyn std::error::Error + Send + Sync>>;

fn f32x3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn log_all(
    rec: &RecordingStream,
    spec: &RunSpec,
    output: &RunOutput,
    spectra: &RunSpectra,
    summary: &RunSummary,
    geometry: &RigGeometry,
    scale: f64,
) -> RecResult {
    rec.log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static(
        "/scenario",
        &rerun::TextDocument::from_markdown(format!(
            "twin {VERSION}, commit `{GIT_COMMIT}`\n\n```toml\n{}\n```",
            spec.scenario_text
        )),
    )?;
    rec.log_static(
        "/summary",
        &rerun::TextDocument::from_markdown(summary_markdown(summary)),
    )?;
    log_rig_static(rec, spec, geometry)?;
    log_signals(rec, spec, output)?;
    log_rig_motion(rec, spec, output, scale)?;
    log_orbit(rec, output)?;
    log_spectra(rec, spectra)?;
    log_contacts(rec, output)?;
    log_time_frequency(rec, output)?;
    Ok(())
}

/// Longest segment of the time–frequency map [s].
pub const TF_SEGMENT_S: f64 = 0.4;
/// Most columns of the time–frequency map.
pub const TF_COLUMNS: usize = 400;
/// Dynamic range of the time–frequency map [dB].
pub const TF_DB_RANGE: f64 = 60.0;
/// Orders drawn over the map.
pub const TF_ORDERS: [f64; 6] = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0];

/// The time–frequency map of X (a Hann spectrogram: segments of up to `TF_SEGMENT_S`, at most
/// `TF_COLUMNS` of them) as an image in dB, with the order lines ½X, 1X … 5X from the disc speed
/// drawn over it, up to `SPECTRUM_MAX_HZ` or 6 × the top speed.
fn log_time_frequency(rec: &RecordingStream, output: &RunOutput) -> RecResult {
    use crate::analysis::spectrum::{waterfall, Window};
    let s = &output.signals;
    let dt = s.dt();
    let n = s.len();
    if dt <= 0.0 || n < 64 {
        return Ok(());
    }
    // A power of two, at most TF_SEGMENT_S long and at most half the record.
    let mut seg = 16usize;
    while 2 * seg <= n / 2 && (2 * seg) as f64 * dt <= TF_SEGMENT_S {
        seg *= 2;
    }
    let hop = ((n - seg) / TF_COLUMNS).max(1);
    let Ok(w) = waterfall(&s.x, dt, seg, seg - hop.min(seg - 1), Window::Hann) else {
        return Ok(());
    };
    let top_speed = s.phi_rate.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let f_max = (6.0 * top_speed / std::f64::consts::TAU)
        .clamp(10.0, SPECTRUM_MAX_HZ)
        .min(0.5 / dt);
    let bins = w.freq_hz.iter().take_while(|&&f| f <= f_max).count().max(2);
    let cols = w.time_s.len();
    let repeat = (300 / bins).max(1);
    let height = bins * repeat;
    let peak = w.amplitude.iter().fold(0.0f64, |m, &a| m.max(a));
    let mut pixels = vec![0u8; 3 * cols * height];
    for c in 0..cols {
        let Some(row) = w.row(c) else { continue };
        for (b, &a) in row.iter().take(bins).enumerate() {
            let db = if peak > 0.0 && a > 0.0 {
                20.0 * (a / peak).log10()
            } else {
                -TF_DB_RANGE
            };
            let color = crate::recording_analysis::colormap(1.0 + db / TF_DB_RANGE);
            for r in 0..repeat {
                let y = height - 1 - (b * repeat + r);
                pixels[3 * (y * cols + c)..3 * (y * cols + c) + 3].copy_from_slice(&color);
            }
        }
    }
    rec.log_static(
        "/tf/map/image",
        &rerun::Image::from_rgb24(pixels, [cols as u32, height as u32]),
    )?;
    // Pixel row of a frequency: bin k's centre.
    let df = w.freq_hz[1] - w.freq_hz[0];
    let y_of = |f: f64| height as f32 - ((f / df) as f32 + 0.5) * repeat as f32;
    let speed_at = |t: f64| {
        let k = ((t / dt).round() as usize).min(n - 1);
        s.phi_rate[k].abs() / std::f64::consts::TAU
    };
    for order in TF_ORDERS {
        let pts: Vec<[f32; 2]> = w
            .time_s
            .iter()
            .enumerate()
            .filter_map(|(c, &t)| {
                let f = order * speed_at(t - s.time[0]);
                (f <= w.freq_hz[bins - 1]).then(|| [c as f32 + 0.5, y_of(f)])
            })
            .collect();
        if pts.len() > 1 {
            let name = if order < 1.0 {
                "half_x".to_owned()
            } else {
                format!("{order:.0}x")
            };
            rec.log_static(
                format!("/tf/map/order_{name}"),
                &rerun::LineStrips2D::new([pts])
                    .with_colors([rerun::Color::from_unmultiplied_rgba(80, 220, 255, 120)])
                    .with_radii([rerun::Radius::new_ui_points(0.5)]),
            )?;
        }
    }
    // Frequency ticks every 50 Hz (or 10 Hz below 100 Hz), at the left edge.
    let step = if f_max > 100.0 { 50.0 } else { 10.0 };
    let ticks: Vec<f64> = (1..)
        .map(|k| k as f64 * step)
        .take_while(|&f| f <= w.freq_hz[bins - 1])
        .collect();
    rec.log_static(
        "/tf/map/ticks",
        &rerun::Points2D::new(ticks.iter().map(|&f| [0.06 * cols as f32, y_of(f)]))
            .with_labels(ticks.iter().map(|f| format!("{f:.0} Hz")))
            .with_radii([rerun::Radius::new_ui_points(2.0)])
            .with_colors([rgb(255, 255, 255)]),
    )?;
    rec.log_static(
        "/tf/axes",
        &rerun::TextDocument::from_markdown(format!(
            "# Time–frequency map of X

             - horizontal: time {t0:.3} s (left) to {t1:.3} s (right), segment centres, {cols} columns
             - vertical: frequency 0 (bottom) to {f1:.1} Hz (top), linear, {df:.3} Hz bins (Hann segments              of {seg} samples, {segs:.3} s)
             - colour: amplitude in dB re the map's maximum, −{db} dB (black) to 0 dB (pale yellow)
             - lines: the orders ½X, 1X … 5X of the disc speed
",
            t0 = w.time_s[0],
            t1 = w.time_s[cols - 1],
            f1 = w.freq_hz[bins - 1],
            segs = seg as f64 * dt,
            db = TF_DB_RANGE,
        )),
    )?;
    Ok(())
}

/// Longest contact-force arrow drawn [m]; arrows scale with the run's largest force.
pub const ARROW_LENGTH: f64 = 0.05;

fn log_contacts(rec: &RecordingStream, output: &RunOutput) -> RecResult {
    let s = &output.signals;
    for (name, rub, color) in [
        ("casing", &s.casing, rgb(230, 80, 40)),
        ("rub_screw", &s.rub_screw, rgb(240, 180, 30)),
    ] {
        if rub.normal_force.len() != s.len() {
            continue;
        }
        let base = format!("/contacts/{name}");
        let state: Vec<f64> = rub
            .normal_force
            .iter()
            .map(|f| if *f > 0.0 { 1.0 } else { 0.0 })
            .collect();
        let t = &s.time;
        log_series(
            rec,
            &format!("{base}/normal_force"),
            &format!("{name} F_N [N]"),
            color,
            t,
            &rub.normal_force,
        )?;
        log_series(
            rec,
            &format!("{base}/friction_force"),
            &format!("{name} |F_T| [N]"),
            rgb(120, 120, 120),
            t,
            &rub.friction_force,
        )?;
        log_series(
            rec,
            &format!("{base}/state"),
            &format!("{name} in contact [0/1]"),
            color,
            t,
            &state,
        )?;
        if rub.events.is_empty() {
            continue;
        }
        let norm = |f: &[f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        let f_max = rub
            .events
            .iter()
            .map(|e| norm(&e.force))
            .fold(0.0f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let k = ARROW_LENGTH / f_max;
        // At most one arrow per displayed frame: the first contact sample of each frame's span.
        let frame_span = frame_indices(output).get(1).copied().unwrap_or(1).max(1);
        let mut shown = Vec::new();
        let mut last_frame = usize::MAX;
        for e in &rub.events {
            let frame = e.sample / frame_span;
            if frame != last_frame {
                shown.push(*e);
                last_frame = frame;
            }
        }
        let times: Vec<f64> = shown.iter().map(|e| t[e.sample]).collect();
        let origins: Vec<[f32; 3]> = shown.iter().map(|e| f32x3(e.point)).collect();
        let vectors: Vec<[f32; 3]> = shown
            .iter()
            .map(|e| f32x3([k * e.force[0], k * e.force[1], k * e.force[2]]))
            .collect();
        rec.log_static(
            format!("{base}/arrow"),
            &rerun::Arrows3D::update_fields().with_colors([color]),
        )?;
        rec.send_columns(
            format!("{base}/arrow"),
            [time_column(times.iter().copied())],
            rerun::Arrows3D::update_fields()
                .with_vectors(vectors)
                .with_origins(origins.clone())
                .columns(std::iter::repeat_n(1, shown.len()))?,
        )?;
        rec.send_columns(
            format!("{base}/point"),
            [time_column(times.iter().copied())],
            rerun::Points3D::update_fields()
                .with_positions(origins)
                .columns(std::iter::repeat_n(1, shown.len()))?,
        )?;
    }
    Ok(())
}

fn summary_markdown(s: &RunSummary) -> String {
    let lines: Vec<String> = s
        .dominant_frequencies_hz
        .iter()
        .zip(&s.dominant_amplitudes_m)
        .map(|(f, a)| format!("| {f:.3} | {a:.4e} |"))
        .collect();
    let status = match &s.failure {
        None => "completed".to_owned(),
        Some(f) => format!("**stopped early**: {f}"),
    };
    format!(
        "# {scenario} ({model})\n\n{status}\n\n\
         | quantity | value |\n|---|---|\n\
         | simulated | {dur:.3} s |\n| time step | {dt:.3e} s |\n| steps | {steps} |\n\
         | wall time | {wall:.3} s |\n| real-time factor | {rtf:.1} |\n\
         | max orbit radius | {r:.4e} m at {rt:.3} s |\n\
         | lateral natural frequency | {fl:.3} Hz |\n| axial | {fa:.3} Hz |\n\
         | torsional (motor held / free) | {ftl:.3} / {ftf:.3} Hz |\n\
         | energy change | {de:.4e} J |\n\
         | bit on bottom / stuck | {ob:.1} % / {st:.1} % of the time |\n\
         | mean torque on bit (on bottom) | {tob:.4} N m |\n\
         | mean weight on bit (on bottom) | {wob:.4e} N |\n\n\
         Dominant lines of X over {w0:.2}–{w1:.2} s:\n\n| f [Hz] | amplitude [m] |\n|---|---|\n{lines}\n",
        scenario = s.scenario,
        model = match &s.solver {
            Some(solver) => format!("{}, {solver} solver", s.model),
            None => s.model.clone(),
        },
        dur = s.duration_s,
        dt = s.dt_s,
        steps = s.steps,
        wall = s.wall_s,
        rtf = s.real_time_factor,
        r = s.max_orbit_radius_m,
        rt = s.max_orbit_radius_at_s,
        fl = s.natural_frequencies_hz.lateral,
        fa = s.natural_frequencies_hz.axial,
        ftl = s.natural_frequencies_hz.torsional_locked,
        ftf = s.natural_frequencies_hz.torsional_free,
        de = s.energy_change_j,
        ob = 100.0 * s.drive.on_bottom_fraction,
        st = 100.0 * s.drive.stick_fraction,
        tob = s.drive.mean_torque_on_bit_nm,
        wob = s.drive.mean_weight_on_bit_n,
        w0 = s.spectrum_window_s[0],
        w1 = s.spectrum_window_s[1],
        lines = lines.join("\n"),
    )
}

fn log_rig_static(rec: &RecordingStream, spec: &RunSpec, g: &RigGeometry) -> RecResult {
    let d = &g.dims;
    let tank_centre = g.tank_centre_in_world();
    let water_blue = rgb(90, 150, 220);
    match d.tank_kind {
        TankKind::Rectangular => rec.log_static(
            "/rig/tank",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                [f32x3(tank_centre.to_array())],
                [[
                    0.5 * d.tank_width as f32,
                    0.5 * d.tank_breadth as f32,
                    0.5 * d.tank_height as f32,
                ]],
            )
            .with_colors([water_blue])
            .with_fill_mode(rerun::FillMode::MajorWireframe),
        )?,
        TankKind::Cylindrical => rec.log_static(
            "/rig/tank",
            &rerun::Cylinders3D::from_lengths_and_radii(
                [d.tank_height as f32],
                [d.tank_width as f32],
            )
            .with_centers([f32x3(tank_centre.to_array())])
            .with_colors([water_blue])
            .with_fill_mode(rerun::FillMode::MajorWireframe),
        )?,
    }
    let fluid = &spec.rig.params().fluid;
    if fluid.medium == crate::params::Medium::Water {
        // The liquid from the tank floor to the free surface, translucent.
        let depth = (fluid.level - d.tank_floor) as f32;
        let centre = [
            tank_centre.x as f32,
            tank_centre.y as f32,
            d.tank_floor as f32 + 0.5 * depth,
        ];
        let water = rerun::Color::from_unmultiplied_rgba(90, 150, 220, 50);
        match d.tank_kind {
            TankKind::Rectangular => rec.log_static(
                "/rig/water",
                &rerun::Boxes3D::from_centers_and_half_sizes(
                    [centre],
                    [[
                        0.5 * d.tank_width as f32,
                        0.5 * d.tank_breadth as f32,
                        0.5 * depth,
                    ]],
                )
                .with_colors([water])
                .with_fill_mode(rerun::FillMode::Solid),
            )?,
            TankKind::Cylindrical => rec.log_static(
                "/rig/water",
                &rerun::Cylinders3D::from_lengths_and_radii([depth], [d.tank_width as f32])
                    .with_centers([centre])
                    .with_colors([water])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
        }
    }
    let rock = g.rock_in_world();
    let h = g.rock.half_extents;
    rec.log_static(
        "/rig/rock",
        &rerun::Boxes3D::from_centers_and_half_sizes(
            [f32x3(rock.to_array())],
            [f32x3(h.to_array())],
        )
        .with_colors([rgb(140, 130, 120)])
        .with_fill_mode(rerun::FillMode::Solid),
    )?;
    rec.log_static(
        "/rig/casing",
        &rerun::Cylinders3D::from_lengths_and_radii(
            [d.casing_length as f32],
            [g.casing_bore_radius as f32],
        )
        .with_centers([[0.0, 0.0, d.disc_height as f32]])
        .with_colors([rgb(200, 200, 200)])
        .with_fill_mode(rerun::FillMode::MajorWireframe),
    )?;
    // The rub screw: its body along the radial direction behind the tip.
    let tip = g.rub_screw_tip_in_world();
    let dir = [d.rub_screw_angle.cos(), d.rub_screw_angle.sin()];
    let body_centre = [
        tip.x + dir[0] * (RUB_SCREW_TIP_RADIUS + 0.5 * RUB_SCREW_LENGTH),
        tip.y + dir[1] * (RUB_SCREW_TIP_RADIUS + 0.5 * RUB_SCREW_LENGTH),
        tip.z,
    ];
    rec.log_static(
        "/rig/rub_screw",
        &rerun::Capsules3D::from_lengths_and_radii(
            [RUB_SCREW_LENGTH as f32],
            [RUB_SCREW_TIP_RADIUS as f32],
        )
        .with_translations([f32x3([
            body_centre[0] - dir[0] * 0.5 * RUB_SCREW_LENGTH,
            body_centre[1] - dir[1] * 0.5 * RUB_SCREW_LENGTH,
            body_centre[2],
        ])])
        .with_rotation_axis_angles([rerun::RotationAxisAngle::new(
            [-(dir[1] as f32), dir[0] as f32, 0.0],
            rerun::Angle::from_radians(std::f32::consts::FRAC_PI_2),
        )])
        .with_colors([rgb(220, 170, 60)]),
    )?;
    rec.log_static(
        "/rig/supports",
        &rerun::Points3D::new([[0.0, 0.0, 0.0], [0.0, 0.0, d.shaft_length as f32]])
            .with_radii([0.006])
            .with_colors([rgb(60, 60, 60)])
            .with_labels(["bottom support", "motor coupling"]),
    )?;
    rec.log_static(
        "/rig/disc/body",
        &rerun::Cylinders3D::from_lengths_and_radii(
            [d.disc_thickness as f32],
            [d.disc_radius as f32],
        )
        .with_colors([rgb(120, 140, 170)])
        .with_fill_mode(rerun::FillMode::Solid),
    )?;
    let [ex, ey] = spec.rig.imbalance_offset;
    let marker = if ex.hypot(ey) > 0.0 {
        let r = d.disc_radius * 0.8 / ex.hypot(ey);
        [ex * r, ey * r, 0.5 * d.disc_thickness]
    } else {
        [0.8 * d.disc_radius, 0.0, 0.5 * d.disc_thickness]
    };
    rec.log_static(
        "/rig/disc/imbalance",
        &rerun::Points3D::new([f32x3(marker)])
            .with_radii([(0.1 * d.disc_radius) as f32])
            .with_colors([rgb(220, 50, 50)])
            .with_labels(["m_u"]),
    )?;
    Ok(())
}

/// Indices of the samples shown as 3-D frames.
fn frame_indices(output: &RunOutput) -> Vec<usize> {
    let s = &output.signals;
    let dt = s.dt();
    let every = if dt > 0.0 {
        ((1.0 / FRAME_RATE) / dt).round().max(1.0) as usize
    } else {
        1
    };
    let mut idx: Vec<usize> = (0..s.len()).step_by(every).collect();
    if let Some(&last) = idx.last() {
        if last + 1 != s.len() && !s.is_empty() {
            idx.push(s.len() - 1);
        }
    }
    idx
}

fn time_column(times: impl IntoIterator<Item = f64>) -> TimeColumn {
    TimeColumn::new_duration_secs(TIMELINE, times)
}

fn log_rig_motion(
    rec: &RecordingStream,
    spec: &RunSpec,
    output: &RunOutput,
    scale: f64,
) -> RecResult {
    let s = &output.signals;
    let idx = frame_indices(output);
    let p = spec.rig.params();
    let zd = p.disc.height;
    let screw_shape = spec.rig.rub_screw_shape;
    let times: Vec<f64> = idx.iter().map(|&i| s.time[i]).collect();
    // Axially, the magnification applies to the motion about the start (the static sag is drawn
    // at true scale): a ×1000 view must not move the disc by a thousand times its sag.
    let z0 = s.z.first().copied().unwrap_or(0.0);
    let z_drawn = |i: usize| z0 + scale * (s.z[i] - z0);
    let translations: Vec<[f32; 3]> = idx
        .iter()
        .map(|&i| f32x3([scale * s.x[i], scale * s.y[i], zd + z_drawn(i)]))
        .collect();
    let quaternions: Vec<rerun::Quaternion> = idx
        .iter()
        .map(|&i| {
            let half = 0.5 * s.phi[i];
            rerun::Quaternion::from_xyzw([0.0, 0.0, half.sin() as f32, half.cos() as f32])
        })
        .collect();
    rec.send_columns(
        "/rig/disc",
        [time_column(times.iter().copied())],
        rerun::Transform3D::update_fields()
            .with_many_translation(translations)
            .with_many_quaternion(quaternions)
            .columns_of_unit_batches()?,
    )?;
    // The segmented shaft draws its nodes (deflections magnified like the disc's); the lumped
    // one its static shape through the rub screw's station and the disc.
    let strips: Vec<Vec<[f32; 3]>> = idx
        .iter()
        .map(|&i| match s.shaft_nodes.get(i) {
            Some(nodes) => nodes
                .iter()
                .map(|n| {
                    // Node heights follow the axial motion like the disc's.
                    let rest = n[2] - (s.z[i] - z0);
                    f32x3([scale * n[0], scale * n[1], rest + z_drawn(i) - z0])
                })
                .collect(),
            None => {
                let (x, y, z) = (scale * s.x[i], scale * s.y[i], z_drawn(i));
                vec![
                    [0.0, 0.0, z as f32],
                    f32x3([screw_shape * x, screw_shape * y, p.rub_screw.height + z]),
                    f32x3([x, y, zd + z]),
                    [0.0, 0.0, p.shaft.length as f32],
                ]
            }
        })
        .collect();
    rec.log_static(
        "/rig/shaft",
        &rerun::LineStrips3D::update_fields()
            .with_radii([(0.5 * p.shaft.diameter) as f32])
            .with_colors([rgb(80, 80, 90)]),
    )?;
    rec.send_columns(
        "/rig/shaft",
        [time_column(times.iter().copied())],
        rerun::LineStrips3D::update_fields()
            .with_strips(strips)
            .columns(std::iter::repeat_n(1, idx.len()))?,
    )?;
    log_water_surface(rec, spec, output, &idx, &times, scale)?;
    Ok(())
}

/// The sloshing free surface (cylindrical tank): rings at a third, two thirds and the whole tank
/// radius and four diameters, lifted by the elevation η (`fluid::SurfaceShape`) drawn with the
/// deflections' magnification.
fn log_water_surface(
    rec: &RecordingStream,
    spec: &RunSpec,
    output: &RunOutput,
    idx: &[usize],
    times: &[f64],
    scale: f64,
) -> RecResult {
    let s = &output.signals;
    let p = spec.rig.params();
    if s.slosh.is_empty() || p.tank.shape != crate::params::TankShape::Cylindrical {
        return Ok(());
    }
    let (w, h, level) = (p.tank.width, crate::fluid::depth(p), p.fluid.level);
    let modes = s.slosh.len() / 2;
    let shape = crate::fluid::SurfaceShape::new(w, h, modes);
    let tau = std::f64::consts::TAU;
    let mut lines: Vec<Vec<(f64, f64)>> = [1.0 / 3.0, 2.0 / 3.0, 1.0]
        .iter()
        .map(|&f| (0..=48).map(|j| (f * w, tau * j as f64 / 48.0)).collect())
        .collect();
    for k in 0..4 {
        let t = tau * k as f64 / 8.0;
        lines.push(
            (0..=24)
                .map(|j| {
                    let u = -1.0 + 2.0 * j as f64 / 24.0;
                    (u.abs() * w, if u < 0.0 { t + 0.5 * tau } else { t })
                })
                .collect(),
        );
    }
    let strips: Vec<Vec<Vec<[f32; 3]>>> = idx
        .iter()
        .map(|&i| {
            let q: Vec<[f64; 2]> = (0..modes)
                .map(|n| [s.slosh[2 * n][i], s.slosh[2 * n + 1][i]])
                .collect();
            lines
                .iter()
                .map(|line| {
                    line.iter()
                        .map(|&(r, t)| {
                            let eta = shape.elevation(&q, r, t);
                            f32x3([r * t.cos(), r * t.sin(), level + scale * eta])
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let per_frame = lines.len();
    rec.log_static(
        "/rig/water/surface",
        &rerun::LineStrips3D::update_fields()
            .with_radii([0.003f32])
            .with_colors([rgb(170, 220, 255)]),
    )?;
    rec.send_columns(
        "/rig/water/surface",
        [time_column(times.iter().copied())],
        rerun::LineStrips3D::update_fields()
            .with_strips(strips.into_iter().flatten())
            .columns(std::iter::repeat_n(per_frame, idx.len()))?,
    )?;
    Ok(())
}

fn log_orbit(rec: &RecordingStream, output: &RunOutput) -> RecResult {
    let s = &output.signals;
    if s.is_empty() {
        return Ok(());
    }
    let idx = frame_indices(output);
    let dt = s.dt().max(f64::MIN_POSITIVE);
    // The trail is drawn from at most ~400 points per frame.
    let trail_samples = ((TRAIL_S / dt).round() as usize).max(1);
    let stride = (trail_samples / 400).max(1);
    let z0 = s.z[0];
    // Drawn in millimetres (the view says so): a 3-D view frames a metre-scale scene better than
    // a micrometre one. The signals stay in metres.
    let mm = 1.0e3;
    let point = |i: usize| f32x3([mm * s.x[i], mm * s.y[i], mm * (s.z[i] - z0)]);
    let times: Vec<f64> = idx.iter().map(|&i| s.time[i]).collect();
    let trails: Vec<Vec<[f32; 3]>> = idx
        .iter()
        .map(|&i| {
            let first = i.saturating_sub(trail_samples);
            let mut strip: Vec<[f32; 3]> = (first..=i).step_by(stride).map(point).collect();
            if (i - first) % stride != 0 {
                strip.push(point(i));
            }
            strip
        })
        .collect();
    rec.log_static(
        "/orbit/disc",
        &rerun::LineStrips3D::update_fields()
            .with_colors([rgb(40, 120, 220)])
            .with_radii([rerun::Radius::new_ui_points(1.5)]),
    )?;
    rec.send_columns(
        "/orbit/disc",
        [time_column(times.iter().copied())],
        rerun::LineStrips3D::update_fields()
            .with_strips(trails)
            .columns(std::iter::repeat_n(1, idx.len()))?,
    )?;
    rec.log_static(
        "/orbit/disc/now",
        &rerun::Points3D::update_fields()
            .with_colors([rgb(220, 50, 50)])
            .with_radii([rerun::Radius::new_ui_points(5.0)]),
    )?;
    rec.send_columns(
        "/orbit/disc/now",
        [time_column(times.iter().copied())],
        rerun::Points3D::update_fields()
            .with_positions(idx.iter().map(|&i| point(i)))
            .columns(std::iter::repeat_n(1, idx.len()))?,
    )?;
    log_orbit_origin(rec, "rest")
}

/// The orbit view's origin (the rest position or the probes' zero), for scale.
pub(crate) fn log_orbit_origin(rec: &RecordingStream, label: &str) -> RecResult {
    rec.log_static(
        "/orbit/axis",
        &rerun::Points3D::new([[0.0f32, 0.0, 0.0]])
            .with_radii([rerun::Radius::new_ui_points(3.0)])
            .with_colors([rgb(60, 60, 60)])
            .with_labels([label]),
    )?;
    Ok(())
}

pub(crate) fn log_series(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    color: rerun::Color,
    times: &[f64],
    values: &[f64],
) -> RecResult {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([color]),
    )?;
    rec.send_columns(
        path,
        [time_column(times.iter().copied())],
        rerun::Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
    )?;
    Ok(())
}

fn log_signals(rec: &RecordingStream, spec: &RunSpec, output: &RunOutput) -> RecResult {
    let s = &output.signals;
    let t = &s.time;
    log_series(rec, "/signals/disc/x", "X [m]", rgb(220, 60, 60), t, &s.x)?;
    log_series(rec, "/signals/disc/y", "Y [m]", rgb(60, 120, 220), t, &s.y)?;
    log_series(rec, "/signals/disc/z", "Z [m]", rgb(60, 170, 80), t, &s.z)?;
    log_series(
        rec,
        "/signals/disc/spin_speed",
        "disc φ̇ [rad/s]",
        rgb(220, 120, 40),
        t,
        &s.phi_rate,
    )?;
    log_series(
        rec,
        "/signals/motor/speed",
        "motor θ̇ [rad/s]",
        rgb(90, 90, 90),
        t,
        &s.theta_rate,
    )?;
    log_series(
        rec,
        "/signals/disc/psi",
        "ψ [rad]",
        rgb(150, 70, 200),
        t,
        &s.psi(),
    )?;
    log_series(
        rec,
        "/signals/disc/orbit_radius",
        "√(X²+Y²) [m]",
        rgb(40, 40, 160),
        t,
        &s.orbit_radius(),
    )?;
    log_series(
        rec,
        "/signals/energy",
        "energy [J]",
        rgb(120, 120, 40),
        t,
        &s.energy,
    )?;
    let d = &s.drive;
    for (path, name, color, values) in [
        (
            "/signals/drive/motor_torque",
            "T_M [N m]",
            rgb(90, 90, 90),
            &d.motor_torque,
        ),
        (
            "/signals/drive/torque_on_bit",
            "TOB [N m]",
            rgb(200, 40, 40),
            &d.torque_on_bit,
        ),
        (
            "/signals/drive/rub_torque",
            "T_Rb [N m]",
            rgb(230, 150, 30),
            &d.rub_torque,
        ),
        (
            "/signals/drive/weight_on_bit",
            "W [N]",
            rgb(120, 70, 30),
            &d.weight_on_bit,
        ),
        (
            "/signals/drive/axial_load",
            "P(t) [N]",
            rgb(60, 140, 140),
            &d.axial_load,
        ),
    ] {
        log_series(rec, path, name, color, t, values)?;
    }
    let added = vec![spec.rig.lateral_added_mass; t.len()];
    log_series(
        rec,
        "/fluid/added_mass",
        "m_a [kg]",
        rgb(90, 150, 220),
        t,
        &added,
    )?;
    for (i, channel) in s.slosh.iter().enumerate() {
        let (mode, axis) = (i / 2 + 1, if i % 2 == 0 { "x" } else { "y" });
        log_series(
            rec,
            &format!("/fluid/modes/{mode}/{axis}"),
            &format!("q_{mode},{axis} [m]"),
            rgb(40 + (40 * mode as u8).min(200), 120, 220),
            t,
            channel,
        )?;
    }
    let stuck: Vec<f64> = d.stuck.iter().map(|&b| f64::from(u8::from(b))).collect();
    log_series(
        rec,
        "/signals/drive/stuck",
        "bit stuck (1)",
        rgb(200, 40, 40),
        t,
        &stuck,
    )?;
    log_series(
        rec,
        "/signals/drive/tachometer",
        "once-per-rev (1)",
        rgb(40, 40, 40),
        t,
        &s.keyphasor(),
    )?;
    Ok(())
}

fn log_spectra(rec: &RecordingStream, spectra: &RunSpectra) -> RecResult {
    for (path, spectrum, color) in [
        ("/spectra/x", &spectra.x, rgb(220, 60, 60)),
        ("/spectra/y", &spectra.y, rgb(60, 120, 220)),
    ] {
        let n = spectrum.freq_hz.partition_point(|&f| f <= SPECTRUM_MAX_HZ);
        let freqs: Vec<f64> = spectrum.freq_hz[..n].to_vec();
        let amps: Vec<f64> = spectrum.amplitude[..n].to_vec();
        rec.log_static(
            path,
            &rerun::BarChart::new(amps.as_slice())
                .with_abscissa(freqs.as_slice())
                .with_color(color),
        )?;
    }
    Ok(())
}
