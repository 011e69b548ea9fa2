//! `rig`: runs drill-string rig scenarios and writes Rerun recordings.
// The argument structs' doc comments are the `--help` text, where `<name>` is a placeholder, not HTML.
#![allow(rustdoc::invalid_html_tags)]

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use twin::segmented::SegmentedSolver;
use twin::{ModelKind, RunSpec, Scenario, TwinError};
use twin_recording::partial_path;

mod calibrate_cmd;
mod check_cmd;
mod live_cmd;
mod live_source;
mod modes;
mod plot;
mod replay_cmd;
mod report;
mod run_cmd;
mod suite;
mod sweep;

/// The built-in default scenario (`rig run` with no file).
const DEFAULT_SCENARIO: &str = include_str!("../scenarios/default.toml");

#[derive(Parser)]
#[command(
    name = "rig",
    version,
    about = "Digital twin of a drill-string rig: an imbalanced disc on a vertical shaft that rubs a \
             casing and a rub screw, turns in a water tank and drills a rock sample.",
    long_about = None,
    after_help = "Examples:\n  rig run                                  # built-in default → recordings/default.rrd\n  \
                  rig run experiments/scenarios/default.toml --model reference\n  \
                  rig preset bench > my.toml                # every field of a preset, to edit\n  \
                  rig analyze probes.csv                    # measured data → recordings/probes.analysis.rrd\n  \
                  rerun recordings/default.rrd              # view (pip install rerun-sdk==0.36.3)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write a recording (.rrd) and a JSON summary beside it.
    Run {
        /// Scenario file (TOML). Without it, the built-in default: the bench run up to 1600 rpm.
        scenario: Option<PathBuf>,
        /// Recording to write [default: recordings/<scenario name>.rrd].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Dynamics to use; overrides the scenario's `simulation.model`.
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        /// Solver of the segmented shaft; overrides the scenario's `simulation.segmented_solver`.
        #[arg(long, value_enum)]
        solver: Option<SolverArg>,
        /// No progress bar and no summary screen.
        #[arg(long)]
        quiet: bool,
        /// Also write the probe signals (time, x, y, z, speeds, contact state) to this CSV as the
        /// run goes: the columns `rig analyze` reads.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Also stream the run to a running Rerun viewer at this gRPC address while it runs.
        #[arg(long, num_args = 0..=1, default_missing_value = run_cmd::DEFAULT_VIEWER)]
        connect: Option<String>,
        /// Start a Rerun viewer (`rerun` on the PATH) and stream the run to it.
        #[arg(long)]
        spawn: bool,
    },
    /// Check a scenario without running it.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
    },
    /// Analyse measured probe data (CSV: time, x, y [, z] [, speed_rpm | speed_rad_s]) and write a
    /// recording (.rrd) and a JSON report beside it.
    Analyze {
        /// Probe file (CSV separated by `,`, `;` or tabs; SI units: s, m; speed in rpm or rad/s as
        /// its column name says). Read as a stream: any length.
        probes: PathBuf,
        /// First time to analyse (s), in the file's time base [default: the first row].
        #[arg(long, allow_hyphen_values = true)]
        from: Option<f64>,
        /// Last time to analyse (s), in the file's time base [default: the last row].
        #[arg(long, allow_hyphen_values = true)]
        to: Option<f64>,
        /// Recording to write [default: recordings/<file stem>.analysis.rrd].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No summary screen.
        #[arg(long)]
        quiet: bool,
        /// Also send the analysis's recording to a running Rerun viewer at this gRPC address.
        #[arg(long, num_args = 0..=1, default_missing_value = run_cmd::DEFAULT_VIEWER)]
        connect: Option<String>,
        /// Start a Rerun viewer (`rerun` on the PATH) and send the analysis to it.
        #[arg(long)]
        spawn: bool,
    },
    /// Regenerate the paper's Figure 6: the hydrodynamic force F_X/(ρ g X0 W²) of the tank's
    /// liquid (eq 36–37 with the sum over the modes) against ξ11 h/W and against hΩ²/g, as CSV
    /// tables and SVG plots.
    FluidCurves {
        /// Directory to write fig6a.csv, fig6a.svg, fig6b.csv and fig6b.svg into.
        #[arg(long, default_value = "recordings")]
        out: PathBuf,
        /// Points per curve.
        #[arg(long, default_value_t = 291)]
        points: usize,
        /// Sloshing modes N in the series.
        #[arg(long, default_value_t = 10)]
        modes: usize,
    },
    /// Rerun the paper's experiments (experiments/scenarios/paper/) in parallel and write their
    /// recordings and the reproduction report REPORT.md with its plots.
    Suite {
        /// Directory for the recordings, the plots and REPORT.md.
        #[arg(long, default_value = "recordings/suite")]
        out: PathBuf,
        /// Worker threads [default: the machine's cores].
        #[arg(long)]
        jobs: Option<usize>,
        /// The short variant (every time × 0.3), what CI runs.
        #[arg(long)]
        quick: bool,
    },
    /// The flexible shaft's natural frequencies (forward/backward whirl) and its Campbell diagram
    /// with the critical speeds: DIR/<name>.campbell.{csv,svg,rrd}.
    Modes {
        /// Scenario file (TOML): the shaft's length, diameter and material, the disc.
        scenario: PathBuf,
        /// Speed range FROM..TO \[rpm\] of the Campbell diagram [default: 0..max(3000, 2 × the drive's)].
        #[arg(long)]
        speeds: Option<String>,
        /// Number of speeds.
        #[arg(long, default_value_t = 41)]
        steps: usize,
        /// The linear model.
        #[arg(long, value_enum, default_value_t = modes::ModalModel::Segmented)]
        model: modes::ModalModel,
        /// Rigid segments of the segmented model (21: the first three modes within 1 % of the FE).
        #[arg(long, default_value_t = twin_modal::DEFAULT_SEGMENTS)]
        segments: usize,
        /// Directory to write into.
        #[arg(long, default_value = "recordings")]
        out: PathBuf,
    },
    /// Hold a scenario at a series of constant speeds and write the bifurcation diagram
    /// (once-per-revolution samples after the transients) and the waterfall.
    Sweep {
        /// Scenario file (TOML); its drive is replaced by each constant speed.
        scenario: PathBuf,
        /// Speed range FROM..TO \[rpm\].
        #[arg(long)]
        speed: String,
        /// Number of speeds.
        #[arg(long, default_value_t = 41)]
        steps: usize,
        /// Settling time before sampling \[s\].
        #[arg(long, default_value_t = 2.0)]
        settle: f64,
        /// Revolutions sampled after settling.
        #[arg(long, default_value_t = 64)]
        revolutions: usize,
        /// Run only every N-th speed from the K-th (K/N): one task of a batch array; merge the
        /// shards' files with `rig sweep-merge`.
        #[arg(long)]
        shard: Option<String>,
        /// Worker threads [default: the machine's cores].
        #[arg(long)]
        jobs: Option<usize>,
        /// Directory to write into.
        #[arg(long, default_value = "recordings")]
        out: PathBuf,
    },
    /// Join the shard files of one sweep (`rig sweep --shard K/N`) and write its diagram.
    SweepMerge {
        /// The shards' files (`<name>.sweep.K-of-N.json`).
        files: Vec<PathBuf>,
        /// Directory to write into.
        #[arg(long, default_value = "recordings")]
        out: PathBuf,
    },
    /// Fit the twin's lateral parameters to a measured probe record (the `rig analyze` CSV, with
    /// a speed column) by constrained least squares (clarabel); write the calibrated scenario, a
    /// JSON report and a recording that overlays the record and the calibrated twin.
    Calibrate {
        /// Probe file (CSV: time, x, y, speed_rpm or speed_rad_s; the `rig analyze` format). Read
        /// as a stream, once per pass: any length.
        probes: PathBuf,
        /// First time to fit (s), in the file's time base [default: the first row].
        #[arg(long, allow_hyphen_values = true)]
        from: Option<f64>,
        /// Last time to fit (s), in the file's time base [default: the last row].
        #[arg(long, allow_hyphen_values = true)]
        to: Option<f64>,
        /// The base scenario (the rig the record comes from).
        #[arg(long)]
        scenario: PathBuf,
        /// Parameters to fit, comma-separated: k0, damping, added_mass, unbalance, clearance; the
        /// others keep the base scenario's values.
        #[arg(long, default_value = "k0,damping,unbalance")]
        fit: String,
        /// Calibrated scenario to write [default: recordings/<probe stem>.calibrated.toml]; the
        /// report (.json) and the recording (.rrd) go beside it.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also fit a forward once-per-revolution probe run-out (mechanical run-out of the target).
        #[arg(long)]
        runout: bool,
    },
    /// Run the twin beside its rig: probe samples stream in, the twin follows the measured speed,
    /// the online indicators and the alarm rules (the scenario's `[live]` table) are evaluated as
    /// they come. Alarms are JSON lines on standard output; the recording (.rrd) and a summary
    /// (.json) are written as it goes, until the stream ends or an interrupt.
    Live(live_cmd::LiveCli),
    /// Send a probe record line by line at its own rate (or --rate times faster): a rig for
    /// `rig live`, for demos and tests.
    Replay {
        /// The record (CSV, the `rig analyze` format).
        probes: PathBuf,
        /// `tcp://HOST:PORT` (connect; with --listen, accept one client), `udp://HOST:PORT` or `-`
        /// (standard output).
        #[arg(long)]
        to: String,
        /// Times faster than the record's own rate (> 0).
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        /// Accept one TCP client on --to instead of connecting to it.
        #[arg(long)]
        listen: bool,
    },
    /// Print every field of a preset as a scenario file, with units.
    Preset {
        /// `paper` or `bench`.
        name: String,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    /// The rapier3d multibody (the twin).
    Multibody,
    /// The independent Lagrange model of the paper's equations (Dormand–Prince 5(4)).
    Reference,
    /// The flexible shaft: a multibody of `simulation.segments` rigid segments (`simulation.segmented_solver`).
    Segmented,
}

