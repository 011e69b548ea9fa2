//! `rig live` on loopback (127.0.0.1 only): a bench run-up that rubs its rub screw, made by
//! `rig run --csv`, replayed by `rig replay` over TCP, UDP and a pipe into `rig live` with the twin
//! of the same rig without the rub; malformed lines, a dropped connection and bad input.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use std::io::Write;
use std::net::{TcpListener, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const RIG: &str = env!("CARGO_BIN_EXE_rig");

/// The twin of the tests that need no record.
fn twin(dir: &Path) {
    std::fs::copy(shipped("live/twin.toml"), dir.join("twin.toml")).unwrap();
}

/// The shipped scenarios: the record that rubs, the default run-up and the twin of `rig live`.
fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// Writes the records (`rub.csv` from `live/rub_record.toml`, `norub.csv` from `default.toml`,
/// 8 s at 10 kHz) and the twin (`twin.toml`, a copy of `live/twin.toml`) into `dir`; returns
/// the time of the first rub-screw contact sample of `rub.csv`.
fn records(dir: &Path) -> f64 {
    for (name, scenario) in [("rub", "live/rub_record.toml"), ("norub", "default.toml")] {
        let o = Command::new(RIG)
            .arg("run")
            .arg(shipped(scenario))
            .args(["--quiet", "--out", &format!("{name}.rrd")])
            .args(["--csv", &format!("{name}.csv")])
            .current_dir(dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::copy(shipped("live/twin.toml"), dir.join("twin.toml")).unwrap();
    let text = std::fs::read_to_string(dir.join("rub.csv")).unwrap();
    text.lines()
        .skip(1)
        .find_map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[7] == "1").then(|| cells[0].parse::<f64>().unwrap())
        })
        .expect("the rub record touches its rub screw")
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Waits for `child` at most `limit`, then kills it (the test fails).
fn wait(mut child: Child, limit: Duration) -> Output {
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if started.elapsed() > limit {
            child.kill().ok();
            let o = child.wait_with_output().unwrap();
            panic!("timed out; stderr: {}", String::from_utf8_lossy(&o.stderr));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn live(dir: &Path, source: &str, extra: &[&str], out: &str) -> Child {
    Command::new(RIG)
        .args([
            "live",
            source,
            "--scenario",
            "twin.toml",
            "--quiet",
            "--out",
            out,
        ])
        .args(extra)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn replay(dir: &Path, record: &str, to: &str, rate: &str) -> Child {
    Command::new(RIG)
        .args(["replay", record, "--to", to, "--rate", rate])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The alarm lines of `rig live`'s standard output.
fn alarms(o: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn summary(dir: &Path, out: &str) -> serde_json::Value {
    let path = dir.join(out).with_extension("json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The first residual alarm raised, minus the first contact \[s\].
fn rub_alarm_delay(o: &Output, contact: f64) -> Option<f64> {
    alarms(o)
        .iter()
        .find(|a| a["rule"] == "residual" && a["raised"] == true)
        .map(|a| a["t"].as_f64().unwrap() - contact)
}

/// Over TCP: the residual alarm fires within 0.2 s of stream time after the first rub-screw
/// contact, and no alarm at all fires on the same run without the rub.
#[test]
fn a_rub_raises_the_alarm_within_0_2_s_over_tcp_and_nothing_else_does() {
    let dir = tempfile::tempdir().unwrap();
    let contact = records(dir.path());
    for (record, rub) in [("rub.csv", true), ("norub.csv", false)] {
        let port = free_port();
        let source = format!("tcp://127.0.0.1:{port}");
        let out = format!("{record}.live.rrd");
        let l = live(dir.path(), &source, &["--listen"], &out);
        let r = replay(dir.path(), record, &source, "100");
        let o = wait(l, Duration::from_secs(120));
        let ro = wait(r, Duration::from_secs(60));
        assert!(
            ro.status.success(),
            "{}",
            String::from_utf8_lossy(&ro.stderr)
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = summary(dir.path(), &out);
        assert_eq!(s["samples"], 80_001, "{s}");
        println!(
            "{record}: alarms {:?}, largest residual {:.3e} m, latency {:?} s",
            alarms(&o),
            s["max_residual_m"].as_f64().unwrap(),
            s["latency_s"]
        );
        if rub {
            let delay = rub_alarm_delay(&o, contact).expect("a residual alarm");
            println!("TCP: residual alarm {delay:.4} s after the first contact at {contact} s");
            // measured 0.059 s
            assert!((0.0..=0.2).contains(&delay), "{delay}");
            let impact = alarms(&o)
                .iter()
                .find(|a| a["rule"] == "impact" && a["raised"] == true)
                .map(|a| a["t"].as_f64().unwrap() - contact)
                .expect("an impact alarm");
            println!("TCP: impact alarm {impact:.4} s after the first contact");
            // measured 0.019 s
            assert!((0.0..=0.2).contains(&impact), "{impact}");
        } else {
            assert!(alarms(&o).is_empty(), "{:?}", alarms(&o));
            // The twin reproduces the record it made: measured 9.9e-8 m, near the critical
            // speed, where the orbit is largest (its motor follows the disc's measured speed,
            // which the disc's torsion makes differ from the record's motor).
            assert!(s["max_residual_m"].as_f64().unwrap() < 1e-6, "{s}");
        }
        assert!(dir.path().join(&out).exists());
    }
}

/// The same over UDP and through a pipe (standard input).
#[test]
fn the_rub_alarm_comes_the_same_over_udp_and_stdin() {
    let dir = tempfile::tempdir().unwrap();
    let contact = records(dir.path());
    // UDP: datagrams at twice the record's rate, the stream ending after 1 s without one.
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let source = format!("udp://127.0.0.1:{port}");
    let l = live(dir.path(), &source, &["--idle", "1"], "udp.rrd");
    // Until `rig live` holds the port (a datagram sent before would be lost).
    let started = Instant::now();
    while UdpSocket::bind(("127.0.0.1", port)).is_ok()
        && started.elapsed() < Duration::from_secs(20)
    {
        std::thread::sleep(Duration::from_millis(20));
    }
    let r = replay(dir.path(), "rub.csv", &source, "2");
    let ro = wait(r, Duration::from_secs(60));
    assert!(
        ro.status.success(),
        "{}",
        String::from_utf8_lossy(&ro.stderr)
    );
    let o = wait(l, Duration::from_secs(60));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path(), "udp.rrd");
    let delay = rub_alarm_delay(&o, contact).expect("a residual alarm over UDP");
    println!(
        "UDP: {} samples, {} missing, alarm {delay:.4} s after the contact",
        s["samples"], s["missing"]
    );
    assert!((0.0..=0.2).contains(&delay), "{delay}: {s}");
    // stdin: rig replay … --to - | rig live -
    let o = piped(dir.path(), "rub.csv", "100", &[], "stdin.rrd");
    let delay = rub_alarm_delay(&o, contact).expect("a residual alarm from stdin");
    println!("stdin: alarm {delay:.4} s after the contact");
    assert!((0.0..=0.2).contains(&delay), "{delay}");
    assert_eq!(summary(dir.path(), "stdin.rrd")["samples"], 80_001);
}

/// `rig replay RECORD --to - --rate RATE | rig live - …`.
fn piped(dir: &Path, record: &str, rate: &str, extra: &[&str], out: &str) -> Output {
    let mut r = Command::new(RIG)
        .args(["replay", record, "--to", "-", "--rate", rate])
        .current_dir(dir)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let pipe = r.stdout.take().unwrap();
    let l = Command::new(RIG)
        .args([
            "live",
            "-",
            "--scenario",
            "twin.toml",
            "--quiet",
            "--out",
            out,
        ])
        .args(extra)
        .current_dir(dir)
        .stdin(pipe)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = wait(l, Duration::from_secs(120));
    assert!(r.wait().unwrap().success());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The first time `rule` is raised, minus `contact` \[s\].
fn raised_after(o: &Output, rule: &str, contact: f64) -> Option<f64> {
    alarms(o)
        .iter()
        .find(|a| a["rule"] == rule && a["raised"] == true)
        .map(|a| a["t"].as_f64().unwrap() - contact)
}

/// The speed and the disc angle from the records' keyphasor column alone: the twin starts after
/// three edges, its disc angle is brought to the keyphasor's, the rub raises its alarms as with the
/// speed column, and the run without the rub raises none.
#[test]
fn a_keyphasor_gives_the_speed_and_the_angle() {
    let dir = tempfile::tempdir().unwrap();
    let contact = records(dir.path());
    let kp = ["--keyphasor-column", "keyphasor"];
    let o = piped(dir.path(), "rub.csv", "100", &kp, "krub.rrd");
    let s = summary(dir.path(), "krub.rrd");
    let residual = raised_after(&o, "residual", contact).expect("a residual alarm");
    let impact = raised_after(&o, "impact", contact).expect("an impact alarm");
    let drift = raised_after(&o, "one_x_amplitude", contact).expect("a 1X amplitude drift");
    println!(
        "keyphasor: residual {residual:.4} s, impact {impact:.4} s, 1X amplitude drift {drift:.4} s after the contact; {s}"
    );
    // measured 0.061, 0.0008 and 0.441 s
    assert!((0.0..=0.2).contains(&residual), "{residual}");
    assert!((0.0..=0.2).contains(&impact), "{impact}");
    assert!((0.0..=1.0).contains(&drift), "{drift}");
    assert_eq!(s["speed_from"], "keyphasor keyphasor");
    let o = piped(dir.path(), "norub.csv", "100", &kp, "knorub.rrd");
    let s = summary(dir.path(), "knorub.rrd");
    println!("keyphasor, no rub: {s}");
    assert!(alarms(&o).is_empty(), "{:?}", alarms(&o));
    // The twin waits for three edges (1.16 s of the run-up from rest: 11 619 samples).
    assert_eq!(s["awaiting_speed"], 11_619);
    assert_eq!(s["samples"].as_u64().unwrap() + 11_619, 80_001);
    // measured: the largest residual 7.9e-6 m, after the ramp's abrupt end at 6 s (the
    // keyphasor sees a change of the acceleration a revolution late); the disc angle 1.9e-4 rad
    // off at the first edge and 5.3e-10 rad at the last
    assert!(s["max_residual_m"].as_f64().unwrap() < 20e-6, "{s}");
    let phase = &s["phase_error_rad"];
    assert!(phase[0].as_f64().unwrap().abs() < 2e-3, "{s}");
    assert!(phase[1].as_f64().unwrap().abs() < 5e-9, "{s}");
}

/// With `--drop-when-late`, a stream much faster than the twin is not held back: the lines that
/// find the queue full are dropped and counted, the rest are taken in, and the files are whole.
#[test]
fn drop_when_late_counts_what_it_drops() {
    let dir = tempfile::tempdir().unwrap();
    records(dir.path());
    let port = free_port();
    let source = format!("tcp://127.0.0.1:{port}");
    let l = live(
        dir.path(),
        &source,
        &["--listen", "--drop-when-late"],
        "late.rrd",
    );
    let r = replay(dir.path(), "norub.csv", &source, "1000");
    let ro = wait(r, Duration::from_secs(60));
    assert!(ro.status.success());
    let o = wait(l, Duration::from_secs(120));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path(), "late.rrd");
    println!("{s}");
    let (taken, dropped) = (
        s["samples"].as_u64().unwrap(),
        s["dropped"].as_u64().unwrap(),
    );
    assert!(dropped > 0, "{s}");
    assert_eq!(taken + dropped, 80_001, "{s}");
    // the gaps the drops leave are no impacts, and the twin still follows its own record
    assert!(alarms(&o).is_empty(), "{:?}", alarms(&o));
    assert_eq!(s["ended"], "the stream ended");
}

/// Text, NaN, a missing cell and a time going backwards are counted and skipped with one warning
/// per kind; a followed file ends after `--idle` without data; the rest is taken in.
#[test]
fn malformed_lines_are_counted_and_skipped() {
    let dir = tempfile::tempdir().unwrap();
    twin(dir.path());
    let mut text = String::from("time,x,y,speed_rad_s\n");
    let mut good = 0;
    for i in 0..20_000 {
        let t = i as f64 * 1e-4;
        match i {
            100 | 5000 => text.push_str("0.5,abc,0,10\n"),
            200 => text.push_str(&format!("{t},nan,0,10\n")),
            300 | 301 => text.push_str(&format!("{t},1e-5,0\n")),
            400 => text.push_str("0.00001,0,0,10\n"),
            _ => {
                text.push_str(&format!(
                    "{t},{:e},{:e},10\n",
                    1e-5 * (10.0 * t).cos(),
                    1e-5 * (10.0 * t).sin()
                ));
                good += 1;
            }
        }
    }
    let path = dir.path().join("growing.csv");
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(text.as_bytes()).unwrap();
    drop(f);
    let l = live(dir.path(), "growing.csv", &["--idle", "0.5"], "m.rrd");
    let o = wait(l, Duration::from_secs(60));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path(), "m.rrd");
    let k = &s["skipped"];
    assert_eq!(
        (
            k["not_a_number"].as_u64(),
            k["not_finite"].as_u64(),
            k["wrong_width"].as_u64(),
            k["time_backwards"].as_u64()
        ),
        (Some(2), Some(1), Some(2), Some(1)),
        "{s}"
    );
    assert_eq!(s["samples"], good);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("warning: skipping").count(), 4, "{err}");
}

/// A connection that drops mid-stream ends the run cleanly: exit 0, the summary and a recording
/// with every sample received.
#[test]
fn a_dropped_connection_ends_the_run_with_whole_files() {
    let dir = tempfile::tempdir().unwrap();
    twin(dir.path());
    let server = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = server.local_addr().unwrap().port();
    let feeder = std::thread::spawn(move || {
        let (mut s, _) = server.accept().unwrap();
        let mut text = String::from("time,x,y,speed_rad_s\n");
        for i in 0..3000 {
            text.push_str(&format!("{},0,0,20\n", i as f64 * 1e-4));
        }
        text.push_str("0.3000,0,"); // cut in the middle of a line
        s.write_all(text.as_bytes()).unwrap();
        // dropped here
    });
    let l = live(dir.path(), &format!("tcp://127.0.0.1:{port}"), &[], "d.rrd");
    feeder.join().unwrap();
    let o = wait(l, Duration::from_secs(60));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path(), "d.rrd");
    assert_eq!(s["samples"], 3000, "{s}");
    assert!(dir.path().join("d.rrd").metadata().unwrap().len() > 1000);
    let names: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains("partial"))
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

/// Refusals before any file: an unknown scheme, a host that refuses, a port in use, a stream
/// without a speed column, rows that do not match the header; one line, exit 2.
#[test]
fn bad_sources_are_refused_with_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    twin(dir.path());
    std::fs::write(dir.path().join("nospeed.csv"), "time,x,y\n0,0,0\n").unwrap();
    // rows of five cells under a header of four: a wrong --columns
    std::fs::write(
        dir.path().join("fivewide.csv"),
        "0,0,0,10,1\n1e-4,0,0,10,1\n",
    )
    .unwrap();
    let busy = TcpListener::bind("127.0.0.1:0").unwrap();
    let busy_port = busy.local_addr().unwrap().port();
    let closed = free_port();
    for (source, extra, says) in [
        ("ftp://127.0.0.1:21", vec![], "unknown scheme `ftp`"),
        (
            &*format!("tcp://127.0.0.1:{closed}"),
            vec![],
            "cannot connect",
        ),
        (
            &*format!("tcp://127.0.0.1:{busy_port}"),
            vec!["--listen"],
            "cannot listen there",
        ),
        ("nospeed.csv", vec!["--idle", "0.2"], "no speed column"),
        (
            "nospeed.csv",
            vec!["--idle", "0.2", "--speed-column", "nope"],
            "no column `nope`",
        ),
        (
            "nospeed.csv",
            vec!["--idle", "0.2", "--keyphasor-column", "nope"],
            "no column `nope` in the header (the keyphasor column",
        ),
        (
            "nospeed.csv",
            vec!["--keyphasor-column", "x", "--speed-column", "y"],
            "cannot be used with",
        ),
        (
            "nospeed.csv",
            vec!["--keyphasor-column", "x", "--keyphasor-level", "inf"],
            "--keyphasor-level = inf",
        ),
        (
            "fivewide.csv",
            vec!["--idle", "0.2", "--columns", "time,x,y,speed_rad_s"],
            "5 fields, the header has 4; allowed rows of the header's width (the header is the one --columns gives",
        ),
    ] {
        let o = wait(
            live(dir.path(), source, &extra, "bad.rrd"),
            Duration::from_secs(30),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{source}: {err}");
        assert!(err.contains(says), "{source}: {err}");
        assert!(!dir.path().join("bad.rrd").exists() && !dir.path().join("bad.json").exists());
    }
    drop(busy);
}
