//! `rig calibrate` end to end on synthetic records made by the twin itself with known parameters:
//! the bench run up through its first critical speed, the probes seeing the disc centre with a
//! constant offset and white noise at 30 dB and 10 dB SNR.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Output};

fn rig(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rig"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("rig starts")
}

/// The "true" rig: the bench with K0 × 1.12, ζ = 0.04 and a 25 mm imbalance radius, run up
/// 0 → 1600 rpm in 6 s and held to 8 s, sampled at 2 kHz.
const TRUTH: &str = "preset = \"bench\"\n[shaft]\nlateral_stiffness = 30000.0\n\
                     [damping]\nlateral_ratio = 0.04\n[imbalance]\nradius = 0.025\nangle = 0.7\n\
                     [drive]\nprofile = \"ramp\"\nfrom_rpm = 0.0\nto_rpm = 1600.0\nstart = 0.0\nend = 6.0\n\
                     [simulation]\nduration = 8.0\ndt = 1e-4\nsample_dt = 5e-4\n";

/// A deterministic standard normal stream (xorshift64* and Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Writes the truth's record with noise at `snr_db` and a probe offset, and returns the truth.
fn record(dir: &Path, snr_db: f64) -> twin::RunSpec {
    record_of(dir, TRUTH, snr_db)
}

fn record_of(dir: &Path, truth: &str, snr_db: f64) -> twin::RunSpec {
    record_with(dir, truth, snr_db, 0.0)
}

/// The record with a forward once-per-revolution probe run-out of amplitude `runout` \[m\].
fn record_with(dir: &Path, truth: &str, snr_db: f64, runout: f64) -> twin::RunSpec {
    let scenario = twin::Scenario::from_toml(truth, "truth.toml", "truth").unwrap();
    let spec = twin::RunSpec::new(&scenario, None).unwrap();
    let out = twin::sim::run(&spec, &mut |_| {}).unwrap();
    let s = &out.signals;
    let rms = (s.x.iter().chain(&s.y).map(|v| v * v).sum::<f64>() / (2 * s.len()) as f64).sqrt();
    let sigma = rms / 10f64.powf(snr_db / 20.0);
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let mut csv = String::from("time,x,y,speed_rad_s\n");
    for k in 0..s.len() {
        writeln!(
            csv,
            "{:e},{:e},{:e},{:e}",
            s.time[k],
            s.x[k] + 20e-6 + runout * (s.phi[k] + 1.0).cos() + sigma * noise.normal(),
            s.y[k] - 10e-6 + runout * (s.phi[k] + 1.0).sin() + sigma * noise.normal(),
            s.theta_rate[k]
        )
        .unwrap();
    }
    std::fs::write(dir.join("probes.csv"), csv).unwrap();
    std::fs::write(
        dir.join("base.toml"),
        "preset = \"bench\"\n[drive]\nprofile = \"ramp\"\nfrom_rpm = 0.0\nto_rpm = 1600.0\nstart = 0.0\nend = 6.0\n\
         [simulation]\nduration = 8.0\ndt = 1e-4\nsample_dt = 5e-4\n",
    )
    .unwrap();
    spec
}