impl From<ModelArg> for ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Multibody => ModelKind::Multibody,
            ModelArg::Reference => ModelKind::Reference,
            ModelArg::Segmented => ModelKind::Segmented,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    /// Featherstone's articulated-body algorithm, O(N) per step (the default).
    Articulated,
    /// rapier3d's multibody, O(N³) per step: the independent cross-check.
    Rapier,
}

impl From<SolverArg> for SegmentedSolver {
    fn from(s: SolverArg) -> Self {
        match s {
            SolverArg::Articulated => SegmentedSolver::Articulated,
            SolverArg::Rapier => SegmentedSolver::Rapier,
        }
    }
}

/// How a command failed: bad input (exit 2) or a run that failed (exit 1).
enum Failure {
    Input(anyhow::Error),
    Run(anyhow::Error),
    /// Stopped by a signal: the exit code 128 + its number.
    Interrupted(anyhow::Error, u8),
}

fn input<E: Into<anyhow::Error>>(e: E) -> Failure {
    Failure::Input(e.into())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            model,
            solver,
            quiet,
            csv,
            connect,
            spawn,
        } => run_cmd::run(run_cmd::RunArgs {
            scenario: scenario.as_deref(),
            out,
            model: model.map(Into::into),
            solver: solver.map(Into::into),
            quiet,
            csv,
            connect,
            spawn,
        }),
        Command::Check { scenario } => check_cmd::check(&scenario),
        Command::Analyze {
            probes,
            from,
            to,
            out,
            quiet,
            connect,
            spawn,
        } => analyze(
            &probes,
            twin_signal::probes::TimeRange {
                from_s: from,
                to_s: to,
            },
            out,
            quiet,
            (connect.as_deref(), spawn),
        ),
        Command::FluidCurves { out, points, modes } => fluid_curves(&out, points, modes),
        Command::Suite { out, jobs, quick } => run_suite(&out, jobs, quick),
        Command::Modes {
            scenario,
            speeds,
            steps,
            model,
            segments,
            out,
        } => run_modes(&scenario, speeds.as_deref(), steps, model, segments, &out),
        Command::Sweep {
            scenario,
            speed,
            steps,
            settle,
            revolutions,
            shard,
            jobs,
            out,
        } => run_sweep(
            &scenario,
            &speed,
            steps,
            settle,
            revolutions,
            shard.as_deref(),
            jobs,
            &out,
        ),
        Command::SweepMerge { files, out } => sweep_merge(&files, &out),
        Command::Calibrate {
            probes,
            from,
            to,
            scenario,
            fit,
            out,
            runout,
        } => calibrate_cmd::run_cli(
            &probes,
            &scenario,
            &fit,
            out,
            runout,
            twin_signal::probes::TimeRange {
                from_s: from,
                to_s: to,
            },
        ),
        Command::Live(cli) => live_cmd::run_cli(cli),
        Command::Replay {
            probes,
            to,
            rate,
            listen,
        } => replay_cmd::replay_cli(&probes, &to, rate, listen),
        Command::Preset { name } => check_cmd::preset(&name),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
        Err(Failure::Interrupted(e, code)) => {
            eprintln!("{e:#}");
            ExitCode::from(code)
        }
    }
}

