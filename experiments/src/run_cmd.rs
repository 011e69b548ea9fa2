//! `rig run`: a scenario's run streamed as it goes to its recording (and a live viewer), a CSV
//! of the probe signals and the summary's running figures; an interrupt (SIGINT, SIGTERM) stops
//! it at the next step with every file whole.

use crate::report::print_summary;
use crate::{input, load, output_path, Failure};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use twin::segmented::SegmentedSolver;
use twin::signals::Signals;
use twin::sim::{RunOutput, SampleSink};
use twin::summary::RunStats;
use twin::{ModelKind, RunSpec};
use twin_recording::{
    commit_together, partial_path, write_pending, Live, PendingFile, RecordingError, RunRecorder,
};

/// Simulated time per chunk of samples handed to the recording \[s\].
pub const CHUNK_S: f64 = 0.2;

/// The default address of a Rerun viewer's gRPC proxy.
pub const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";

/// What `rig run` was asked.
pub struct RunArgs<'a> {
    pub scenario: Option<&'a Path>,
    pub out: Option<PathBuf>,
    pub model: Option<ModelKind>,
    pub solver: Option<SegmentedSolver>,
    pub quiet: bool,
    pub csv: Option<PathBuf>,
    /// `--connect [URL]`: the viewer's address.
    pub connect: Option<String>,
    /// `--spawn`: start a viewer first.
    pub spawn: bool,
}

/// SIGINT and SIGTERM, noted by flags the run loop reads at each step.
#[derive(Clone)]
pub(crate) struct Interrupts {
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

impl Interrupts {
    pub(crate) fn install() -> Result<Self> {
        let (int, term) = (
            Arc::new(AtomicBool::new(false)),
            Arc::new(AtomicBool::new(false)),
        );
        signal_hook::flag::register(signal_hook::consts::SIGINT, int.clone())
            .context("cannot watch for SIGINT")?;
        signal_hook::flag::register(signal_hook::consts::SIGTERM, term.clone())
            .context("cannot watch for SIGTERM")?;
        Ok(Interrupts { int, term })
    }

    pub(crate) fn requested(&self) -> bool {
        self.int.load(Ordering::Relaxed) || self.term.load(Ordering::Relaxed)
    }

    /// The signal's name and the exit code it asks for (128 + its number).
    pub(crate) fn which(&self) -> Option<(&'static str, u8)> {
        if self.int.load(Ordering::Relaxed) {
            Some(("SIGINT", 130))
        } else if self.term.load(Ordering::Relaxed) {
            Some(("SIGTERM", 143))
        } else {
            None
        }
    }
}

/// The probe-style CSV written as the run goes: `time,x,y,z,speed_rad_s,motor_speed_rad_s,
/// casing_contact,rub_screw_contact,keyphasor` (s, m, rad/s; contacts 0/1; the keyphasor of a mark
/// on the disc at φ = 0, `twin_signal::keyphasor::notch_signal`) — the columns `rig analyze` and
/// `rig live` read.
struct CsvSignals {
    file: std::io::BufWriter<std::fs::File>,
    pending: PendingFile,
    line: String,
}

impl CsvSignals {
    const HEADER: &'static str =
        "time,x,y,z,speed_rad_s,motor_speed_rad_s,casing_contact,rub_screw_contact,keyphasor\n";

    fn create(path: &Path) -> Result<Self, RecordingError> {
        let pending = PendingFile::new(path);
        let file = std::fs::File::create(partial_path(path))
            .map_err(|e| RecordingError::from_write(path, e.into()))?;
        let mut csv = CsvSignals {
            file: std::io::BufWriter::with_capacity(1 << 20, file),
            pending,
            line: String::with_capacity(256),
        };
        csv.write(Self::HEADER.as_bytes())?;
        Ok(csv)
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), RecordingError> {
        self.file
            .write_all(bytes)
            .map_err(|e| RecordingError::from_write(self.pending.path(), e.into()))
    }

