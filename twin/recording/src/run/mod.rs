//! The Rerun recording of a run (.rrd), with its default layout (blueprint). The entity paths,
//! their archetypes and units are listed in `docs/recording-schema.md`.

mod contacts;
mod frames;
mod rig;
mod series;
mod time_frequency;

pub use contacts::ARROW_LENGTH;
pub use time_frequency::{TF_COLUMNS, TF_DB_RANGE, TF_ORDERS, TF_SEGMENT_S};

use crate::common::RecResult;
use crate::rrd_file::{Footer, Live, RecordingName, RrdStream};
use crate::writer::{fnv1a, PendingFile, RecordingError, GIT_COMMIT, VERSION};
use geometry::RigGeometry;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TimeSeriesView, Vertical,
};
use std::path::Path;
use twin::model::RunSpec;
use twin::signals::Signals;
use twin::sim::RunOutput;
use twin::summary::{RunStats, RunSummary};

/// Frames per simulated second of the 3-D views.
pub const FRAME_RATE: f64 = 250.0;

/// Length of the orbit trail \[s\].
pub const TRAIL_S: f64 = 0.2;

/// Highest frequency kept for the recorded spectra and time–frequency map \[Hz\]; what they show
/// is `time_frequency::shown_top` of the run, below it.
pub const SPECTRUM_MAX_HZ: f64 = 2000.0;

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