fn load(path: Option<&Path>) -> Result<Scenario, TwinError> {
    match path {
        Some(p) => Scenario::from_path(p),
        None => Scenario::from_toml(DEFAULT_SCENARIO, "built-in default scenario", "default"),
    }
}

/// Makes sure `path` can be written, without leaving a file behind.
fn probe_writable(path: &Path) -> Result<()> {
    run_cmd::check_output("--out", path)
}

/// The recording to write: `out`, or `recordings/<name>` (directory created).
fn output_path(out: Option<PathBuf>, name: &str) -> Result<PathBuf, Failure> {
    output_path_with(out, name, "rrd", "a recording")
}

/// `out`, or `recordings/<name>`; its extension must be `ext` (`what` names the file in the error).
fn output_path_with(
    out: Option<PathBuf>,
    name: &str,
    ext: &str,
    what: &str,
) -> Result<PathBuf, Failure> {
    let out = match out {
        Some(p) => p,
        None => {
            let dir = PathBuf::from("recordings");
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("cannot create {}", dir.display()))
                .map_err(input)?;
            dir.join(name)
        }
    };
    if out.extension().and_then(|e| e.to_str()) != Some(ext) {
        return Err(input(anyhow::anyhow!(
            "--out {}: {what}'s name must end in .{ext}",
            out.display()
        )));
    }
    Ok(out)
}