    fn rows(&mut self, s: &Signals) -> Result<(), RecordingError> {
        use std::fmt::Write as _;
        let contact = |v: Option<&f64>| u8::from(v.is_some_and(|f| *f > 0.0));
        let mut text = std::mem::take(&mut self.line);
        for k in 0..s.len() {
            text.clear();
            // `{:e}` prints the shortest text that reads back as the same f64.
            let _ = writeln!(
                text,
                "{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e}",
                s.time[k],
                s.x[k],
                s.y[k],
                s.z[k],
                s.phi_rate[k],
                s.theta_rate[k],
                contact(s.casing.normal_force.get(k)),
                contact(s.rub_screw.normal_force.get(k)),
                twin_signal::keyphasor::notch_signal(s.phi[k]),
            );
            self.write(text.as_bytes())?;
        }
        self.line = text;
        Ok(())
    }

    fn finish(mut self) -> Result<PendingFile, RecordingError> {
        let path = self.pending.path().to_owned();
        self.file
            .flush()
            .and_then(|()| self.file.get_ref().sync_all())
            .map_err(|e| RecordingError::from_write(&path, e.into()))?;
        Ok(self.pending)
    }
}

/// Where the run's samples go: the running figures, the recording, the CSV.
struct RunSink<'a> {
    stats: RunStats,
    recorder: RunRecorder,
    csv: Option<CsvSignals>,
    /// The first write that failed; the run stops at it.
    error: Option<RecordingError>,
    interrupts: &'a Interrupts,
    bar: &'a ProgressBar,
    duration: f64,
    /// Whether the live viewer's loss was already said.
    live_lost_said: bool,
    /// The disc's orbit over the last window, for the summary's steady state.
    steady: Option<twin_signal::online::OnlineAnalyzer>,
}

/// The steady state's window: at most this long \[s\], and at most half the run.
const STEADY_WINDOW_S: f64 = 1.0;

/// The analyzer of the run's last window (`None` for a run too short for 16 samples of it).
fn steady_analyzer(duration: f64, sample_dt: f64) -> Option<twin_signal::online::OnlineAnalyzer> {
    let window = STEADY_WINDOW_S.min(0.5 * duration);
    twin_signal::online::OnlineAnalyzer::new(
        sample_dt,
        twin_signal::online::OnlineConfig {
            window_s: window,
            hop_s: window,
            ..twin_signal::online::OnlineConfig::default()
        },
    )
}

/// The steady state of the last window (`None` when it never filled).
fn steady_state(
    analyzer: &mut twin_signal::online::OnlineAnalyzer,
) -> Option<twin::summary::SteadyState> {
    let ind = analyzer.indicators_now()?;
    let spectrum = analyzer.full_spectrum(f64::INFINITY)?;
    let (forward_lines, backward_lines) = spectrum.lines(3);
    let window = analyzer.window_samples() as f64 * analyzer.dt();
    Some(twin::summary::SteadyState {
        window_s: [ind.t - window, ind.t],
        speed_rad_s: ind.speed_rad_s,
        one_x_m: ind.one_x_m,
        one_x_phase_rad: ind.one_x_phase_rad,
        backward_one_x_m: ind.backward_1x_m,
        whirl: if ind.one_x_m >= ind.backward_1x_m {
            "forward"
        } else {
            "backward"
        },
        forward_lines,
        backward_lines,
    })
}

