//! The `rig` command end to end: the default run, bad input, divergence.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use std::f64::consts::PI;
use std::path::Path;
use std::process::{Command, Output};

fn rig(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rig"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("rig starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn default_run_writes_recording_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let o = rig(&["run", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let rec = dir.path().join("recordings/default.rrd");
    let json = dir.path().join("recordings/default.json");
    assert!(std::fs::metadata(&rec).unwrap().len() > 100_000);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    for key in [
        "scenario",
        "model",
        "duration_s",
        "dt_s",
        "steps",
        "wall_s",
        "real_time_factor",
        "max_orbit_radius_m",
        "dominant_frequencies_hz",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["scenario"], "default");
    assert_eq!(v["model"], "multibody");
    assert_eq!(v["steps"], 80_000);
    // After the run-up the disc whirls at 1X = 1600 rpm = 26.667 Hz: the strongest line.
    let f = v["dominant_frequencies_hz"][0].as_f64().unwrap();
    assert!((f - 1600.0 / 60.0).abs() < 0.05, "dominant line {f} Hz");
    assert_eq!(
        files_in(&dir.path().join("recordings")),
        ["default.json", "default.rrd"]
    );
}

/// Each bad input: exit code 2, one clear message naming the field, and no file written.
#[test]
fn bad_input_is_refused_with_exit_code_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 23] = [
        ("not_toml.toml", "preset = \n", &["not valid TOML"]),
        ("unknown_key.toml", "preset = \"bench\"\n[disc]\nmas = 1.0\n", &["disc", "mas"]),
        ("unknown_preset.toml", "preset = \"lab\"\n", &["preset", "lab", "paper, bench"]),
        ("negative_mass.toml", "preset = \"bench\"\n[disc]\nmass = -1.0\n", &["disc.mass", "-1", "> 0"]),
        ("nan_stiffness.toml", "preset = \"bench\"\n[shaft]\nlateral_stiffness = nan\n", &["shaft.lateral_stiffness", "NaN"]),
        ("zero_clearance.toml", "preset = \"paper\"\n[casing]\nclearance = 0.0\n", &["casing.clearance", "> 0"]),
        ("coarse_dt.toml", "preset = \"bench\"\n[simulation]\ndt = 5e-3\n", &["simulation.dt", "rock contact", "ω·dt"]),
        ("ramp_backwards.toml", "preset = \"bench\"\n[drive]\nprofile = \"ramp\"\nfrom_rpm = 0.0\nto_rpm = 100.0\nstart = 2.0\nend = 1.0\n", &["drive.end", "drive.start"]),
        ("bad_drive.toml", "preset = \"bench\"\n[drive]\nprofile = \"warp\"\n", &["drive", "warp"]),
        // The field the scenario wrote is named, not a field it fed.
        ("stiff_shaft.toml", "preset = \"bench\"\n[shaft]\nlateral_stiffness = 1e10\n", &["simulation.dt", "(shaft.lateral_stiffness)"]),
        ("stiff_axial.toml", "preset = \"bench\"\n[shaft]\naxial_stiffness = 1e12\n", &["simulation.dt", "(shaft.axial_stiffness)"]),
        ("small_tank.toml", "preset = \"bench\"\n[tank]\nwidth = 0.001\n", &["`tank.width` = 0.001 m", "must fit in the tank"]),
        ("huge_disc.toml", "preset = \"bench\"\n[disc]\nradius = 1e308\n", &["`disc.radius` = 1e308 m", "disc.mass"]),
        ("disc_outside.toml", "preset = \"bench\"\n[disc]\nheight = 0.7\n", &["`disc.height` = 0.7 m", "between the supports"]),
        ("bore_too_wide.toml", "preset = \"bench\"\n[disc]\nbore_diameter = 0.075\n", &["`disc.bore_diameter` = 0.075 m", "outer diameter", "0.075 m"]),
        ("bore_negative.toml", "preset = \"bench\"\n[disc]\nbore_diameter = -0.01\nmass = 1.3\npolar_inertia = 8e-4\n", &["`disc.bore_diameter` = -0.01 m", "0 (solid)"]),
        ("bearing_negative.toml", "preset = \"bench\"\n[shaft]\nbearing_stiffness = -1e7\n", &["`shaft.bearing_stiffness` = -1e7 N/m", "allowed 1 to 1e12 N/m"]),
        ("top_bearing_huge.toml", "preset = \"bench\"\n[shaft]\ntop_bearing_stiffness = 1e300\n", &["`shaft.top_bearing_stiffness` = 1e300 N/m", "allowed 1 to 1e12 N/m", "rigid already"]),
        ("bearing_y_free.toml", "preset = \"bench\"\n[shaft]\nbearing_stiffness_y = 0.0\n", &["`shaft.bearing_stiffness_y` = 0 N/m", "free", "swings as a rigid body"]),
        ("top_bearing_zero.toml", "preset = \"bench\"\n[shaft]\ntop_bearing_stiffness = 0.0\n", &["`shaft.top_bearing_stiffness` = 0 N/m", "free"]),
        ("top_bearing_y_alone.toml", "preset = \"bench\"\n[shaft]\ntop_bearing_stiffness_y = 1e8\n", &["`shaft.top_bearing_stiffness_y` = 1e8 N/m", "needs shaft.top_bearing_stiffness"]),
        ("bearing_damping_negative.toml", "preset = \"bench\"\n[shaft]\nbearing_damping_y = -5.0\n", &["`shaft.bearing_damping_y` = -5 N s/m", "≥ 0"]),
        ("top_damping_alone.toml", "preset = \"bench\"\n[shaft]\ntop_bearing_damping = 20.0\n", &["`shaft.top_bearing_damping` = 20 N s/m", "needs shaft.top_bearing_stiffness"]),
    ];
    // ... and not the downstream ones (before: casing.contact.stiffness, bit.rock_stiffness,
    // casing.clearance, `disc.mass` = inf, shaft.torsional_stiffness < 0)
    let not_named = [
        ("stiff_shaft.toml", "(casing.contact.stiffness)"),
        ("stiff_axial.toml", "(bit.rock_stiffness)"),
        ("small_tank.toml", "casing.clearance"),
        ("huge_disc.toml", "`disc.mass`"),
        ("disc_outside.toml", "torsional_stiffness"),
    ];
    for (name, text, needles) in cases {
        std::fs::write(dir.path().join(name), text).unwrap();
        let out_dir = dir.path().join(format!("out_{name}"));
        std::fs::create_dir(&out_dir).unwrap();
        let out = out_dir.join("run.rrd");
        let o = rig(
            &["run", name, "--out", out.to_str().unwrap(), "--quiet"],
            dir.path(),
        );
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {msg}");
        for needle in needles {
            assert!(msg.contains(needle), "{name}: «{msg}» lacks «{needle}»");
        }
        for (case, absent) in not_named {
            assert!(
                case != name || !msg.contains(absent),
                "{name}: «{msg}» names «{absent}»"
            );
        }
        // numbers in 6 significant digits: no 309-digit 1e308
        assert!(msg.len() < 400, "{name}: {msg}");
        assert_eq!(
            msg.trim().lines().count(),
            1,
            "{name}: one line expected: {msg}"
        );
        assert!(
            files_in(&out_dir).is_empty(),
            "{name} left {:?}",
            files_in(&out_dir)
        );
    }
    let o = rig(&["run", "missing.toml"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.toml"), "{}", stderr(&o));
    let o = rig(
        &["run", "--out", "/nonexistent-dir/run.rrd", "--quiet"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("/nonexistent-dir/run.rrd"),
        "{}",
        stderr(&o)
    );
    let o = rig(&["run", "--model", "fem"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    // An output path that is a directory is refused before the run, and left as it was.
    let taken = dir.path().join("taken.rrd");
    std::fs::create_dir(&taken).unwrap();
    let o = rig(&["run", "--out", "taken.rrd", "--quiet"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("taken.rrd") && stderr(&o).contains("is a directory"),
        "{}",
        stderr(&o)
    );
    assert!(files_in(&taken).is_empty());
    assert!(!dir.path().join("taken.json").exists());
}

/// Two runs writing the same recording at once each write their own temporary: both finish,
/// and the recording and its summary are whole (the summary parses, the recording's name is
/// there and no temporary is left).
#[test]
fn two_runs_with_the_same_out_both_finish_and_leave_whole_files() {
    let dir = tempfile::tempdir().unwrap();
    let text = "preset = \"bench\"\n[simulation]\nduration = 0.5\n";
    std::fs::write(dir.path().join("short.toml"), text).unwrap();
    let exe = env!("CARGO_BIN_EXE_rig");
    let spawn = || {
        std::process::Command::new(exe)
            .args(["run", "short.toml", "--out", "same.rrd", "--quiet"])
            .current_dir(dir.path())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    for child in [a, b] {
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("same.json")).unwrap())
            .unwrap();
    assert_eq!(json["completed"], serde_json::Value::Bool(true));
    // The recording decodes to its end with Rerun's own decoder.
    let file = std::fs::File::open(dir.path().join("same.rrd")).unwrap();
    let mut messages = 0usize;
    for msg in re_log_encoding::rrd::DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let _ = msg.expect("the recording decodes");
        messages += 1;
    }
    assert!(messages > 10, "{messages} messages");
    let left: Vec<String> = files_in(dir.path())
        .into_iter()
        .filter(|f| f.ends_with(".partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A run that diverges stops with a clear error (exit 1) and still closes its recording.
#[test]
fn divergence_stops_and_closes_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let text = "preset = \"bench\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 1330.0\n\
                [simulation]\nduration = 3.0\nmax_displacement = 1e-4\n";
    std::fs::write(dir.path().join("runaway.toml"), text).unwrap();
    let o = rig(
        &["run", "runaway.toml", "--out", "runaway.rrd", "--quiet"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("diverged") && stderr(&o).contains("max_displacement"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        files_in(dir.path()),
        ["runaway.json", "runaway.rrd", "runaway.toml"]
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("runaway.json")).unwrap())
            .unwrap();
    assert_eq!(v["completed"], false);
    assert!(v["duration_s"].as_f64().unwrap() < 3.0);
}

#[test]
fn preset_prints_a_scenario_that_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["paper", "bench"] {
        let o = rig(&["preset", name], dir.path());
        assert!(o.status.success());
        let text = String::from_utf8(o.stdout).unwrap();
        let s = twin::Scenario::from_toml(&text, "preset output", name).unwrap();
        assert_eq!(s.rig, twin::presets::preset(name).unwrap());
        // every field with its unit and meaning; the bench's lumped quantities derived
        // (commented out, so that a copy whose shaft changes derives them again)
        let fields: Vec<&str> = text
            .lines()
            .filter(|l| l.contains(" = ") && !l.starts_with("preset") && !l.starts_with("# Preset"))
            .collect();
        assert!(fields.len() >= 76, "{}", fields.len());
        for line in &fields {
            assert!(
                line.contains("  # ") && line.contains(" — ") || line.contains("\""),
                "{line}"
            );
        }
        let k0 = fields
            .iter()
            .find(|l| l.trim_start_matches("# ").starts_with("lateral_stiffness"))
            .unwrap();
        assert_eq!(k0.starts_with("# "), name == "bench", "{k0}");
        // the optional fields the preset leaves out are listed too, with their units
        let top = text
            .lines()
            .find(|l| l.starts_with("# top_bearing_stiffness (optional, not set)"))
            .unwrap_or_else(|| panic!("{name}: no top bearing line"));
        assert!(top.contains("N/m — k_t"), "{top}");
        assert!(
            k0.contains(if name == "bench" {
                "derived"
            } else {
                "Table 1"
            }),
            "{k0}"
        );
    }
    let o = rig(&["preset", "lab"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

/// `rig check` shows each lumped quantity beside its geometry's and warns of a set one more than
/// 1 % away; a shaft 20 % thicker is 1.2⁴ as stiff; a short record analyses without its orders;
/// plausible mistakes are warnings.
#[test]
fn check_shows_the_lumped_quantities_and_warns_of_mistakes() {
    let dir = tempfile::tempdir().unwrap();
    let text = "preset = \"bench\"\n[shaft]\ndiameter = 0.012\ntorsional_stiffness = 50.0\n\
                [simulation]\nduration = 2e4\nsample_dt = 1e-3\n[simulation.initial]\nx = 0.006\n";
    std::fs::write(dir.path().join("thick.toml"), text).unwrap();
    let o = rig(&["check", "thick.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    println!("{out}");
    // the shaft's bending 1.2⁴ as stiff and its shear 1.2² (a b/(κGAL), Cowper's κ = 0.886 for
    // steel), in series with the unchanged bottom bearing
    let bench = twin::presets::bench();
    let s = &bench.shaft;
    let (a, l) = (bench.disc.height, s.length);
    let bearing = ((l - a) / l).powi(2) / s.bearing_stiffness;
    let nu = s.youngs_modulus / (2.0 * s.shear_modulus) - 1.0;
    let kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu);
    let shear = |d: f64| a * (l - a) / (kappa * s.shear_modulus * 0.25 * PI * d * d * l);
    let bending = 1.0 / s.lateral_stiffness - bearing - shear(s.diameter);
    let k0 = 1.0 / (bending / 1.2f64.powi(4) + shear(1.2 * s.diameter) + bearing);
    let line = out
        .lines()
        .find(|l| l.contains("shaft.lateral_stiffness"))
        .unwrap();
    assert!(
        line.contains("derived") && line.contains(&format!("{k0:.6e}")),
        "{line}"
    );
    assert!(
        out.contains(
            "warning: shaft.torsional_stiffness = 5.000000e1 (set by the scenario) is -91.06 %"
        ),
        "{out}"
    );
    assert!(
        out.contains("warning: simulation.initial (x, y) = (0.006, 0) m"),
        "{out}"
    );
    assert!(out.contains("is 2e8 steps"), "{out}");
    // 64 rows, the documented minimum, of a rotor at 0.06 rad/s: analysed, without orders
    let mut csv = String::from("time,x,y,speed_rad_s\n");
    for i in 0..64 {
        let t = i as f64 * 1e-4;
        let (x, y) = (1e-5 * (900.0 * t).cos(), 1e-5 * (900.0 * t).sin());
        csv.push_str(&format!("{t},{x:e},{y:e},0.06\n"));
    }
    std::fs::write(dir.path().join("short.csv"), csv).unwrap();
    let o = rig(
        &["analyze", "short.csv", "--out", "short.rrd", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let report = std::fs::read_to_string(dir.path().join("short.json")).unwrap();
    assert!(
        report.contains("too few to tell the orders apart"),
        "{report}"
    );
    // ... and calibration refuses it with the length it would need
    let mut csv = String::from("time,x,y,speed_rad_s\n");
    for i in 0..64 {
        let t = i as f64 * 1e-3;
        let (x, y) = (1e-4 * (150.0 * t).cos(), 1e-4 * (150.0 * t).sin());
        csv.push_str(&format!("{t},{x:e},{y:e},150\n"));
    }
    std::fs::write(dir.path().join("short150.csv"), csv).unwrap();
    std::fs::write(dir.path().join("base.toml"), "preset = \"bench\"\n").unwrap();
    let o = rig(
        &[
            "calibrate",
            "short150.csv",
            "--scenario",
            "base.toml",
            "--out",
            "c.toml",
        ],
        dir.path(),
    );
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("a record of at least 774 samples"), "{msg}");
    assert_eq!(msg.trim().lines().count(), 1, "{msg}");
    assert!(!dir.path().join("c.toml").exists());
    // A negative speed is the record's, not the calibrated drive's `drive.points[..]`
    let mut csv = String::from("time,x,y,speed_rad_s\n");
    for i in 0..2000 {
        let t = i as f64 * 1e-3;
        let w = if i == 700 { -5.0 } else { 150.0 };
        csv.push_str(&format!(
            "{t},{:e},{:e},{w}\n",
            1e-4 * (150.0 * t).cos(),
            1e-4 * (150.0 * t).sin()
        ));
    }
    std::fs::write(dir.path().join("negative.csv"), csv).unwrap();
    let o = rig(
        &[
            "calibrate",
            "negative.csv",
            "--scenario",
            "base.toml",
            "--out",
            "n.toml",
        ],
        dir.path(),
    );
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("speed column `speed_rad_s` down to -5 rad/s"),
        "{msg}"
    );
    assert!(!msg.contains("drive.points"), "{msg}");
    assert!(!dir.path().join("n.toml").exists());
}

/// The summary's steady state of the default run-up, held at 1600 rpm: the 1X is the lumped
/// rotor's closed form m_u e ω² / |k − m ω² + i c ω|, the whirl forward, and the full spectrum's
/// one forward line is that 1X at the spin frequency.
#[test]
fn the_summary_gives_the_steady_state() {
    let dir = tempfile::tempdir().unwrap();
    let o = rig(&["run", "--out", "d.rrd", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("d.json")).unwrap()).unwrap();
    let st = &s["steady_state"];
    println!("{st}");
    let scenario = twin::Scenario::from_toml(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/default.toml"),
        )
        .unwrap(),
        "default.toml",
        "default",
    )
    .unwrap();
    let spec = twin::RunSpec::new(&scenario, None).unwrap();
    let rig = spec.rig();
    let p = rig.params();
    let w = 1600.0 * std::f64::consts::TAU / 60.0;
    let (m, c, k) = (
        rig.lateral_mass(),
        rig.lateral_damping(),
        rig.lateral_stiffness(0.0),
    );
    let want = p.imbalance.mass * p.imbalance.radius * w * w / (k - m * w * w).hypot(c * w);
    let one_x = st["one_x_m"].as_f64().unwrap();
    let rel = one_x / want - 1.0;
    println!("1X {one_x:e} m against the closed form {want:e} m: {rel:+.3e}");
    // measured +1.4e-3 (the 5-DOF rotor's gravity sag and torsion against the planar closed form)
    assert!(rel.abs() < 1.4e-2, "{rel}");
    assert_eq!(st["whirl"], "forward");
    let line = &st["forward_lines"][0];
    assert!(
        (line[0].as_f64().unwrap() - w / std::f64::consts::TAU).abs() < 1e-3,
        "{line}"
    );
    assert!(
        (line[1].as_f64().unwrap() / one_x - 1.0).abs() < 1e-3,
        "{line}"
    );
    assert_eq!(st["backward_lines"].as_array().unwrap().len(), 0, "{st}");
}

#[test]
fn help_names_the_commands() {
    let o = rig(&["--help"], Path::new("."));
    let text = String::from_utf8_lossy(&o.stdout);
    for word in ["run", "check", "preset", "rerun recordings/default.rrd"] {
        assert!(text.contains(word), "{text}");
    }
}

/// A probe CSV: forward whirl at 17.3 Hz (1X of 1038 rpm) with a 2X line, 1 kHz for 4.096 s.
fn probe_csv(rows: usize) -> String {
    let mut s = String::from("time,x,y,speed_rpm\n");
    let w = 2.0 * std::f64::consts::PI * 17.3;
    for i in 0..rows {
        let t = i as f64 * 1e-3;
        let (x, y) = (
            1e-4 * (w * t + 0.7).cos() + 3e-5 * (2.0 * w * t).cos(),
            1e-4 * (w * t + 0.7).sin() + 3e-5 * (2.0 * w * t).sin(),
        );
        s.push_str(&format!("{t},{x},{y},{}\n", 17.3 * 60.0));
    }
    s
}

#[test]
fn analyze_writes_recording_and_report() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bench.csv"), probe_csv(4096)).unwrap();
    let o = rig(&["analyze", "bench.csv"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let screen = String::from_utf8_lossy(&o.stdout);
    assert!(
        screen.contains("17.3000 Hz") && screen.contains("forward"),
        "{screen}"
    );
    let rec = dir.path().join("recordings/bench.analysis.rrd");
    assert!(std::fs::metadata(&rec).unwrap().len() > 10_000);
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("recordings/bench.analysis.json")).unwrap(),
    )
    .unwrap();
    let orders = &v["orders"];
    assert!((orders["one_x_hz"].as_f64().unwrap() - 17.3).abs() < 1e-9);
    let a = orders["x_1x"]["amplitude_m"].as_f64().unwrap();
    assert!((a - 1e-4).abs() < 1e-7, "{a}");
    let r = orders["ratios_x"]["two_x"].as_f64().unwrap();
    assert!((r - 0.3).abs() < 1e-3, "{r}");
    assert_eq!(orders["whirl"], "forward");
    let f = v["nwsst"]["ridges"][0]["mean_if_hz"].as_f64().unwrap();
    assert!((f - 17.3).abs() < 0.2, "{f}");
    assert_eq!(
        files_in(&dir.path().join("recordings")),
        ["bench.analysis.json", "bench.analysis.rrd"]
    );
    // --out elsewhere.
    let o = rig(
        &["analyze", "bench.csv", "--out", "a.rrd", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    assert!(dir.path().join("a.rrd").exists() && dir.path().join("a.json").exists());
}

/// `--from/--to` analyse a time range of the file; µs-rounded times with a Unix-epoch offset are
/// resampled and say so; a bad range is refused with exit code 2 and no file.
#[test]
fn analyze_reads_a_time_range_and_resamples_jittered_times() {
    let dir = tempfile::tempdir().unwrap();
    // 1 kHz probe rows, times 1.7e9 s + i/3 ms rounded to 1 µs (3 kHz): steps of 333 or 334 µs.
    let mut text = String::from("time\tx\ty\tspeed_rpm\n");
    let w = 2.0 * std::f64::consts::PI * 17.3;
    for i in 0..9000 {
        let t = i as f64 / 3e3;
        text.push_str(&format!(
            "{:.6}\t{:e}\t{:e}\t{}\n",
            1.7e9 + t,
            1e-4 * (w * t).cos(),
            1e-4 * (w * t).sin(),
            17.3 * 60.0
        ));
    }
    std::fs::write(dir.path().join("epoch.csv"), &text).unwrap();
    let o = rig(
        &[
            "analyze",
            "epoch.csv",
            "--from",
            "1700000000.5",
            "--to",
            "1700000002.5",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let screen = String::from_utf8_lossy(&o.stdout);
    assert!(
        screen.contains("resampled") && screen.contains("tab-separated"),
        "{screen}"
    );
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("recordings/epoch.analysis.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(v["input"]["resampled"], true);
    assert_eq!(v["samples"], 6001);
    let start = v["start_s"].as_f64().unwrap();
    assert!((start - 1.7e9 - 0.5).abs() < 1e-6, "{start}");
    let a = v["orders"]["x_1x"]["amplitude_m"].as_f64().unwrap();
    assert!((a - 1e-4).abs() < 1e-7, "{a}");
    for (args, needle) in [
        (
            vec!["--from", "1700000002", "--to", "1700000001"],
            "--to = 1700000001",
        ),
        (
            vec!["--from", "1800000000"],
            "0 data rows in the time range",
        ),
    ] {
        let mut all = vec!["analyze", "epoch.csv", "--out", "bad.rrd"];
        all.extend(args);
        let o = rig(&all, dir.path());
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("epoch.csv") && e.contains(needle), "{e}");
        assert!(!dir.path().join("bad.rrd").exists() && !dir.path().join("bad.json").exists());
    }
}

/// Each bad probe file: exit code 2, one line naming the file, the line and the column, no file.
#[test]
fn analyze_refuses_bad_probe_files_with_exit_code_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = probe_csv(200);
    let row = |text: &str, i: usize, line: &str| {
        let mut lines: Vec<&str> = text.lines().collect();
        lines[i + 1] = line;
        lines.join("\n") + "\n"
    };
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "no_y.csv",
            good.replacen("time,x,y", "time,x,q", 1),
            vec!["line 1", "`y`"],
        ),
        (
            "text.csv",
            row(&good, 9, "0.009,1e-4,abc,1038"),
            vec!["line 11", "`y`", "abc"],
        ),
        (
            "nan.csv",
            row(&good, 49, "0.049,NaN,0,1038"),
            vec!["line 51", "`x`", "NaN"],
        ),
        (
            "back.csv",
            row(&good, 99, "0.097,0,0,1038"),
            vec!["line 101", "`time`", "0.097"],
        ),
        (
            "uneven.csv",
            row(&good, 99, "0.0991,0,0,1038"),
            vec!["line 101", "`time`", "even"],
        ),
        ("short.csv", probe_csv(10), vec!["10 data rows", "64"]),
        (
            "two_speeds.csv",
            good.replacen("speed_rpm", "speed_rpm,speed_rad_s", 1),
            vec!["line 1", "speed_rad_s"],
        ),
    ];
    for (name, text, needles) in cases {
        std::fs::write(dir.path().join(name), text).unwrap();
        let o = rig(&["analyze", name], dir.path());
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{name}: {e}");
        assert!(e.contains(name), "{name}: {e}");
        for n in needles {
            assert!(e.contains(n), "{name}: {e} lacks {n}");
        }
    }
    let o = rig(&["analyze", "missing.csv"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.csv"));
    assert!(
        !dir.path().join("recordings").exists()
            || files_in(&dir.path().join("recordings")).is_empty()
    );
}

/// `rig fluid-curves` writes Figure 6's tables and plots; the tables hold the curves' labels, no
/// NaN, and the h/W = 0.25 curve of Fig. 6b is left empty inside its resonance band; a bad count
/// is refused with exit 2 and writes nothing.
#[test]
fn fluid_curves_write_figure_6() {
    let dir = tempfile::tempdir().unwrap();
    let o = rig(
        &["fluid-curves", "--out", "fig", "--points", "101"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("fig");
    assert_eq!(
        files_in(&out),
        ["fig6a.csv", "fig6a.svg", "fig6b.csv", "fig6b.svg"]
    );
    let b = std::fs::read_to_string(out.join("fig6b.csv")).unwrap();
    let mut lines = b.lines();
    assert_eq!(
        lines.next().unwrap(),
        "h*Omega^2/g,h/W=0.25,h/W=0.5,h/W=1,h/W=2"
    );
    assert_eq!(b.lines().count(), 102);
    assert!(!b.contains("NaN") && !b.contains("inf"));
    // hΩ²/g = 0.2 lies in the first resonance of the shallowest tank: its cell is empty.
    let row = b.lines().find(|l| l.starts_with("2e-1,")).unwrap();
    assert!(row.starts_with("2e-1,,"), "{row}");
    let svg = std::fs::read_to_string(out.join("fig6a.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Omega/omega11=0.5"));

    let o = rig(
        &["fluid-curves", "--out", "bad", "--points", "1"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--points = 1"), "{}", stderr(&o));
    assert!(files_in(&dir.path().join("bad")).is_empty());
}

/// `rig suite --quick` reruns every scripted experiment, writes each recording and summary, the
/// report with its plots, and the claims; the claims the twin supports and those where it
/// contradicts the paper come out as the report states them.
#[test]
fn suite_quick_writes_the_report_and_its_claims_hold() {
    let dir = tempfile::tempdir().unwrap();
    let o = rig(
        &["suite", "--quick", "--jobs", "2", "--out", "s"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("s");
    let files = files_in(&out);
    for name in [
        "fig03b_torque",
        "fig07_torsion_air",
        "fig07_torsion_water",
        "fig08_imbalance_air",
        "fig09_imbalance_water",
        "fig10_rub_air",
        "fig11_rub_water",
        "fig12_nwsst_air",
        "fig13_nwsst_water",
        "fig15_bench_air",
        "fig16_bench_water",
        "fig17_bench_rub_air",
        "fig18_bench_rub_water",
    ] {
        for ext in ["rrd", "json"] {
            assert!(
                files.contains(&format!("{name}.{ext}")),
                "{name}.{ext} in {files:?}"
            );
        }
        assert!(out.join(format!("plots/{name}_orbit.svg")).exists());
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("| figure | the paper | the twin | verdict | why |"));
    assert!(report.contains("plots/fig6a.svg"));
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("suite.json")).unwrap()).unwrap();
    let verdict = |id: &str| {
        claims
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("claim {id} missing"))["verdict"]
            .as_str()
            .unwrap()
            .to_owned()
    };
    // Supported by the twin.
    assert_eq!(verdict("fig7_torsion_decays"), "agree");
    assert_eq!(verdict("fig8_9_fluid_lowers_1x"), "agree");
    // Harmonics with rub, but no ½X: partly.
    assert_eq!(verdict("fig17_rub_adds_harmonics"), "partly");
    // Contradicted by the paper's own inputs.
    assert_eq!(verdict("fig3b_mean_torque"), "disagree");
    assert_eq!(verdict("fig8_natural_frequency"), "disagree");
    assert_eq!(verdict("fig8_9_fluctuation_grows"), "disagree");
    assert_eq!(verdict("fig10_low_critical_speeds"), "disagree");
    assert_eq!(verdict("fig21_water_lowers_level"), "disagree");
    assert_eq!(verdict("fig12_friction_seen_in_fluid"), "disagree");
    assert!(files.contains(&"fig12_nwsst_air.analysis.rrd".to_owned()));

    let o = rig(&["suite", "--jobs", "0", "--out", "t"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--jobs = 0"));
}

/// `rig modes` on the default scenario prints the bench shaft's frequencies and its critical speed
/// (22.2 Hz, ≈ 1332 rpm for the segmented shaft at N = 21) and writes the Campbell diagram as CSV,
/// SVG and a recording; a malformed speed range is refused with exit 2 and no file.
#[test]
fn modes_prints_frequencies_and_writes_the_campbell_diagram() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/default.toml");
    let o = rig(
        &[
            "modes", scenario, "--speeds", "0..10000", "--steps", "21", "--out", "m",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    // the shear-corrected chain on the bottom bearing's 5e7 N/m (pinned: 22.193 Hz; without
    // shear 22.198 Hz on the bearing)
    assert!(text.contains("mode 1:     22.191 Hz"), "{text}");
    assert!(text.contains("1X × mode 1 (B): 1331.4 rpm"), "{text}");
    assert_eq!(
        files_in(&dir.path().join("m")),
        [
            "default.campbell.csv",
            "default.campbell.rrd",
            "default.campbell.svg"
        ]
    );
    // A damped top bearing: each mode's damping ratio and logarithmic decrement, the
    // supports named (the decay rates match the time domain: `tests/segmented_shaft.rs`).
    std::fs::write(
        dir.path().join("damped.toml"),
        "preset = \"bench\"\n[shaft]\ntop_bearing_stiffness = 2e5\ntop_bearing_damping = 50.0\n",
    )
    .unwrap();
    let o = rig(
        &["modes", "damped.toml", "--steps", "3", "--out", "m"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.contains("the bottom bearing 5e7 N/m, the top bearing 200000 N/m, 50 N s/m"),
        "{text}"
    );
    assert!(
        text.contains("mode 2:    191.831 Hz (an x/y pair, ζ = 0.02614, log. decrement 0.16432)"),
        "{text}"
    );
    // ... the Campbell table and CSV with each branch's ζ, and the damping plot
    assert!(text.contains("mode 1 [Hz]        ζ"), "{text}");
    let csv = std::fs::read_to_string(dir.path().join("m/damped.campbell.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with("mode 6 (F) ζ"),
        "{csv}"
    );
    assert!(dir.path().join("m/damped.damping.svg").is_file());
    let o = rig(
        &["modes", scenario, "--speeds", "100..50", "--out", "bad"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--speeds 100..50"), "{}", stderr(&o));
    assert!(files_in(&dir.path().join("bad")).is_empty());
}

/// `rig sweep` over four speeds, whole and as two shards merged by `rig sweep-merge`: the merged
/// sweep holds exactly the whole one's points (bit for bit), and both write the bifurcation
/// diagram; a missing shard is refused with exit 2.
#[test]
fn sweep_shards_merge_to_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/default.toml");
    let args = |extra: &[&str], out: &str| {
        let mut a = vec![
            "sweep",
            scenario,
            "--speed",
            "600..1800",
            "--steps",
            "4",
            "--settle",
            "0.3",
            "--revolutions",
            "8",
            "--jobs",
            "2",
            "--out",
            out,
        ];
        a.extend_from_slice(extra);
        a.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| {
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        rig(&refs, dir.path())
    };
    let o = run(args(&[], "whole"));
    assert!(o.status.success(), "{}", stderr(&o));
    for k in ["1/2", "2/2"] {
        let o = run(args(&["--shard", k], "parts"));
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(
        files_in(&dir.path().join("parts")),
        ["default.sweep.1-of-2.json", "default.sweep.2-of-2.json"]
    );
    let o = rig(
        &[
            "sweep-merge",
            "parts/default.sweep.1-of-2.json",
            "parts/default.sweep.2-of-2.json",
            "--out",
            "merged",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(p)).unwrap()).unwrap()
    };
    let (whole, merged) = (
        read("whole/default.sweep.json"),
        read("merged/default.sweep.json"),
    );
    assert_eq!(whole["points"], merged["points"]);
    assert_eq!(whole["points"].as_array().unwrap().len(), 4);
    for d in ["whole", "merged"] {
        let files = files_in(&dir.path().join(d));
        for ext in ["csv", "json", "rrd", "svg"] {
            assert!(
                files.contains(&format!("default.sweep.{ext}")),
                "{d}: {files:?}"
            );
        }
    }
    let o = rig(
        &[
            "sweep-merge",
            "parts/default.sweep.1-of-2.json",
            "--out",
            "broken",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing"), "{}", stderr(&o));
}

/// `--solver` picks the segmented shaft's solver over the scenario's, and the summary names it;
/// an unknown solver is bad input (exit 2).
#[test]
fn solver_flag_overrides_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let text = "preset = \"bench\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 600.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.005\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    std::fs::write(dir.path().join("seg.toml"), text).unwrap();
    for (flag, expected) in [(None, "articulated"), (Some("rapier"), "rapier")] {
        let mut args = vec!["run", "seg.toml", "--out", "seg.rrd", "--quiet"];
        if let Some(f) = flag {
            args.extend(["--solver", f]);
        }
        let o = rig(&args, dir.path());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("seg.json")).unwrap())
                .unwrap();
        assert_eq!(summary["solver"], expected);
        assert_eq!(summary["model"], "segmented");
    }
    let o = rig(&["run", "seg.toml", "--solver", "fast"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

/// The summary screen warns when the integration leaves more than 1 % of the drive work
/// unaccounted, and names the step: the segmented shaft in heavy rub at the bench step, with the
/// rig's torsion and axial dampers off, keeps the numerical damping hk of its unresolved torsion
/// springs (`segmented::step_damping`), which dissipates +1.94 % of the drive work over 1 s at
/// 150 µm, and warns; the same run of the lumped multibody (+0.10 %) does not. With the
/// bench's dampers the segmented run leaves −0.13 %. The JSON's `residual_fraction` is `residual_j` over
/// `drive_work_j`.
#[test]
fn the_summary_warns_of_an_unresolved_energy_balance() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = "preset = \"bench\"\n[casing]\nclearance = 1.5e-4\n\
                    [damping]\naxial_ratio = 0.0\ntorsional_ratio = 0.0\n\
                    [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                    [simulation]\nduration = 1.0\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    std::fs::write(dir.path().join("rub.toml"), scenario).unwrap();
    for (model, warns) in [("segmented", true), ("multibody", false)] {
        let out = format!("{model}.rrd");
        let o = rig(
            &["run", "rub.toml", "--model", model, "--out", &out],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let screen = String::from_utf8_lossy(&o.stdout).into_owned();
        let warning = screen.lines().find(|l| l.contains("unaccounted"));
        println!("{model}: {warning:?}");
        assert_eq!(warning.is_some(), warns, "{screen}");
        if let Some(w) = warning {
            assert!(w.contains("simulation.dt"), "{w}");
        }
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(format!("{model}.json"))).unwrap(),
        )
        .unwrap();
        let b = &s["energy_balance"];
        let fraction = b["residual_fraction"].as_f64().unwrap();
        let want = b["residual_j"].as_f64().unwrap() / b["drive_work_j"].as_f64().unwrap();
        assert!((fraction - want).abs() <= 1e-15 * want.abs(), "{b}");
    }
}