fn analyze(
    probes: &Path,
    range: twin_signal::probes::TimeRange,
    out: Option<PathBuf>,
    quiet: bool,
    (connect, spawn): (Option<&str>, bool),
) -> Result<(), Failure> {
    let stem = probes
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "probes".to_owned());
    let out = output_path(out, &format!("{stem}.analysis.rrd"))?;
    let json = out.with_extension("json");
    probe_writable(&out).map_err(input)?;
    probe_writable(&json).map_err(input)?;
    let live = run_cmd::viewer(connect, spawn)?;
    // The file is the only input: a record the analysis refuses (e.g. sampled too slowly for
    // the band) is bad input too. The file is read as a stream, in windows.
    let analysis = twin_signal::analyze::stream::analyze_file(
        twin_signal::probes::Source::File(probes),
        range,
        &probes.display().to_string(),
        twin_signal::analyze::stream::WINDOW,
    )
    .map_err(input)?;
    twin_recording::analysis::write_analysis_view(&out, &analysis, &live)
        .map_err(|e| Failure::Run(e.into()))?;
    write_json(&json, &analysis.report).map_err(Failure::Run)?;
    if !quiet {
        let mut screen = std::io::stdout().lock();
        let _ = (|| -> std::io::Result<()> {
            use std::io::Write;
            writeln!(screen, "{} — probe analysis", probes.display())?;
            for line in twin_signal::analyze::summary_lines(&analysis.report) {
                writeln!(screen, "{line}")?;
            }
            writeln!(screen, "  recording       {}", out.display())?;
            writeln!(screen, "  report          {}", json.display())
        })();
    }
    Ok(())
}

