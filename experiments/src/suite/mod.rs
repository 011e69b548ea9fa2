//! `rig suite`: the paper's Sections 5–6 as scripted scenarios, run in parallel, and the
//! reproduction report `REPORT.md` with its plots and one table of claims.
//!
//! Each scenario file under `experiments/scenarios/paper/` says which figure it reproduces and
//! which parameters are the paper's and which inferred. The quick variant (`--quick`, what CI
//! runs) scales every time of a scenario (duration, ramp and profile times) by `QUICK`; its
//! figures are coarser, its claims the same.

mod claims;
mod taps;

pub use claims::{claims, Claim};
pub use taps::{SeriesKind, Taps};

use crate::plot::{self, Curve};
use anyhow::{Context, Result};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use twin::scenario::DriveSpec;
use twin::summary::{RunSpectra, RunStats, RunSummary};
use twin::{RunSpec, Scenario};
use twin_recording::{Live, RunRecorder};

/// One scripted experiment.
pub struct Entry {
    /// File stem under `experiments/scenarios/paper/`.
    pub name: &'static str,
    /// The paper's figure.
    pub figure: &'static str,
    /// The scenario text.
    pub text: &'static str,
}

macro_rules! entry {
    ($name:literal, $figure:literal) => {
        Entry {
            name: $name,
            figure: $figure,
            text: include_str!(concat!("../../scenarios/paper/", $name, ".toml")),
        }
    };
}

/// The suite, in the paper's order.
pub const ENTRIES: &[Entry] = &[
    entry!("fig03b_torque", "Fig. 3b"),
    entry!("fig07_torsion_air", "Fig. 7"),
    entry!("fig07_torsion_water", "Fig. 7"),
    entry!("fig08_imbalance_air", "Fig. 8"),
    entry!("fig09_imbalance_water", "Fig. 9"),
    entry!("fig10_rub_air", "Fig. 10"),
    entry!("fig11_rub_water", "Fig. 11"),
    entry!("fig12_nwsst_air", "Fig. 12–14"),
    entry!("fig13_nwsst_water", "Fig. 12–14"),
    entry!("fig15_bench_air", "Fig. 15–21"),
    entry!("fig16_bench_water", "Fig. 15–21"),
    entry!("fig17_bench_rub_air", "Fig. 15–21"),
    entry!("fig18_bench_rub_water", "Fig. 15–21"),
];

/// Time scale of the quick variant \[-\].
pub const QUICK: f64 = 0.3;

/// A finished experiment.
pub struct Run {
    /// The entry.
    pub entry: &'static Entry,
    /// The validated run.
    pub spec: RunSpec,
    /// What the report reads of its samples, bounded.
    pub taps: Taps,
    /// The spectra of its final window.
    pub spectra: Option<RunSpectra>,
    /// Its figures.
    pub summary: RunSummary,
    /// The NWSST analysis of the Fig. 12–14 runs (computed once, for the recording, the claim and
    /// the plot).
    pub analysis: Option<twin_signal::analyze::Analysis>,
}

/// The scenario of an entry, shortened for the quick variant.
pub fn scenario(entry: &Entry, quick: bool) -> twin::Result<Scenario> {
    let mut s = Scenario::from_toml(entry.text, &format!("{}.toml", entry.name), entry.name)?;
    if quick {
        let k = QUICK;
        s.simulation.duration *= k;
        match &mut s.drive {
            DriveSpec::Ramp { start, end, .. } => {
                *start *= k;
                *end *= k;
            }
            DriveSpec::Points { points } => points.iter_mut().for_each(|p| p[0] *= k),
            _ => {}
        }
        s.text.push_str(&format!(
            "\n# rig suite --quick: every time above scaled by {k}\n"
        ));
    }
    Ok(s)
}

/// Runs one entry, streaming its recording into `dir` as it goes, and writes its summary.
fn run_entry(entry: &'static Entry, quick: bool, dir: &Path) -> Result<Run> {
    let scenario = scenario(entry, quick).with_context(|| entry.name)?;
    let spec = RunSpec::new(&scenario, None).with_context(|| entry.name)?;
    let recording = dir.join(format!("{}.rrd", entry.name));
    let sample_dt = spec.sim().sample_dt();
    let kind = match entry.name {
        "fig03b_torque" => SeriesKind::TorqueOnBit,
        n if n.starts_with("fig07") => SeriesKind::Psi,
        _ => SeriesKind::OrbitRadiusMm,
    };
    let mut taps = Taps::new(
        RunStats::new(sample_dt),
        RunRecorder::create(&recording, &spec, &Live::None)?,
        spec.sim().samples() + 1,
        sample_dt,
        spec.rig().natural_frequencies().lateral,
        kind,
    );
    let chunk = ((0.2 / sample_dt).round() as usize).max(1);
    let output = twin::Simulator::from_spec(spec.clone())
        .and_then(|sim| sim.run_streaming(chunk, &mut taps))
        .with_context(|| entry.name)?;
    if let Some(e) = taps.error.take() {
        return Err(anyhow::Error::new(e).context(entry.name));
    }
    let summary = taps.stats.summary(&spec, &output);
    if let Some(recorder) = taps.recorder.take() {
        recorder
            .finish(&taps.stats, &summary)
            .and_then(|file| file.commit())
            .with_context(|| entry.name)?;
    }
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(recording.with_extension("json"), json)
        .with_context(|| format!("cannot write the summary of {}", entry.name))?;
    let analysis = if entry.name.contains("nwsst") {
        let analysis = nwsst_of(&taps.tail, spec.sim().sample_time(1), entry.name)?;
        twin_recording::analysis::write_analysis_recording(
            &dir.join(format!("{}.analysis.rrd", entry.name)),
            &analysis,
        )?;
        Some(analysis)
    } else {
        None
    };
    let spectra = taps.stats.spectra().ok();
    Ok(Run {
        entry,
        spec,
        taps,
        spectra,
        summary,
        analysis,
    })
}