impl SampleSink for RunSink<'_> {
    fn samples(&mut self, chunk: &Signals) -> ControlFlow<()> {
        self.stats.absorb(chunk);
        if let Some(a) = self.steady.as_mut() {
            for k in 0..chunk.len() {
                let _ = a.push(
                    chunk.time[k],
                    chunk.x[k],
                    chunk.y[k],
                    chunk.phi_rate[k],
                    (0.0, 0.0),
                );
            }
        }
        let written = self
            .recorder
            .record(chunk)
            .and_then(|()| self.csv.as_mut().map_or(Ok(()), |csv| csv.rows(chunk)));
        if self.recorder.live_dropped() && !self.live_lost_said {
            self.live_lost_said = true;
            let t = chunk.time.last().copied().unwrap_or(0.0);
            self.bar.suspend(|| {
                eprintln!(
                    "warning: the viewer at {} stopped answering at t = {t:.3} s; the run goes \
                     on to its files",
                    self.recorder.live().unwrap_or("?")
                );
            });
        }
        match written {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }

    fn stop_requested(&mut self) -> bool {
        self.interrupts.requested()
    }

    fn progress(&mut self, t: f64) {
        self.bar.set_position((1000.0 * t / self.duration) as u64);
        self.bar
            .set_message(format!("t = {t:.2} s of {} s", self.duration));
    }
}

/// Refuses an output path that cannot be written, before the run, leaving nothing behind: an
/// existing folder, a missing folder, no permission.
pub fn check_output(flag: &str, path: &Path) -> Result<()> {
    if path.is_dir() {
        anyhow::bail!(
            "{flag} {}: is a directory (allowed: a file path; a file of that name is replaced)",
            path.display()
        );
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        anyhow::bail!(
            "{flag} {}: the directory {} does not exist (allowed: a path in an existing directory)",
            path.display(),
            folder.display()
        );
    }
    let probe = partial_path(path);
    match std::fs::write(&probe, b"") {
        Ok(()) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => anyhow::bail!(
            "{flag} {}: cannot be written ({e}; allowed: a path in a directory this user can write)",
            path.display()
        ),
    }
}

/// The viewer to stream to: `--connect [URL]`, or `--spawn` (a viewer started first).
pub fn viewer(connect: Option<&str>, spawn: bool) -> Result<Live, Failure> {
    if spawn {
        spawn_viewer().map_err(input)?;
    }
    let url = match (connect, spawn) {
        (Some(url), _) => {
            if !url.starts_with("rerun+http://") && !url.starts_with("rerun+https://") {
                return Err(input(anyhow::anyhow!(
                    "--connect {url}: not a viewer address (allowed: rerun+http://HOST:PORT/proxy, \
                     default {DEFAULT_VIEWER})"
                )));
            }
            url.to_owned()
        }
        (None, true) => DEFAULT_VIEWER.to_owned(),
        (None, false) => return Ok(Live::None),
    };
    // A viewer that is not there is said before the run; one started by --spawn is given the
    // time to open its port.
    let within = std::time::Duration::from_secs(if spawn { 15 } else { 1 });
    let flag = if connect.is_some() {
        "--connect"
    } else {
        "--spawn"
    };
    twin_recording::viewer_listening(&url, within)
        .map_err(|why| input(anyhow::anyhow!("{flag} {url}: {why}")))?;
    Ok(Live::Connect(url))
}

/// Starts `rerun` (the viewer of `pip install rerun-sdk==0.36.3`) in the background.
fn spawn_viewer() -> Result<()> {
    let spawned = std::process::Command::new("rerun")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    match spawned {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => anyhow::bail!(
            "--spawn: no `rerun` on the PATH (install the viewer with `pip install \
             rerun-sdk==0.36.3`, or start one yourself and use --connect)"
        ),
        Err(e) => anyhow::bail!("--spawn: cannot start `rerun`: {e}"),
    }
}