/// The default layout.
fn blueprint(scale: f64) -> Blueprint {
    let rig_name = if scale > 1.0 {
        format!("Rig (gaps and deflections drawn ×{scale})")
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
                TimeSeriesView::new("Segmented shaft at the rub screw, midspan, the bit [m]")
                    .with_contents(["/signals/shaft/**"])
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
                TimeSeriesView::new("Orbit radius [m]")
                    .with_contents(["/signals/disc/orbit_radius"])
                    .into(),
                TimeSeriesView::new(
                    "Energy balance [J]: energy, drive work, dissipated since the start",
                )
                .with_contents([
                    "/signals/energy",
                    "/signals/work/drive",
                    "/signals/work/dissipated",
                ])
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

/// A run's recording written as the run goes: the layout, the scenario and the rig first, then
/// each chunk of samples as it comes ([`RunRecorder::record`]), the spectra, the time–frequency
/// map and the summary at the end ([`RunRecorder::finish`]). Its memory does not grow with the
/// run: the 3-D frames' trail, the map's segment and its columns are bounded.
pub struct RunRecorder {
    stream: RrdStream,
    spec: RunSpec,
    /// The magnification of the gaps and the deflections in the rig view.
    scale: f64,
    frames: frames::Frames,
    series: series::Series,
    contacts: contacts::Contacts,
    map: time_frequency::MapBuilder,
}

impl RunRecorder {
    /// Starts the recording of `spec`'s run at this process's temporary for `path` (and on a live
    /// viewer): the layout, the scenario text and the rig at rest.
    pub fn create(path: &Path, spec: &RunSpec, live: &Live) -> Result<Self, RecordingError> {
        let scale = gap_scale(spec.geometry());
        let model = spec.sim().model().name();
        let id = format!(
            "{:016x}",
            fnv1a(format!("{model}\n{}", spec.scenario_text()).as_bytes())
        );
        let name = RecordingName {
            name: format!("{} ({model})", spec.name()),
            id: Some(id),
        };
        // A run may go on for hours: no footer, whose index would grow with it.
        let stream = RrdStream::create(path, name, blueprint(scale), live, Footer::Omit)?;
        let rec = stream.rec();
        let at = |source| RecordingError::from_write(path, source);
        (|| -> RecResult {
            rec.log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
            rec.log_static(
                "/scenario",
                &rerun::TextDocument::from_markdown(format!(
                    "twin {VERSION}, commit `{GIT_COMMIT}`\n\n```toml\n{}\n```",
                    spec.scenario_text()
                )),
            )?;
            rig::log_rig_static(rec, spec, spec.geometry(), scale)?;
            Ok(())
        })()
        .map_err(at)?;
        let sample_dt = spec.sim().sample_dt();
        let recorder = RunRecorder {
            frames: frames::Frames::new(spec, sample_dt, scale),
            series: series::Series::default(),
            contacts: contacts::Contacts::new(spec, sample_dt, scale),
            map: time_frequency::MapBuilder::new(sample_dt, spec.sim().samples() + 1),
            spec: spec.clone(),
            scale,
            stream,
        };
        recorder.stream.flush()?;
        Ok(recorder)
    }

    /// The magnification of gaps and deflections in the rig view.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The live viewer's address, when the recording also goes to one.
    pub fn live(&self) -> Option<&str> {
        self.stream.live()
    }

    /// Whether the live viewer was let go (it stopped answering, or lagged too far behind); the
    /// file goes on.
    pub fn live_dropped(&self) -> bool {
        self.stream.live_dropped()
    }

    /// Records the run's next samples and hands them on to the file (and the live viewer).
    pub fn record(&mut self, chunk: &Signals) -> Result<(), RecordingError> {
        // The previous chunk written first (it had the run's time to get there): at most one in
        // flight whatever the writer's pace.
        self.stream.wait_written()?;
        let path = self.stream_path();
        let rec = self.stream.rec();
        (|| -> RecResult {
            self.series.log(rec, &self.spec, chunk)?;
            self.contacts.log(rec, chunk)?;
            self.frames.log(rec, chunk)?;
            self.map.push(chunk)?;
            Ok(())
        })()
        .map_err(|source| RecordingError::from_write(&path, source))?;
        self.stream.flush_async()
    }

    fn stream_path(&self) -> std::path::PathBuf {
        self.stream.target_path().to_owned()
    }

    /// Ends the recording: the last frame, the spectra of the run's end (when it has them), the
    /// time–frequency map and the summary; the file complete at its temporary, to be put in
    /// place (`PendingFile::commit`, or with the summary by `writer::commit_together`).
    pub fn finish(
        mut self,
        stats: &RunStats,
        summary: &RunSummary,
    ) -> Result<PendingFile, RecordingError> {
        let path = self.stream_path();
        let rec = self.stream.rec();
        (|| -> RecResult {
            self.frames.log_last(rec)?;
            let spectra = stats.spectra().ok();
            let top = time_frequency::shown_top(
                stats.max_bit_speed(),
                spectra.as_ref(),
                self.map.sample_dt(),
            );
            if let Some(spectra) = &spectra {
                time_frequency::log_spectra(rec, spectra, top)?;
            }
            self.map.log(rec, top)?;
            rec.log_static(
                "/summary",
                &rerun::TextDocument::from_markdown(summary_markdown(summary)),
            )?;
            Ok(())
        })()
        .map_err(|source| RecordingError::from_write(&path, source))?;
        self.stream.finish()
    }
}

/// Writes the recording of a run held whole to `path` atomically (through this process's
/// temporary, renamed once complete).
pub fn write_recording(
    path: &Path,
    spec: &RunSpec,
    output: &RunOutput,
    summary: &RunSummary,
) -> Result<(), RecordingError> {
    let mut recorder = RunRecorder::create(path, spec, &Live::None)?;
    recorder.record(&output.signals)?;
    recorder
        .finish(&RunStats::of(&output.signals), summary)?
        .commit()
}

/// The magnification of the rig view: the smaller of the casing's clearance and the rub screw's
/// gap drawn at about 2 cm (`deflection_scale`), gaps and deflections alike, so that a contact
/// drawn is a contact made.
pub fn gap_scale(g: &RigGeometry) -> f64 {
    let gap = [g.dims.casing_clearance, g.dims.rub_screw_clearance]
        .into_iter()
        .filter(|c| *c > 0.0)
        .fold(f64::INFINITY, f64::min);
    if gap.is_finite() {
        deflection_scale(gap)
    } else {
        1.0
    }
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
         Dominant lines of X {window}:\n\n| f [Hz] | amplitude [m] |\n|---|---|\n{lines}\n",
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
        window = match s.spectrum_window_s {
            Some([w0, w1]) => format!("over {w0:.2}–{w1:.2} s"),
            None => "(none: the run is too short for a spectrum)".to_owned(),
        },
        lines = lines.join("\n"),
    )
}