/// The paper's NWSST pipeline (`twin_signal::analyze`) on the disc's X and Y over the last 2 s of a run.
fn nwsst_of(tail: &taps::Tail, dt: f64, name: &str) -> Result<twin_signal::analyze::Analysis> {
    let last = tail.time.back().copied().unwrap_or(0.0);
    let k0 = tail.time.partition_point(|&t| t < last - 2.0);
    let from = |v: &std::collections::VecDeque<f64>| v.range(k0..).copied().collect::<Vec<f64>>();
    let time = from(&tail.time);
    let record = twin_signal::probes::ProbeRecord {
        time,
        x: from(&tail.x),
        y: from(&tail.y),
        z: None,
        speed_rad_s: Some(from(&tail.phi_rate)),
        dt,
    };
    Ok(twin_signal::analyze::analyze(&record, name)?)
}

/// Runs the whole suite on `jobs` threads, writing the recordings into `dir`.
pub fn run_all(dir: &Path, jobs: usize, quick: bool) -> Result<Vec<Run>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("cannot start the worker threads")?;
    pool.install(|| {
        ENTRIES
            .par_iter()
            .map(|e| run_entry(e, quick, dir))
            .collect::<Result<Vec<Run>>>()
    })
}

impl Run {
    /// The tail's indices of the run's last quarter (samples `3n/4..n`).
    pub fn quarter(&self) -> std::ops::Range<usize> {
        let n = self.taps.samples();
        let len = self.taps.tail.time.len();
        len.saturating_sub(n - 3 * n / 4)..len
    }
}

fn svg_name(run: &Run, what: &str) -> String {
    format!("plots/{}_{what}.svg", run.entry.name)
}

/// The plots of one run: its orbit (X–Y in mm) and the spectrum of X over its end.
fn plots(dir: &Path, run: &Run) -> Result<Vec<(String, String)>> {
    let taps = &run.taps;
    let mut out = Vec::new();
    let quarter = run.quarter();
    let orbit = Curve {
        label: "disc centre, last quarter".into(),
        points: taps
            .tail
            .x
            .range(quarter.clone())
            .zip(taps.tail.y.range(quarter))
            .map(|(x, y)| (x * 1e3, Some(y * 1e3)))
            .collect(),
    };
    let name = svg_name(run, "orbit");
    plot::line_plot(
        &dir.join(&name),
        &format!("{}: orbit over the last quarter", run.entry.name),
        "X [mm]",
        "Y [mm]",
        &[orbit],
    )?;
    out.push(("orbit".into(), name));
    if let Some(spectra) = &run.spectra {
        let spec = &spectra.x;
        let points: Vec<(f64, Option<f64>)> = spec
            .freq_hz
            .iter()
            .zip(&spec.amplitude)
            .filter(|(f, _)| **f <= 250.0)
            .map(|(&f, &a)| (f, Some(a * 1e3)))
            .collect();
        let name = svg_name(run, "spectrum");
        plot::line_plot(
            &dir.join(&name),
            &format!("{}: amplitude spectrum of X", run.entry.name),
            "f [Hz]",
            "amplitude [mm]",
            &[Curve {
                label: "X".into(),
                points,
            }],
        )?;
        out.push(("spectrum".into(), name));
    }
    let series = |label: &str| Curve {
        label: label.into(),
        points: taps.series.iter().map(|&(t, v)| (t, Some(v))).collect(),
    };
    if let Some(a) = &run.analysis {
        let img = twin_recording::analysis::tf_image(a);
        let w = &a.nwsst.wsst;
        let (f0, f1) = (
            w.freqs_hz.first().copied().unwrap_or(1.0),
            w.freqs_hz.last().copied().unwrap_or(2.0),
        );
        let (t0, t1) = (
            a.time.first().copied().unwrap_or(0.0),
            a.time.last().copied().unwrap_or(1.0),
        );
        let name = svg_name(run, "nwsst");
        plot::image_plot(
            &dir.join(&name),
            &format!(
                "{}: NWSST of X, |T| in dB re its maximum (−{} dB black to 0 dB yellow)",
                run.entry.name,
                twin_recording::analysis::DB_RANGE
            ),
            "t [s]",
            "f [Hz]",
            (t0.min(f64::MAX), t1.max(t0 + 1e-9)),
            (f0.min(f1), f1.max(f0 * 1.0001)),
            &img.rgb,
            (img.width, img.height),
            4,
        )?;
        out.push(("nwsst".into(), name));
    }
    let extra = match run.entry.name {
        "fig03b_torque" => Some(("torque", "torque on bit [N m]", series("TOB"))),
        n if n.starts_with("fig07") => Some(("psi", "ψ [rad]", series("ψ"))),
        _ => Some(("orbit_radius", "orbit radius [mm]", series("√(X² + Y²)"))),
    };
    if let Some((what, y_label, curve)) = extra {
        let name = svg_name(run, what);
        plot::line_plot(
            &dir.join(&name),
            &format!("{}: {y_label}", run.entry.name),
            "t [s]",
            y_label,
            &[curve],
        )?;
        out.push((what.into(), name));
    }
    Ok(out)
}