/// K0, the damping and the unbalance come back within 2 % at 30 dB and 5 % at 10 dB; the
/// calibrated scenario validates and reruns close to the record; an ill-posed request is refused.
#[test]
fn calibrate_recovers_the_twins_parameters() {
    for (snr, tol) in [(30.0, 0.02), (10.0, 0.05)] {
        let dir = tempfile::tempdir().unwrap();
        let truth = record(dir.path(), snr);
        let o = rig(
            &[
                "calibrate",
                "probes.csv",
                "--scenario",
                "base.toml",
                "--out",
                "cal.toml",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        println!("{snr} dB:\n{}", String::from_utf8_lossy(&o.stdout));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("cal.json")).unwrap())
                .unwrap();
        assert_recovered(&report, &truth, tol, &format!("{snr} dB"));
        let p = truth.rig().params();
        let rms = report["rerun_relative_rms"].as_f64().unwrap();
        assert!(
            rms < if snr > 20.0 { 0.05 } else { 0.35 },
            "rerun RMS {rms}"
        );
        // The calibrated scenario is a valid scenario carrying the fitted stiffness.
        let text = std::fs::read_to_string(dir.path().join("cal.toml")).unwrap();
        let cal = twin::Scenario::from_toml(&text, "cal.toml", "cal").unwrap();
        let k0 = cal.rig.shaft.lateral_stiffness;
        assert!((k0 / p.shaft.lateral_stiffness - 1.0).abs() < tol, "{k0}");
        assert!(dir.path().join("cal.rrd").exists());
    }
    // Mass and stiffness (and everything else) from one record with nothing known: refused.
    let dir = tempfile::tempdir().unwrap();
    record(dir.path(), 30.0);
    let o = rig(
        &[
            "calibrate",
            "probes.csv",
            "--scenario",
            "base.toml",
            "--fit",
            "k0,damping,added_mass,unbalance",
            "--out",
            "x.toml",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("cannot be identified"), "{msg}");
    assert!(!dir.path().join("x.toml").exists());
    // A casing asked of a record that never touches it (5 mm of clearance): refused, not
    // invented (before: δ = 1.3 mm and a K_s of 1e-4 of the shaft's from the noise).
    let o = rig(
        &[
            "calibrate",
            "probes.csv",
            "--scenario",
            "base.toml",
            "--fit",
            "k0,damping,unbalance,clearance",
            "--out",
            "y.toml",
        ],
        dir.path(),
    );
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{msg}{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        msg.contains("no contact in the record: the casing cannot be identified"),
        "{msg}"
    );
    assert_eq!(msg.trim().lines().count(), 1, "{msg}");
    assert!(!dir.path().join("y.toml").exists());
}

/// Asserts that the report's stiffness, damping and unbalance are within `tol` of the truth's.
fn assert_recovered(report: &serde_json::Value, truth: &twin::RunSpec, tol: f64, label: &str) {
    let e = &report["equation_error"];
    let rig = &truth.rig();
    let p = rig.params();
    for (name, key, want) in [
        ("stiffness", "stiffness_n_per_m", rig.lateral_stiffness(0.0)),
        ("damping", "damping_n_s_per_m", rig.lateral_damping()),
        (
            "unbalance",
            "unbalance_kg_m",
            p.imbalance.mass * p.imbalance.radius,
        ),
    ] {
        let got = e[key][0].as_f64().unwrap();
        let err = got / want - 1.0;
        println!(
            "  {label} {name}: {got:.6e} (truth {want:.6e}), error {:+.3} %",
            100.0 * err
        );
        assert!(err.abs() < tol, "{label} {name}: {err}");
    }
}

fn run_fit(dir: &Path, fit: &str) -> serde_json::Value {
    let o = rig(
        &[
            "calibrate",
            "probes.csv",
            "--scenario",
            "base.toml",
            "--fit",
            fit,
            "--out",
            "cal.toml",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!("{}", String::from_utf8_lossy(&o.stdout));
    serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap()
}

/// The added mass of the submerged disc (the truth in water, the base scenario in air) comes back
/// within 2 % at 30 dB and 5 % at 10 dB with the stiffness known.
#[test]
fn calibrate_recovers_the_added_mass() {
    for (snr, tol) in [(30.0, 0.02), (10.0, 0.05)] {
        let dir = tempfile::tempdir().unwrap();
        let truth = format!(
            "{TRUTH}[tank]\nheight = 0.5\n[fluid]\nmedium = \"water\"\nmodel = \"confined\"\nlevel = 0.35\n"
        );
        let spec = record_of(dir.path(), &truth, snr);
        // The base knows the truth's stiffness: only the mass, the damping and the unbalance are free.
        std::fs::write(
            dir.path().join("base.toml"),
            "preset = \"bench\"\n[shaft]\nlateral_stiffness = 30000.0\n[drive]\nprofile = \"ramp\"\nfrom_rpm = 0.0\n\
             to_rpm = 1600.0\nstart = 0.0\nend = 6.0\n[simulation]\nduration = 8.0\ndt = 1e-4\nsample_dt = 5e-4\n",
        )
        .unwrap();
        let report = run_fit(dir.path(), "added_mass,damping,unbalance");
        let mass = report["equation_error"]["mass_kg"][0].as_f64().unwrap();
        let m_a = mass - spec.rig().moving_mass();
        let want = spec.rig().lateral_added_mass();
        println!(
            "{snr} dB: added mass {m_a:.6} kg (truth {want:.6} kg), error {:+.2} %",
            100.0 * (m_a / want - 1.0)
        );
        assert!((m_a / want - 1.0).abs() < tol, "{snr} dB: {m_a} vs {want}");
    }
}

/// A soft casing (K_s = 2e5 N/m) at 0.5 mm that the run-up touches: the clearance comes back
/// within 2 µm and the contact stiffness within 5 % at 30 dB.
#[test]
fn calibrate_recovers_the_casing_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let truth = format!(
        "{TRUTH}[casing]\nclearance = 5e-4\n[casing.contact]\nstiffness = 2e5\nfriction = 0.0\n"
    );
    let spec = record_of(dir.path(), &truth, 30.0);
    let s = twin::sim::run(&spec, &mut |_| {}).unwrap();
    assert!(
        s.signals.casing.contact_fraction() > 0.01,
        "the truth must touch"
    );
    let report = run_fit(dir.path(), "k0,damping,unbalance,clearance");
    let c = &report["casing"];
    let (delta, ks) = (
        c["clearance_m"][0].as_f64().unwrap(),
        c["stiffness_n_per_m"][0].as_f64().unwrap(),
    );
    println!("δ = {delta:.4e} m (truth 5e-4), K_s = {ks:.4e} N/m (truth 2e5)");
    assert!((delta - 5e-4).abs() < 2e-6, "{delta}");
    assert!((ks / 2e5 - 1.0).abs() < 0.05, "{ks}");
}

/// A 15 µm once-per-revolution probe run-out (a bent target) on top of the offsets: with
/// `--runout`, K0, the damping and the unbalance still come back within 2 % at 30 dB.
#[test]
fn calibrate_with_probe_runout() {
    let dir = tempfile::tempdir().unwrap();
    let spec = record_with(dir.path(), TRUTH, 30.0, 15e-6);
    let o = rig(
        &[
            "calibrate",
            "probes.csv",
            "--scenario",
            "base.toml",
            "--runout",
            "--out",
            "cal.toml",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!("{}", String::from_utf8_lossy(&o.stdout));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cal.json")).unwrap())
            .unwrap();
    assert_recovered(&report, &spec, 0.02, "30 dB with run-out");
}

/// The same record with Unix-epoch times printed to 1 µs, `;`-separated, cut by `--to`: the
/// times are resampled (the report says so), and the fit recovers K0, the damping and the
/// unbalance within 2 % as from the plain file; a reversed range is refused with exit code 2.
#[test]
fn calibrate_reads_epoch_times_and_a_time_range() {
    let dir = tempfile::tempdir().unwrap();
    let truth = record(dir.path(), 30.0);
    let plain = std::fs::read_to_string(dir.path().join("probes.csv")).unwrap();
    let mut epoch = String::from("time;x;y;speed_rad_s\n");
    for line in plain.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let t: f64 = cells[0].parse().unwrap();
        writeln!(epoch, "{:.6};{}", 1.7e9 + t, cells[1..].join(";")).unwrap();
    }
    std::fs::write(dir.path().join("epoch.csv"), epoch).unwrap();
    let o = rig(
        &[
            "calibrate",
            "epoch.csv",
            "--scenario",
            "base.toml",
            "--to",
            "1700000007.5",
            "--out",
            "cal.toml",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("resampled"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cal.json")).unwrap())
            .unwrap();
    assert_eq!(report["input"]["resampled"], true);
    assert_eq!(report["input"]["separator"], "semicolon");
    let origin = report["time_origin_s"].as_f64().unwrap();
    assert!((origin - 1.7e9).abs() < 1e-6, "{origin}");
    assert_recovered(&report, &truth, 0.02, "epoch");
    let o = rig(
        &[
            "calibrate",
            "epoch.csv",
            "--scenario",
            "base.toml",
            "--from",
            "1700000005",
            "--to",
            "1700000004",
            "--out",
            "bad.toml",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("epoch.csv") && e.contains("--to = 1700000004"),
        "{e}"
    );
    assert!(!dir.path().join("bad.toml").exists() && !dir.path().join("bad.json").exists());
}

/// `rig calibrate` reads its CSV as a stream (a scan and a pass per sum); the library's fit of the
/// same file read whole into memory gives the same estimates and standard errors.
#[test]
fn calibrate_streams_the_file_and_fits_as_the_record_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    record(dir.path(), 30.0);
    let report = run_fit(dir.path(), "k0,damping,unbalance");
    let (rec, _) = twin_signal::probes::ProbeRecord::read(
        twin_signal::probes::Source::File(&dir.path().join("probes.csv")),
        twin_signal::probes::TimeRange::default(),
    )
    .unwrap();
    let base = std::fs::read_to_string(dir.path().join("base.toml")).unwrap();
    let base = twin::Scenario::from_toml(&base, "base.toml", "base").unwrap();
    let mass = twin::RunSpec::new(&base, None)
        .unwrap()
        .rig()
        .lateral_mass();
    let fit = twin_calibrate::equation_error::fit_equation_error(
        &rec,
        &twin_calibrate::FitSpec::mass_known(mass),
        &Default::default(),
    )
    .unwrap();
    let e = &report["equation_error"];
    let mut worst: f64 = 0.0;
    for (key, value, se) in [
        (
            "stiffness_n_per_m",
            fit.params.stiffness,
            fit.std_errors.stiffness,
        ),
        (
            "damping_n_s_per_m",
            fit.params.damping,
            fit.std_errors.damping,
        ),
        (
            "unbalance_kg_m",
            fit.params.unbalance,
            fit.std_errors.unbalance,
        ),
    ] {
        worst = worst
            .max((e[key][0].as_f64().unwrap() / value - 1.0).abs())
            .max((e[key][1].as_f64().unwrap() / se - 1.0).abs());
    }
    println!("streamed file vs the record in memory: {worst:.1e} relative at most");
    // measured 0
    assert!(worst < 1e-12, "{worst:e}");
}

/// The truth of a record made outside the twin: a Jeffcott rotor
/// (m ẍ + c ẋ + k x = m_u e (φ̇² cos φ + φ̈ sin φ), the same in y) integrated here with RK4 at 10 µs, run up 0 → 1600 rpm in 6 s and
/// held to 8 s: the bench's lumped rotor with k × 1.1, ζ = 0.035 and m_u e = 1.22e-4 kg m (3.2 g
/// at 38 mm: beyond the disc's 37.5 mm if the radius had to carry it). Written to `outside.csv`
/// at 2 kHz with 30 dB of noise; returns the noise-free samples (t, x, y), their RMS radius, the
/// lateral mass and m_u e.
struct Outside {
    truth: Vec<(f64, f64, f64)>,
    rms: f64,
    mass: f64,
    mue: f64,
}

fn outside_record(dir: &std::path::Path) -> Outside {
    let bench = twin::presets::bench();
    let m = bench.disc.mass + bench.imbalance.mass;
    let k = 1.1 * bench.shaft.lateral_stiffness;
    let c = 2.0 * 0.035 * (k * m).sqrt();
    let mue = 1.22e-4;
    let alpha = 1600.0 * std::f64::consts::TAU / 60.0 / 6.0; // rad/s²
    let speed = |t: f64| alpha * t.min(6.0);
    let accel = |t: f64| if t < 6.0 { alpha } else { 0.0 };
    let angle = |t: f64| {
        if t < 6.0 {
            0.5 * alpha * t * t
        } else {
            0.5 * alpha * 36.0 + 6.0 * alpha * (t - 6.0)
        }
    };
    let f = |t: f64, s: [f64; 4]| {
        let (w, a, p) = (speed(t), accel(t), angle(t));
        let fx = mue * (w * w * p.cos() + a * p.sin());
        let fy = mue * (w * w * p.sin() - a * p.cos());
        [
            s[2],
            s[3],
            (fx - c * s[2] - k * s[0]) / m,
            (fy - c * s[3] - k * s[1]) / m,
        ]
    };
    let h = 1e-5;
    let mut s = [0.0f64; 4];
    let mut truth: Vec<(f64, f64, f64)> = Vec::new();
    for i in 0..=800_000u32 {
        let t = i as f64 * h;
        if i % 50 == 0 {
            truth.push((t, s[0], s[1]));
        }
        let k1 = f(t, s);
        let add = |a: [f64; 4], b: [f64; 4], g: f64| std::array::from_fn(|j| a[j] + g * b[j]);
        let k2 = f(t + 0.5 * h, add(s, k1, 0.5 * h));
        let k3 = f(t + 0.5 * h, add(s, k2, 0.5 * h));
        let k4 = f(t + h, add(s, k3, h));
        s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
    }
    let rms =
        (truth.iter().map(|v| v.1 * v.1 + v.2 * v.2).sum::<f64>() / truth.len() as f64).sqrt();
    let sigma = rms / 10f64.powf(30.0 / 20.0) / std::f64::consts::SQRT_2;
    let mut noise = Noise(0x1234_5678_9ABC_DEF1);
    let mut csv = String::from("time,x,y,speed_rad_s\n");
    for &(t, x, y) in &truth {
        let (nx, ny) = (sigma * noise.normal(), sigma * noise.normal());
        writeln!(csv, "{t:e},{:e},{:e},{:e}", x + nx, y + ny, speed(t)).unwrap();
    }
    std::fs::write(dir.join("outside.csv"), csv).unwrap();
    Outside {
        truth,
        rms,
        mass: m,
        mue,
    }
}

/// `rig calibrate outside.csv` (with `range`, e.g. `--from`, `--to`) fitting k0, damping and
/// unbalance on a base that is the bench at constant speed for 1 s (not the record's experiment),
/// into `cal.toml`; prints what it says.
fn calibrate_outside(dir: &std::path::Path, range: &[&str]) {
    std::fs::write(dir.join("base.toml"), "preset = \"bench\"\n").unwrap();
    let mut args = vec!["calibrate", "outside.csv"];
    args.extend_from_slice(range);
    args.extend_from_slice(&[
        "--scenario",
        "base.toml",
        "--fit",
        "k0,damping,unbalance",
        "--out",
        "cal.toml",
    ]);
    let o = rig(&args, dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!("{}", String::from_utf8_lossy(&o.stdout));
}

/// `rig run` of the calibrated scenario `cal.toml` against the noise-free samples `truth` (its
/// rows in order from the first), with the probe offset the calibration reported: relative RMS
/// of the twin's orbit error over the RMS radius `rms`, and the number of rows.
fn rerun_error(dir: &std::path::Path, truth: &[(f64, f64, f64)], rms: f64) -> (f64, usize) {
    let o = rig(
        &[
            "run",
            "cal.toml",
            "--quiet",
            "--out",
            "rerun.rrd",
            "--csv",
            "rerun.csv",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rerun = std::fs::read_to_string(dir.join("rerun.csv")).unwrap();
    let rows: Vec<Vec<f64>> = rerun
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(3).map(|v| v.parse().unwrap()).collect())
        .collect();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    // the offset the fit found (none was put in) is the probes', not the rotor's
    let off = &report["equation_error"]["probe_offset_m"];
    let (ox, oy) = (off[0].as_f64().unwrap(), off[1].as_f64().unwrap());
    let err = (rows
        .iter()
        .zip(truth)
        .map(|(r, t)| (r[1] + ox - t.1).powi(2) + (r[2] + oy - t.2).powi(2))
        .sum::<f64>()
        / rows.len().min(truth.len()) as f64)
        .sqrt();
    (err / rms, rows.len())
}

/// The record of [`outside_record`]. The calibrated scenario takes the record's speed profile,
/// duration and sample rate, so that `rig run` of it is the recorded experiment; the imbalance
/// goes back as a mass at the base's radius.
#[test]
fn the_calibrated_scenario_replays_a_record_made_outside_the_twin() {
    let dir = tempfile::tempdir().unwrap();
    let bench = twin::presets::bench();
    let Outside {
        truth,
        rms,
        mass: m,
        mue,
    } = outside_record(dir.path());
    calibrate_outside(dir.path(), &[]);
    let text = std::fs::read_to_string(dir.path().join("cal.toml")).unwrap();
    let cal = twin::Scenario::from_toml(&text, "cal.toml", "cal").unwrap();
    // the imbalance at the base's radius, M + m_u the fitted lateral mass
    assert_eq!(cal.rig.imbalance.radius, bench.imbalance.radius);
    let fitted_mue = cal.rig.imbalance.mass * cal.rig.imbalance.radius;
    // measured 1.22e-4 → 1.21977e-4 (−1.9e-4)
    assert!((fitted_mue / mue - 1.0).abs() < 2e-3, "{fitted_mue}");
    assert!(
        ((cal.rig.disc.mass + cal.rig.imbalance.mass) / m - 1.0).abs() < 1e-12,
        "{}",
        cal.rig.disc.mass
    );
    // rig run of the calibrated scenario is the recorded experiment
    let (relative, rows) = rerun_error(dir.path(), &truth, rms);
    assert_eq!(rows, truth.len());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cal.json")).unwrap())
            .unwrap();
    let in_command = report["rerun_relative_rms"].as_f64().unwrap();
    println!(
        "rig run of the calibrated scenario against the noise-free record: relative RMS {relative:.4e}; \
         against the noisy record (in rig calibrate): {in_command:.4e}; noise {:.4e}",
        10f64.powf(-30.0 / 20.0)
    );
    // measured 5.4e-3 against the noise-free record, and 0.0321 against the noisy one, whose
    // noise alone is 0.0316 (the base scenario's own drive, 1600 rpm for 1 s, gave 2.04)
    assert!(relative < 0.02, "{relative}");
    assert!(in_command < 0.036, "{in_command}");
}

/// A window of the same record that starts in motion (4.0–5.5 s: the orbit growing towards the
/// critical speed, 0.5 mm across): the calibrated scenario starts from the record's state at the
/// window's first sample (X, Y and their rates: the free response of the fitted mode that makes
/// up the difference between the record and the twin from rest over the first 0.59 s), so the
/// rerun follows the record from the start instead of ringing in from rest.
#[test]
fn the_calibrated_scenario_starts_from_the_records_state() {
    let dir = tempfile::tempdir().unwrap();
    let Outside { truth, .. } = outside_record(dir.path());
    calibrate_outside(dir.path(), &["--from", "4.0", "--to", "5.5"]);
    let window: Vec<(f64, f64, f64)> = truth
        .iter()
        .copied()
        .filter(|v| v.0 >= 4.0 - 1e-9 && v.0 <= 5.5 + 1e-9)
        .collect();
    let rms =
        (window.iter().map(|v| v.1 * v.1 + v.2 * v.2).sum::<f64>() / window.len() as f64).sqrt();
    let text = std::fs::read_to_string(dir.path().join("cal.toml")).unwrap();
    let cal = twin::Scenario::from_toml(&text, "cal.toml", "cal").unwrap();
    let start = cal.simulation.initial;
    let (relative, rows) = rerun_error(dir.path(), &window, rms);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cal.json")).unwrap())
            .unwrap();
    let in_command = report["rerun_relative_rms"].as_f64().unwrap();
    println!(
        "window 4.0–5.5 s: initial X {:.4e} m, Y {:.4e} m, Ẋ {:.4e} m/s, Ẏ {:.4e} m/s (record {:.4e}, {:.4e}); \
         rerun against the noise-free record: relative RMS {relative:.4e} over {rows} rows; \
         against the noisy record: {in_command:.4e}",
        start.x, start.y, start.vx, start.vy, window[0].1, window[0].2
    );
    assert!(rows + 1 >= window.len(), "{rows} rows");
    // measured: X and Y 0.3 % and 1.0 % off the noise-free record's first sample; the rerun
    // 6.26e-3 of the window's RMS from the noise-free record, 2.03e-2 from the noisy one (from
    // rest, before: 4.80e-2 and 5.17e-2)
    let scale = window[0].1.hypot(window[0].2);
    assert!((start.x - window[0].1).abs() < 0.02 * scale, "{}", start.x);
    assert!((start.y - window[0].2).abs() < 0.02 * scale, "{}", start.y);
    assert!(relative < 0.03, "{relative}");
    assert!(in_command < 0.03, "{in_command}");
}
