//! `rig live`: the twin beside its rig. Probe samples stream in (TCP, UDP, standard input or a
//! file still being written), the twin runs in lockstep on the measured speed, the residual and
//! the online indicators (`twin_signal::online`) are evaluated every hop, the alarm rules
//! (`twin_signal::alarms`, the scenario's `[live]` table) print a JSON line when they are raised
//! or cleared, and everything streams to the recording. The sources are `live_source.rs`'s;
//! `rig replay` (`replay_cmd.rs`) sends a record at its rate.

use crate::live_source::{open, parse_source, OpenOptions, SourceSpec};
use crate::run_cmd::Interrupts;
use crate::{input, Failure};
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::{BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;
use twin::scenario::LiveSpec;
use twin_recording::live::{LiveRecorder, LiveSample};
use twin_recording::{commit_together, write_pending, Live};
use twin_signal::alarms::{AlarmEvent, AlarmRule, Alarms, Quantity};
use twin_signal::online::{OnlineAnalyzer, OnlineConfig};
use twin_signal::probes::reader::RowReader;
use twin_signal::probes::ProbeError;

/// The options of `rig live`.
pub struct LiveArgs {
    /// The stream.
    pub source: SourceSpec,
    /// The twin's scenario.
    pub scenario: PathBuf,
    /// The recording (`.rrd`; the summary goes beside it as `.json`).
    pub out: PathBuf,
    /// Accept one TCP client instead of connecting.
    pub listen: bool,
    /// The header to assume when the stream has none (`time,x,y,speed_rad_s`).
    pub columns: Option<String>,
    /// End a UDP or file stream after this long without data \[s\].
    pub idle_s: f64,
    /// The column the twin's motor follows (default `speed_rpm` or `speed_rad_s`).
    pub speed_column: Option<String>,
    /// A keyphasor column to take the speed (and the disc angle) from instead.
    pub keyphasor_column: Option<String>,
    /// The keyphasor's level (its unit; default: the middle of its range so far).
    pub keyphasor_level: Option<f64>,
    /// Never hold the sender back: a thread reads the stream into a bounded queue and the
    /// samples that find it full are dropped and counted.
    pub drop_when_late: bool,
    /// Also stream to a running viewer.
    pub live: Live,
    /// No progress lines on standard error.
    pub quiet: bool,
}

/// Why samples were skipped.
#[derive(Debug, Default, Clone, Serialize)]
pub struct Skipped {
    /// A cell that is not a number.
    pub not_a_number: u64,
    /// A NaN or an infinity.
    pub not_finite: u64,
    /// A row with fewer or more cells than the header.
    pub wrong_width: u64,
    /// A time not after the previous sample's.
    pub time_backwards: u64,
}

/// Latencies from a line's arrival to its indicators and alarms: a log-spaced histogram (1 µs to
/// 10 s, 20 bins per decade), so that percentiles take no memory per sample.
#[derive(Debug, Clone)]
struct Latency {
    bins: Vec<u64>,
    count: u64,
    max_s: f64,
}

impl Latency {
    const PER_DECADE: f64 = 20.0;
    fn new() -> Self {
        Self {
            bins: vec![0; 7 * 20 + 1],
            count: 0,
            max_s: 0.0,
        }
    }
    fn push(&mut self, s: f64) {
        let k = ((s.max(1e-6) / 1e-6).log10() * Self::PER_DECADE).floor() as usize;
        let last = self.bins.len() - 1;
        self.bins[k.min(last)] += 1;
        self.count += 1;
        self.max_s = self.max_s.max(s);
    }
    /// The upper edge of the bin holding the `q` quantile \[s\].
    fn quantile(&self, q: f64) -> f64 {
        let want = (q * self.count as f64).ceil() as u64;
        let mut seen = 0;
        for (k, &c) in self.bins.iter().enumerate() {
            seen += c;
            if seen >= want.max(1) {
                return 1e-6 * 10f64.powf((k + 1) as f64 / Self::PER_DECADE);
            }
        }
        self.max_s
    }
}

/// What `rig live` writes at the end (`.json`).
#[derive(Debug, Clone, Serialize)]
pub struct LiveSummary {
    /// The stream.
    pub source: String,
    /// The twin's scenario.
    pub scenario: String,
    /// Samples taken in.
    pub samples: u64,
    /// Samples skipped, by reason (one warning per reason on standard error).
    pub skipped: Skipped,
    /// Samples missing from the stream: the steps longer than 1.5 sampling intervals, counted in
    /// intervals (a lossy link: UDP).
    pub missing: u64,
    /// Lines dropped because the twin fell behind by more than the queue (65 536 lines): UDP
    /// datagrams, and with `--drop-when-late` the lines of any stream.
    pub dropped: u64,
    /// Samples before the keyphasor gave a speed (its first two edges), not followed by the twin.
    pub awaiting_speed: u64,
    /// Where the twin's speed comes from: `column NAME` or `keyphasor NAME`.
    pub speed_from: String,
    /// With a keyphasor: edges seen.
    pub keyphasor_edges: u64,
    /// With a keyphasor: the twin's disc angle less the keyphasor's at its first edge and at its
    /// last, wrapped to (−π, π] \[rad\] (`live.phase_lock` brings it to 0).
    pub phase_error_rad: Option<[f64; 2]>,
    /// The largest lag behind the stream's own clock: the wall time since the first sample
    /// less the stream time since it, when positive \[s\] (a twin slower than real time on a
    /// stream sent in real time; a replay faster than real time shows none).
    pub max_lag_s: f64,
    /// Stream time from the first sample to the last \[s\].
    pub span_s: f64,
    /// The stream's sampling interval, from its first two samples \[s\].
    pub dt_s: f64,
    /// Indicator windows evaluated.
    pub windows: u64,
    /// The largest residual |probes − twin| of any sample \[m\].
    pub max_residual_m: f64,
    /// Stream time of that sample \[s\].
    pub max_residual_at_s: f64,
    /// Alarm rules.
    pub rules: Vec<AlarmRule>,
    /// Alarm rules raised or cleared.
    pub alarm_events: u64,
    /// The first of them, in order (at most 10 000; every one is on standard output and in the
    /// recording).
    pub alarms: Vec<AlarmEvent>,
    /// Latency from a line's arrival to its indicators and alarms: 50th, 90th, 99th percentile
    /// and the largest \[s\] (percentiles to the histogram's 12 % bins).
    pub latency_s: [f64; 4],
    /// Why the stream ended.
    pub ended: String,
    /// The twin's dynamics.
    pub model: String,
    /// The recording.
    pub recording: PathBuf,
}

/// The recording's full spectrum every this many windows (0.1 s at the default hop).
const SPECTRUM_EVERY: u64 = 5;

/// Alarm events the summary lists (the rest are counted).
const MAX_SUMMARY_EVENTS: usize = 10_000;

/// A sample before the analyzer exists: (t \[s\], x \[m\], y \[m\], speed [rad/s], residual \[m\]).
type EarlySample = (f64, f64, f64, f64, (f64, f64));

/// The alarm rules of a `[live]` table.
pub fn rules(spec: &LiveSpec) -> Vec<AlarmRule> {
    let rule = |name: &str, quantity, raise: f64| AlarmRule {
        name: name.into(),
        quantity,
        raise_above: raise,
        clear_below: spec.hysteresis * raise,
        raise_after_s: spec.min_duration,
        clear_after_s: spec.min_duration,
    };
    vec![
        rule("residual", Quantity::ResidualPeak, spec.residual_alarm),
        rule("half_x", Quantity::HalfX, spec.half_x_alarm),
        rule("two_x", Quantity::TwoX, spec.two_x_alarm),
        rule("backward_whirl", Quantity::Backward, spec.backward_alarm),
        rule(
            "one_x_amplitude",
            Quantity::OneXAmplitudeDrift,
            spec.one_x_amplitude_band,
        ),
        rule(
            "one_x_phase",
            Quantity::OneXPhaseDrift,
            spec.one_x_phase_band,
        ),
        AlarmRule {
            raise_after_s: 0.0,
            clear_after_s: spec.impact_hold,
            ..rule("impact", Quantity::Impact, spec.impact_alarm)
        },
    ]
}

/// Runs `rig live`.
pub fn run(args: LiveArgs) -> Result<LiveSummary, Failure> {
    let mut scenario = twin::Scenario::from_path(&args.scenario).map_err(input)?;
    // The motor follows the measured speed from the first sample on (checked here at rest).
    scenario.drive = twin::scenario::DriveSpec::Constant { speed_rpm: 0.0 };
    let spec = twin::RunSpec::new(&scenario, None).map_err(input)?;
    let live_spec = scenario.live.clone();
    let json = args.out.with_extension("json");
    crate::run_cmd::check_output("--out", &args.out).map_err(input)?;
    crate::run_cmd::check_output("--out", &json).map_err(input)?;
    let interrupts = Interrupts::install().map_err(Failure::Run)?;
    let dropped = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let options = OpenOptions {
        listen: args.listen,
        idle_s: args.idle_s,
        drop_when_late: args.drop_when_late,
    };
    let reader: Box<dyn Read + Send> =
        Box::new(open(&args.source, &options, &interrupts, &dropped).map_err(input)?);
    let reader: Box<dyn Read + Send> = match &args.columns {
        Some(h) => Box::new(std::io::Cursor::new(format!("{h}\n").into_bytes()).chain(reader)),
        None => reader,
    };
    let name = args.source_name();
    let mut rows = RowReader::with_columns(
        BufReader::with_capacity(1 << 16, reader),
        Path::new(&name),
        args.speed_column.as_deref(),
        args.keyphasor_column.as_deref(),
    )
    .map_err(|e| input(anyhow::Error::new(e).context("the stream's header")))?;
    let speed_from = match (&args.keyphasor_column, &rows.columns().speed_column) {
        (Some(k), _) => format!("keyphasor {k}"),
        (None, Some(c)) => format!("column {c}"),
        (None, None) => {
            return Err(input(anyhow::anyhow!(
                "{name}: the stream has no speed column (speed_rpm or speed_rad_s; or give --keyphasor-column): the twin follows the measured speed"
            )))
        }
    };
    let mut keyphasor = args
        .keyphasor_column
        .as_ref()
        .map(|_| twin_signal::keyphasor::KeyphasorSpeed::new(args.keyphasor_level));
    let mut awaiting_speed = 0u64;
    // The twin's clock: stream time less the time it was made at [s].
    let mut twin_t0 = 0.0f64;
    // With a keyphasor: the twin's disc angle at the previous sample [rad], the speed added to
    // bring it to the keyphasor's [rad/s], the first and the last angle error [rad].
    let mut prev_phi = 0.0f64;
    let mut lock = 0.0f64;
    let mut phase_error: Option<[f64; 2]> = None;
    // The first row, before any file: a stream whose rows do not match its header (a wrong
    // `--columns`) is refused, not counted row after row as malformed.
    let mut first_row = Some(rows.next_row(false));
    if let Some(Err(e @ ProbeError::FieldCount { .. })) = &first_row {
        return Err(input(anyhow::anyhow!(
            "{e} (the header is {}: the stream's columns do not match it)",
            if args.columns.is_some() {
                "the one --columns gives, line 1"
            } else {
                "the stream's first line"
            }
        )));
    }
    let run_error = |e: twin_recording::RecordingError| Failure::Run(e.into());
    let mut recorder =
        LiveRecorder::create(&args.out, spec.name(), &args.live).map_err(run_error)?;
    // Made at the first sample, its motor turning at the sample's speed.
    let mut sim: Option<twin::Simulator> = None;
    let offset = live_spec.probe_offset;
    let config = OnlineConfig {
        window_s: live_spec.window,
        hop_s: live_spec.hop,
        one_x_floor_m: live_spec.one_x_floor,
        baseline_s: live_spec.baseline,
    };
    let (mut max_residual, mut max_residual_at) = (0.0f64, 0.0f64);
    let mut missing = 0u64;
    let (mut max_lag, mut lag_said) = (0.0f64, false);
    let mut first_arrival: Option<Instant> = None;
    let mut alarms = Alarms::new(rules(&live_spec));
    let mut events: Vec<AlarmEvent> = Vec::new();
    let mut alarm_events = 0u64;
    let mut skipped = Skipped::default();
    let mut warned = [false; 4];
    let mut latency = Latency::new();
    let (mut samples, mut windows) = (0u64, 0u64);
    let (mut t0, mut t_prev) = (None::<f64>, f64::NEG_INFINITY);
    let mut dt = 0.0;
    let mut analyzer: Option<OnlineAnalyzer> = None;
    // The first two samples, held until the stream's step (and so the analyzer) is known.
    let mut early: Vec<EarlySample> = Vec::new();
    let mut prev_speed: Option<f64> = None;
    let mut t_prev_kept: Option<f64> = None;
    let stdout = std::io::stdout();
    let mut warn = |k: usize, what: &str, e: &dyn std::fmt::Display| {
        if !warned[k] {
            warned[k] = true;
            eprintln!("warning: skipping {what} (counted in the summary; first: {e})");
        }
    };
    let ended = loop {
        let next = first_row.take().unwrap_or_else(|| rows.next_row(false));
        let row = match next {
            Ok(Some(row)) => row,
            Ok(None) => match interrupts.which() {
                Some((signal, _)) => break format!("interrupted by {signal}"),
                None => break "the stream ended".to_owned(),
            },
            Err(e @ ProbeError::NotANumber { .. }) => {
                skipped.not_a_number += 1;
                warn(0, "cells that are not numbers", &e);
                continue;
            }
            Err(e @ ProbeError::NonFinite { .. }) => {
                skipped.not_finite += 1;
                warn(1, "NaN and infinite cells", &e);
                continue;
            }
            Err(e @ ProbeError::FieldCount { .. }) => {
                skipped.wrong_width += 1;
                warn(2, "rows of the wrong width", &e);
                continue;
            }
            Err(e) => break format!("the stream broke off: {e}"),
        };
        let arrived = Instant::now();
        if row.time <= t_prev {
            skipped.time_backwards += 1;
            warn(
                3,
                "samples whose time does not advance",
                &format!("line {}: {} s after {} s", row.line, row.time, t_prev),
            );
            continue;
        }
        if dt > 0.0 && row.time - t_prev > 1.5 * dt {
            missing += ((row.time - t_prev) / dt).round() as u64 - 1;
        }
        t_prev = row.time;
        let start = *t0.get_or_insert(row.time);
        let t = row.time - start;
        let lag = first_arrival.get_or_insert(arrived).elapsed().as_secs_f64() - t;
        max_lag = max_lag.max(lag);
        if lag > 1.0 && !lag_said {
            lag_said = true;
            eprintln!(
                "warning: the twin is {lag:.2} s behind the stream's clock at t = {t:.3} s: it runs slower than the stream (a coarser simulation.dt or the multibody model is faster)"
            );
        }
        // Lockstep. A speed sample is the mean over the interval that ends at it (an encoder's
        // count over the interval, a keyphasor's last revolution, the twin's own velocities
        // after a step), so the motor's speed over the next interval is the last one
        // extrapolated by one interval. Read as the speed at its instant, half an interval off,
        // it left 7.5 µm of residual near the critical speed on the twin's own record; 0.1 µm so.
        let edges_before = keyphasor.as_ref().map_or(0, |k| k.edges());
        let w = match keyphasor.as_mut() {
            None => row.speed_rad_s.max(0.0),
            Some(k) => match k.push(t, row.keyphasor) {
                Some(w) => w,
                None => {
                    awaiting_speed += 1;
                    latency.push(arrived.elapsed().as_secs_f64());
                    continue;
                }
            },
        };
        let ahead = prev_speed.map_or(w, |p| (w + (w - p)).max(0.0));
        prev_speed = Some(w);
        if sim.is_none() {
            scenario.drive = twin::scenario::DriveSpec::Constant {
                speed_rpm: w / twin::model::RPM,
            };
            let made = twin::RunSpec::new(&scenario, None).and_then(twin::Simulator::from_spec);
            match made {
                Ok(s) => sim = Some(s),
                Err(e) => break format!("the twin cannot start at the first sample's speed: {e}"),
            }
            twin_t0 = t;
        }
        let Some(sim) = sim.as_mut() else {
            break "the twin did not start".to_owned();
        };
        let progress = match sim.advance_to(t - twin_t0) {
            Ok(p) => p,
            Err(e) => break format!("the twin stopped: {e}"),
        };
        // With a keyphasor: at each edge, the twin's disc angle (between its last two samples)
        // against the keyphasor's, and a speed that brings it there over `phase_lock` (at
        // least a revolution, so that it never overshoots).
        let phi = sim.state().q.phi;
        if let Some(k) = keyphasor.as_ref() {
            let made_now = t == twin_t0;
            if let (true, false, Some(e)) = (k.edges() > edges_before, made_now, k.last_edge()) {
                let prev_t = t_prev_kept.unwrap_or(t);
                let frac = if t > prev_t {
                    ((e - prev_t) / (t - prev_t)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let at_edge = prev_phi + frac * (phi - prev_phi);
                let d = live_spec.keyphasor_angle - at_edge;
                let error = d.sin().atan2(d.cos());
                let period = std::f64::consts::TAU / w.max(1e-9);
                lock = error / live_spec.phase_lock.max(period);
                let first = phase_error.map_or(-error, |p| p[0]);
                phase_error = Some([first, -error]);
            }
        }
        prev_phi = phi;
        t_prev_kept = Some(t);
        if let Err(e) = sim.set_motor_speed((ahead + lock).max(0.0)) {
            break format!("the twin stopped: {e}");
        }
        if progress == twin::sim::Progress::Ended
            && sim.time() < t - twin_t0 - 0.5 * spec.sim().dt()
        {
            break format!(
                "the twin reached its scenario's duration ({} s); raise `simulation.duration` to follow longer streams",
                spec.sim().duration()
            );
        }
        // The twin's own samples are not needed (its state is read below): let them go a
        // thousand at a time, not one allocation per sample.
        if sim.signals().len() >= 1024 {
            let _ = sim.take_signals();
        }
        let q = sim.state().q;
        let probe = [row.x - offset[0], row.y - offset[1]];
        let twin_xy = [q.disc.x, q.disc.y];
        let residual = (probe[0] - twin_xy[0], probe[1] - twin_xy[1]);
        if residual.0.hypot(residual.1) > max_residual {
            max_residual = residual.0.hypot(residual.1);
            max_residual_at = t;
        }
        samples += 1;
        recorder
            .sample(LiveSample {
                t,
                probe,
                twin: twin_xy,
                speed: w,
            })
            .map_err(run_error)?;
        if analyzer.is_none() {
            early.push((t, probe[0], probe[1], w, residual));
            if early.len() == 2 {
                dt = early[1].0 - early[0].0;
                let mut a = OnlineAnalyzer::new(dt, config).ok_or_else(|| {
                    input(anyhow::anyhow!(
                        "[live] window = {} s, hop = {} s: allowed a window of at least 16 samples (the stream's step is {dt} s) and 0 < hop <= window",
                        config.window_s,
                        config.hop_s
                    ))
                })?;
                for (t, x, y, w, r) in early.drain(..) {
                    let _ = a.push(t, x, y, w, r);
                }
                analyzer = Some(a);
            }
            latency.push(arrived.elapsed().as_secs_f64());
            continue;
        }
        if let Some(ind) = analyzer
            .as_mut()
            .and_then(|a| a.push(t, probe[0], probe[1], w, residual))
        {
            windows += 1;
            recorder.indicators(&ind).map_err(run_error)?;
            if windows % SPECTRUM_EVERY == 1 {
                if let Some(spectrum) = analyzer
                    .as_mut()
                    .and_then(|a| a.full_spectrum(live_spec.spectrum_max))
                {
                    recorder.spectrum(spectrum).map_err(run_error)?;
                }
            }
            for event in alarms.update(&ind) {
                let mut out = stdout.lock();
                let _ = serde_json::to_writer(&mut out, &event);
                let _ = writeln!(out);
                let _ = out.flush();
                recorder.alarm(0.0, &event).map_err(run_error)?;
                alarm_events += 1;
                if events.len() < MAX_SUMMARY_EVENTS {
                    events.push(event);
                }
            }
        }
        latency.push(arrived.elapsed().as_secs_f64());
        if !args.quiet && samples.is_multiple_of(50_000) {
            eprintln!(
                "{samples} samples, t = {t:.3} s, {} alarms raised",
                alarms.raised_count()
            );
        }
    };
    let summary = LiveSummary {
        source: name,
        scenario: args.scenario.display().to_string(),
        samples,
        skipped,
        missing,
        dropped: dropped.load(std::sync::atomic::Ordering::Relaxed),
        awaiting_speed,
        speed_from,
        keyphasor_edges: keyphasor.as_ref().map_or(0, |k| k.edges()),
        phase_error_rad: phase_error,
        max_lag_s: max_lag,
        span_s: t0.map_or(0.0, |s| t_prev - s),
        dt_s: dt,
        windows,
        max_residual_m: max_residual,
        max_residual_at_s: max_residual_at,
        rules: alarms.rules().to_vec(),
        alarm_events,
        alarms: events,
        latency_s: [
            latency.quantile(0.5),
            latency.quantile(0.9),
            latency.quantile(0.99),
            latency.max_s,
        ],
        ended,
        model: spec.sim().model().name().to_owned(),
        recording: args.out.clone(),
    };
    let text = serde_json::to_string_pretty(&summary)
        .context("serialising the summary")
        .map_err(Failure::Run)?;
    let markdown = format!(
        "# Live run\n\n{} samples from `{}`, {} skipped, {} alarms raised; ended: {}.\n",
        summary.samples,
        summary.source,
        summary.skipped.not_a_number
            + summary.skipped.not_finite
            + summary.skipped.wrong_width
            + summary.skipped.time_backwards,
        alarms.raised_count(),
        summary.ended
    );
    let files = vec![
        recorder.finish(&markdown).map_err(run_error)?,
        write_pending(&json, (text + "\n").as_bytes()).map_err(run_error)?,
    ];
    commit_together(files).map_err(run_error)?;
    if let Some((signal, code)) = interrupts.which() {
        return Err(Failure::Interrupted(
            anyhow::anyhow!(
                "interrupted by {signal} after {} samples; {} holds the stream up to there",
                summary.samples,
                args.out.display()
            ),
            code,
        ));
    }
    Ok(summary)
}

impl LiveArgs {
    fn source_name(&self) -> String {
        match &self.source {
            SourceSpec::Tcp(a) => format!("tcp://{a}"),
            SourceSpec::Udp(a) => format!("udp://{a}"),
            SourceSpec::Stdin => "-".into(),
            SourceSpec::File(p) => p.display().to_string(),
        }
    }
}

/// The options of `rig live` on the command line.
#[derive(clap::Args, Debug)]
pub struct LiveCli {
    /// `tcp://HOST:PORT` (connect; with --listen, accept one client), `udp://HOST:PORT`, `-`
    /// (standard input) or a file still being written (followed). Lines in the `rig analyze`
    /// CSV format, with a speed column or a keyphasor column.
    source: String,
    /// The twin's scenario (its rig, dynamics and `[live]` table).
    #[arg(long)]
    scenario: PathBuf,
    /// Recording to write [default: recordings/live.rrd]; the summary goes beside it.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Accept one TCP client on SOURCE instead of connecting to it.
    #[arg(long)]
    listen: bool,
    /// The header line when the stream sends none, e.g. `time,x,y,speed_rad_s`.
    #[arg(long)]
    columns: Option<String>,
    /// End a UDP or followed-file stream after this many seconds without data.
    #[arg(long, default_value_t = 2.0)]
    idle: f64,
    /// The column the twin's motor follows, e.g. `motor_speed_rad_s` of `rig run --csv` (in
    /// rpm when its name ends in `_rpm`, else rad/s) [default: speed_rpm or speed_rad_s].
    #[arg(long, conflicts_with = "keyphasor_column")]
    speed_column: Option<String>,
    /// Take the speed from this once-per-turn keyphasor column instead (its rising edges
    /// through --keyphasor-level), and bring the twin's disc angle to the keyphasor's
    /// (`live.keyphasor_angle` at each edge, over `live.phase_lock`).
    #[arg(long)]
    keyphasor_column: Option<String>,
    /// The keyphasor's level, in its unit [default: the middle of its range so far].
    #[arg(long, requires = "keyphasor_column", allow_negative_numbers = true)]
    keyphasor_level: Option<f64>,
    /// Never hold the sender back: read the stream in a thread into a queue of 65 536 lines
    /// and drop (and count) the lines that find it full, as UDP always does.
    #[arg(long)]
    drop_when_late: bool,
    /// Also stream to a running Rerun viewer at this gRPC address.
    #[arg(long, num_args = 0..=1, default_missing_value = crate::run_cmd::DEFAULT_VIEWER)]
    connect: Option<String>,
    /// No progress lines on standard error.
    #[arg(long)]
    quiet: bool,
}

/// `rig live` from the command line: checks the options, runs, prints one line at the end.
pub fn run_cli(cli: LiveCli) -> Result<(), Failure> {
    let LiveCli {
        source,
        scenario,
        out,
        listen,
        columns,
        idle,
        speed_column,
        keyphasor_column,
        keyphasor_level,
        drop_when_late,
        connect,
        quiet,
    } = cli;
    let source = parse_source(&source).map_err(input)?;
    if !(idle.is_finite() && idle > 0.0) {
        return Err(input(anyhow::anyhow!(
            "--idle = {idle}: allowed a finite number of seconds > 0"
        )));
    }
    if let Some(level) = keyphasor_level.filter(|l| !l.is_finite()) {
        return Err(input(anyhow::anyhow!(
            "--keyphasor-level = {level}: allowed a finite number"
        )));
    }
    if listen && !matches!(source, SourceSpec::Tcp(_)) {
        return Err(input(anyhow::anyhow!(
            "--listen: allowed with a tcp:// SOURCE only"
        )));
    }
    let out = crate::output_path(out, "live.rrd")?;
    let live = crate::run_cmd::viewer(connect.as_deref(), false)?;
    let summary = run(LiveArgs {
        source,
        scenario,
        out,
        listen,
        columns,
        idle_s: idle,
        speed_column,
        keyphasor_column,
        keyphasor_level,
        drop_when_late,
        live,
        quiet,
    })?;
    if !quiet {
        eprintln!(
            "{} samples in ({} skipped), {} alarm events; ended: {}; latency p99 {:.2} ms; wrote {}",
            summary.samples,
            summary.skipped.not_a_number
                + summary.skipped.not_finite
                + summary.skipped.wrong_width
                + summary.skipped.time_backwards,
            summary.alarm_events,
            summary.ended,
            summary.latency_s[2] * 1e3,
            summary.recording.display()
        );
    }
    Ok(())
}