/// Writes `REPORT.md`, its plots under `plots/`, Figure 6 and `suite.json` (the claims) into `dir`.
pub fn write_report(dir: &Path, runs: &[Run], claims: &[Claim], quick: bool) -> Result<PathBuf> {
    std::fs::create_dir_all(dir.join("plots"))
        .with_context(|| format!("cannot create {}", dir.join("plots").display()))?;
    let mut md = String::new();
    let commit = twin_recording::GIT_COMMIT;
    writeln!(md, "# Reproduction report\n")?;
    writeln!(
        md,
        "`rig suite{}` — twin {} (commit `{commit}`). Each run's recording and summary lie beside this \
         file; open one with `rerun {}/<name>.rrd`.\n",
        if quick { " --quick" } else { "" },
        env!("CARGO_PKG_VERSION"),
        dir.display()
    )?;
    if quick {
        writeln!(
            md,
            "Quick variant: every time of every scenario scaled by {QUICK}; the figures are coarser than the full run's.\n"
        )?;
    }
    writeln!(md, "## The paper against the twin\n")?;
    writeln!(
        md,
        "| figure | the paper | the twin | verdict | why |\n|---|---|---|---|---|"
    )?;
    for c in claims {
        writeln!(
            md,
            "| {} | {} | {} | **{}** | {} |",
            c.figure,
            c.paper,
            c.twin,
            c.verdict.word(),
            c.why
        )?;
    }
    // Figure 6 (no run: the closed form).
    use twin::fluid::hydro;
    let band = hydro::DEFAULT_BAND;
    for (name, table) in [
        ("fig6a", hydro::figure6_a(201, 10, band)?),
        ("fig6b", hydro::figure6_b(201, 10, band)?),
    ] {
        let curves: Vec<Curve> = table
            .curve_labels
            .iter()
            .enumerate()
            .map(|(j, label)| Curve {
                label: label.clone(),
                points: table.rows.iter().map(|r| (r.x, r.y[j])).collect(),
            })
            .collect();
        plot::write_csv(
            &dir.join(format!("plots/{name}.csv")),
            &table.x_label,
            &curves,
        )?;
        plot::line_plot(
            &dir.join(format!("plots/{name}.svg")),
            &format!("{name}: F_X/(ρgX0W²), eq 36–37 with 10 modes"),
            &table.x_label,
            &table.y_label,
            &curves,
        )?;
    }
    writeln!(
        md,
        "\n## Fig. 6: the hydrodynamic force\n\nEq 36–37 with the sum over 10 modes (the printed equations keep \
         one term); points within {band}·ω_n of a resonance are left out.\n\n![](plots/fig6a.svg)\n![](plots/fig6b.svg)\n"
    )?;
    writeln!(md, "## The runs\n")?;
    writeln!(
        md,
        "| run | figure | model | simulated | real-time factor | largest orbit | contact | completed |\n|---|---|---|---|---|---|---|---|"
    )?;
    for r in runs {
        let s = &r.summary;
        writeln!(
            md,
            "| [{}]({}.rrd) | {} | {} | {:.2} s | {:.1} | {:.4} mm at {:.2} s | {:.2} % | {} |",
            r.entry.name,
            r.entry.name,
            r.entry.figure,
            s.model,
            s.duration_s,
            s.real_time_factor,
            s.max_orbit_radius_m * 1e3,
            s.max_orbit_radius_at_s,
            100.0 * s.contact_fraction,
            if s.completed { "yes" } else { "**no**" }
        )?;
    }
    for r in runs {
        writeln!(
            md,
            "\n### {} ({})\n\n{}\n",
            r.entry.name,
            r.entry.figure,
            r.spec
                .scenario_text()
                .lines()
                .take_while(|l| l.starts_with('#'))
                .map(|l| l.trim_start_matches('#').trim())
                .collect::<Vec<_>>()
                .join(" ")
        )?;
        for (_, file) in plots(dir, r)? {
            writeln!(md, "![]({file})")?;
        }
    }
    let report = dir.join("REPORT.md");
    std::fs::write(&report, md).with_context(|| format!("cannot write {}", report.display()))?;
    std::fs::write(
        dir.join("suite.json"),
        serde_json::to_string_pretty(claims)?,
    )
    .context("cannot write suite.json")?;
    Ok(report)
}