fn write_json(path: &Path, summary: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(summary).context("serialising the summary")?;
    let partial = partial_path(path);
    std::fs::write(&partial, text + "\n")
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::rename(&partial, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// `rig fluid-curves`: the paper's Figure 6 as CSV tables and SVG plots.
fn fluid_curves(dir: &Path, points: usize, modes: usize) -> Result<(), Failure> {
    use twin::fluid::hydro;
    if !(2..=100_000).contains(&points) {
        return Err(input(anyhow::anyhow!(
            "--points = {points} is out of range (allowed: 2 to 100000)"
        )));
    }
    if !(1..=1000).contains(&modes) {
        return Err(input(anyhow::anyhow!(
            "--modes = {modes} is out of range (allowed: 1 to 1000)"
        )));
    }
    let band = hydro::DEFAULT_BAND;
    let a = hydro::figure6_a(points, modes, band).map_err(input)?;
    let b = hydro::figure6_b(points, modes, band).map_err(input)?;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(input)?;
    for (name, table, title) in [
        (
            "fig6a",
            &a,
            "Fig. 6a: F_X/(ρgX0W²) against ξ11·h/W, for Ω/ω11",
        ),
        ("fig6b", &b, "Fig. 6b: F_X/(ρgX0W²) against hΩ²/g, for h/W"),
    ] {
        let curves: Vec<plot::Curve> = table
            .curve_labels
            .iter()
            .enumerate()
            .map(|(j, label)| plot::Curve {
                label: label.clone(),
                points: table.rows.iter().map(|r| (r.x, r.y[j])).collect(),
            })
            .collect();
        let csv = dir.join(format!("{name}.csv"));
        let svg = dir.join(format!("{name}.svg"));
        plot::write_csv(&csv, &table.x_label, &curves).map_err(Failure::Run)?;
        plot::line_plot(
            &svg,
            &format!(
                "{title} (N = {modes} modes, points within {band}·ω_n of a resonance left out)"
            ),
            &table.x_label,
            &table.y_label,
            &curves,
        )
        .map_err(Failure::Run)?;
        println!("{} and {}", csv.display(), svg.display());
    }
    Ok(())
}

/// `rig suite`: every scripted experiment, the claims and REPORT.md.
fn run_suite(dir: &Path, jobs: Option<usize>, quick: bool) -> Result<(), Failure> {
    let jobs = match jobs {
        Some(0) => {
            return Err(input(anyhow::anyhow!(
                "--jobs = 0 is out of range (allowed: 1 or more)"
            )))
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let start = std::time::Instant::now();
    let runs = suite::run_all(dir, jobs, quick).map_err(Failure::Run)?;
    let claims = suite::claims(&runs);
    let report = suite::write_report(dir, &runs, &claims, quick).map_err(Failure::Run)?;
    for c in &claims {
        println!("{:<28} {:?}: {}", c.id, c.verdict, c.twin);
    }
    println!(
        "{} runs in {:.1} s on {jobs} threads; report {}",
        runs.len(),
        start.elapsed().as_secs_f64(),
        report.display()
    );
    Ok(())
}

/// `rig modes`.
fn run_modes(
    path: &Path,
    speeds: Option<&str>,
    steps: usize,
    model: modes::ModalModel,
    segments: usize,
    dir: &Path,
) -> Result<(), Failure> {
    let scenario = load(Some(path)).map_err(input)?;
    let spec = RunSpec::new(&scenario, None).map_err(input)?;
    if !(2..=2000).contains(&steps) {
        return Err(input(anyhow::anyhow!(
            "--steps = {steps} is out of range (allowed: 2 to 2000)"
        )));
    }
    if !(2..=1000).contains(&segments) {
        return Err(input(anyhow::anyhow!(
            "--segments = {segments} is out of range (allowed: 2 to 1000)"
        )));
    }
    let range = match speeds {
        Some(text) => modes::parse_speeds("--speeds", text).map_err(input)?,
        None => (
            0.0,
            (2.0 * spec.drive().max_speed() / twin::model::RPM).max(3000.0),
        ),
    };
    let report = modes::run(spec.name(), spec.rig(), model, segments, range, steps, dir)
        .map_err(Failure::Run)?;
    print!("{}", report.text);
    Ok(())
}

/// `rig sweep`.
#[allow(clippy::too_many_arguments)]
fn run_sweep(
    path: &Path,
    speed: &str,
    steps: usize,
    settle: f64,
    revolutions: usize,
    shard: Option<&str>,
    jobs: Option<usize>,
    dir: &Path,
) -> Result<(), Failure> {
    let scenario = load(Some(path)).map_err(input)?;
    let (from, to) = modes::parse_speeds("--speed", speed).map_err(input)?;
    if !(1..=100_000).contains(&steps) {
        return Err(input(anyhow::anyhow!(
            "--steps = {steps} is out of range (allowed: 1 to 100000)"
        )));
    }
    if !(settle.is_finite() && (0.0..=1.0e4).contains(&settle)) {
        return Err(input(anyhow::anyhow!(
            "--settle = {settle} s is out of range (allowed: 0 to 10000 s)"
        )));
    }
    if !(1..=100_000).contains(&revolutions) {
        return Err(input(anyhow::anyhow!(
            "--revolutions = {revolutions} is out of range (allowed: 1 to 100000)"
        )));
    }
    if from <= 0.0 {
        return Err(input(anyhow::anyhow!(
            "--speed {speed}: the sweep needs speeds above 0 rpm (it samples once per revolution)"
        )));
    }
    let shard = match shard {
        Some(text) => sweep::parse_shard(text).map_err(input)?,
        None => (1, 1),
    };
    let jobs = match jobs {
        Some(0) => {
            return Err(input(anyhow::anyhow!(
                "--jobs = 0 is out of range (allowed: 1 or more)"
            )))
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let speeds_rpm: Vec<f64> = (0..steps)
        .map(|i| {
            if steps == 1 {
                from
            } else {
                from + (to - from) * i as f64 / (steps - 1) as f64
            }
        })
        .collect();
    // Validate one speed before starting the pool: bad input fails fast, with exit 2.
    let mut probe = scenario.clone();
    probe.drive = twin::scenario::DriveSpec::Constant { speed_rpm: to };
    RunSpec::new(&probe, None).map_err(input)?;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(input)?;
    let settings = sweep::SweepSettings {
        speeds_rpm,
        settle_s: settle,
        revolutions,
        shard,
    };
    let start = std::time::Instant::now();
    let file = sweep::run(&scenario, &settings, jobs).map_err(Failure::Run)?;
    let json = dir.join(sweep::file_name(&file.scenario, shard));
    sweep::write_file(&json, &file).map_err(Failure::Run)?;
    println!(
        "{} of {} speeds (shard {}/{}) in {:.1} s → {}",
        file.points.len(),
        settings.speeds_rpm.len(),
        shard.0,
        shard.1,
        start.elapsed().as_secs_f64(),
        json.display()
    );
    if shard.1 == 1 {
        for p in sweep::write_outputs(dir, &file).map_err(Failure::Run)? {
            println!("{}", p.display());
        }
    }
    Ok(())
}

/// `rig sweep-merge`.
fn sweep_merge(files: &[PathBuf], dir: &Path) -> Result<(), Failure> {
    let shards = files
        .iter()
        .map(|f| sweep::read_file(f))
        .collect::<Result<Vec<_>>>()
        .map_err(input)?;
    let whole = sweep::merge(&shards).map_err(input)?;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(input)?;
    let json = dir.join(sweep::file_name(&whole.scenario, (1, 1)));
    sweep::write_file(&json, &whole).map_err(Failure::Run)?;
    println!(
        "{} speeds from {} files → {}",
        whole.points.len(),
        shards.len(),
        json.display()
    );
    for p in sweep::write_outputs(dir, &whole).map_err(Failure::Run)? {
        println!("{}", p.display());
    }
    Ok(())
}