/// Runs a scenario: everything streamed as it goes, the files put in place together at the end.
pub fn run(args: RunArgs) -> Result<(), Failure> {
    let mut scenario = load(args.scenario).map_err(input)?;
    if let Some(solver) = args.solver {
        scenario.simulation.segmented_solver = solver;
    }
    let spec = RunSpec::new(&scenario, args.model).map_err(input)?;
    for warning in crate::check_cmd::plausible_mistakes(&spec) {
        eprintln!("warning: {warning}");
    }
    let out = output_path(args.out.clone(), &format!("{}.rrd", spec.name()))?;
    let json = out.with_extension("json");
    check_output("--out", &out).map_err(input)?;
    check_output("--out", &json).map_err(input)?;
    if let Some(csv) = &args.csv {
        if csv.extension().and_then(|e| e.to_str()) != Some("csv") {
            return Err(input(anyhow::anyhow!(
                "--csv {}: the signals' file name must end in .csv",
                csv.display()
            )));
        }
        check_output("--csv", csv).map_err(input)?;
    }
    let live = viewer(args.connect.as_deref(), args.spawn)?;
    let interrupts = Interrupts::install().map_err(Failure::Run)?;

    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {msg} ({elapsed}, eta {eta})")
                .map_err(|e| Failure::Run(e.into()))?
                .progress_chars("=> "),
        );
        bar.set_prefix(format!("{} / {}", spec.name(), spec.sim().model().name()));
        bar
    };
    let run_error = |e: RecordingError| Failure::Run(e.into());
    let recorder = RunRecorder::create(&out, &spec, &live).map_err(run_error)?;
    let csv = args
        .csv
        .as_deref()
        .map(CsvSignals::create)
        .transpose()
        .map_err(run_error)?;
    let sample_dt = spec.sim().sample_dt();
    let mut sink = RunSink {
        stats: RunStats::new(sample_dt),
        recorder,
        csv,
        error: None,
        interrupts: &interrupts,
        bar: &bar,
        duration: spec.sim().duration(),
        live_lost_said: false,
        steady: steady_analyzer(spec.sim().duration(), sample_dt),
    };
    let chunk = ((CHUNK_S / sample_dt).round() as usize).max(1);
    let started = std::time::Instant::now();
    let output = match twin::Simulator::from_spec(spec.clone())
        .and_then(|sim| sim.run_streaming(chunk, &mut sink))
    {
        Ok(output) => output,
        // A dynamics that cannot go on: the samples so far are kept, with the reason.
        Err(e) => RunOutput {
            signals: Signals::default(),
            t_end: sink.stats.last_time(),
            stopped: false,
            model: spec.sim().model(),
            steps: 0,
            rejected_steps: 0,
            wall_s: started.elapsed().as_secs_f64(),
            failure: Some(e),
        },
    };
    bar.finish_and_clear();
    let RunSink {
        stats,
        recorder,
        csv,
        error,
        steady,
        ..
    } = sink;
    if let Some(e) = error {
        // The temporaries go with `recorder` and `csv`.
        return Err(run_error(e));
    }
    let mut summary = stats.summary(&spec, &output);
    summary.steady_state = steady.and_then(|mut a| steady_state(&mut a));
    let interrupted = interrupts.which().filter(|_| output.stopped);
    if let Some((signal, _)) = interrupted {
        summary.failure = Some(format!(
            "interrupted by {signal} at t = {:.6} s",
            stats.last_time()
        ));
    }
    let mut files = vec![recorder.finish(&stats, &summary).map_err(run_error)?];
    let text = serde_json::to_string_pretty(&summary)
        .context("serialising the summary")
        .map_err(Failure::Run)?;
    files.push(write_pending(&json, (text + "\n").as_bytes()).map_err(run_error)?);
    if let Some(csv) = csv {
        files.push(csv.finish().map_err(run_error)?);
    }
    commit_together(files).map_err(run_error)?;
    if !args.quiet {
        print_summary(&summary, &out, &json);
    }
    if let Some((signal, code)) = interrupted {
        return Err(Failure::Interrupted(
            anyhow::anyhow!(
                "interrupted by {signal} at t = {:.6} s; the recording {} holds the run up to there",
                stats.last_time(),
                out.display()
            ),
            code,
        ));
    }
    match output.failure {
        None => Ok(()),
        Some(e) => Err(Failure::Run(anyhow::Error::new(e).context(format!(
            "the run stopped early; the recording {} holds it up to there",
            out.display()
        )))),
    }
}
